"""Two MPI ranks give the same drum statistics as one (trajectories differ: chaos, not bugs)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drumlmp.analysis import analyze_run
from drumlmp.runner import run
from drumlmp.scene import load_scene
from tests.test_analysis_run import RUN_OVERRIDES


@pytest.mark.slow
def test_two_ranks_reproduce_the_statistics_of_one(tmp_path):
    scene = load_scene("mini", {**RUN_OVERRIDES, "stages.production": 6.0,
                                "output.average_interval": 0.0, "output.dump_interval": 0.2})
    summaries = {}
    for np_ranks in (1, 2):
        result = run(scene, tmp_path / f"np{np_ranks}", np=np_ranks, progress=False)
        meta = json.loads((result.run_dir / "run.json").read_text())
        assert meta["mpi_ranks"] == np_ranks
        summaries[np_ranks] = analyze_run(result.run_dir)
    one, two = summaries[1], summaries[2]
    for key, slack in (("overall_angle", 1.5), ("theta_top", 3.0), ("delta_over_R", 0.05)):
        err = np.hypot(one[f"{key}_err"], two[f"{key}_err"])
        assert abs(one[key] - two[key]) < 3 * err + slack, (key, one[key], two[key], err)
