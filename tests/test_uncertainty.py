"""Errors of correlated time averages (drumlmp.analysis.uncertainty) against known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drumlmp.analysis.uncertainty import (
    ar1_error,
    block_error,
    inflation,
    reblock,
    reduced_chi2,
)

pytestmark = pytest.mark.unit


def ar1(n: int, rho: float, rng) -> np.ndarray:
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = rho * x[i - 1] + math.sqrt(1 - rho**2) * e[i]
    return x


def test_reblocking_white_noise_is_the_naive_error():
    rng = np.random.default_rng(1)
    ses = [reblock(rng.normal(size=4096)).se for _ in range(50)]
    # the standard error of the mean of 4096 unit normals is 1/64; the reblocked estimate
    # scatters by ~1/sqrt(2 n_blocks) around it
    assert np.median(ses) == pytest.approx(1 / 64, rel=0.1)


def test_reblocking_recovers_the_correlated_error():
    """AR(1) with rho = 0.9: statistical inefficiency g = (1 + rho)/(1 - rho) = 19, so the
    standard error is sqrt(19/n); the naive one is sqrt(1/n), 4.4 times too small."""
    rng = np.random.default_rng(2)
    n = 8192
    results = [reblock(ar1(n, 0.9, rng)) for _ in range(40)]
    se = np.median([r.se for r in results])
    assert se == pytest.approx(math.sqrt(19.0 / n), rel=0.15)
    assert all(r.plateau for r in results)
    assert np.median([r.se / r.se_naive for r in results]) == pytest.approx(math.sqrt(19), rel=0.15)


@pytest.mark.parametrize("rho", [0.5, 0.9])
def test_ar1_error_of_a_short_series(rho):
    """80 samples (a production window of 40 tau at 0.5 tau): the AR(1) error matches the
    true scatter of the mean over many series within 15 %, and covers the true mean in about
    68 % of them (a one-sigma error)."""
    rng = np.random.default_rng(5)
    means, errors = [], []
    for _ in range(600):
        y = ar1(80, rho, rng)
        means.append(y.mean())
        errors.append(ar1_error(y))
    assert np.median(errors) == pytest.approx(np.std(means), rel=0.15)
    cover = np.mean(np.abs(np.array(means)) < np.array(errors))
    assert 0.6 < cover < 0.76


def test_inflation_of_ten_blocks():
    """Ten blocks of 8 samples of an AR(1) with g = 19 miss much of the correlation; white
    noise needs little inflation (the factor is clipped at 1)."""
    rng = np.random.default_rng(3)
    white = [inflation(rng.normal(size=80), 10)[0] for _ in range(200)]
    assert np.median(white) == pytest.approx(1.0, abs=0.2)
    assert min(white) == 1.0
    # over many series, the inflated 10-block error matches the true scatter of the mean
    means, errors = [], []
    for _ in range(400):
        y = ar1(80, 0.9, rng)
        f, _ = inflation(y, 10)
        means.append(y.mean())
        errors.append(f * block_error(y, 10))
    true_se = np.std(means)
    naive = np.median([block_error(ar1(80, 0.9, rng), 10) for _ in range(200)])
    assert naive < 0.8 * true_se  # the 10-block error alone is too small
    # the inflated error is a one-sigma error again: it covers the true mean (0) in ~68 %
    cover = np.mean(np.abs(np.array(means)) < np.array(errors))
    naive_cover = np.mean([abs(ar1(80, 0.9, rng).mean()) < naive for _ in range(400)])
    assert 0.58 < cover < 0.78 and naive_cover < 0.5


def test_block_error_of_a_linear_observable():
    y = np.repeat(np.arange(10.0), 5)  # block means 0..9
    assert block_error(y, 10) == pytest.approx(np.std(np.arange(10.0), ddof=1) / math.sqrt(10))


def test_reduced_chi2():
    chi, dof = reduced_chi2([1.0, 3.0], [1.0, 1.0])  # weighted mean 2, chi2 = 2, dof 1
    assert (chi, dof) == (pytest.approx(2.0), 1)
    rng = np.random.default_rng(4)
    values = [reduced_chi2(rng.normal(5.0, 0.5, size=4), np.full(4, 0.5))[0] for _ in range(2000)]
    assert np.mean(values) == pytest.approx(1.0, abs=0.05)
    assert reduced_chi2([1.0], [0.1]) == (pytest.approx(math.nan, nan_ok=True), 0)


def test_packing_scatter_recovers_a_known_between_packing_spread():
    """State points with 2-4 packings each; every run's value = point mean + a packing offset
    (sd 0.8) + within-run noise of known sd (0.3-0.6, quoted exactly): the estimator finds
    0.8 within its own quoted range, and 0 when there is no packing offset."""
    from drumlmp.analysis.uncertainty import packing_scatter

    rng = np.random.default_rng(2024)

    def groups(packing_sd: float) -> list:
        out = []
        for point in range(200):
            n = 2 + point % 3
            e = rng.uniform(0.3, 0.6, n)
            v = 10.0 * point + rng.normal(0.0, packing_sd, n) + rng.normal(0.0, e)
            out.append((v, e))
        return out

    found = packing_scatter(groups(0.8))
    assert found["low"] <= 0.8 <= found["high"]
    assert abs(found["sigma"] - 0.8) < 0.1  # 400 dof: the range is about +-0.07
    none = packing_scatter(groups(0.0))
    assert none["low"] == 0.0 and none["sigma"] < 0.15
    assert packing_scatter([([1.0], [0.1])])["dof"] == 0  # one packing: nothing to say


def test_packing_scatter_with_one_degree_of_freedom():
    """Two packings of one state point (dof = 1): dof - sqrt(2 dof) < 0, so no finite sigma_p
    brings chi^2 that low; the upper end of the range is infinite, not an endless search."""
    from drumlmp.analysis.uncertainty import packing_scatter

    sp = packing_scatter([(np.array([1.0, 3.0]), np.array([0.5, 0.5]))])
    assert sp["dof"] == 1 and sp["high"] == math.inf
    # chi^2(sigma_p) = 4 / (2 (0.25 + sigma_p^2)) = 1 at sigma_p^2 = 1.75
    assert sp["sigma"] == pytest.approx(math.sqrt(1.75), rel=1e-9)
