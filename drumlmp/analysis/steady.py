"""When does a run become steady? A detector on plain time series (pure numpy).

The series are whatever a run records at regular times: the per-frame surface angle from the
dumps, the kinetic energy from log.lammps's thermo rows, ... A drum started from a tilted bed
does not relax monotonically (the first avalanche overshoots, the angle undershoots, then
recovers), so the detector is model-free first:

1. **Window means** (:func:`window_scan`). The second half of the series is the reference:
   its mean, and the scatter of the mean of a window of w = max(8, n_ref/8) samples, measured
   on the reference's own overlapping windows (so correlated noise needs no model). The
   reference must not drift itself (its two halves agree within ``Z_MAX`` combined standard
   errors), else the series is not steady (t_s = inf). Going backwards from the middle of the
   series in windows of w samples, the first window whose mean differs from the reference
   mean by more than ``Z_MAX`` combined standard errors ends the transient: t_s is the end of
   that window (t_s = t0 when every window agrees).
2. **Exponential relaxation** (:func:`fit_relaxation`): y = c + a exp(-(t - t0)/tau) + noise,
   least squares on a tau grid (linear in c and a). When it explains the data significantly
   better than a constant (the drop of the residual sum of squares over sigma^2 g exceeds
   ``SIGNIFICANCE``), its steady time is the earliest start of the averaging window
   [t_s, t_end] whose mean is biased by what is left of the relaxation by less than
   ``bias_fraction`` (1/2) of the window mean's standard error:
   |a| tau (exp(-(t_s - t0)/tau) - exp(-(t_end - t0)/tau)) / (t_end - t_s) <= SE / 2.

The steady time of a series is the later of the two; of several series (:func:`detect_steady`)
the latest (every series has stopped drifting). A series of pure noise is steady from its first
sample. Cross-checks reported alongside: :func:`mser` (White's marginal standard error rule on
batch means) and :func:`window_drift` (means of the two halves of [t_s, t_end] in units of
their errors). Units are the caller's (drumlmp: tau for t).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass

import numpy as np

from drumlmp.analysis.regime import classify

Z_MAX = 3.5  # window means: disagreement in combined standard errors (false alarms: 0.5 % for
#               white noise, 6-8 % for noise correlated over 10-20 samples, 161-sample series)
SIGNIFICANCE = 16.0  # Delta SSE / (sigma^2 g) for a 2-parameter relaxation found by a grid search
N_BATCHES = 10


def _as_arrays(t, y) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    order = np.argsort(t, kind="stable")
    return t[order], y[order]


def batch_standard_error(y: np.ndarray, n_batches: int = N_BATCHES) -> float:
    """Standard error of the mean of a correlated series from ``n_batches`` batch means."""
    y = np.asarray(y, float)
    nb = min(n_batches, y.size // 2)
    if nb < 2:
        return float("nan")
    edges = np.linspace(0, y.size, nb + 1).astype(int)
    means = np.array([y[a:b].mean() for a, b in zip(edges[:-1], edges[1:])])
    return float(means.std(ddof=1) / math.sqrt(nb))


def inefficiency(y: np.ndarray) -> float:
    """Statistical inefficiency g = 1 + 2 sum_k rho_k (in samples; 1 for white noise), summed
    up to Sokal's self-consistent window k >= 5 tau_int (at most n/4 lags). Short series
    underestimate it (by about 2x for 80 samples of an AR(1) with g = 9)."""
    y = np.asarray(y, float)
    n = y.size
    if n < 4:
        return 1.0
    x = y - y.mean()
    var = float(x @ x) / n
    if var <= 0:
        return 1.0
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[: n // 4] / (var * (n - np.arange(n // 4)))
    g = 1.0
    for k in range(1, acf.size):
        g += 2.0 * acf[k]
        if k >= 5.0 * max(g, 1.0) / 2.0:
            break
    return float(max(1.0, g))


@dataclass(frozen=True)
class Relaxation:
    """Fit y = plateau + amplitude exp(-(t - t0)/tau) (+ noise) of one series."""

    plateau: float
    amplitude: float
    tau: float
    t0: float
    noise: float  # standard deviation of the residuals
    inefficiency: float  # of the residuals
    significance: float  # Delta SSE / (noise^2 inefficiency)
    significant: bool

    def curve(self, t) -> np.ndarray:
        return self.plateau + self.amplitude * np.exp(-(np.asarray(t, float) - self.t0)
                                                      / self.tau)


def fit_relaxation(t, y, n_tau: int = 160) -> Relaxation:
    """Least-squares single-exponential relaxation (grid in tau from the sample spacing to
    three times the span, linear in plateau and amplitude)."""
    t, y = _as_arrays(t, y)
    if t.size < 8:
        raise ValueError("fit_relaxation: need at least 8 finite samples")
    t0, span = t[0], t[-1] - t[0]
    step = float(np.median(np.diff(t)))
    taus = np.geomspace(max(step, 1e-12) / 2.0, 3.0 * span, n_tau)
    sse0 = float(((y - y.mean()) ** 2).sum())
    best = (sse0, math.inf, y.mean(), 0.0)
    for tau in taus:
        e = np.exp(-(t - t0) / tau)
        X = np.column_stack([np.ones_like(t), e])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        sse = float(((y - X @ coef) ** 2).sum())
        if sse < best[0]:
            best = (sse, float(tau), float(coef[0]), float(coef[1]))
    sse, tau, c, a = best
    if not math.isfinite(tau):  # nothing beats a constant
        resid = y - y.mean()
        return Relaxation(float(y.mean()), 0.0, math.inf, float(t0), float(resid.std(ddof=1)),
                          inefficiency(resid), 0.0, False)
    resid = y - (c + a * np.exp(-(t - t0) / tau))
    noise = float(resid.std(ddof=3)) if t.size > 3 else float("nan")
    g = inefficiency(resid)
    sig = (sse0 - sse) / (noise**2 * g) if noise > 0 else math.inf
    return Relaxation(c, a, tau, float(t0), noise, g, float(sig), bool(sig > SIGNIFICANCE))


def _se(sigma: float, g: float, n: int) -> float:
    return sigma * math.sqrt(g / n) if n > 0 else math.inf


def window_scan(t, y, z_max: float = Z_MAX) -> tuple[float, dict]:
    """Model-free steady time from window means against the second half (module docstring).

    Windows hold w = max(8, n_ref/8) samples. The scatter of a w-sample mean is measured on the
    reference itself (all overlapping w-windows of the second half, corrected for the
    subtracted reference mean; at least sqrt(2) times that of the 2w-windows, which catches
    correlations longer than w), floored by sigma sqrt(g/w); the reference mean's error is that
    scatter times sqrt(w/n_ref). Returns (t_s, details); t_s = inf when the reference drifts.
    """
    t, y = _as_arrays(t, y)
    n = t.size
    if n < 32:
        raise ValueError("window_scan: need at least 32 finite samples")
    mid = n // 2
    ref = y[mid:]
    nr = ref.size
    width = int(max(8, nr // 8))
    sigma, g = float(ref.std(ddof=1)), inefficiency(ref)
    c = np.concatenate([[0.0], np.cumsum(ref - ref.mean())])

    def scatter(m: int) -> float:  # rms of the overlapping m-sample means about the ref mean
        means = (c[m:] - c[:-m]) / m
        return math.sqrt(float(np.mean(means**2)) / max(1.0 - m / nr, 0.1))

    # correlations longer than w make the 2w-means scatter more than 1/sqrt(2) of the w-means
    sd_w = max(scatter(width), math.sqrt(2.0) * scatter(min(2 * width, nr // 2)),
               _se(sigma, g, width))
    se_ref = sd_w * math.sqrt(width / nr)
    h = nr // 2
    ref_drift = abs(ref[:h].mean() - ref[h:].mean()) / (sd_w * math.sqrt(2.0 * width / h))
    details = {"reference_mean": float(ref.mean()), "reference_se": se_ref, "sigma": sigma,
               "inefficiency": g, "window_samples": width, "window_sd": sd_w,
               "reference_drift_z": ref_drift, "windows": []}
    if not ref_drift <= z_max:
        return math.inf, details
    ts = float(t[0])
    end = mid
    while end > 0:
        start = max(0, end - width)
        w = y[start:end]
        sd = sd_w * math.sqrt(width / w.size)
        z = abs(w.mean() - ref.mean()) / math.hypot(sd, se_ref)
        details["windows"].append({"t0": float(t[start]), "t1": float(t[end - 1]),
                                   "mean": float(w.mean()), "z": float(z)})
        if z > z_max:
            ts = float(t[end])
            break
        end = start
    return ts, details


def relaxation_steady_time(t, y, rel: Relaxation, bias_fraction: float = 0.5) -> float:
    """Steady time of a fitted relaxation: bias of the window mean <= bias_fraction x SE."""
    t, y = _as_arrays(t, y)
    if not rel.significant:
        return float(t[0])
    t_end = t[-1]
    for i in range(t.size // 2 + 1):
        ts = float(t[i])
        left = abs(rel.amplitude) * rel.tau * (math.exp(-(ts - rel.t0) / rel.tau)
                                               - math.exp(-(t_end - rel.t0) / rel.tau))
        bias = left / max(t_end - ts, 1e-300)
        if bias <= bias_fraction * _se(rel.noise, rel.inefficiency, t.size - i):
            return ts
    return math.inf


@dataclass(frozen=True)
class Steady:
    """Result of :func:`steady_time` for one series."""

    t_steady: float  # inf when not steady within the series
    steady: bool
    t_window: float  # from the window means
    t_relaxation: float  # from the exponential fit (t0 when not significant)
    relaxation: Relaxation
    mean_window: float  # mean and standard error over [t_steady, t_end]
    se_window: float
    drift_z: float  # window_drift over [t_steady, t_end]
    mser_t: float  # MSER-5 truncation time (cross-check)
    scan: dict

    def as_dict(self) -> dict:
        d = asdict(self)
        d["relaxation"] = asdict(self.relaxation)
        return d


def steady_time(t, y, bias_fraction: float = 0.5, z_max: float = Z_MAX) -> Steady:
    """Steady time of one series: the later of :func:`window_scan` and the relaxation fit's."""
    t, y = _as_arrays(t, y)
    tw, scan = window_scan(t, y, z_max)
    rel = fit_relaxation(t, y)
    tr = relaxation_steady_time(t, y, rel, bias_fraction)
    ts = max(tw, tr)
    steady = math.isfinite(ts)
    if steady:
        sel = t >= ts
        w = y[sel]
        mean_w = float(w.mean())
        se_w = _se(float(w.std(ddof=1)), inefficiency(w), w.size) if w.size > 3 else math.nan
        drift = window_drift(t, y, ts)
    else:
        mean_w = se_w = drift = float("nan")
    return Steady(ts, steady, tw, tr, rel, mean_w, se_w, drift, mser(t, y), scan)


