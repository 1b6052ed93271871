"""Ending equilibration when steady: the detector's inputs, its decision, the deck's record."""

from __future__ import annotations

import csv
import filecmp
import json
import math
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

from drumlmp import equilibration as eq
from drumlmp.analysis.geometry import lab_to_drum
from drumlmp.analysis.instant import kinetic_energy
from drumlmp.analysis.synthetic import bed_positions, tilted_surface
from drumlmp.errors import SceneError
from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.render import deck_context, render, render_deck
from drumlmp.resume import newest_checkpoint
from drumlmp.scene import load_scene
from tests.killing import last_thermo_step, wait_until

HANG = 900  # s: subprocess timeouts guard against hangs only (these runs take ~30 s here)

# a small drum, checked every 0.25 tau: over 8 packings (fill.seed 1-8) it stopped at 25-29 tau
# (steady since 12.5-14 tau); the tests accept a stop at the 60 tau cap too (another machine's
# trajectory), and wait for kill points by the run's progress, not the wall clock
ADAPTIVE = {"drum.radius": 8.0, "drum.width": 3.0, "fill.settle_time": 0.5,
            "stages.stop_when_steady": True, "stages.steady_check": 0.25,
            "stages.equilibrate": 60.0, "stages.production": 2.0,
            "output.dump_interval": 0.25, "output.average_interval": 0.5,
            "output.restart_interval": 0.5, "output.thermo_interval": 0.25}


def test_bed_observables_known_angle_in_the_drum_frame():
    """A bed below a 25 deg surface (lab), at rest in the drum, seen at Omega t = 30 deg."""
    rng = np.random.default_rng(3)
    radius, width, omega = 16.0, 4.0, 0.02
    x, y, _ = bed_positions(rng, radius, width, tilted_surface(25.0))
    t = math.radians(30.0) / omega
    xd, yd, vxd, vyd = lab_to_drum(x, y, omega * y, -omega * x, t, omega)
    assert np.abs(vxd).max() < 1e-12  # solid-body rotation: at rest in the drum frame
    d = np.ones_like(xd)
    obs = eq.bed_observables(xd, yd, vxd, vyd, d, t, radius=radius, width=width, omega=omega,
                             drum_frame=True)
    assert obs["overall_angle"] == pytest.approx(25.0, abs=1.0)
    wrong = eq.bed_observables(xd, yd, vxd, vyd, d, t, radius=radius, width=width,
                               omega=omega, drum_frame=False)
    assert abs(wrong["overall_angle"] - 25.0) > 10.0  # the frame transform matters


def test_kinetic_energy():
    m = np.array([1.0, 2.0])
    assert kinetic_energy(np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.zeros(2), m) == 1.5



class FakeLammps:
    """What SteadyWatch.sample asks of a LAMMPS handle: the step and gathered atoms."""

    def __init__(self, step: int, types, x, v, radius, mass):
        self.step = step
        self.atoms = {"type": np.asarray(types), "x": np.asarray(x).ravel(),
                      "v": np.asarray(v).ravel(), "radius": np.asarray(radius),
                      "rmass": np.asarray(mass)}

    def extract_global(self, name):
        assert name == "ntimestep"
        return self.step

    def gather_atoms(self, name, _kind, _count):
        return list(self.atoms[name])


def watch_sample(tmp_path, frame: str, x, y, vx, vy, mass, omega=0.02, step=40000):
    info = {"dt": 1e-4, "radius": 16.0, "width": 4.0, "omega": omega, "frame": frame,
            "equilibrate": {"check_steps": 2500, "align_steps": 2500, "max_steps": 10**6}}
    n = len(x)
    lmp = FakeLammps(step, np.ones(n, int), np.column_stack([x, y, np.full(n, 2.0)]),
                     np.column_stack([vx, vy, np.zeros(n)]), np.full(n, 0.5), mass)
    return eq.SteadyWatch.open(tmp_path, info, False, step).sample(lmp)


