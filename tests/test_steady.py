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
