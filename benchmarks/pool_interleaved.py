"""Pool the rounds of several bench_interleaved.py runs into one median and its interval.

One run's median moves with the machine's state by more than its own interval: the same
build's well cost measured 1.24, 1.24, 1.27 and 1.24 in four runs of one afternoon, each with
a 95 % interval of about +-1.5 %.  Every round of every run is one sample of the ratio (the
variant's chunk over the reference's chunk of the same round), so the rounds of independent
runs pool into one sample; its median and the distribution-free interval of that median
(drumlmp.benchstats.median_interval) then hold across runs. The statistics live in
drumlmp.benchstats (tested there); this is its command line with the default output.

    .venv/bin/python benchmarks/pool_interleaved.py RESULT.json:VARIANT [...] [--goal 1.25]
        [--output runs/results/cohesion_cost_well_pooled.json]
"""

from __future__ import annotations

from pathlib import Path

from drumlmp.benchstats import pool_main

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"

if __name__ == "__main__":
    pool_main(default_output=RESULTS / "cohesion_cost_well_pooled.json")
