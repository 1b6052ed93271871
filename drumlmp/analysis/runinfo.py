"""A run directory as the analysis sees it: drum.json (:class:`RunInfo`, checked) and the
coarse-grained fields read from it (:class:`DataSet`, filled by :mod:`.dumps` or
:mod:`.averages`).

Lengths in d, times in tau, rates in 1/tau; conventions: :mod:`drumlmp.analysis.geometry`.
Every problem with an input file raises :class:`drumlmp.errors.DrumlmpError` with one line
naming the file.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis.geometry import FieldBlocks, Grid
from drumlmp.errors import DrumlmpError


@dataclass
class RunInfo:
    """What drum.json says about a run (lengths d, times tau, rates 1/tau)."""

    run_dir: Path
    radius: float
    width: float
    omega: float
    frame: str
    box: list[list[float]]
    dt: float
    n_grains: int
    cohesion_A: float
    cohesion_sigma: float
    production_start_step: int
    production_end_step: int
    dump_file: str | None
    dump_interval_steps: int | None
    averages_file: str | None
    averages_grid: dict | None
    raw: dict = field(default_factory=dict)
    d3_mean: float = 1.0  # <d^3> of the grains [d^3]
    # samples per averaging interval (drum.json's average_samples; None: not recorded)
    average_samples: int | None = None

    @property
    def dump_path(self) -> Path | None:
        return self.run_dir / self.dump_file if self.dump_file else None

    @property
    def averages_path(self) -> Path | None:
        return self.run_dir / self.averages_file if self.averages_file else None

    def default_grid(self) -> Grid:
        """The in-situ averages' grid when there is one, else the renderer's 1 d grid."""
        g = self.averages_grid
        if g:
            return Grid.square(g["xlo"], g["ylo"], g["bin"], g["nx"], g["ny"], g["depth"])
        return Grid.for_drum(self.radius, self.width, 1.0)

    def run_status(self) -> str | None:
        """run.json's status, None when it is missing or unreadable (not needed to analyse)."""
        try:
            meta = rundir.RunMeta.load_if_exists(self.run_dir)
        except DrumlmpError:
            return None
        return meta.status if meta is not None else None


def load_run_info(run_dir: Path) -> RunInfo:
    """Read and check ``run_dir/drum.json`` (through :class:`drumlmp.rundir.DrumInfo`, plus
    what the analysis needs beyond its types: finite positive lengths and time step, a finite
    Omega >= 0, a 3 x 2 box, consistent production steps and a complete averages grid)."""
    run_dir = Path(run_dir)
    path = run_dir / rundir.INFO
    if not run_dir.is_dir():
        raise DrumlmpError(f"run directory {run_dir}: no such directory")
    if not path.exists():
        raise DrumlmpError(f"{path}: missing (not a drumlmp run directory?)")
    raw = rundir.read_json(path)
    _check_numbers(raw, path)
    drum = rundir.DrumInfo.from_dict(raw, str(path))
    _check_shape(drum, path)
    rundir.RunMeta.load_if_exists(run_dir)  # the other state files: damaged ones are named
    rundir.SteadyStop.load_if_exists(run_dir)
    raw = dict(raw)
    if raw.get("equilibrate") is None:
        raw.pop("equilibrate", None)  # the pipeline reads it as a dict when present
    info = RunInfo(
        run_dir=run_dir, radius=drum.radius, width=drum.width, omega=drum.omega,
        frame=drum.frame, box=drum.box, dt=drum.dt, n_grains=drum.n_grains,
        cohesion_A=drum.cohesion_A,
        cohesion_sigma=drum.cohesion_sigma if drum.cohesion_sigma is not None else 0.01,
        production_start_step=drum.production_start_step,
        production_end_step=drum.production_end_step,
        dump_file=drum.dump_file, dump_interval_steps=drum.dump_interval_steps,
        averages_file=drum.averages_file, averages_grid=drum.averages_grid, raw=raw,
        average_samples=drum.average_samples)
    info.d3_mean = (drum.grain_d3_mean if drum.grain_d3_mean is not None
                    else _mean_cubed_diameter(run_dir))
    return info


POSITIVE = ("radius", "width", "dt", "grain_d3_mean")  # finite and > 0
NON_NEGATIVE = ("omega", "cohesion_A")  # finite and >= 0
GRID_KEYS = ("xlo", "ylo", "bin", "nx", "ny", "depth")


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _bad(path: Path, key: str, value, problem: str) -> DrumlmpError:
    return DrumlmpError(f"{path}: {key} = {rundir.one_line(repr(value))[:80]} {problem}")


