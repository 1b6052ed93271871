"""JSON files drumlmp writes: numpy values made plain, written whole or not at all."""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from drumlmp.errors import DrumlmpError


def json_safe(obj: Any) -> Any:
    """``obj`` with numpy scalars made Python ones and NaN/inf made None (JSON has neither)."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def refuse_symlink(path: Path | str) -> Path:
    """``path``, refused (DrumlmpError) when it is a symbolic link: drumlmp never writes
    through one (its target may be anybody's file)."""
    path = Path(path)
    if path.is_symlink():
        raise DrumlmpError(f"{path}: is a symbolic link; drumlmp does not write through one "
                           "(remove it, or choose another place)")
    return path


def write_text_atomic(path: Path | str, text: str, encoding: str = "utf-8",
                      mode: int | None = None) -> None:
    """Write ``text`` to ``path`` through a new temporary sibling and a rename, so a reader
    (or a kill) never sees half a file. The temporary file is created exclusively (never an
    existing file or link), and a ``path`` that is a symbolic link is refused. ``mode`` (e.g.
    0o755 for a script) is set on the new file before the rename, never through ``path``."""
    path = refuse_symlink(path)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding=encoding) as out:
            out.write(text)
        # mkstemp's 0600 would make the file private
        os.chmod(name, mode if mode is not None else 0o666 & ~_umask())
        os.replace(name, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(name)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` to ``path`` whole or not at all (:func:`write_text_atomic`)."""
    write_text_atomic(path, json.dumps(data, indent=2, default=str) + "\n")
