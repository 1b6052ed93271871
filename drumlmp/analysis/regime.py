"""Flow regime of a drum from its kinetic-energy series: continuous, intermittent or stick-slip.

The paper studies the *continuous* regime: the bed's free surface flows all the time and its
flow only fluctuates. A cohesive bed in a small or slow drum leaves it in two ways (Brewster,
Grest & Levine 2009, Sec. I; Rajchenbach 1990):

- **stick-slip** (avalanching): the bed turns as a solid with the drum, its drum-frame kinetic
  energy near zero, until the surface is steep enough to fail; a block slides, stops, and the
  cycle starts again;
- **intermittent**: the surface never comes to rest, but the flow surges and dies down, its
  kinetic energy swinging by a large factor.

Both are read from the drum-frame (rotating-gravity) translational kinetic energy K(t) of the
mobile grains, the thermo column ``ke`` or the same sum over a dump frame:

- ``rest_fraction``: the fraction of samples at rest, K < max(``REST_FRACTION`` x K_90,
  N m (``REST_SPEED`` Omega R)^2 / 2) with K_90 the series' 90th percentile: a bed at rest
  in the drum frame, apart from creep;
- ``swing``: K_90 / K_10 of the series.

stick-slip if rest_fraction > ``STICK_SLIP_REST``; otherwise intermittent if swing >
``SWING_MAX``; otherwise continuous. The thresholds sit in the gap between the beds of the
paper-R24 campaign (docs/paper.md, runs/results/paper_summary.md): over 40 tau of production
the continuous beds swing by 1.2-2.9, the intermittent ones by 5.2-9.8, and the stick-slip
beds rest 49-54 % of the time. Pure numpy; times in tau, energies in mgd.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

REGIMES = ("continuous", "intermittent", "stick-slip")
REST_FRACTION = 0.05  # K below 5 % of its 90th percentile: at rest
REST_SPEED = 0.05  # ... or below the energy of every grain moving at 5 % of the wall speed
STICK_SLIP_REST = 0.05  # at rest for more than 5 % of the samples: stick-slip
SWING_MAX = 4.0  # K_90 / K_10 above this: intermittent
REGIME_MIN_SAMPLES = 16  # kinetic-energy samples: with fewer the regime is "unknown"


@dataclass(frozen=True)
class Regime:
    """The verdict on one kinetic-energy series and the numbers behind it."""

    regime: str  # one of REGIMES, or "unknown" (too few samples)
    rest_fraction: float
    swing: float
    ke_p10: float
    ke_p90: float
    ke_mean: float
    rest_threshold: float
    samples: int
    t_first: float
    t_last: float

    @property
    def continuous(self) -> bool:
        return self.regime == "continuous"

    def as_dict(self, prefix: str = "regime") -> dict:
        d = asdict(self)
        out = {prefix: d.pop("regime")}
        out.update({f"{prefix}_{k}": v for k, v in d.items()})
        return out

    def describe(self) -> str:
        if self.regime == "unknown":
            return f"flow regime unknown ({self.samples} kinetic-energy samples)"
        return (f"{self.regime} flow: at rest {100 * self.rest_fraction:.0f} % of the time, "
                f"kinetic energy swings K90/K10 = {self.swing:.3g} "
                f"({self.ke_p10:.3g} to {self.ke_p90:.3g} mgd) over "
                f"{self.t_first:.1f}-{self.t_last:.1f} tau")


def rest_threshold(ke_p90: float, n_grains: int, omega: float, radius: float,
                   grain_mass: float = 1.0) -> float:
    """Kinetic energy [mgd] below which the bed counts as at rest in the drum frame."""
    floor = 0.5 * n_grains * grain_mass * (REST_SPEED * omega * radius) ** 2
    return max(REST_FRACTION * ke_p90, floor)


def classify(t, ke, *, n_grains: int, omega: float, radius: float,
             grain_mass: float = 1.0) -> Regime:
    """The flow regime of the kinetic-energy series ``ke`` [mgd] at times ``t`` [tau]."""
    t = np.asarray(t, float)
    ke = np.asarray(ke, float)
    ok = np.isfinite(t) & np.isfinite(ke)
    t, ke = t[ok], ke[ok]
    n = int(ke.size)
    if n < REGIME_MIN_SAMPLES:
        nan = math.nan
        return Regime("unknown", nan, nan, nan, nan, nan, nan, n,
                      float(t[0]) if n else nan, float(t[-1]) if n else nan)
    p10, p90 = (float(v) for v in np.percentile(ke, [10, 90]))
    threshold = rest_threshold(p90, n_grains, omega, radius, grain_mass)
    rest = float(np.mean(ke < threshold))
    swing = p90 / p10 if p10 > 0 else math.inf
    if rest > STICK_SLIP_REST:
        regime = "stick-slip"
    elif swing > SWING_MAX:
        regime = "intermittent"
    else:
        regime = "continuous"
    return Regime(regime, rest, float(swing), p10, p90, float(ke.mean()), threshold, n,
                  float(t[0]), float(t[-1]))
