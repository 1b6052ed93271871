"""drumlmp.analysis.paper on tables and folders whose answers are known by hand: the frame rule,
the state points' errors, the two frames' difference in sigma, where the frames part, the
paper's angles re-measured from a committed profile, and harvest."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from drumlmp.analysis import paper

pytestmark = pytest.mark.unit


def test_right_frame_is_the_papers_inside_its_range():
    # the paper's top rate Fr = 3.6e-3; the reduced grid's own 3.55e-3 (Omega' = 0.012162)
    assert paper.right_frame(24 * 0.012162**2) == "gravity"
    assert paper.right_frame(3.6e-3) == "gravity"
    assert paper.right_frame(3.7e-3) == "wall"
    assert paper.right_frame(1e-2) == "wall"


def _runs(values, errors, rotation="gravity", omega=0.02, seeds=None) -> pd.DataFrame:
    n = len(values)
    rows = []
    for i in range(n):
        row = {k: v for k, v in zip(paper.POINT_KEYS, (24.0, 5.0, 2e5, 2.5e-4, 0.0, omega,
                                                        rotation))}
        row.update({"fill.seed": (seeds or list(range(1, n + 1)))[i], "froude": 24 * omega**2,
                    "R_over_lc": math.inf, "paper_A": 0.0, "paper_omega": omega,
                    "regime": "continuous", "equilibration_regime": "continuous",
                    "continuous_throughout": True, "steady_time": 20.0, "cpu_s": 100.0,
                    "coriolis_flow_over_g": 0.05, "shape": "convex", "shape_paper": "convex"})
        for k in paper.OBSERVABLES:
            row[k], row[k + "_err"], row[k + "_err_scaled"] = values[i], errors[i], errors[i]
        rows.append(row)
    return pd.DataFrame(rows)


def test_state_point_error_is_the_larger_of_the_seeds_and_the_quoted_errors():
    table = _runs([1.0, 3.0], [0.5, 0.5])
    p = paper.state_points(table).iloc[0]
    assert p["theta_top"] == pytest.approx(2.0)
    assert p["theta_top_err_seeds"] == pytest.approx(math.sqrt(2.0) / math.sqrt(2.0))  # 1.0
    assert p["theta_top_err_quoted"] == pytest.approx(math.sqrt(0.5) / 2.0)
    assert p["theta_top_err"] == pytest.approx(1.0)
    # a packing scatter of 2 on top of each run's 0.5: sqrt(2 (0.25 + 4)) / 2 = 1.458
    with_p = paper.state_points(table, {"theta_top": 2.0}).iloc[0]
    assert with_p["theta_top_err"] == pytest.approx(math.sqrt(2 * 4.25) / 2.0)


def test_error_check_pools_both_frames_for_the_packing_scatter():
    # per frame one point of two seeds: values 1, 3 (gravity) and 0, 2 (wall), errors 0.5;
    # both pooled: chi^2(s) = 2 points * 2 * 1^2 / (0.25 + s^2) = dof 2 at s^2 = 1.75 (the
    # gravity frame's point alone, dof 1, has no finite upper end: test_uncertainty)
    table = pd.concat([_runs([1.0, 3.0], [0.5, 0.5]),
                       _runs([0.0, 2.0], [0.5, 0.5], rotation="wall")], ignore_index=True)
    check = paper.error_check(table)
    assert set(check["frames"]) == {"gravity", "wall", "both"}
    assert check["frames"]["gravity"]["theta_top"]["quoted"]["reduced_chi2"] == \
        pytest.approx(8.0)  # (1 / 0.5)^2 * 2 / 1 dof
    assert paper.packing_sds(check)["theta_top"] == pytest.approx(math.sqrt(1.75), rel=1e-6)


def test_frame_comparison_and_where_the_frames_part():
    rows = []
    for omega, shift in ((0.012, 0.1), (0.02, 3.0), (0.04, 6.0)):
        rows += [_runs([10.0, 10.0], [0.3, 0.3], "gravity", omega),
                 _runs([10.0 + shift] * 2, [0.4, 0.4], "wall", omega)]
    points = paper.state_points(pd.concat(rows, ignore_index=True))
    comp = paper.frame_comparison(points)
    assert len(comp) == 3
    # each frame's error: max(seed scatter 0, sqrt(2 e^2) / 2) = e / sqrt(2)
    err = math.hypot(0.3, 0.4) / math.sqrt(2.0)
    assert comp["theta_top_diff"].tolist() == pytest.approx([0.1, 3.0, 6.0])
    assert comp["theta_top_z"].tolist() == pytest.approx([0.1 / err, 3.0 / err, 6.0 / err])
    parted = paper.parting_froude(comp)["theta_top"]
    assert parted["parted_from_froude"] == pytest.approx(round(24 * 0.02**2, 6))
    # a point above it inside 2 sigma: no Fr from which every point parts
    comp.loc[2, "theta_top_z"] = 1.0
    assert paper.parting_froude(comp)["theta_top"]["parted_from_froude"] is None


def test_papers_angles_remeasured_from_a_straight_profile():
    """A straight surface at 30 deg across the drum: both regions read 30 deg, delta 0; with
    per-column errors the resampled error is positive and of the size a line fit gives."""
    R = 24.0
    x = np.arange(-20.5, 20.6, 1.0)
    h = -math.tan(math.radians(30.0)) * x - 2.0
    inside = np.hypot(x, h) < R - 0.5
    prof = pd.DataFrame({"x": x[inside], "h": h[inside], "h_err": 0.0})
    exact = paper.remeasure_paper_angles(prof, R, draws=20)
    assert exact["theta_top_paper"] == pytest.approx(30.0, abs=1e-9)
    assert exact["theta_bottom_paper"] == pytest.approx(30.0, abs=1e-9)
    assert exact["delta_theta_paper_err"] == pytest.approx(0.0, abs=1e-9)
    noisy = paper.remeasure_paper_angles(prof.assign(h_err=0.05), R, draws=200)
    assert 0.0 < noisy["theta_top_paper_err"] < 1.0


def test_harvest_copies_the_small_tables_of_analysed_runs_only(tmp_path):
    run = tmp_path / "runs" / "A0-omega0.02-abc"
    (run / "analysis").mkdir(parents=True)
    (run / "analysis" / "summary.json").write_text(json.dumps({"regime": "continuous"}))
    (run / "analysis" / "surface_profile.csv").write_text("x,h,h_err\n0,0,0\n")
    (run / "scene.toml").write_text("[drum]\nradius = 24.0\n")
    (run / "dump.grains.lammpstrj").write_text("big")
    raw = tmp_path / "runs" / "not-analysed"
    raw.mkdir()
    kept = paper.harvest([run, raw], tmp_path / "kept")
    assert [p.name for p in kept] == [run.name]
    assert sorted(p.name for p in kept[0].iterdir()) == ["scene.toml", "summary.json",
                                                          "surface_profile.csv"]


def _soft_points(kn, values, seeds, regime="continuous", cpu=100.0, dt=2.5e-4,
                 swings=None):
    rows = []
    for A, v in values.items():
        table = _runs([v] * seeds, [0.5] * seeds, rotation="wall", omega=0.020412)
        table["contact.kn"], table["numerics.dt"], table["cohesion.A"] = kn, dt, A
        table["paper_A"], table["cpu_s"] = A * 142 / 24, cpu
        table["regime"] = regime if isinstance(regime, str) else list(regime)
        if swings is not None:
            table["regime_swing"] = list(swings)
        rows.append(table)
    return paper.state_points(pd.concat(rows, ignore_index=True))


def test_softening_rows_are_validated_by_their_z_and_their_packings():
    """Every observable 0.25 above the reference with errors 0.5/sqrt(2) each side: z = 0.25 /
    0.5 = 0.5 for all 11 x 2 comparisons (mean z^2 0.25, validated); shifted by 3 (z = 6: past
    the 95 % bound of 22 normals, 3.05), or with one packing, or a regime changed: not."""
    ref = _soft_points(2e5, {0.016901: 10.0, 0.033803: 20.0}, seeds=2, cpu=100.0)
    for shift, seeds, regime, validated in ((0.25, 2, "continuous", True),
                                            (3.0, 2, "continuous", False),
                                            (0.25, 1, "continuous", False),
                                            (0.25, 2, "uncertain", False)):
        soft = _soft_points(2e4, {0.016901: 10.0 + shift, 0.033803: 20.0 + shift}, seeds,
                            regime=regime, cpu=30.0, dt=7.9e-4)
        comp = paper.softening_comparison(pd.concat([ref, soft], ignore_index=True))
        assert len(comp) == 2 and comp["cpu_ratio"].tolist() == pytest.approx([0.3, 0.3])
        row = paper.softening_menu(comp)["rows"][0]
        assert row["comparisons"] == 2 * len(paper.SOFTENING_OBSERVABLES)
        if seeds == 2:
            z = shift / math.hypot(0.5 / math.sqrt(2), 0.5 / math.sqrt(2))
            assert row["mean_z2"] == pytest.approx(z**2)
        assert row["max_abs_z_bound"] == pytest.approx(3.0521, abs=1e-3)
        assert row["validated"] is validated, (shift, seeds, regime)


def test_a_shift_common_to_both_cohesions_fails_validation_alone():
    """One observable 2.1 combined errors low at both cohesions, all else equal: the mean z^2
    (2 x 2.1^2 / 22 = 0.40), the largest |z| (2.1 < 3.05) pass, the combined z (2.1 sqrt(2) =
    2.97 > 2.84, the bound of the largest of 11) does not; at 1.9 each (2.69) it passes."""
    ref = _soft_points(2e5, {0.016901: 10.0, 0.033803: 20.0}, seeds=2)
    err = math.hypot(0.5 / math.sqrt(2), 0.5 / math.sqrt(2))
    for z, validated in ((2.1, False), (1.9, True)):
        soft = _soft_points(2e4, {0.016901: 10.0, 0.033803: 20.0}, seeds=2, dt=7.9e-4)
        soft["overall_angle"] -= z * err
        comp = paper.softening_comparison(pd.concat([ref, soft], ignore_index=True))
        row = paper.softening_menu(comp)["rows"][0]
        assert row["mean_z2"] == pytest.approx(2 * z**2 / 22)
        assert row["worst_combined"] == "overall_angle"
        assert row["combined_z"]["overall_angle"] == pytest.approx(-z * math.sqrt(2))
        assert row["max_abs_combined_z_bound"] == pytest.approx(2.8376, abs=1e-3)
        assert row["validated"] is validated, z


def test_the_regime_is_kept_by_its_classes_and_its_swing_not_by_its_labels():
    """The reference's own packings differ (one of three uncertain, near a threshold): a
    softened point whose three packings all flow continuously keeps the regime, with swings
    K90/K10 of 1.5, 1.8, 2.1 against the reference's 1.6, 1.9, 2.2 (z = -0.41); one whose swing
    doubles (3.0, 3.6, 4.2: still continuous by its label, z = +4.8 > 2.24, the bound of the
    largest of two normals) does not, nor one whose packings all turn uncertain."""
    ref = _soft_points(2e5, {0.016901: 10.0, 0.033803: 20.0}, seeds=3,
                       regime=("continuous", "uncertain", "continuous"),
                       swings=(1.6, 1.9, 2.2))
    cases = ((("continuous",) * 3, (1.5, 1.8, 2.1), True),
             (("continuous",) * 3, (3.0, 3.6, 4.2), False),
             (("uncertain",) * 3, (1.5, 1.8, 2.1), False))
    for regime, swings, kept in cases:
        soft = _soft_points(2e4, {0.016901: 10.0, 0.033803: 20.0}, seeds=3, regime=regime,
                            dt=7.9e-4, swings=swings)
        comp = paper.softening_comparison(pd.concat([ref, soft], ignore_index=True))
        row = paper.softening_menu(comp)["rows"][0]
        z = (np.log(swings).mean() - np.log((1.6, 1.9, 2.2)).mean()) / math.sqrt(
            np.log(swings).var(ddof=1) / 3 + np.log((1.6, 1.9, 2.2)).var(ddof=1) / 3)
        assert row["log_swing_z"] == pytest.approx([z, z])
        assert row["log_swing_z_bound"] == pytest.approx(2.2414, abs=1e-3)
        assert row["regime_kept"] is kept and row["validated"] is kept, regime


def test_crossover_of_a_known_line_and_its_error_from_the_scatter_it_predicts():
    """delta_theta = 100 (Omega - 0.02) at Omega = 0.01, 0.02, 0.03, errors 0.1: the crossing
    is 0.02 and its error sqrt(0.01 / 3) / 100 = 5.77e-4 (Omega_w = 0.02, a = 0); 4000 noisy
    copies scatter by that error within 5 % (the standard error of a standard deviation from
    4000 draws is 1.1 %, the slope 100 is known to 7 %, so the delta method holds to about 1 %)."""
    om, e = np.array([0.01, 0.02, 0.03]), np.full(3, 0.1)
    c, ce = paper.crossover_omega(om, 100 * (om - 0.02), e)
    assert c == pytest.approx(0.02, abs=1e-12)
    assert ce == pytest.approx(math.sqrt(0.01 / 3) / 100, rel=1e-9)
    rng = np.random.default_rng(7)
    draws = [paper.crossover_omega(om, 100 * (om - 0.02) + rng.normal(0, 0.1, 3), e)[0]
             for _ in range(4000)]
    assert np.std(draws) == pytest.approx(ce, rel=0.05)
    # a slope within 2 errors of none resolves nothing (b = 1 against its error 7.07)
    assert math.isnan(paper.crossover_omega(om, 1.0 * (om - 0.02), e)[0])


def test_crossing_says_where_the_crossover_lies_against_the_rates_measured():
    """Only the three highest rates count: still convex at the highest (by 2 errors), already
    concave at the lowest of them, a crossing inside, or none (a slope of zero)."""
    def g(values, err=0.5):
        om = [0.005, 0.01, 0.02, 0.03]
        return pd.DataFrame({"paper_omega": om, "froude": [142 * o**2 for o in om],
                             "d": values, "d_err": [err] * 4})
    assert paper.crossing(g([9.0, -6.0, -4.0, -2.0]), "d") == ("above", 0.03, 0.0)
    assert paper.crossing(g([-9.0, 2.0, 3.0, 4.0]), "d") == ("below", 0.01, 0.0)
    kind, c, _ = paper.crossing(g([-9.0, -2.0, 0.0, 2.0]), "d")
    assert kind == "at" and c == pytest.approx(0.02)
    assert paper.crossing(g([0.0, 0.0, 0.0, 0.0]), "d")[0] == "none"


def test_crossover_shift_of_two_parallel_lines_and_its_error():
    """delta_theta = 100 (Omega - 0.02) and 100 (Omega - 0.025) at Omega = 0.01, 0.02, 0.03
    (errors 0.1): the stronger cohesion crosses 0.005 later; its error, with d = -0.5 at the
    highest rate, e_d = 0.1 sqrt(2), the pooled slope 100 +- 5 (two slopes of 7.07 each):
    sqrt((0.1414/100)^2 + (0.5 * 5 / 100^2)^2) = 1.436e-3, and 4000 noisy copies scatter by it
    within 5 %. Lines that do not rise give no shift."""
    def g(offset, noise=None):
        om = np.array([0.01, 0.02, 0.03])
        y = 100 * (om - offset) + (0 if noise is None else noise)
        return pd.DataFrame({"paper_omega": om, "froude": 142 * om**2, "d": y,
                             "d_err": [0.1] * 3})
    shift, err, fr = paper.crossover_shift(g(0.02), g(0.025), "d")
    assert shift == pytest.approx(0.005) and fr == pytest.approx(142 * 0.03**2)
    assert err == pytest.approx(math.hypot(0.1 * math.sqrt(2) / 100, 0.5 * 5 / 100**2),
                                rel=1e-6)
    rng = np.random.default_rng(3)
    draws = [paper.crossover_shift(g(0.02, rng.normal(0, 0.1, 3)),
                                   g(0.025, rng.normal(0, 0.1, 3)), "d")[0]
             for _ in range(4000)]
    assert np.std(draws) == pytest.approx(err, rel=0.05)
    flat = g(0.02).assign(d=0.0)
    assert math.isnan(paper.crossover_shift(flat, flat, "d")[0])


def test_production_drift_tells_a_drifting_window_from_a_steady_one(tmp_path):
    """Two continuous runs' production series: white noise (its halves agree: z < 3 for
    every series) and the same noise on a ramp of 20 noise widths in the overall angle (z of
    order 10); a stick-slip run is left out."""
    rng = np.random.default_rng(1)
    t = np.arange(81) * 0.5
    rows = []
    for name, ramp, regime, by in (("steady", 0.0, "continuous", True),
                                   ("ramp", 20.0, "continuous", False),
                                   ("slips", 0.0, "stick-slip", True)):
        folder = tmp_path / name
        folder.mkdir()
        noise = {k: rng.normal(10.0, 1.0, t.size) for k in paper.DRIFT_OBSERVABLES}
        noise["overall_angle"] = noise["overall_angle"] + ramp * t / t[-1]
        pd.DataFrame({"time": t, **noise}).to_csv(folder / "frame_series.csv", index=False)
        rows.append({"folder": str(folder), "regime": regime,
                     "equilibration_stopped_by_detector": by})
    out = paper.production_drift(pd.DataFrame(rows))["groups"]
    assert sorted(out) == ["cap", "detector"]
    assert all(v["runs"] == 1 and v["max"] < 3.0 for v in out["detector"].values())
    assert out["cap"]["overall_angle"]["max"] > 8.0
    assert out["cap"]["kinetic_energy"]["max"] < 3.0


def test_thirds_without_shoulders_of_a_straight_surface_with_wall_shoulders(tmp_path):
    """A straight surface at 30 deg through the centre of a drum of R = 24 d whose points within
    5 d of the wall bend into it more steeply (45 deg at the top end, 60 deg at the bottom end,
    so that they stay within 5 d of the wall): the thirds take in the shoulders and read a
    convex delta_theta below -2 deg; with the shoulders cut the surface is straight and
    delta_theta is 0 to rounding."""
    R, slope = 24.0, math.tan(math.radians(30.0))
    x = np.arange(-20.5, 21.0, 1.0)
    h = -slope * x
    shoulder = R - np.hypot(x, h) < 5.0
    for side, angle in ((x < 0, 45.0), (x > 0, 60.0)):
        part = shoulder & side
        edge = x[part].max() if angle == 45.0 else x[part].min()
        h[part] = -slope * edge - math.tan(math.radians(angle)) * (x[part] - edge)
    assert np.array_equal(R - np.hypot(x, h) < 5.0, shoulder)  # the cut finds the same points
    folder = tmp_path / "run"
    folder.mkdir()
    pd.DataFrame({"x": x, "h": h, "h_err": 0.01}).to_csv(folder / "surface_profile.csv",
                                                         index=False)
    row = {k: v for k, v in zip(paper.POINT_KEYS, (24.0, 5.0, 2e5, 2.5e-4, 0.0, 0.04, "wall"))}
    row.update(folder=str(folder), froude=0.04, regime="continuous", warm_start_from=None,
               paper_A=0.0, delta_theta_paper=0.0)
    out = paper.thirds_without_shoulders(pd.DataFrame([row])).iloc[0]
    assert out["packings"] == 1
    assert out["thirds"] < -2.0
    assert out["thirds_without_shoulders"] == pytest.approx(0.0, abs=1e-9)


def test_a_repeat_run_is_paired_with_its_original_and_not_counted_as_a_packing():
    """A check-* campaign's run of seed 1 at a grid point: paired with the grid's seed-1 run
    (overall angle 31.0 +- 0.3 against 30.0 +- 0.4: z = 1 / 0.5 = 2), not with seed 2, and
    left out of the grid's packings by is_repeat."""
    table = _runs([30.0, 33.0], [0.4, 0.4])
    table["campaign"], table["run"] = "paper-R24", ["s1", "s2"]
    rep = _runs([31.0], [0.3])
    rep["campaign"], rep["run"] = "check-R24-capped", ["s1-capped"]
    both = pd.concat([table, rep], ignore_index=True)
    both["warm_start_from"], both["t0"], both["t1"] = None, [50.0, 55.0, 80.0], [90.0, 95.0,
                                                                               120.0]
    assert paper.is_repeat(both).tolist() == [False, False, True]
    (pair,) = paper.repeat_pairs(both)["pairs"]
    assert pair["original"] == "s1" and pair["windows"] == [[50.0, 90.0], [80.0, 120.0]]
    assert pair["z"]["overall_angle"] == pytest.approx(2.0)


