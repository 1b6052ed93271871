"""Analysis against known answers: synthetic beds written as real LAMMPS dumps (in the drum
frame, so the frame transform is exercised) and real fix ave/chunk files."""

from __future__ import annotations

import json
import math
import re
import shutil

import numpy as np
import pandas as pd
import pytest

from drumlmp import rundir
from drumlmp.analysis import flow, surface
from drumlmp.analysis.geometry import Grid, drum_to_lab, lab_to_drum
from drumlmp.analysis.pipeline import analyze_dataset, load_dataset
from drumlmp.analysis.readers import load_run_info
from drumlmp.analysis.surface import classify_shape, surface_angles
from drumlmp.analysis.synthetic import kinked_surface, make_run, tilted_surface
from drumlmp.errors import DrumlmpError
from drumlmp.jsonfiles import json_safe
from tests.conftest import read_dump

pytestmark = pytest.mark.unit

OMEGA = 0.01
R = 16.0


def analyse(run_dir, source="dumps"):
    return analyze_dataset(load_dataset(load_run_info(run_dir), source))


# --------------------------------------------------------------------------- frames

def test_drum_to_lab_is_the_drum_rotation():
    """Zero drum-frame velocity is solid-body rotation: v_lab = Omega x r = (Omega y, -Omega x)
    for a clockwise drum, and the position turns by beta = -Omega t (clockwise)."""
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-10, 10, 50), rng.uniform(-10, 10, 50)
    t = 37.0
    xl, yl, vxl, vyl = drum_to_lab(x, y, np.zeros(50), np.zeros(50), t, OMEGA)
    np.testing.assert_allclose(vxl, OMEGA * yl, atol=1e-15)
    np.testing.assert_allclose(vyl, -OMEGA * xl, atol=1e-15)
    # the lab angle is the drum angle minus Omega t (clockwise), radius unchanged
    dang = np.angle(np.exp(1j * (np.arctan2(yl, xl) - np.arctan2(y, x))))
    np.testing.assert_allclose(dang, -OMEGA * t, atol=1e-12)
    np.testing.assert_allclose(np.hypot(xl, yl), np.hypot(x, y), rtol=1e-14)
    # lab gravity (0, -1) is the drum-frame gravity of the deck, (sin Omega t, -cos Omega t)
    gx, gy, _, _ = drum_to_lab(np.sin(OMEGA * t), -np.cos(OMEGA * t), 0.0, 0.0, t, OMEGA)
    assert abs(gx) < 1e-15 and abs(gy + 1) < 1e-15
    back = lab_to_drum(xl, yl, vxl, vyl, t, OMEGA)
    for a, b in zip(back, (x, y, np.zeros(50), np.zeros(50)), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_solid_body_rotation_through_the_dump_reader(tmp_path):
    """A bed at rest in the drum frame (dump velocities exactly 0): the lab field from
    MDAnalysis must be Omega x r, cell by cell (checked against an independent transform of
    the dump text), and v_theta = -Omega r along the radial line."""
    run = make_run(tmp_path / "solid", tilted_surface(25.0), None, velocity_frame="drum",
                   omega=OMEGA, n_frames=6, frames_per_block=3)
    frames = read_dump(run / "dump.grains.lammpstrj")
    assert max(np.abs(f[:, 5:7]).max() for _, f in frames) < 1e-12  # at rest in the drum
    result = analyse(run)
    field = result.blocks.full.field
    grid = field.grid
    sums = np.zeros((3, grid.ncells))
    for step, f in frames:
        beta = -OMEGA * step * 1e-4
        xl = math.cos(beta) * f[:, 2] - math.sin(beta) * f[:, 3]
        yl = math.sin(beta) * f[:, 2] + math.cos(beta) * f[:, 3]
        idx = grid.cell_index(xl, yl)
        np.add.at(sums, (slice(None), idx), np.vstack([np.ones_like(xl), xl, yl]))
    occupied = sums[0] > 0
    mean_x = sums[1][occupied] / sums[0][occupied]
    mean_y = sums[2][occupied] / sums[0][occupied]
    np.testing.assert_allclose(field.vx.ravel()[occupied], OMEGA * mean_y, atol=2e-7)
    np.testing.assert_allclose(field.vy.ravel()[occupied], -OMEGA * mean_x, atol=2e-7)
    # the line from the axis: in the bed, v_theta is the solid body's -Omega r
    core = flow.Core(0.0, -8.0)
    m = result.blocks.full
    prof = flow.radial_profile(field, core, R, OMEGA, m.x, m.h)
    inside = (prof.r > prof.r_s + 1.5) & (prof.r < R - 1.5)
    assert np.nanmax(np.abs(prof.dv[inside])) < 0.02 * OMEGA * R


# --------------------------------------------------------------------------- surface

@pytest.mark.parametrize("theta", [20.0, 32.0])
def test_flat_tilted_bed_angles(tmp_path, theta):
    """A flat bed tilted at theta: theta_top, theta_bottom and the overall angle within 0.5
    deg (dumps) and 1 deg (1 d chunk averages); flat shape; h(x) on the plane."""
    surf = tilted_surface(theta, offset=-2.5)
    run = make_run(tmp_path / "flat", surf, None, velocity_frame="drum", omega=OMEGA,
                   n_frames=30, frames_per_block=6, seed=int(theta))
    s = analyse(run).summary
    for key in ("theta_top", "theta_bottom", "overall_angle"):
        assert s[key] == pytest.approx(theta, abs=0.5), key
    assert s["shape"] == "flat"
    # the same bed in every frame: the production window does not trend
    assert set(s["production_trend_z"]) >= {"overall_angle", "theta_top", "kinetic_energy"}
    assert not any("trends" in w for w in s.get("warnings", []))
    tab = analyse(run).tables["surface_profile.csv"]
    assert len(tab) > 20
    # a plane cut through a lattice-like bed: the half-packing level is the plane itself
    assert np.max(np.abs(tab["h"] - surf(tab["x"].to_numpy()))) < 0.35
    avg = analyse(run, "averages").summary
    for key in ("theta_top", "theta_bottom", "overall_angle"):
        assert avg[key] == pytest.approx(theta, abs=1.0), key


@pytest.mark.parametrize("top, bottom, shape", [(32.0, 18.0, "concave"),
                                                (18.0, 32.0, "convex")])
def test_curved_surfaces_shape(tmp_path, top, bottom, shape):
    """Upper part steeper (inverted S, the paper's concave): delta_theta > 0; upper part
    flatter (convex): delta_theta < 0. Angles of the two straight parts recovered."""
    run = make_run(tmp_path / shape, kinked_surface(top, bottom, offset=-3.0), None,
                   velocity_frame="drum", omega=OMEGA, n_frames=6, frames_per_block=2)
    s = analyse(run).summary
    assert s["shape"] == shape
    assert s["delta_theta"] == pytest.approx(top - bottom, abs=1.5)
    assert s["theta_top"] == pytest.approx(top, abs=1.0)
    assert s["theta_bottom"] == pytest.approx(bottom, abs=1.0)


def test_shape_classification_threshold():
    assert classify_shape(5.0) == "concave"
    assert classify_shape(-5.0) == "convex"
    assert classify_shape(1.0) == "flat"
    assert classify_shape(float("nan")) == "unknown"
    x = np.linspace(-10, 10, 21)
    a = surface_angles(x, -0.5 * x)  # a plane at atan(0.5)
    assert a.theta_top == pytest.approx(math.degrees(math.atan(0.5)))
    assert a.shape == "flat"


def test_angle_fit_ranges_on_a_cubic_surface():
    """theta_top and theta_bottom are fits over the upper and lower third, the overall angle
    over the middle 80 % (docs/analysis.md). On h = b x + q x^2 + d x^3 over [-L/2, L/2] a
    least-squares line over the third centred at c, half-width w, has the slope
    b + 2 q c + d (3 w^2 / 5 + 3 c^2) (continuum moments of a uniform grid: <u^4>/<u^2> =
    3 w^2 / 5), so each angle is known in closed form and depends on its range: a top fit
    over the upper half instead would be 0.36 deg off, an overall fit over the middle 70 %
    0.21 deg. 20 001 points put the grid's own error below 1e-3 deg."""
    length, b, q, d = 20.0, -0.5, 0.01, 0.0005
    x = np.linspace(-length / 2, length / 2, 20001)
    a = surface_angles(x, b * x + q * x**2 + d * x**3)

    def angle(slope: float) -> float:
        return math.degrees(math.atan(-slope))

    w, c = length / 6, length / 3
    top = angle(b - 2 * q * c + d * (3 * w * w / 5 + 3 * c * c))  # the upper (left) third
    bottom = angle(b + 2 * q * c + d * (3 * w * w / 5 + 3 * c * c))
    overall = angle(b + d * 3 * (0.4 * length) ** 2 / 5)
    assert a.theta_top == pytest.approx(top, abs=5e-3)
    assert a.theta_bottom == pytest.approx(bottom, abs=5e-3)
    assert a.overall_angle == pytest.approx(overall, abs=5e-3)
    assert a.delta_theta == pytest.approx(top - bottom, abs=1e-2)


# --------------------------------------------------------------------------- velocity field

def stream_flow(theta=25.0, offset=-2.5, c=1e-3, rb=R - 0.5):
    """A steady, divergence-free circulation inside the bed: stream function
    psi = c (rb^2 - r^2)(y - h(x)), zero on the wall and on the surface, v = (dpsi/dy,
    -dpsi/dx). The surface flows downhill (+x), the wall side moves up on the left."""
    b = -math.tan(math.radians(theta))

    def psi(x, y):
        return c * (rb**2 - x * x - y * y) * (y - offset - b * x)

    def velocity(x, y):
        h = offset + b * x
        vx = c * (-2 * y * (y - h) + (rb**2 - x * x - y * y))
        vy = -c * (-2 * x * (y - h) - b * (rb**2 - x * x - y * y))
        return vx, vy

    return psi, velocity


def test_stagnation_point_and_steady_mass_balance(tmp_path):
    """Known stagnation point (the extremum of psi) recovered within 0.3 d; in this steady
    divergence-free flow the fluxes down and up the line balance (Eq. 7) within 5 %; the
    surface flow is positive (down), the return flow negative."""
    psi, velocity = stream_flow()
    run = make_run(tmp_path / "vortex", tilted_surface(25.0, -2.5), velocity, omega=OMEGA,
                   n_frames=6, frames_per_block=2, velocity_noise=0.005)
    X, Y = np.meshgrid(np.linspace(-15, 15, 1201), np.linspace(-15, 5, 801))
    inside = (np.hypot(X, Y) < R - 0.5) & (Y < -2.5 - math.tan(math.radians(25)) * X)
    k = np.argmin(np.where(inside, psi(X, Y), np.inf))
    x0, y0 = X.ravel()[k], Y.ravel()[k]
    for source in ("dumps", "averages"):
        s = analyse(run, source).summary
        assert math.hypot(s["vortex_x"] - x0, s["vortex_y"] - y0) < 0.3, source
        assert s["mass_flux_down"] > 0 > s["mass_flux_up"]
        assert abs(s["mass_flux_imbalance"]) < 0.05, source
        # the core's depth below the plane surface
        depth = (-2.5 - math.tan(math.radians(25)) * x0 - y0) * math.cos(math.radians(25))
        assert s["delta"] == pytest.approx(depth, abs=0.35)


def plug_flow(theta=25.0, offset=-2.5, w=3.0, u0=0.4, shear=0.1, eps=0.02):
    """Flow parallel to a plane surface: a plug of thickness w moving at u0 down the slope,
    then a linear shear (rate ``shear``) below it; a weak term eps*xi along the normal makes
    the stagnation point unique (on the normal through the axis, at depth w + u0/shear)."""
    th = math.radians(theta)
    t = (math.cos(th), -math.sin(th))  # down the slope
    n = (math.sin(th), math.cos(th))  # out of the bed

    def velocity(x, y):
        h = offset - math.tan(th) * x
        s = (h - y) * math.cos(th)  # depth below the surface
        u = np.where(s < w, u0, u0 - shear * (s - w))
        xi = x * t[0] + y * t[1]
        return u * t[0] + eps * xi * n[0], u * t[1] + eps * xi * n[1]

    return velocity


@pytest.mark.parametrize("w", [0.0, 3.0])
def test_plug_thickness(tmp_path, w):
    """The plug thickness from the shear-rate profile along the line axis-core: 3 d (a plug)
    and 0 (shear up to the surface), within 0.6 d on 1 d cells; Eq. 8 by hand."""
    run = make_run(tmp_path / f"plug{w:g}", tilted_surface(25.0, -2.5), plug_flow(w=w),
                   omega=OMEGA, n_frames=6, frames_per_block=2, bin=0.5)
    s = analyse(run).summary
    assert s["plug_w"] == pytest.approx(w, abs=0.6)
    th = math.radians(25.0)
    assert s["vortex_r"] == pytest.approx(2.5 * math.cos(th) + w + 0.4 / 0.1, abs=0.4)
    assert flow.plug_eq8(0.02, 0.01, 25.0) == pytest.approx(
        0.02 * (math.e - 1) / (math.e * 0.01 * math.sin(th)))


def test_grid_matches_lammps_chunk_ids():
    """Cell (ix, iy) is chunk 1 + ix + nx*iy with origin (xlo, ylo), as in averages.j2."""
    g = Grid.for_drum(16.0, 5.0, 1.0)
    assert (g.nx, g.xlo) == (34, -17.0)
    x, y = np.array([-16.9, 0.2, 16.9]), np.array([-16.9, -0.2, 16.9])
    lammps = 1 + np.floor((x + 17) / 1) + 34 * np.floor((y + 17) / 1)
    np.testing.assert_array_equal(g.cell_index(x, y) + 1, lammps)


def test_lab_frame_dumps_need_no_transform(tmp_path):
    """frame = "lab" (the wall turns): positions are used as they are."""
    run = make_run(tmp_path / "lab", tilted_surface(28.0), None, frame="lab", omega=OMEGA,
                   n_frames=12, frames_per_block=3)
    s = analyse(run).summary
    assert s["overall_angle"] == pytest.approx(28.0, abs=0.4)
    assert s["frame"] == "lab"


# --------------------------------------------------------------------------- slope regions

RP = 24.0  # the reduced drum's radius: the paper's measure is defined by distances to its wall


def piecewise_profile(theta_top: float, theta_bottom: float, x_kink: float,
                      shoulders: bool, offset: float = -3.5) -> tuple[np.ndarray, np.ndarray]:
    """A surface h(x) on the analysis's 1 d columns: two straight pieces at theta_top (left,
    upper) and theta_bottom meeting at x_kink, cut 1.5 d from the wall as the surface search
    cuts it; with ``shoulders`` the last 5 d at each wall bend away (the top flattens to 12
    deg, the bottom steepens to 45 deg, as the committed profiles' shoulders do)."""
    x = np.arange(-RP + 0.5, RP, 1.0)
    tt, tb = math.tan(math.radians(theta_top)), math.tan(math.radians(theta_bottom))
    h = offset - np.where(x < x_kink, tt * (x - x_kink), tb * (x - x_kink))
    h[RP - np.hypot(x, h) < 1.5] = np.nan
    if shoulders:
        ok = np.flatnonzero(np.isfinite(h))
        near = RP - np.hypot(x, h) < 5.0
        top = [i for i in ok if near[i] and x[i] < 0]
        bottom = [i for i in ok if near[i] and x[i] > 0]
        i0, i1 = max(top) + 1, min(bottom) - 1  # the first and last columns kept
        for i in reversed(top):  # walk out to the wall at 12 deg
            h[i] = h[i + 1] + math.tan(math.radians(12.0)) * (x[i + 1] - x[i])
        for i in bottom:
            h[i] = h[i - 1] - math.tan(math.radians(45.0)) * (x[i] - x[i - 1])
        assert i0 < i1
    return x, h


@pytest.mark.parametrize("shoulders", [False, True])
@pytest.mark.parametrize("top, bottom, kink, shape", [
    (30.0, 30.0, 0.0, "flat"),
    (25.0, 35.0, -2.0, "convex"),  # about half the surface each (low Omega, cohesion)
    (35.0, 25.0, 1.0, "concave"),  # inverted S
    (30.0, 40.0, 7.0, "convex"),  # an upper region over most of the surface and a lower foot
])
def test_slope_regions_on_known_surfaces(top, bottom, kink, shape, shoulders):
    """The paper's measure (two regions of constant slope, the wall shoulders cut) recovers
    the angles and the kink of a two-piece surface exactly, with or without shoulders: the
    hinge is the model, and the shoulders lie inside the 5 d cut. The thirds take the
    shoulders in and miss by degrees, which is why the paper's measure exists."""
    x, h = piecewise_profile(top, bottom, kink, shoulders)
    r = surface.slope_regions(x, h, RP)
    assert r.theta_top == pytest.approx(top, abs=1e-6)
    assert r.theta_bottom == pytest.approx(bottom, abs=1e-6)
    assert r.shape == shape
    if top != bottom:  # a straight line has no kink to find
        assert r.x_break == pytest.approx(kink, abs=1e-9)
    assert RP - math.hypot(r.x_lo, r.line(np.array([r.x_lo]))[0]) >= 5.0
    thirds = surface_angles(x, h)
    if shoulders:
        assert abs(thirds.delta_theta - (top - bottom)) > 2.0
    else:
        assert np.isfinite(thirds.delta_theta)


def test_slope_regions_no_bias_on_a_noisy_straight_surface():
    """On a straight 30 deg surface with 0.05 d of noise per column (the committed profiles'
    h_err) the free break must not manufacture a shape: over 200 noise draws the mean
    delta_theta_paper is 0 within 3 standard errors, and its spread stays below 1 deg."""
    rng = np.random.default_rng(7)
    x, h = piecewise_profile(30.0, 30.0, 0.0, False)
    deltas = []
    for _ in range(200):
        noisy = h + rng.normal(0.0, 0.05, h.size)
        deltas.append(surface.slope_regions(x, noisy, RP).delta_theta)
    deltas = np.array(deltas)
    assert abs(deltas.mean()) < 3 * deltas.std(ddof=1) / math.sqrt(deltas.size)
    assert deltas.std(ddof=1) < 1.0


def test_slope_regions_in_the_summary(tmp_path):
    """Through the whole analysis: a synthetic bed below a kinked surface gets both angle
    definitions, with errors, and shape_paper."""
    run = make_run(tmp_path / "kinked", kinked_surface(35.0, 25.0, offset=-3.0), None,
                   radius=RP, velocity_frame="drum", omega=OMEGA, n_frames=6,
                   frames_per_block=2)
    s = analyse(run).summary
    assert s["theta_top_paper"] == pytest.approx(35.0, abs=1.0)
    assert s["theta_bottom_paper"] == pytest.approx(25.0, abs=1.0)
    assert s["shape_paper"] == "concave"
    assert np.isfinite(s["delta_theta_paper_err"])
    assert s["frame_forces"]["rotation"] == "gravity"
    assert s["frame_forces"]["centrifugal_at_wall_over_g"] == pytest.approx(RP * OMEGA**2)


# --------------------------------------------------------------------------- time window

def _keep_dump_frames(src, dst, first):
    """A copy of run directory ``src`` whose dump holds only frames ``first``, ... and whose
    production stage starts at the first of them: the run a window on ``src`` stands for."""
    shutil.copytree(src, dst)
    info = json.loads((src / rundir.INFO).read_text())
    lines = (src / rundir.DUMP).read_text().splitlines(keepends=True)
    per_frame = info["n_grains"] + 9
    (dst / rundir.DUMP).write_text("".join(lines[first * per_frame:]))
    info["production_start_step"] += first * info["dump_interval_steps"]
    (dst / rundir.INFO).write_text(json.dumps(info, indent=2) + "\n")
    return dst


def _same_analysis(a, b):
    assert json_safe(a.summary) == json_safe(b.summary)
    assert set(a.tables) == set(b.tables)
    for name in a.tables:
        pd.testing.assert_frame_equal(a.tables[name], b.tables[name], check_exact=True)
    assert (a.snapshot is None) == (b.snapshot is None)
    for key in ("x", "y", "z", "d") if a.snapshot is not None else ():
        np.testing.assert_array_equal(a.snapshot[key], b.snapshot[key])


def test_a_window_on_the_dumps_is_the_run_of_those_frames_alone(tmp_path):
    """A window over the second half of a run's frames gives, to the last bit, the analysis of
    a run whose dump holds only those frames: fields, jackknife blocks, per-frame series (the
    regime, the error inflation), time span, mass rate and the last frame."""
    run = make_run(tmp_path / "full", tilted_surface(25.0), stream_flow()[1], omega=OMEGA,
                   n_frames=12, frames_per_block=4, averages=False, velocity_noise=0.05)
    half = _keep_dump_frames(run, tmp_path / "half", 6)
    info = load_run_info(run)
    t_mid = (info.production_start_step + 6 * 5000) * info.dt
    t_end = info.production_end_step * info.dt
    windowed = analyze_dataset(load_dataset(info, "dumps", window=(t_mid, t_end)))
    alone = analyse(half)
    _same_analysis(windowed, alone)
    s = windowed.summary
    assert s["frames_used"] == 6 and s["blocks_used"] == 6
    assert s["time_span"] == pytest.approx([t_mid, t_end], abs=1e-12)
    assert len(windowed.data.series["time"]) == 6
    # a window reaching half a frame past the frames it holds keeps the same frames
    loose = load_dataset(info, "dumps", window=(t_mid - 0.2, t_end))
    assert loose.t_span == windowed.data.t_span and loose.frames_used == 6
    # the whole production stage is the run without a window
    whole = analyze_dataset(load_dataset(info, "dumps", window=(
        info.production_start_step * info.dt, t_end)))
    _same_analysis(whole, analyse(run))
    # blocks: nblocks of consecutive frames within the window
    assert load_dataset(info, "dumps", window=(t_mid, t_end), nblocks=3).blocks_used == 3


def test_a_window_on_the_averages_keeps_the_intervals_inside_it(tmp_path):
    """The in-situ averages: a window keeps the averaging intervals lying wholly within it;
    the result is that of a chunk file holding only those."""
    run = make_run(tmp_path / "full", tilted_surface(25.0), stream_flow()[1], omega=OMEGA,
                   n_frames=15, frames_per_block=5, dump=False)
    info = load_run_info(run)
    interval = info.averages_grid["interval_steps"]
    t1 = info.production_end_step * info.dt
    t0 = t1 - 2 * interval * info.dt  # the last two of the three intervals
    windowed = load_dataset(info, "averages", window=(t0, t1))
    assert windowed.blocks_used == 2 and windowed.t_span == pytest.approx((t0, t1))
    # the same chunk file without its first interval
    short = shutil.copytree(run, tmp_path / "short")
    lines = (run / rundir.AVERAGES).read_text().splitlines(keepends=True)
    per_block = 1 + info.averages_grid["nx"] * info.averages_grid["ny"]
    (short / rundir.AVERAGES).write_text("".join(lines[:3] + lines[3 + per_block:]))
    _same_analysis(analyze_dataset(windowed), analyse(short, "averages"))
    # an interval cut by the window's start is left out
    assert load_dataset(info, "averages", window=(t0 - 0.1, t1)).blocks_used == 2
    assert load_dataset(info, "averages", window=(t0 + 0.1, t1)).blocks_used == 1


@pytest.mark.parametrize("window, words", [
    ((104.0, 103.0), "start must come before its end"),
    ((103.0, 103.0), "start must come before its end"),
    ((90.0, 103.0), "not within the production stage 100..104.5 tau"),
    ((101.0, 1e9), "not within the production stage"),
    ((math.nan, 103.0), "nan is not a finite time"),
    ((101.0, math.inf), "inf is not a finite time"),
    (("101", 103.0), "is not a finite time"),
    ((101.0,), "give two times"),
    (None, None),
])
def test_a_window_outside_production_or_out_of_order_is_refused(tmp_path, window, words):
    run = make_run(tmp_path / "r", tilted_surface(25.0), None, velocity_frame="drum",
                   omega=OMEGA, n_frames=10, frames_per_block=5, averages=False)
    info = load_run_info(run)
    if window is None:  # the window must hold a frame
        window, words = (101.1, 101.3), "no frame within steps 1011000..1013000"
    with pytest.raises(DrumlmpError, match=re.escape(words)) as err:
        load_dataset(info, "dumps", window=window)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("nblocks", [0, -2, 2.5, True])
def test_nblocks_must_be_a_whole_number(tmp_path, nblocks):
    run = make_run(tmp_path / "r", tilted_surface(25.0), None, velocity_frame="drum",
                   omega=OMEGA, n_frames=4, frames_per_block=2)
    with pytest.raises(DrumlmpError, match="nblocks"):
        load_dataset(load_run_info(run), "dumps", nblocks=nblocks)
    with pytest.raises(DrumlmpError, match="one jackknife block per averaging interval"):
        load_dataset(load_run_info(run), "averages", nblocks=3)
