"""Running decks: a small drum end to end, errors with LAMMPS's message, plain lmp -in."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from drumlmp.errors import DrumlmpError, LammpsRunError
from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.render import render
from drumlmp.runner import parse_deck, run
from drumlmp.scene import load_scene
from tests.conftest import read_dump, small_drum

pytestmark = pytest.mark.lammps


def lab_frame(frame, step, omega, dt):
    """Drum-frame positions and velocities to the lab frame (clockwise drum, see drum.json)."""
    beta = -omega * step * dt
    c, s = np.cos(beta), np.sin(beta)
    x, y, vx, vy = frame[:, 2], frame[:, 3], frame[:, 5], frame[:, 6]
    xl, yl = c * x - s * y, s * x + c * y
    return xl, yl, c * vx - s * vy + omega * yl, s * vx + c * vy - omega * xl


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """The mini drum, shortened: settled, 2 tau of rotation to start the flow, 2 tau measured."""
    out = tmp_path_factory.mktemp("mini") / "run"
    scene = load_scene("mini", {"fill.settle_time": 5.0, "stages.equilibrate": 2.0,
                                "stages.production": 2.0, "output.dump_interval": 0.25})
    return scene, run(scene, out, progress=False)


def test_mini_drum_keeps_every_grain_inside_and_flows(small_run):
    scene, result = small_run
    info = json.loads((result.run_dir / "drum.json").read_text())
    frames = read_dump(result.run_dir / "dump.grains.lammpstrj")
    assert len(frames) == 9  # production 2 tau every 0.25 tau, both ends included
    omega, radius = scene.drum.omega, scene.drum.radius
    surface_speed, wall_speed = [], omega * radius
    for step, frame in frames:
        assert len(frame) == info["n_grains"]  # no grain lost
        assert np.array_equal(frame[:, 0], np.arange(1, info["n_grains"] + 1))
        r = np.hypot(frame[:, 2], frame[:, 3])
        # inside the rough wall: the deepest pocket between wall grains (spacing 1 d, centres
        # on r = R + 0.5) holds a grain centre at r = R + 0.5 - sqrt(1/2) = R - 0.21
        assert r.max() < radius - 0.15
        xl, yl, vxl, vyl = lab_frame(frame, step, omega, scene.numerics.dt)
        top = yl > np.percentile(yl, 90)  # the uppermost grains
        surface_speed.append(np.mean(np.hypot(vxl[top], vyl[top])))
    # the bed flows: its surface moves faster than the wall turns (a bed turning as a solid
    # would give about 0.6 of the wall speed here, the surface being near the axis)
    assert np.mean(surface_speed) > 1.0 * wall_speed
    assert np.isfinite(surface_speed).all()


def test_run_metadata_and_log(small_run):
    scene, result = small_run
    meta = json.loads((result.run_dir / "run.json").read_text())
    assert meta["status"] == "done" and meta["lammps_version"] == 20250722
    assert meta["wall_time"] > 0 and meta["mpi_ranks"] == 1
    assert meta["plugin_version"] is None  # no cohesion, no plugin
    for key in ("drumlmp_version", "lammps_wheel", "command_line", "start_time", "end_time"):
        assert key in meta
    log = (result.run_dir / "log.lammps").read_text()
    assert "ERROR" not in log and "Lost atoms" not in log
    assert result.steps == sum(c.run_steps for c in parse_deck(
        (result.run_dir / "in.drum").read_text()))


def test_settled_bed_is_at_rest_before_rotation(tmp_path):
    """After the mini preset's settle stage the kinetic energy is below 1e-3 mgd per grain."""
    scene = load_scene("mini", {"fill.tilt": 0.0, "stages.equilibrate": 0.0,
                                "stages.production": 0.01, "output.dump_interval": 0.01,
                                "drum.omega": 0.0, "output.average_interval": 0.0})
    result = run(scene, tmp_path / "run", progress=False)
    frames = read_dump(result.run_dir / "dump.grains.lammpstrj")
    v = np.linalg.norm(frames[0][1][:, 5:8], axis=1)
    assert 0.5 * np.mean(v**2) < 1e-3  # mgd per grain (unit mass)
    y = frames[0][1][:, 3]
    assert y.min() < -scene.drum.radius + 1.0  # it rests on the bottom of the drum
    # the surface is flat: the top grains of the left and right halves at the same height
    x = frames[0][1][:, 2]
    left, right = y[x < -3].max(), y[x > 3].max()
    assert abs(left - right) < 1.5