def test_size_comparison_pairs_the_same_fr_a_and_frame_across_sizes():
    """Two packings of the reduced grid (values 30, 32, errors 0.5: point 31 +- 1.0 from the
    seeds) against one packing at R = 60 d and the same Fr (Omega' = sqrt(Fr / R)) reading 28
    +- 0.6: difference -3 over hypot(1.0, 0.6); a rate the large drum did not run, or another
    frame, is not paired."""
    fr = 24 * 0.02**2
    small = _runs([30.0, 32.0], [0.5, 0.5], "wall", 0.02)
    other = _runs([30.0, 32.0], [0.5, 0.5], "wall", 0.03)
    large = _runs([28.0], [0.6], "wall", math.sqrt(fr / 60.0))
    large["drum.radius"], large["drum.width"], large["contact.kn"] = 60.0, 10.0, 6e4
    large["froude"] = fr
    gravity = large.assign(**{"drum.rotation": "gravity"})
    points = paper.state_points(pd.concat([small, other, large, gravity], ignore_index=True))
    sizes = paper.size_comparison(points)
    assert len(sizes) == 1
    row = sizes.iloc[0]
    assert (row["drum.rotation"], row["packings_small"], row["packings_large"]) == ("wall", 2, 1)
    assert row["theta_top_paper_diff"] == pytest.approx(-3.0)
    assert row["theta_top_paper_z"] == pytest.approx(-3.0 / math.hypot(1.0, 0.6))


