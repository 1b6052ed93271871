"""Speed of the analysis: frames/s and atom-frames/s on a synthetic dump of ~1e5 grains, and
the cost of analysing a mini run relative to simulating it (RUNDIR/run.json "wall_time").

    .venv/bin/python benchmarks/bench_analysis.py [--grains 1e5] [--frames 4]
        [--run-dir RUNDIR | --no-run] [--json OUT]

Without --run-dir, the mini preset is run at full length in a temporary directory first
(about a minute). The run directory is never modified: its analysis goes to a temporary
directory. Also compares the two data paths (dumps, in-situ averages) on that run in units of
their combined error. Prints one line per measurement and writes them as JSON (--json).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from drumlmp.analysis.geometry import FieldBlocks
from drumlmp.analysis.pipeline import analyze_dataset, analyze_run, write_outputs
from drumlmp.analysis.readers import load_run_info, read_dumps
from drumlmp.analysis.synthetic import make_run, tilted_surface

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
PATHS_COMPARED = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "delta_over_R",
                  "flowing_layer_thickness")


def synthetic_dump(tmp: Path, grains: float, frames: int) -> Path:
    """A drum whose bed (fill ~0.4, W = 20 d) holds about ``grains`` grains."""
    width = 20.0
    # bed area ~ 0.4 pi R^2 at number density 0.6/(pi/6): solve for R
    radius = math.sqrt(grains / (0.4 * math.pi * width * 0.6 / (math.pi / 6.0)))
    t0 = time.perf_counter()
    run = make_run(tmp / "big", tilted_surface(25.0, offset=-0.16 * radius), None,
                   velocity_frame="drum", radius=radius, width=width, n_frames=frames,
                   frames_per_block=frames, averages=False)
    print(f"synthetic dump: R = {radius:.1f} d, {load_run_info(run).n_grains} grains x "
          f"{frames} frames written in {time.perf_counter() - t0:.1f} s")
    return run


def bench_dump(run: Path) -> dict:
    import MDAnalysis as mda

    info = load_run_info(run)
    n, path = info.n_grains, info.dump_path
    t0 = time.perf_counter()
    u = mda.Universe(str(path), topology_format="LAMMPSDUMP", format="LAMMPSDUMP",
                     additional_columns=["radius"], dt=info.dt)
    nf = u.trajectory.n_frames
    t_open = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in u.trajectory:
        pass
    t_parse = time.perf_counter() - t0
    # the per-frame work of the analysis alone (transform + binning), on in-memory arrays
    ts = u.trajectory[0]
    x, y = ts.positions[:, 0].astype(float), ts.positions[:, 1].astype(float)
    fb = FieldBlocks(info.default_grid(), 1)
    prof = FieldBlocks(info.default_grid().refined_y(4), 1)
    t0 = time.perf_counter()
    reps = 10
    for _ in range(reps):
        fb.add_frame(0, x, y, x, y, 1.0)
        prof.add_frame(0, x, y, None, None, 1.0)
    t_bin = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    ds = read_dumps(info)
    t_read = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = analyze_dataset(ds)
    t_measure = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        write_outputs(result, Path(out) / "analysis")
        t_write = time.perf_counter() - t0
    total = t_read + t_measure + t_write
    rows = {
        "grains": n, "frames": nf,
        "mdanalysis_open_s": t_open,
        "mdanalysis_parse_fps": nf / t_parse,
        "mdanalysis_parse_atom_frames_per_s": n * nf / t_parse,
        "binning_atom_frames_per_s": n / t_bin,
        "read_dumps_fps": nf / t_read,
        "read_dumps_atom_frames_per_s": n * nf / t_read,
        "measure_s": t_measure, "tables_and_figures_s": t_write,
        "total_fps": nf / total, "total_atom_frames_per_s": n * nf / total,
    }
    print(f"MDAnalysis parse: {rows['mdanalysis_parse_fps']:.2f} frames/s = "
          f"{rows['mdanalysis_parse_atom_frames_per_s']:.3g} atom-frames/s "
          f"({1e6 / rows['mdanalysis_parse_atom_frames_per_s']:.1f} us per atom-frame); "
          f"opening (frame index) {t_open:.2f} s")
    print(f"binning alone (transform excluded): {rows['binning_atom_frames_per_s']:.3g} "
          "atom-frames/s")
    print(f"read_dumps (check + parse + transform + binning): {rows['read_dumps_fps']:.2f} "
          f"frames/s = {rows['read_dumps_atom_frames_per_s']:.3g} atom-frames/s")
    print(f"observables + jackknife {t_measure:.2f} s; tables + figures {t_write:.2f} s; "
          f"whole analysis {rows['total_fps']:.2f} frames/s = "
          f"{rows['total_atom_frames_per_s']:.3g} atom-frames/s")
    return rows


def bench_run(run_dir: Path) -> dict:
    meta = json.loads((run_dir / "run.json").read_text())
    info = load_run_info(run_dir)
    sim = float(meta["wall_time"])
    rows: dict = {"run_dir": str(run_dir), "simulation_wall_s": sim,
                  "grains": info.n_grains}
    summaries: dict = {}
    with tempfile.TemporaryDirectory() as out:
        for source in ("dumps", "averages"):
            path = info.dump_path if source == "dumps" else info.averages_path
            if path is None or not path.exists():
                continue
            t0 = time.perf_counter()
            s = analyze_run(run_dir, source=source, out_dir=Path(out) / source)
            t = time.perf_counter() - t0
            rows[f"{source}_analysis_s"] = t
            rows[f"{source}_ratio"] = t / sim
            rows[f"{source}_frames"] = s["frames_used"]
            summaries[source] = s
            print(f"mini run {run_dir}: analysis from {source} ({s['frames_used']} frames) "
                  f"{t:.2f} s = {100 * t / sim:.1f} % of the simulation's {sim:.1f} s")
    if len(summaries) == 2:
        # the two data paths on the same run: difference in units of the combined error
        agree = {}
        for key in PATHS_COMPARED:
            a, b = summaries["dumps"].get(key), summaries["averages"].get(key)
            ea, eb = (summaries[src].get(f"{key}_err") for src in ("dumps", "averages"))
            if None in (a, b, ea, eb) or not all(map(math.isfinite, (a, b, ea, eb))):
                continue
            agree[key] = {"dumps": a, "averages": b, "difference_in_sigma":
                          (a - b) / math.hypot(ea, eb) if ea or eb else float("nan")}
            print(f"  {key}: dumps {a:.4g}, averages {b:.4g}: "
                  f"{agree[key]['difference_in_sigma']:+.2f} sigma")
        rows["data_paths_agree"] = agree
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=float, default=1e5)
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--run-dir", type=Path, help="a finished mini run to time")
    parser.add_argument("--no-run", action="store_true", help="skip the mini-run ratio")
    parser.add_argument("--json", type=Path, default=RESULTS / "analysis_cost.json",
                        help="write the numbers here (default: runs/results/analysis_cost.json)")
    args = parser.parse_args()
    results: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        results["dump"] = bench_dump(synthetic_dump(Path(tmp), args.grains, args.frames))
        if not args.no_run:
            run_dir = args.run_dir
            if run_dir is None:
                from drumlmp.runner import run

                run_dir = Path(tmp) / "mini"
                print("running the mini preset ...")
                run("mini", run_dir, progress=False)
            results["mini"] = bench_run(run_dir)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2, default=float) + "\n")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
