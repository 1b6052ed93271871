"""Figure of what cohesion costs: loop time / gran/hooke/history, from the benchmarks.

Reads a result of bench_interleaved.py (the default: chunks of persistent processes,
interleaved) or of bench_cohesion_cost.py (whole runs, alternated) that holds every round's or
repeat's loop time (`loop_s`) and draws, per variant, the median of the per-round ratios to the
cohesionless reference under the same gravity: bars with the quartiles for interleaved rounds,
the min-max range for whole repeats; with an interleaved result, also the well's cost pooled
over several runs (pool_interleaved.py), if that file exists.
Writes runs/results/cohesion_cost_loop_ratios.png.

    .venv/bin/python benchmarks/plot_cohesion_cost.py [--input RESULT.json] [--output FIG.png]
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from drumlmp.benchstats import round_ratios  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
LABELS = {
    "fused_tiny_grot": "ours, A = 1e-12\n(the well's own cost)",
    "fused_tiny_grot@baseline": "the same, SSE2 kernel\n(no AVX2 clone)",
    "fused_A_grot": "ours, A = 0.1",
    "dmt_A_grot": "pair granular dmt\n(same pull-off, stiffness)",
    "jkr_A_grot": "pair granular jkr\n(same pull-off, modulus)",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--input", default=str(RESULTS / "cohesion_cost_interleaved.json"))
    parser.add_argument("--output", default=str(RESULTS / "cohesion_cost_loop_ratios.png"))
    parser.add_argument("--pooled", default=str(RESULTS / "cohesion_cost_well_pooled.json"),
                        help="pool_interleaved.py result: one more bar, if it exists")
    args = parser.parse_args()
    data = json.loads(Path(args.input).read_text())
    loops = data["loop_s"]
    names = [n for n in LABELS if n in loops]
    interleaved = "steps_per_chunk" in data
    meds, lows, highs = [], [], []
    for name in names:
        r = round_ratios(data, name)
        med = statistics.median(r)
        low, high = statistics.quantiles(r, n=4)[::2] if interleaved else (min(r), max(r))
        meds.append(med)
        lows.append(med - low)
        highs.append(high - med)
    labels = [LABELS[n] for n in names]
    pooled_file = Path(args.pooled)
    if interleaved and pooled_file.exists():
        pooled = json.loads(pooled_file.read_text())
        summary = pooled["pooled"]
        at = 1 + names.index("fused_tiny_grot") if "fused_tiny_grot" in names else len(names)
        names.insert(at, "pooled")
        labels.insert(at, f"the same, pooled over\n{len(pooled['runs'])} runs "
                          f"({summary['rounds']} rounds)")  # fmt: skip
        meds.insert(at, summary["median"])
        lows.insert(at, summary["median"] - summary["quartiles"][0])
        highs.insert(at, summary["quartiles"][1] - summary["median"])
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    y = range(len(names))
    ax.barh(y, meds, xerr=[lows, highs], color="#4c72b0", capsize=4)
    ax.axvline(1.0, color="k", lw=0.8)
    ax.axvline(data.get("goal_well_cost", 1.25), color="#c44e52", ls="--", lw=1,
               label="goal for the well's own cost")  # fmt: skip
    for yi, med in zip(y, meds, strict=True):
        ax.text(med + 0.05, yi + 0.3, f"{med:.3f}", va="center", fontsize=8)
    ax.set_yticks(list(y), labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("loop time / gran/hooke/history (same gravity)", fontsize=9)
    if interleaved:
        title = (f"settled mini bed, {data['rounds']} interleaved chunks of "
                 f"{data['steps_per_chunk']} steps: median, quartiles")  # fmt: skip
    else:
        title = (f"settled mini bed, {data['grains']} grains, {data['steps']} steps, "
                 f"{data['repeats']} repeats: median, min-max")  # fmt: skip
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    for name, med in zip(names, meds, strict=True):
        print(f"{name}: {med:.3f}")


if __name__ == "__main__":
    main()
