"""The drum's atom-step rate against LAMMPS's own bench/in.chute (same contact model, 32000
spheres), both through the wheel's `lmp -in` on this machine, alternated and repeated.
Ratio = (drum atom-steps/s) / (chute atom-steps/s), median; the drum should reach >= 0.8.
Writes runs/results/chute.json.

    .venv/bin/python benchmarks/bench_chute.py [--repeats 3] [--steps 1000]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

import lammps

from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.lammps_log import read_loops
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def rate(run_dir: Path, deck: str, extra=()) -> float:
    """Atom-steps per second of the last run in the deck."""
    subprocess.run([str(lmp_path()), "-in", deck, "-screen", "none", "-log", "log.lammps",
                    *extra], cwd=run_dir, env=child_env(), check=True)
    t, _procs, steps, atoms = read_loops(run_dir / "log.lammps")[-1]
    return int(steps) * int(atoms) / float(t)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=1000, help="chute steps")
    parser.add_argument("--tau", type=float, default=0.5, help="timed drum rotation")
    parser.add_argument("--A", type=float, default=0.0, help="drum cohesion")
    args = parser.parse_args()
    bench = Path(lammps.__file__).parent / "share" / "lammps" / "bench"
    with tempfile.TemporaryDirectory() as tmp:
        chute = Path(tmp) / "chute"
        chute.mkdir()
        for f in ("in.chute", "data.chute"):
            shutil.copy(bench / f, chute / f)
        text = (chute / "in.chute").read_text()
        (chute / "in.chute").write_text(re.sub(r"^run\s+\d+", f"run {args.steps}", text,
                                               flags=re.M))
        # the mini drum flowing: its settle stage, 2 tau for the flow to start, then timed
        scene = load_scene("mini", {"stages.equilibrate": 2.0,
                                    "stages.production": args.tau, "cohesion.A": args.A,
                                    "output.dump_interval": 0.0, "output.average_interval": 0.0,
                                    "output.thermo_interval": 0.1})
        drum = render(scene, Path(tmp) / "drum")
        chute_rates, drum_rates = [], []
        for _ in range(args.repeats):
            chute_rates.append(rate(chute, "in.chute"))
            drum_rates.append(rate(drum, "in.drum"))
    ratios = [d / c for d, c in zip(drum_rates, chute_rates)]
    result = {"chute_atom_steps_per_s": chute_rates, "drum_atom_steps_per_s": drum_rates,
              "median_chute": statistics.median(chute_rates),
              "median_drum": statistics.median(drum_rates),
              "ratio_median": statistics.median(ratios), "ratios": ratios, "goal": 0.8,
              "drum": "mini (R 16, W 5), settled, flowing: timed production after 2 tau of "
                      "rotation; atoms = grains + frozen wall grains (the chute counts its "
                      "frozen base too)", "A": args.A}
    print(f"chute {result['median_chute'] / 1e6:.2f} M atom-steps/s, drum "
          f"{result['median_drum'] / 1e6:.2f} M; drum/chute median {result['ratio_median']:.3f}"
          " (goal >= 0.8)")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"chute{'_A' + str(args.A) if args.A else ''}.json").write_text(
        json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
