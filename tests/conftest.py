"""Shared fixtures: small scenes that run in seconds, and a LAMMPS factory."""

from __future__ import annotations

import numpy as np
import pytest

from drumlmp.lammps_env import open_lammps
from drumlmp.plugin import PluginError, ensure_plugin


def pytest_sessionstart(session) -> None:
    """Build the plugin from the current sources before any test opens LAMMPS in this process.
    An in-process LAMMPS keeps the plugin it loaded first: after an edit of pair_styles/, a
    rebuild half-way through the session would leave the in-process tests on the old build
    (a 1e-6 error in the wall's force then passed a direct `pytest tests/`; `bash run.sh
    test` builds first). Where no compiler is found the plugin's tests say so themselves."""
    try:
        ensure_plugin()
    except PluginError:
        pass


def pytest_collection_modifyitems(config, items) -> None:
    """Every test is of one kind: the files mark what runs LAMMPS (a whole file with
    ``pytestmark``), and a test not marked ``lammps`` is a ``unit`` test; both is a mistake."""
    for item in items:
        kinds = {mark.name for mark in item.iter_markers()} & {"unit", "lammps"}
        if kinds == {"unit", "lammps"}:
            raise pytest.UsageError(f"{item.nodeid} is marked both unit and lammps")
        if not kinds:
            item.add_marker(pytest.mark.unit)


@pytest.fixture
def lmp():
    """A fresh in-process LAMMPS instance, closed after the test."""
    instance = open_lammps()
    yield instance
    instance.close()


def small_drum(**overrides) -> dict:
    """A tiny periodic drum (R = 8 d, W = 3 d): renders and runs in a few seconds."""
    overrides_by_section: dict = {
        "scene": {"name": "small"},
        "drum": {"radius": 8.0, "width": 3.0, "omega": 0.02},
        "fill": {"settle_time": 0.5, "tilt": 24.0},
        "stages": {"equilibrate": 1.0, "production": 1.0},
        "output": {"thermo_interval": 0.1, "dump_interval": 0.25},
    }
    for key, value in overrides.items():
        section, field = key.split("__")
        overrides_by_section.setdefault(section, {})[field] = value
    return overrides_by_section


def read_dump(path):
    """Frames of a text dump as (step, array with columns id type x y z vx vy vz radius)."""
    frames = []
    for block in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        n = int(lines[2])
        frames.append((int(lines[0]), np.array([ln.split() for ln in lines[8:8 + n]], float)))
    return frames


# A tiny real drum for the exporters (tests/test_export.py, tests/test_ovito.py): R = 8 d,
# W = 3 d, 267 grains, Omega = 0.05/tau, 1 tau of production dumped every 0.25 tau (5 frames)
# with in-situ averages; about 1.5 s each.
TINY_RUN = {"drum.radius": 8.0, "drum.width": 3.0, "drum.omega": 0.05,
            "fill.settle_time": 0.5, "fill.tilt": 24.0, "stages.equilibrate": 1.0,
            "stages.production": 1.0, "output.thermo_interval": 0.1,
            "output.dump_interval": 0.25, "output.average_interval": 0.5}


@pytest.fixture(scope="session")
def tiny_runs(tmp_path_factory) -> dict:
    """Finished tiny runs, one periodic and one with end walls: {"periodic": dir,
    "endwalls": dir}. Shared by the session: copy one before changing it."""
    from drumlmp.runner import run
    from drumlmp.scene import load_scene

    root = tmp_path_factory.mktemp("tiny")
    runs = {}
    for axis in ("periodic", "endwalls"):
        runs[axis] = run(load_scene("mini", {**TINY_RUN, "drum.axis": axis}), root / axis,
                         progress=False).run_dir
    return runs