def detect_steady(series: dict[str, tuple], bias_fraction: float = 0.5,
                  z_max: float = Z_MAX) -> dict:
    """Steady time of several series {name: (t, y)}: the latest of their steady times.

    Returns {"t_steady": float (inf if any series is not steady), "steady": bool,
    "series": {name: Steady.as_dict()}, "limiting": name of the latest series}.
    """
    res = {name: steady_time(t, y, bias_fraction, z_max) for name, (t, y) in series.items()}
    limiting = max(res, key=lambda k: res[k].t_steady)
    ts = res[limiting].t_steady
    return {"t_steady": ts, "steady": math.isfinite(ts), "limiting": limiting,
            "series": {k: v.as_dict() for k, v in res.items()}}


def window_drift(t, y, t_start: float) -> float:
    """|mean(first half) - mean(second half)| of [t_start, t_end] over their combined batch
    standard error (about |N(0,1)| when steady). Its error comes from the window's own scatter
    and correlation, which a trend inflates: it does not see a straight ramp (about 1.5 for a
    ramp of any size); :func:`trend_z` does."""
    t, y = _as_arrays(t, y)
    w = y[t >= t_start]
    if w.size < 8:
        return float("nan")
    h = w.size // 2
    a, b = w[:h], w[h:]
    sigma, g = float(w.std(ddof=1)), inefficiency(w)
    se = math.hypot(_se(sigma, g, a.size), _se(sigma, g, b.size))
    return float(abs(a.mean() - b.mean()) / se) if se > 0 else float("nan")