def test_lmp_console_script_reproduces_the_in_process_run(tmp_path):
    """The deck is plain LAMMPS: the wheel's `lmp -in in.drum` gives the same trajectory."""
    scene = load_scene(small_drum(stages__equilibrate=0.2, stages__production=0.2,
                                  output__dump_interval=0.2))
    a = run(scene, tmp_path / "a", progress=False).run_dir
    b = render(scene, tmp_path / "b")
    subprocess.run([str(lmp_path()), "-in", "in.drum", "-screen", "none"], cwd=b,
                   env=child_env(), check=True, timeout=120)
    fa, fb = read_dump(a / "dump.grains.lammpstrj"), read_dump(b / "dump.grains.lammpstrj")
    assert len(fa) == len(fb) == 2
    np.testing.assert_allclose(fa[-1][1], fb[-1][1], rtol=0, atol=1e-9)


def test_lammps_errors_carry_the_lammps_message_and_the_deck_line(tmp_path):
    out = render(load_scene(small_drum()), tmp_path / "run")
    deck = (out / "in.drum").read_text().replace("fix             integrate grains nve/sphere",
                                                 "fix             integrate grains nve/spheer")
    (out / "in.drum").write_text(deck)
    with pytest.raises(LammpsRunError) as err:
        run(out, progress=False)
    message = str(err.value)
    assert "Unrecognized fix style 'nve/spheer'" in message
    assert "stage 'setup'" in message and "in.drum line" in message
    assert json.loads((out / "run.json").read_text())["status"] == "failed"


def test_lost_atoms_are_an_error(tmp_path):
    """A grain kicked out of the box stops the run instead of being silently dropped."""
    out = render(load_scene(small_drum(drum__wall="smooth")), tmp_path / "run")
    deck = (out / "in.drum").read_text().replace(
        "fix             integrate grains nve/sphere",
        "fix             integrate grains nve/sphere\nvelocity        grains set 0 0 500 units box"
        "\nunfix           wall_drum")
    deck = deck.replace("boundary        f f p", "boundary        f f f")
    (out / "in.drum").write_text(deck)
    with pytest.raises(LammpsRunError, match="Lost atoms"):
        run(out, progress=False)


def test_run_refuses_bad_requests(tmp_path):
    with pytest.raises(DrumlmpError, match="at least 1"):
        run("mini", tmp_path / "x", np=0)
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "in.drum").write_text("units lj\n")
    with pytest.raises(DrumlmpError, match="missing scene.toml"):
        run(tmp_path / "half")


def test_two_mpi_ranks_run_the_same_drum(tmp_path):
    scene = load_scene(small_drum(stages__equilibrate=0.5, stages__production=0.5))
    result = run(scene, tmp_path / "mpi", np=2, progress=False)
    meta = json.loads((result.run_dir / "run.json").read_text())
    assert meta["status"] == "done" and meta["mpi_ranks"] == 2
    frames = read_dump(result.run_dir / "dump.grains.lammpstrj")
    info = json.loads((result.run_dir / "drum.json").read_text())
    assert all(len(f) == info["n_grains"] for _, f in frames)