def _series_run(folder, times, ke, omega=0.0129, A=0.0845, source=None, source_time=None,
                source_A=None):
    folder.mkdir(parents=True)
    (folder / "scene.toml").write_text(f'[drum]\nomega = {omega}\nrotation = "wall"\n'
                                       f"[cohesion]\nA = {A}\n")
    pd.DataFrame({"time": times, "kinetic_energy": ke, "overall_angle": 30.0}).to_csv(
        folder / "frame_series.csv", index=False)
    if source is not None:
        (folder / "warm_start.json").write_text(json.dumps({
            "source": f"/elsewhere/{source}", "source_time": source_time,
            "source_omega": omega, "source_cohesion_A": A if source_A is None else source_A,
            "source_rotation": "wall"}))


def test_a_continuation_is_chained_to_its_source_and_another_state_point_is_not(tmp_path):
    """A run warm-started at t = 100 from a run of the same state point continues its series
    (its own times + 100; the source's from 100 on dropped: its frame at 100 is the
    continuation's first); one started from another A is a new bed and stands alone."""
    _series_run(tmp_path / "a" / "first", [0.0, 50.0, 100.0, 150.0], [1.0, 2.0, 3.0, 99.0])
    _series_run(tmp_path / "b" / "next", [0.0, 50.0], [4.0, 5.0], source="first",
                source_time=100.0)
    _series_run(tmp_path / "c" / "other", [0.0, 50.0], [6.0, 7.0], source="first",
                source_time=100.0, source_A=0.0)
    series, chain = paper.chained_series(tmp_path / "b" / "next")
    assert chain == ["a/first", "b/next"]
    assert series["time"].tolist() == [0.0, 50.0, 100.0, 150.0]
    assert series["kinetic_energy"].tolist() == [1.0, 2.0, 4.0, 5.0]
    series, chain = paper.chained_series(tmp_path / "c" / "other")
    assert chain == ["c/other"] and series["kinetic_energy"].tolist() == [6.0, 7.0]


