"""The cases of the accuracy-versus-cost studies (benchmarks/study_*.py) and running them.

* :func:`run_case` renders a scene into ``runs/studies/<name>`` and runs it in a child process
  (``python -m drumlmp.cli run DIR -q``), one at a time, and records its cost as CPU time:
  the child's user + system time (``resource.getrusage(RUSAGE_CHILDREN)``) and, per LAMMPS
  run stage, the loop time x "% CPU use" / 100 from log.lammps. A finished case with the same
  resolved scene is reused, not rerun.
* The analysis is drumlmp's own: :func:`window_summary` is
  ``drumlmp.analysis.pipeline.load_dataset(..., window=(t0, t1), nblocks=...)`` followed by
  ``analyze_dataset`` (observables and their block-jackknife errors over the frames of a time
  window); the per-frame surface angle and flowing-layer thickness are the data set's
  ``series``; the thermo rows come from ``drumlmp.lammps_log``; :func:`steady_of_run` hands
  them to ``drumlmp.analysis.steady.detect_steady``.

Units: d, tau = sqrt(d/g), sqrt(gd), degrees; CPU in seconds. Times are the run's clock (step x
dt, zero where the rotation starts).
"""

from __future__ import annotations

import json
import math
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from drumlmp import lammps_log, rundir

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "runs" / "studies"
RESULTS = ROOT / "runs" / "results"
KEYS = ("theta_top", "delta_theta", "delta_over_R", "flowing_layer_thickness",
        "overall_angle", "theta_bottom", "mass_flux_imbalance")
MAIN_KEYS = ("theta_top", "delta_theta", "delta_over_R", "flowing_layer_thickness")
KN0, GAMMA0, DT0 = 2e5, 50.0, 1e-4  # the paper's contact and time step


def soft_contact(kn: float, steps_per_tau_out: float = 0.5) -> dict:
    """Overrides for a softened contact at the paper's steps per collision and e_n:
    gamma_n = 50 sqrt(kn / 2e5) keeps gamma_n t_c (so e_n = 0.883) and dt = 1e-4 sqrt(2e5 / kn)
    keeps t_c/dt = 49.7; dt is then nudged so that ``steps_per_tau_out`` tau (the dump and
    thermo interval) is a whole number of steps."""
    scale = math.sqrt(KN0 / kn)
    dt = DT0 * scale
    dt = steps_per_tau_out / round(steps_per_tau_out / dt)
    return {"contact.kn": kn, "contact.gamma_n": GAMMA0 / scale, "numerics.dt": dt}


CPU_USE = re.compile(r"^([0-9.]+)% CPU use", re.M)


def _log_stages(log: Path) -> list[dict]:
    """Per LAMMPS run: steps, loop time [s], %CPU, CPU = loop x %CPU/100 [s] (the loop lines
    through drumlmp.lammps_log; the "% CPU use" line below each one, which it does not read)."""
    text = log.read_text(errors="replace")
    parts = text.split(lammps_log.LOOP_PREFIX + " ")[1:]
    stages = []
    for part in parts:
        loop = lammps_log.loops(lammps_log.LOOP_PREFIX + " " + part)
        pct = CPU_USE.search(part)
        if not loop or pct is None:
            continue
        seconds, _, nsteps, _ = loop[0]
        cpu = float(pct.group(1))
        stages.append({"steps": nsteps, "loop_s": seconds, "cpu_pct": cpu,
                       "cpu_s": seconds * cpu / 100.0})
    return stages


def _log_cost(run_dir: Path, dt: float) -> dict:
    """CPU per tau of the rotating stages (loop x %CPU), from log.lammps."""
    log = run_dir / rundir.LOG
    stages = _log_stages(log)
    rot = stages[1:]  # stage 0 is the settling
    rot_steps = sum(s["steps"] for s in rot)
    rot_cpu = sum(s["cpu_s"] for s in rot)
    loops = lammps_log.read_loops(log)
    return {"stages": stages, "dt": dt, "rotation_tau": rot_steps * dt,
            "cpu_s_per_tau": rot_cpu / (rot_steps * dt) if rot_steps else math.nan,
            "settle_cpu_s": stages[0]["cpu_s"] if stages else math.nan,
            "lammps_cpu_s": sum(s["cpu_s"] for s in stages),
            "n_atoms": loops[0].atoms if loops else None}


