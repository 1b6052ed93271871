"""What drumlmp's deck and runner cost over plain LAMMPS (medians of alternating repeats).

1. The rendered A = 0 mini deck against a hand-written minimal deck of the same physics
   (same data file, same steps, rotating gravity), both through the wheel's `lmp -in`:
   ratio of LAMMPS loop times.
2. `drumlmp run` (in-process, progress bar) against `lmp -in` on the same rendered deck:
   ratio of wall times.

Writes runs/results/deck_overhead.json.

    .venv/bin/python benchmarks/bench_deck_overhead.py [--repeats 3] [--tau 2]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.lammps_log import read_loops
from drumlmp.render import render
from drumlmp.runner import execute_deck
from drumlmp.scene import load_scene

MINIMAL = """units lj
atom_style sphere
boundary f f p
newton off
comm_modify vel yes
read_data data.drum
group grains type 1
group wall type 2
pair_style gran/hooke/history 200000 57142.857142857 50 0 0.5 0
pair_coeff * *
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes exclude group wall wall
timestep 0.0001
fix 1 wall freeze
fix 2 grains nve/sphere
variable gx equal sin(0.02*time)
variable gy equal -cos(0.02*time)
fix 3 grains gravity 1.0 vector v_gx v_gy 0.0
thermo 1000
run {steps}
"""


RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def loop_time(log: Path) -> float:
    return sum(loop.seconds for loop in read_loops(log))


def lmp_in(run_dir: Path, deck: str = "in.drum") -> float:
    start = time.perf_counter()
    subprocess.run([str(lmp_path()), "-in", deck, "-screen", "none", "-log", "log.lammps"],
                   cwd=run_dir, env=child_env(), check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tau", type=float, default=2.0, help="simulated rotation per run")
    args = parser.parse_args()
    # a settled, flowing start is not needed for a cost comparison: both decks run the same
    # steps from the same initial configuration
    scene = load_scene("mini", {"fill.settle_time": 0.0, "stages.equilibrate": 0.0,
                                "stages.production": args.tau, "output.dump_interval": 0.0,
                                "output.average_interval": 0.0, "output.thermo_interval": 0.1})
    steps = round(args.tau / scene.numerics.dt)
    with tempfile.TemporaryDirectory() as tmp:
        rendered = render(scene, Path(tmp) / "rendered")
        (rendered / "in.minimal").write_text(MINIMAL.format(steps=steps))
        deck_ratio, runner_ratio = [], []
        for _ in range(args.repeats):
            lmp_in(rendered, "in.minimal")
            t_min = loop_time(rendered / "log.lammps")
            wall_lmp = lmp_in(rendered)
            t_deck = loop_time(rendered / "log.lammps")
            start = time.perf_counter()
            execute_deck(rendered, progress=True)
            wall_runner = time.perf_counter() - start
            deck_ratio.append(t_deck / t_min)
            runner_ratio.append(wall_runner / wall_lmp)
            print(f"minimal deck {t_min:.2f} s, rendered deck {t_deck:.2f} s (loop); "
                  f"lmp -in {wall_lmp:.2f} s, drumlmp run {wall_runner:.2f} s (wall)")
    print(f"rendered / hand-written minimal deck (A = 0, {steps} steps): median "
          f"{statistics.median(deck_ratio):.3f}  ({', '.join(f'{r:.3f}' for r in deck_ratio)})")
    print(f"drumlmp run / lmp -in (same deck):                 median "
          f"{statistics.median(runner_ratio):.3f}  ({', '.join(f'{r:.3f}' for r in runner_ratio)})")
    result = {
        "steps": steps, "repeats": args.repeats,
        "rendered_over_minimal_loop": {"median": statistics.median(deck_ratio),
                                       "all": deck_ratio},
        "drumlmp_run_over_lmp_in_wall": {"median": statistics.median(runner_ratio),
                                         "all": runner_ratio},
        "command": f"python benchmarks/bench_deck_overhead.py --repeats {args.repeats} "
                   f"--tau {args.tau:g}",
    }  # fmt: skip
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "deck_overhead.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