def _check_numbers(raw, path: Path) -> None:
    """The values the analysis divides by or turns with: a number that is NaN, infinite, zero
    or negative is named here (a wrong type or a missing key is DrumInfo's message)."""
    if not isinstance(raw, dict):
        return
    for key in (*POSITIVE, *NON_NEGATIVE, "cohesion_sigma"):
        value = raw.get(key)
        if not _is_number(value):
            continue
        if not math.isfinite(value):
            raise _bad(path, key, value, "is not a finite number")
        if key in NON_NEGATIVE and value < 0:
            raise _bad(path, key, value, "is negative")
        if key not in NON_NEGATIVE and value <= 0:
            raise _bad(path, key, value, "must be > 0")


def _check_shape(drum: rundir.DrumInfo, path: Path) -> None:
    """What the analysis reads beyond the record's types."""
    box = drum.box
    if (box is None or len(box) != 3 or any(len(b) != 2 for b in box)
            or not all(math.isfinite(v) for b in box for v in b)
            or any(b[0] >= b[1] for b in box)):
        raise _bad(path, "box", box, "is not [[xlo, xhi], [ylo, yhi], [zlo, zhi]] with finite "
                   "lo < hi")
    if drum.n_grains < 1:
        raise _bad(path, "n_grains", drum.n_grains, "must be at least 1")
    if not 0 <= drum.production_start_step <= drum.production_end_step:
        raise DrumlmpError(f"{path}: production steps {drum.production_start_step}.."
                           f"{drum.production_end_step} are not 0 <= start <= end")
    if drum.dump_interval_steps is not None and drum.dump_interval_steps < 1:
        raise _bad(path, "dump_interval_steps", drum.dump_interval_steps, "must be at least 1")
    grid = drum.averages_grid
    if grid is not None:
        missing = [k for k in GRID_KEYS if k not in grid]
        if missing:
            raise DrumlmpError(f"{path}: averages_grid lacks {', '.join(missing)}")
        for k in GRID_KEYS:
            v = grid[k]
            if not _is_number(v) or not math.isfinite(v):
                raise _bad(path, f"averages_grid.{k}", v, "is not a finite number")
        for k in ("nx", "ny"):
            if not isinstance(grid[k], int) or grid[k] < 1:
                raise _bad(path, f"averages_grid.{k}", grid[k], "is not a whole number >= 1")
        for k in ("bin", "depth"):
            if grid[k] <= 0:
                raise _bad(path, f"averages_grid.{k}", grid[k], "must be > 0")
        interval = grid.get("interval_steps")
        if interval is not None and (not isinstance(interval, int) or interval < 0):
            raise _bad(path, "averages_grid.interval_steps", interval,
                       "is not a whole number >= 0")
    stop = drum.equilibrate
    if stop is not None and "stopped_at_step" in stop:
        for k in ("stopped_at_step", "max_steps"):
            v = stop.get(k)
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise _bad(path, f"equilibrate.{k}", v, "is not a whole number >= 0")


def _mean_cubed_diameter(run_dir: Path) -> float:
    """<d^3> of the grains (atom type 1) from data.drum, else from scene.toml, else 1.

    Only for run directories written before drum.json recorded ``grain_d3_mean`` (drumlmp
    renders it since then): a fallback, not the way a new run directory is read."""
    data = run_dir / rundir.DATA
    try:
        with data.open() as f:
            for line in f:
                if line.startswith("Atoms"):
                    break
            d3, n = 0.0, 0
            for line in f:
                parts = line.split()
                if not parts:
                    if n:
                        break
                    continue
                if len(parts) < 7 or not parts[0].isdigit():
                    break
                if parts[1] == "1":
                    d3 += float(parts[2]) ** 3
                    n += 1
            if n:
                return d3 / n
    except (OSError, ValueError):
        pass
    try:  # fallback of the fallback: the polydispersity of scene.toml, <d^3> = 1 + p^2
        text = (run_dir / rundir.SCENE).read_text()
        m = re.search(r"^polydispersity\s*=\s*([0-9.eE+-]+)", text, re.M)
        if m:
            return 1.0 + float(m.group(1)) ** 2
    except OSError:
        pass
    return 1.0


@dataclass
class DataSet:
    """Coarse-grained fields of one run from one data path."""

    info: RunInfo
    source: str  # "dumps" or "averages"
    fields: FieldBlocks
    profile: FieldBlocks | None  # fine-y grid for the surface (dumps only)
    profile_window: int
    t_span: tuple[float, float]  # [tau]
    frames_used: int
    blocks_used: int
    last_frame: dict | None = None  # lab x, y, z, d of the last frame (dumps)
    read_seconds: float = 0.0
    # grain volume [d^3] per lab polar-angle bin in the first and last frame (dumps)
    angle_first: np.ndarray | None = None
    angle_last: np.ndarray | None = None
    # per-frame series (dumps): time [tau], drum-frame kinetic energy [mgd] and FRAME_KEYS
    series: dict[str, np.ndarray] | None = None


def production_time(info: RunInfo) -> float:
    """Length of the production stage [tau]."""
    return (info.production_end_step - info.production_start_step) * info.dt