@pytest.mark.parametrize("frame", ["lab", "drum"])
def test_online_energy_is_the_drum_frame_energy(tmp_path, frame):
    """A bed turning with the drum has no drum-frame kinetic energy, whichever frame the run
    integrates in: under a rotating wall the online series must subtract the solid-body
    velocity (omega y, -omega x) as the analysis does, else a bed at rest in the drum reads
    0.5 sum m omega^2 r^2 and an intermittent bed is called steady."""
    rng = np.random.default_rng(5)
    omega = 0.02
    x, y, _ = bed_positions(rng, 16.0, 4.0, tilted_surface(25.0))
    mass = rng.uniform(0.8, 1.2, len(x))
    if frame == "lab":  # rotating wall: lab velocities of solid-body rotation
        vx, vy = omega * y, -omega * x
    else:  # rotating gravity: the integrator's velocities are already drum-frame ones
        vx, vy = np.zeros_like(x), np.zeros_like(x)
    row = watch_sample(tmp_path, frame, x, y, vx, vy, mass, omega)
    assert row["kinetic_energy"] == pytest.approx(0.0, abs=1e-20)
    # a grain moving at u relative to the drum adds 0.5 m u^2 on top of the rotation
    u = np.zeros_like(x)
    u[0] = 0.3
    row = watch_sample(tmp_path, frame, x, y, vx + u, vy, mass, omega)
    assert row["kinetic_energy"] == pytest.approx(0.5 * mass[0] * 0.09, rel=1e-12)
    if frame == "lab":
        solid = 0.5 * np.sum(mass * omega**2 * (x * x + y * y))
        assert solid > 1.0  # what the raw lab energy would have added (mgd)


def relaxing(n: int, tau: float, rng) -> dict:
    t = np.arange(1, n + 1) * 0.5
    return {"a": (t, 30 + 6 * np.exp(-t / tau) + rng.normal(0, 0.5, n)),
            "b": (t, 7 - 5 * np.exp(-t / (2 * tau)) + rng.normal(0, 0.3, n))}


def test_decision_waits_for_enough_samples_and_for_every_series():
    rng = np.random.default_rng(1)
    steady_noise = {"a": (np.arange(80) * 0.5, rng.normal(0, 1, 80))}
    assert eq.steady_decision({k: (t[:eq.MIN_SAMPLES - 1], y[:eq.MIN_SAMPLES - 1])
                               for k, (t, y) in steady_noise.items()}) is None
    assert eq.steady_decision(steady_noise)["steady"]
    # a series still drifting keeps the stage going, however steady the others are
    t = np.arange(80) * 0.5
    ramp = {"a": (t, rng.normal(0, 1, 80)), "b": (t, 0.2 * t + rng.normal(0, 0.3, 80))}
    assert eq.steady_decision(ramp) is None
    # instants without a surface (NaN) do not count; a series without any never stops the run
    t2 = np.arange(160) * 0.5
    holes = {"a": (t2, np.where(np.arange(160) % 2 == 0, np.nan, rng.normal(0, 1, 160)))}
    assert eq.steady_decision({"a": (t2[:120], holes["a"][1][:120])}) is None  # 60 finite
    assert eq.steady_decision(holes)["steady"]  # 80 finite
    assert eq.steady_decision({"a": (t2, np.full(160, np.nan))}) is None
    # a relaxation (tau = 3) is steady once the series is long enough, not at its start
    series = relaxing(200, 3.0, rng)
    first = next(n for n in range(eq.MIN_SAMPLES, 201)
                 if eq.steady_decision({k: (t[:n], y[:n]) for k, (t, y) in series.items()}))
    assert 15.0 < series["a"][0][first - 1] < 60.0


def test_scene_checks():
    with pytest.raises(SceneError, match=r"stages.equilibrate = 20.0 is too short.*>= 32 tau"):
        load_scene("mini", {"stages.stop_when_steady": True, "stages.equilibrate": 20.0})
    with pytest.raises(SceneError, match="stages.steady_check = 5e-05 is shorter"):
        load_scene("mini", {"stages.stop_when_steady": True, "stages.steady_check": 5e-5})


def test_deck_renders_the_chunked_run_only_when_asked():
    plain = render_deck(load_scene("mini"))
    assert " every " not in plain.split("stage: equilibrate")[1].split("stage: production")[0]
    scene = load_scene("mini", {"stages.stop_when_steady": True, "stages.equilibrate": 100.0})
    deck = render_deck(scene)
    chunked = [ln for ln in deck.splitlines() if eq.CHUNKED_RUN.match(ln)]
    assert chunked == ["run             1000000 pre no every 5000 NULL"]
    ctx = deck_context(scene)
    # mini: dumps every 0.5 tau, averages every 5 tau -> production may start every 5 tau
    assert ctx["steady_align_steps"] == math.lcm(5000, ctx["dump_steps"], ctx["average_steps"])


