"""The production frames of a run's dump, one at a time, in the lab frame; the production
free surface that colours them (Fig. 1's surface and interior grains); a frame counter.

Used by the exporters (:mod:`drumlmp.analysis.export`, :mod:`drumlmp.analysis.movie`).
:func:`iter_frames` is a generator: it holds one frame at a time, so what is built on it uses
memory independent of the number of frames. It reads the dump through MDAnalysis after
:func:`drumlmp.analysis.readers.check_dump`, as :func:`~drumlmp.analysis.readers.read_dumps`
does, and keeps the same frames (production steps, increasing). Units: d, tau, sqrt(gd).
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis import surface
from drumlmp.analysis.geometry import drum_to_lab
from drumlmp.analysis.readers import DumpHeader, RunInfo, check_dump, open_dump, read_dumps
from drumlmp.errors import DrumlmpError


@dataclass
class Frame:
    """One production frame, lab frame (drum axis z through x = y = 0, gravity -y).

    ``index`` counts the production frames from 0; ``time`` is the rotation time
    step * dt [tau] (t = 0 when rotation starts). Arrays have one value per grain, in the
    dump's order (sorted by id).
    """

    index: int
    step: int
    time: float
    ids: np.ndarray  # int64
    types: np.ndarray  # int32
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    radius: np.ndarray

    @property
    def n(self) -> int:
        return int(self.ids.size)

    def positions(self) -> np.ndarray:
        """(n, 3) lab positions [d]."""
        return np.column_stack([self.x, self.y, self.z])

    def velocities(self) -> np.ndarray:
        """(n, 3) lab velocities [sqrt(gd)]."""
        return np.column_stack([self.vx, self.vy, self.vz])


def check_frames(info: RunInfo) -> DumpHeader:
    """Check the run's dump whole (before anything is written): see :func:`check_dump`."""
    header = check_dump(dump_path(info), info)
    if header.n_frames == 0:
        raise DrumlmpError(f"{info.dump_path}: no frames")
    return header


def dump_path(info: RunInfo) -> Path:
    """The run's dump file; a run without one is refused (one line)."""
    path = info.dump_path
    if path is None:
        raise DrumlmpError(f"{info.run_dir / rundir.INFO}: this run wrote no dumps "
                           "(output.dump_interval = 0)")
    if not path.exists():
        status = info.run_status()
        raise DrumlmpError(f"{path}: dump file missing (run status: {status or 'unknown'})")
    return path


def iter_frames(info: RunInfo, header: DumpHeader | None = None) -> Iterator[Frame]:
    """The dump's production frames in the lab frame, one at a time (a generator).

    The dump is checked whole before the first frame (:func:`check_dump`: header, atom count,
    box, every frame complete) unless ``header`` says it was already. Frames outside
    [production_start_step, production_end_step] and repeated frames (a resumed run) are
    skipped, as the analysis skips them. A frame holding NaN, inf or a radius <= 0 is
    refused, naming its step.
    """
    path = dump_path(info)
    if header is None:
        check_dump(path, info)
    universe = open_dump(path, info)
    # MDAnalysis shifts positions so that the box starts at 0 (see readers)
    origin = np.array([b[0] for b in info.box], np.float64)
    try:
        ids = np.asarray(universe.atoms.ids, np.int64)
        try:
            types = np.asarray(universe.atoms.types, np.int32)
        except ValueError:  # a non-numeric type name: not ours, but still viewable
            types = np.zeros(ids.size, np.int32)
        last, index = None, 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for ts in universe.trajectory:
                step = int(ts.data["step"])
                if (step < info.production_start_step or step > info.production_end_step
                        or (last is not None and step <= last)):
                    continue
                last = step
                yield _frame(info, ts, index, step, ids, types, origin)
                index += 1
    except (ValueError, IndexError, EOFError) as exc:
        raise DrumlmpError(f"{path}: cannot be read ({' '.join(str(exc).split())})") from None
    finally:
        universe.trajectory.close()


def _frame(info: RunInfo, ts, index: int, step: int, ids: np.ndarray, types: np.ndarray,
           origin: np.ndarray) -> Frame:
    pos = ts.positions.astype(np.float64) + origin
    n = ids.size
    vel = ts.velocities.astype(np.float64) if ts.has_velocities else np.zeros((n, 3))
    radius = ts.data.get("radius")
    radius = np.asarray(radius, np.float64) if radius is not None else np.full(n, 0.5)
    for name, values in (("position", pos), ("velocity", vel), ("radius", radius)):
        bad = ~np.isfinite(values)
        if bad.any():
            raise DrumlmpError(f"{info.dump_path}: frame at step {step}: {name} of "
                               f"{int(bad.reshape(n, -1).any(axis=1).sum())} atom(s) is not "
                               "finite (nan or inf; did the run blow up? see its log)")
    if not (radius > 0).all():
        raise DrumlmpError(f"{info.dump_path}: frame at step {step}: a radius is not positive")
    t = step * info.dt
    x, y, vx, vy = pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1]
    if info.frame == "drum":
        x, y, vx, vy = drum_to_lab(x, y, vx, vy, t, info.omega)
    return Frame(index, step, t, ids, types, x, y, pos[:, 2], vx, vy, vel[:, 2], radius)


