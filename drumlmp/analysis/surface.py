"""Free surface h(x) and surface angles (paper Figs. 2 and 3). Pure numpy on plain arrays.

Conventions: see :mod:`drumlmp.analysis.geometry` (lengths in d; clockwise drum, so the
surface rises to the left and angles are positive for that sense).

Definitions
-----------
Free surface
    h(x) is the height where the coarse-grained packing fraction phi, averaged along z and over
    frames, falls to half its bulk value phi_bulk. In each column of width dx, phi(y) is
    searched from the top down for the first crossing of phi_bulk/2 (linear interpolation
    between samples). phi_bulk is the median packing of the cells at least 2 d below the
    surface and 2 d inside the wall (found iteratively). A column counts only if the crossing
    is at least ``wall_margin`` (1.5 d) inside the wall and the bed below it is dense (phi >=
    0.7 phi_bulk within 3 d below); the surface is the longest run of adjacent valid columns.
    With dumps, phi(y) is a moving box average of width dy sampled every dy/4 (exact for a
    sharp interface); with the in-situ averages, it is sampled at cell centres (error up to
    dy/12 for a sharp interface, smaller for a rough one).
Surface angles
    theta(x-range) = atan(-dh/dx) of a least-squares line [deg], positive when the surface rises
    to the left. With x_a, x_b the ends of the surface and L = x_b - x_a (the chord's
    projection): theta_top is fitted over the upper (left) third [x_a, x_a + L/3],
    theta_bottom over the lower (right) third [x_b - L/3, x_b], the overall angle over the
    middle 80 % [x_a + 0.1 L, x_b - 0.1 L]. delta_theta = theta_top - theta_bottom.
Regions of constant slope (the paper's measure, Sec. III A)
    The paper fits "regions of approximately constant slope" in the upper and lower parts of
    the surface: about half the surface each at low Omega and strong cohesion, at higher Omega
    an upper flat region over most of it and a lower "foot". The thirds above take in the wall
    shoulders, where the surface bends into the wall over its last 4-5 d (local angles of
    13-25 deg against 28-30 deg in the open in the committed profiles). The rule: (1) the
    shoulders go: surface points closer than ``SHOULDER`` (5 d) to the wall, R - sqrt(x^2 + h^2)
    < 5 d, are left out; (2) a continuous two-piece line (a hinge) h = a + b_top min(x - x_k, 0)
    + b_bottom max(x - x_k, 0) is fitted by least squares to what remains, the break x_k free
    (searched on a grid of dx/4) but each piece at least ``MIN_REGION`` (20 %) of the trimmed
    surface and 4 columns long; theta_top_paper and theta_bottom_paper are the angles of the
    upper (left) and lower (right) pieces, delta_theta_paper their difference, shape_paper its
    shape by the same threshold. A straight surface gives two equal angles wherever the break
    falls; a surface of two straight pieces gives their angles and its kink exactly.
Shape
    The paper calls the surface whose upper part is steeper (delta_theta > 0) concave, an
    "inverted S" (inertia, fast rotation), and the one whose upper part is flatter convex
    (cohesion at slow rotation): shape = "concave" if delta_theta > +threshold, "convex" if
    delta_theta < -threshold, else "flat", with threshold = 2 deg by default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drumlmp.analysis.geometry import Grid

SHAPE_THRESHOLD_DEG = 2.0
WALL_MARGIN = 1.5  # d: surface points closer to the wall are dropped
BULK_DEPTH = 2.0  # d: cells this far below the surface define phi_bulk
SHOULDER = 5.0  # d: the wall's shoulder, left out of the paper's slope regions
MIN_REGION = 0.2  # each slope region covers at least this fraction of the trimmed surface
MIN_REGION_COLUMNS = 4  # ... and at least this many columns


def column_profiles(grid: Grid, phi: np.ndarray, window: int = 1
                    ) -> tuple[np.ndarray, np.ndarray]:
    """phi(y) of each column for the surface search: returns (values (m, nx), y (m,)).

    ``window`` = 1: cell values at cell centres. ``window`` = k > 1 (phi on sub-rows of a grid
    refined k times in y): moving box average over k sub-rows (one coarse cell height),
    sampled at every interior sub-row edge.
    """
    if window <= 1:
        return np.asarray(phi, float), grid.yc
    c = np.cumsum(np.vstack([np.zeros((1, grid.nx)), phi]), axis=0)
    values = (c[window:] - c[:-window]) / window
    y = grid.ylo + np.arange(window, grid.ny + 1) * grid.dy - window * grid.dy / 2.0
    return values, y


def bulk_packing(grid: Grid, phi: np.ndarray, radius: float, x: np.ndarray | None = None,
                 h: np.ndarray | None = None) -> float:
    """Bulk packing fraction: median phi of cells >= 2 d inside the wall and, when a surface
    (x, h) is given, >= 2 d below it; without one, of the cells denser than half of the 95th
    percentile (a first guess)."""
    X, Y = grid.centers()
    inside = np.hypot(X, Y) < radius - 2.0
    vals = phi[inside]
    if h is None or x is None or not np.isfinite(h).any():
        if vals.size == 0 or not np.any(vals > 0):
            return float("nan")
        p95 = np.percentile(vals[vals > 0], 95)
        sel = vals[vals > 0.5 * p95]
        return float(np.median(sel)) if sel.size else float("nan")
    ok = np.isfinite(h)
    hx = np.interp(X, x[ok], h[ok], left=np.nan, right=np.nan)
    deep = inside & (Y < hx - BULK_DEPTH)
    sel = phi[deep]
    if sel.size < 4:
        return bulk_packing(grid, phi, radius)
    return float(np.median(sel))


def surface_profile(x: np.ndarray, y: np.ndarray, values: np.ndarray, phi_bulk: float,
                    radius: float, wall_margin: float = WALL_MARGIN) -> np.ndarray:
    """Height h(x) [d] where phi falls to phi_bulk/2, NaN where not defined.

    ``x`` (nx,) column centres, ``y`` (m,) sample heights (increasing), ``values`` (m, nx)
    packing samples. See the module docstring for the rules.
    """
    nx = len(x)
    h = np.full(nx, np.nan)
    if not np.isfinite(phi_bulk) or phi_bulk <= 0:
        return h
    half = 0.5 * phi_bulk
    dy = float(y[1] - y[0]) if len(y) > 1 else 1.0
    n_check = max(1, int(round(3.0 / dy)))
    for i in range(nx):
        col = values[:, i]
        above = np.flatnonzero(col >= half)
        if above.size == 0:
            continue
        j = int(above[-1])  # highest sample at or above half bulk
        if j + 1 >= len(y):
            continue
        lo, hi = col[j], col[j + 1]
        yh = y[j] + (lo - half) / (lo - hi) * dy if lo != hi else y[j]
        if radius - math.hypot(x[i], yh) < wall_margin:
            continue
        below = col[max(0, j - n_check):j + 1]
        if below.max() < 0.7 * phi_bulk:
            continue
        h[i] = yh
    return _longest_run(h)


def _longest_run(h: np.ndarray) -> np.ndarray:
    ok = np.isfinite(h)
    best, best_len, start = (0, 0), 0, None
    for i, flag in enumerate(np.append(ok, False)):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if i - start > best_len:
                best, best_len = (start, i), i - start
            start = None
    out = np.full_like(h, np.nan)
    out[best[0]:best[1]] = h[best[0]:best[1]]
    return out


def fit_line(x: np.ndarray, h: np.ndarray, lo: float, hi: float) -> tuple[float, float, int]:
    """Least-squares line h = a + b x over valid points with lo <= x <= hi: (a, b, n)."""
    sel = np.isfinite(h) & (x >= lo - 1e-9) & (x <= hi + 1e-9)
    n = int(sel.sum())
    if n < 3:
        return float("nan"), float("nan"), n
    b, a = np.polyfit(x[sel], h[sel], 1)
    return float(a), float(b), n


def slope_angle(slope: float) -> float:
    """Surface angle [deg] of a line of slope dh/dx: positive when it rises to the left."""
    return math.degrees(math.atan(-slope)) if np.isfinite(slope) else float("nan")


def classify_shape(delta_theta: float, threshold: float = SHAPE_THRESHOLD_DEG) -> str:
    """'concave' (inverted S, upper part steeper) if delta_theta > threshold [deg],
    'convex' if delta_theta < -threshold, 'flat' otherwise ('unknown' for NaN)."""
    if not np.isfinite(delta_theta):
        return "unknown"
    if delta_theta > threshold:
        return "concave"
    if delta_theta < -threshold:
        return "convex"
    return "flat"


@dataclass
class SurfaceAngles:
    """Angles [deg] and the fitted lines (intercept a [d], slope b, x-range [d])."""

    theta_top: float
    theta_bottom: float
    overall_angle: float
    x_a: float
    x_b: float
    fits: dict[str, tuple[float, float, float, float]]  # name -> (a, b, x_lo, x_hi)
    threshold: float = SHAPE_THRESHOLD_DEG

    @property
    def delta_theta(self) -> float:
        return self.theta_top - self.theta_bottom

    @property
    def shape(self) -> str:
        return classify_shape(self.delta_theta, self.threshold)


def surface_angles(x: np.ndarray, h: np.ndarray, threshold: float = SHAPE_THRESHOLD_DEG
                   ) -> SurfaceAngles:
    """theta_top, theta_bottom, overall angle of the surface h(x) (see module docstring)."""
    ok = np.isfinite(h)
    nan = float("nan")
    if ok.sum() < 6:
        return SurfaceAngles(nan, nan, nan, nan, nan, {}, threshold)
    x_a, x_b = float(x[ok].min()), float(x[ok].max())
    L = x_b - x_a
    ranges = {"top": (x_a, x_a + L / 3.0), "bottom": (x_b - L / 3.0, x_b),
              "overall": (x_a + 0.1 * L, x_b - 0.1 * L)}
    fits, angles = {}, {}
    for name, (lo, hi) in ranges.items():
        a, b, _ = fit_line(x, h, lo, hi)
        fits[name] = (a, b, lo, hi)
        angles[name] = slope_angle(b)
    return SurfaceAngles(angles["top"], angles["bottom"], angles["overall"], x_a, x_b, fits,
                         threshold)


@dataclass
class SlopeRegions:
    """The paper's upper and lower regions of constant slope: angles [deg], the break x_k
    [d], the trimmed range [x_lo, x_hi] and the hinge (a [d], b_top, b_bottom)."""

    theta_top: float
    theta_bottom: float
    x_break: float
    x_lo: float
    x_hi: float
    hinge: tuple[float, float, float]
    threshold: float = SHAPE_THRESHOLD_DEG

    @property
    def delta_theta(self) -> float:
        return self.theta_top - self.theta_bottom

    @property
    def shape(self) -> str:
        return classify_shape(self.delta_theta, self.threshold)

    def line(self, xq: np.ndarray) -> np.ndarray:
        """The fitted hinge at ``xq`` (NaN outside the trimmed range)."""
        a, b_top, b_bottom = self.hinge
        xq = np.asarray(xq, float)
        dx = xq - self.x_break
        out = a + b_top * np.minimum(dx, 0.0) + b_bottom * np.maximum(dx, 0.0)
        return np.where((xq >= self.x_lo - 1e-9) & (xq <= self.x_hi + 1e-9), out, np.nan)


def _hinge_candidates(xs: np.ndarray, min_region: float) -> np.ndarray:
    """Allowed breaks on a grid of a quarter column: each piece >= ``min_region`` of the span
    and >= MIN_REGION_COLUMNS columns."""
    x_lo, x_hi = float(xs.min()), float(xs.max())
    span = x_hi - x_lo
    step = float(np.median(np.diff(xs))) if xs.size > 1 else 1.0
    grid = np.arange(x_lo, x_hi + 1e-9, step / 4.0)
    n_top = (xs[None, :] < grid[:, None]).sum(axis=1)
    n_bottom = (xs[None, :] > grid[:, None]).sum(axis=1)
    ok = (np.minimum(n_top, n_bottom) >= MIN_REGION_COLUMNS) & \
        (np.minimum(grid - x_lo, x_hi - grid) >= min_region * span - 1e-9)
    return grid[ok]


def hinge_fits(xs: np.ndarray, hs: np.ndarray, breaks: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares hinges h = a + b_top min(x - x_k, 0) + b_bottom max(x - x_k, 0) for every
    break x_k and every profile: ``hs`` (n,) or (draws, n). Returns the coefficients
    (draws, breaks, 3) and the residual sums of squares (draws, breaks)."""
    hs = np.atleast_2d(hs)
    dx = xs[None, :] - breaks[:, None]  # (k, n)
    basis = np.stack([np.ones_like(dx), np.minimum(dx, 0.0), np.maximum(dx, 0.0)], axis=-1)
    pinv = np.linalg.pinv(basis)  # (k, 3, n)
    coef = np.einsum("kpn,dn->dkp", pinv, hs)
    resid = hs[:, None, :] - np.einsum("knp,dkp->dkn", basis, coef)
    return coef, np.einsum("dkn,dkn->dk", resid, resid)


