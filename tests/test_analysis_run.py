"""Analysis of a real short run (one LAMMPS run shared by the module), the CLI, compare_runs,
and bad inputs (each one DrumlmpError naming the file, nothing half-written)."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest

from drumlmp import rundir
from drumlmp.analysis import analyze_run, compare_runs
from drumlmp.analysis.synthetic import make_run, tilted_surface
from drumlmp.errors import DrumlmpError

FIGURES = ("fig1_snapshot.png", "fig2_surface_profile.png", "fig3_surface_angles.png",
           "fig4_velocity_field.png", "fig5_vortex_depth.png", "fig6_vtheta.png")
TABLES = ("surface_profile.csv", "velocity_field.csv", "vtheta_profile.csv")

# The mini preset shrunk to R = 10 d, W = 3 d and turned at Omega = 0.03/tau (Fr = 9e-3):
# it flows continuously after ~12 tau, so the 10 tau of production after 20 tau of
# equilibration are close to a steady state (the R = 16 d mini drum needs ~50-100 tau).
# About 15 s on one core.
RUN_OVERRIDES = {"drum.radius": 10.0, "drum.width": 3.0, "drum.omega": 0.03,
                 "fill.settle_time": 4.0, "stages.equilibrate": 20.0,
                 "stages.production": 10.0, "output.dump_interval": 0.1,
                 "output.average_interval": 2.5}


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    from drumlmp.runner import run
    from drumlmp.scene import load_scene

    out = tmp_path_factory.mktemp("analysis") / "run"
    run(load_scene("mini", RUN_OVERRIDES), out, progress=False)
    dumps = analyze_run(out)
    averages = analyze_run(out, source="averages", out_dir=out / "analysis-averages")
    return out, dumps, averages


@pytest.mark.lammps
@pytest.mark.slow
def test_real_run_outputs(real_run):
    out, s, _ = real_run
    for name in TABLES + FIGURES + ("summary.json",):
        assert (out / "analysis" / name).stat().st_size > 0, name
    saved = json.loads((out / "analysis" / "summary.json").read_text())
    for key in ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "shape",
                "vortex_x", "vortex_y", "delta", "delta_over_R", "flowing_layer_thickness",
                "plug_w", "plug_w_eq8", "mass_flux_down", "mass_flux_up",
                "mass_flux_imbalance", "frames_used", "time_span", "source",
                "theta_top_err", "delta_over_R_err"):
        assert key in saved, key
    assert saved["source"] == "dumps" and saved["frames_used"] == 101
    assert saved["time_span"] == pytest.approx([20.0, 30.0])  # t = 0 when rotation starts
    # no temp dirs left (the lock file and the ownership record stay)
    assert not [p for p in out.iterdir() if p.name.startswith(".")
                and p.name not in (rundir.LOCK, rundir.OWNED)]


@pytest.mark.lammps
@pytest.mark.validation
@pytest.mark.slow
def test_real_run_physics(real_run):
    """Angles and shape as the drum-size study found them for R = 10 d, core inside the bed
    below the surface, plug absent without cohesion, the mass carried down the slope balancing
    the mass carried up (Eq. 7).

    Reference (runs/results/study_size.json, R = 10 d, W = 5 d, 40 tau of averaging each): the
    overall angle 28.3, 30.2, 32.2 deg at Omega = 0.0126, 0.02, 0.0253, linear in Omega, which
    puts this Omega = 0.03 at 33.7 deg; theta_top 25.4-28.6 deg; every run convex
    (delta_theta -4.0 ... -8.3 deg); delta/R 0.25-0.32. Allowed: 3 jackknife errors of this
    10 tau run plus 2 deg (overall angle) / 3 deg (theta_top) for the narrower W = 3 d and the
    extrapolation in Omega. (This run: 34.1 +- 0.3, 27.1 +- 1.6, -6.9 +- 1.8 deg, 0.306.)"""
    out, s, _ = real_run
    assert abs(s["overall_angle"] - 33.7) < 2.0 + 3 * s["overall_angle_err"]
    assert abs(s["theta_top"] - 27.0) < 3.0 + 3 * s["theta_top_err"]
    assert s["theta_bottom"] > s["theta_top"]  # convex: the lower part steeper
    assert s["delta_theta"] < 0 and s["shape"] != "concave"
    assert 0.25 - 3 * s["delta_over_R_err"] < s["delta_over_R"] < 0.32 + 3 * s["delta_over_R_err"]
    surf = pd.read_csv(out / "analysis" / "surface_profile.csv")
    h_core = np.interp(s["vortex_x"], surf["x"], surf["h"])
    assert s["vortex_y"] < h_core - 1.0  # below the free surface
    assert math.hypot(s["vortex_x"], s["vortex_y"]) < 10.0 - 2.0  # inside the bed
    assert 0.5 < s["delta"] < 6.0 and s["delta_over_R"] == pytest.approx(s["delta"] / 10.0)
    assert s["plug_w_eq8"] == 0.0  # A = 0
    assert s["plug_w"] < 1.5
    # Eq. 7: in a steady flow the fluxes down and up balance: zero within 3 jackknife errors
    # (measured 0.03 +- 0.07 here; the study's steady R = 10 d runs: |imbalance| <= 1.0 error)
    assert s["mass_flux_down"] > 0 > s["mass_flux_up"]
    assert abs(s["mass_flux_imbalance"]) < 3 * s["mass_flux_imbalance_err"]
    # continuity, steady or not: the net flux is the measured rate of change of the mass on
    # the downstream side, within grain-counting statistics
    assert abs(s["mass_continuity_residual"]) < 3 * s["mass_continuity_residual_err"]
    prof = pd.read_csv(out / "analysis" / "vtheta_profile.csv")
    deep = prof[(prof["r"] > 9.0) & (prof["r"] < 9.5)]
    # near the wall the grains turn with the drum: v_theta = -Omega r
    assert np.allclose(deep["v_theta"], -0.03 * deep["r"], atol=0.03)


@pytest.mark.lammps
@pytest.mark.slow
def test_dumps_and_averages_agree(real_run):
    """The two data paths give the same lab-frame field within statistical error."""
    out, s_d, s_a = real_run
    d = pd.read_csv(out / "analysis" / "velocity_field.csv")
    a = pd.read_csv(out / "analysis-averages" / "velocity_field.csv")
    m = d.merge(a, on=["x", "y"], suffixes=("_d", "_a"))
    bed = m[(m["phi_d"] > 0.3) & (m["phi_a"] > 0.3)]
    assert len(bed) > 100
    for q in ("vx", "vy", "phi"):
        err = np.hypot(bed[f"{q}_err_d"], bed[f"{q}_err_a"])
        z = (bed[f"{q}_d"] - bed[f"{q}_a"]) / err
        assert np.mean(np.abs(z) < 3) > 0.97, q
    # the frame transform matters: lab velocities are not the drum-frame ones
    assert np.max(np.abs(bed["vx_d"])) > 0.2
    for key in ("overall_angle", "theta_top", "delta", "mass_flux_down", "mass_flux_up"):
        tol = 3 * math.hypot(s_d[key + "_err"], s_a[key + "_err"]) + 1e-3
        assert s_d[key] == pytest.approx(s_a[key], abs=tol), key


# --------------------------------------------------------------------------- CLI, compare

def synthetic(tmp_path, name="syn", **kw):
    kw.setdefault("velocity_frame", "drum")
    return make_run(tmp_path / name, tilted_surface(25.0), None, n_frames=4,
                    frames_per_block=2, **kw)


def test_cli_analyze_and_errors(tmp_path, capsys):
    from drumlmp.cli import main

    run = synthetic(tmp_path)
    assert main(["analyze", str(run), "--source", "averages", "-o", str(tmp_path / "o")]) == 0
    assert "theta_top" in capsys.readouterr().out
    assert (tmp_path / "o" / "summary.json").exists()
    assert main(["analyze", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("drumlmp: ") and "nowhere" in err and err.count("\n") == 1


def test_compare_runs(tmp_path):
    runs = [synthetic(tmp_path, f"w{k}", omega=om, cohesion_A=A, seed=k)
            for k, (om, A) in enumerate([(0.01, 0.0), (0.02, 0.0), (0.01, 0.02)])]
    table = compare_runs(runs, tmp_path / "cmp")
    assert list(table["omega"]) == [0.01, 0.02, 0.01]
    assert (tmp_path / "cmp" / "compare_summary.csv").exists()
    for name in ("fig2_compare_surface.png", "fig3_compare_angles.png",
                 "fig5_compare_vortex_plug.png", "fig6_compare_vtheta.png"):
        assert (tmp_path / "cmp" / name).stat().st_size > 0
    assert table["overall_angle"].between(24.0, 26.0).all()
    assert all((r / "analysis" / "summary.json").exists() for r in runs)


# --------------------------------------------------------------------------- bad inputs

def _expect_error(run, match, **kw):
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises(DrumlmpError, match=match) as info:
        analyze_run(run, **kw)
    message = str(info.value)
    assert "\n" not in message
    assert sorted(p.name for p in run.iterdir()) == before  # nothing created or left over
    return message


def test_missing_dump(tmp_path):
    run = synthetic(tmp_path)
    (run / "dump.grains.lammpstrj").unlink()
    msg = _expect_error(run, "dump file missing", source="dumps")
    assert "dump.grains.lammpstrj" in msg


def test_truncated_dump(tmp_path):
    run = synthetic(tmp_path)
    path = run / "dump.grains.lammpstrj"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 1000])
    assert "dump.grains.lammpstrj" in _expect_error(run, "truncated")


def test_foreign_and_garbage_dumps(tmp_path):
    run = synthetic(tmp_path)
    other = synthetic(tmp_path, "other", radius=12.0)
    shutil.copy(other / "dump.grains.lammpstrj", run / "dump.grains.lammpstrj")
    assert "dump.grains.lammpstrj" in _expect_error(run, "atoms per frame")
    (run / "dump.grains.lammpstrj").write_text("hello\nworld\n")
    _expect_error(run, "not a LAMMPS text dump")
    (run / "dump.grains.lammpstrj").write_bytes(bytes(range(256)) * 10)
    _expect_error(run, "not a LAMMPS text dump")


def test_no_production_frames(tmp_path):
    run = synthetic(tmp_path)
    info = json.loads((run / "drum.json").read_text())
    info["production_start_step"] = info["production_end_step"] + 1000
    info["production_end_step"] += 100000
    (run / "drum.json").write_text(json.dumps(info))
    assert "dump.grains.lammpstrj" in _expect_error(run, "no production frames")
    assert "averages.chunks.txt" in _expect_error(run, "no blocks", source="averages")
    (run / "dump.grains.lammpstrj").write_text("")
    _expect_error(run, "empty")


def test_chunk_file_from_another_grid(tmp_path):
    run = synthetic(tmp_path)
    other = synthetic(tmp_path, "fine", bin=0.5)
    shutil.copy(other / "averages.chunks.txt", run / "averages.chunks.txt")
    msg = _expect_error(run, "another grid", source="averages")
    assert "averages.chunks.txt" in msg


def test_truncated_chunk_file(tmp_path):
    run = synthetic(tmp_path)
    path = run / "averages.chunks.txt"
    path.write_text(path.read_text()[:-300])
    assert "averages.chunks.txt" in _expect_error(run, "truncated", source="averages")


def test_no_data_and_no_run(tmp_path):
    run = synthetic(tmp_path)
    (run / "dump.grains.lammpstrj").unlink()
    (run / "averages.chunks.txt").unlink()
    _expect_error(run, "no production data")
    (run / "drum.json").unlink()
    assert "drum.json" in _expect_error(run, "missing")


def test_failed_analysis_keeps_the_previous_one(tmp_path):
    run = synthetic(tmp_path)
    analyze_run(run, source="averages")
    old = (run / "analysis" / "summary.json").read_text()
    (run / "averages.chunks.txt").write_text("# garbage\n")
    with pytest.raises(DrumlmpError):
        analyze_run(run, source="averages")
    assert (run / "analysis" / "summary.json").read_text() == old
    assert sorted(p.name for p in run.iterdir() if p.name.startswith(".")) == []


def test_refuses_to_replace_an_unrelated_directory(tmp_path):
    run = synthetic(tmp_path)
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("keep me")
    with pytest.raises(DrumlmpError, match="not an analysis directory"):
        analyze_run(run, out_dir=precious)
    assert (precious / "thesis.tex").read_text() == "keep me"


def lab_velocity_exact(x, y, vx, vy, t, omega):
    """Lab velocity of a grain at drum-frame (x, y) moving at (vx, vy) in the drum frame, from
    z_lab(t) = z_drum(t) exp(-i Omega t) (the drum turns clockwise): differentiating,
    v_lab = (v_drum - i Omega z_drum) exp(-i Omega t)."""
    v = (np.asarray(vx) + 1j * np.asarray(vy) - 1j * omega * (np.asarray(x) + 1j * np.asarray(y))
         ) * np.exp(-1j * omega * t)
    return v.real, v.imag


def drum_frame_field(omega):
    """Grains spread over the drum, moving in the drum frame at the counter-rotation
    Omega (-y, x), which leaves them at rest in the lab, plus a shear flow (0.3 y, 0) and a
    uniform (-0.2, 0.1)."""
    rng = np.random.default_rng(4)
    x, y = rng.uniform(-9, 9, 40), rng.uniform(-9, 9, 40)
    return x, y, -omega * y + 0.3 * y - 0.2, omega * x + 0.1


def test_drum_frame_velocity_field_has_its_analytic_lab_answer():
    """drumlmp.analysis.geometry.drum_to_lab (dumps) on a known non-zero drum-frame field."""
    from drumlmp.analysis.geometry import drum_to_lab

    omega, t = 0.02, 7.3
    x, y, vx, vy = drum_frame_field(omega)
    _, _, vxl, vyl = drum_to_lab(x, y, vx, vy, t, omega)
    ex, ey = lab_velocity_exact(x, y, vx, vy, t, omega)
    assert np.abs(vxl - ex).max() < 1e-14 and np.abs(vyl - ey).max() < 1e-14
    # the counter-rotating part alone is at rest in the lab
    _, _, vxl, vyl = drum_to_lab(x, y, -omega * y, omega * x, t, omega)
    assert np.abs(vxl).max() < 1e-15 and np.abs(vyl).max() < 1e-15


@pytest.mark.lammps
def test_deck_lab_velocities_of_the_in_situ_averages(tmp_path):
    """The deck's own lab-frame atom variables (templates/fragments/averages.j2, evaluated by
    LAMMPS at time t) on the same known field: the in-situ averages bin these values."""
    from drumlmp.lammps_env import open_lammps
    from drumlmp.render import render_fragment
    from drumlmp.scene import load_scene

    omega, t = 0.02, 7.3
    scene = load_scene("mini", {"drum.omega": omega, "output.average_interval": 5.0})
    formulas = [ln for ln in render_fragment("averages", scene).splitlines()
                if ln.split()[:2] in (["variable", k] for k in
                                      ("beta", "cb", "sb", "xlab", "ylab", "vxlab", "vylab"))]
    assert len(formulas) == 7
    x, y, vx, vy = drum_frame_field(omega)
    lmp = open_lammps()
    try:
        lmp.commands_string("units lj\natom_style sphere\nregion box block -10 10 -10 10 -1 1\n"
                            "create_box 1 box\natom_modify sort 0 0.0\n")
        for k in range(len(x)):
            lmp.command(f"create_atoms 1 single {float(x[k])!r} {float(y[k])!r} 0.0 units box")
            lmp.command(f"set atom {k + 1} vx {float(vx[k])!r} vy {float(vy[k])!r}")
        lmp.commands_string(f"reset_timestep 0 time {t!r}\nvariable omega equal {omega!r}\n"
                            + "\n".join(formulas) + "\nrun 0 post no\n")
        got = {k: np.array(lmp.numpy.extract_variable(k, "all", 1), copy=True)
               for k in ("xlab", "ylab", "vxlab", "vylab")}
    finally:
        lmp.close()
    ex, ey = lab_velocity_exact(x, y, vx, vy, t, omega)
    assert np.abs(got["vxlab"] - ex).max() < 1e-12 and np.abs(got["vylab"] - ey).max() < 1e-12
    zl = (x + 1j * y) * np.exp(-1j * omega * t)
    assert np.abs(got["xlab"] - zl.real).max() < 1e-12
    assert np.abs(got["ylab"] - zl.imag).max() < 1e-12


# ------------------------------------------------ drum.json, not the other files of the run

def test_a_rendered_run_is_read_from_drum_json_and_an_old_one_the_old_way(tmp_path):
    """<d^3> and the samples per averaging interval come from drum.json; a drum.json written
    before it had them gives the same answers from data.drum and in.drum (the fallback)."""
    from drumlmp.analysis.averages import _samples_per_block
    from drumlmp.analysis.runinfo import load_run_info
    from drumlmp.render import render
    from drumlmp.scene import load_scene

    run = render(load_scene("mini", {"grains.polydispersity": 0.1}), tmp_path / "run")
    info = load_run_info(run)
    new = (info.d3_mean, _samples_per_block(info))
    assert new[1] == info.average_samples == 100
    assert new[0] == pytest.approx(1.0 + 0.1**2, rel=0.02) and new[0] != 1.0 + 0.1**2
    raw = json.loads((run / rundir.INFO).read_text())
    old = {k: v for k, v in raw.items() if k not in ("grain_d3_mean", "average_samples")}
    (run / rundir.INFO).write_text(json.dumps(old))
    info = load_run_info(run)
    assert info.average_samples is None
    assert (info.d3_mean, _samples_per_block(info)) == new
    (run / rundir.DATA).rename(run / "data.aside")  # old and without data.drum: scene.toml
    assert load_run_info(run).d3_mean == 1.0 + 0.1**2
    # a new drum.json needs none of data.drum, in.drum and scene.toml
    (run / rundir.INFO).write_text(json.dumps(raw))
    (run / rundir.DECK).unlink()
    (run / rundir.SCENE).unlink()
    info = load_run_info(run)
    assert (info.d3_mean, _samples_per_block(info)) == new


@pytest.mark.parametrize("change, words", [
    ({"grain_d3_mean": "big"}, "grain_d3_mean = 'big' is not float | None"),
    ({"grain_d3_mean": 0}, "grain_d3_mean = 0 must be > 0"),
    ({"grain_d3_mean": float("nan")}, "grain_d3_mean = nan is not a finite number"),
    ({"average_samples": "many"}, "average_samples = 'many' is not int | None"),
    ({"average_samples": -2}, "average_samples = -2 is negative"),
])
def test_new_drum_json_fields_of_the_wrong_kind_are_named(tmp_path, change, words):
    from drumlmp.analysis.runinfo import load_run_info

    run = synthetic(tmp_path)
    path = run / rundir.INFO
    path.write_text(json.dumps({**json.loads(path.read_text()), **change}))
    with pytest.raises(DrumlmpError) as info:
        load_run_info(run)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and words in message and "\n" not in message