def trend_z(t, y) -> float:
    """The least-squares slope of y(t) over its standard error, the error from the scatter
    about the line and its inefficiency g (the correlations): about |N(0, 1)| for a steady
    series. Unlike :func:`window_drift`, whose scale (the series' own scatter and
    correlation) grows with a trend, so that a straight ramp of any size gives about 1.5, it
    sees a ramp: the scatter about the line does not grow with it."""
    t, y = _as_arrays(t, y)
    if t.size < 8:
        return math.nan
    tc = t - t.mean()
    sxx = float(tc @ tc)
    if sxx <= 0:
        return math.nan
    slope = float(tc @ (y - y.mean())) / sxx
    resid = y - y.mean() - slope * tc
    noise = float(resid.std(ddof=2))
    if noise <= 0:
        return 0.0 if slope == 0 else math.inf
    return abs(slope) / (noise * math.sqrt(inefficiency(resid) / sxx))


TREND_KEYS = ("overall_angle", "theta_top_paper", "theta_bottom_paper", "theta_top",
              "theta_bottom", "flowing_layer_thickness", "kinetic_energy")


def production_trends(series: dict, z_max: float = Z_MAX) -> dict:
    """The production window's per-frame series against a linear trend: per series of
    ``TREND_KEYS`` present, its :func:`trend_z` and the change of the fitted line over the
    window; ``drifting``: the series whose z exceeds ``z_max`` (a bed still relaxing, or swings
    as slow as the window; the window's means then depend on where it starts)."""
    t = np.asarray(series.get("time", []), float)
    out: dict = {"trend_z": {}, "trend_change": {}, "drifting": []}
    for key in TREND_KEYS:
        if key not in series:
            continue
        y = np.asarray(series[key], float)
        ok = np.isfinite(t) & np.isfinite(y)
        if ok.sum() < 8:
            continue
        z = trend_z(t[ok], y[ok])
        change = float(np.polyfit(t[ok], y[ok], 1)[0] * (t[ok][-1] - t[ok][0]))
        out["trend_z"][key], out["trend_change"][key] = float(z), change
        if z > z_max:
            out["drifting"].append(key)
    return out


