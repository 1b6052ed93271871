"""The paper's statements (Brewster, Grest & Levine 2009) tested on the committed state points.

No simulation here: runs/results/paper_points.csv (seed means per state point, written by
``python -m drumlmp.analysis.paper_report report`` from the committed run folders) is what the
campaigns measured at R = 24 d, W = 5 d, k_n = 2e5. Only state points whose every run flowed
continuously count (the paper's regime). Each statement is judged twice:

- ``gravity``: every point in the rotating-gravity frame, the paper's method (kept as the
  paper's method; above Fr = 3.6e-3 it leaves out Coriolis and centrifugal forces);
- ``right``: every point in the frame that is right at its Fr (rotating gravity inside the
  paper's range, the turning wall above it, drumlmp.analysis.paper.right_frame).

The angles are the paper's measure (regions of constant slope, ``*_paper``) and, as a second
definition, the fixed thirds. A trend is claimed when it stands out of the errors: slopes at 2
standard errors, differences at 2 combined errors. The errors are the state point's (the larger
of the seeds' scatter and the quoted errors with the packing scatter). A statement the data do
not reproduce is marked xfail(strict=True) with its numbers; docs/paper.md says what is behind
it. A statement whose frame has too few continuous points yet is skipped, naming what is
missing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from drumlmp.analysis import paper
from drumlmp.analysis.paper import right_frame

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
TABLE = RESULTS / "paper_trends.csv"
POINTS = RESULTS / "paper_points.csv"
Z = 2.0  # a trend counts when it is 2 standard errors away from none
# the plug measures are threshold crossings on the v_theta profile's grid of 0.25 d: a value
# is not known better than that grid's rounding, 0.25 / sqrt(12) d, whatever the seeds say
PLUG_RESOLUTION = 0.25 / math.sqrt(12.0)

pytestmark = [pytest.mark.skipif(not POINTS.exists(), reason="no committed campaign table"),
              pytest.mark.unit, pytest.mark.validation]

FRAMES = ("gravity", "right")


def _grid_points() -> pd.DataFrame:
    p = pd.read_csv(POINTS)
    base = ((p["drum.radius"] == 24.0) & (p["drum.width"] == 5.0)
            & (p["numerics.dt"] == 2.5e-4) & (p["contact.kn"] == 2e5))
    p = p[base & p["all_continuous"].astype(bool)].copy()
    p["A"] = p["paper_A"].round(4)
    return p


def in_frame(frame: str) -> pd.DataFrame:
    p = _grid_points()
    if frame == "gravity":
        return p[p["drum.rotation"] == "gravity"]
    keep = [right_frame(fr) == rot for fr, rot in zip(p["froude"], p["drum.rotation"])]
    return p[np.asarray(keep, bool)]


def by_A(points: pd.DataFrame, min_points: int):
    for A, g in points.groupby("A"):
        g = g.sort_values("paper_omega")
        if len(g) >= min_points:
            yield A, g


def need(points: pd.DataFrame, frame: str, what: str, enough: bool) -> None:
    if not enough:
        have = ", ".join(f"A = {A:g}: Fr {sorted(g['froude'].round(4))}"
                         for A, g in points.groupby("A")) or "none"
        pytest.skip(f"{frame} frame: {what} not yet among the continuous points ({have})")


def weighted_slope(x, y, e) -> tuple[float, float]:
    """Weighted least-squares slope and its standard error."""
    x, y, e = (np.asarray(a, float) for a in (x, y, e))
    w = 1.0 / e**2
    xm = (w * x).sum() / w.sum()
    sxx = (w * (x - xm) ** 2).sum()
    slope = (w * (x - xm) * (y - (w * y).sum() / w.sum())).sum() / sxx
    return float(slope), float(1.0 / math.sqrt(sxx))


def test_weighted_slope_of_a_known_line():
    slope, err = weighted_slope([0.0, 1.0, 2.0], [1.0, 3.0, 5.0], [1.0, 1.0, 1.0])
    assert slope == pytest.approx(2.0) and err == pytest.approx(1.0 / math.sqrt(2.0))


def test_table_has_the_required_columns():
    runs = pd.read_csv(TABLE)
    for col in ("cohesion.A", "drum.omega", "drum.radius", "drum.rotation", "fill.seed",
                "froude", "R_over_lc", "theta_top", "theta_top_err", "theta_top_paper",
                "theta_top_paper_err", "delta_theta", "delta_theta_paper", "overall_angle",
                "shape", "shape_paper", "delta_over_R", "plug_w", "plug_w_shear",
                "plug_w_eq8", "flowing_layer_thickness", "steady_time", "regime",
                "avalanching", "coriolis_flow_over_g"):
        assert col in runs.columns, col
    assert set(runs["regime"]) <= {"continuous", "uncertain", "intermittent", "stick-slip"}
    # avalanching says what the regime says (None, read as NaN, for an uncertain bed)
    sure = runs[runs["regime"] != "uncertain"]
    assert (sure["avalanching"].astype(bool) == (sure["regime"] != "continuous")).all()
    assert runs.loc[runs["regime"] == "uncertain", "avalanching"].isna().all()




def _params(xfails: dict, measures: tuple[str, ...]) -> list:
    """(frame, measure) parameters, each (frame, measure) of ``xfails`` an xfail(strict) with
    its reason."""
    out = []
    for frame in FRAMES:
        for measure in measures:
            reason = xfails.get((frame, measure))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            out.append(pytest.param(frame, measure, marks=marks, id=f"{frame}-{measure}"))
    return out


# the gravity frame's A' = 0.0338, Fr = 1e-2 point is out: its seed-2 bed surges (regime
# "uncertain" by today's rule on its committed series), so A = 0.2 has three continuous rates
THETA_RISES_XFAIL = {
    ("gravity", "theta_top"): "gravity frame, thirds: holds at A = 0 and 0.1 (6.6 and 4.9 "
    "standard errors), not at A = 0.2 (170 +- 140 deg tau, 1.2; it holds with the seeds' "
    "scatter alone as error)",
    ("right", "theta_top"): "right frame, thirds: holds at A = 0 and 0.2 (10.1 and 3.0 "
    "standard errors), not at A = 0.1 (161 +- 110 deg tau, 1.5; the thirds take in the wall "
    "shoulders); the paper's measure holds at every A",
}


@pytest.mark.parametrize("frame,measure", _params(THETA_RISES_XFAIL,
                                                  ("theta_top_paper", "theta_top")))
def test_theta_top_rises_with_omega_at_every_A(frame, measure):
    points = in_frame(frame)
    slopes = [(A, *weighted_slope(g["paper_omega"], g[measure], g[measure + "_err"]))
              for A, g in by_A(points, 3)]
    need(points, frame, "an A with 3 continuous rates", len(slopes) > 0)
    for A, s, e in slopes:
        assert s > Z * e, f"A = {A}: d {measure} / d Omega = {s:.3g} +- {e:.2g}"


@pytest.mark.parametrize("measure", [
    pytest.param("theta_top_paper", marks=pytest.mark.xfail(strict=True, reason=(
        "gravity frame: the slopes do not fall with A (185 +- 72, 507 +- 88, 353 +- 130 deg "
        "per 1/tau of paper-equivalent Omega at A = 0, 0.1, 0.2)"))),
    pytest.param("theta_top", marks=pytest.mark.xfail(strict=True, reason=(
        "gravity frame: the slopes fall with A (424 +- 64, 400 +- 82, 170 +- 140) but not by "
        "2 combined errors (0.2 and 1.4)")))])
def test_slope_of_theta_top_falls_with_A_gravity_frame(measure):
    points = in_frame("gravity")
    slopes = [(A, *weighted_slope(g["paper_omega"], g[measure], g[measure + "_err"]))
              for A, g in by_A(points, 3)]
    need(points, "gravity", "two A with 3 continuous rates", len(slopes) >= 2)
    for (a0, s0, e0), (a1, s1, e1) in zip(slopes, slopes[1:]):
        assert s0 - s1 > Z * math.hypot(e0, e1), \
            f"slope at A = {a0}: {s0:.3g} +- {e0:.2g}, at A = {a1}: {s1:.3g} +- {e1:.2g}"


THETA_WITH_A_XFAIL = {
    ("gravity", "theta_top"): "gravity frame, thirds: at Fr = 1.6e-2 (the lowest rate where "
    "all three A flow continuously) 25.2, 27.0, 27.6 deg, slope 1.2 standard errors (the "
    "cohesionless pair differs by 3.4 deg); the paper's measure holds there (3.3)",
}


@pytest.mark.parametrize("frame,measure", _params(THETA_WITH_A_XFAIL,
                                                  ("theta_top_paper", "theta_top")))
def test_theta_top_rises_with_A_at_the_lowest_rate(frame, measure):
    """At the lowest rate where all three cohesions flow: theta_top rises across A = 0-0.2."""
    points = in_frame(frame)
    full = [om for om, g in points.groupby(points["paper_omega"].round(7)) if len(g) >= 3]
    need(points, frame, "a rate with all three A continuous", bool(full))
    g = points[points["paper_omega"].round(7) == min(full)].sort_values("A")
    s, e = weighted_slope(g["A"], g[measure], g[measure + "_err"])
    assert s > Z * e, f"Omega = {min(full):.3g}: d {measure} / dA = {s:.3g} +- {e:.2g}"


SHAPE_XFAIL = {
    ("gravity", "delta_theta_paper"): "gravity frame, paper's measure: delta_theta does not "
    "rise with Omega at any A (slopes -1.4, +0.7, -0.7 standard errors at A = 0, 0.1, 0.2); "
    "every bed convex, -3.0 to -5.2 deg",
    ("gravity", "delta_theta"): "gravity frame, thirds: delta_theta rises with Omega at A = 0 "
    "and 0.1 (3.1 and 4.2 standard errors) but not at A = 0.2 (0.0); the thirds take in the "
    "wall shoulders",
}


@pytest.mark.parametrize("frame,measure", _params(SHAPE_XFAIL,
                                                  ("delta_theta_paper", "delta_theta")))
def test_surface_turns_from_convex_toward_concave_as_omega_rises(frame, measure):
    """The shape at low Omega against high Omega: delta_theta (> 0 concave) rises with Omega
    at every A (the paper: convex or flat at low Omega, inverted S at high Omega)."""
    points = in_frame(frame)
    slopes = [(A, *weighted_slope(g["paper_omega"], g[measure], g[measure + "_err"]))
              for A, g in by_A(points, 3)]
    need(points, frame, "an A with 3 continuous rates", len(slopes) > 0)
    for A, s, e in slopes:
        assert s > Z * e, f"A = {A}: d {measure} / d Omega = {s:.3g} +- {e:.2g}"


def crossover(g: pd.DataFrame, key: str) -> float:
    """Omega where delta_theta crosses 0 upwards (linear interpolation), inf if never."""
    om, dth = g["paper_omega"].to_numpy(), g[key].to_numpy()
    for i in range(len(om) - 1):
        if dth[i] <= 0 < dth[i + 1]:
            return float(om[i] + (om[i + 1] - om[i]) * -dth[i] / (dth[i + 1] - dth[i]))
    return 0.0 if dth[0] > 0 else math.inf


@pytest.mark.xfail(strict=True, reason="gravity frame: every continuous bed is convex "
                   "(paper's measure -3.0 to -5.2 deg, thirds -3.4 to -8.7): no crossover")
def test_convex_to_concave_crossover_gravity_frame():
    points = in_frame("gravity")
    cross = [(A, crossover(g, "delta_theta_paper")) for A, g in by_A(points, 3)]
    assert any(math.isfinite(c) for _, c in cross), f"no crossover at any A: {cross}"


def test_a_concave_bed_appears_in_the_right_frame_and_later_with_cohesion():
    """The paper's inverted S: in the frame right at each Fr some continuous bed is concave
    (delta_theta of the paper's measure above the flat band by 2 errors); where two cohesions
    both turn concave, the stronger one does so at a larger Omega."""
    points = in_frame("right")
    concave = points[points["delta_theta_paper"] - Z * points["delta_theta_paper_err"]
                     > 2.0]
    assert len(concave), "no concave bed: delta_theta_paper " + ", ".join(
        f"{v:.1f}" for v in points["delta_theta_paper"])
    first = concave.groupby("A")["paper_omega"].min().sort_index()
    assert first.is_monotonic_increasing, f"first concave Omega per A: {first.to_dict()}"


CROSSOVER_XFAIL = {
    ("gravity", "delta_theta_paper"): "gravity frame: delta_theta does not rise with Omega "
    "near the top rates (every bed still convex at Fr = 4e-2): no crossover to move",
    ("gravity", "delta_theta"): "gravity frame: every bed is still convex at Fr = 4e-2",
}


@pytest.mark.parametrize("frame,measure", _params(CROSSOVER_XFAIL,
                                                  ("delta_theta_paper", "delta_theta")))
def test_the_crossover_moves_to_larger_omega_with_A(frame, measure):
    """The paper: the convex -> concave crossover moves to larger Omega with A. The shift of
    the strongest cohesion's crossover over the cohesionless one's, from their delta_theta
    difference at the highest common rate over the rise of delta_theta with Omega there
    (analysis.paper.crossover_shift), must be positive by 2 errors. Right frame, paper's
    measure: 0.00135 +- 0.00065 in Omega (2.1 errors) with five packings of A = 0 and 0.2 at
    Fr = 4e-2; two of them were added after three gave 1.7 errors (docs/paper.md)."""
    points = in_frame(frame)
    three = list(by_A(points, 3))
    need(points, frame, "two A with 3 continuous rates", len(three) >= 2)
    (a0, g0), (a1, g1) = three[0], three[-1]
    shift, err, fr = paper.crossover_shift(g0, g1, measure)
    assert math.isfinite(shift), f"{measure} does not rise with Omega at the top rates"
    assert shift > Z * err, (f"crossover shift A = {a0} -> {a1} (read at Fr = {fr:.2g}): "
                             f"{shift:.5f} +- {err:.5f}")


def _frames(xfails: dict) -> list:
    return [pytest.param(f, marks=[pytest.mark.xfail(strict=True, reason=xfails[f])]
                         if f in xfails else [], id=f) for f in FRAMES]


@pytest.mark.parametrize("frame", _frames({
    "right": "right frame (wall frame above 3.6e-3): d(delta/R)/dA holds at Fr = 1.6e-2 "
             "and 2.5e-2 (3.1 and 2.6 standard errors), not at 3.2e-2 (1.8) nor 4e-2 (0.030 "
             "+- 0.017, 1.7): the vortex sinks less with A as Omega grows, where it does at "
             "every rate in the gravity frame"}))
def test_vortex_depth_rises_with_A_at_every_omega(frame):
    points = in_frame(frame)
    checked = 0
    for om, g in points.groupby(points["paper_omega"].round(7)):
        g = g.sort_values("A")
        if len(g) < 3:  # the statement is about the whole range, A = 0 to 0.2
            continue
        slope, err = weighted_slope(g["A"], g["delta_over_R"], g["delta_over_R_err"])
        assert slope > Z * err, f"Omega = {om:.3g}: d(delta/R)/dA = {slope:.3g} +- {err:.2g}"
        checked += 1
    need(points, frame, "a rate with all three A continuous", checked > 0)


@pytest.mark.parametrize("frame", _frames({
    "right": "right frame: the slopes fall with A (3.6 +- 0.3, 3.0 +- 0.9, 1.3 +- 0.8 per "
             "1/tau of paper-equivalent Omega at A = 0, 0.1, 0.2) but delta/R's rise with "
             "Omega is not significant at A = 0.2 (1.6 standard errors); with the seeds' "
             "scatter alone as error it holds"}))
def test_vortex_depth_grows_with_omega_more_slowly_with_cohesion(frame):
    """delta/R rises with Omega at every A, and its slope at the strongest cohesion is below
    the cohesionless one (the paper: the vortex sinks with Omega, less so as A grows)."""
    points = in_frame(frame)
    slopes = [(A, *weighted_slope(g["paper_omega"], g["delta_over_R"],
                                  g["delta_over_R_err"])) for A, g in by_A(points, 3)]
    need(points, frame, "A = 0 and A = 0.2 with 3 continuous rates each",
         len(slopes) >= 2 and slopes[0][0] == 0.0 and slopes[-1][0] > 0.15)
    for A, s, e in slopes:
        assert s > Z * e, f"A = {A}: d(delta/R)/dOmega = {s:.3g} +- {e:.2g}"
    (a0, s0, e0), (a1, s1, e1) = slopes[0], slopes[-1]
    assert s0 - s1 > Z * math.hypot(e0, e1), \
        f"slope at A = {a0}: {s0:.3g} +- {e0:.2g}, at A = {a1}: {s1:.3g} +- {e1:.2g}"


def _plug_error(e) -> np.ndarray:
    e = np.asarray(e, float)
    return np.sqrt(np.where(np.isfinite(e), e, 0.0) ** 2 + PLUG_RESOLUTION**2)


@pytest.mark.parametrize("frame", _frames({
    "right": "right frame: at the four wall-frame rates where A = 0 and 0.2 both flow, "
             "w_shear(0.2) - w_shear(0) = 0.033 +- 0.109 d: no weakly sheared layer"}))
def test_a_weakly_sheared_surface_layer_with_cohesion_and_not_without(frame):
    """The plug at A > 0 against A = 0: w_shear (the depth over which the shear rate stays
    below half its maximum) at the strongest cohesion exceeds the cohesionless one, the rates
    where both flow taken together; the strict w (a quarter of the maximum) is reported."""
    points = in_frame(frame)
    a_max = points["A"].max() if len(points) else 0.0
    dry = points[points["A"] == 0].set_index(points["paper_omega"].round(7)[points["A"] == 0])
    wet = points[points["A"] == a_max]
    wet = wet.set_index(wet["paper_omega"].round(7))
    common = dry.index.intersection(wet.index)
    need(points, frame, "a rate where A = 0 and A = 0.2 both flow",
         a_max > 0.15 and len(common) > 0)
    diff = wet.loc[common, "plug_w_shear"] - dry.loc[common, "plug_w_shear"]
    err = np.hypot(_plug_error(wet.loc[common, "plug_w_shear_err"]),
                   _plug_error(dry.loc[common, "plug_w_shear_err"]))
    w = 1.0 / err**2
    mean, mean_err = float((w * diff).sum() / w.sum()), float(1.0 / math.sqrt(w.sum()))
    assert mean > Z * mean_err, \
        f"w_shear(A = {a_max:g}) - w_shear(0) = {mean:.3f} +- {mean_err:.3f} d"


@pytest.mark.xfail(strict=True, reason="not reproduced at R = 24 d: the strict plug w is 0 "
                   "where Eq. 8 predicts 1.8-2.1 d (A = 0.1) and 3.5-3.9 d (A = 0.2), 2-4 "
                   "grains, about the width of the free surface itself (docs/paper.md)")
@pytest.mark.parametrize("frame", FRAMES)
def test_plug_follows_eq8_within_20_percent(frame):
    cohesive = in_frame(frame)
    cohesive = cohesive[cohesive["A"] > 0]
    need(cohesive, frame, "a continuous cohesive state point", len(cohesive) > 0)
    ratio = cohesive["plug_w"] / cohesive["plug_w_eq8"]
    assert ((ratio - 1.0).abs() <= 0.2).all(), \
        "w / w_Eq8 = " + ", ".join(f"{r:.2f}" for r in ratio)


def _large_drum_points() -> pd.DataFrame:
    p = pd.read_csv(POINTS)
    p = p[(p["drum.radius"] == 60.0) & p["all_continuous"].astype(bool)].copy()
    p["A"] = p["paper_A"].round(4)
    return p


@pytest.mark.xfail(strict=True, reason="not reproduced at R = 60 d so far (Fr = 1e-2, wall "
                   "frame, one packing each): at A = 0.2 the strict w is 5.97 +- 0.10 d and "
                   "w_shear 7.83 +- 0.06 d against Eq. 8's 10.79 d (0.55 and 0.73 of it); at "
                   "A = 0.1 2.38 +- 0.29 and 4.80 +- 0.31 d against 5.80 d (0.41 and 0.83)")
def test_plug_follows_eq8_within_20_percent_at_r60():
    """The strict w and the weak-shear w_shear both within 20 % of Eq. 8 at every continuous
    cohesive R = 60 d point, and both cohesive A present (the issue's goal)."""
    cohesive = _large_drum_points()
    cohesive = cohesive[cohesive["A"] > 0]
    if not len(cohesive):
        pytest.skip("no continuous cohesive R = 60 d point")
    assert sorted(cohesive["A"].unique()) == [0.1, 0.2], "both cohesive A at R = 60 d"
    for k in ("plug_w", "plug_w_shear"):
        ratio = cohesive[k] / cohesive["plug_w_eq8"]
        assert ((ratio - 1.0).abs() <= 0.2).all(), \
            f"{k} / w_Eq8 = " + ", ".join(f"{r:.2f}" for r in ratio)