def series_rows(run_dir) -> list[dict]:
    with open(run_dir / eq.SERIES_FILE, newline="") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def dump_steps(path) -> list[int]:
    return [int(p.split("\n", 1)[0]) for p in path.read_text().split("ITEM: TIMESTEP\n")[1:]]


@pytest.mark.lammps
@pytest.mark.slow
def test_stops_when_steady_and_the_deck_reproduces_the_run(tmp_path):
    scene = load_scene("mini", ADAPTIVE)
    run_dir = render(scene, tmp_path / "run")
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir)],
                          capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    stop = json.loads((run_dir / eq.STOP_FILE).read_text())
    info = json.loads((run_dir / "drum.json").read_text())
    step = stop["step"]
    # progress counts the steps that ran: settle + equilibrate until the stop + production
    assert f"equilibrate: ended at t = {step * 1e-4:g} tau of at most 60" in done.stderr
    ran = 5000 + step + 20000
    last = [ln for ln in done.stderr.splitlines() if ln.startswith("drumlmp:")][-1]
    assert " done " in last and f"step {ran}/{ran}" in last
    # the detector stops this drum at 25-29 tau here; a trajectory that stays unsteady to the
    # 60 tau cap (another machine's round-off) is the other legal outcome, checked the same way
    by_detector = stop["stopped_by"] == "steady-state detector"
    assert stop["stopped_by"] in ("steady-state detector", "cap (stages.equilibrate)")
    assert by_detector == (step < stop["max_steps"])
    assert step % stop["align_steps"] == 0
    assert info["production_start_step"] == step
    assert info["production_end_step"] == step + 20000
    assert dump_steps(run_dir / "dump.grains.lammpstrj") == list(range(step, step + 20001, 2500))
    # the series has one row per check, and the decision is the detector's on it: the first
    # aligned check where all three series are steady, or none before the cap
    rows = series_rows(run_dir)
    assert [r["step"] for r in rows] == list(range(2500, step + 1, 2500))
    series_at = {}
    for n in range(1, len(rows) + 1):
        t = np.array([r["time"] for r in rows[:n]])
        series_at[n] = {k: (t, np.array([r[k] for r in rows[:n]])) for k in eq.SERIES}
    aligned = [n for n in series_at if int(rows[n - 1]["step"]) % stop["align_steps"] == 0]
    steady = [n for n in aligned if eq.steady_decision(series_at[n], eq.flow_of(info))]
    if by_detector:
        assert rows[steady[0] - 1]["step"] == step
    else:
        assert not steady
    # the analysis (and so drumlmp collect) reports where and why equilibration ended
    from drumlmp.analysis import analyze_run

    summary = analyze_run(run_dir, figures=False)
    assert summary["equilibration_time"] == pytest.approx(step * 1e-4)
    assert summary["equilibration_stopped_by"] == stop["stopped_by"]
    assert summary["time_span"][0] == pytest.approx(step * 1e-4)
    # in.drum now says what ran: plain lmp -in reproduces dumps and averages bit for bit
    assert f"run             {step} pre no every 2500 NULL" in (run_dir / "in.drum").read_text()
    replay = tmp_path / "replay"
    replay.mkdir()
    for name in ("in.drum", "data.drum"):
        shutil.copy(run_dir / name, replay / name)
    subprocess.run([str(lmp_path()), "-in", "in.drum", "-screen", "none"], cwd=replay,
                   env=child_env(), check=True, timeout=HANG)
    for name in ("dump.grains.lammpstrj", "averages.chunks.txt"):
        assert filecmp.cmp(run_dir / name, replay / name, shallow=False), name


