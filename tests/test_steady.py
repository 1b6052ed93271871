"""analysis.steady's trend test against series whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drumlmp.analysis.steady import trend_z, window_drift

pytestmark = pytest.mark.unit


def test_trend_z_of_white_noise_is_a_standard_normal_and_a_ramp_grows_with_its_size():
    """81 samples of unit white noise: |z| is half-normal (median 0.674, 95 % below 1.96;
    2000 series put the sample median within 0.05 of it). A ramp of r noise widths over the
    window: the slope's error is 1/sqrt(sxx) = sqrt(12/81)/span, so z = r sqrt(81/12) = 2.6 r
    on average. window_drift, whose scale grows with the ramp, stays near 1.5 whatever r is."""
    rng = np.random.default_rng(11)
    t = np.arange(81) * 0.5
    zs = np.array([trend_z(t, rng.normal(0, 1, t.size)) for _ in range(2000)])
    assert np.median(zs) == pytest.approx(0.674, abs=0.05)
    assert np.mean(zs > 1.96) == pytest.approx(0.05, abs=0.015)
    for r in (5.0, 20.0):
        ramps = [trend_z(t, rng.normal(0, 1, t.size) + r * t / t[-1]) for _ in range(200)]
        assert np.mean(ramps) == pytest.approx(r * math.sqrt(81 / 12), rel=0.15)
        drift = [window_drift(t, rng.normal(0, 1, t.size) + r * t / t[-1], 0.0)
                 for _ in range(200)]
        assert 1.0 < np.mean(drift) < 2.0


def test_trend_z_of_a_constant_and_of_too_short_a_series():
    t = np.arange(20) * 1.0
    assert trend_z(t, np.full(20, 3.0)) == 0.0
    assert math.isinf(trend_z(t, 2.0 * t))
    assert math.isnan(trend_z(t[:7], t[:7]))


def test_production_trends_name_the_series_that_drift():
    """A window whose overall angle rises by 3 deg over 40 tau under noise of 0.3 deg
    (z of order 30) is drifting, its changes recovered to 0.3 deg; a steady kinetic energy is
    not; a series with fewer than 8 finite values is left out."""
    from drumlmp.analysis.steady import production_trends

    rng = np.random.default_rng(5)
    t = 80.0 + np.arange(81) * 0.5
    series = {"time": t, "overall_angle": 30.0 + 3.0 * (t - t[0]) / 40.0
              + rng.normal(0, 0.3, t.size), "kinetic_energy": rng.normal(300, 20, t.size),
              "theta_top": np.where(np.arange(81) < 7, 25.0, np.nan)}
    out = production_trends(series)
    assert out["drifting"] == ["overall_angle"]
    assert out["trend_change"]["overall_angle"] == pytest.approx(3.0, abs=0.3)
    assert out["trend_z"]["overall_angle"] > 20
    assert "theta_top" not in out["trend_z"]


def test_a_damped_surge_is_fitted_with_its_decay_time_and_period():
    """K = 2e4 + 1.2e4 exp(-t/150) cos(2 pi t/55 + 0.7) + white noise of 800 over 0-330 at
    0.5 steps (the shape of the R = 60 d wall-frame bed): the fit recovers tau and P within
    their 1-sigma ranges about as often as such ranges should, tau always within three of its
    ranges' widths; a grid without the true tau has its range pinned at the grid's end."""
    from drumlmp.analysis.steady import fit_damped_surge

    t = np.arange(0.0, 330.0, 0.5)
    taus, periods = np.geomspace(20.0, 2000.0, 60), np.linspace(35.0, 80.0, 46)
    inside_tau = inside_period = 0
    for seed in range(12):
        rng = np.random.default_rng(seed)
        y = 2e4 + 1.2e4 * np.exp(-t / 150.0) * np.cos(2 * np.pi * t / 55.0 + 0.7) \
            + rng.normal(0.0, 800.0, t.size)
        fit = fit_damped_surge(t, y, periods, taus)
        lo, hi = fit.tau_range
        inside_tau += lo <= 150.0 <= hi
        inside_period += fit.period_range[0] <= 55.0 <= fit.period_range[1]
        assert lo - 3 * (hi - lo) <= 150.0 <= hi + 3 * (hi - lo)
        assert fit.plateau == pytest.approx(2e4, abs=300)
        assert fit.amplitude == pytest.approx(1.2e4, rel=0.1)
        assert fit.noise == pytest.approx(800.0, rel=0.1)
    # a 68 % range: 8 of 12 expected, 5 is two binomial deviations below (40 packings of the
    # noise gave 23 and 33 of 40)
    assert inside_tau >= 5 and inside_period >= 5
    short = fit_damped_surge(t, y, periods, np.geomspace(20.0, 60.0, 20))
    assert short.tau_range[1] == pytest.approx(60.0)
