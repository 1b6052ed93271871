"""Where the compiled cohesion plugin lives (imported by the lammps wheel at every start).

Kept free of heavy imports: the wheel calls :func:`plugin_dir` through its
``lammps.plugins`` entry point each time ``lmp`` starts or ``lammps`` is imported.
"""

from __future__ import annotations

import os
from importlib import metadata
from pathlib import Path

PLUGIN_FILE = "gausscohesionplugin.so"


def lammps_wheel_version() -> str:
    try:
        return metadata.version("lammps")
    except metadata.PackageNotFoundError:
        return "unknown"


def plugin_dir() -> str:
    """Directory of the plugin built for the installed lammps wheel (may not exist yet).

    ``DRUMLMP_PLUGIN_DIR`` overrides the cache root (default ``~/.cache/drumlmp``).
    """
    root = os.environ.get("DRUMLMP_PLUGIN_DIR")
    if not root:
        cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(cache, "drumlmp")
    return str(Path(root) / "plugins" / f"lammps-{lammps_wheel_version()}")