def slope_regions(x: np.ndarray, h: np.ndarray, radius: float, shoulder: float = SHOULDER,
                  min_region: float = MIN_REGION, threshold: float = SHAPE_THRESHOLD_DEG
                  ) -> SlopeRegions:
    """The paper's theta_top and theta_bottom of the surface h(x) in a drum of ``radius``
    [d]: the wall shoulders cut, then a hinge with a free break (module docstring)."""
    return slope_regions_many(x, h, radius, None, shoulder, min_region, threshold)[0]


def slope_regions_many(x: np.ndarray, h: np.ndarray, radius: float,
                       draws: np.ndarray | None = None, shoulder: float = SHOULDER,
                       min_region: float = MIN_REGION, threshold: float = SHAPE_THRESHOLD_DEG
                       ) -> list[SlopeRegions]:
    """:func:`slope_regions` of ``h`` and, when given, of each row of ``draws`` (profiles on
    the same columns, e.g. h resampled within its errors), with the columns the shoulder
    rule keeps for ``h`` itself."""
    x, h = np.asarray(x, float), np.asarray(h, float)
    nan = float("nan")
    keep = np.isfinite(h)
    keep[keep] = radius - np.hypot(x[keep], h[keep]) >= shoulder
    profiles = h[None, :] if draws is None else np.vstack([h, np.asarray(draws, float)])
    xs = x[keep]
    blank = SlopeRegions(nan, nan, nan, nan, nan, (nan, nan, nan), threshold)
    if xs.size < 2 * MIN_REGION_COLUMNS:
        return [blank] * len(profiles)
    x_lo, x_hi = float(xs.min()), float(xs.max())
    breaks = _hinge_candidates(xs, min_region)
    if breaks.size == 0:
        return [blank] * len(profiles)
    coef, sse = hinge_fits(xs, profiles[:, keep], breaks)
    best = np.argmin(sse, axis=1)  # the first of equal minima: the uppermost break
    out = []
    for d, k in enumerate(best):
        a, b_top, b_bottom = (float(v) for v in coef[d, k])
        out.append(SlopeRegions(slope_angle(b_top), slope_angle(b_bottom), float(breaks[k]),
                                x_lo, x_hi, (a, b_top, b_bottom), threshold))
    return out


