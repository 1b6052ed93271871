"""Velocity-field observables (paper Figs. 4-6, Eqs. 6-8). Pure numpy on plain arrays.

Conventions: see :mod:`drumlmp.analysis.geometry` (lengths d, velocities sqrt(gd), clockwise
drum, v_theta along the counter-clockwise tangent so that solid-body rotation is -Omega r).

Definitions
-----------
Vortex core
    The cell of smallest lab-frame speed |v| among the cells inside the bed: phi >= 0.5
    phi_bulk, centre at least 1 d below the free surface h(x) and at least 2 d inside the
    wall, below the middle 60 % of the surface's x-range (this keeps the search away from the
    slow corners where the surface meets the wall, which compete in slow or unsteady flows).
    The position is refined to the stagnation point
    v = 0 of a least-squares linear fit of (vx, vy) over the 3x3 neighbouring bed cells
    (the minimum of the fitted |v| within that cell). Depth delta = shortest
    distance from the core to the free surface; delta/R is Fig. 5a.
Radial line (Fig. 6)
    From the drum axis (r = 0) through the core (r = R_v) to the wall (r = R), sampled every
    quarter cell. phi and the flux density j = phi v are interpolated bilinearly between cell
    centres; v_theta = j.e_theta / phi where phi > 0.05. v_solid = -Omega r; the inset of
    Fig. 6 is dv = v_theta - v_solid = v_theta + Omega r. r_s is where the line crosses the
    free surface (0 if the axis is inside the bed).
Mass-flux balance (Eqs. 6-7)
    mass_flux_down = integral_0^{R_v} phi v_theta dr (> 0, carried down the slope),
    mass_flux_up = integral_{R_v}^R phi v_theta dr (< 0, carried up by the drum), both in
    d sqrt(gd) = d^2/tau (solid volume per unit time per unit axial length of the drum).
    mass_flux_imbalance = (down + up) / ((down - up)/2): the net flux
    over the mean of the two magnitudes (0 in steady state).
Continuity check (for runs that are not steady)
    The line splits the bed into two parts; the counter-clockwise one (polar angles between
    the line and the opposite ray, which is in the air for a bed below the axis) gains solid
    volume at the rate mass_flux_down + mass_flux_up. ``mass_rate_ccw`` is that rate measured
    directly (dumps: (M(t_last) - M(t_first))/(t_last - t_first) from the grains of the first
    and last frame; averages: least-squares slope of M over the blocks), per unit axial length
    [d sqrt(gd)]; ``mass_continuity_residual`` = (down + up - mass_rate_ccw) / ((down - up)/2).
    It is ~0 for any run (a check of the flux integrals), while the imbalance is ~0 only in a
    steady state.
Flowing layer thickness
    From the surface point r_s along the line to the first r beyond the core where the grains
    move with the drum again: |dv| < 0.1 Omega R (dv smoothed over one cell).
Surface plug thickness w (Fig. 5b)
    Shear rate gamma(r) = |d v_theta / dr| along the line (smoothed over one cell). w is the
    depth s = r - r_s from the surface down to the first point where gamma reaches 0.25 of its
    maximum over the flowing layer [r_s, r_s + thickness]: the top layer moving as a plug.
    Solid-body rotation contributes only Omega to gamma, small against the maximum.
    The plug may start up to one grain diameter (``PLUG_SKIN``) below r_s: over the first
    grain layer the packing rises from half its bulk value and the few grains bouncing on a
    plug move slower than it, so the shear rate there can exceed the limit although the bed
    below moves as one body (the R = 60 d wall-frame probe at A' = 0.0845: gamma 0.07-0.09
    /tau in the top 0.75 d, 0.005-0.02 /tau from 1 to 4 d below r_s, maximum 0.18 /tau). w is
    still measured from r_s. Where the shear rate stays at or above the limit through that
    first grain layer (every committed R = 24 d bed, A = 0 or not) w is 0.
Weak-shear surface layer w_shear (``plug_w_shear``)
    The same depth with half the maximum (``PLUG_SHEAR_FRACTION``): the surface layer whose
    shear rate stays below 0.5 of the maximum, a plug that shears weakly rather than not at
    all. Why 0.5: the half maximum is the usual width of a peaked profile, and it lies well
    above the shear rate's own error: differentiated over one cell from v_theta (jackknife
    error 0.02-0.03 sqrt(gd) near the surface in the committed profiles), gamma is uncertain
    by about 0.03-0.04 /tau, 15-20 % of its maximum (0.2-0.33 /tau); 0.25 of the maximum is
    1.3-2 such errors above zero shear, 0.5 of it 2.5-4. Without any plug the half-filled
    surface cells lower gamma in the first half cell: a synthetic bed sheared uniformly up to
    the surface reads w_shear = 0.2 d on 0.5 d cells (tests/test_plug_shear.py).
Eq. 8
    w = A (e - 1) / (e sigma sin theta), A [mgd], sigma [d]. ``plug_w_eq8`` uses the local
    angle above the core, ``theta_local`` (fitted over a third of the chord centred where the
    line axis-core crosses the surface: the paper's open symbols in Fig. 5b);
    ``plug_w_eq8_overall`` the overall angle (closed symbols).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drumlmp.analysis.geometry import Grid, MeanField, bilinear

CORE_MIN_PHI = 0.5  # of phi_bulk
CORE_SURFACE_MARGIN = 1.0  # d below the free surface
CORE_WALL_MARGIN = 2.0  # d inside the wall
CORE_CHORD_FRACTION = 0.6  # the core is searched below the middle 60 % of the surface
FLOW_FRACTION = 0.1  # of Omega R: the flowing layer ends where |dv| drops below this
PLUG_FRACTION = 0.25  # of the largest shear rate: the plug ends where the shear reaches this
PLUG_SHEAR_FRACTION = 0.5  # ... and the weak-shear layer (plug_w_shear) where it reaches this
PLUG_SKIN = 1.0  # d below r_s within which the plug may start (module docstring)
MIN_PHI_VELOCITY = 0.05


@dataclass
class Core:
    """Vortex core [d]; ``ix``, ``iy`` the cell of smallest speed; NaN when not found."""

    x: float
    y: float
    ix: int = -1
    iy: int = -1
    speed: float = float("nan")

    @property
    def found(self) -> bool:
        return bool(np.isfinite(self.x) and np.isfinite(self.y))

    @property
    def r(self) -> float:
        return math.hypot(self.x, self.y)


def bed_mask(field: MeanField, xs: np.ndarray, hs: np.ndarray, phi_bulk: float,
             radius: float, min_phi: float = CORE_MIN_PHI,
             surface_margin: float = CORE_SURFACE_MARGIN,
             wall_margin: float = CORE_WALL_MARGIN,
             chord_fraction: float = CORE_CHORD_FRACTION) -> np.ndarray:
    """Cells inside the bed where the vortex core may be (see module docstring)."""
    X, Y = field.grid.centers()
    ok = np.isfinite(hs)
    if ok.sum() < 2 or not np.isfinite(phi_bulk):
        return np.zeros(field.grid.shape, bool)
    hx = np.interp(X, xs[ok], hs[ok], left=np.nan, right=np.nan)
    x_a, x_b = xs[ok].min(), xs[ok].max()
    margin = 0.5 * (1.0 - chord_fraction) * (x_b - x_a)
    with np.errstate(invalid="ignore"):
        return ((field.phi >= min_phi * phi_bulk) & np.isfinite(field.vx)
                & (Y <= hx - surface_margin) & (np.hypot(X, Y) <= radius - wall_margin)
                & (X >= x_a + margin) & (X <= x_b - margin))


def find_core(field: MeanField, mask: np.ndarray) -> Core:
    """Point of smallest lab-frame speed in ``mask``, refined to the stagnation point of a
    local linear fit of the velocity (see module docstring)."""
    if not mask.any():
        return Core(float("nan"), float("nan"))
    speed = np.where(mask, field.speed, np.inf)
    iy, ix = np.unravel_index(int(np.argmin(speed)), speed.shape)
    g = field.grid
    x0, y0 = g.xc[ix], g.yc[iy]
    core = Core(float(x0), float(y0), int(ix), int(iy), float(speed[iy, ix]))
    j_lo, j_hi = max(iy - 1, 0), min(iy + 2, g.ny)
    i_lo, i_hi = max(ix - 1, 0), min(ix + 2, g.nx)
    sub = mask[j_lo:j_hi, i_lo:i_hi]
    if sub.sum() < 4:
        return core
    X, Y = g.centers()
    dx = (X[j_lo:j_hi, i_lo:i_hi] - x0)[sub]
    dy = (Y[j_lo:j_hi, i_lo:i_hi] - y0)[sub]
    M = np.column_stack([np.ones_like(dx), dx, dy])
    if np.linalg.matrix_rank(M) < 3:
        return core
    cx, *_ = np.linalg.lstsq(M, field.vx[j_lo:j_hi, i_lo:i_hi][sub], rcond=None)
    cy, *_ = np.linalg.lstsq(M, field.vy[j_lo:j_hi, i_lo:i_hi][sub], rcond=None)
    J = np.array([[cx[1], cx[2]], [cy[1], cy[2]]])
    a = np.array([cx[0], cy[0]])
    # minimise |a + J s|^2 over the cell, |s_x| <= dx/2, |s_y| <= dy/2 (a tiny
    # penalty on |s| picks the point nearest the cell centre if the zero set is a line)
    sx, sy = np.meshgrid(np.linspace(-g.dx / 2, g.dx / 2, 41),
                         np.linspace(-g.dy / 2, g.dy / 2, 41))
    ux = a[0] + J[0, 0] * sx + J[0, 1] * sy
    uy = a[1] + J[1, 0] * sx + J[1, 1] * sy
    lam = 1e-6 * float(np.sum(J * J))
    cost = ux * ux + uy * uy + lam * (sx * sx + sy * sy)
    k = np.unravel_index(int(np.argmin(cost)), cost.shape)
    if np.isfinite(cost[k]):
        core.x, core.y = float(x0 + sx[k]), float(y0 + sy[k])
    return core


@dataclass
class RadialProfile:
    """Samples along the line from the axis through the core (all arrays of shape (n,)).

    r [d]; phi; v_theta, v_solid = -Omega r, dv = v_theta - v_solid [sqrt(gd)]; j_theta =
    phi v_theta [sqrt(gd)]; shear = |d v_theta/dr| [1/tau]; direction (ux, uy); r_s surface
    crossing, r_v core radius [d].
    """

    r: np.ndarray
    phi: np.ndarray
    v_theta: np.ndarray
    v_solid: np.ndarray
    dv: np.ndarray
    j_theta: np.ndarray
    shear: np.ndarray
    ux: float
    uy: float
    r_s: float
    r_v: float

    def as_columns(self) -> dict[str, np.ndarray]:
        s = np.where(self.r >= self.r_s, self.r - self.r_s, np.nan)
        return {"r": self.r, "depth": s, "x": self.r * self.ux, "y": self.r * self.uy,
                "phi": self.phi, "v_theta": self.v_theta, "v_solid": self.v_solid,
                "dv": self.dv, "j_theta": self.j_theta, "shear_rate": self.shear}


def _smooth(a: np.ndarray, n: int) -> np.ndarray:
    """Moving average over n samples, NaN-aware (NaN where no finite sample in the window)."""
    if n <= 1:
        return a
    ok = np.isfinite(a)
    k = np.ones(n)
    num = np.convolve(np.where(ok, a, 0.0), k, mode="same")
    den = np.convolve(ok.astype(float), k, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok & (den > 0), num / den, np.nan)


def radial_profile(field: MeanField, core: Core, radius: float, omega: float,
                   xs: np.ndarray, hs: np.ndarray) -> RadialProfile:
    """v_theta(r) and friends along the line from the axis through ``core``."""
    g: Grid = field.grid
    step = min(g.dx, g.dy) / 4.0
    r = np.arange(0.0, radius + 0.5 * step, step)
    if not core.found or core.r < 1e-9:
        nan = np.full_like(r, np.nan)
        return RadialProfile(r, nan, nan, -omega * r, nan, nan, nan, float("nan"),
                             float("nan"), float("nan"), float("nan"))
    ux, uy = core.x / core.r, core.y / core.r
    px, py = r * ux, r * uy
    phi = np.maximum(bilinear(g, field.phi, px, py), 0.0)
    jx, jy = bilinear(g, field.jx, px, py), bilinear(g, field.jy, px, py)
    tx, ty = -uy, ux  # counter-clockwise tangent
    j_theta = jx * tx + jy * ty
    with np.errstate(invalid="ignore", divide="ignore"):
        v_theta = np.where(phi > MIN_PHI_VELOCITY, j_theta / phi, np.nan)
    v_solid = -omega * r
    n_smooth = max(1, int(round(min(g.dx, g.dy) / step)))
    v_s = _smooth(v_theta, n_smooth)
    shear = np.abs(np.gradient(v_s, step)) if r.size > 2 else np.full_like(r, np.nan)
    shear = _smooth(shear, n_smooth)
    r_s = surface_crossing(px, py, r, xs, hs)
    return RadialProfile(r, phi, v_theta, v_solid, v_s - v_solid, j_theta, shear, ux, uy,
                         r_s, core.r)


def surface_crossing(px: np.ndarray, py: np.ndarray, r: np.ndarray, xs: np.ndarray,
                     hs: np.ndarray) -> float:
    """First r where the line (px, py)(r) goes from above to below the surface h(x)."""
    ok = np.isfinite(hs)
    if ok.sum() < 2:
        return float("nan")
    hq = np.interp(px, xs[ok], hs[ok], left=np.nan, right=np.nan)
    g = py - hq
    if np.isfinite(g[0]) and g[0] < 0:
        return 0.0
    for k in range(len(r) - 1):
        if np.isfinite(g[k]) and np.isfinite(g[k + 1]) and g[k] >= 0 > g[k + 1]:
            return float(r[k] + g[k] / (g[k] - g[k + 1]) * (r[k + 1] - r[k]))
    return float("nan")


def mass_fluxes(prof: RadialProfile, radius: float) -> tuple[float, float, float]:
    """(down, up, imbalance) of Eq. 7 along the line [d sqrt(gd)]; see module docstring."""
    nan = float("nan")
    if not np.isfinite(prof.r_v):
        return nan, nan, nan
    r, j = prof.r, np.nan_to_num(prof.j_theta)
    jv = float(np.interp(prof.r_v, r, j))
    lo = r < prof.r_v
    hi = (r > prof.r_v) & (r <= radius)
    rd, jd = np.append(r[lo], prof.r_v), np.append(j[lo], jv)
    ru, ju = np.insert(r[hi], 0, prof.r_v), np.insert(j[hi], 0, jv)
    down = _trapezoid(jd, rd)
    up = _trapezoid(ju, ru)
    scale = (down - up) / 2.0
    return down, up, (down + up) / scale if scale > 0 else nan


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))) if len(x) > 1 else 0.0


def flowing_layer(prof: RadialProfile, omega: float, radius: float,
                  fraction: float = FLOW_FRACTION) -> tuple[float, float]:
    """(thickness [d], r_f [d]): from r_s to the first r > R_v with |dv| < fraction Omega R.
    Without such a point the layer reaches the wall (r_f = R)."""
    nan = float("nan")
    if not (np.isfinite(prof.r_v) and np.isfinite(prof.r_s)) or omega <= 0:
        return nan, nan
    limit = fraction * omega * radius
    r, dv = prof.r, np.abs(prof.dv)
    sel = np.flatnonzero((r > prof.r_v) & np.isfinite(dv))
    for a, b in zip(sel[:-1], sel[1:], strict=True):
        if dv[a] >= limit > dv[b]:
            r_f = r[a] + (dv[a] - limit) / (dv[a] - dv[b]) * (r[b] - r[a])
            return float(r_f - prof.r_s), float(r_f)
    if sel.size and dv[sel[0]] < limit:
        return float(r[sel[0]] - prof.r_s), float(r[sel[0]])
    return float(radius - prof.r_s), float(radius)


def plug_thickness(prof: RadialProfile, r_f: float, fraction: float = PLUG_FRACTION
                   ) -> tuple[float, float]:
    """(w [d], largest shear rate [1/tau]): depth below r_s over which the shear rate stays
    below ``fraction`` of its maximum in the flowing layer [r_s, r_f], the layer starting
    within ``PLUG_SKIN`` of r_s (0 when the shear rate is at or above the limit all through
    that skin)."""
    nan = float("nan")
    if not (np.isfinite(prof.r_s) and np.isfinite(r_f)):
        return nan, nan
    r, g = prof.r, prof.shear
    sel = np.flatnonzero((r >= prof.r_s) & (r <= r_f) & np.isfinite(g))
    if sel.size < 3:
        return nan, nan
    gmax = float(np.max(g[sel]))
    limit = fraction * gmax
    below = sel[g[sel] < limit]
    if not below.size or r[below[0]] > prof.r_s + PLUG_SKIN:
        return 0.0, gmax
    sel = sel[sel >= below[0]]
    for a, b in zip(sel[:-1], sel[1:], strict=True):
        if g[a] < limit <= g[b]:
            rc = r[a] + (limit - g[a]) / (g[b] - g[a]) * (r[b] - r[a])
            return float(rc - prof.r_s), gmax
    return nan, gmax


def plug_thickness_shear(prof: RadialProfile, r_f: float,
                         fraction: float = PLUG_SHEAR_FRACTION) -> float:
    """w_shear [d]: depth below r_s over which the shear rate stays below ``fraction`` (0.5)
    of its maximum in the flowing layer [r_s, r_f] (module docstring); NaN when undefined."""
    return plug_thickness(prof, r_f, fraction)[0]


def plug_eq8(A: float, sigma: float, theta_deg: float) -> float:
    """Eq. 8: surface plug thickness w = A (e - 1)/(e sigma sin theta) [d]; A [mgd], sigma [d],
    theta [deg]."""
    s = math.sin(math.radians(theta_deg)) if np.isfinite(theta_deg) else float("nan")
    if not np.isfinite(s) or s <= 0 or sigma <= 0:
        return float("nan")
    return A * (math.e - 1.0) / (math.e * sigma * s)


def ccw_side_volume(hist: np.ndarray, line_angle: float, width: float) -> float:
    """Solid volume per unit axial length [d^2] in the half-plane counter-clockwise of the ray
    at polar angle ``line_angle`` [rad], from a histogram of grain volume [d^3] over equal
    lab polar-angle bins spanning [-pi, pi)."""
    n = len(hist)
    centers = -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n
    rel = np.mod(centers - line_angle, 2 * np.pi)
    return float(np.sum(hist[(rel > 0) & (rel < np.pi)])) / width


def ccw_side_volume_field(field: MeanField, line_angle: float) -> float:
    """The same from a packing field: sum of phi dx dy over cells whose centre is
    counter-clockwise of the ray [d^2]."""
    X, Y = field.grid.centers()
    rel = np.mod(np.arctan2(Y, X) - line_angle, 2 * np.pi)
    sel = (rel > 0) & (rel < np.pi)
    return float(np.sum(field.phi[sel])) * field.grid.dx * field.grid.dy


def continuity(down: float, up: float, rate: float) -> float:
    """(down + up - rate) / ((down - up)/2): ~0 whenever the flux integrals are right."""
    scale = (down - up) / 2.0
    if not (np.isfinite(scale) and np.isfinite(rate)) or scale <= 0:
        return float("nan")
    return (down + up - rate) / scale
