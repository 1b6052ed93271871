"""The grain dumps of a run, through MDAnalysis, into per-block coarse-grained lab-frame
fields (:class:`~drumlmp.analysis.geometry.FieldBlocks`), and the last frame for Fig. 1.

Lengths in d, times in tau, velocities in sqrt(gd); conventions:
:mod:`drumlmp.analysis.geometry`. MDAnalysis's LAMMPS dump reader shifts positions so that
the box starts at 0 and stores them as float32: the box origin (xlo, ylo) of drum.json is
added back here. It cannot read a dump whose atom count changes and silently drops an
incomplete last frame, so the dump is checked first (header, atom count, box, and total line
count = frames * (N + 9)). Every problem raises :class:`drumlmp.errors.DrumlmpError` with one
line naming the file.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis.geometry import FieldBlocks, Grid, drum_to_lab
from drumlmp.analysis.instant import (
    FRAME_KEYS,
    PROFILE_REFINE,
    drum_frame_kinetic_energy,
    lab_observables,
)
from drumlmp.analysis.runinfo import DataSet, RunInfo
from drumlmp.errors import DrumlmpError

MAX_BLOCKS = 10
ANGLE_BINS = 1440  # lab polar-angle bins of the grain volume (continuity check)
DUMP_REQUIRED = ("id", "x", "y", "z", "vx", "vy")
SERIES_KEYS = ("time", "kinetic_energy", *FRAME_KEYS)


@dataclass
class DumpHeader:
    """What :func:`check_dump` found: atoms per frame, column names, box [d], frames and the
    step of each frame."""

    n_atoms: int
    columns: list[str]
    box: list[tuple[float, float]]
    n_frames: int
    steps: tuple[int, ...] = ()


def check_dump(path: Path, info: RunInfo) -> DumpHeader:
    """Check that ``path`` is a complete LAMMPS text dump of this run's grains."""
    if not path.exists():
        raise DrumlmpError(f"{path}: dump file missing")
    if path.stat().st_size == 0:
        raise DrumlmpError(f"{path}: empty (no production frames)")
    try:
        with path.open("r", encoding="ascii") as f:
            head = [f.readline() for _ in range(9)]
    except (OSError, UnicodeDecodeError):
        raise DrumlmpError(f"{path}: not a LAMMPS text dump (cannot be read as text)") from None
    head = [h.strip() for h in head]
    try:
        if head[0] != "ITEM: TIMESTEP" or head[2] != "ITEM: NUMBER OF ATOMS":
            raise ValueError
        int(head[1])
        n_atoms = int(head[3])
        if not head[4].startswith("ITEM: BOX BOUNDS") or not head[8].startswith("ITEM: ATOMS"):
            raise ValueError
        box = [tuple(float(v) for v in head[k].split()[:2]) for k in (5, 6, 7)]
        columns = head[8].split()[2:]
    except (ValueError, IndexError):
        raise DrumlmpError(f"{path}: not a LAMMPS text dump (bad frame header)") from None
    missing = [c for c in DUMP_REQUIRED if c not in columns]
    if missing:
        raise DrumlmpError(f"{path}: dump lacks column(s) {', '.join(missing)} "
                           f"(has {' '.join(columns)})")
    if n_atoms != info.n_grains:
        raise DrumlmpError(f"{path}: {n_atoms} atoms per frame but drum.json has "
                           f"{info.n_grains} grains (a dump of another run?)")
    for k, axis in enumerate("xy"):
        pairs = zip(box[k], info.box[k], strict=False)
        if any(abs(a - b) > 1e-6 * max(1.0, abs(b)) for a, b in pairs):
            raise DrumlmpError(f"{path}: box {axis} bounds {box[k]} differ from drum.json's "
                               f"{tuple(info.box[k])} (a dump of another run?)")
    lines, heads, items = _scan_dump(path)
    frames = len(heads)
    if lines != frames * (n_atoms + 9):
        expected = frames * (n_atoms + 9)
        raise DrumlmpError(f"{path}: truncated or inconsistent: {lines} lines for {frames} "
                           f"frame headers, expected {expected} ({n_atoms} atoms + 9 header "
                           f"lines per frame)")
    if items != 4 * frames:
        raise DrumlmpError(f"{path}: {items} 'ITEM:' lines for {frames} frames, expected "
                           f"{4 * frames} (a damaged or hand-edited dump)")
    steps = _check_frame_headers(path, heads, head, n_atoms, len(columns), info)
    return DumpHeader(n_atoms, columns, box, frames, tuple(steps))


