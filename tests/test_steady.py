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
