"""Helpers of the kill-and-resume tests: where a run is, and waiting for a point in it by the
run's own progress (its log), not by the wall clock, so a slow or busy machine waits longer
instead of killing too early."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable
from pathlib import Path

STALL_SECONDS = 900.0  # a hang guard only: the log of a live run grows every 1000 steps


def last_thermo_step(log: Path) -> int:
    """The step of the last thermo row of the rotation stages written so far (-1: none)."""
    if not log.exists():
        return -1
    lines = log.read_text().splitlines()
    resets = [i for i, ln in enumerate(lines) if ln.startswith("reset_timestep")]
    if not resets:
        return -1
    rows = [int(ln.split()[0]) for ln in lines[resets[-1]:]
            if len(ln.split()) == 6 and ln.split()[0].isdigit()]
    return rows[-1] if rows else -1


def wait_until(proc: subprocess.Popen, reached: Callable[[], bool], log: Path,
               what: str) -> None:
    """Poll until ``reached()``. Fails if the run ends first (the kill point lies beyond its
    end) or if its log stops growing for STALL_SECONDS (a hung run)."""
    size, changed = -1, time.monotonic()
    while not reached():
        if proc.poll() is not None:
            raise AssertionError(f"the run ended (exit code {proc.returncode}) before {what}")
        now = time.monotonic()
        current = log.stat().st_size if log.exists() else -1
        if current != size:
            size, changed = current, now
        elif now - changed > STALL_SECONDS:
            raise AssertionError(f"no progress in {log} for {STALL_SECONDS:g} s, waiting for "
                                 f"{what}")
        time.sleep(0.01)
