"""Both engines on the same drum: speed (atom-steps/s on 1 and 2 ranks) and cross-validation.

    .venv/bin/python benchmarks/bench_engines.py speed [--ranks 1 2] [--repeat 1]
    .venv/bin/python benchmarks/bench_engines.py validate [--seeds 1 2 3] [--jobs 2] [--reuse]

``validate`` runs the cohesionless mini drum with the mini preset's own protocol (settle,
equilibration and production as drumlmp/presets/mini.toml has them; only fill.seed is set) on
both engines for each seed, ``--jobs`` runs at a time on one core each, skipping with
``--reuse`` the runs that finished already (runs/engines-validation/mini-ENGINE-seedN). Each run
is analysed with ``drumlmp.analysis.analyze_run`` and, from the dumps themselves, the lab-frame
velocity profile v_x(y) along the vertical line x = 0 and the bed's principal-axis angle. For
every quantity (theta_top, theta_bottom, delta_theta, overall_angle, delta/R, the flowing-layer
thickness, the bed axis angle): per engine the mean over seeds, its error from the seeds'
scatter (std/sqrt(n)) and the mean quoted (jackknife) error of one run, and the difference
between the engines in units of the combined seed-scatter error (with Welch's p); for the
profile a chi^2 over the bins with the seed-scatter errors per bin (dof = bins) and a
permutation p-value. Writes ``engines_validation.json`` and ``engines_validation.csv``.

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
import sys
import tempfile
import time
import warnings
from pathlib import Path

from drumlmp.lammps_log import read_loops

SCENE = {"stages.equilibrate": 4.0, "stages.production": 0.5, "fill.settle_time": 1.0,
         "output.dump_interval": 0.0, "output.average_interval": 0.0,
         "output.thermo_interval": 0.5}


def loop_rate(log: Path) -> tuple[float, int, float]:
    """(atom-steps/s, steps, loop seconds) summed over the runs of one log."""
    atom_steps, steps, seconds = 0.0, 0, 0.0
    for t, _procs, n, atoms in read_loops(log):
        atom_steps += atoms * n
        steps += n
        seconds += t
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
    v.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3], help="fill.seed values")
    v.add_argument("--engines", nargs=2, default=list(ENGINES))
    v.add_argument("--production", type=float, default=None,
                   help="tau of production (default: the mini preset's)")
    v.add_argument("--jobs", type=int, default=2, help="runs at a time (one core each)")
    v.add_argument("--runs", default="runs/engines-validation", help="run directories")
    v.add_argument("--reuse", action="store_true", help="analyse finished runs found there")
    v.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="extra scene override for both engines (smoke tests; recorded)")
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


QUANTITIES = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "delta_over_R",
              "flowing_layer_thickness")
ENGINES = ("lammps", "liggghts")


def seed_stats(values: list[float], quoted: list[float]) -> dict:
    """Mean over seeds, its error from the seeds' scatter (std/sqrt(n)) and the mean quoted
    (jackknife) error of one run."""
    import numpy as np

    v, q = np.asarray(values, float), np.asarray(quoted, float)
    n = len(v)
    std = float(v.std(ddof=1)) if n > 1 else float("nan")
    jk = float(np.nanmean(q)) if np.isfinite(q).any() else float("nan")
    return {"values": v.tolist(), "quoted_errs": q.tolist(), "mean": float(v.mean()),
            "seed_std": std, "seed_err": std / np.sqrt(n), "quoted_err_mean": jk,
            "seed_std_over_quoted_err": std / jk if jk else None}


def compare_stats(a: dict, b: dict) -> dict:
    """b minus a in units of the combined seed-scatter error, and Welch's t-test p-value
    (few seeds: a 2 sigma difference is not a 95 % one)."""
    import numpy as np
    from scipy import stats

    diff = b["mean"] - a["mean"]
    sigma = float(np.hypot(a["seed_err"], b["seed_err"]))
    p = float(stats.ttest_ind(b["values"], a["values"], equal_var=False).pvalue) \
        if sigma > 0 and len(a["values"]) > 1 and len(b["values"]) > 1 else None
    return {"difference": diff, "sigma": sigma,
            "difference_in_sigma": diff / sigma if sigma else None, "welch_p": p,
            "agree_within_2_sigma": bool(sigma and abs(diff) <= 2 * sigma)}


def profile_stats(profiles: list[dict], y: list[float]) -> dict:
    """Per bin (y): the seeds' mean of v_x and its error from their scatter."""
    import numpy as np

    m = np.array([[p["vx"][p["y"].index(v)] for v in y] for p in profiles])
    n = len(profiles)
    return {"y": list(y), "vx": m.mean(axis=0).round(5).tolist(),
            "vx_seed_err": (m.std(axis=0, ddof=1) / np.sqrt(n)).round(5).tolist()
            if n > 1 else [None] * len(y),
            "vx_quoted_err_mean": np.mean([[p["vx_err"][p["y"].index(v)] for v in y]
                                           for p in profiles], axis=0).round(5).tolist(),
            "per_seed_vx": m.round(5).tolist()}


