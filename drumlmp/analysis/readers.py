"""Reading a run directory: drum.json, the grain dumps (through MDAnalysis) and the in-situ
chunk averages, into per-block coarse-grained lab-frame fields.

The readers live in :mod:`.runinfo` (drum.json, :class:`RunInfo`, :class:`DataSet`),
:mod:`.dumps` and :mod:`.averages`; this module gathers their public names, so
``drumlmp.analysis.readers`` reads as before.
"""

from __future__ import annotations

from drumlmp.analysis.averages import CHUNK_HEADER, averages_grid, read_averages
from drumlmp.analysis.dumps import (
    ANGLE_BINS,
    DUMP_REQUIRED,
    MAX_BLOCKS,
    SERIES_KEYS,
    DumpHeader,
    angle_histogram,
    check_dump,
    open_dump,
    read_dumps,
    snapshot_from_dump,
)
from drumlmp.analysis.runinfo import DataSet, RunInfo, load_run_info, production_time

__all__ = ["RunInfo", "DataSet", "load_run_info", "open_dump", "read_dumps", "read_averages",
           "check_dump", "snapshot_from_dump", "production_time", "angle_histogram",
           "DumpHeader", "averages_grid", "ANGLE_BINS", "CHUNK_HEADER", "DUMP_REQUIRED",
           "MAX_BLOCKS", "SERIES_KEYS"]
