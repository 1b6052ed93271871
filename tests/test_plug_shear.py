"""The weak-shear surface layer w_shear (drumlmp.analysis.flow.plug_thickness_shear) beside
the strict plug w, on shear profiles whose answer is known by hand, through the analysis of
synthetic runs, and on two committed R = 24 d profiles (where the strict w is 0)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from drumlmp.analysis import flow
from drumlmp.analysis.pipeline import analyze_dataset, load_dataset
from drumlmp.analysis.readers import load_run_info
from drumlmp.analysis.synthetic import make_run, tilted_surface

STEP = 0.25  # d, the radial line's sampling
R_S = 5.0  # surface crossing [d]
GMAX = 0.2  # 1/tau
RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
PAPER_RUNS = RESULTS / "paper_runs"


def profile(gamma_of_depth) -> flow.RadialProfile:
    """A radial profile whose shear rate is gamma(depth) below r_s (NaN above)."""
    r = np.arange(0.0, 24.0 + STEP / 2, STEP)
    depth = r - R_S
    shear = np.where(depth >= 0, gamma_of_depth(np.maximum(depth, 0.0)), np.nan)
    nan = np.full_like(r, np.nan)
    return flow.RadialProfile(r, nan, nan, -0.01 * r, nan, nan, shear, 0.0, -1.0, R_S, 15.0)


R_F = R_S + 10.0  # end of the flowing layer


def test_a_weakly_sheared_surface_layer():
    """gamma rises linearly from 0.3 max at the surface to max at 2 d: the strict w is 0
    (0.3 > 0.25 already at the surface), w_shear is where 0.3 + 0.35 s = 0.5, s = 4/7 d."""
    p = profile(lambda s: GMAX * np.minimum(0.3 + 0.35 * s, 1.0))
    w, gmax = flow.plug_thickness(p, R_F)
    assert (w, gmax) == (0.0, pytest.approx(GMAX))
    assert flow.plug_thickness_shear(p, R_F) == pytest.approx(4.0 / 7.0, abs=1e-12)


def test_no_plug_and_a_true_plug():
    """Full shear up to the surface: both 0. No shear down to 2.5 d, then a linear rise to
    max at 3.5 d: w at 2.75 d (0.25 of the rise), w_shear at 3.0 d (half of it)."""
    flat = profile(lambda s: np.full_like(s, GMAX))
    assert flow.plug_thickness(flat, R_F)[0] == 0.0
    assert flow.plug_thickness_shear(flat, R_F) == 0.0
    plug = profile(lambda s: GMAX * np.clip(s - 2.5, 0.0, 1.0))
    assert flow.plug_thickness(plug, R_F)[0] == pytest.approx(2.75, abs=1e-12)
    assert flow.plug_thickness_shear(plug, R_F) == pytest.approx(3.0, abs=1e-12)


def committed_profile(run: Path) -> tuple[flow.RadialProfile, float, dict]:
    """A committed run's shear-rate profile along its radial line, the end of its flowing
    layer r_f [d] and its summary."""
    s = json.loads((run / "summary.json").read_text())
    p = pd.read_csv(run / "vtheta_profile.csv")
    nan = np.full(len(p), np.nan)
    prof = flow.RadialProfile(p["r"].to_numpy(), nan, nan, nan, nan, nan,
                              p["shear_rate"].to_numpy(), 0.0, -1.0, s["surface_r_s"],
                              s["vortex_r"])
    return prof, s["surface_r_s"] + s["flowing_layer_thickness"], s


def test_a_plug_under_a_faster_sheared_skin():
    """The top 0.75 d sheared at 0.6 max (the packing rising from half its bulk value, a few
    grains bouncing on the plug), then 0.05 max down to 4 d, then a linear rise to max at
    5 d: the plug starts inside the one-grain skin, so w is where 0.05 + 0.95 (s - 4) = 0.25,
    s = 4 + 0.2/0.95 d, and w_shear where it is 0.5, s = 4 + 0.45/0.95 d. A low-shear band
    that starts deeper than the skin (1.5 d) is not a surface plug: both 0."""
    def skin(thickness):
        return lambda s: GMAX * np.where(s < thickness, 0.6,
                                         np.clip(0.05 + 0.95 * (s - 4.0), 0.05, 1.0))

    p = profile(skin(0.75))
    assert flow.plug_thickness(p, R_F)[0] == pytest.approx(4.0 + 0.2 / 0.95, abs=1e-12)
    assert flow.plug_thickness_shear(p, R_F) == pytest.approx(4.0 + 0.45 / 0.95, abs=1e-12)
    deep = profile(skin(1.5))
    assert flow.plug_thickness(deep, R_F)[0] == 0.0
    assert flow.plug_thickness_shear(deep, R_F) == 0.0


def test_the_plug_of_the_committed_r60_probe():
    """The R = 60 d wall-frame probe at A' = 0.0845 (committed v_theta profile): its shear
    rate is 0.095 /tau at r_s = 8.013 d (above a quarter of the 0.177 maximum, so a plug
    measured from r_s itself would be 0), falls below 0.044 within a grain (0.035 at
    r = 9.0 d) and stays there down to r = 13.0 d (0.040), crossing the limit before the next
    sample (13.25 d, 0.046): w = 13.0 + 0.25 (0.0443 - 0.040)/(0.046 - 0.040) - 8.013 = 5.17
    d by hand from the CSV's rounded values."""
    prof, r_f, _ = committed_profile(RESULTS / "campaign_runs" / "probe-R60-wall-kn6e4"
                                     / "base-1d68b8ff6f")
    w, gmax = flow.plug_thickness(prof, r_f)
    assert gmax == pytest.approx(0.177, abs=0.001)
    assert w == pytest.approx(5.17, abs=0.02)


