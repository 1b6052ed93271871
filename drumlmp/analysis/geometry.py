"""Frames, grids and the coarse-grained fields shared by both data paths.

Conventions (used by every function of :mod:`drumlmp.analysis`):

* Units: lengths in grain diameters d, times in tau = sqrt(d/g), velocities in sqrt(gd),
  rates in 1/tau; the packing fraction is dimensionless.
* The drum axis is z, through x = y = 0. In the lab frame gravity is -y.
* Omega > 0 means the drum turns CLOCKWISE seen from +z (angular velocity vector -Omega z):
  the upper end of the free surface is on the left (x < 0) and grains at the surface flow
  toward +x, as in the paper's figures. Surface angles are positive for this sense.
* Drum frame (``frame = "drum"`` in drum.json, rotation by gravity): at time t = step*dt
  (t = 0 when rotation starts, at step 0) the drum angle is beta = -Omega t and
  r_lab = R(beta) r_drum, v_lab = R(beta) v_drum + (Omega y_lab, -Omega x_lab), with R the
  counter-clockwise rotation matrix. ``frame = "lab"``: no transform.
* Tangential velocity v_theta is the component along the counter-clockwise unit vector
  e_theta = (-y, x)/r: the solid-body rotation of the drum is v_theta = -Omega r (negative),
  the downhill surface flow is positive (paper Eq. 7 sign convention).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

SPHERE = math.pi / 6.0  # volume of a sphere of diameter 1 [d^3]


def drum_to_lab(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray, t: float,
                omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Drum-frame positions [d] and velocities [sqrt(gd)] at time t [tau] to the lab frame.

    beta = -omega t; r_lab = R(beta) r_drum; v_lab = R(beta) v_drum + (omega y_lab,
    -omega x_lab). Computed in float64 whatever the input precision.
    """
    beta = -omega * t
    c, s = math.cos(beta), math.sin(beta)
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    vx, vy = np.asarray(vx, np.float64), np.asarray(vy, np.float64)
    xl = c * x - s * y
    yl = s * x + c * y
    vxl = c * vx - s * vy + omega * yl
    vyl = s * vx + c * vy - omega * xl
    return xl, yl, vxl, vyl


