"""drumlmp.benchstats, the statistics of benchmarks/bench_interleaved.py: the distribution-free
confidence interval of a median from order statistics, against its definition (binomial
coverage) and the textbook ranks; and the pooling of the rounds of runs
(benchmarks/pool_interleaved.py is its command line)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from drumlmp import benchstats

pytestmark = pytest.mark.unit


@pytest.fixture(scope="module")
def bench():
    return benchstats


def coverage(n: int, lo_rank: int) -> float:
    """P(x_(lo) <= median <= x_(n+1-lo)) for n samples of a continuous distribution:
    1 - 2 P(Binomial(n, 1/2) <= lo - 1) (ranks from 1)."""
    return 1.0 - 2.0 * sum(math.comb(n, i) for i in range(lo_rank)) / 2.0**n


@pytest.mark.parametrize("n, ranks", [(10, (2, 9)), (20, (6, 15)), (60, (22, 39))])
def test_median_interval_textbook_ranks(bench, n, ranks):
    # ranks of the 95 % interval of the median in the usual tables (e.g. Conover)
    assert bench.median_interval([float(r) for r in range(1, n + 1)]) == ranks


@pytest.mark.parametrize("n", [6, 9, 17, 40, 61, 100])
def test_median_interval_is_the_narrowest_with_95_percent(bench, n):
    values = [float(r) for r in range(1, n + 1)]  # value = rank
    lo, hi = bench.median_interval(values)
    assert hi == n + 1 - lo  # symmetric in rank
    assert coverage(n, int(lo)) >= 0.95
    assert coverage(n, int(lo) + 1) < 0.95  # one rank narrower falls below 95 %


def test_median_interval_of_few_samples_is_their_range(bench):
    # five samples: even min-max covers the median with 1 - 2/32 = 0.9375 < 0.95 only
    assert bench.median_interval([3.0, 1.0, 5.0, 2.0, 4.0]) == (1.0, 5.0)


def test_median_interval_ignores_order(bench):
    values = [0.9, 1.3, 1.1, 1.0, 1.2, 0.8, 1.4, 1.05, 0.95, 1.15]
    assert bench.median_interval(values) == bench.median_interval(sorted(values))


POOL = [sys.executable, "-m", "drumlmp.benchstats"]


def test_pooling_takes_every_round_of_every_run(tmp_path):
    """Two runs of known chunk times: the pooled ratios are those of each round, so the
    pooled median is the median of all of them (here 1.3, the middle of 1.1 1.2 1.3 1.4 1.5),
    not the median of the two runs' medians (1.2 and 1.45: 1.325)."""
    runs = [{"none_grot": [1.0, 2.0, 1.0], "w": [1.1, 2.4, 1.3]},
            {"none_grot": [2.0, 1.0], "w": [2.8, 1.5]}]  # fmt: skip
    files = []
    for k, loops in enumerate(runs):
        files.append(tmp_path / f"run{k}.json")
        files[-1].write_text(json.dumps({"reference": "none_grot", "loop_s": loops}))
    out = tmp_path / "pooled.json"
    res = subprocess.run([*POOL, *(f"{f}:w" for f in files),
                          "--goal", "1.25", "--output", str(out)],
                         capture_output=True, text=True)  # fmt: skip
    assert res.returncode == 0, res.stderr
    pooled = json.loads(out.read_text())
    assert pooled["pooled"]["rounds"] == 5
    assert pooled["pooled"]["median"] == pytest.approx(1.3)
    assert pooled["fraction_at_or_below_goal"] == pytest.approx(2 / 5)
    assert [r["median"] for r in pooled["runs"]] == pytest.approx([1.2, 1.45])


@pytest.mark.parametrize("spec, message", [("nofile.json:w", "is not a bench_interleaved"),
                                           ("{run}:missing", "has no variant"),
                                           ("justafile", "is not FILE:VARIANT")])  # fmt: skip
def test_pooling_refuses_bad_input(tmp_path, spec, message):
    """A missing file, a missing variant, no variant: one line, exit 2, nothing written."""
    run = tmp_path / "run.json"
    run.write_text(json.dumps({"loop_s": {"none_grot": [1.0], "w": [1.2]}}))
    out = tmp_path / "pooled.json"
    res = subprocess.run([*POOL, spec.format(run=run), "--output", str(out)],
                         capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    assert res.returncode == 2
    assert message in res.stderr and res.stderr.count("\n") == 1
    assert not out.exists()