def profile_chi2(a_runs: list[dict], b_runs: list[dict], y: list[float]) -> float:
    import numpy as np

    def arr(runs):
        return np.array([[p["vx"][p["y"].index(v)] for v in y] for p in runs])

    a, b = arr(a_runs), arr(b_runs)
    sig = np.hypot(a.std(axis=0, ddof=1) / np.sqrt(len(a)), b.std(axis=0, ddof=1) /
                   np.sqrt(len(b)))
    return float(np.sum(((b.mean(axis=0) - a.mean(axis=0)) / np.maximum(sig, 1e-12)) ** 2))


def compare_profile_sets(a_runs: list[dict], b_runs: list[dict]) -> dict:
    """chi^2 of the two engines' seed-mean v_x(y) profiles over the bins every run has, each
    bin weighted by its seed-scatter error. With n seeds an error comes from n - 1 degrees of
    freedom, so chi^2/dof of two equal engines is well above 1 (and the bins of one run are
    correlated): the p-value is from the permutations of the runs between the engines."""
    import itertools

    import numpy as np

    y = sorted(set.intersection(*(set(p["y"]) for p in a_runs + b_runs)))
    chi2 = profile_chi2(a_runs, b_runs, y)
    runs, na = a_runs + b_runs, len(a_runs)
    perm = []
    for pick in itertools.combinations(range(len(runs)), na):
        rest = [runs[i] for i in range(len(runs)) if i not in pick]
        perm.append(profile_chi2([runs[i] for i in pick], rest, y))
    pa, pb = profile_stats(a_runs, y), profile_stats(b_runs, y)
    dv = np.array(pb["vx"]) - np.array(pa["vx"])
    return {"bins": len(y), "dof": len(y), "chi2": chi2, "chi2_per_dof": chi2 / len(y),
            "permutation_p": float(np.mean(np.array(perm) >= chi2 - 1e-12)),
            "permutations": len(perm),
            "max_abs_difference": float(np.max(np.abs(dv))),
            "lammps": pa, "liggghts": pb}


def run_dir_of(root: Path, engine: str, seed: int) -> Path:
    return root / f"mini-{engine}-seed{seed}"


def finished(run_dir: Path) -> bool:
    try:
        return json.loads((run_dir / "run.json").read_text()).get("status") == "done"
    except (OSError, ValueError):
        return False