FRAME_MARK = b"ITEM: TIMESTEP"


def _scan_dump(path: Path) -> tuple[int, list[tuple[int, int]], int]:
    """One pass over the dump in large chunks: its line count, the (byte offset, line number)
    of every line starting with ``ITEM: TIMESTEP``, and the number of lines starting with
    ``ITEM:``."""
    lines, items, base, carry = 0, 0, 0, b""
    heads: list[tuple[int, int]] = []
    with path.open("rb") as f:
        while True:
            chunk = f.read(1 << 24)
            buf = carry + chunk
            cut = len(buf) if not chunk else buf.rfind(b"\n") + 1
            part, carry = buf[:cut], buf[cut:]
            prev, line = 0, lines
            i = part.find(b"ITEM:")
            while i >= 0:
                if i == 0 or part[i - 1] == 0x0A:
                    items += 1
                    if part.startswith(FRAME_MARK, i):
                        line += part.count(b"\n", prev, i)
                        prev = i
                        heads.append((base + i, line))
                i = part.find(b"ITEM:", i + 5)
            lines += part.count(b"\n") + (1 if not chunk and part and part[-1] != 0x0A else 0)
            base += len(part)
            if not chunk:
                break
    return lines, heads, items


def _check_frame_headers(path: Path, heads: list[tuple[int, int]], first: list[str],
                         n_atoms: int, n_columns: int, info: RunInfo) -> list[int]:
    """Every frame's header must say what the first one says: its place (every N + 9 lines),
    the atom count, the box of drum.json, the same columns, and a first atom line with as
    many values as there are columns. MDAnalysis reads the later headers only in part and
    would silently shift positions by a later frame's different box. Returns the frames'
    steps."""
    per_frame = n_atoms + 9
    previous: int | None = None
    steps: list[int] = []
    outside: list[str] = []  # frames before or after the production stage
    with path.open("rb") as f:
        for k, (offset, line) in enumerate(heads):
            where = f"{path}: frame {k + 1}"
            if line != k * per_frame:
                raise DrumlmpError(f"{where} starts at line {line + 1}, not {k * per_frame + 1}:"
                                   f" the frame before it does not hold {n_atoms} atom lines "
                                   "(its header lies)")
            f.seek(offset)
            head = [f.readline().decode("ascii", "replace").strip() for _ in range(10)]
            try:
                step = int(head[1])
            except ValueError:
                raise DrumlmpError(f"{where}: timestep {head[1][:40]!r} is not a whole number"
                                   ) from None
            where = f"{where} (step {step})"
            if head[0] != "ITEM: TIMESTEP" or head[2] != "ITEM: NUMBER OF ATOMS":
                raise DrumlmpError(f"{where}: bad frame header")
            if head[3] != str(n_atoms):
                raise DrumlmpError(f"{where}: header says {head[3][:40]!r} atoms, the first "
                                   f"frame {n_atoms}")
            if head[4] != first[4] or head[8] != first[8]:
                raise DrumlmpError(f"{where}: its box or column header differs from the first "
                                   f"frame's ({head[4][:60]!r}, {head[8][:80]!r})")
            try:
                bounds = [[float(v) for v in head[j].split()[:2]] for j in (5, 6, 7)]
            except ValueError:
                bounds = []
            if len(bounds) != 3 or any(len(b) != 2 for b in bounds) or any(
                    abs(a - b) > 1e-6 * max(1.0, abs(b))
                    for j in (0, 1) for a, b in zip(bounds[j], info.box[j], strict=True)):
                said = " / ".join(" ".join(h.split()[:2])[:40] for h in head[5:7])
                raise DrumlmpError(f"{where}: box x / y bounds {said} differ from drum.json's "
                                   f"{info.box[0]} / {info.box[1]} (a dump of another run?)")
            if len(head[9].split()) != n_columns:
                raise DrumlmpError(f"{where}: its first atom line has {len(head[9].split())} "
                                   f"values for {n_columns} columns")
            # a repeated, reordered or foreign frame would change the averages silently
            if previous is not None and step <= previous:
                raise DrumlmpError(f"{where} is not after frame {k} (step {previous}): frames "
                                   "repeated or out of order (a damaged or hand-edited dump)")
            if not info.production_start_step <= step <= info.production_end_step:
                outside.append(where)
            previous = step
            steps.append(step)
    span = f"steps {info.production_start_step}..{info.production_end_step} of drum.json"
    if outside and len(outside) == len(heads):
        raise DrumlmpError(f"{path}: no production frames ({span})")
    if outside:
        raise DrumlmpError(f"{outside[0]} lies outside the production stage ({span}"
                           + (f"; {len(outside) - 1} more frames too)" if len(outside) > 1
                              else ")"))
    return steps


