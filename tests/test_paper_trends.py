"""The paper's statements (Brewster, Grest & Levine 2009) tested on our committed campaign table.

No simulation here: runs/results/paper_trends.csv (one row per run, written by
``benchmarks/paper_trends.py harvest``) and paper_points.csv (seed means per state point,
``report``) are what the campaign measured. Only state points whose every run flowed
continuously count (the paper's regime). A trend is claimed when it stands out of the errors:
slopes at 2 standard errors, differences at 2 combined errors. A statement that our reduced
drums do not reproduce is marked xfail(strict=True) with its numbers; docs/paper.md says what
we think is behind it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
TABLE = RESULTS / "paper_trends.csv"
POINTS = RESULTS / "paper_points.csv"
Z = 2.0  # a trend counts when it is 2 standard errors away from none

pytestmark = [pytest.mark.skipif(not POINTS.exists(), reason="no committed campaign table"),
              pytest.mark.unit, pytest.mark.validation]


@pytest.fixture(scope="module")
def points() -> pd.DataFrame:
    p = pd.read_csv(POINTS)
    # the grid's drum only (the W = 10 d and time-step checks are other drums)
    base = (p["drum.radius"] == 24.0) & (p["drum.width"] == 5.0) & (p["numerics.dt"] == 2.5e-4)
    p = p[base & p["all_continuous"].astype(bool)].copy()
    p["A"] = p["paper_A"].round(4)
    return p


@pytest.fixture(scope="module")
def runs() -> pd.DataFrame:
    return pd.read_csv(TABLE)


def by_A(points: pd.DataFrame, min_points: int):
    for A, g in points.groupby("A"):
        g = g.sort_values("paper_omega")
        if len(g) >= min_points:
            yield A, g


def weighted_slope(x, y, e) -> tuple[float, float]:
    """Weighted least-squares slope and its standard error."""
    x, y, e = (np.asarray(a, float) for a in (x, y, e))
    w = 1.0 / e**2
    xm = (w * x).sum() / w.sum()
    sxx = (w * (x - xm) ** 2).sum()
    slope = (w * (x - xm) * (y - (w * y).sum() / w.sum())).sum() / sxx
    return float(slope), float(1.0 / math.sqrt(sxx))


def test_table_has_the_required_columns(runs):
    for col in ("cohesion.A", "drum.omega", "drum.radius", "fill.seed", "froude", "R_over_lc",
                "theta_top", "theta_top_err", "theta_bottom", "delta_theta", "overall_angle",
                "shape", "delta_over_R", "plug_w", "plug_w_eq8", "flowing_layer_thickness",
                "mass_flux_imbalance", "steady_time", "regime", "avalanching"):
        assert col in runs.columns, col
    # every run's regime is one of the classifier's verdicts, and avalanching says the same
    assert set(runs["regime"]) <= {"continuous", "intermittent", "stick-slip", "unknown"}
    assert (runs["avalanching"].astype(bool) == (runs["regime"] != "continuous")).all()


@pytest.mark.xfail(strict=True, reason="holds at A = 0 and 0.1 (slopes 6.7 and 5.0 standard "
                   "errors), not at A = 0.2: theta_top 26.9, 27.6, 28.0, 28.7 deg at Fr 1e-2, "
                   "1.6e-2, 2.5e-2, 4e-2, slope 1.9 standard errors (docs/paper.md)")
def test_theta_top_rises_with_omega_at_every_A(points):
    checked = 0
    for A, g in by_A(points, 3):
        slope, err = weighted_slope(g["paper_omega"], g["theta_top"], g["theta_top_err"])
        assert slope > Z * err, f"A = {A}: d theta_top / d Omega = {slope:.3g} +- {err:.2g}"
        checked += 1
    if not checked:
        pytest.skip("no A with 3 continuous rotation rates yet")


@pytest.mark.xfail(strict=True, reason="the slopes fall with A (424 +- 63, 400 +- 81, 197 +- "
                   "102 deg per 1/tau of paper-equivalent Omega at A = 0, 0.1, 0.2) but not by "
                   "2 combined errors (0.2 and 1.6) (docs/paper.md)")
def test_slope_of_theta_top_falls_with_A(points):
    slopes = [(A, *weighted_slope(g["paper_omega"], g["theta_top"], g["theta_top_err"]))
              for A, g in by_A(points, 3)]
    if len(slopes) < 2:
        pytest.skip("fewer than two A with 3 continuous rotation rates")
    for (a0, s0, e0), (a1, s1, e1) in zip(slopes, slopes[1:]):
        assert s0 - s1 > Z * math.hypot(e0, e1), \
            f"slope at A = {a0}: {s0:.3g} +- {e0:.2g}, at A = {a1}: {s1:.3g} +- {e1:.2g}"


def test_lowest_omega_flat_or_convex_for_every_A(points):
    for A, g in by_A(points, 1):
        low = g.iloc[0]
        # flat or convex: delta_theta not above the +2 deg flat band beyond its error
        assert low["delta_theta"] - Z * low["delta_theta_err"] <= 2.0, \
            f"A = {A}, Omega = {low['paper_omega']:.3g}: delta_theta = {low['delta_theta']:.2f}"


def crossover(g: pd.DataFrame) -> float:
    """Omega where delta_theta crosses 0 upwards (linear interpolation), inf if never."""
    om, dth = g["paper_omega"].to_numpy(), g["delta_theta"].to_numpy()
    for i in range(len(om) - 1):
        if dth[i] <= 0 < dth[i + 1]:
            return float(om[i] + (om[i + 1] - om[i]) * -dth[i] / (dth[i + 1] - dth[i]))
    return 0.0 if dth[0] > 0 else math.inf


@pytest.mark.xfail(strict=True, reason="not reproduced at R = 24 d, W = 5 d: every continuous bed "
                   "is convex (delta_theta -3.5 to -9.7 deg), no crossover at any A; delta_theta "
                   "rises toward 0 with Omega (A = 0: -6.8 -> -3.5, A = 0.1: -7.7 -> -4.3) and "
                   "falls with A at every rate (docs/paper.md)")
def test_convex_to_concave_crossover_moves_to_larger_omega_with_A(points):
    cross = [(A, crossover(g)) for A, g in by_A(points, 3)]
    if len(cross) < 2:
        pytest.skip("fewer than two A with 3 continuous rotation rates")
    assert any(math.isfinite(c) for _, c in cross), f"no crossover at any A: {cross}"
    for (a0, c0), (a1, c1) in zip(cross, cross[1:]):
        assert c1 >= c0, f"crossover at A = {a0}: {c0:.3g}, at A = {a1}: {c1:.3g}"


def test_vortex_depth_rises_with_A_at_every_omega(points):
    checked = 0
    for om, g in points.groupby(points["paper_omega"].round(7)):
        g = g.sort_values("A")
        if len(g) < 3:  # the statement is about the whole range, A = 0 to 0.2
            continue
        slope, err = weighted_slope(g["A"], g["delta_over_R"], g["delta_over_R_err"])
        assert slope > Z * err, f"Omega = {om:.3g}: d(delta/R)/dA = {slope:.3g} +- {err:.2g}"
        checked += 1
    if not checked:
        pytest.skip("no rotation rate with three continuous cohesion strengths")


@pytest.mark.xfail(strict=True, reason="not reproduced at R = 24 d: the measured plug w is 0 "
                   "where Eq. 8 predicts 1.8-2.1 d (A = 0.1) and 3.5-4.0 d (A = 0.2), 2-4 "
                   "grains, about the width of the free surface itself (docs/paper.md)")
def test_plug_follows_eq8_within_20_percent(points):
    cohesive = points[points["A"] > 0]
    if cohesive.empty:
        pytest.skip("no continuous cohesive state point")
    ratio = cohesive["plug_w"] / cohesive["plug_w_eq8"]
    assert ((ratio - 1.0).abs() <= 0.2).all(), \
        "w / w_Eq8 = " + ", ".join(f"{r:.2f}" for r in ratio)


def test_no_plug_without_cohesion(points):
    dry = points[points["A"] == 0]
    if dry.empty:
        pytest.skip("no continuous cohesionless state point")
    # "no plug": the shear rate is largest at the surface, w within 2 errors of 0 and < 1 d
    assert (dry["plug_w"] - Z * dry["plug_w_err"] <= 0.0).all() and (dry["plug_w"] < 1.0).all(), \
        dry[["paper_omega", "plug_w", "plug_w_err"]].to_string()
