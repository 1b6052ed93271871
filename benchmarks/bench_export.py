"""Speed and memory of ``drumlmp export``: frames/s and peak memory of the VTK export and of
the movie on a synthetic dump of ~1e5 grains, against the number of frames.

    .venv/bin/python benchmarks/bench_export.py [--grains 1e5] [--frames 4 16]
        [--json runs/results/export_speed.json]

For each frame count a synthetic drum-frame dump is written (drumlmp.analysis.synthetic, as
benchmarks/bench_analysis.py does), then timed apart: the free surface from the dumps (one
analysis pass), the VTK export (grain frames + .pvd + wall; the frames streamed), the movie,
and MDAnalysis's parsing alone (the floor of any pass over the dump). Peak memory is
tracemalloc's over a second run of each phase (Python and numpy allocations; tracemalloc
slows Python code, so timings are taken without it), and the process's peak RSS at the end.
Memory that does not grow from the smaller to the larger frame count is what the streaming
promises. Needs a quiet machine: the timings are wall-clock.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from drumlmp.analysis.export import write_vtk
from drumlmp.analysis.frames import check_frames, iter_frames, production_surface
from drumlmp.analysis.movie import write_movie
from drumlmp.analysis.readers import load_run_info
from drumlmp.analysis.synthetic import make_run, tilted_surface

DEFAULT_JSON = Path(__file__).resolve().parents[1] / "runs" / "results" / "export_speed.json"


def synthetic_run(where: Path, grains: float, frames: int) -> Path:
    """A drum (W = 20 d, fill ~0.4) holding about ``grains`` grains, ``frames`` frames."""
    width = 20.0
    radius = math.sqrt(grains / (0.4 * math.pi * width * 0.6 / (math.pi / 6.0)))
    return make_run(where, tilted_surface(25.0, offset=-0.16 * radius), None,
                    velocity_frame="drum", radius=radius, width=width, n_frames=frames,
                    frames_per_block=frames, averages=False)


def timed(fn, memory: bool = True) -> tuple[object, float, int]:
    """fn()'s value, its wall time [s], and tracemalloc's peak [bytes] over a second call
    (tracemalloc slows Python code several times over, so it is not on while timing)."""
    t0 = time.perf_counter()
    value = fn()
    seconds = time.perf_counter() - t0
    peak = 0
    if memory:
        tracemalloc.start()
        fn()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return value, seconds, peak


def bench(tmp: Path, grains: float, frames: int) -> dict:
    t0 = time.perf_counter()
    run = synthetic_run(tmp / f"run{frames}", grains, frames)
    info = load_run_info(run)
    size = info.dump_path.stat().st_size
    print(f"synthetic dump: {info.n_grains} grains x {frames} frames ({size / 1e6:.0f} MB) in "
          f"{time.perf_counter() - t0:.1f} s")
    header, t_check, _ = timed(lambda: check_frames(info))
    surf, t_surface, m_surface = timed(lambda: production_surface(info))
    _, t_parse, m_parse = timed(lambda: sum(1 for _ in iter_frames(info, header)))
    out = tmp / f"vtk{frames}"
    out.mkdir()
    n, t_vtk, m_vtk = timed(lambda: write_vtk(info, surf, out, header=header, progress=False))
    vtk_bytes = sum(p.stat().st_size for p in out.iterdir() if p.name.startswith("grains_"))
    drawn, t_movie, m_movie = timed(lambda: write_movie(info, surf, tmp / f"m{frames}.gif",
                                                        header=header, progress=False))
    row = {
        "grains": info.n_grains, "frames": frames, "dump_mb": size / 1e6,
        "check_s": t_check, "surface_s": t_surface,
        "parse_fps": frames / t_parse, "vtk_fps": n / t_vtk, "movie_fps": drawn / t_movie,
        "vtk_mb_per_frame": vtk_bytes / n / 1e6,
        "movie_kb": (tmp / f"m{frames}.gif").stat().st_size / 1e3,
        "peak_mb": {"surface": m_surface / 1e6, "parse": m_parse / 1e6, "vtk": m_vtk / 1e6,
                    "movie": m_movie / 1e6},
    }
    print(f"  check {t_check:.2f} s, surface (one analysis pass) {t_surface:.2f} s; "
          f"MDAnalysis parse {row['parse_fps']:.2f} frames/s")
    print(f"  VTK export {row['vtk_fps']:.2f} frames/s ({row['vtk_mb_per_frame']:.1f} MB a "
          f"frame), peak {row['peak_mb']['vtk']:.1f} MB; movie {row['movie_fps']:.2f} "
          f"frames/s ({row['movie_kb']:.0f} kB), peak {row['peak_mb']['movie']:.1f} MB")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=float, default=1e5)
    parser.add_argument("--frames", type=int, nargs="+", default=[4, 16])
    parser.add_argument("--json", type=Path, default=DEFAULT_JSON,
                        help=f"where the numbers go (default {DEFAULT_JSON})")
    args = parser.parse_args()
    rows = []
    import MDAnalysis  # noqa: F401  (imported once here, not inside the first timing)
    import meshio  # noqa: F401

    with tempfile.TemporaryDirectory() as tmp:
        for frames in args.frames:
            rows.append(bench(Path(tmp), args.grains, frames))
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3  # kB on Linux
    growth = {k: rows[-1]["peak_mb"][k] / rows[0]["peak_mb"][k] for k in rows[0]["peak_mb"]}
    print(f"peak RSS {peak_rss:.0f} MB; tracemalloc peak from {rows[0]['frames']} to "
          f"{rows[-1]['frames']} frames: x" + ", x".join(f"{v:.2f} ({k})"
                                                      for k, v in growth.items()))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"rows": rows, "peak_rss_mb": peak_rss,
                                     "peak_growth": growth}, indent=2, default=float) + "\n")
    print(f"written {args.json}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
