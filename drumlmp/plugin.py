"""Build, cache and locate the Gaussian-cohesion LAMMPS plugin (``gausscohesionplugin.so``).

The C++ sources ship as package data (``drumlmp.pair_styles``); their one list is
``set(DRUMLMP_PLUGIN_SOURCES ...)`` in its CMakeLists.txt (:func:`plugin_sources`). They are
compiled with CMake against the headers inside the lammps wheel, and the result is cached in
:func:`drumlmp.plugin_path.plugin_dir`, which the wheel puts on ``LAMMPS_PLUGIN_PATH``:
every LAMMPS started afterwards (``lmp -in``, ``lammps.lammps()``) auto-loads it.

A stamp file next to the ``.so`` records the hash of the sources and the LAMMPS version;
a change of either triggers a rebuild.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from importlib import metadata, resources
from pathlib import Path

from drumlmp import __version__
from drumlmp.errors import PluginError
from drumlmp.plugin_path import PLUGIN_FILE, default_root, lammps_wheel_version
from drumlmp.plugin_path import plugin_dir as _default_plugin_dir

STAMP_FILE = "gausscohesionplugin.stamp.json"
LOG_FILE = "gausscohesionplugin-build.log"
CMAKE_FILE = "CMakeLists.txt"
SOURCE_LIST = "DRUMLMP_PLUGIN_SOURCES"  # the variable of CMAKE_FILE that lists every source
COMPILERS = ("c++", "g++", "clang++")
_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


# ---------------------------------------------------------------- locations


def _dir(plugin_dir: str | os.PathLike[str] | None) -> Path:
    return Path(plugin_dir) if plugin_dir is not None else Path(_default_plugin_dir())


def plugin_file(plugin_dir: str | os.PathLike[str] | None = None) -> Path:
    """Path of the built ``gausscohesionplugin.so`` (default: the wheel's plugin folder)."""
    return _dir(plugin_dir) / PLUGIN_FILE


def lammps_version_string() -> str:
    """LAMMPS version string of the installed wheel, as LAMMPS spells it ("22 Jul 2025").

    The wheel is versioned by release date (2025.7.22.4.0 = 22 Jul 2025, update 4) and
    LAMMPS' own version string is that date; reading it this way avoids importing lammps.
    """
    wheel = lammps_wheel_version()
    m = re.match(r"^(\d{4})\.(\d{1,2})\.(\d{1,2})", wheel)
    if not m or not 1 <= int(m.group(2)) <= 12:
        raise PluginError(f"cannot tell the LAMMPS version from the lammps wheel version {wheel!r}")
    return f"{int(m.group(3))} {_MONTHS[int(m.group(2)) - 1]} {m.group(1)}"


def lammps_include_dir() -> Path:
    """``<site-packages>/lammps/include/lammps``, found without importing lammps.

    (Importing lammps runs its plugin entry points and needs libmpi preloaded.)
    """
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise PluginError("the lammps wheel is not installed: pip install 'lammps[mpi]'")
    for loc in spec.submodule_search_locations:
        inc = Path(loc) / "include" / "lammps"
        if (inc / "pair.h").is_file():
            return inc
    raise PluginError("the lammps wheel ships no C++ headers (lammps/include/lammps/pair.h)")


def mpi_include_dir() -> Path:
    """Folder with the mpich wheel's ``mpi.h`` (<venv>/include)."""
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        files = []
    for f in files:
        if f.name == "mpi.h":
            return Path(str(f.locate())).resolve().parent
    fallback = Path(sys.prefix) / "include" / "mpi.h"
    if fallback.is_file():
        return fallback.parent
    raise PluginError("mpi.h not found: install the mpich wheel (pip install 'lammps[mpi]')")


def parse_source_list(cmake_text: str) -> tuple[str, ...]:
    """The file names of ``set(DRUMLMP_PLUGIN_SOURCES ...)`` in the plugin's CMakeLists.txt.

    That list is the one place the plugin's sources (headers included) are named: CMake
    compiles it, and drumlmp hashes and copies exactly those files. It must be literal: plain
    file names ending in .h or .cpp, ``#`` comments allowed, no variables."""
    start = re.search(rf"^[ \t]*set\([ \t]*{SOURCE_LIST}\b", cmake_text, re.MULTILINE)
    if start is None:
        raise PluginError(f"{CMAKE_FILE} of the plugin has no set({SOURCE_LIST} ...)")
    names: list[str] = []
    closed = False
    for line in cmake_text[start.end():].splitlines():
        code = line.split("#", 1)[0]
        if ")" in code:
            code, closed = code.split(")", 1)[0], True
        names.extend(code.split())
        if closed:
            break
    if not closed:
        raise PluginError(f"{CMAKE_FILE} of the plugin: set({SOURCE_LIST} ...) has no ')'")
    bad = [n for n in names if not re.fullmatch(r"[A-Za-z0-9_.+-]+\.(h|cpp)", n)]
    if bad or not names or len(set(names)) != len(names):
        raise PluginError(
            f"{CMAKE_FILE} of the plugin: set({SOURCE_LIST} ...) must list plain .h and .cpp "
            f"file names, each once (got {' '.join(names) or 'nothing'})"
        )
    return tuple(names)


def plugin_sources() -> tuple[str, ...]:
    """Every file the plugin is built from: CMakeLists.txt, then the sources it lists."""
    pkg = resources.files("drumlmp.pair_styles")
    try:
        text = pkg.joinpath(CMAKE_FILE).read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise PluginError(f"plugin source missing from drumlmp.pair_styles: {exc}") from None
    return (CMAKE_FILE, *parse_source_list(text))


def _read_sources() -> dict[str, bytes]:
    pkg = resources.files("drumlmp.pair_styles")
    try:
        return {name: pkg.joinpath(name).read_bytes() for name in plugin_sources()}
    except FileNotFoundError as exc:
        raise PluginError(f"plugin source missing from drumlmp.pair_styles: {exc}") from None


def source_hash(lammps_version: str | None = None) -> str:
    """sha256 over the plugin sources, the drumlmp version and the target LAMMPS version."""
    h = hashlib.sha256()
    for name, data in sorted(_read_sources().items()):
        h.update(name.encode() + b"\0" + data + b"\0")
    h.update(__version__.encode() + b"\0")
    h.update((lammps_version or lammps_version_string()).encode())
    return h.hexdigest()


def plugin_version() -> str:
    """Run metadata line: ``gauss/cohesion 0.1.0 <source hash[:12]> for LAMMPS 22 Jul 2025``."""
    version = lammps_version_string()
    return f"gauss/cohesion {__version__} {source_hash(version)[:12]} for LAMMPS {version}"


# ---------------------------------------------------------------- cache state


def _file_sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _read_stamp(folder: Path) -> dict:
    try:
        return json.loads((folder / STAMP_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def is_built(
    plugin_dir: str | os.PathLike[str] | None = None, *, lammps_version: str | None = None
) -> bool:
    """True if the .so exists, is the file the stamp describes, and matches the sources."""
    folder = _dir(plugin_dir)
    so = folder / PLUGIN_FILE
    if not so.is_file():
        return False
    stamp = _read_stamp(folder)
    try:
        return stamp.get("source_hash") == source_hash(lammps_version) and stamp.get(
            "so_sha256"
        ) == _file_sha256(so)
    except OSError:
        return False


# ---------------------------------------------------------------- tools


def _which(name: str) -> str | None:
    """``shutil.which``, also looking in this interpreter's bin (pip-installed cmake)."""
    found = shutil.which(name)
    if found:
        return found
    local = Path(sys.executable).parent / name
    return str(local) if local.is_file() and os.access(local, os.X_OK) else None


def find_compiler() -> str:
    """$CXX if set and runnable, else the first of c++, g++, clang++ on PATH."""
    cxx = os.environ.get("CXX", "").strip()
    names = ([cxx] if cxx else []) + list(COMPILERS)
    for name in names:
        found = shutil.which(name)  # also checks a path given in $CXX
        if found:
            return found
    raise PluginError(
        f"no C++ compiler found (looked for {', '.join(names)}): install g++ to use cohesion"
    )


def find_cmake() -> str:
    found = _which("cmake")
    if not found:
        raise PluginError(
            "cmake not found: install cmake (apt-get install cmake, or pip install cmake) "
            "to use cohesion"
        )
    return found


# ---------------------------------------------------------------- build


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Exclusive lock so MPI ranks / parallel tests starting together build only once."""
    with open(folder / ".build.lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _last_error_line(log: str) -> str:
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    errors = [ln for ln in lines if re.search(r"(: error:|fatal error|CMake Error|undefined)", ln)]
    if errors:
        return errors[-1]
    return lines[-1] if lines else "(no output)"


def _run(cmd: list[str], log, verbose: bool, env: dict[str, str]) -> int:
    log.write("$ " + " ".join(cmd) + "\n")
    log.flush()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    assert proc.stdout is not None
    for line in proc.stdout:
        log.write(line)
        if verbose:
            sys.stdout.write(line)
            sys.stdout.flush()
    return proc.wait()


def _build(folder: Path, version: str, digest: str, verbose: bool) -> None:
    cxx = find_compiler()  # compiler first: its message is the one users need
    cmake = find_cmake()
    include = lammps_include_dir()
    mpi_include = mpi_include_dir()
    log_path = folder / LOG_FILE
    started = time.monotonic()
    env = dict(os.environ, CXX=cxx)

    with (
        tempfile.TemporaryDirectory(prefix="drumlmp-plugin-") as tmp,
        open(log_path, "w", encoding="utf-8") as log,
    ):
        src = Path(tmp) / "src"
        build = Path(tmp) / "build"
        src.mkdir()
        for name, data in _read_sources().items():
            (src / name).write_bytes(data)
        configure = [
            cmake, "-S", str(src), "-B", str(build),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DCMAKE_CXX_COMPILER={cxx}",
            f"-DLAMMPS_INCLUDE_DIR={include}",
            f"-DMPI_INCLUDE_DIR={mpi_include}",
            f"-DDRUMLMP_LAMMPS_VERSION={version}",
            f"-DDRUMLMP_PLUGIN_VERSION={__version__}",
        ]  # fmt: skip
        jobs = str(max(1, min(os.cpu_count() or 1, 3)))  # three sources
        steps = (configure, [cmake, "--build", str(build), "-j", jobs])
        for step in steps:
            try:
                rc = _run(step, log, verbose, env)
            except OSError as exc:
                raise PluginError(f"cannot run {step[0]}: {exc}") from None
            if rc != 0:
                log.flush()
                text = log_path.read_text(encoding="utf-8", errors="replace")
                raise PluginError(
                    f"building the gauss/cohesion plugin failed: {_last_error_line(text)} "
                    f"(full log: {log_path})"
                )
        built = build / PLUGIN_FILE
        if not built.is_file():
            raise PluginError(f"the build made no {PLUGIN_FILE} (full log: {log_path})")

        # copy next to the target, then rename: atomic, and a process that has the
        # old .so mapped keeps its (unlinked) copy instead of seeing it overwritten
        tmp_so = folder / f".{PLUGIN_FILE}.{os.getpid()}.tmp"
        shutil.copy2(built, tmp_so)
        os.replace(tmp_so, folder / PLUGIN_FILE)
        stamp = {
            "source_hash": digest,
            "so_sha256": _file_sha256(folder / PLUGIN_FILE),
            "lammps_version": version,
            "drumlmp_version": __version__,
            "compiler": cxx,
            "build_seconds": round(time.monotonic() - started, 2),
        }
        tmp_stamp = folder / f".{STAMP_FILE}.{os.getpid()}.tmp"
        tmp_stamp.write_text(json.dumps(stamp, indent=2) + "\n", encoding="utf-8")
        os.replace(tmp_stamp, folder / STAMP_FILE)
        log.write(f"built {folder / PLUGIN_FILE} in {stamp['build_seconds']} s\n")
    if verbose:
        print(f"built {folder / PLUGIN_FILE} in {stamp['build_seconds']} s")


def ensure_plugin(
    verbose: bool = False,
    *,
    plugin_dir: str | os.PathLike[str] | None = None,
    lammps_version: str | None = None,
    force: bool = False,
) -> Path:
    """Build the plugin if it is missing or stale (or ``force``); return the path of the .so.

    ``plugin_dir`` (default :func:`drumlmp.plugin_path.plugin_dir`) and ``lammps_version``
    (default: the installed wheel's) exist for tests: a fake version builds a plugin that
    refuses to register in the real LAMMPS.
    """
    folder = _dir(plugin_dir)
    version = lammps_version or lammps_version_string()
    if not force and is_built(folder, lammps_version=version):
        if verbose:
            print(f"plugin up to date: {folder / PLUGIN_FILE}")
        return folder / PLUGIN_FILE
    default = default_root()
    automatic = plugin_dir is None and not os.environ.get("DRUMLMP_PLUGIN_DIR")
    if automatic and not folder.is_relative_to(default):
        print(f"drumlmp: {default} is not writable, so the plugin goes to {folder} "
              "(set DRUMLMP_PLUGIN_DIR to choose the folder)", file=sys.stderr)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PluginError(f"cannot create the plugin folder {folder}: {exc.strerror} (set "
                          "DRUMLMP_PLUGIN_DIR to a writable folder)") from None
    with _locked(folder):
        if force or not is_built(folder, lammps_version=version):  # another process may have won
            _build(folder, version, source_hash(version), verbose)
        elif verbose:
            print(f"plugin up to date: {folder / PLUGIN_FILE}")
    return folder / PLUGIN_FILE
