"""Flow regime of a drum from its kinetic-energy series: continuous, intermittent, stick-slip,
or uncertain (near a threshold).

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
- ``swing``: K_90 / K_10 of the series;
- ``surge_swing``: K_90 / K_10 of the series' running mean over ``SURGE_WINDOW`` (5 tau), the
  swing of the mean flow itself (a surge), without the fast fluctuations of a steady flow
  (correlated over 1.5-8.5 tau in the committed beds); the series' least-squares line is
  taken off first, so that what is left of a relaxation (a drift, the steady-state
  detector's business) is not read as a surge; NaN for a series shorter than two windows.

The central thresholds (``regime_central``, the rule before the margins): stick-slip if
rest_fraction > ``STICK_SLIP_REST``, otherwise intermittent if swing > ``SWING_MAX``, otherwise
continuous. They were placed after the fact in the gap between the beds of the paper-R24
campaign (runs/results/paper_runs/, 36 runs, 40 tau of production sampled every 0.5 tau):
the 32 continuous beds swing by 1.07-2.89 and none rests in a single sample, the intermittent
ones swing by 5.2-9.8, the stick-slip beds rest 49-54 % of the time. A bed near a threshold
is therefore **uncertain**, not a class (the verdict, in this order):

1. stick-slip if rest_fraction > ``STICK_SLIP_REST`` x ``REST_MARGIN`` (10 %);
2. uncertain if rest_fraction >= ``STICK_SLIP_REST`` / ``REST_MARGIN`` (2.5 %: 2 of 80
   samples). Why a factor 2: the rest comes in episodes (each committed stick-slip bed rests
   in one episode of 40-44 samples, one cycle per window), so a fraction near 5 % (4 samples)
   is one short episode, and whether a 40 tau window holds 0, 1 or 2 of them is chance;
3. intermittent if swing > ``SWING_MAX`` x ``SWING_MARGIN`` (5.0);
4. uncertain if swing > ``SWING_MAX`` / ``SWING_MARGIN`` (3.2) or surge_swing > ``SURGE_SWING``
   (2.2). Why 1.25: the swing of 80 samples scatters by about 0.19 ln(swing), measured on
   the two 40-sample halves of the 32 continuous committed beds (sd of ln(swing_1/swing_2) =
   0.37 ln(swing), halved for one estimate of twice the length), i.e. by a factor 1.3 at
   swing 4; the band [3.2, 5.0] is 0.85 of that scatter on either side and lies inside the
   committed gap (2.89 | 5.2), so no committed bed changes class by the band alone. Why a
   surge rule: a slow undamped cycle makes a bed whose swing is
   inside the continuous range surge all the same (A' = 0.0338, Fr = 1e-2, seed 2: swing
   2.89, a 35 tau cycle over its 90 tau record, 5 tau means from 190 to 775 mgd); its
   surge_swing is 2.43 where every other committed continuous bed has 1.04-1.88 (the
   intermittent ones 2.8-4.7). 2.2 lies between, and is tuned on this one bed:
   benchmarks/regime_validation.py applies the rule to runs it was not tuned on. Without the
   detrending the windows of the online rule, which hold the tail of the relaxation, read
   surge swings of 2.6-2.8 on beds that flow steadily in production. The price: a cycle about
   as long as the window is partly taken for a drift; a +-50 % sine of 35 tau period over a
   40 tau window reads 2.0-2.6 depending on its phase, +-55 % 2.1-3.0 (flagged in 3 of 4
   phases, by the surge alone);
5. otherwise continuous.

An uncertain bed is not the paper's regime until a longer window or a rerun settles it: the
online rule does not call it steady (:func:`drumlmp.analysis.steady.steady_decision`) and the
analysis warns. Pure numpy; times in tau, energies in mgd.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

REGIMES = ("continuous", "intermittent", "stick-slip", "uncertain")
REST_FRACTION = 0.05  # K below 5 % of its 90th percentile: at rest
REST_SPEED = 0.05  # ... or below the energy of every grain moving at 5 % of the wall speed
STICK_SLIP_REST = 0.05  # at rest for more than 5 % of the samples: stick-slip
SWING_MAX = 4.0  # K_90 / K_10 above this: intermittent
REST_MARGIN = 2.0  # rest fraction within this factor of STICK_SLIP_REST: uncertain
SWING_MARGIN = 1.25  # swing within this factor of SWING_MAX: uncertain
SURGE_WINDOW = 5.0  # tau: running mean whose swing is the surge_swing
SURGE_SWING = 2.2  # surge_swing above this (and not intermittent): uncertain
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
    surge_swing: float = math.nan
    central: str = "unknown"  # the verdict of the central thresholds alone (no margins)

    @property
    def continuous(self) -> bool:
        return self.regime == "continuous"

    @property
    def avalanching(self) -> bool | None:
        """True for intermittent or stick-slip, False for continuous, None when not known."""
        if self.regime in ("unknown", "uncertain"):
            return None
        return self.regime != "continuous"

    def as_dict(self, prefix: str = "regime") -> dict:
        d = asdict(self)
        out = {prefix: d.pop("regime")}
        out.update({f"{prefix}_{k}": v for k, v in d.items()})
        return out

    def describe(self) -> str:
        if self.regime == "unknown":
            return f"flow regime unknown ({self.samples} kinetic-energy samples)"
        name = (f"uncertain flow (near a regime threshold; {self.central} by the central "
                f"thresholds)" if self.regime == "uncertain" else f"{self.regime} flow")
        return (f"{name}: at rest {100 * self.rest_fraction:.0f} % of the time, "
                f"kinetic energy swings K90/K10 = {self.swing:.3g} "
                f"({self.ke_p10:.3g} to {self.ke_p90:.3g} mgd), its {SURGE_WINDOW:g} tau "
                f"means by {self.surge_swing:.3g}, over "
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
    surge = surge_swing(t, ke)
    central = central_verdict(rest, swing)
    return Regime(verdict(rest, swing, surge), rest, float(swing), p10, p90, float(ke.mean()),
                  threshold, n, float(t[0]), float(t[-1]), surge, central)


def surge_swing(t, ke, window: float = SURGE_WINDOW) -> float:
    """K_90 / K_10 of the running mean over ``window`` [tau] of ``ke`` with its least-squares
    line taken off (about its mean), samples taken as evenly spaced at the median step; NaN
    when the series spans fewer than two windows, inf when a detrended mean reaches 0."""
    t = np.asarray(t, float)
    ke = np.asarray(ke, float)
    if t.size < 2:
        return math.nan
    step = float(np.median(np.diff(t)))
    m = max(2, int(round(window / step))) if step > 0 else 0
    if m == 0 or ke.size < 2 * m:
        return math.nan
    # a drift is relaxation (the steady-state detector's business), a surge goes back and forth
    ke = ke - np.polyval(np.polyfit(t, ke, 1), t) + ke.mean()
    smooth = np.convolve(ke, np.ones(m) / m, mode="valid")
    lo, hi = np.percentile(smooth, [10, 90])
    return float(hi / lo) if lo > 0 else math.inf


def verdict(rest: float, swing: float, surge: float) -> str:
    """The regime of a bed's rest fraction, swing and surge swing, with the margins (module
    docstring: the order of the tests; a NaN surge is not judged)."""
    if rest > STICK_SLIP_REST * REST_MARGIN:
        return "stick-slip"
    if rest >= STICK_SLIP_REST / REST_MARGIN:
        return "uncertain"
    if swing > SWING_MAX * SWING_MARGIN:
        return "intermittent"
    if swing > SWING_MAX / SWING_MARGIN or surge > SURGE_SWING:
        return "uncertain"
    return "continuous"


def central_verdict(rest: float, swing: float) -> str:
    """The central thresholds alone (the rule before the margins)."""
    if rest > STICK_SLIP_REST:
        return "stick-slip"
    return "intermittent" if swing > SWING_MAX else "continuous"
