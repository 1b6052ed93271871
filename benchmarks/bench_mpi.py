"""1 against 2 MPI ranks (the mpich wheel's mpirun) on a drum of >= 2e4 grains, a short run
through `lmp -in`, alternated and repeated. Writes runs/results/mpi.json.

    .venv/bin/python benchmarks/bench_mpi.py [--repeats 2] [--tau 0.1]
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path, mpirun_path
from drumlmp.physics import grain_count
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def loop(run_dir: Path, np: int) -> float:
    cmd = [str(lmp_path()), "-in", "in.drum", "-screen", "none", "-log", "log.lammps"]
    if np > 1:
        cmd = [str(mpirun_path()), "-np", str(np), *cmd]
    subprocess.run(cmd, cwd=run_dir, env=child_env(), check=True)
    return float(re.findall(r"^Loop time of ([0-9.eE+-]+)", (run_dir / "log.lammps").read_text(),
                            re.M)[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--tau", type=float, default=0.1)
    parser.add_argument("--settle", type=float, default=0.5)
    args = parser.parse_args()
    scene = load_scene("mini", {"drum.radius": 40.0, "drum.width": 10.0, "fill.tilt": 0.0,
                                "fill.settle_time": args.settle, "stages.equilibrate": 0.0,
                                "stages.production": args.tau, "output.dump_interval": 0.0,
                                "output.average_interval": 0.0, "output.thermo_interval": 0.05})
    n = grain_count(scene)
    assert n >= 20000, n
    t1, t2 = [], []
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = render(scene, Path(tmp) / "run")
        for _ in range(args.repeats):
            t1.append(loop(run_dir, 1))
            t2.append(loop(run_dir, 2))
    speedups = [a / b for a, b in zip(t1, t2)]
    result = {"grains": n, "timed_tau": args.tau, "loop_1_rank_s": t1, "loop_2_ranks_s": t2,
              "speedup_median": statistics.median(speedups), "speedups": speedups,
              "note": "the machine's 2 cores are shared with other jobs"}
    print(f"{n} grains: 1 rank {statistics.median(t1):.2f} s, 2 ranks {statistics.median(t2):.2f}"
          f" s; speedup median {result['speedup_median']:.2f}")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "mpi.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
