"""``drumlmp export RUNDIR --vtk --movie [-o DIR]``: a run for ParaView, and as a moving Fig. 1.

Writes into DIR (default RUNDIR/export), all in the lab frame (lengths d, times tau,
velocities sqrt(gd)):

- ``grains_NNNNNN.vtu``: one file per production frame, the grains as points with
  ``velocity``, ``radius``, ``id``, ``type`` and ``surface`` (1 for Fig. 1's blue surface
  grains, 0 for the red interior ones); ``grains.pvd`` lists them with their rotation time;
- ``averages.vtk``: the in-situ grid averages over production as an image grid (packing,
  velocity, speed, occupancy), when the run wrote them;
- ``wall.vtu``: the drum wall, the cylinder r = R (and the end walls of an end-wall drum);
- with ``--movie`` ``fig1_movie.gif`` (:mod:`drumlmp.analysis.movie`);
- ``export.json``: what was written, from which run, and the surface used for the flags.

Frames stream through one at a time: memory does not grow with their number. Everything is
written into a temporary directory beside DIR and moved into place at the end, so a failure
leaves DIR as it was. DIR must be missing, empty or an earlier export holding only what
drumlmp wrote (its ownership record, ``.drumlmp-owned.json``, lists it): a directory holding
anything else is refused.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis.frames import FreeSurface, check_frames, counted_frames, production_surface
from drumlmp.analysis.pipeline import check_not_running, check_writable_place
from drumlmp.analysis.readers import DumpHeader, RunInfo, load_run_info, read_averages
from drumlmp.errors import DrumlmpError
from drumlmp.jsonfiles import json_safe

EXPORT = "export"  # default folder in the run directory
MANIFEST = "export.json"
PVD = "grains.pvd"
GRAINS = "grains_{:06d}.vtu"
GRID = "averages.vtk"
WALL = "wall.vtu"


@dataclass
class ExportResult:
    out_dir: Path
    files: list[str] = field(default_factory=list)  # besides the grain frames
    frames: int = 0
    movie_frames: int = 0
    seconds: dict[str, float] = field(default_factory=dict)
    surface_source: str = ""
    missing: list[str] = field(default_factory=list)  # what the run has no data for, and why

    @property
    def movie(self) -> Path | None:
        from drumlmp.analysis.movie import MOVIE_NAME

        return self.out_dir / MOVIE_NAME if self.movie_frames else None


def check_export_dir(out_dir: Path) -> None:
    """Refuse, before any work, an output directory that is a file, a link, somebody else's
    directory (anything an earlier export did not write, by its ownership record) or not
    writable."""
    check_writable_place(out_dir)
    if out_dir.is_symlink():
        raise DrumlmpError(f"output directory {out_dir}: is a symbolic link; choose another -o")
    if not out_dir.exists():
        return
    if not out_dir.is_dir():
        raise DrumlmpError(f"output directory {out_dir}: exists and is not a directory")
    names = sorted(p.name for p in out_dir.iterdir())
    if names and rundir.ownership(out_dir) is None:
        if MANIFEST in names:  # an export of a drumlmp without ownership records
            raise DrumlmpError(f"output directory {out_dir}: has no {rundir.OWNED} (an export "
                               "of an older drumlmp?); drumlmp replaces only what it made: "
                               "delete it yourself, or choose another -o")
        raise DrumlmpError(f"output directory {out_dir}: exists and holds {names[0]!r}, which "
                           "drumlmp export did not write; choose another -o (an export "
                           "replaces only an earlier export)")
    rundir.check_replaceable(out_dir, "output directory", "export")


def _check_run_dir(run_dir: Path) -> RunInfo:
    rundir.check_text(run_dir, "run directory")
    info = load_run_info(run_dir)
    check_not_running(run_dir, "export")  # its dump is still being written
    return info


def export_run(run_dir: Path, out_dir: Path | None = None, *, vtk: bool = True,
               movie: bool = False, progress: bool = True) -> ExportResult:
    """Export one run directory (see the module docstring); returns what was written."""
    if not (vtk or movie):
        raise DrumlmpError("export: ask for --vtk, --movie or both")
    run_dir = Path(run_dir)
    info = _check_run_dir(run_dir)
    out_dir = Path(out_dir) if out_dir is not None else run_dir / EXPORT
    check_export_dir(out_dir)
    header = check_frames(info)  # the whole dump is checked before anything is written
    t0 = time.perf_counter()
    surf = production_surface(info)
    result = ExportResult(out_dir, surface_source=surf.source,
                          seconds={"surface": time.perf_counter() - t0})

    def fill(tmp: Path) -> None:
        if vtk:
            t0 = time.perf_counter()
            result.frames = write_vtk(info, surf, tmp, header=header, progress=progress)
            result.files += [PVD, WALL]
            if _write_averages(info, tmp / GRID, result.missing):
                result.files.append(GRID)
            result.seconds["vtk"] = time.perf_counter() - t0
        if movie:
            from drumlmp.analysis.movie import MOVIE_NAME, write_movie

            t0 = time.perf_counter()
            result.movie_frames = write_movie(info, surf, tmp / MOVIE_NAME, header=header,
                                              progress=progress)
            result.files.append(MOVIE_NAME)
            result.seconds["movie"] = time.perf_counter() - t0
        _write_manifest(tmp / MANIFEST, info, result)

    rundir.write_owned(out_dir, "export", fill, what="output directory")
    return result


def write_vtk(info: RunInfo, surf: FreeSurface, out: Path, *, header: DumpHeader | None = None,
              progress: bool = True) -> int:
    """The grain frames (.vtu each, streamed), grains.pvd and wall.vtu into ``out``; returns
    the number of frames."""
    from drumlmp.analysis import vtk

    header = header or check_frames(info)
    n = 0
    with vtk.PvdWriter(out / PVD) as pvd:
        for frame in counted_frames(info, header, "vtk", progress):
            name = GRAINS.format(frame.index)
            flags = surf.is_surface(frame.x, frame.y).astype(np.int32)
            vtk.write_grains(out / name, frame.positions(), {
                "velocity": frame.velocities(), "radius": frame.radius,
                "id": frame.ids.astype(np.int32), "type": frame.types, "surface": flags})
            pvd.add(frame.time, name)
            n += 1
    vtk.write_wall(out / WALL, info.radius, 0.0, info.width,
                   end_walls=info.raw.get("axis") == "endwalls")
    return n


def _write_averages(info: RunInfo, path: Path, missing: list[str]) -> bool:
    """The in-situ averages' production mean as an image grid; False when the run has none
    (an averages file without one block, as a production stage shorter than the averaging
    interval leaves, is said in ``missing``)."""
    from drumlmp.analysis import vtk

    if info.averages_path is None or not info.averages_path.exists():
        return False
    with info.averages_path.open("rb") as f:
        empty = not any(line.strip() and not line.startswith(b"#") for line in f)
    if empty:
        missing.append(f"{GRID}: {info.averages_path.name} holds no average (the production "
                       "stage is shorter than output.average_interval)")
        return False
    ds = read_averages(info)
    t0, t1 = ds.t_span
    vtk.write_grid(path, ds.fields.mean(), f"drumlmp {info.run_dir.name}: in-situ averages, "
                   f"lab frame, t = {t0:g}-{t1:g} tau (d, sqrt(gd))")
    return True


def _write_manifest(path: Path, info: RunInfo, result: ExportResult) -> None:
    data = {
        "run_dir": str(info.run_dir), "frame": "lab", "dump_frame": info.frame,
        "radius": info.radius, "width": info.width, "omega": info.omega, "dt": info.dt,
        "frames": result.frames, "grains_pattern": GRAINS.replace("{:06d}", "%06d"),
        "movie_frames": result.movie_frames, "files": result.files, "missing": result.missing,
        "surface_source": result.surface_source,
        "surface_flag": "1: within 1.5 d of the production free surface or above it "
                        "(Fig. 1's blue grains), 0: interior",
        "units": {"length": "d", "time": "tau = sqrt(d/g)", "velocity": "sqrt(gd)"},
        "seconds": result.seconds,
    }
    path.write_text(json.dumps(json_safe(data), indent=2) + "\n", encoding="utf-8")


__all__ = ["EXPORT", "ExportResult", "check_export_dir", "export_run", "write_vtk"]
