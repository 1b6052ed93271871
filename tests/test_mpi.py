"""Two MPI ranks against one, on the whole rendered deck: the same trajectory until round-off
grows (a decomposition bug shows at once), and the same drum statistics after it has."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drumlmp.analysis import analyze_run
from drumlmp.runner import run
from drumlmp.scene import load_scene
from tests.test_analysis_run import RUN_OVERRIDES

pytestmark = pytest.mark.lammps


def dump_frames(path) -> list[np.ndarray]:
    """Each frame of a dump as rows id type x y z vx vy vz radius, sorted by id."""
    frames = []
    for frame in path.read_text().split("ITEM: TIMESTEP\n")[1:]:
        rows = frame.split("ITEM: ATOMS", 1)[1].splitlines()[1:]
        a = np.array([[float(v) for v in ln.split()] for ln in rows if ln.strip()])
        frames.append(a[np.argsort(a[:, 0])])
    return frames


@pytest.mark.slow
@pytest.mark.parametrize("A", [0.0, 0.05])  # gran/hooke/history, and the plugin's fused style
def test_two_ranks_follow_one_rank_to_round_off(tmp_path, A):
    """A tiny drum settled for 1 tau (every grain falling, touching, on the rough wall), then
    turned at Omega = 0.05 for 0.1 tau: the dumps of 1 and 2 ranks agree to their printed
    digits (6: 1e-6 d) when rotation starts and to 1e-4 d 0.1 tau later. Measured: 0 and
    1e-6 (A = 0), 0 and 1e-5 (A = 0.05): the forces are summed in another order across ranks,
    and that round-off grows ~30x per 0.1 tau; a lost ghost contact, a wrong ghost velocity or
    a wall grain treated differently on one rank changes positions by 1e-3 d or more within
    a few hundred steps."""
    scene = load_scene("mini", {"drum.radius": 8.0, "drum.width": 3.0, "fill.settle_time": 1.0,
                                "stages.equilibrate": 0.0, "stages.production": 0.1,
                                "output.dump_interval": 0.1, "output.average_interval": 0.0,
                                "drum.omega": 0.05, "cohesion.A": A})
    frames = {}
    for ranks in (1, 2):
        result = run(scene, tmp_path / f"np{ranks}", np=ranks, progress=False)
        assert json.loads((result.run_dir / "run.json").read_text())["mpi_ranks"] == ranks
        frames[ranks] = dump_frames(result.run_dir / "dump.grains.lammpstrj")
    (start1, end1), (start2, end2) = frames[1], frames[2]
    assert np.array_equal(start1[:, :2], start2[:, :2])  # the same grains, the same types
    assert np.abs(start1[:, 5:8]).max() > 0.5  # the bed is moving
    assert np.abs(start1[:, 2:5] - start2[:, 2:5]).max() <= 1e-5
    assert np.abs(end1[:, 2:5] - end2[:, 2:5]).max() <= 1e-4


@pytest.mark.slow
def test_two_ranks_reproduce_the_statistics_of_one(tmp_path):
    """After chaos has parted the trajectories: the overall angle and delta/R of 6 tau of
    production within 4 combined jackknife errors, no slack (measured 2.8 and 0.4 errors).
    theta_top is not compared: over 6 tau windows of this small drum its slow fluctuations
    put two runs 8 deg (3.7 errors) apart, as the size study found for short windows."""
    scene = load_scene("mini", {**RUN_OVERRIDES, "stages.production": 6.0,
                                "output.average_interval": 0.0, "output.dump_interval": 0.2})
    summaries = {}
    for np_ranks in (1, 2):
        result = run(scene, tmp_path / f"np{np_ranks}", np=np_ranks, progress=False)
        meta = json.loads((result.run_dir / "run.json").read_text())
        assert meta["mpi_ranks"] == np_ranks
        summaries[np_ranks] = analyze_run(result.run_dir)
    one, two = summaries[1], summaries[2]
    for key in ("overall_angle", "delta_over_R"):
        err = np.hypot(one[f"{key}_err"], two[f"{key}_err"])
        assert abs(one[key] - two[key]) < 4 * err, (key, one[key], two[key], err)
