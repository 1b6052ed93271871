"""The statistics of benchmarks/bench_interleaved.py: the distribution-free confidence
interval of a median from order statistics, against its definition (binomial coverage) and
the textbook ranks."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_interleaved.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_interleaved", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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