def same_scene(stored: dict, new: dict) -> bool:
    """The stored scene equals the new one on every field it has (the schema may have grown
    since, e.g. a [liggghts] section that a LAMMPS deck does not use)."""
    try:
        return bool(stored) and all(new[sec][k] == v for sec, vals in stored.items()
                                    for k, v in vals.items())
    except KeyError:
        return False


def run_case(name: str, overrides: dict, base: str = "mini", force: bool = False) -> dict:
    """Render and run one case serially; return its cost record (also RUNDIR/cost.json)."""
    from drumlmp.render import render
    from drumlmp.scene import load_scene

    scene = load_scene(base, overrides)
    run_dir = RUNS / name
    cost_path = run_dir / "cost.json"
    if not force and cost_path.exists():
        cost = json.loads(cost_path.read_text())
        if same_scene(cost.get("scene") or {}, scene.to_dict()):
            cost.update(_log_cost(run_dir, scene.numerics.dt))
            return cost
    RUNS.mkdir(parents=True, exist_ok=True)
    render(scene, run_dir, overwrite=True)
    pair = next(ln for ln in (run_dir / rundir.DECK).read_text().splitlines()
                if ln.startswith("pair_style"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q"],
                   check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    child_cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    cost = {"name": name, "overrides": overrides, "scene": scene.to_dict(), "pair_style": pair,
            "child_cpu_s": child_cpu, "wall_s": wall, **_log_cost(run_dir, scene.numerics.dt)}
    cost_path.write_text(json.dumps(cost, indent=1) + "\n")
    print(f"[{name}] {child_cpu:.1f} s CPU (child), {cost['cpu_s_per_tau']:.3f} s CPU/tau "
          f"rotating, {pair}", flush=True)
    return cost


# ----------------------------------------------------------------------------- analysis


def production(run_dir: Path, window: tuple[float, float] | None = None,
               nblocks: int | None = None):
    """The run's dump frames as drumlmp's data set (``window``: only those with
    t0 <= t <= t1; ``nblocks``: jackknife blocks, default up to 10)."""
    from drumlmp.analysis.pipeline import load_dataset
    from drumlmp.analysis.readers import load_run_info

    return load_dataset(load_run_info(Path(run_dir)), "dumps", window=window, nblocks=nblocks)


def window_summary(run_dir: Path, window: tuple[float, float] | None = None,
                   nblocks: int | None = None) -> dict:
    """Observables of :data:`KEYS` and their jackknife errors (``<key>_err``) from the frames
    of ``window`` (the whole production stage when None), with the time of the first and last
    frame used (t0, t1) and their number (frames)."""
    from drumlmp.analysis.pipeline import analyze_dataset

    s = analyze_dataset(production(run_dir, window, nblocks)).summary
    out = {"t0": s["time_span"][0], "t1": s["time_span"][1], "frames": s["frames_used"]}
    for k in KEYS:
        out[k] = s[k]
        out[k + "_err"] = s[k + "_err"]
    return out


def thermo_series(run_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time [tau] since the start of rotation, kinetic energy [mgd]) of the rotation stages,
    each time once (a stage's first row repeats the previous stage's last)."""
    runs = lammps_log.thermo_runs(Path(run_dir) / rundir.LOG)
    t, ke, seen = [], [], set()
    for run in runs[1:]:  # the first run is the settling
        for when, k in zip(run["Time"], run["KinEng"], strict=False):
            if when not in seen:
                seen.add(when)
                t.append(when)
                ke.append(k)
    return np.array(t), np.array(ke)


def deviation(value: float, ref: float, err: float, ref_err: float) -> float:
    """|value - ref| in units of the combined standard error."""
    s = math.hypot(err if np.isfinite(err) else 0.0, ref_err if np.isfinite(ref_err) else 0.0)
    return abs(value - ref) / s if s > 0 else math.nan


# ----------------------------------------------------------------------------- the cases

LONG = {"stages.equilibrate": 0.0, "stages.production": 80.0, "output.dump_interval": 0.5,
        "output.thermo_interval": 0.5, "output.average_interval": 0.0}
SIZE = {**LONG, "stages.production": 60.0}
FR_MINI = 16.0 * 0.02**2  # 6.4e-3


def stiffness_cases() -> dict[str, dict]:
    return {
        "kn2e4": {**LONG, **soft_contact(2e4)},
        "kn2e3": {**LONG, **soft_contact(2e3)},
        "kn2e5": dict(LONG),  # the reference: paper contact, dt = 1e-4 (49.7 steps/collision)
        "kn2e5_n20": {**LONG, "numerics.dt": 2.5e-4},
        "kn2e5_n10": {**LONG, "numerics.dt": 5e-4, "numerics.min_steps_per_collision": 5.0},
    }


def size_cases(kn: float) -> dict[str, dict]:
    """R = 10, 16, 24 d (W = 5 d) at Omega = 0.02, 0.01 and at the mini's two Froude numbers
    (Fr = 6.4e-3 and 1.6e-3, i.e. Omega = 0.02 and 0.01 at R = 16)."""
    soft = soft_contact(kn) if kn != KN0 else {}
    tag = f"kn{kn:.0e}".replace("+0", "").replace("+", "")
    out = {}
    for R in (10.0, 16.0, 24.0):
        omegas = {0.02, 0.01, round(math.sqrt(FR_MINI / R), 5),
                  round(math.sqrt(FR_MINI / 4 / R), 5)}
        for om in sorted(omegas):
            if R == 16.0 and om == 0.02 and f"kn{kn:.0e}" in ("kn2e+04", "kn2e+03", "kn2e+05"):
                name = {2e4: "kn2e4", 2e3: "kn2e3", 2e5: "kn2e5"}[kn]
                out[name] = stiffness_cases()[name]  # the stiffness run (80 tau) serves
                continue
            out[f"size_R{R:g}_om{om:g}_{tag}"] = {**SIZE, **soft, "drum.radius": R,
                                                  "drum.omega": om}
    return out


def width_cases(kn: float) -> dict[str, dict]:
    soft = soft_contact(kn) if kn != KN0 else {}
    tag = f"kn{kn:.0e}".replace("+0", "").replace("+", "")
    return {f"size_R10_W10_om0.02_{tag}": {**SIZE, **soft, "drum.radius": 10.0,
                                            "drum.width": 10.0}}


# ----------------------------------------------------------------------------- per run


def steady_of_run(run_dir: Path, ds=None) -> dict:
    """The steady-state detector on a run: the per-frame overall surface angle and
    flowing-layer thickness of the data set (``ds``, default the whole production stage) and
    the kinetic energy of the thermo rows. Returns detect_steady's dict plus the series."""
    from drumlmp.analysis import steady

    ds = ds if ds is not None else production(run_dir)
    t = ds.series["time"]
    ang, layer = ds.series["overall_angle"], ds.series["flowing_layer_thickness"]
    tk, ke = thermo_series(run_dir)
    res = steady.detect_steady({"overall_angle": (t, ang),
                                "flowing_layer_thickness": (t, layer),
                                "kinetic_energy": (tk, ke)})
    res["series_data"] = {"t_frames": t.tolist(), "overall_angle": ang.tolist(),
                          "flowing_layer_thickness": layer.tolist(),
                          "t_thermo": tk.tolist(), "kinetic_energy": ke.tolist()}
    return res


def strip_scan(res: dict) -> dict:
    """detect_steady's dict without the per-window details (for the committed JSON)."""
    out = {k: v for k, v in res.items() if k not in ("series", "series_data")}
    out["series"] = {}
    for name, s in res["series"].items():
        s = dict(s)
        scan = s.pop("scan")
        s["inefficiency"] = scan["inefficiency"]
        s["window_samples"] = scan["window_samples"]
        s["reference_drift_z"] = scan["reference_drift_z"]
        out["series"][name] = s
    return out


def replica_cases() -> dict[str, dict]:
    """Same state points from another random packing (fill.seed): the seed-to-seed spread
    against the jackknife errors."""
    return {"kn2e5_seed2": {**LONG, "fill.seed": 4242},
            "kn2e4_seed2": {**LONG, **soft_contact(2e4), "fill.seed": 4242}}