def test_a_continuation_stands_for_the_run_it_continues():
    """A warm start from a run of the same state point and packing is a continuation: it
    stands for its source; one from another A (or another seed) is a warm start of its own."""
    keys = {f"{s}.{k}": v for (s, k), v in zip(paper.SCENE_FIELDS, (
        0.0845, 0.0129, 60.0, 10.0, "wall", 1, 6e4, 27.386, 4.5e-4))}
    table = pd.DataFrame([
        {**keys, "run": "probe", "warm_start_from": None},
        {**keys, "run": "longer", "warm_start_from": "probe"},
        {**keys, "cohesion.A": 0.0423, "run": "weaker", "warm_start_from": "probe"},
        {**keys, "fill.seed": 2, "run": "reseeded", "warm_start_from": "probe"},
    ])
    assert paper.is_continuation(table).tolist() == [False, True, False, False]
    assert paper.continued(table).tolist() == [True, False, False, False]


def test_a_warm_start_without_a_cold_partner_is_its_points_packing():
    """A warm start whose state point and seed also have a cold run is a pair; one whose point
    has none (a new A started from a neighbour's bed) is that point's packing."""
    keys = {f"{s}.{k}": v for (s, k), v in zip(paper.SCENE_FIELDS, (
        0.0, 0.0129, 60.0, 10.0, "wall", 1, 6e4, 27.386, 4.5e-4))}
    table = pd.DataFrame([
        {**keys, "run": "dry", "warm_start_from": None, "campaign": "c"},
        {**keys, "run": "dry-again", "warm_start_from": "wet", "campaign": "c"},
        {**keys, "cohesion.A": 0.0423, "run": "wet", "warm_start_from": "dry", "campaign": "c"},
    ])
    assert paper.has_cold_partner(table).tolist() == [False, True, False]
