"""Statistics of the interleaved cost benchmark (benchmarks/bench_interleaved.py) and the pooling
of its runs (benchmarks/pool_interleaved.py, also ``python -m drumlmp.benchstats``).

A result holds each variant's chunk loop times round by round (``loop_s``) and the name of its
``reference`` variant. The ratio of a round is the variant's chunk over the reference's chunk
of the same round; a run's summary is the median of its ratios, their quartiles and range, and
the distribution-free confidence interval of the median (order statistics). One run's median
moves with the machine's state by more than its own interval (the same build's well cost
measured 1.24, 1.24, 1.27 and 1.24 in four runs of one afternoon, each with a 95 % interval of
about +-1.5 %); every round of every run is one sample of the ratio, so the rounds of
independent runs pool into one sample whose median interval holds across runs.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path
from typing import Any

DEFAULT_REFERENCE = "none_grot"  # of results written before they named their reference
POOL_PROGRAM = "pool_interleaved"  # the prefix of a pooling refusal


def median_interval(values: list[float], level: float = 0.95) -> tuple[float, float]:
    """Distribution-free confidence interval of the median: order statistics k and n-1-k with
    k the largest index for which P(Binomial(n, 1/2) <= k) <= (1 - level) / 2."""
    xs = sorted(values)
    n = len(xs)
    cumulative, k = 0.0, -1
    for i in range(n):
        cumulative += math.comb(n, i) / 2.0**n
        if cumulative > (1.0 - level) / 2.0:
            break
        k = i
    if k < 0:
        return xs[0], xs[-1]
    return xs[k], xs[n - 1 - k]


def summarise(values: list[float]) -> dict[str, Any]:
    """Median, its 95 % interval, quartiles, range and count of ``values``."""
    q = statistics.quantiles(values, n=4)
    lo, hi = median_interval(values)
    return {"median": statistics.median(values), "ci95_median": [lo, hi],
            "quartiles": [q[0], q[2]], "min": min(values), "max": max(values),
            "rounds": len(values)}  # fmt: skip


def round_ratios(result: dict[str, Any], variant: str) -> list[float]:
    """Per-round ratio of ``variant``'s chunk to the reference's chunk in one result."""
    loops = result["loop_s"]
    reference = result.get("reference", DEFAULT_REFERENCE)
    return [a / b for a, b in zip(loops[variant], loops[reference], strict=True)]


class PoolError(ValueError):
    """An input the pooling cannot use (one line: what is wrong with which file)."""


def load_result(spec: str) -> tuple[Path, str, dict[str, Any]]:
    """FILE:VARIANT -> (file, variant, result); PoolError when it does not hold."""
    path, sep, variant = spec.rpartition(":")
    if not sep or not path or not variant:
        raise PoolError(f"{spec!r} is not FILE:VARIANT")
    try:
        result = json.loads(Path(path).read_text())
        loops = result["loop_s"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise PoolError(f"{path} is not a bench_interleaved.py result ({exc})") from None
    if variant not in loops:
        raise PoolError(f"{path} has no variant {variant!r} (it has {sorted(loops)})")
    return Path(path), variant, result


def pool(specs: list[str], goal: float) -> dict[str, Any]:
    """The rounds of every FILE:VARIANT of ``specs`` pooled: the summary of all of them, the
    fraction at or below ``goal``, and each run's own summary (PoolError on a bad input)."""
    pooled: list[float] = []
    per_run = []
    for spec in specs:
        path, variant, result = load_result(spec)
        try:
            ratios = round_ratios(result, variant)
        except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:
            raise PoolError(f"{path}: the rounds of {variant!r} do not pair with the "
                            f"reference's ({exc})") from None
        pooled += ratios
        per_run.append({"file": path.name, "variant": variant, **summarise(ratios)})
    if len(pooled) < 3:
        raise PoolError("fewer than 3 rounds in all")
    return {"goal": goal, "pooled": summarise(pooled),
            "fraction_at_or_below_goal": sum(r <= goal for r in pooled) / len(pooled),
            "runs": per_run}


def pool_main(argv: list[str] | None = None, default_output: Path | None = None) -> None:
    """The pooling's command line: FILE:VARIANT [...] [--goal G] --output OUT (``default_output``
    makes --output optional); a bad input is one line on stderr, exit 2, nothing written."""
    parser = argparse.ArgumentParser(description="Pool the rounds of "
                                     "several bench_interleaved.py runs into one median and "
                                     "its interval.")
    parser.add_argument("inputs", nargs="+", metavar="FILE:VARIANT")
    parser.add_argument("--goal", type=float, default=1.25)
    parser.add_argument("--output", required=default_output is None,
                        default=None if default_output is None else str(default_output))
    args = parser.parse_args(argv)
    try:
        out = pool(args.inputs, args.goal)
    except PoolError as exc:
        print(f"{POOL_PROGRAM}: {exc}", file=sys.stderr)
        sys.exit(2)
    for run in out["runs"]:
        print(f"{run['file']}:{run['variant']}: {run['median']:.4f} over {run['rounds']} rounds")
    summary = out["pooled"]
    lo, hi = summary["ci95_median"]
    print(f"pooled: {summary['median']:.4f}  95% CI of median {lo:.4f}-{hi:.4f}  "
          f"over {summary['rounds']} rounds; {out['fraction_at_or_below_goal']:.0%} of the rounds "
          f"at or below {args.goal}")
    out["command"] = "python benchmarks/pool_interleaved.py " + " ".join(args.inputs)
    Path(args.output).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    pool_main()