def local_angle(x: np.ndarray, h: np.ndarray, x0: float, half_width: float) -> float:
    """Surface angle [deg] fitted over [x0 - half_width, x0 + half_width] (e.g. above the
    vortex core, the paper's open symbols in Fig. 5b)."""
    if not np.isfinite(x0):
        return float("nan")
    _, b, _ = fit_line(x, h, x0 - half_width, x0 + half_width)
    return slope_angle(b)


def distance_to_surface(px: float, py: float, x: np.ndarray, h: np.ndarray) -> float:
    """Shortest distance [d] from the point (px, py) to the polyline through the valid
    surface points (x, h)."""
    ok = np.isfinite(h)
    if ok.sum() < 2 or not (np.isfinite(px) and np.isfinite(py)):
        return float("nan")
    xs, hs = x[ok], h[ok]
    ax, ay, bx, by = xs[:-1], hs[:-1], xs[1:], hs[1:]
    ex, ey = bx - ax, by - ay
    t = np.clip(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    return float(np.min(np.hypot(ax + t * ex - px, ay + t * ey - py)))


def extended_surface(x: np.ndarray, h: np.ndarray, angles: SurfaceAngles,
                     xq: np.ndarray) -> np.ndarray:
    """h at ``xq``: interpolated inside the surface, extended beyond its ends along the top
    (left) and bottom (right) fit lines, for classifying grains near the wall."""
    ok = np.isfinite(h)
    out = np.full(np.shape(xq), np.nan)
    if ok.sum() < 2:
        return out
    out = np.interp(xq, x[ok], h[ok])
    for name, side in (("top", xq < x[ok].min()), ("bottom", xq > x[ok].max())):
        a, b = angles.fits.get(name, (np.nan, np.nan, 0, 0))[:2]
        if np.isfinite(b):
            out = np.where(side, a + b * xq, out)
    return out


def surface_grains(x: np.ndarray, y: np.ndarray, xs: np.ndarray, hs: np.ndarray,
                   angles: SurfaceAngles, thickness: float = 1.5) -> np.ndarray:
    """True for grain centres within ``thickness`` [d] (measured normal to the surface) of the
    free surface or above it (Fig. 1's blue grains)."""
    hq = extended_surface(xs, hs, angles, np.asarray(x, float))
    ok = np.isfinite(hs)
    slope = np.interp(x, xs[ok], np.gradient(hs[ok], xs[ok])) if ok.sum() > 2 else 0.0
    return np.isfinite(hq) & (np.asarray(y) > hq - thickness * np.sqrt(1.0 + slope**2))