def _non_finite(**arrays: np.ndarray | None) -> str | None:
    """The first array holding NaN or inf, said as "x of 3 atoms is not finite"."""
    for name, values in arrays.items():
        if values is None:
            continue
        bad = ~np.isfinite(np.asarray(values, np.float64))
        if bad.any():
            return f"{name} of {int(bad.sum())} atom(s) is not finite (nan or inf)"
    return None


def _dump_analysis_class():
    """The AnalysisBase subclass, defined lazily so that importing this module stays cheap."""
    from MDAnalysis.analysis.base import AnalysisBase

    class DumpFields(AnalysisBase):
        """Accumulate lab-frame fields from a LAMMPS dump, one frame at a time.

        Memory does not grow with the number of frames: per block, the sums of
        :class:`FieldBlocks` on the velocity grid and (for the surface profile) on the same
        grid refined ``PROFILE_REFINE`` times in y, plus the last frame for Fig. 1.
        Frames outside [production_start_step, production_end_step] or outside
        ``step_range`` (inclusive) are skipped, and so is a frame whose step is not larger
        than the previous one (a repeated frame). ``n_used``: how many frames will be used,
        so that they fill the blocks in equal runs of consecutive frames.
        """

        def __init__(self, universe, info: RunInfo, grid: Grid, nblocks: int, n_used: int,
                     step_range: tuple[int, int] | None = None, **kwargs):
            super().__init__(universe.trajectory, **kwargs)
            self.info, self.grid, self.nblocks = info, grid, nblocks
            self.n_used = n_used
            self.step_range = step_range or (info.production_start_step,
                                             info.production_end_step)
            self.origin = (float(info.box[0][0]), float(info.box[1][0]),
                           float(info.box[2][0]))

        def _prepare(self):
            self.fields = FieldBlocks(self.grid, self.nblocks)
            self.profile = FieldBlocks(self.grid.refined_y(PROFILE_REFINE), self.nblocks)
            self.steps: list[int] = []
            self.skipped = 0
            self.last: dict | None = None
            self.angle_first: np.ndarray | None = None
            self.angle_last: np.ndarray | None = None
            self.series: dict[str, list[float]] = {k: [] for k in SERIES_KEYS}

        def _single_frame(self):
            ts = self._ts
            step = int(ts.data["step"])
            info = self.info
            lo, hi = self.step_range
            if (step < info.production_start_step or step > info.production_end_step
                    or not lo <= step <= hi or (self.steps and step <= self.steps[-1])):
                self.skipped += 1  # outside production or the window, or a repeated frame
                return
            pos = ts.positions
            x = pos[:, 0].astype(np.float64) + self.origin[0]
            y = pos[:, 1].astype(np.float64) + self.origin[1]
            if ts.has_velocities:
                vel = ts.velocities
                vx, vy = vel[:, 0].astype(np.float64), vel[:, 1].astype(np.float64)
                vz = vel[:, 2].astype(np.float64)
            else:
                vx = vy = vz = np.zeros_like(x)
            radius = ts.data.get("radius")
            bad = _non_finite(x=pos[:, 0], y=pos[:, 1], z=pos[:, 2],
                              **({"vx": ts.velocities[:, 0], "vy": ts.velocities[:, 1],
                                  "vz": ts.velocities[:, 2]} if ts.has_velocities else {}),
                              radius=radius)
            if bad is None and radius is not None and not (np.asarray(radius) > 0).all():
                bad = "a radius is not positive"
            if bad is not None:
                raise DrumlmpError(f"{info.dump_path}: frame at step {step}: {bad} (did the "
                                   "run blow up? see its log)")
            d = 2.0 * np.asarray(radius, np.float64) if radius is not None else np.ones_like(x)
            d3 = d**3
            # grains of density 6/pi: mass d^3 (m = 1 for d = 1)
            ke = (drum_frame_kinetic_energy(x, y, vx, vy, vz, d3, info.omega, info.frame)
                  if ts.has_velocities else float("nan"))
            if info.frame == "drum":
                x, y, vx, vy = drum_to_lab(x, y, vx, vy, step * info.dt, info.omega)
            self._record_instant(step, x, y, vx, vy, d, ke)
            block = min(len(self.steps) * self.nblocks // max(self.n_used, 1),
                        self.nblocks - 1)
            self.fields.add_frame(block, x, y, vx, vy, d3)
            self.profile.add_frame(block, x, y, None, None, d3)
            self.steps.append(step)
            self.last = {"step": step, "x": x, "y": y,
                         "z": pos[:, 2].astype(np.float64) + self.origin[2], "d": d}
            self.angle_last = angle_histogram(x, y, d3)
            if self.angle_first is None:
                self.angle_first = self.angle_last

        def _record_instant(self, step, x, y, vx, vy, d, ke) -> None:
            """This frame's own observables: the series behind the regime and the errors."""
            info = self.info
            try:
                obs = lab_observables(x, y, vx, vy, d, radius=info.radius, width=info.width,
                                      omega=info.omega, A=info.cohesion_A,
                                      sigma=info.cohesion_sigma)
            except (ValueError, FloatingPointError):
                obs = dict.fromkeys(FRAME_KEYS, float("nan"))
            row = {"time": step * info.dt, "kinetic_energy": ke, **obs}
            for k in SERIES_KEYS:
                self.series[k].append(float(row[k]))

        def _conclude(self):
            self.results.series = {k: np.asarray(v) for k, v in self.series.items()}
            self.results.fields = self.fields
            self.results.profile = self.profile
            self.results.steps = np.array(self.steps, dtype=np.int64)
            self.results.last = self.last
            self.results.skipped = self.skipped
            self.results.angle_first = self.angle_first
            self.results.angle_last = self.angle_last

    return DumpFields


