"""Analysis of drum runs: the observables of Brewster, Grest & Levine, PRE 79, 011305 (2009).

Entry points: :func:`analyze_run` (one run directory -> RUNDIR/analysis/ with tables,
summary.json and Figs. 1-6), :func:`compare_runs` (an Omega or A series) and :func:`add_cli`
(the ``analyze`` and ``compare`` subcommands). The building blocks are pure numpy functions
on plain arrays (reusable in notebooks): :mod:`.geometry` (frames, grids, fields),
:mod:`.surface` (free surface, angles, shape), :mod:`.flow` (vortex core, v_theta, fluxes,
flowing layer, plug, Eq. 8), :mod:`.readers` (drum.json, dumps through MDAnalysis, chunk
averages; it gathers :mod:`.runinfo`, :mod:`.dumps` and :mod:`.averages`), :mod:`.results`
(what an analysis produces), :mod:`.figures` (each figure function draws on ``ax`` when given
and returns the figure; the pipeline saves them), :mod:`.synthetic` (known-answer run
directories).

Conventions: lengths in d, times in tau = sqrt(d/g), velocities in sqrt(gd); drum axis z
through x = y = 0; lab gravity -y; Omega > 0 turns the drum clockwise seen from +z (surface
rising to the left, surface flow toward +x, positive surface angles). Drum-frame dumps:
beta = -Omega t, r_lab = R(beta) r_drum, v_lab = R(beta) v_drum + (Omega y_lab, -Omega x_lab).

Heavy modules (numpy, pandas, MDAnalysis, matplotlib) load on first use, so that
``import drumlmp.analysis`` (done by the CLI to register its subcommands) stays cheap.
"""

from __future__ import annotations

import importlib

from drumlmp.analysis.cli import add_cli

_LAZY = {
    "analyze_run": "drumlmp.analysis.pipeline",
    "compare_runs": "drumlmp.analysis.pipeline",
    "analyze_dataset": "drumlmp.analysis.pipeline",
    "load_dataset": "drumlmp.analysis.pipeline",
    "drum_to_lab": "drumlmp.analysis.geometry",
    "lab_to_drum": "drumlmp.analysis.geometry",
    "Grid": "drumlmp.analysis.geometry",
    "FieldBlocks": "drumlmp.analysis.geometry",
    "MeanField": "drumlmp.analysis.geometry",
    "surface_profile": "drumlmp.analysis.surface",
    "surface_angles": "drumlmp.analysis.surface",
    "classify_shape": "drumlmp.analysis.surface",
    "bulk_packing": "drumlmp.analysis.surface",
    "find_core": "drumlmp.analysis.flow",
    "radial_profile": "drumlmp.analysis.flow",
    "mass_fluxes": "drumlmp.analysis.flow",
    "flowing_layer": "drumlmp.analysis.flow",
    "plug_thickness": "drumlmp.analysis.flow",
    "plug_eq8": "drumlmp.analysis.flow",
    "measure": "drumlmp.analysis.observables",
    "measure_blocks": "drumlmp.analysis.observables",
    "load_run_info": "drumlmp.analysis.readers",
    "read_dumps": "drumlmp.analysis.readers",
    "read_averages": "drumlmp.analysis.readers",
}


def __getattr__(name: str):
    if name == "analyze":  # drumlmp.analyze (the package's lazy API) is analyze_run
        name = "analyze_run"
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'drumlmp.analysis' has no attribute {name!r}")


__all__ = ["add_cli", *_LAZY]
