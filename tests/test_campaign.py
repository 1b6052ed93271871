"""Campaigns: state points, validation before writing, idempotent sweep, local runs, collect."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from drumlmp.campaign import load_campaign, run_status, state_points, sweep
from drumlmp.cli import main

TINY = """
"drum.radius" = 8.0
"drum.width" = 3.0
"fill.settle_time" = 0.5
"stages.equilibrate" = 0.5
"stages.production" = 0.5
"output.dump_interval" = 0.25
"output.average_interval" = 0.0
"""


def write_campaign(tmp_path: Path, sweep_text: str, name: str = "scan", extra: str = "") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\nbase = "mini"\n{extra}\n[set]\n{TINY}\n[sweep]\n'
                    f"{sweep_text}\n", encoding="utf-8")
    return path


def test_grid_and_labels(tmp_path):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]\n'
                                    '"cohesion.A" = {start = 0.0, stop = 0.02, num = 3}')
    points = state_points(load_campaign(path))
    assert len(points) == 6
    assert points[1].label == "omega0.01-A0.01"
    assert points[1].values == {"drum.omega": 0.01, "cohesion.A": 0.01}
    assert points[1].run_dir.parent == tmp_path / "runs" / "scan"
    assert points[1].run_dir.name.startswith("omega0.01-A0.01-")


@pytest.mark.parametrize("sweep_text, message", [
    ('"drum.omegaa" = [0.01]', "unknown scene field drum.omegaa"),
    ('"drum.omega" = []', "drum.omega: the axis is empty"),
    ('"drum.omega" = {start = 0.0, stop = 1.0, num = 0}', "the axis is empty"),
    ('"drum.omega" = [0.01, 2.0]', "state point omega2: scene field drum.omega = 2.0 is out of "
                                   "range"),
])
def test_invalid_campaign_creates_nothing(tmp_path, capsys, sweep_text, message):
    path = write_campaign(tmp_path, sweep_text)
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("drumlmp: ") and err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "runs").exists()


def test_sweep_is_idempotent_and_new_values_make_new_runs(tmp_path):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]')
    points, created = sweep(load_campaign(path))
    assert len(created) == 2 and all((p.run_dir / "in.drum").exists() for p in points)
    _, again = sweep(load_campaign(path))
    assert again == []
    index = json.loads((tmp_path / "runs" / "scan" / "campaign.json").read_text())
    assert [r["values"] for r in index["runs"]] == [{"drum.omega": 0.01}, {"drum.omega": 0.02}]
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.03]')
    _, created = sweep(load_campaign(path))
    assert [p.label for p in created] == ["omega0.03"]
    assert len(list((tmp_path / "runs" / "scan").glob("omega*"))) == 3


def test_stale_run_is_detected(tmp_path):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]')
    (point,), _ = sweep(load_campaign(path))
    assert run_status(point.run_dir)["status"] == "pending"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    import socket

    (point.run_dir / "run.json").write_text(json.dumps(
        {"status": "running", "host": socket.gethostname(), "pid": dead.pid}))
    assert run_status(point.run_dir)["status"] == "stale"
    (point.run_dir / "run.json").write_text(json.dumps(
        {"status": "running", "host": socket.gethostname(), "pid": os.getpid()}))
    assert run_status(point.run_dir)["status"] == "running"


@pytest.mark.lammps
@pytest.mark.slow
def test_local_sweep_status_collect(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]')
    assert main(["sweep", str(path), "--run", "--jobs", "2"]) == 0
    capsys.readouterr()
    assert main(["status", str(path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in rows] == ["done", "done"]
    assert main(["collect", str(path)]) == 0
    import pandas as pd

    table = pd.read_csv(tmp_path / "runs" / "scan" / "collect.csv")
    assert list(table["drum.omega"]) == [0.01, 0.02]
    assert list(table["status"]) == ["done", "done"]
    try:
        import drumlmp.analysis.pipeline  # noqa: F401
    except ImportError:
        pytest.skip("drumlmp.analysis not importable: analysis columns not checked")
    assert all(r["analysed"] for r in rows)
    assert len(table.columns) > 6
    # every collected run carries its flow regime (continuous, intermittent, stick-slip or
    # unknown for too few frames) and the avalanching flag that goes with it
    assert set(table["regime"]) <= {"continuous", "intermittent", "stick-slip", "unknown"}
    assert "avalanching" in table.columns


def test_sweep_warns_when_points_lie_past_the_gravity_frame(tmp_path, capsys):
    """sweep renders the points and says on stderr how many run in the rotating-gravity frame
    past its validity; a wall-frame campaign of the same rates gets no such line."""
    fast = '"drum.omega" = [0.001, 0.05]'  # TINY's R = 8 d: Fr = 8e-6 and 2e-2
    grav = write_campaign(tmp_path, fast, name="grav")
    assert main(["sweep", str(grav)]) == 0
    err = capsys.readouterr().err
    assert "warning: 1 of 2 state point(s) run in the rotating-gravity frame" in err
    assert "Fr up to 0.02" in err
    wall = tmp_path / "wall.toml"
    wall.write_text(grav.read_text().replace('name = "grav"', 'name = "wall"').replace(
        "[set]\n", '[set]\n"drum.rotation" = "wall"\n'), encoding="utf-8")
    assert main(["sweep", str(wall)]) == 0
    assert "rotating-gravity" not in capsys.readouterr().err
