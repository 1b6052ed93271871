"""What an analysis produces, as types: the pipeline fills them, the figures draw them.

Units as in :mod:`drumlmp.analysis.pipeline` (lengths d, times tau, velocities sqrt(gd)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from drumlmp.analysis.observables import BlockMeasurement
from drumlmp.analysis.readers import DataSet, RunInfo

if TYPE_CHECKING:
    import pandas as pd


@dataclass
class RunAnalysis:
    """Everything analyze_run computes: the data set, the measurements, tables and summary."""

    info: RunInfo
    data: DataSet
    blocks: BlockMeasurement
    summary: dict
    tables: dict[str, pd.DataFrame]
    snapshot: dict | None