def test_cohesive_drum_runs_with_the_plugin(tmp_path):
    """A = 0.05 through the plugin's pair style in a real drum: runs, records its version."""
    scene = load_scene(small_drum(cohesion__A=0.05, stages__equilibrate=0.3,
                                  stages__production=0.3))
    result = run(scene, tmp_path / "coh", progress=False)
    meta = json.loads((result.run_dir / "run.json").read_text())
    assert meta["status"] == "done" and "gauss/cohesion" in meta["plugin_version"]
    frames = read_dump(result.run_dir / "dump.grains.lammpstrj")
    assert all(np.isfinite(f).all() for _, f in frames)
    log = (result.run_dir / "log.lammps").read_text()
    # the well shows in the potential energy: -A/e per touching contact (r = d)
    pe = [float(ln.split()[5]) for ln in log.splitlines()
          if ln.strip() and ln.split()[0].isdigit() and len(ln.split()) == 6]
    assert min(pe) < -50 * 0.05 / np.e  # at least fifty cohesive contacts


def test_rotating_wall_carries_the_bed_in_the_lab_frame(tmp_path):
    """drum.rotation = "wall": the wall grains turn clockwise and the bed's bottom follows."""
    scene = load_scene(small_drum(drum__rotation="wall", fill__settle_time=2.0,
                                  stages__equilibrate=1.0, stages__production=0.5))
    result = run(scene, tmp_path / "wall", progress=False)
    info = json.loads((result.run_dir / "drum.json").read_text())
    assert info["frame"] == "lab"
    step, frame = read_dump(result.run_dir / "dump.grains.lammpstrj")[-1]
    x, y, vx = frame[:, 2], frame[:, 3], frame[:, 5]
    r = np.hypot(x, y)
    bottom = (r > scene.drum.radius - 1.5) & (y < -0.5 * scene.drum.radius)
    # solid-body velocity of a clockwise drum at the bottom: (Omega y, -Omega x)
    expected = scene.drum.omega * y[bottom]
    assert np.median(vx[bottom] / expected) == pytest.approx(1.0, abs=0.3)


def test_mpi_run_errors_carry_the_lammps_message(tmp_path):
    out = render(load_scene(small_drum()), tmp_path / "run")
    deck = (out / "in.drum").read_text().replace("nve/sphere", "nve/spheer")
    (out / "in.drum").write_text(deck)
    with pytest.raises(LammpsRunError, match="mpirun -np 2 failed: LAMMPS error in stage "
                                             "'setup'.*Unrecognized fix style 'nve/spheer'"):
        run(out, np=2, progress=False)


@pytest.mark.parametrize("ranks", [1, 2])
def test_progress_in_a_log_is_plain_lines(tmp_path, ranks):
    """Where stderr is a file (Slurm, nohup), progress is a line per stage and per interval:
    stage, steps done of all, simulated time, ETA; steps only grow; no carriage returns."""
    import os
    import re
    import sys

    run_dir = render(load_scene(small_drum()), tmp_path / "run")
    env = {**os.environ, "DRUMLMP_PROGRESS_SECONDS": "0.2"}
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "--np",
                           str(ranks)], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "\r" not in done.stderr
    pattern = re.compile(r"^drumlmp: +(\w+) +[\d.]+%  step (\d+)/(\d+)  t = ([\d.]+) tau  "
                         r"elapsed \d+:\d\d:\d\d  ETA (\?|\d+:\d\d:\d\d)$")
    rows = [m.groups() for m in map(pattern.match, done.stderr.splitlines()) if m]
    stages = [r[0] for r in rows]
    assert stages[0] == "settle" and stages[-1] == "done"
    assert {"equilibrate", "production"} <= set(stages)
    steps = [int(r[1]) for r in rows]
    total = int(rows[0][2])
    assert steps == sorted(steps) and steps[-1] == total
    dt = load_scene(run_dir / "scene.toml").numerics.dt
    assert all(abs(float(r[3]) - int(r[1]) * dt) < 0.006 for r in rows)
