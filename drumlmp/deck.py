"""The deck contract: what drumlmp writes into a deck and reads back out of it.

The templates (``drumlmp.templates``) write the deck; the runner, the steady-state watch
(drumlmp.equilibration) and the LIGGGHTS engine read it. Both sides use what is defined here:

- :func:`templates`, the one Jinja environment of every template (deck, fragments, Slurm
  job), with the ``num`` filter (:func:`format_number`) and :func:`stage_marker`;
- the stage markers, ``# --- stage: NAME (T tau) ---`` comments that open each stage
  (:data:`STAGE_COMMENT` reads them back), and LIGGGHTS's ``print "drumlmp-stage NAME N"``
  lines (:data:`LIGGGHTS_STAGE_LINE`);
- the run lines: ``run N`` (:data:`RUN_COMMAND`) and the equilibrate stage's chunked
  ``run N pre no every M NULL`` (:data:`CHUNKED_RUN`), which :func:`set_chunked_run` rewrites
  when equilibration ends early;
- :func:`parse_deck`, the deck as logical commands, each with its stage and its steps.

Templates only print values and switch fragments on and off; every number is computed in
Python (drumlmp.render.deck_context), so that what a deck says is testable without Jinja.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cache
from importlib import resources

import jinja2

STAGES = ("settle", "equilibrate", "production")  # in deck order; "setup" comes before them
STAGE_COMMENT = re.compile(r"^#\s*---\s*stage:\s*([A-Za-z_]+)")
LIGGGHTS_STAGE_LINE = re.compile(r"^drumlmp-stage\s+(\w+)\s+(\d+)\s*$")
RUN_COMMAND = re.compile(r"^run\s+(\d+)\b")
# "every" takes the rest of the line as commands between chunks, so it comes last
CHUNKED_RUN = re.compile(r"^run\s+(\d+)\s+pre\s+no\s+every\s+(\d+)\s+NULL\s*$")


def set_chunked_run(text: str, steps: int, note: str) -> str:
    """The deck ``text`` with its (first) chunked run line set to ``steps`` steps, preceded by
    the comment ``# note``: how a run records where the steady-state watch ended the
    equilibrate stage (a resume then runs what is left of it). Unchanged if it has none."""
    lines = text.splitlines(keepends=True)
    for i, line in enumerate(lines):
        m = CHUNKED_RUN.match(line.strip())
        if m:
            lines[i] = (f"# {note}\nrun             {steps} pre no every {m.group(2)} NULL\n")
            break
    return "".join(lines)


def format_number(value: float | int) -> str:
    """A number as LAMMPS reads it: integers plain, floats with 10 significant digits."""
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number here")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite number {value!r} cannot go into a deck")
    return f"{value:.10g}"


def stage_marker(name: str, duration: float) -> str:
    """The comment that opens stage ``name`` of ``duration`` tau (read by :func:`parse_deck`)."""
    return f"# --- stage: {name} ({format_number(duration)} tau) ---"


@cache
def templates() -> jinja2.Environment:
    """The Jinja environment of drumlmp's templates (shared: Jinja caches compiled ones).

    Strict (an unknown name is an error, not an empty string), no autoescape (decks and
    shell scripts are not HTML), blocks trimmed so that a ``{% if %}`` line leaves no
    blank line behind.
    """
    loader = jinja2.FileSystemLoader(str(resources.files("drumlmp.templates")))
    env = jinja2.Environment(loader=loader, trim_blocks=True, lstrip_blocks=True,
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             autoescape=False)
    env.filters["num"] = format_number
    env.globals["stage_marker"] = stage_marker
    return env


@dataclass
class DeckCommand:
    """One logical command of a deck."""

    line: int  # 1-based line number in the deck
    text: str
    stage: str
    run_steps: int = 0


def parse_deck(text: str) -> list[DeckCommand]:
    """Logical commands of a deck (comments dropped, ``&`` continuations joined), each with
    the stage its marker opened ("setup" before the first) and, for ``run N``, its N steps."""
    commands: list[DeckCommand] = []
    stage = "setup"
    pending, start = "", 0
    for number, raw in enumerate(text.splitlines(), start=1):
        match = STAGE_COMMENT.match(raw.strip())
        if match:
            stage = match.group(1)
        line = raw.split("#", 1)[0].rstrip() if "#" in raw else raw.rstrip()
        if not pending:
            start = number
        if line.endswith("&"):
            pending += line[:-1] + " "
            continue
        line = (pending + line).strip()
        pending = ""
        if not line:
            continue
        run = RUN_COMMAND.match(line)
        commands.append(DeckCommand(start, line, stage, int(run.group(1)) if run else 0))
    return commands
