"""The command line: one clear line and exit code 2 for every user error, nothing written."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from drumlmp.cli import main

pytestmark = pytest.mark.unit


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "drumlmp.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


@pytest.mark.parametrize("args, words", [
    (["info", "mini", "--set", "drum.radius=-1"], "drum.radius = -1.0 is out of range"),
    (["info", "mini", "--set", "grains.fill=0.9"], "grains.fill = 0.9 is out of range"),
    (["info", "mini", "--set", "drum.colour=red"], "unknown scene field"),
    (["info", "mini", "--set", "noequals"], "expected section.field=value"),
    (["info", "nosuchpreset"], "no such file or preset"),
    (["render", "mini", "--set", "numerics.dt=0.01", "-o", "OUT"], "stability bound"),
    (["run", "mini", "--np", "0", "-o", "OUT"], "at least 1"),
    (["frobnicate"], "invalid choice"),
])
def test_user_errors_are_one_line_with_exit_code_2(tmp_path, args, words):
    args = [str(tmp_path / "out") if a == "OUT" else a for a in args]
    proc = cli(*args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drumlmp: ") and words in lines[0]
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


def test_bad_toml_file_is_named(tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text("[drum]\nradius = = 3\n")
    proc = cli("render", str(bad), "-o", str(tmp_path / "out"))
    assert proc.returncode == 2 and "broken.toml" in proc.stderr and "not valid TOML" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_info_reports_the_paper_numbers(capsys):
    assert main(["info", "paper-periodic"]) == 0
    out = capsys.readouterr().out
    assert "t_c" in out and "0.004971 tau = 49.7 steps" in out
    assert "restitution e_n  0.8831" in out and "core-hours" in out


def test_info_warns_when_the_rotating_gravity_frame_is_doubtful(capsys):
    assert main(["info", "mini", "--set", "drum.omega=0.05"]) == 0  # Fr = 16 * 0.05^2 = 0.04
    out = capsys.readouterr().out
    assert "warning: Fr = R*Omega^2/g = 0.04" in out and 'drum.rotation = "wall"' in out
    assert main(["info", "mini", "--set", "drum.omega=0.05", "--set", "drum.rotation=wall"]) == 0
    assert "warning" not in capsys.readouterr().out


def test_info_json(capsys):
    assert main(["info", "mini", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["grains"] > 1000 and data["scene"]["drum"]["radius"] == 16.0


def test_render_command_writes_the_run_directory(tmp_path, capsys):
    assert main(["render", "mini", "--set", "cohesion.A=0.05", "-o", str(tmp_path / "r")]) == 0
    deck = (tmp_path / "r" / "in.drum").read_text()
    assert "gran/hooke/history/gauss" in deck and "pair_coeff      1 1 0.05 0.01" in deck
    assert main(["render", "mini", "-o", str(tmp_path / "r")]) == 2  # exists: refuse
    assert "exists and is not empty" in capsys.readouterr().err