@pytest.mark.lammps
@pytest.mark.slow
@pytest.mark.parametrize("when", ["deciding", "decided"])
def test_kill_and_resume(tmp_path, when):
    """Killed while the detector is still deciding (it goes on from its recorded series) or
    after it decided (production continues from the recorded stop)."""
    scene = load_scene("mini", {**ADAPTIVE, "stages.production": 6.0})
    run_dir = render(scene, tmp_path / "run")
    proc = subprocess.Popen([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = run_dir / "log.lammps"

    def reached() -> bool:
        # by the run's own progress, not the wall clock: a slow machine just waits longer
        if when == "deciding":  # 6 tau: before the 64-check floor (16 tau) allows a stop
            return last_thermo_step(log) >= 60000
        if not (run_dir / eq.STOP_FILE).exists():
            return False
        stop = json.loads((run_dir / eq.STOP_FILE).read_text())
        return last_thermo_step(log) >= stop["step"] + 12000

    try:
        wait_until(proc, reached, log, f"the kill point ({when})")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert json.loads((run_dir / "run.json").read_text())["status"] == "running"
    assert (run_dir / eq.STOP_FILE).exists() == (when == "decided")
    first_stop = json.loads((run_dir / eq.STOP_FILE).read_text()) if when == "decided" else None
    if when == "deciding":
        # the worst moment: the newest checkpoint is written, its check is not recorded yet
        _, checkpoint = newest_checkpoint(run_dir)
        rows = [r for r in series_rows(run_dir) if r["step"] < checkpoint]
        with open(run_dir / eq.SERIES_FILE, "w", newline="") as fh:
            out = csv.DictWriter(fh, eq.COLUMNS)
            out.writeheader()
            out.writerows({**r, "step": int(r["step"])} for r in rows)
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                           "--resume"], capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    stop = json.loads((run_dir / eq.STOP_FILE).read_text())
    if first_stop is not None:
        assert stop == first_stop
    step = stop["step"]
    info = json.loads((run_dir / "drum.json").read_text())
    assert (info["production_start_step"], info["production_end_step"]) == (step, step + 60000)
    assert dump_steps(run_dir / "dump.grains.lammpstrj") == list(range(step, step + 60001, 2500))
    assert [r["step"] for r in series_rows(run_dir)] == list(range(2500, step + 1, 2500))


@pytest.mark.lammps
@pytest.mark.slow
def test_two_ranks_take_the_same_decision(tmp_path):
    """Under MPI each rank gathers the same arrays and decides alike (else a rank would wait
    in a run the others never start)."""
    scene = load_scene("mini", {**ADAPTIVE, "output.restart_interval": 0.0})
    run_dir = render(scene, tmp_path / "run")
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                           "--np", "2"], capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    stop = json.loads((run_dir / eq.STOP_FILE).read_text())
    assert stop["stopped_by"] in ("steady-state detector", "cap (stages.equilibrate)")
    assert json.loads((run_dir / "run.json").read_text())["mpi_ranks"] == 2
    step = stop["step"]
    assert dump_steps(run_dir / "dump.grains.lammpstrj") == list(range(step, step + 20001, 2500))
    assert [r["step"] for r in series_rows(run_dir)] == list(range(2500, step + 1, 2500))


def first_dump_frame(path) -> tuple[int, np.ndarray]:
    """The first frame of a grains dump: its step and the columns id type x y z vx vy vz
    radius."""
    lines = path.read_text().split("ITEM: TIMESTEP\n")[1].splitlines()
    n = int(lines[2])
    return int(lines[0]), np.array([[float(v) for v in ln.split()] for ln in lines[8:8 + n]])


@pytest.mark.lammps
@pytest.mark.slow
def test_wall_rotation_run_records_the_drum_frame_energy(tmp_path):
    """A real run under a rotating wall: the energy its watch recorded at the stop equals the
    drum-frame energy of the first production frame (the same instant), computed here from
    the dumped lab velocities with the solid-body rotation taken off (mass = d^3 at density
    6/pi), and not the raw lab energy, which holds the bed's rotation."""
    scene = load_scene("mini", {**ADAPTIVE, "drum.rotation": "wall", "drum.omega": 0.03,
                                "stages.equilibrate": 32.0, "output.restart_interval": 0.0})
    run_dir = render(scene, tmp_path / "run")
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q"],
                          capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    stop = json.loads((run_dir / eq.STOP_FILE).read_text())
    last = series_rows(run_dir)[-1]
    step, atoms = first_dump_frame(run_dir / "dump.grains.lammpstrj")
    assert step == stop["step"] == int(last["step"])
    x, y, vx, vy, vz, r = (atoms[:, k] for k in (2, 3, 5, 6, 7, 8))
    mass = (2.0 * r) ** 3
    omega = 0.03
    drum = 0.5 * np.sum(mass * ((vx - omega * y) ** 2 + (vy + omega * x) ** 2 + vz**2))
    lab = 0.5 * np.sum(mass * (vx**2 + vy**2 + vz**2))
    # the dump prints 6 significant digits; the energy is a sum of ~400 such terms
    assert last["kinetic_energy"] == pytest.approx(drum, rel=1e-4)
    # lab = drum + sum m u.v_solid + solid-body energy: here they differ by ~6 %, 600 times the
    # tolerance above (the flowing layer runs against the rotation, so the cross term is < 0)
    assert abs(lab - drum) > 0.03 * drum