@dataclass(frozen=True)
class DampedSurge:
    """Fit y = plateau + exp(-(t - t0)/tau) (A cos 2 pi (t - t0)/P + B sin 2 pi (t - t0)/P)
    of one series: a relaxation that overshoots and swings back, cycle after cycle, with the
    1-sigma ranges of tau and P from the fit's profile (below)."""

    plateau: float
    amplitude: float  # sqrt(A^2 + B^2) at t0
    tau: float
    tau_range: tuple[float, float]
    period: float
    period_range: tuple[float, float]
    t0: float
    noise: float  # standard deviation of the residuals
    inefficiency: float  # of the residuals

    def envelope(self, t) -> np.ndarray:
        """The swing's amplitude left at t."""
        return self.amplitude * np.exp(-(np.asarray(t, float) - self.t0) / self.tau)


def _surge_grid(t: np.ndarray, y: np.ndarray, periods: np.ndarray, taus: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Residual sums of squares and (plateau, A, B) on the grid of periods x taus: the normal
    equations of the three linear coefficients, solved for all taus of a period at once."""
    t0 = t[0]
    e = np.exp(-np.outer(t - t0, 1.0 / taus))  # samples x taus
    sse = np.empty((periods.size, taus.size))
    coefs = np.empty((periods.size, taus.size, 3))
    yy = float(y @ y)
    for i, period in enumerate(periods):
        phase = 2.0 * math.pi * (t - t0) / period
        cols = np.stack([np.ones_like(e), e * np.cos(phase)[:, None],
                         e * np.sin(phase)[:, None]])  # 3 x samples x taus
        gram = np.einsum("ant,bnt->tab", cols, cols)
        rhs = np.einsum("ant,n->ta", cols, y)
        coef = np.linalg.solve(gram, rhs[..., None])[..., 0]
        coefs[i] = coef
        sse[i] = np.maximum(yy - np.einsum("ta,ta->t", coef, rhs), 0.0)
    return sse, coefs


def fit_damped_surge(t, y, periods: np.ndarray, taus: np.ndarray, refine: int = 41
                     ) -> DampedSurge:
    """Least squares on a grid of periods P and decay times tau (linear in the plateau, A and
    B), refined on a ``refine`` x ``refine`` grid over two coarse steps either side of the
    best point. The 1-sigma range of tau (of P) is where the profile of the residual sum of
    squares, minimised over the other axis, lies within noise^2 g of its minimum, g the
    residuals' :func:`inefficiency`: their correlation widens the range as it widens a mean's
    error. Where the range leaves the fine grid it is read on the coarse one; a range that
    reaches the coarse grid's end says the grid is too short there."""
    t, y = _as_arrays(t, y)
    periods, taus = np.asarray(periods, float), np.asarray(taus, float)
    if t.size < 8 or periods.size < 2 or taus.size < 2:
        raise ValueError("fit_damped_surge: need at least 8 samples and 2 grid values per axis")
    sse, _ = _surge_grid(t, y, periods, taus)
    i, j = np.unravel_index(int(np.argmin(sse)), sse.shape)
    fine_p = np.linspace(periods[max(i - 2, 0)], periods[min(i + 2, periods.size - 1)], refine)
    fine_t = np.geomspace(taus[max(j - 2, 0)], taus[min(j + 2, taus.size - 1)], refine)
    fine, coefs = _surge_grid(t, y, fine_p, fine_t)
    k, m = np.unravel_index(int(np.argmin(fine)), fine.shape)
    c, a, b = coefs[k, m]
    t0 = t[0]
    phase = 2.0 * math.pi * (t - t0) / fine_p[k]
    resid = y - (c + np.exp(-(t - t0) / fine_t[m]) * (a * np.cos(phase) + b * np.sin(phase)))
    noise = float(resid.std(ddof=5))
    g = inefficiency(resid)
    limit = fine[k, m] + noise**2 * g

    def within(fine_profile, fine_grid, coarse_profile, coarse_grid) -> tuple[float, float]:
        ok = fine_profile <= limit
        if not (ok[0] or ok[-1]):
            return float(fine_grid[ok].min()), float(fine_grid[ok].max())
        ok = coarse_grid[coarse_profile <= limit]
        ok = ok if ok.size else coarse_grid[[int(np.argmin(coarse_profile))]]
        return float(ok.min()), float(ok.max())

    return DampedSurge(float(c), float(math.hypot(a, b)), float(fine_t[m]),
                       within(fine.min(axis=0), fine_t, sse.min(axis=0), taus),
                       float(fine_p[k]), within(fine.min(axis=1), fine_p, sse.min(axis=1),
                                                periods), float(t0), noise, g)


def mser(t, y, batch: int = 5) -> float:
    """MSER-``batch`` truncation time (White 1997): batch means z_j, truncation d minimising
    sum_{j>=d} (z_j - mean)^2 / (m - d)^2 over d <= m/2. Model-free cross-check."""
    t, y = _as_arrays(t, y)
    m = y.size // batch
    if m < 4:
        return float("nan")
    z = y[: m * batch].reshape(m, batch).mean(axis=1)
    best, best_d = math.inf, 0
    for d in range(m // 2 + 1):
        w = z[d:]
        val = float(((w - w.mean()) ** 2).sum() / (m - d) ** 2)
        if val < best:
            best, best_d = val, d
    return float(t[best_d * batch])


__all__ = ["Relaxation", "Steady", "fit_relaxation", "relaxation_steady_time", "window_scan",
           "steady_time", "detect_steady", "window_drift", "trend_z", "production_trends",
           "mser",
           "batch_standard_error", "inefficiency"]


# --- the online rule of stages.stop_when_steady (drumlmp.equilibration) -------------------

# the online rule's shortest series (checks of stages.steady_check) before it may stop; the
# scene refuses an equilibrate stage shorter than that; why 64: drumlmp/equilibration.py
STOP_MIN_CHECKS = 64


def steady_decision(series: dict[str, tuple[np.ndarray, np.ndarray]],
                    flow: dict | None = None, *, min_samples: int = STOP_MIN_CHECKS
                    ) -> dict | None:
    """detect_steady's verdict on the series so far, or None while any has fewer than
    ``min_samples`` finite values or any is not steady (a constant series counts as not steady:
    the run then goes on to the cap).

    ``flow`` (n_grains, omega, radius): the bed must also flow continuously over the window
    the detector calls steady, [t_steady, now], judged from the kinetic-energy series by
    :func:`drumlmp.analysis.regime.classify`. An intermittent or stick-slip bed has steady
    *averages* over a long enough window, but it is not the paper's regime: it is never
    called steady, and such a run goes on to the cap (the verdict then says why). Nor is an
    uncertain bed (near a regime threshold, or surging): stopping it would start production
    on a bed that may not be continuous, while going on costs at most the rest of the cap and
    gives the later checks a longer window to settle it. Replayed on the committed paper-R24
    series (tests/test_equilibration_replay.py), 3 of the 26 stops of the gated detector do
    not come by their recorded step: their windows swing by 3.3-3.7 (part of it the tail of
    the relaxation from the tilted start; one of them is the bed with a 35 tau surge)."""

    finite = {}
    for name, (t, y) in series.items():
        t, y = np.asarray(t, float), np.asarray(y, float)
        ok = np.isfinite(t) & np.isfinite(y)  # an instant without a surface measures NaN
        if ok.sum() < min_samples:
            return None
        finite[name] = (t[ok], y[ok])
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)  # a constant series: 0/0, not steady
        res = detect_steady(finite)
    if not res["steady"]:
        return None
    if flow is not None and "kinetic_energy" in finite:
        t, ke = finite["kinetic_energy"]
        window = t >= res["t_steady"]
        regime = classify(t[window], ke[window], **flow)
        res["regime"] = regime.as_dict()
        if not regime.continuous:
            return None
    return res


def flow_of(info: dict) -> dict:
    """What :func:`steady_decision` needs of drum.json to judge the flow regime."""
    return {"n_grains": int(info["n_grains"]), "omega": float(info["omega"]),
            "radius": float(info["radius"])}


def last_regime(series: dict[str, tuple[np.ndarray, np.ndarray]], flow: dict) -> dict:
    """The regime of the second half of the kinetic-energy series (recorded at the cap)."""
    t, ke = (np.asarray(a, float) for a in series["kinetic_energy"])
    half = t >= t[0] + 0.5 * (t[-1] - t[0]) if t.size else np.zeros(0, bool)
    return classify(t[half], ke[half], **flow).as_dict()
