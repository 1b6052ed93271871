"""What a new user waits for: the plugin build and the mini demo, timed on this machine.

- `drumlmp build-plugin` into an empty temporary plugin folder (DRUMLMP_PLUGIN_DIR), so the
  build runs from scratch: wall time of each of --repeats builds (the first includes CMake's
  compiler checks, like a user's first build);
- `drumlmp demo` (the README's demo: simulation, analysis, figures, movie) into a temporary
  folder, once: its wall time and the simulated steps.

Writes runs/results/setup_times.json. Needs a quiet machine (nothing else running).

    .venv/bin/python benchmarks/bench_setup.py [--repeats 3] [--no-demo]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
DRUMLMP = [sys.executable, "-m", "drumlmp.cli"]


def timed(cmd: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-demo", action="store_true")
    parser.add_argument("--demo-dir", type=Path, default=None,
                        help="keep the demo's run here (a new folder; default: a temporary one)")
    args = parser.parse_args()
    result: dict = {"command": "python benchmarks/bench_setup.py"
                    + ("" if not args.no_demo else " --no-demo")}  # fmt: skip
    builds = []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "DRUMLMP_PLUGIN_DIR": tmp}
            builds.append(timed([*DRUMLMP, "build-plugin"], env))
            print(f"plugin build {builds[-1]:.1f} s", flush=True)
    result["plugin_build_s"] = {"median": statistics.median(builds), "all": builds}
    if not args.no_demo:
        with tempfile.TemporaryDirectory() as tmp:
            out = args.demo_dir or Path(tmp) / "demo-mini"
            wall = timed([*DRUMLMP, "demo", "-o", str(out)], dict(os.environ))
            meta = json.loads((out / "run.json").read_text())
            result["demo"] = {"wall_s": wall, "simulation_wall_s": meta.get("wall_time"),
                              "steps": meta.get("total_steps")}  # fmt: skip
            print(f"demo {wall:.0f} s ({meta.get('total_steps')} steps)", flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "setup_times.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
