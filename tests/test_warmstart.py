"""Warm starts (drumlmp.warmstart): a run begins from the last production frame of a finished
run of the same drum. Checked against the source's own dump and data file by hand: the grains
where the source's last frame left them, the wall grains turned with the source's drum,
velocities relative to the drum (plus the new wall's solid-body rotation in the lab frame),
LAMMPS starting from exactly those velocities; and every refusal (not a run, not drumlmp's,
not done, another drum) in one line with nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drumlmp import rundir
from drumlmp.analysis.frames import iter_frames
from drumlmp.analysis.runinfo import load_run_info
from drumlmp.cli import main
from drumlmp.packing import WALL_TYPE, read_data_file

pytestmark = pytest.mark.lammps

TINY = ["--set", "drum.radius=8", "--set", "drum.width=3", "--set", "fill.settle_time=0.5",
        "--set", "stages.equilibrate=0.25", "--set", "stages.production=0.5",
        "--set", "output.dump_interval=0.25", "--set", "output.average_interval=0",
        "--set", "drum.omega=0.05"]


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("warm") / "source"
    assert main(["run", "mini", *TINY, "--set", "drum.rotation=wall", "-o", str(out),
                 "-q"]) == 0
    return out


def _last_frame(run_dir: Path):
    last = None
    for frame in iter_frames(load_run_info(run_dir)):
        last = frame
    return last


@pytest.mark.parametrize("rotation", ["wall", "gravity"])
def test_warm_bed_is_the_sources_last_frame(source, tmp_path, rotation, capsys):
    omega_new = 0.02
    out = tmp_path / f"warm-{rotation}"
    assert main(["render", "mini", *TINY, "--set", f"drum.rotation={rotation}",
                 "--set", f"drum.omega={omega_new}", "--warm-start", str(source),
                 "-o", str(out)]) == 0
    capsys.readouterr()
    last = _last_frame(source)
    record = json.loads((out / rundir.WARM_START).read_text())
    assert record["source"] == str(source.resolve()) and record["source_step"] == last.step
    assert record["grains"] == last.n
    data = read_data_file(out / rundir.DATA)
    grains = data.types != WALL_TYPE
    np.testing.assert_allclose(data.positions[grains], last.positions(), atol=1e-7)
    np.testing.assert_allclose(data.diameters[grains], 2 * last.radius, rtol=1e-7)
    # the wall grains: the source's, turned clockwise by Omega_src t (distance to the axis
    # and z kept, angle shifted by -Omega t)
    src = read_data_file(source / rundir.DATA)
    sw, nw = src.positions[src.types == WALL_TYPE], data.positions[~grains]
    beta = -0.05 * last.time
    np.testing.assert_allclose(np.hypot(nw[:, 0], nw[:, 1]), np.hypot(sw[:, 0], sw[:, 1]),
                               atol=1e-6)
    turn = np.angle(np.exp(1j * (np.arctan2(nw[:, 1], nw[:, 0])
                                 - np.arctan2(sw[:, 1], sw[:, 0]) - beta)))
    assert np.abs(turn).max() < 1e-6 and np.allclose(nw[:, 2], sw[:, 2])
    # velocities: the source's lab velocity minus its solid body (Omega y, -Omega x), plus
    # the new one's in the lab frame of a turning wall
    text = (out / rundir.DATA).read_text().split("Velocities\n\n")[1].split("\n")
    vel = np.array([[float(v) for v in line.split()[1:4]] for line in text if line.strip()])
    x, y = last.x, last.y
    u = np.column_stack([last.vx - 0.05 * y, last.vy + 0.05 * x, last.vz])
    if rotation == "wall":
        u[:, 0] += omega_new * y
        u[:, 1] -= omega_new * x
    np.testing.assert_allclose(vel[: last.n], u, atol=1e-6)
    assert np.all(vel[last.n:] == 0.0)
    scene_text = (out / rundir.SCENE).read_text()
    assert "settle_time = 0.0" in scene_text
    # LAMMPS starts from those velocities: the first thermo row's kinetic energy is theirs
    assert main(["run", str(out), "-q"]) == 0
    mass = (2 * last.radius) ** 3  # density 6/pi: m = d^3
    ke = 0.5 * float((mass[:, None] * u**2).sum())
    log = (out / rundir.LOG).read_text().splitlines()
    head = next(i for i, line in enumerate(log) if line.split()[:2] == ["Step", "Time"])
    first = log[head + 1].split()
    assert float(first[3]) == pytest.approx(ke, rel=1e-5)


def test_warm_start_refusals_write_nothing(source, tmp_path, capsys):
    out = tmp_path / "new"
    other = ["--set", "drum.radius=9"]
    cases = [
        (tmp_path / "nothing", "not a run directory"),
        (source, "another drum (drum.radius"),
    ]
    for src, message in cases:
        args = ["render", "mini", *TINY, *(other if "another" in message else []),
                "--warm-start", str(src), "-o", str(out)]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1 and "Traceback" not in err
        assert not out.exists()
    # not drumlmp's: a user's file inside; not done: a rendered run
    foreign = tmp_path / "foreign"
    assert main(["render", "mini", *TINY, "-o", str(foreign)]) == 0
    capsys.readouterr()
    assert main(["render", "mini", *TINY, "--warm-start", str(foreign), "-o", str(out)]) == 2
    assert "its run is not done (rendered)" in capsys.readouterr().err
    (foreign / "notes.txt").write_text("mine")
    assert main(["render", "mini", *TINY, "--warm-start", str(foreign), "-o", str(out)]) == 2
    assert "holds files drumlmp did not write" in capsys.readouterr().err
    assert not out.exists() and (foreign / "notes.txt").read_text() == "mine"


def test_a_campaign_starts_every_point_from_its_warm_start(source, tmp_path, capsys):
    set_lines = "\n".join(f'"{a.split("=")[0]}" = {a.split("=")[1]}'
                          for a in TINY[1::2] if not a.startswith("drum.omega"))
    campaign = tmp_path / "warm.toml"
    campaign.write_text(f'name = "warm"\nbase = "mini"\nwarm_start = "{source}"\n'
                        f'[set]\n{set_lines}\n"drum.rotation" = "wall"\n'
                        '[sweep]\n"drum.omega" = [0.02, 0.03]\n', encoding="utf-8")
    assert main(["sweep", str(campaign)]) == 0
    capsys.readouterr()
    runs = sorted((tmp_path / "runs" / "warm").glob("omega*"))
    assert len(runs) == 2
    for run in runs:
        record = json.loads((run / rundir.WARM_START).read_text())
        assert record["source"] == str(source.resolve())
        assert rundir.is_ours(run)  # warm_start.json is in the ownership record
    bad = tmp_path / "bad.toml"
    bad.write_text(campaign.read_text().replace(str(source), str(tmp_path / "nowhere"))
                   .replace('name = "warm"', 'name = "bad"'), encoding="utf-8")
    assert main(["sweep", str(bad)]) == 2
    assert "warm_start" in capsys.readouterr().err
    assert not (tmp_path / "runs" / "bad").exists()
