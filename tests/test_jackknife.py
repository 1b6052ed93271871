"""The block jackknife's standard error on blocks whose means are known.

For a mean, the leave-one-block-out estimates are theta_i = (n m - m_i)/(n - 1) of the block
means m_i, and the jackknife error sqrt((n - 1)/n sum (theta_i - theta)^2) is exactly the
standard error of the block means, sd(m)/sqrt(n) (Efron & Stein; Miller 1974). Written as
the plain standard error of the leave-one-out values, sd(theta)/sqrt(n), it is n - 1 = 9 times
too small for the analysis' 10 blocks; that mutant of geometry.jackknife_error (or of
jackknife_field_error) fails here, checked.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drumlmp.analysis.geometry import FieldBlocks, Grid, jackknife_error, jackknife_field_error

pytestmark = pytest.mark.unit

BLOCK_MEANS = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0])
# sd(m, ddof=1) / sqrt(10), by hand: mean 3.9, sum of squares 54.9, sqrt(54.9 / 9 / 10)
EXPECTED = math.sqrt(54.9 / 90.0)


def leave_one_out(m: np.ndarray) -> np.ndarray:
    return (m.sum() - m) / (m.size - 1)


def test_jackknife_error_of_known_block_means():
    assert np.sum((BLOCK_MEANS - BLOCK_MEANS.mean()) ** 2) == pytest.approx(54.9)
    parts = leave_one_out(BLOCK_MEANS)
    assert jackknife_error(BLOCK_MEANS.mean(), parts) == pytest.approx(EXPECTED, rel=1e-12)
    assert EXPECTED == pytest.approx(0.7810, abs=1e-4)


def test_jackknife_field_error_of_known_block_means():
    """Per element: one element carries the block means, one 2 x them (twice the error), one
    a constant (no error), one is missing in a block (9 blocks of the rest)."""
    m = BLOCK_MEANS
    parts = [np.array([a, 2 * b, 7.0, c]) for a, b, c in
             zip(leave_one_out(m), leave_one_out(m), leave_one_out(m), strict=True)]
    parts[4][3] = np.nan
    err = jackknife_field_error(parts)
    assert err[0] == pytest.approx(EXPECTED, rel=1e-12)
    assert err[1] == pytest.approx(2 * EXPECTED, rel=1e-12)
    assert err[2] == pytest.approx(0.0, abs=1e-12)
    # the 9 finite leave-one-out values of element 3 are those of 10 blocks, not of 9: the
    # formula over 9 of them gives (8/9 sum (theta_i - mean)^2)^(1/2)
    rest = np.delete(leave_one_out(m), 4)
    assert err[3] == pytest.approx(math.sqrt(8 / 9 * np.sum((rest - rest.mean()) ** 2)))


def test_jackknife_over_field_blocks():
    """Through FieldBlocks.leave_one_out, as the analysis does: one grain per frame in one
    cell, moving at the block's known speed; the jackknife error of the cell's vx is the
    standard error of the block means."""
    grid = Grid.for_drum(4.0, 1.0, 1.0)
    blocks = FieldBlocks(grid, BLOCK_MEANS.size)
    for b, v in enumerate(BLOCK_MEANS):
        for _ in range(3):  # three frames per block
            blocks.add_frame(b, np.array([0.5]), np.array([0.5]), np.array([v]),
                             np.array([0.0]))
    full = blocks.mean()
    cell = grid.cell_index(np.array([0.5]), np.array([0.5]))[0]
    assert full.vx.ravel()[cell] == pytest.approx(BLOCK_MEANS.mean())
    err = jackknife_field_error([f.vx for f in blocks.leave_one_out()])
    assert err.ravel()[cell] == pytest.approx(EXPECTED, rel=1e-12)