def test_the_maximum_is_taken_over_the_flowing_layer_only():
    """A stronger shear below r_f (the drum's creeping bulk does not have one, but the rule
    says so) does not move the crossing."""
    p = profile(lambda s: np.where(s < 10.1, GMAX * np.minimum(0.3 + 0.35 * s, 1.0),
                                   5.0 * GMAX))
    assert flow.plug_thickness_shear(p, R_F) == pytest.approx(4.0 / 7.0, abs=1e-12)


def layered_flow(theta=25.0, offset=-2.5, w=3.0, u0=0.5, top=0.045, shear=0.1, eps=0.02):
    """Flow parallel to a plane surface: a top layer of thickness w sheared at ``top``, then
    at ``shear`` below it (top = 0.45 shear: a weakly sheared surface layer); a weak term
    eps*xi along the normal makes the stagnation point unique."""
    th = math.radians(theta)
    t = (math.cos(th), -math.sin(th))  # down the slope
    n = (math.sin(th), math.cos(th))  # out of the bed

    def velocity(x, y):
        s = np.maximum((offset - math.tan(th) * x - y) * math.cos(th), 0.0)  # depth
        u = np.where(s < w, u0 - top * s, u0 - top * w - shear * (s - w))
        xi = x * t[0] + y * t[1]
        return u * t[0] + eps * xi * n[0], u * t[1] + eps * xi * n[1]

    return velocity


@pytest.mark.parametrize("top, w_shear", [(0.045, 3.0), (0.1, 0.0)])
def test_through_the_analysis(tmp_path, top, w_shear):
    """A 3 d surface layer sheared at 0.45 of the rate below: w_shear sees 3 d, the strict w
    well under 1 d (what it sees is the first half cell, where the surface's half-filled
    cells lower the shear rate: 0.2-0.7 d over packings); sheared at the full rate up to the
    surface: both 0. Within 0.6 d on 0.5 d cells (the strict w's tolerance in
    test_analysis_synthetic); summary.json carries w_shear with a jackknife error like every
    observable."""
    run = make_run(tmp_path / f"layer{top:g}", tilted_surface(25.0, -2.5),
                   layered_flow(top=top), omega=0.01, n_frames=6, frames_per_block=2,
                   bin=0.5)
    s = analyze_dataset(load_dataset(load_run_info(run), "dumps")).summary
    assert s["plug_w"] < 1.0
    assert s["plug_w_shear"] == pytest.approx(w_shear, abs=0.6)
    assert math.isfinite(s["plug_w_shear_err"]) and s["plug_w_shear_err"] >= 0.0
    assert "plug_w_shear" in s["definitions"]["plug"]




@pytest.mark.parametrize("run, w_shear", [
    ("seed1-A0-omega0.020412-e02004716f", 0.249),  # A = 0, Fr = 1e-2
    ("seed1-A0.033803-omega0.020412-f89597835f", 0.959),  # A' = 0.0338, Fr = 1e-2
])
def test_committed_profiles(run, w_shear):
    """The committed v_theta profiles (shear_rate column, analysed by the drumlmp of the
    campaign): the strict w is 0 on both, w_shear is not, and larger with cohesion. The
    values by hand from the CSV: the first sample below 0.5 max is interpolated linearly."""
    prof, r_f, s = committed_profile(PAPER_RUNS / run)
    w, gmax = flow.plug_thickness(prof, r_f)
    assert w == 0.0 == s["plug_w"]
    assert gmax == pytest.approx(s["max_shear_rate"], rel=1e-5)  # CSV: 6 digits
    assert flow.plug_thickness_shear(prof, r_f) == pytest.approx(w_shear, abs=1e-3)
