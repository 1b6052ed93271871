"""Reading LAMMPS (and LIGGGHTS) logs: the one place that parses them.

The lammps wheel's :class:`lammps.formats.LogFile` reads the thermo rows of each run (line,
multi and yaml styles) and the error lines, but not the closing ``Loop time of T on P procs
for N steps with A atoms`` line nor the timing breakdown below it, which the cost estimate and
the benchmarks measure with. This module reads those and hands the thermo rows to the wheel.
LIGGGHTS 3.8 writes the same loop line and breakdown.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, NamedTuple

LOOP_PREFIX = "Loop time of"
LOOP_LINE = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) "
                       r"atoms", re.M)
# the rows of the timing breakdown ("Section |  min time  |  avg time | ..."): the min column
BREAKDOWN_SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")


class Loop(NamedTuple):
    """One run's loop line: wall seconds on ``procs`` ranks for ``steps`` steps of ``atoms``
    (a tuple, so ``seconds, procs, steps, atoms = loop`` reads it too)."""

    seconds: float
    procs: int
    steps: int
    atoms: int

    @property
    def atom_steps_per_second(self) -> float:
        return self.steps * self.atoms / self.seconds


def loops(text: str) -> list[Loop]:
    """The loop line of every completed run in the log ``text``, in order."""
    return [Loop(float(s), int(p), int(n), int(a)) for s, p, n, a in LOOP_LINE.findall(text)]


def read_loops(path: Path | str) -> list[Loop]:
    """:func:`loops` of the log file ``path`` (bytes that are not UTF-8 are replaced: a
    LIGGGHTS log may hold some)."""
    return loops(Path(path).read_text(errors="replace"))


def is_loop_line(line: str) -> bool:
    """Whether ``line`` (stripped) closes a run's thermo rows: for logs read as they grow."""
    return line.startswith("Loop time")


def breakdown(text: str) -> dict[str, float]:
    """The last run of the log ``text``: ``loop`` (its loop seconds), the min time of each
    section of :data:`BREAKDOWN_SECTIONS` it lists, and ``neighs_per_atom`` when given."""
    block = text.rsplit(LOOP_PREFIX + " ", 1)[1]
    out = {"loop": float(block.split()[0])}
    for name in BREAKDOWN_SECTIONS:
        m = re.search(rf"^{name}\s*\|\s*([0-9.eE+-]+)", block, re.M)
        if m:
            out[name] = float(m.group(1))
    m = re.search(r"Ave neighs/atom = ([0-9.eE+-]+)", block)
    if m:
        out["neighs_per_atom"] = float(m.group(1))
    return out


def thermo_runs(path: Path | str) -> list[dict[str, list[Any]]]:
    """The thermo rows of each run of the log ``path``, column name -> values
    (:class:`lammps.formats.LogFile`)."""
    from lammps.formats import LogFile  # here: the lammps package loads only when needed

    return LogFile(str(path)).runs


__all__ = ["Loop", "loops", "read_loops", "is_loop_line", "breakdown", "thermo_runs",
           "LOOP_LINE", "LOOP_PREFIX"]