def counted_frames(info: RunInfo, header: DumpHeader, what: str, progress: bool = True,
                   stride: int = 1) -> Iterator[Frame]:
    """:func:`iter_frames`, every ``stride``-th frame, with a frame counter on stderr; no
    frame at all is refused (one line) once the dump is read."""
    counter = FrameCounter(what, -(-header.n_frames // stride), progress)
    done = 0
    try:
        for frame in iter_frames(info, header):
            if frame.index % stride:
                continue
            yield frame
            done += 1
            counter.update(done)
    finally:
        counter.close()
    if done == 0:
        raise DrumlmpError(f"{info.dump_path}: no production frames (steps "
                           f"{info.production_start_step}..{info.production_end_step})")


# --------------------------------------------------------------------------- free surface

@dataclass
class FreeSurface:
    """The production-mean free surface h(x) (lab frame) and its fitted angles: what Fig. 1
    colours its grains by (:func:`drumlmp.analysis.surface.surface_grains`)."""

    x: np.ndarray
    h: np.ndarray
    angles: surface.SurfaceAngles
    source: str  # where it came from (said in the export's manifest)

    @classmethod
    def from_profile(cls, x: np.ndarray, h: np.ndarray, source: str) -> FreeSurface:
        x, h = np.asarray(x, np.float64), np.asarray(h, np.float64)
        return cls(x, h, surface.surface_angles(x, h), source)

    def is_surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """True for Fig. 1's blue grains: within 1.5 d of the surface or above it."""
        return surface.surface_grains(x, y, self.x, self.h, self.angles)


def production_surface(info: RunInfo) -> FreeSurface:
    """The free surface of the production stage, as ``drumlmp analyze`` measured it.

    RUNDIR/analysis/surface_profile.csv when that analysis is newer than the dump and
    drum.json (the surface of its Fig. 1; the angle fits are recomputed from h(x), which is
    all they depend on); else measured here from the dumps (one more pass over the dump).
    """
    from drumlmp.analysis.observables import measure

    ana = info.run_dir / rundir.ANALYSIS
    csv, summary = ana / "surface_profile.csv", ana / rundir.SUMMARY_FILE
    data = [p for p in (info.run_dir / rundir.INFO, info.dump_path) if p is not None]
    try:
        fresh = summary.stat().st_mtime >= max(p.stat().st_mtime for p in data)
        if fresh:
            import pandas as pd

            tab = pd.read_csv(csv)
            if len(tab) >= 6 and np.isfinite(tab[["x", "h"]].to_numpy()).all():
                return FreeSurface.from_profile(tab["x"].to_numpy(), tab["h"].to_numpy(),
                                                f"{rundir.ANALYSIS}/surface_profile.csv")
    except (OSError, ValueError, KeyError):  # missing or damaged: measure it afresh
        pass
    ds = read_dumps(info)
    m = measure(ds.fields.mean(), info.radius, info.omega, info.cohesion_A,
                info.cohesion_sigma, ds.profile.mean() if ds.profile is not None else None,
                ds.profile_window)
    return FreeSurface(m.x, m.h, m.angles, "dumps")


# --------------------------------------------------------------------------- progress

class FrameCounter:
    """A frame counter on stderr: rewritten in place on a terminal, else one line at every
    tenth of the frames (a log file stays short). Silent when ``enabled`` is false."""

    def __init__(self, what: str, total: int, enabled: bool = True):
        self.what, self.total, self.enabled = what, max(total, 1), enabled
        self.tty = enabled and sys.stderr.isatty()
        self.started = time.perf_counter()
        self.shown = -1

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        tenth = 10 * done // self.total
        if not self.tty and tenth == self.shown:
            return
        self.shown = tenth
        elapsed = time.perf_counter() - self.started
        rate = f"{done / elapsed:.1f}" if elapsed > 0 else "?"
        text = (f"drumlmp: {self.what} frame {done}/{self.total}  {rate} frames/s  "
                f"elapsed {elapsed:.1f} s")
        sys.stderr.write(f"\r{text}" if self.tty else f"{text}\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.tty and self.shown >= 0:
            sys.stderr.write("\n")
            sys.stderr.flush()


__all__ = ["Frame", "FreeSurface", "FrameCounter", "check_frames", "counted_frames", "dump_path",
           "iter_frames", "production_surface"]