def run_all(jobs: list[tuple[str, int, Path]], parallel: int, extra: list[str]) -> None:
    """Run the (engine, seed, dir) jobs, ``parallel`` at a time, one core each; a progress line
    per start and end."""
    import os
    import subprocess

    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    queue, running, total, done = list(jobs), {}, len(jobs), 0
    while queue or running:
        while queue and len(running) < parallel:
            engine, seed, run_dir = queue.pop(0)
            cmd = [sys.executable, "-m", "drumlmp.cli", "run", "mini", "--set",
                   f"fill.seed={seed}", *extra, "-q", "--force", "--engine", engine, "-o",
                   str(run_dir)]
            log = open(run_dir.parent / f"{run_dir.name}.out", "w")  # noqa: SIM115
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
            running[proc] = (engine, seed, run_dir, time.perf_counter(), log)
            print(f"[{done + len(running)}/{total}] started {engine} seed {seed} -> {run_dir}",
                  flush=True)
        time.sleep(2.0)
        for proc in [p for p in running if p.poll() is not None]:
            engine, seed, run_dir, t0, log = running.pop(proc)
            log.close()
            done += 1
            status = "done" if proc.returncode == 0 else f"FAILED (exit {proc.returncode})"
            print(f"[{done}/{total}] {engine} seed {seed} {status} in "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
            if proc.returncode != 0:
                for other in running:
                    other.wait()
                raise SystemExit(f"{engine} seed {seed} failed: see {run_dir.parent}/"
                                 f"{run_dir.name}.out")


def validate(args, argv: list[str]) -> int:
    from drumlmp.analysis import analyze_run
    from drumlmp.scene import load_scene, parse_override

    root = Path(args.runs)
    root.mkdir(parents=True, exist_ok=True)
    sets = ([f"stages.production={args.production:g}"] if args.production else []) + args.set
    extra = [w for kv in sets for w in ("--set", kv)]
    scene = load_scene("mini", dict(parse_override(kv) for kv in sets))
    st = scene.stages
    protocol = {"preset": "mini", "settle_time": scene.fill.settle_time, "tilt": scene.fill.tilt,
                "equilibrate": st.equilibrate, "stop_when_steady": st.stop_when_steady,
                "production": st.production, "dump_interval": scene.output.dump_interval,
                "dt": scene.numerics.dt, "seeds": args.seeds,
                "overrides": ["fill.seed=<seed>", *sets]}
    jobs = [(e, s, run_dir_of(root, e, s)) for s in args.seeds for e in args.engines]
    todo = [j for j in jobs if not (args.reuse and finished(j[2]))]
    for e, s, d in jobs:
        if (e, s, d) not in todo:
            print(f"reused {e} seed {s}: {d}", flush=True)
    run_all(todo, args.jobs, extra)

    per_run: dict[str, list[dict]] = {e: [] for e in args.engines}
    for engine, seed, run_dir in jobs:
        summary = analyze_run(run_dir, figures=False)
        prof = lab_profile(run_dir)
        m = json.loads((run_dir / "run.json").read_text())
        per_run[engine].append({
            "seed": seed, "run_dir": str(run_dir), "summary": summary, "profile": prof,
            "wall_time": m.get("wall_time"), "total_steps": m.get("total_steps"),
            "version": m.get("liggghts_version") or m.get("lammps_version")})
        print(f"analysed {engine} seed {seed}: theta_top {summary['theta_top']:.2f}, overall "
              f"{summary['overall_angle']:.2f}, delta/R {summary['delta_over_R']:.3f}",
              flush=True)
    a, b = args.engines
    quantities = {}
    for key in QUANTITIES:
        st_a = seed_stats([r["summary"][key] for r in per_run[a]],
                          [r["summary"].get(key + "_err", float("nan")) for r in per_run[a]])
        st_b = seed_stats([r["summary"][key] for r in per_run[b]],
                          [r["summary"].get(key + "_err", float("nan")) for r in per_run[b]])
        quantities[key] = {a: st_a, b: st_b, **compare_stats(st_a, st_b)}
    st_a = seed_stats([r["profile"]["bed_axis_angle_deg"] for r in per_run[a]],
                      [r["profile"]["bed_axis_angle_err"] for r in per_run[a]])
    st_b = seed_stats([r["profile"]["bed_axis_angle_deg"] for r in per_run[b]],
                      [r["profile"]["bed_axis_angle_err"] for r in per_run[b]])
    quantities["bed_axis_angle"] = {a: st_a, b: st_b, **compare_stats(st_a, st_b)}
    profile = compare_profile_sets([r["profile"] for r in per_run[a]],
                                   [r["profile"] for r in per_run[b]])
    result = {
        "benchmark": "benchmarks/bench_engines.py validate",
        "command": "python benchmarks/bench_engines.py " + " ".join(argv),
        "protocol": protocol,
        "analysis": ("drumlmp.analysis.analyze_run on the dumps (quoted errors: jackknife over "
                     "blocks of one run); bed_axis_angle and v_x(y) at |x| < 1 d from the dumps "
                     "by this script (quoted errors: per-frame standard errors)"),
        "errors": ("seed_err = std over seeds / sqrt(n seeds); differences are in units of "
                   "hypot(seed_err_lammps, seed_err_liggghts); welch_p from Welch's t-test"),
        "quantities": quantities,
        "velocity_profile_x0": profile,
        "runs": {e: [{k: v for k, v in r.items() if k not in ("summary", "profile")}
                     | {"summary": {k: r["summary"].get(k) for k in QUANTITIES} |
                        {k + "_err": r["summary"].get(k + "_err") for k in QUANTITIES},
                        "bed_axis_angle_deg": r["profile"]["bed_axis_angle_deg"]}
                     for r in runs] for e, runs in per_run.items()},
        "before": BEFORE,
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "engines_validation.json").write_text(json.dumps(result, indent=2) + "\n")
    rows = []
    for key, q in quantities.items():
        rows.append({"quantity": key, **{f"{e}_{f}": q[e][f] for e in (a, b)
                                         for f in ("mean", "seed_err", "quoted_err_mean")},
                     "difference": q["difference"], "difference_in_sigma":
                     q["difference_in_sigma"], "welch_p": q["welch_p"], "chi2": "", "dof": ""})
    rows.append({"quantity": "vx_profile_x0", **{f"{e}_{f}": "" for e in (a, b)
                                                   for f in ("mean", "seed_err",
                                                             "quoted_err_mean")},
                 "difference": profile["max_abs_difference"], "difference_in_sigma": "",
                 "welch_p": profile["permutation_p"], "chi2": profile["chi2"],
                 "dof": profile["dof"]})
    with open(out / "engines_validation.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    def f(x, fmt):
        return format(x, fmt) if isinstance(x, float) and x == x else "-"

    print(f"{'quantity':24s} {a:>22s} {b:>22s}  diff/sigma  welch_p")
    for key, q in quantities.items():
        print(f"{key:24s} {f(q[a]['mean'], '10.4f')} +- {f(q[a]['seed_err'], '7.4f')} "
              f"{f(q[b]['mean'], '10.4f')} +- {f(q[b]['seed_err'], '7.4f')}  "
              f"{f(q['difference_in_sigma'], '+9.2f')}  {f(q['welch_p'], '.3f')}")
    print(f"v_x(y) at x = 0: chi2 = {profile['chi2']:.1f} over {profile['dof']} bins, "
          f"permutation p = {profile['permutation_p']:.2f} ({profile['permutations']} splits)")
    return 0


# the stale single-run comparison this replaced (10 tau of equilibration, seed 2009, one run per
# engine, differences in units of the combined jackknife error)
BEFORE = {
    "protocol": "mini with stages.equilibrate = 10 tau (production 20 tau), fill.seed 2009, one "
                "run per engine; sigma = hypot of the two runs' jackknife errors",
    "lammps": {"theta_top": [23.69, 0.98], "theta_bottom": [33.56, 0.52],
               "delta_theta": [-9.87, 1.24], "overall_angle": [27.22, 0.28],
               "delta_over_R": [0.313, 0.013], "bed_axis_angle": 27.77},
    "liggghts": {"theta_top": [22.17, 0.57], "theta_bottom": [32.04, 0.58],
                 "delta_theta": [-9.88, 1.03], "overall_angle": [28.21, 0.19],
                 "delta_over_R": [0.306, 0.009], "bed_axis_angle": 28.25},
    "difference_in_jackknife_sigma": {"theta_top": -1.34, "theta_bottom": -1.95,
                                      "delta_theta": 0.00, "overall_angle": 2.93,
                                      "delta_over_R": -0.44},
    "velocity_profile_x0": {"chi2": 169.4, "bins": 14,
                            "errors": "per-frame standard errors of one run"},
    "lammps_seed_7_minus_seed_2009_in_jackknife_sigma": {
        "theta_top": -1.50, "theta_bottom": -3.55, "delta_theta": 0.92, "overall_angle": 0.34,
        "delta_over_R": 0.41, "velocity_profile_x0_chi2": 62.7},
}


if __name__ == "__main__":
    raise SystemExit(main())
