"""What cohesion costs: the mini drum with A = 0.1 against A = 0, same grains, same steps.

Variants (each a rendered deck run with the wheel's `lmp -in`, alternated, repeated):
  none   A = 0 (pair gran/hooke/history alone)
  plain  A = 0.1, `gauss/cohesion 3 [neigh plain]` (own half list, cutoff 1.02 d + skin)
  size   A = 0.1, `gauss/cohesion 3 neigh size` (shares the granular size list)
The deck's own neigh mode is whatever templates/fragments/contact.j2 renders; the other is
made by editing the pair_style line. Timed: the production run only (the bed settled first).
Prints medians of the loop-time ratios and LAMMPS's Pair/Neigh/Comm breakdown; writes
runs/results/cohesion_cost.json.

    .venv/bin/python benchmarks/bench_cohesion_cost.py [--repeats 3] [--tau 0.5]
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.physics import grain_count
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def last_loop(log: str) -> dict:
    """Loop time and the Pair/Neigh/Comm/Modify rows of the last run in a LAMMPS log."""
    block = log.rsplit("Loop time of ", 1)[1]
    out = {"loop": float(block.split()[0])}
    for name in ("Pair", "Neigh", "Comm", "Modify", "Output", "Other"):
        m = re.search(rf"^{name}\s*\|\s*([0-9.eE+-]+)", block, re.M)
        if m:
            out[name] = float(m.group(1))
    return out


def run_lmp(run_dir: Path) -> dict:
    subprocess.run([str(lmp_path()), "-in", "in.drum", "-screen", "none", "-log", "log.lammps"],
                   cwd=run_dir, env=child_env(), check=True)
    return last_loop((run_dir / "log.lammps").read_text())


def set_mode(run_dir: Path, mode: str) -> None:
    deck = (run_dir / "in.drum").read_text()
    deck = re.sub(r"gauss/cohesion 3( neigh \w+)?\n", f"gauss/cohesion 3 neigh {mode}\n", deck)
    (run_dir / "in.drum").write_text(deck)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tau", type=float, default=0.5, help="timed rotation per run")
    parser.add_argument("--settle", type=float, default=1.5)
    args = parser.parse_args()
    common = {"fill.settle_time": args.settle, "stages.equilibrate": 0.0,
              "stages.production": args.tau, "output.dump_interval": 0.0,
              "output.average_interval": 0.0, "output.thermo_interval": 0.1}
    times: dict[str, list[dict]] = {"none": [], "plain": [], "size": []}
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {}
        for name, A in (("none", 0.0), ("plain", 0.1), ("size", 0.1)):
            scene = load_scene("mini", {**common, "cohesion.A": A})
            dirs[name] = render(scene, Path(tmp) / name)
            if name != "none":
                set_mode(dirs[name], name)
        n = grain_count(scene)
        for _ in range(args.repeats):
            for name in times:
                times[name].append(run_lmp(dirs[name]))
    med = {k: {part: statistics.median(t[part] for t in v) for part in v[0]}
           for k, v in times.items()}
    ratios = {k: [a["loop"] / b["loop"] for a, b in zip(times[k], times["none"])]
              for k in ("plain", "size")}
    result = {
        "grains": n, "timed_tau": args.tau, "repeats": args.repeats, "A": 0.1,
        "median_breakdown_s": med,
        "ratio_plain_over_none": statistics.median(ratios["plain"]),
        "ratio_size_over_none": statistics.median(ratios["size"]),
        "ratios_plain": ratios["plain"], "ratios_size": ratios["size"],
        "goal": 1.15,
    }
    for k in ("none", "plain", "size"):
        m = med[k]
        print(f"{k:>6}: loop {m['loop']:.3f} s  Pair {m.get('Pair', 0):.3f}  "
              f"Neigh {m.get('Neigh', 0):.3f}  Comm {m.get('Comm', 0):.3f}  "
              f"Modify {m.get('Modify', 0):.3f}")
    print(f"cohesive/cohesionless (median of {args.repeats}): plain "
          f"{result['ratio_plain_over_none']:.3f}, size {result['ratio_size_over_none']:.3f} "
          "(goal <= 1.15)")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "cohesion_cost.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
