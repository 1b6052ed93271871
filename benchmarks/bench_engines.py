"""Both engines on the same drum: speed (atom-steps/s on 1 and 2 ranks) and cross-validation.

    .venv/bin/python benchmarks/bench_engines.py speed [--ranks 1 2] [--repeat 1]
    .venv/bin/python benchmarks/bench_engines.py validate [--production 20]

``validate`` runs the cohesionless mini drum on both engines (one core each, side by side),
analyses both runs with ``drumlmp.analysis.analyze_run`` and compares theta_top, delta_theta
and delta/R in units of their combined jackknife error, plus an engine-independent check from
the dumps themselves: the lab-frame velocity profile v_x(y) along the vertical line x = 0 and
the mean surface angle. Writes ``engines_validation.json``.

Speed:
The drum is the cohesionless mini preset (R = 16 d, W = 5 d, rough wall, rotating gravity,
starting from its 33 deg bed so that it flows) with dumps and in-situ averages off and short
stages. Each engine runs its own drumlmp deck (LAMMPS: ``drumlmp run``, the lammps wheel under
the mpich wheel's mpirun; LIGGGHTS: ``drumlmp run --engine liggghts``, under /usr/bin/mpirun).
The rate is (grains + wall grains) x steps / loop time, summed over the deck's ``run``
commands from the "Loop time of T on P procs for N steps with A atoms" lines of each engine's
log, so that start-up (Python, reading the data file) is not counted. Writes
``engines_bench.json`` and ``engines_bench.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import platform
import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                  re.MULTILINE)
SCENE = {"stages.equilibrate": 4.0, "stages.production": 0.5, "fill.settle_time": 1.0,
         "output.dump_interval": 0.0, "output.average_interval": 0.0,
         "output.thermo_interval": 0.5}


def loop_rate(log: Path) -> tuple[float, int, float]:
    """(atom-steps/s, steps, loop seconds) summed over the runs of one log."""
    atom_steps, steps, seconds = 0.0, 0, 0.0
    for t, _procs, n, atoms in LOOP.findall(log.read_text(errors="replace")):
        atom_steps += int(atoms) * int(n)
        steps += int(n)
        seconds += float(t)
    return (atom_steps / seconds if seconds else float("nan")), steps, seconds


def bench(engine: str, ranks: int, work: Path) -> dict:
    from drumlmp.scene import load_scene

    scene = load_scene("mini", SCENE)
    out = work / f"{engine}-np{ranks}"
    started = time.perf_counter()
    if engine == "lammps":
        from drumlmp.runner import run

        result = run(scene, out, np=ranks, progress=False, overwrite=True)
        log = result.run_dir / "log.lammps"
    else:
        from drumlmp.engines import liggghts

        result = liggghts.run(scene, out, np=ranks, progress=False, overwrite=True)
        log = result.run_dir / liggghts.LOG
    wall = time.perf_counter() - started
    rate, steps, seconds = loop_rate(log)
    info = json.loads((result.run_dir / "drum.json").read_text())
    return {"engine": engine, "ranks": ranks, "atoms": info["n_grains"] + info["n_wall_particles"],
            "grains": info["n_grains"], "steps": steps, "loop_seconds": round(seconds, 3),
            "wall_seconds": round(wall, 3), "atom_steps_per_second": round(rate)}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    s = sub.add_parser("speed")
    s.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    s.add_argument("--engines", nargs="+", default=["lammps", "liggghts"])
    s.add_argument("--repeat", type=int, default=1)
    s.add_argument("--out", default="runs/results")
    v = sub.add_parser("validate")
    v.add_argument("--production", type=float, default=20.0, help="tau of production")
    v.add_argument("--runs", default="runs/engines-validation", help="run directories")
    v.add_argument("--reuse", action="store_true", help="analyse finished runs found there")
    v.add_argument("--control-seed", type=int, default=None,
                   help="also run LAMMPS with this fill.seed: the run-to-run spread of one engine")
    v.add_argument("--out", default="runs/results")
    args = p.parse_args(argv)
    if args.what == "validate":
        return validate(args, argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_engines.") as tmp:
        for _ in range(args.repeat):
            for ranks in args.ranks:
                for engine in args.engines:
                    row = bench(engine, ranks, Path(tmp))
                    print(json.dumps(row), flush=True)
                    rows.append(row)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {
        "benchmark": "benchmarks/bench_engines.py",
        "command": "python benchmarks/bench_engines.py " + " ".join(argv),
        "scene": {"preset": "mini", "overrides": SCENE},
        "metric": "(grains + wall grains) x steps / loop time, summed over the deck's runs",
        "host": platform.node(), "cpus": __import__("os").cpu_count(),
        "note": "2 cores shared with other jobs: rates are indicative, not exclusive-use",
        "rows": rows,
    }
    (out / "engines_bench.json").write_text(json.dumps(result, indent=2) + "\n")
    with open(out / "engines_bench.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


# ----------------------------------------------------------------------------- validate

def read_dump(path: Path):
    """Frames of a drumlmp dump: list of (step, array[id, type, x, y, z, vx, vy, vz, r])."""
    import numpy as np

    frames = []
    for block in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        frames.append((int(lines[0]), np.array([ln.split() for ln in lines[8:]], dtype=float)))
    return frames


def lab_profile(run_dir: Path, half_width: float = 1.0, bin_size: float = 1.0) -> dict:
    """Engine-independent observables from the dumps: the lab-frame v_x(y) along x = 0
    (grains with |x_lab| < half_width), and the surface angle from the principal axes of the
    bed (its long axis' inclination), each frame a sample (mean, standard error)."""
    import numpy as np

    info = json.loads((run_dir / "drum.json").read_text())
    omega, dt, radius = info["omega"], info["dt"], info["radius"]
    edges = np.arange(-radius, radius + 1e-9, bin_size)
    per_frame, angles = [], []
    for step, a in read_dump(run_dir / info["dump_file"]):
        x, y, vx, vy = a[:, 2], a[:, 3], a[:, 5], a[:, 6]
        if info["frame"] == "drum":
            beta = -omega * step * dt
            c, s = np.cos(beta), np.sin(beta)
            x, y = c * x - s * y, s * x + c * y
            vx, vy = c * vx - s * vy + omega * y, s * vx + c * vy - omega * x
        sel = np.abs(x) < half_width
        idx = np.digitize(y[sel], edges) - 1
        prof = np.full(len(edges) - 1, np.nan)
        for k in range(len(edges) - 1):
            if np.count_nonzero(idx == k) >= 3:
                prof[k] = vx[sel][idx == k].mean()
        per_frame.append(prof)
        xy = np.column_stack([x, y]) - [x.mean(), y.mean()]
        w, vecs = np.linalg.eigh(xy.T @ xy)
        long_axis = vecs[:, np.argmax(w)]
        angles.append(abs(np.degrees(np.arctan2(long_axis[1], long_axis[0]))) % 180.0)
    prof = np.array(per_frame)
    n = np.sum(np.isfinite(prof), axis=0)
    with warnings.catch_warnings():  # empty bins (above the surface) are dropped below
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(prof, axis=0)
        err = np.nanstd(prof, axis=0, ddof=1) / np.sqrt(np.maximum(n, 1))
    ang = np.array([a if a <= 90 else 180 - a for a in angles])
    centres = 0.5 * (edges[1:] + edges[:-1])
    keep = n >= max(3, len(per_frame) // 2)
    return {"y": centres[keep].round(3).tolist(), "vx": mean[keep].round(5).tolist(),
            "vx_err": err[keep].round(5).tolist(), "frames": len(per_frame),
            "bed_axis_angle_deg": float(ang.mean()),
            "bed_axis_angle_err": float(ang.std(ddof=1) / np.sqrt(len(ang)))}


def compare(a: dict, b: dict, name_b: str = "liggghts") -> dict:
    import numpy as np

    out = {}
    for key in ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "delta_over_R"):
        ea, eb = a.get(key + "_err") or 0.0, b.get(key + "_err") or 0.0
        sigma = float(np.hypot(ea, eb))
        diff = b[key] - a[key]
        out[key] = {"lammps": a[key], "lammps_err": ea, name_b: b[key], name_b + "_err": eb,
                    "difference": diff, "difference_in_sigma": diff / sigma if sigma else None,
                    "agree_within_2_sigma": bool(sigma and abs(diff) <= 2 * sigma)}
    return out


def compare_profiles(pa: dict, pb: dict) -> dict:
    """chi2 of two v_x(y) profiles (per-frame standard errors: frames 0.5 tau apart are
    correlated, so these errors are too small and chi2 overstates the disagreement)."""
    import numpy as np

    common = sorted(set(pa["y"]) & set(pb["y"]))
    dv = np.array([pb["vx"][pb["y"].index(y)] - pa["vx"][pa["y"].index(y)] for y in common])
    sv = np.array([np.hypot(pa["vx_err"][pa["y"].index(y)], pb["vx_err"][pb["y"].index(y)])
                   for y in common])
    return {"bins": len(common), "chi2": float(np.sum((dv / np.maximum(sv, 1e-12)) ** 2)),
            "max_abs_difference": float(np.max(np.abs(dv))),
            "bed_axis_angle_difference": pb["bed_axis_angle_deg"] - pa["bed_axis_angle_deg"]}


def validate(args, argv: list[str]) -> int:
    import subprocess

    from drumlmp.analysis import analyze_run

    root = Path(args.runs)
    root.mkdir(parents=True, exist_ok=True)
    sets = ["--set", f"stages.production={args.production:g}"]
    dirs = {"lammps": root / "mini-lammps", "liggghts": root / "mini-liggghts"}
    procs = {}
    for engine, run_dir in dirs.items():
        done = (run_dir / "run.json").exists() and json.loads(
            (run_dir / "run.json").read_text()).get("status") == "done"
        if args.reuse and done:
            continue
        cmd = [sys.executable, "-m", "drumlmp.cli", "run", "mini", *sets, "-q", "--force",
               "--engine", engine, "-o", str(run_dir)]
        procs[engine] = subprocess.Popen(cmd)  # side by side: one core each
    for engine, proc in procs.items():
        if proc.wait() != 0:
            raise SystemExit(f"{engine} run failed")
    summaries, profiles, meta = {}, {}, {}
    for engine, run_dir in dirs.items():
        summaries[engine] = analyze_run(run_dir, figures=False)
        profiles[engine] = lab_profile(run_dir)
        m = json.loads((run_dir / "run.json").read_text())
        meta[engine] = {"wall_time": m.get("wall_time"), "total_steps": m.get("total_steps"),
                        "version": m.get("liggghts_version") or m.get("lammps_version")}
    compared = compare(summaries["lammps"], summaries["liggghts"])
    profile = compare_profiles(profiles["lammps"], profiles["liggghts"])
    control = None
    if args.control_seed is not None:
        run_dir = root / f"mini-lammps-seed{args.control_seed}"
        done = (run_dir / "run.json").exists() and json.loads(
            (run_dir / "run.json").read_text()).get("status") == "done"
        if not (args.reuse and done):
            subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", "mini", *sets, "--set",
                            f"fill.seed={args.control_seed}", "-q", "--force", "-o",
                            str(run_dir)], check=True)
        other = analyze_run(run_dir, figures=False)
        control = {"what": f"LAMMPS seed {args.control_seed} minus LAMMPS default seed",
                   "compared": compare(summaries["lammps"], other, "lammps_seed"),
                   "velocity_profile_x0": compare_profiles(profiles["lammps"],
                                                           lab_profile(run_dir))}
    result = {
        "benchmark": "benchmarks/bench_engines.py validate",
        "command": "python benchmarks/bench_engines.py " + " ".join(argv),
        "scene": {"preset": "mini", "overrides": {"stages.production": args.production}},
        "engines": meta,
        "analysis": "drumlmp.analysis.analyze_run (dumps), jackknife errors",
        "compared": compared,
        "velocity_profile_x0": {"lammps": profiles["lammps"],
                                "liggghts": profiles["liggghts"], **profile},
        "control_same_engine": control,
        "note": ("one run per engine; the runs differ in floating-point order from the first "
                 "contacts, so they are statistically, not step-by-step, comparable"),
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "engines_validation.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(compared, indent=2))
    print(f"v_x(y) at x = 0: {profile}")
    if control:
        print(json.dumps(control, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