def lab_to_drum(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray, t: float,
                omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`drum_to_lab` (lab positions [d] and velocities [sqrt(gd)] at t)."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    ux = np.asarray(vx, np.float64) - omega * y
    uy = np.asarray(vy, np.float64) + omega * x
    beta = -omega * t
    c, s = math.cos(beta), math.sin(beta)
    return c * x + s * y, -s * x + c * y, c * ux + s * uy, -s * ux + c * uy


@dataclass(frozen=True)
class Grid:
    """A regular lab-frame grid in the x-y plane, averaged over the whole depth along z.

    Cell (ix, iy) spans [xlo + ix*dx, xlo + (ix+1)*dx) x [ylo + iy*dy, ...); arrays of cell
    values have shape (ny, nx) (row = y). ``depth`` [d] is the axial extent averaged over, so a
    cell's volume is dx*dy*depth [d^3]. The in-situ averages use chunk id 1 + ix + nx*iy.
    """

    xlo: float
    ylo: float
    dx: float
    dy: float
    nx: int
    ny: int
    depth: float

    @classmethod
    def square(cls, xlo: float, ylo: float, bin: float, nx: int, ny: int, depth: float
               ) -> Grid:
        return cls(float(xlo), float(ylo), float(bin), float(bin), int(nx), int(ny),
                   float(depth))

    @classmethod
    def for_drum(cls, radius: float, width: float, bin: float = 1.0) -> Grid:
        """The grid the renderer uses for in-situ averages: nx = ceil(2(R+1)/bin), centred."""
        nx = int(math.ceil(2.0 * (radius + 1.0) / bin))
        half = nx * bin / 2.0
        return cls.square(-half, -half, bin, nx, nx, width)

    def refined_y(self, factor: int) -> Grid:
        """The same columns with each row split into ``factor`` sub-rows."""
        return Grid(self.xlo, self.ylo, self.dx, self.dy / factor, self.nx, self.ny * factor,
                    self.depth)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    @property
    def ncells(self) -> int:
        return self.nx * self.ny

    @property
    def cell_volume(self) -> float:
        return self.dx * self.dy * self.depth

    @property
    def xc(self) -> np.ndarray:
        """Cell-centre x [d], shape (nx,)."""
        return self.xlo + (np.arange(self.nx) + 0.5) * self.dx

    @property
    def yc(self) -> np.ndarray:
        """Cell-centre y [d], shape (ny,)."""
        return self.ylo + (np.arange(self.ny) + 0.5) * self.dy

    def centers(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates as two (ny, nx) arrays X, Y [d]."""
        return np.meshgrid(self.xc, self.yc)

    def cell_index(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Flat cell index ix + nx*iy of each point, -1 outside the grid."""
        ix = np.floor((np.asarray(x, np.float64) - self.xlo) / self.dx).astype(np.int64)
        iy = np.floor((np.asarray(y, np.float64) - self.ylo) / self.dy).astype(np.int64)
        inside = (ix >= 0) & (ix < self.nx) & (iy >= 0) & (iy < self.ny)
        return np.where(inside, ix + self.nx * iy, -1)

    def as_dict(self) -> dict:
        return {"xlo": self.xlo, "ylo": self.ylo, "dx": self.dx, "dy": self.dy,
                "nx": self.nx, "ny": self.ny, "depth": self.depth}


@dataclass
class FieldBlocks:
    """Sums over grain-samples on a grid, kept per block of consecutive samples.

    For block b and cell c: ``samples[b]`` frames (or averaging intervals) summed,
    ``count[b, c]`` grain-samples, ``volume[b, c]`` sum of grain volumes pi/6 d^3 [d^3],
    ``px[b, c]``, ``py[b, c]`` sums of lab velocities [sqrt(gd)]. Memory is fixed by the number
    of blocks, not by the number of frames. Means over all blocks or over all blocks but one
    (jackknife) come from :meth:`mean` and :meth:`leave_one_out`.
    """

    grid: Grid
    nblocks: int
    samples: np.ndarray = field(init=False)
    count: np.ndarray = field(init=False)
    volume: np.ndarray = field(init=False)
    px: np.ndarray = field(init=False)
    py: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        shape = (self.nblocks, self.grid.ncells)
        self.samples = np.zeros(self.nblocks)
        self.count = np.zeros(shape)
        self.volume = np.zeros(shape)
        self.px = np.zeros(shape)
        self.py = np.zeros(shape)

    def add_frame(self, block: int, x: np.ndarray, y: np.ndarray, vx: np.ndarray | None,
                  vy: np.ndarray | None, d3: np.ndarray | float = 1.0) -> None:
        """Bin one frame of lab positions [d], velocities [sqrt(gd)] and cubed diameters."""
        n = self.grid.ncells
        idx = self.grid.cell_index(x, y)
        keep = idx >= 0
        idx = idx[keep]
        self.samples[block] += 1.0
        self.count[block] += np.bincount(idx, minlength=n)
        w = SPHERE * (np.broadcast_to(d3, np.shape(x))[keep])
        self.volume[block] += np.bincount(idx, weights=w, minlength=n)
        if vx is not None and vy is not None:
            self.px[block] += np.bincount(idx, weights=np.asarray(vx)[keep], minlength=n)
            self.py[block] += np.bincount(idx, weights=np.asarray(vy)[keep], minlength=n)

    def add_means(self, block: int, ncount: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                  d3_mean: float) -> None:
        """Add one averaging interval given as per-cell means (the in-situ chunk averages):
        mean grains per sample ``ncount``, mean lab velocity ``vx``, ``vy`` [sqrt(gd)]."""
        self.samples[block] += 1.0
        self.count[block] += ncount
        self.volume[block] += ncount * SPHERE * d3_mean
        self.px[block] += ncount * vx
        self.py[block] += ncount * vy

    def used_blocks(self) -> np.ndarray:
        return np.flatnonzero(self.samples > 0)

    def mean(self, drop: int | None = None, only: int | None = None) -> MeanField:
        """Mean field over all blocks (or all but block ``drop``, or block ``only``)."""
        sel = np.ones(self.nblocks, bool)
        if only is not None:
            sel[:] = False
            sel[only] = True
        sel &= self.samples > 0
        if drop is not None:
            sel[drop] = False
        samples = self.samples[sel].sum()
        count = self.count[sel].sum(axis=0)
        vol = self.volume[sel].sum(axis=0)
        px = self.px[sel].sum(axis=0)
        py = self.py[sel].sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            vx = np.where(count > 0, px / count, np.nan)
            vy = np.where(count > 0, py / count, np.nan)
        shape = self.grid.shape
        phi = vol / (max(samples, 1e-300) * self.grid.cell_volume)
        return MeanField(self.grid, phi.reshape(shape), vx.reshape(shape), vy.reshape(shape),
                         (count / max(samples, 1e-300)).reshape(shape), count.reshape(shape),
                         float(samples))

    def leave_one_out(self) -> list[MeanField]:
        """Jackknife fields, one per used block (empty when fewer than two blocks)."""
        used = self.used_blocks()
        if len(used) < 2:
            return []
        return [self.mean(drop=int(b)) for b in used]


@dataclass
class MeanField:
    """Time-averaged coarse-grained lab-frame fields on a grid, arrays of shape (ny, nx).

    ``phi`` packing fraction; ``vx``, ``vy`` mean lab velocity of the grains in the cell
    [sqrt(gd)] (NaN in empty cells); ``occupancy`` mean number of grain centres per sample;
    ``count`` total grain-samples; ``samples`` number of frames (or averaging intervals).
    """

    grid: Grid
    phi: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    occupancy: np.ndarray
    count: np.ndarray
    samples: float

    @property
    def speed(self) -> np.ndarray:
        return np.hypot(self.vx, self.vy)

    @property
    def jx(self) -> np.ndarray:
        """Volume flux density phi*vx [sqrt(gd)] (0 in empty cells)."""
        return np.where(self.count > 0, self.phi * np.nan_to_num(self.vx), 0.0)

    @property
    def jy(self) -> np.ndarray:
        return np.where(self.count > 0, self.phi * np.nan_to_num(self.vy), 0.0)


def jackknife_error(full: float, parts: list[float] | np.ndarray) -> float:
    """Jackknife standard error from leave-one-block-out estimates (NaN if < 2 finite)."""
    a = np.asarray(parts, dtype=float)
    a = a[np.isfinite(a)]
    n = a.size
    if n < 2 or not np.isfinite(full):
        return float("nan")
    return float(np.sqrt((n - 1) / n * np.sum((a - a.mean()) ** 2)))


def jackknife_field_error(parts: list[np.ndarray]) -> np.ndarray:
    """Per-element jackknife standard error of leave-one-out arrays (NaN where < 2 finite)."""
    if len(parts) < 2:
        return np.full_like(np.asarray(parts[0] if parts else np.zeros(0), float), np.nan)
    a = np.stack([np.asarray(p, float) for p in parts])
    ok = np.isfinite(a)
    n = ok.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(ok, a, 0.0).sum(axis=0) / n
        var = np.where(ok, (a - mean) ** 2, 0.0).sum(axis=0) * (n - 1) / n
    return np.where(n >= 2, np.sqrt(var), np.nan)


def bilinear(grid: Grid, values: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of cell-centre ``values`` (ny, nx) at points (x, y) [d].

    Points outside the span of cell centres are clamped to the edge cells.
    """
    fx = (np.asarray(x, float) - grid.xlo) / grid.dx - 0.5
    fy = (np.asarray(y, float) - grid.ylo) / grid.dy - 0.5
    fx = np.clip(fx, 0.0, grid.nx - 1.0)
    fy = np.clip(fy, 0.0, grid.ny - 1.0)
    i0 = np.minimum(np.floor(fx).astype(int), grid.nx - 2)
    j0 = np.minimum(np.floor(fy).astype(int), grid.ny - 2)
    tx, ty = fx - i0, fy - j0
    v = values
    return ((1 - tx) * (1 - ty) * v[j0, i0] + tx * (1 - ty) * v[j0, i0 + 1]
            + (1 - tx) * ty * v[j0 + 1, i0] + tx * ty * v[j0 + 1, i0 + 1])
