"""The in-situ grid averages of a run (LAMMPS fix ave/chunk, lab-frame values) into
per-interval coarse-grained fields (:class:`~drumlmp.analysis.geometry.FieldBlocks`).

Lengths in d, times in tau, velocities in sqrt(gd). Every problem raises
:class:`drumlmp.errors.DrumlmpError` with one line naming the file.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis.geometry import FieldBlocks, Grid
from drumlmp.analysis.runinfo import DataSet, RunInfo
from drumlmp.errors import DrumlmpError

CHUNK_HEADER = ["Chunk", "Ncount", "v_xlab", "v_ylab", "v_vxlab", "v_vylab"]


def averages_grid(info: RunInfo, path: Path) -> Grid:
    """The lab-frame grid [d] of the in-situ averages, from drum.json's averages_grid (``path``
    names the averages file in the message when drum.json lacks it)."""
    g = info.averages_grid
    if not g:
        raise DrumlmpError(f"{info.run_dir / rundir.INFO}: no averages_grid for {path.name}")
    try:
        return Grid.square(g["xlo"], g["ylo"], g["bin"], g["nx"], g["ny"], g["depth"])
    except (KeyError, TypeError, ValueError):
        raise DrumlmpError(f"{info.run_dir / rundir.INFO}: averages_grid incomplete") from None


def read_averages(info: RunInfo, step_range: tuple[int, int] | None = None) -> DataSet:
    """Fields from ``averages.chunks.txt`` (LAMMPS fix ave/chunk output, lab-frame values).

    Each block of the file is the average over one interval: it becomes one block of the
    fields (weight 1). Ncount is the mean number of grains per sample in the cell, so
    phi = Ncount (pi/6) <d^3> / (bin^2 width). ``step_range`` (lo, hi): only the intervals
    that lie wholly within steps lo..hi are used (the time window of
    :func:`drumlmp.analysis.pipeline.load_dataset`, which checks it); none there is refused.
    """
    import time

    path = info.averages_path
    if path is None:
        raise DrumlmpError(f"{info.run_dir / rundir.INFO}: this run wrote no in-situ averages "
                           "(output.average_interval = 0)")
    if not path.exists():
        raise DrumlmpError(f"{path}: averages file missing")
    grid = averages_grid(info, path)
    t0 = time.perf_counter()
    try:
        text = path.read_text(encoding="ascii")
    except (OSError, UnicodeDecodeError):
        raise DrumlmpError(f"{path}: not a LAMMPS chunk-average file (not text)") from None
    lines = text.splitlines()
    header = [ln for ln in lines[:3] if ln.startswith("#")]
    if len(header) < 3 or header[2].lstrip("#").split() != CHUNK_HEADER:
        raise DrumlmpError(f"{path}: not the grid averages of drumlmp (expected the header "
                           f"'# {' '.join(CHUNK_HEADER)}')")
    # comment lines anywhere are skipped (a resumed run appends to the file)
    body = " ".join(ln for ln in lines if not ln.lstrip().startswith("#"))
    try:
        values = np.array(body.split(), dtype=np.float64)
    except ValueError:
        raise DrumlmpError(f"{path}: holds non-numeric data") from None
    if not np.isfinite(values).all():
        raise DrumlmpError(f"{path}: holds {int((~np.isfinite(values)).sum())} value(s) that "
                           "are not finite (nan or inf; did the run blow up? see its log)")
    n = grid.ncells
    per_block = 3 + 6 * n
    by_step: dict[int, np.ndarray] = {}
    pos = 0
    while pos < values.size:
        if pos + 3 > values.size:
            raise DrumlmpError(f"{path}: truncated (incomplete block header)")
        step, nchunks = values[pos], values[pos + 1]
        if nchunks != n:
            raise DrumlmpError(f"{path}: {int(nchunks)} chunks per block but drum.json's "
                               f"averages_grid has {grid.nx} x {grid.ny} = {n} cells "
                               "(a chunk file from another grid?)")
        if pos + per_block > values.size:
            raise DrumlmpError(f"{path}: truncated (block at step {int(step)} is incomplete)")
        rows = values[pos + 3:pos + per_block].reshape(n, 6)
        if not np.array_equal(rows[:, 0], np.arange(1, n + 1)):
            raise DrumlmpError(f"{path}: block at step {int(step)}: chunk ids are not 1..{n}")
        by_step[int(step)] = rows  # a repeated step (resumed run): the later block wins
        pos += per_block
    blocks = sorted(by_step.items())
    if not blocks:
        raise DrumlmpError(f"{path}: no averaging blocks (no production data, or a production "
                           "stage shorter than output.average_interval: analyse the dump "
                           "with --source dump)")
    interval = int((info.averages_grid or {}).get("interval_steps") or 0)
    used = [(s, r) for s, r in blocks
            if info.production_start_step < s <= info.production_end_step]
    if not used:
        raise DrumlmpError(f"{path}: no blocks within production steps "
                           f"{info.production_start_step}..{info.production_end_step}")
    if step_range is not None:
        lo, hi = step_range
        used = [(s, r) for s, r in used if s - interval >= lo and s <= hi]
        if not used:
            raise DrumlmpError(f"{path}: no averaging interval lies wholly within steps "
                               f"{lo}..{hi} (t = {lo * info.dt:g}..{hi * info.dt:g} tau; "
                               + (f"intervals of {interval * info.dt:g} tau)" if interval
                                  else "the interval's length is not recorded)"))
    X, Y = grid.centers()
    X, Y = X.ravel(), Y.ravel()
    fb = FieldBlocks(grid, len(used))
    for b, (step, rows) in enumerate(used):
        ncount = rows[:, 1]
        occupied = ncount > 0
        bad = occupied & ((np.abs(rows[:, 2] - X) > 0.5 * grid.dx + 1e-6)
                          | (np.abs(rows[:, 3] - Y) > 0.5 * grid.dy + 1e-6))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise DrumlmpError(f"{path}: block at step {step}: chunk {k + 1} has mean position "
                               f"({rows[k, 2]:.3g}, {rows[k, 3]:.3g}) outside its cell of "
                               "drum.json's averages_grid (a chunk file from another grid?)")
        fb.add_means(b, ncount, rows[:, 4], rows[:, 5], info.d3_mean)
    first, last = used[0][0], used[-1][0]
    t_start = (first - interval if interval else info.production_start_step) * info.dt
    return DataSet(info, "averages", fb, None, 1, (float(t_start), float(last * info.dt)),
                   _samples_per_block(info) * len(used), len(used), None,
                   time.perf_counter() - t0)


def _samples_per_block(info: RunInfo) -> int:
    """Samples per averaging interval: drum.json's ``average_samples``; for a run directory
    written before drum.json recorded it, the ave/chunk line of in.drum (1 if unknown)."""
    if info.average_samples:
        return info.average_samples
    # fallback, only for old run directories (drum.json without average_samples)
    try:
        text = (info.run_dir / rundir.DECK).read_text()
    except OSError:
        return 1
    m = re.search(r"ave/chunk\s+(\d+)\s+(\d+)\s+(\d+)", text)
    return int(m.group(2)) if m else 1
