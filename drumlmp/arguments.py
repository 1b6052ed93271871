"""Argument types of the command line: every argument is checked while parsing, before
anything is written (a bad one is argparse's one-line usage error, exit 2)."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable

from drumlmp.errors import DrumlmpError
from drumlmp.rundir import check_text

MAX_RANKS = 100_000  # as [slurm] ntasks
WHOLE = re.compile(r"[+-]?[0-9]{1,12}")  # a whole number as the command line takes it


def count(text: str, hi: int = MAX_RANKS) -> int:
    """A whole number in [1, hi] (MPI ranks, parallel jobs)."""
    # ASCII digits only: int() also takes '1_0' and other scripts' digits
    if not WHOLE.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
    value = int(text)
    if not 1 <= value <= hi:
        raise argparse.ArgumentTypeError(f"{value} is out of range (allowed: at least 1, at "
                                         f"most {hi})")
    return value


def positive_number(text: str) -> float:
    """A finite number > 0 (a rate)."""
    try:
        if not text.isascii() or "_" in text:  # float() takes other digits and 1_0 too
            raise ValueError
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def plain_text(what: str) -> Callable[[str], str]:
    """An argument type: the text, refused if it holds a control character (a path or a
    --set value may reach a deck or a job script)."""
    def parse(text: str) -> str:
        try:
            return check_text(text, what)
        except DrumlmpError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = what
    return parse


path_text = plain_text("path")
set_text = plain_text("--set")
