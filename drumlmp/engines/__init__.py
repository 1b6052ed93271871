"""Simulation engines other than the lammps wheel.

``lammps`` (the default) is :mod:`drumlmp.render` + :mod:`drumlmp.runner`;
``liggghts`` is :mod:`drumlmp.engines.liggghts` (LIGGGHTS-PUBLIC 3.8 from Debian, run as a
subprocess). Both write the same run directory layout (scene.toml, in.drum, data.drum,
drum.json, dump.grains.lammpstrj, run.json), so ``drumlmp analyze`` reads either.
"""

from __future__ import annotations

import json
from pathlib import Path

ENGINES = ("lammps", "liggghts")


def engine_of_run_dir(run_dir: Path | str) -> str:
    """The engine a run directory was rendered for (``drum.json``'s "engine", else lammps)."""
    try:
        info = json.loads((Path(run_dir) / "drum.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "lammps"
    return info.get("engine", "lammps") if isinstance(info, dict) else "lammps"
