"""Make the lammps wheel importable without LD_LIBRARY_PATH.

The wheel's liblammps.so needs libmpi.so.12 from the mpich wheel but its RPATH does not
point there; loading libmpi globally before ``import lammps`` lets the dynamic linker
resolve it (see docs/engines.md, "Toolchain facts").
"""

from __future__ import annotations

import ctypes
import os
import shutil
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path


@lru_cache(maxsize=1)
def mpich_lib_dir() -> Path | None:
    """Directory holding the mpich wheel's libmpi.so.12, or None if mpich is not installed."""
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == "libmpi.so.12":
            return Path(f.locate()).resolve().parent
    return None


@lru_cache(maxsize=1)
def preload_mpi() -> None:
    """Load libmpi.so.12 with RTLD_GLOBAL so liblammps.so can resolve it."""
    libdir = mpich_lib_dir()
    if libdir is not None:
        ctypes.CDLL(str(libdir / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)


def import_lammps():
    """Return the ``lammps`` module, ready to construct ``lammps.lammps()``."""
    preload_mpi()
    import lammps

    return lammps


def open_lammps(args: list[str] | None = None, *, screen: bool = False):
    """A new in-process LAMMPS instance (the plugin directory is on LAMMPS_PLUGIN_PATH)."""
    lammps = import_lammps()
    cmdargs = ["-nocite", "-log", "none"]
    if not screen:
        cmdargs += ["-screen", "none"]
    return lammps.lammps(cmdargs=cmdargs + list(args or []))


def mpirun_path() -> Path:
    """The mpich wheel's mpirun (the lammps wheel is built against MPICH, not OpenMPI)."""
    venv_bin = Path(sys.executable).parent
    candidate = venv_bin / "mpirun"
    if candidate.exists():
        return candidate
    found = shutil.which("mpirun")
    if found is None:
        from drumlmp.errors import DrumlmpError

        raise DrumlmpError("mpirun not found: install 'lammps[mpi]' (brings the mpich wheel)")
    return Path(found)


def lmp_path() -> Path:
    """The wheel's ``lmp`` console script (it sets LD_LIBRARY_PATH and the plugin path)."""
    candidate = Path(sys.executable).parent / "lmp"
    return candidate if candidate.exists() else Path(shutil.which("lmp") or "lmp")


def child_env() -> dict[str, str]:
    """Environment for a child LAMMPS/python process: libmpi on LD_LIBRARY_PATH."""
    env = dict(os.environ)
    libdir = mpich_lib_dir()
    if libdir is not None:
        env["LD_LIBRARY_PATH"] = os.pathsep.join(
            p for p in (str(libdir), env.get("LD_LIBRARY_PATH", "")) if p
        )
    return env
