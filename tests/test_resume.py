"""Checkpoint/resume: SIGKILL a real run after its first checkpoint, resume, compare the plan."""

from __future__ import annotations

import json
import os
import random
import re
import secrets
import signal
import subprocess
import sys

import pytest

from drumlmp.render import render
from drumlmp.resume import _truncate_averages, _truncate_dump, _truncate_log
from drumlmp.scene import load_scene
from tests.killing import last_thermo_step, wait_until

SCENE = {"drum.radius": 8.0, "drum.width": 3.0, "fill.settle_time": 0.5,
         "stages.equilibrate": 2.0, "stages.production": 6.0, "output.dump_interval": 0.25,
         "output.average_interval": 0.5, "output.restart_interval": 0.2,
         "output.thermo_interval": 0.1}


def dump_steps(path):
    parts = path.read_text().split("ITEM: TIMESTEP\n")[1:]
    return [int(p.split("\n", 1)[0]) for p in parts]


def average_steps(path):
    return [int(ln.split()[0]) for ln in path.read_text().splitlines()
            if not ln.startswith("#") and len(ln.split()) == 3]


def test_truncation_helpers(tmp_path):
    dump = tmp_path / "d"
    dump.write_text("".join(f"ITEM: TIMESTEP\n{s}\nITEM: NUMBER OF ATOMS\n1\n1 2 3\n"
                            for s in (0, 10, 20, 30)) + "ITEM: TIMESTEP\n40\nITEM: NU")
    assert _truncate_dump(dump, 20) == 2 and dump_steps(dump) == [0, 10]
    av = tmp_path / "a"
    av.write_text("# h1\n# h2\n10 2 5\n1 a\n2 b\n20 2 5\n1 a\n2 b\n30 2 5\n1 a\n")
    assert _truncate_averages(av, 25) == 2 and average_steps(av) == [10, 20]


def test_truncate_log_at_stage_end(tmp_path):
    """A checkpoint at the last step of equilibrate keeps that stage's closing row only."""
    log = tmp_path / "log.lammps"
    rows = [0, 1000, 2000, 2000, 3000]  # equilibrate ends at 2000; production starts there
    text = "settle\n   500 1.0 2 3 4 5\nreset_timestep 0\n"
    for i, step in enumerate(rows):
        if i == 3:
            text += "Loop time of 1 on 1 procs for 2000 steps\n   Step  KinEng\n"
        text += f"  {step} 0.5 1 2 3 4\n"
    log.write_text(text)
    _truncate_log(log, 2000, stage_end=True)
    kept = log.read_text().splitlines()
    assert kept[-1].split()[0] == "2000" and sum(ln.startswith("  2000") for ln in kept) == 1
    _truncate_log(log, 2000)
    assert log.read_text().splitlines()[-1].split()[0] == "1000"


# where the kill lands: during equilibrate, in the first checkpoint window of production (the
# newest checkpoint is then the one equilibrate's last step wrote), and later in production
KILL_WINDOWS = {"equilibrate": (11000, 19000), "stage-end": (21000, 23000),
                "production": (26000, 60000)}


@pytest.mark.lammps
@pytest.mark.slow
@pytest.mark.parametrize("window", KILL_WINDOWS)
def test_kill_and_resume(tmp_path, window):
    scene = load_scene("mini", SCENE)
    run_dir = render(scene, tmp_path / "run")
    proc = subprocess.Popen([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # kill at a random step of the window (checkpoints every 5000 steps; equilibrate ends at
    # 20000), read from the thermo rows (flushed every 1000 steps), so neither a fast machine
    # (finishing first) nor a slow one (killed early) moves it. The seed is printed (shown
    # with a failure): DRUMLMP_KILL_SEED=<seed> repeats the same kill step.
    seed = int(os.environ.get("DRUMLMP_KILL_SEED") or secrets.randbelow(2**32))
    low, high = KILL_WINDOWS[window]
    target = random.Random(seed).randrange(low, high + 1, 1000)
    print(f"{window}: kill at step {target} (DRUMLMP_KILL_SEED={seed})")
    log = run_dir / "log.lammps"
    try:
        wait_until(proc, lambda: last_thermo_step(log) >= target, log, f"step {target}")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert json.loads((run_dir / "run.json").read_text())["status"] == "running"
    from drumlmp.campaign import run_status

    assert run_status(run_dir)["status"] == "stale"
    done = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                           "--resume"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["status"] == "done" and meta["resumed"]["step"] > 0
    info = json.loads((run_dir / "drum.json").read_text())
    start, end = info["production_start_step"], info["production_end_step"]
    assert end == 80000
    # run.json covers the whole run: settle + rotation steps, and the killed segment's time
    assert meta["total_steps"] == 5000 + end
    assert meta["segment_steps"] == end - meta["resumed"]["step"]
    assert meta["wall_time"] > meta["segment_wall_time"] > 0
    # the summary line is the resumed segment's: its steps over its own wall time
    steps, seconds, rate = re.fullmatch(r".*: (\d+) steps in ([0-9.]+) s \((\d+) steps/s\)",
                                        done.stdout.strip()).groups()
    assert int(steps) == meta["segment_steps"] and float(seconds) == pytest.approx(
        meta["segment_wall_time"], abs=0.05)
    assert int(rate) == pytest.approx(meta["segment_steps"] / meta["segment_wall_time"], rel=0.01)
    assert dump_steps(run_dir / "dump.grains.lammpstrj") == list(range(start, end + 1, 2500))
    assert average_steps(run_dir / "averages.chunks.txt") == list(range(start + 5000, end + 1,
                                                                        5000))
    header = [ln for ln in (run_dir / "averages.chunks.txt").read_text().splitlines()
              if ln.startswith("#")]
    assert len(header) == 3
    # thermo rows of the rotation stages: every 1000 steps once (the step where equilibrate
    # ends is printed twice, as in an uninterrupted run)
    log = (run_dir / "log.lammps").read_text().splitlines()
    reset = max(i for i, ln in enumerate(log) if ln.startswith("reset_timestep"))
    rows = [int(ln.split()[0]) for ln in log[reset:]
            if len(ln.split()) == 6 and ln.split()[0].isdigit()]
    expected = list(range(0, start + 1, 1000)) + list(range(start, end + 1, 1000))
    assert rows == expected
    again = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                            "--resume"], capture_output=True, text=True)
    assert again.returncode == 0  # a finished run is left alone
    assert dump_steps(run_dir / "dump.grains.lammpstrj")[-1] == end
