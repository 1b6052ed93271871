"""Pool the rounds of several bench_interleaved.py runs into one median and its interval.

One run's median moves with the machine's state by more than its own interval: the same
build's well cost measured 1.24, 1.24, 1.27 and 1.24 in four runs of one afternoon, each with
a 95 % interval of about +-1.5 %.  Every round of every run is one sample of the ratio (the
variant's chunk over the reference's chunk of the same round), so the rounds of independent
runs pool into one sample; its median and the distribution-free interval of that median
(bench_interleaved.median_interval) then hold across runs.

    .venv/bin/python benchmarks/pool_interleaved.py RESULT.json:VARIANT [...] [--goal 1.25]
        [--output runs/results/cohesion_cost_well_pooled.json]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_interleaved as interleaved  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"


def round_ratios(result: dict, variant: str) -> list[float]:
    """Per-round ratio of ``variant``'s chunk to the reference's chunk in one result."""
    loops = result["loop_s"]
    reference = result.get("reference", interleaved.REFERENCE)
    return [a / b for a, b in zip(loops[variant], loops[reference], strict=True)]


def fail(message: str) -> None:
    """One line on stderr, exit 2, nothing written."""
    print(f"pool_interleaved: {message}", file=sys.stderr)
    sys.exit(2)


def load(spec: str) -> tuple[Path, str, dict]:
    """FILE:VARIANT -> (file, variant, result); one line and exit 2 when it does not hold."""
    path, sep, variant = spec.rpartition(":")
    if not sep or not path or not variant:
        fail(f"{spec!r} is not FILE:VARIANT")
    try:
        result = json.loads(Path(path).read_text())
        loops = result["loop_s"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        fail(f"{path} is not a bench_interleaved.py result ({exc})")
    if variant not in loops:
        fail(f"{path} has no variant {variant!r} (it has {sorted(loops)})")
    return Path(path), variant, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", nargs="+", metavar="FILE:VARIANT")
    parser.add_argument("--goal", type=float, default=1.25)
    parser.add_argument("--output", default=str(RESULTS / "cohesion_cost_well_pooled.json"))
    args = parser.parse_args()
    pooled, per_run = [], []
    for spec in args.inputs:
        path, variant, result = load(spec)
        try:
            ratios = round_ratios(result, variant)
        except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:
            fail(f"{path}: the rounds of {variant!r} do not pair with the reference's ({exc})")
        pooled += ratios
        per_run.append({"file": path.name, "variant": variant,
                        **interleaved.summarise(ratios)})  # fmt: skip
        print(f"{path.name}:{variant}: {per_run[-1]['median']:.4f} over {len(ratios)} rounds")
    if len(pooled) < 3:
        fail("fewer than 3 rounds in all")
    summary = interleaved.summarise(pooled)
    at_goal = sum(r <= args.goal for r in pooled) / len(pooled)
    lo, hi = summary["ci95_median"]
    print(f"pooled: {summary['median']:.4f}  95% CI of median {lo:.4f}-{hi:.4f}  "
          f"over {len(pooled)} rounds; {at_goal:.0%} of the rounds at or below {args.goal}")
    out = {"goal": args.goal, "pooled": summary, "fraction_at_or_below_goal": at_goal,
           "runs": per_run,
           "command": "python benchmarks/pool_interleaved.py " + " ".join(args.inputs)}
    Path(args.output).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
