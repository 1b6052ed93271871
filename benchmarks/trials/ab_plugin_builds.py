"""A/B of plugin builds on the settled mini bed, under fix gravity/rotating.

Settles the mini bed once (as bench_cohesion_cost.py does, kept in --bed), then runs
gran/hooke/history (`none`) and, for every LABEL=DIR build (a DRUMLMP_PLUGIN_DIR), the fused
style at A = 1e-12 (`tiny_grot`, the well's own cost) and A = 0.1 (`A_grot`), alternated and
repeated; prints medians and the per-repeat ratios (build / first build, variant / none).
Used for the compact batch (cohesion_cost_compact_ab.log) and the batch size
(cohesion_cost_chunk_ab.log, .json).

    .venv/bin/python benchmarks/trials/ab_plugin_builds.py 7 new=DIR1 old=DIR2 [--vars tiny_grot]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

from drumlmp.lammps_log import breakdown


def _benchmark_module():
    """benchmarks/bench_cohesion_cost.py, this trial's twin one folder up (trials are run
    as scripts, so the benchmarks folder is not on sys.path)."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "bench_cohesion_cost.py"
    spec = importlib.util.spec_from_file_location("bench_cohesion_cost", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


bench = _benchmark_module()

VARIANTS = {"none_grot": ("none", 0.0), "tiny_grot": ("fused", 1e-12), "A_grot": ("fused", 0.1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("repeats", type=int)
    parser.add_argument("builds", nargs="+", metavar="LABEL=DIR")
    parser.add_argument("--vars", default="tiny_grot,A_grot")
    parser.add_argument("--bed", default="/tmp/ab/bed")
    parser.add_argument("--steps", type=int, default=28000)
    parser.add_argument("--output", default="")
    args = parser.parse_args()
    builds = {label: os.path.abspath(folder)
              for label, folder in (item.split("=", 1) for item in args.builds)}
    names = args.vars.split(",")

    run_dir, meta = bench.cached_bed(Path(args.bed))
    for name, (kind, a) in VARIANTS.items():
        deck = bench.variant_deck(bench.pair_lines(kind, meta["gran"], a), args.steps,
                                  meta["omega"], None, False, "rotating")  # fmt: skip
        (run_dir / f"in.{name}").write_text(deck)

    def run(name: str, folder: str | None) -> dict:
        loop = breakdown(bench.lmp(run_dir, f"in.{name}", folder))
        return {"loop": loop["loop"], "pair": loop["Pair"]}

    jobs = [("none_grot", None, "none")]
    jobs += [(v, folder, f"{v}@{label}") for label, folder in builds.items() for v in names]
    data: dict[str, list[dict]] = {key: [] for _, _, key in jobs}
    for rep in range(args.repeats):
        for name, folder, key in jobs:
            data[key].append(run(name, folder))
        print("repeat", rep + 1, flush=True)
    if args.output:
        Path(args.output).write_text(json.dumps(data, indent=1) + "\n")

    def ratio(num: str, den: str, part: str) -> str:
        r = [a[part] / b[part] for a, b in zip(data[num], data[den], strict=True)]
        return f"{statistics.median(r):.3f} ({min(r):.3f}-{max(r):.3f})"

    for key, runs in data.items():
        print(f"{key:>20} loop {statistics.median(x['loop'] for x in runs):.3f} "
              f"pair {statistics.median(x['pair'] for x in runs):.3f}")
    for key in data:
        if key != "none":
            print(f"{key}/none loop: {ratio(key, 'none', 'loop')}  "
                  f"pair: {ratio(key, 'none', 'pair')}")
    labels = list(builds)
    for label in labels[1:]:
        for v in names:
            num, den = f"{v}@{label}", f"{v}@{labels[0]}"
            print(f"{v}: {label}/{labels[0]} loop: {ratio(num, den, 'loop')}  "
                  f"pair: {ratio(num, den, 'pair')}")


if __name__ == "__main__":
    main()