def open_dump(path: Path, info: RunInfo):
    """The MDAnalysis Universe of a checked dump (:func:`check_dump`), with the ``radius``
    column; its positions start at the box origin (see the module docstring)."""
    try:
        import MDAnalysis as mda

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return mda.Universe(str(path), topology_format="LAMMPSDUMP", format="LAMMPSDUMP",
                                additional_columns=["radius"], dt=info.dt)
    except Exception as exc:  # MDAnalysis raises many kinds for a bad file
        raise DrumlmpError(f"{path}: MDAnalysis cannot read it ({type(exc).__name__}: "
                           f"{' '.join(str(exc).split())})") from None


def read_dumps(info: RunInfo, grid: Grid | None = None, nblocks: int | None = None,
               step_range: tuple[int, int] | None = None) -> DataSet:
    """Fields from the run's dump file through MDAnalysis (see module docstring).

    ``nblocks``: jackknife blocks of consecutive frames (default: up to ``MAX_BLOCKS``).
    ``step_range``: only the frames of steps lo..hi (inclusive) are used, exactly as if the
    dump held no others (the time window of :func:`drumlmp.analysis.pipeline.load_dataset`,
    which checks it); a range holding no frame is refused."""
    import time

    path = info.dump_path
    if path is None:
        raise DrumlmpError(f"{info.run_dir / rundir.INFO}: this run wrote no dumps "
                           "(output.dump_interval = 0)")
    header = check_dump(path, info)
    grid = grid or info.default_grid()
    t0 = time.perf_counter()
    universe = open_dump(path, info)
    ids = np.asarray(universe.atoms.ids)
    if np.unique(ids).size != ids.size:
        universe.trajectory.close()
        raise DrumlmpError(f"{path}: the first frame holds {ids.size - np.unique(ids).size} "
                           "repeated atom id(s)")
    n_frames = universe.trajectory.n_frames
    if n_frames != header.n_frames:
        raise DrumlmpError(f"{path}: MDAnalysis reads {n_frames} of {header.n_frames} frames")
    n_used = n_frames
    if step_range is not None:
        lo, hi = step_range
        n_used = sum(1 for s in header.steps if lo <= s <= hi)
        if n_used == 0:
            universe.trajectory.close()
            raise DrumlmpError(f"{path}: no frame within steps {lo}..{hi} (t = "
                               f"{lo * info.dt:g}..{hi * info.dt:g} tau; "
                               f"{_frame_spacing(header.steps, info.dt)})")
    nb = nblocks or min(MAX_BLOCKS, max(n_used, 1))
    analysis = _dump_analysis_class()(universe, info, grid, nb, n_used, step_range)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            analysis.run()
    except (ValueError, IndexError, EOFError) as exc:
        raise DrumlmpError(f"{path}: cannot be read ({' '.join(str(exc).split())})") from None
    finally:
        universe.trajectory.close()
    res = analysis.results
    steps = res.steps
    if steps.size == 0:
        raise DrumlmpError(f"{path}: no production frames (steps "
                           f"{info.production_start_step}..{info.production_end_step})")
    return DataSet(info, "dumps", res.fields, res.profile, PROFILE_REFINE,
                   (float(steps[0] * info.dt), float(steps[-1] * info.dt)), int(steps.size),
                   len(res.fields.used_blocks()), res.last, time.perf_counter() - t0,
                   res.angle_first, res.angle_last, res.series)


