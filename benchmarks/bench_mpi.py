"""1 against 2 MPI ranks (the mpich wheel's mpirun) on a settled, flowing drum of >= 2e4 grains.

The drum (the mini preset at R = 40 d, W = 10 d) is rendered, settled and set flowing once (on
2 ranks), and saved with write_restart; each variant then runs the same steps of rotation from
that restart with the deck's physics and load balancing, through `lmp -in`, alternated and
repeated. Writes runs/results/mpi.json, or with --cohesion A (a cohesive drum: A = 0.056 is the
paper's A = 0.2 at R = 40 d, R/l_c = 9.7) runs/results/mpi_cohesive.json. With --from-run
RUN_DIR it times a finished run's own flowing bed instead (its final.restart and its deck, copied
into a temporary folder; RUN_DIR is only read) and writes runs/results/mpi_<scene name>.json.

    .venv/bin/python benchmarks/bench_mpi.py [--repeats 3] [--steps 5000] [--cohesion 0.056]
    .venv/bin/python benchmarks/bench_mpi.py --from-run RUN_DIR [--steps 2000]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path, mpirun_path
from drumlmp.lammps_log import read_loops
from drumlmp.physics import grain_count
from drumlmp.render import render
from drumlmp.rundir import is_ours, status
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def lmp(run_dir: Path, deck: str, np: int) -> float:
    cmd = [str(lmp_path()), "-in", deck, "-screen", "none", "-log", f"log.{deck}.{np}"]
    if np > 1:
        cmd = [str(mpirun_path()), "-np", str(np), *cmd]
    subprocess.run(cmd, cwd=run_dir, env=child_env(), check=True)
    return read_loops(run_dir / f"log.{deck}.{np}")[-1].seconds


def continuation(deck: str, steps: int) -> str:
    """The rendered deck's physics, continued from settled.restart for ``steps`` steps: the
    last gravity the deck sets (the settling stage's tilted one is undone by an unfix)."""
    keep = []
    for line in deck.splitlines():
        word = line.split()[0] if line.split() else ""
        if word in ("pair_style", "pair_coeff", "neighbor", "neigh_modify", "timestep",
                    "group", "variable", "compute", "thermo_style", "thermo_modify"):
            keep.append(line)
        elif word == "fix" and line.split()[3] not in ("halt", "ave/chunk"):
            keep.append(line)
    gravity = [i for i, ln in enumerate(keep) if ln.split()[:2] == ["fix", "gravity"]]
    body = "\n".join(ln for i, ln in enumerate(keep) if i not in gravity[:-1])
    return f"read_restart settled.restart\ncomm_modify vel yes\n{body}\nthermo 1000\nrun {steps}\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--cohesion", type=float, default=0.0, help="cohesion.A (0: none)")
    parser.add_argument("--from-run", type=Path, default=None,
                        help="time this finished run's flowing bed (final.restart) instead")
    args = parser.parse_args()
    if args.from_run is not None:
        from_run(args.from_run, args.repeats, args.steps)
        return
    overrides = {"drum.radius": 40.0, "drum.width": 10.0, "fill.settle_time": 12.0,
                 "stages.equilibrate": 0.0, "stages.production": 2.0,
                 "output.dump_interval": 0.0, "output.average_interval": 0.0,
                 "output.thermo_interval": 1.0}  # fmt: skip
    if args.cohesion > 0:
        overrides["cohesion.A"] = args.cohesion
    scene = load_scene("mini", overrides)
    n = grain_count(scene)
    assert n >= 20000, n
    t1, t2 = [], []
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = render(scene, Path(tmp) / "run")
        deck = (run_dir / "in.drum").read_text()
        (run_dir / "in.drum").write_text(deck + "\nwrite_restart settled.restart\n")
        lmp(run_dir, "in.drum", 2)
        (run_dir / "in.timed").write_text(continuation(deck, args.steps))
        for _ in range(args.repeats):
            t1.append(lmp(run_dir, "in.timed", 1))
            t2.append(lmp(run_dir, "in.timed", 2))
    speedups = [a / b for a, b in zip(t1, t2, strict=True)]
    atoms = n + 0  # grains; the wall grains add to both sides alike
    result = {"grains": atoms, "steps": args.steps, "loop_1_rank_s": t1, "loop_2_ranks_s": t2,
              "speedup_median": statistics.median(speedups), "speedups": speedups,
              "efficiency_median": statistics.median(speedups) / 2.0,
              "drum": "mini at R = 40 d, W = 10 d: settled 12 tau, 2 tau of rotation, then timed",
              "cohesion_A": args.cohesion,
              "command": "python benchmarks/bench_mpi.py"
              + (f" --cohesion {args.cohesion}" if args.cohesion > 0 else "")}
    print(f"{n} grains, {args.steps} steps: 1 rank {statistics.median(t1):.2f} s, 2 ranks "
          f"{statistics.median(t2):.2f} s; speed-up median {result['speedup_median']:.2f} "
          f"({', '.join(f'{s:.2f}' for s in speedups)})")
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = "mpi_cohesive.json" if args.cohesion > 0 else "mpi.json"
    (RESULTS / name).write_text(json.dumps(result, indent=2) + "\n")


def from_run(source: Path, repeats: int, steps: int) -> None:
    if source.is_symlink() or not is_ours(source) or status(source) != "done":
        raise SystemExit(f"--from-run {source}: not a finished run directory drumlmp made")
    scene = load_scene(str(source / "scene.toml"))
    n = grain_count(scene)
    t1, t2 = [], []
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp)
        shutil.copyfile(source / "final.restart", run_dir / "settled.restart")
        deck = (source / "in.drum").read_text()
        (run_dir / "in.timed").write_text(continuation(deck, steps))
        lmp(run_dir, "in.timed", 2)  # warm the page cache and the plugin load
        for _ in range(repeats):
            t1.append(lmp(run_dir, "in.timed", 1))
            t2.append(lmp(run_dir, "in.timed", 2))
    speedups = [a / b for a, b in zip(t1, t2, strict=True)]
    rate = [n * steps / t for t in t1]
    result = {"grains": n, "steps": steps, "loop_1_rank_s": t1, "loop_2_ranks_s": t2,
              "speedup_median": statistics.median(speedups), "speedups": speedups,
              "efficiency_median": statistics.median(speedups) / 2.0,
              "grain_steps_per_cpu_s_1_rank_median": statistics.median(rate),
              "drum": f"{scene.scene.name}: the flowing bed of a finished run at its end "
              f"(final.restart), R = {scene.drum.radius:g} d, W = {scene.drum.width:g} d, "
              f"A = {scene.cohesion.A:g}, k_n = {scene.contact.kn:g}, "
              f"rotation = {scene.drum.rotation}",
              "command": f"python benchmarks/bench_mpi.py --from-run RUN_DIR --steps {steps}"}
    print(f"{n} grains, {steps} steps: 1 rank {statistics.median(t1):.2f} s, 2 ranks "
          f"{statistics.median(t2):.2f} s; speed-up median {result['speedup_median']:.2f} "
          f"({', '.join(f'{s:.2f}' for s in speedups)})")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"mpi_{scene.scene.name}.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
