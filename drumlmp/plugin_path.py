"""Where the compiled cohesion plugin lives (imported by the lammps wheel at every start).

Kept free of heavy imports: the wheel calls :func:`plugin_dir` through its
``lammps.plugins`` entry point each time ``lmp`` starts or ``lammps`` is imported.
"""

from __future__ import annotations

import os
import sys
from importlib import metadata
from pathlib import Path

PLUGIN_FILE = "gausscohesionplugin.so"


def lammps_wheel_version() -> str:
    try:
        return metadata.version("lammps")
    except metadata.PackageNotFoundError:
        return "unknown"


def creatable(folder: Path) -> bool:
    """True when ``folder`` exists as a writable directory or could be created: its nearest
    existing ancestor is a writable directory (os.access only: cheap, no file is written)."""
    for path in (folder, *folder.parents):
        if path.exists():
            return path.is_dir() and os.access(path, os.W_OK | os.X_OK)
    return False


def default_root() -> Path:
    """``$XDG_CACHE_HOME/drumlmp`` or ``~/.cache/drumlmp``."""
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(cache) / "drumlmp"


def candidate_roots() -> list[Path]:
    """Cache roots in the order tried: the user's cache, then (a read-only or shared home) the
    environment's own ``<sys.prefix>/var/drumlmp``, then ``$TMPDIR/drumlmp-<uid>``."""
    tmp = os.environ.get("TMPDIR") or "/tmp"
    return [default_root(), Path(sys.prefix) / "var" / "drumlmp",
            Path(tmp) / f"drumlmp-{os.getuid()}"]


def plugin_dir() -> str:
    """Directory of the plugin built for the installed lammps wheel (may not exist yet).

    ``DRUMLMP_PLUGIN_DIR`` overrides the cache root. Otherwise the first of
    :func:`candidate_roots` that already holds the plugin, else the first that can be
    written: a read-only ``~/.cache`` falls back to the next one (the build says so in one
    line), and the build and every later start pick the same folder.
    """
    sub = Path("plugins") / f"lammps-{lammps_wheel_version()}"
    root = os.environ.get("DRUMLMP_PLUGIN_DIR")
    if root:
        return str(Path(root) / sub)
    folders = [candidate / sub for candidate in candidate_roots()]
    for test in (lambda f: (f / PLUGIN_FILE).is_file(), creatable):
        for folder in folders:
            if test(folder):
                return str(folder)
    return str(folders[0])