def _frame_spacing(steps: tuple[int, ...], dt: float) -> str:
    """Where the dump's frames are, for messages."""
    if len(steps) < 2:
        return f"its one frame is at t = {steps[0] * dt:g} tau" if steps else "no frames"
    return (f"frames every {(steps[1] - steps[0]) * dt:g} tau from {steps[0] * dt:g} to "
            f"{steps[-1] * dt:g} tau")


def angle_histogram(x: np.ndarray, y: np.ndarray, d3: np.ndarray | float) -> np.ndarray:
    """Grain volume [d^3] in ANGLE_BINS bins of the lab polar angle atan2(y, x) in [-pi, pi)."""
    phi = np.arctan2(y, x)
    k = np.clip(((phi + np.pi) / (2 * np.pi) * ANGLE_BINS).astype(np.int64), 0,
                ANGLE_BINS - 1)
    w = np.broadcast_to(np.asarray(d3, float) * (np.pi / 6.0), np.shape(x))
    return np.bincount(k, weights=w, minlength=ANGLE_BINS)


def snapshot_from_dump(info: RunInfo) -> dict | None:
    """Lab positions of the last dump frame (for Fig. 1 when the fields come from the
    averages), read directly from the end of the file; None when there is no usable dump."""
    path = info.dump_path
    if path is None or not path.exists():
        return None
    try:
        header = check_dump(path, info)
    except DrumlmpError:
        return None
    n = header.n_atoms
    size = path.stat().st_size
    guess = int(1.5 * size / max(header.n_frames, 1)) + 4096
    with path.open("rb") as f:
        f.seek(max(0, size - guess))
        tail = f.read().decode("ascii", "replace")
    k = tail.rfind("ITEM: TIMESTEP")
    if k < 0:
        return None
    lines = tail[k:].splitlines()
    try:
        step = int(lines[1])
        cols = lines[8].split()[2:]
        data = np.array(" ".join(lines[9:9 + n]).split(), dtype=np.float64).reshape(n, len(cols))
    except (ValueError, IndexError):
        return None
    if not np.isfinite(data).all():
        return None
    c = {name: data[:, i] for i, name in enumerate(cols)}
    x, y = c["x"], c["y"]
    vx, vy = c.get("vx", np.zeros(n)), c.get("vy", np.zeros(n))
    if info.frame == "drum":
        x, y, vx, vy = drum_to_lab(x, y, vx, vy, step * info.dt, info.omega)
    d = 2.0 * c["radius"] if "radius" in c else np.ones(n)
    return {"step": step, "x": x, "y": y, "z": c["z"], "d": d}
