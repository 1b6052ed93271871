"""Where the time goes: `perf record` of the settled mini bed under the variants of
bench_cohesion_cost.py (none, fused_tiny, fused_A), and the share of each function.

Writes runs/results/perf_profile.json (per variant: the functions above 0.5 % of the samples)
and runs/results/perf_<variant>.txt (perf report's own table). Needs `perf` (linux-perf) and
a quiet machine.

    .venv/bin/python benchmarks/profile_cohesion.py [--steps 20000] [--gravity rotating]

--gravity picks the gravity of the decks (bench_cohesion_cost.GRAVITY): "variable" (fix gravity
with variables, what a dry deck renders; the default), "rotating" (the plugin's fix
gravity/rotating, what a cohesive deck renders; its files get the suffix _grot) or "constant".
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import bench_cohesion_cost as cost  # a sibling: the script's folder is on sys.path

from drumlmp.lammps_env import child_env, lmp_path  # noqa: E402
from drumlmp.lammps_log import breakdown  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
VARIANTS = {"none": ("none", 0.0), "fused_tiny": ("fused", 1e-12), "fused_A": ("fused", 0.1)}
ROW = re.compile(r"^\s+([0-9.]+)%\s+(\S+)\s+\[\.\]\s+(.+)$")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--gravity", choices=sorted(cost.GRAVITY), default="variable")
    args = parser.parse_args()
    suffix = cost.GRAVITY_SUFFIX[args.gravity]
    perf = shutil.which("perf")
    if perf is None:
        raise SystemExit("perf not found: apt-get install linux-perf")
    scene = cost.mini_bed_scene()
    result: dict = {"steps": args.steps, "gravity": args.gravity,
                    "command": f"python benchmarks/profile_cohesion.py --gravity {args.gravity}"}
    with tempfile.TemporaryDirectory() as tmp:
        run_dir, gran_args, omega = cost.settled_bed(scene, Path(tmp) / "mini")
        for name, (kind, a) in VARIANTS.items():
            (run_dir / f"in.{name}").write_text(cost.variant_deck(
                cost.pair_lines(kind, gran_args, a), args.steps, omega, None, False,
                args.gravity))
            data = run_dir / f"perf.{name}.data"
            subprocess.run([perf, "record", "-q", "-o", str(data), str(lmp_path()), "-in",
                            f"in.{name}", "-screen", "none", "-log", f"log.{name}"],
                           cwd=run_dir, env=child_env(), check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
            report = subprocess.run([perf, "report", "-i", str(data), "--no-children",
                                     "--stdio", "--sort", "dso,symbol"],
                                    capture_output=True, text=True, check=True).stdout  # fmt: skip
            (RESULTS / f"perf_{name}{suffix}.txt").write_text(report)
            shares = {}
            for line in report.splitlines():
                m = ROW.match(line)
                if m and float(m.group(1)) >= 0.5:
                    shares[m.group(3).split("  ")[0].strip()] = float(m.group(1))
            loop = breakdown((run_dir / f"log.{name}").read_text())
            result[name] = {"loop_s": loop["loop"], "pair_s": loop.get("Pair"),
                            "percent_of_samples": shares}  # fmt: skip
            top = ", ".join(f"{k.split('::')[-1]} {v:.1f}%" for k, v in list(shares.items())[:5])
            print(f"{name}: loop {loop['loop']:.2f} s; {top}", flush=True)
    (RESULTS / f"perf_profile{suffix}.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
