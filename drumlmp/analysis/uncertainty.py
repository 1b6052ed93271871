"""Standard errors of time averages of a correlated series, and how much the block jackknife
understates them. Pure numpy.

The analysis measures each observable on the mean field of the whole production window and
its jackknife error over (up to) 10 blocks of consecutive frames. When the flow's
fluctuations are correlated over times comparable with a block (a surge of the flowing layer
lasts several tau), neighbouring blocks are not independent and the jackknife error is too
small. The per-frame series of the same observables (:mod:`drumlmp.analysis.instant`) tell by
how much: the standard error of their mean from Flyvbjerg-Petersen reblocking (at the
optimal block size of Lee, Kent & Needs 2011, the criterion pyblock uses: the smallest
blocking level with B^3 > 2 n (SE_B / SE_1)^4) against the naive 10-block error of the same
series, and the AR(1) estimate with a bias-corrected lag-1 autocorrelation (which still sees a
correlation time of ~10 samples in an 80-frame window, where reblocking has no plateau yet);
the larger of the two over the 10-block error (at least 1) would scale the jackknife error of
the field observable.

Which errors are right was checked against the scatter between independent packings
(drumlmp.analysis.paper, docs/paper.md: reduced chi^2 of the seeds about their state
point's mean): the block jackknife alone gives 0.3-1.4 +- 0.5 for the angles and delta/R,
the scaled errors 0.1-0.4, too large. The analysis therefore quotes the jackknife and records
the scaled errors as a diagnostic (summary.json ``errors_correlation_scaled``). Neither holds
for the flowing-layer thickness (reduced chi^2 ~5): its packings differ by more than any
within-run error, so only the seeds' scatter measures its error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Reblocked:
    """Standard error of the mean of a series by reblocking."""

    se: float  # at the optimal level (or the last level when no plateau is reached)
    se_naive: float  # of uncorrelated samples, std / sqrt(n)
    block: int  # samples per block at that level
    plateau: bool  # the optimal-block criterion was met before too few blocks were left
    levels: tuple[float, ...]  # SE at every level (blocks of 1, 2, 4, ... samples)


def reblock(y, min_blocks: int = 4) -> Reblocked:
    """Flyvbjerg-Petersen reblocking of ``y`` (finite samples in time order)."""
    y = np.asarray(y, float)
    y = y[np.isfinite(y)]
    n = y.size
    if n < 2 * min_blocks:
        return Reblocked(math.nan, math.nan, 1, False, ())
    levels, sizes = [], []
    x, b = y.copy(), 1
    while x.size >= min_blocks:
        levels.append(float(x.std(ddof=1) / math.sqrt(x.size)))
        sizes.append(b)
        m = x.size // 2
        x = 0.5 * (x[0:2 * m:2] + x[1:2 * m:2])
        b *= 2
    se1 = levels[0]
    if not se1 > 0:
        return Reblocked(0.0, 0.0, 1, True, tuple(levels))
    for se, size in zip(levels, sizes):
        if size**3 > 2.0 * n * (se / se1) ** 4:
            return Reblocked(se, se1, size, True, tuple(levels))
    return Reblocked(max(levels), se1, sizes[int(np.argmax(levels))], False, tuple(levels))


def block_error(y, n_blocks: int) -> float:
    """The error a jackknife over ``n_blocks`` consecutive blocks gives for the mean of
    ``y`` (for a linear observable: the standard error of the block means)."""
    y = np.asarray(y, float)
    y = y[np.isfinite(y)]
    nb = min(n_blocks, y.size)
    if nb < 2:
        return math.nan
    edges = np.linspace(0, y.size, nb + 1).astype(int)
    means = np.array([y[a:b].mean() for a, b in zip(edges[:-1], edges[1:]) if b > a])
    return float(means.std(ddof=1) / math.sqrt(means.size))


def ar1_error(y) -> float:
    """Standard error of the mean of ``y`` if it were a first-order autoregressive process:
    sqrt(g var / n) with g = (1 + rho)/(1 - rho), rho the lag-1 autocorrelation corrected
    for its small-sample bias (E[rho_hat] ~ rho - (1 + 3 rho)/n, Kendall 1954) and kept in
    [0, 0.98]. Unlike reblocking it still sees a correlation time of ~10 samples in 80."""
    y = np.asarray(y, float)
    y = y[np.isfinite(y)]
    n = y.size
    if n < 8:
        return math.nan
    x = y - y.mean()
    var = float(x @ x)
    if var <= 0:
        return 0.0
    rho = float(x[:-1] @ x[1:]) / var
    rho = min(max((n * rho + 1.0) / (n - 3.0), 0.0), 0.98)
    g = (1.0 + rho) / (1.0 - rho)
    return math.sqrt(g * var / (n - 1) / n)


def inflation(y, n_blocks: int) -> tuple[float, Reblocked]:
    """max(1, SE / n_blocks-block SE) of the series ``y`` with SE the larger of the reblocked
    and the AR(1) estimates (reblocking needs n >> g samples to reach its plateau, an 80-frame
    production window rarely has them), and the reblocking."""
    rb = reblock(y)
    naive = block_error(y, n_blocks)
    se = np.nanmax([rb.se, ar1_error(y), 0.0])
    if not np.isfinite(naive) or naive <= 0:
        return 1.0, rb
    return max(1.0, float(se) / naive), rb


def reduced_chi2(values, errors) -> tuple[float, int]:
    """Reduced chi^2 of independent estimates of one quantity about their weighted mean,
    and its degrees of freedom (its own standard deviation is sqrt(2 / dof))."""
    v = np.asarray(values, float)
    e = np.asarray(errors, float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    v, e = v[ok], e[ok]
    if v.size < 2:
        return math.nan, 0
    w = 1.0 / e**2
    mean = float((w * v).sum() / w.sum())
    dof = v.size - 1
    return float((((v - mean) / e) ** 2).sum() / dof), dof


def _pooled_chi2(groups: list[tuple[np.ndarray, np.ndarray]], extra: float) -> tuple[float, int]:
    chi, dof = 0.0, 0
    for v, e in groups:
        s2 = e**2 + extra**2
        w = 1.0 / s2
        mean = float((w * v).sum() / w.sum())
        chi += float(((v - mean) ** 2 / s2).sum())
        dof += v.size - 1
    return chi, dof


def packing_scatter(groups) -> dict[str, float]:
    """The scatter between independent packings that the within-run errors do not contain.

    ``groups``: per state point, the (values, errors) of its runs (one per packing). Finds
    sigma_p >= 0 with sum over points of sum_i (x_i - mean_w)^2 / (sigma_i^2 + sigma_p^2) =
    dof (the Paule-Mandel estimator of a random-effects model; mean_w weighted with the same
    variances), and the range of sigma_p over which that chi^2 stays within dof +- sqrt(2 dof).
    sigma_p = 0 when the quoted errors already cover the scatter. Units of the values.
    Returns {"sigma": ..., "low": ..., "high": ..., "dof": ...}."""
    clean = []
    for values, errors in groups:
        v, e = np.asarray(values, float), np.asarray(errors, float)
        ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
        if ok.sum() >= 2:
            clean.append((v[ok], e[ok]))
    _, dof = _pooled_chi2(clean, 0.0)
    if dof == 0:
        return {"sigma": math.nan, "low": math.nan, "high": math.nan, "dof": 0}
    spread = max(float(np.ptp(v)) for v, _ in clean) + max(float(e.max()) for _, e in clean)

    def solve(target: float) -> float:
        # chi^2(sigma_p) falls monotonically from chi^2(0): bisection on [0, spread]
        if _pooled_chi2(clean, 0.0)[0] <= target:
            return 0.0
        if target <= 0.0:  # chi^2 > 0 for every finite sigma_p (dof <= 2: dof - band <= 0)
            return math.inf
        lo, hi = 0.0, max(spread, 1e-300)
        while _pooled_chi2(clean, hi)[0] > target:
            hi *= 2.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _pooled_chi2(clean, mid)[0] > target else (lo, mid)
        return 0.5 * (lo + hi)

    band = math.sqrt(2.0 * dof)
    return {"sigma": solve(dof), "low": solve(dof + band), "high": solve(max(dof - band, 0.0)),
            "dof": dof}
