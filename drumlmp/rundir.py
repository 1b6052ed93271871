"""The run directory: its file names, its state files, its status and its lock.

A run directory is drumlmp's contract with the user, the analysis and the cluster. This module
owns it:

- every file name, defined once (``SCENE``, ``DECK``, ``INFO``, ``META``, ...);
- typed records of the JSON state files (:class:`DrumInfo` for drum.json, :class:`RunMeta` for
  run.json, :class:`ResumeInfo`, :class:`SlurmJob`, :class:`CampaignIndex`), whose ``load``
  checks the shape and names the file on error (:class:`StateFileError`, one line, exit 2), and
  whose ``save`` writes the file whole or not at all;
- :func:`check_text`, the one check for text that reaches a deck or a job script (no control
  characters);
- the ownership record ``.drumlmp-owned.json`` (:class:`Ownership`) that drumlmp writes into
  every run, analysis and export directory it makes, listing what it wrote there;
  :func:`check_replaceable`, the one check before drumlmp deletes or replaces a directory, and
  :func:`write_owned`, the one writer of such directories;
- :func:`hold`, the lock that keeps one process per run directory (``fcntl.flock`` on
  ``.drumlmp.lock``: the kernel drops it when its process dies, so a killed run never leaves a
  stale lock behind).

It imports nothing from drumlmp but errors and jsonfiles, so every layer may use it. Its error
classes (StateFileError, RunDirBusy) live in drumlmp.errors and are importable from here too.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import json
import os
import re
import shutil
import socket
import sys
import tempfile
import types
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

from drumlmp.errors import DrumlmpError, RunDirBusy, StateFileError
from drumlmp.jsonfiles import json_safe, refuse_symlink, write_json_atomic  # noqa: F401 (re-exported)

# --- file names ------------------------------------------------------------------------------

SCENE = "scene.toml"  # the resolved scene
DECK = "in.drum"  # the LAMMPS deck
DATA = "data.drum"  # the initial configuration
INFO = "drum.json"  # geometry, frame, output files: for the analysis (DrumInfo)
META = "run.json"  # versions, host, times, status (RunMeta)
LOG = "log.lammps"
DUMP = "dump.grains.lammpstrj"
AVERAGES = "averages.chunks.txt"
CHECKPOINTS = ("checkpoint.a.restart", "checkpoint.b.restart")
FINAL_RESTART = "final.restart"
RESUME_DECK = "in.resume"
RESUME_INFO = "resume.json"  # what the last --resume did (ResumeInfo)
STEADY_SERIES = "equilibrate.steady.csv"
STEADY_STOP = "equilibrate.steady.json"
WARM_START = "warm_start.json"  # where a warm-started run took its bed (drumlmp.warmstart)
ANALYSIS = "analysis"  # folder of drumlmp analyze
SUMMARY_FILE = "summary.json"  # in an analysis folder
SUMMARY = f"{ANALYSIS}/{SUMMARY_FILE}"
SLURM_JOB = "slurm.json"  # the Slurm task of this run (SlurmJob)
LOCK = ".drumlmp.lock"
CAMPAIGN_INDEX = "campaign.json"  # in runs/<campaign>/ (CampaignIndex)
RUN_FILES = (SCENE, DECK, DATA, INFO)  # what render writes


def template_names() -> dict[str, Any]:
    """The file names a deck template prints (deck_context passes them on)."""
    return {"data_file": DATA, "log_file": LOG, "dump_file": DUMP, "averages_file": AVERAGES,
            "checkpoint_files": CHECKPOINTS, "final_restart": FINAL_RESTART}

STATUSES = ("running", "done", "failed")  # run.json's status


# --- text that reaches a deck or a job script ------------------------------------------------

CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def check_text(value: str | os.PathLike, what: str) -> str:
    """``value`` as a string, refused (DrumlmpError naming ``what``) if it holds a control
    character: a newline in a path or name that reaches a deck or a job script would start a
    line of its own there (shell quoting does not protect a ``#SBATCH`` comment)."""
    text = os.fspath(value)
    if not isinstance(text, str):
        text = os.fsdecode(text)
    if CONTROL.search(text):
        raise DrumlmpError(f"{what} {text!r}: control characters (newline, tab, ...) are not "
                           "allowed")
    return text


def one_line(message: str) -> str:
    """``message`` on one line: control characters shown escaped, as repr shows them."""
    return CONTROL.sub(lambda m: repr(m.group())[1:-1], str(message))


def number_too_long(exc: ValueError) -> str:
    """What a parser's ValueError for an integer of more digits than Python converts (4300)
    says, without Python's advice to raise the limit (not the user's to change)."""
    return str(exc).split("; use sys.set_int_max_str_digits", 1)[0]


# --- JSON state files ------------------------------------------------------------------------

def read_json(path: Path) -> Any:
    """The JSON value in ``path``; unreadable or invalid JSON is a StateFileError naming it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise StateFileError(f"{path}: not UTF-8 text (a damaged state file? remove it, or "
                             "render the run again)") from None
    except OSError as exc:
        raise StateFileError(f"{path}: cannot read it ({exc.strerror})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise StateFileError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}; a "
                             "damaged state file? remove it, or render the run again)") from None
    except RecursionError:  # json's parser recurses once per nested level
        raise StateFileError(f"{path}: nested too deeply to be a drumlmp state file (a "
                             "damaged state file? remove it, or render the run again)") from None
    except ValueError as exc:  # an integer of more digits than Python converts (4300)
        raise StateFileError(f"{path}: not readable ({number_too_long(exc)}; a damaged state "
                             "file? remove it, or render the run again)") from None


def _type_ok(value: Any, hint: Any) -> bool:
    """Whether ``value`` (parsed JSON) fits the annotation ``hint``."""
    if hint is Any:
        return True
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return any(_type_ok(value, h) for h in typing.get_args(hint))
    if hint is type(None):
        return value is None
    if hint is float:
        return (isinstance(value, (int, float)) and not isinstance(value, bool))
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if origin is list or hint is list:
        args = typing.get_args(hint)
        return isinstance(value, list) and all(_type_ok(v, args[0]) for v in value) \
            if args else isinstance(value, list)
    if origin is dict or hint is dict:
        args = typing.get_args(hint)
        return isinstance(value, dict) and (not args or all(
            isinstance(k, str) and _type_ok(v, args[1]) for k, v in value.items()))
    return isinstance(value, hint)


def _describe(hint: Any) -> str:
    """An annotation as a reader says it: "float", "str | null", "list[float]"."""
    text = getattr(hint, "__name__", None) if isinstance(hint, type) else None
    text = text or str(hint)
    return text.replace("typing.", "").replace("NoneType", "null")


@dataclasses.dataclass
class Record:
    """A JSON state file of a run directory, one typed field per key drumlmp reads.

    Keys the record does not declare are kept in ``extra`` (written by another engine or a
    newer drumlmp) and written back by ``save``. Subclasses set ``FILE``.
    """

    FILE: ClassVar[str] = ""
    extra: dict[str, Any] = dataclasses.field(default_factory=dict, kw_only=True)

    @classmethod
    def path_of(cls, where: Path | str) -> Path:
        """``where`` itself when it names the file, else ``where/FILE``."""
        where = Path(where)
        return where if where.name == Path(cls.FILE).name and not where.is_dir() \
            else where / cls.FILE

    @classmethod
    def from_dict(cls, data: Any, source: str = "<dict>") -> typing.Self:
        """The record of ``data``, or a StateFileError naming ``source`` and the bad key."""
        if not isinstance(data, dict):
            raise StateFileError(f"{source}: expected a JSON object, found "
                                 f"{type(data).__name__}")
        hints = typing.get_type_hints(cls)
        known, extra = {}, {}
        for f in dataclasses.fields(cls):
            if f.name == "extra":
                continue
            required = (f.default is dataclasses.MISSING
                        and f.default_factory is dataclasses.MISSING)
            if f.name not in data:
                if required:
                    raise StateFileError(f"{source}: key {f.name!r} is missing")
                continue
            value = data[f.name]
            if not _type_ok(value, hints[f.name]):
                raise StateFileError(f"{source}: {f.name} = {one_line(repr(value))[:80]} is not "
                                     f"{_describe(hints[f.name])}")
            if hints[f.name] is float or hints[f.name] == float | None:
                value = float(value) if value is not None else None
            known[f.name] = value
        for key, value in data.items():
            if key not in known and key not in {f.name for f in dataclasses.fields(cls)}:
                extra[key] = value
        record = cls(**known, extra=extra)
        record.check(source)
        return record

    def check(self, source: str) -> None:
        """Cross-field rules of a subclass (raise StateFileError naming ``source``)."""

    def to_dict(self) -> dict[str, Any]:
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "extra"}
        return {**data, **self.extra}

    @classmethod
    def load(cls, where: Path | str) -> typing.Self:
        """Read and check the file (``where`` is the run directory or the file itself)."""
        path = cls.path_of(where)
        return cls.from_dict(read_json(path), str(path))

    @classmethod
    def load_if_exists(cls, where: Path | str) -> typing.Self | None:
        path = cls.path_of(where)
        return cls.load(path) if path.exists() else None

    @classmethod
    def write(cls, where: Path | str, data: dict[str, Any]) -> Path:
        """Write ``data`` as it is (its keys, its order) once it passes the record's checks:
        for a rewrite of a file other writers may have added keys to."""
        path = cls.path_of(where)
        data = json_safe(data)
        cls.from_dict(data, str(path))
        write_json_atomic(path, data)
        return path

    def save(self, where: Path | str) -> Path:
        """Check the record's own shape, then write it whole (temporary file, rename)."""
        path = self.path_of(where)
        data = json_safe(self.to_dict())
        type(self).from_dict(data, str(path))  # never write what load would refuse
        write_json_atomic(path, data)
        return path


@dataclasses.dataclass
class DrumInfo(Record):
    """drum.json: what the analysis needs to know about a run (lengths d, times tau)."""

    FILE: ClassVar[str] = INFO
    drumlmp_version: str
    radius: float
    width: float
    omega: float
    dt: float
    n_grains: int
    production_start_step: int
    production_end_step: int
    scene_hash: str | None = None
    axis: str | None = None
    wall: str | None = None
    frame: str = "lab"
    rotation_sense: str | None = None
    frame_note: str | None = None
    drum_center: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])
    box: list[list[float]] | None = None
    n_wall_particles: int = 0
    # <d^3> of the grains in data.drum [d^3]; None: a run directory written before drumlmp
    # recorded it (the analysis then reads data.drum)
    grain_d3_mean: float | None = None
    cohesion_A: float = 0.0
    cohesion_sigma: float | None = None
    dump_file: str | None = None
    dump_interval_steps: int | None = None
    averages_file: str | None = None
    averages_grid: dict[str, Any] | None = None
    # samples per averaging interval (Nrepeat of fix ave/chunk; 0: no averages); None: a run
    # directory written before drumlmp recorded it (the analysis then reads in.drum)
    average_samples: int | None = None
    equilibrate: dict[str, Any] | None = None
    engine: str = "lammps"

    def check(self, source: str) -> None:
        if not (self.radius > 0 and self.width > 0 and self.dt > 0):
            raise StateFileError(f"{source}: radius, width and dt must be positive")
        if self.frame not in ("lab", "drum"):
            raise StateFileError(f"{source}: frame = {self.frame!r} is not lab or drum")
        for name in ("dump_file", "averages_file"):
            value = getattr(self, name)
            if value is not None and (Path(value).name != value or value in ("", ".", "..")):
                raise StateFileError(f"{source}: {name} = {value!r} is not a file name")
        if self.grain_d3_mean is not None and not self.grain_d3_mean > 0:
            raise StateFileError(f"{source}: grain_d3_mean = {self.grain_d3_mean!r} must be "
                                 "positive")
        if self.average_samples is not None and self.average_samples < 0:
            raise StateFileError(f"{source}: average_samples = {self.average_samples!r} is "
                                 "negative")


@dataclasses.dataclass
class RunMeta(Record):
    """run.json: versions, command, host, times and status of a run (the last segment's
    process; after a resume ``total_steps`` and ``wall_time`` cover the whole run)."""

    FILE: ClassVar[str] = META
    status: str
    drumlmp_version: str | None = None
    host: str | None = None
    pid: int | None = None
    slurm_job_id: str | None = None
    start_time: str | None = None
    end_time: str | None = None
    total_steps: int = 0
    wall_time: float | None = None
    mpi_ranks: int | None = None
    error: str | None = None
    resumed: dict[str, Any] | None = None

    def check(self, source: str) -> None:
        if self.status not in STATUSES:
            raise StateFileError(f"{source}: status = {self.status!r} is not one of "
                                 f"{', '.join(STATUSES)}")


@dataclasses.dataclass
class ResumeInfo(Record):
    """resume.json: what the last ``--resume`` did. ``checkpoint`` None: no checkpoint was
    readable and the run started again from step 0 (``from_scratch`` says why)."""

    FILE: ClassVar[str] = RESUME_INFO
    checkpoint: str | None
    step: int
    dump_frames_kept: int = 0
    average_blocks_kept: int = 0
    resumes: int = 1
    from_scratch: str | None = None
    # wall time [s] of the earlier segments up to the checkpoint they wrote last
    wall_time_before: float = 0.0


@dataclasses.dataclass
class SlurmJob(Record):
    """slurm.json: the Slurm array task that runs this run directory."""

    FILE: ClassVar[str] = SLURM_JOB
    job_id: str
    array_job: str | None = None
    script: str | None = None


@dataclasses.dataclass
class RunEntry(Record):
    """One run of campaign.json: label, scene hash, directory name and swept values."""

    label: str
    hash: str
    dir: str
    values: dict[str, Any] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class CampaignIndex(Record):
    """runs/<campaign>/campaign.json: the campaign's file, axes and run directories."""

    FILE: ClassVar[str] = CAMPAIGN_INDEX
    name: str
    campaign_file: str
    runs: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    base: str | None = None
    set: dict[str, Any] = dataclasses.field(default_factory=dict)
    sweep: dict[str, Any] = dataclasses.field(default_factory=dict)
    slurm_jobs: list[str] = dataclasses.field(default_factory=list)

    def check(self, source: str) -> None:
        for i, run in enumerate(self.runs):
            RunEntry.from_dict(run, f"{source}: runs[{i}]")


@dataclasses.dataclass
class SteadyStop(Record):
    """equilibrate.steady.json: where and why the steady-state watch ended equilibration
    (stages.stop_when_steady). The detector's details (t_steady, limiting, series, regime)
    are kept as written."""

    FILE: ClassVar[str] = STEADY_STOP
    stopped_by: str
    step: int
    time: float
    max_steps: int
    max_time: float
    check_steps: int
    align_steps: int

    def check(self, source: str) -> None:
        if not 0 <= self.step <= self.max_steps:
            raise StateFileError(f"{source}: step = {self.step} is not within 0..max_steps = "
                                 f"{self.max_steps}")
        for key in ("regime", "series"):
            if self.extra.get(key) is not None and not isinstance(self.extra[key], dict):
                raise StateFileError(f"{source}: {key} = {one_line(repr(self.extra[key]))[:80]} "
                                     "is not an object")


def check_numbers(data: dict[str, Any], source: Path | str, keys: typing.Iterable[str]) -> None:
    """Refuse (StateFileError naming ``source`` and the key) a value of ``keys`` in ``data``
    that is neither a number nor null: an observable read back from summary.json."""
    for key in keys:
        value = data.get(key)
        if value is not None and not _type_ok(value, float):
            raise StateFileError(f"{source}: {key} = {one_line(repr(value))[:80]} is not a "
                                 "number")


def read_summary(where: Path | str, numbers: typing.Iterable[str] = ()
                 ) -> dict[str, Any] | None:
    """analysis/summary.json as a dict (None when the run is not analysed); the keys
    ``numbers`` must hold numbers (or null)."""
    path = Path(where) / SUMMARY
    if not path.exists():
        return None
    data = read_json(path)
    if not isinstance(data, dict):
        raise StateFileError(f"{path}: expected a JSON object, found {type(data).__name__}")
    check_numbers(data, path, numbers)
    return data


def read_deck(path: Path | str) -> str:
    """A deck's text: plain ASCII, as LAMMPS reads it; anything else is named."""
    path = Path(path)
    try:
        return path.read_text(encoding="ascii")
    except UnicodeDecodeError as exc:
        line = path.read_bytes()[:exc.start].count(b"\n") + 1
        raise DrumlmpError(f"{path}: line {line} holds a non-ASCII byte (a deck is plain "
                           "ASCII)") from None
    except OSError as exc:
        raise DrumlmpError(f"{path}: cannot read it ({exc.strerror})") from None


# --- status ----------------------------------------------------------------------------------

def status(run_dir: Path | str) -> str:
    """rendered (no run.json), running, done or failed, from run.json; damaged: error."""
    meta = RunMeta.load_if_exists(run_dir)
    return "rendered" if meta is None else meta.status


def is_run_dir(path: Path | str) -> bool:
    """Whether ``path`` holds a deck (a directory ``drumlmp run`` can run)."""
    path = Path(path)
    return path.is_dir() and (path / DECK).is_file()


# --- is this directory ours? -----------------------------------------------------------------

OWNED = ".drumlmp-owned.json"  # drumlmp's record of what it wrote into a directory (Ownership)
KINDS = ("run", "analysis", "export", "compare", "partial")  # partial: still being written
# what a run of drumlmp's LAMMPS deck writes besides the rendered files (drumlmp itself, LAMMPS
# through the deck drumlmp wrote, the resume and the Slurm task)
RUN_OUTPUTS = (META, LOG, DUMP, AVERAGES, *CHECKPOINTS, FINAL_RESTART, RESUME_DECK,
               RESUME_INFO, STEADY_SERIES, STEADY_STOP, SLURM_JOB)
# an atomic write's temporary sibling (.NAME.RANDOM.tmp, NAME.tmp) of a file drumlmp owns
_TEMPORARY = re.compile(r"\.(?P<a>.+)\.[^.]+\.tmp|(?P<b>[^.].*)\.tmp")


@dataclasses.dataclass
class Ownership(Record):
    """.drumlmp-owned.json: a directory drumlmp made, and every name it wrote (or that the
    program it ran writes) there. Only this record makes a directory drumlmp's: a summary.json
    or a copied drum.json does not."""

    FILE: ClassVar[str] = OWNED
    kind: str
    files: list[str] = dataclasses.field(default_factory=list)
    drumlmp_version: str | None = None

    def check(self, source: str) -> None:
        if self.kind not in KINDS:
            raise StateFileError(f"{source}: kind = {self.kind!r} is not one of "
                                 f"{', '.join(KINDS)}")
        for name in self.files:
            if Path(name).name != name or name in ("", ".", ".."):
                raise StateFileError(f"{source}: files holds {name!r}, not a file name")


def ownership(path: Path | str) -> Ownership | None:
    """The ownership record of directory ``path``; None when it has none (or a damaged one,
    or a link in its place: then nothing there is provably drumlmp's)."""
    marker = Path(path) / OWNED
    if marker.is_symlink() or not marker.is_file():
        return None
    try:
        return Ownership.load(marker)
    except StateFileError:
        return None


def own(path: Path | str, names: typing.Iterable[str], kind: str | None = None) -> None:
    """Add ``names`` to the ownership record of ``path`` (created with ``kind`` if absent):
    called by drumlmp before it writes a file of a new name into a directory it owns."""
    from drumlmp import __version__

    record = ownership(path)
    if record is None:
        if kind is None:
            raise DrumlmpError(f"{path}: has no {OWNED}; drumlmp writes only into directories "
                               "it made")
        record = Ownership(kind=kind, drumlmp_version=__version__)
    new = sorted(set(record.files) | set(names))
    if new != record.files or not (Path(path) / OWNED).exists():
        record.files = new
        record.save(path)


def foreign_entry(path: Path | str) -> str | None:
    """The first entry under directory ``path`` that drumlmp did not write ("notes.txt",
    "analysis/thesis.tex"), or None when everything there is drumlmp's (by its record)."""
    path = Path(path)
    record = ownership(path)
    if record is None:
        return OWNED
    if record.kind == "partial":  # a folder drumlmp was writing: all of it drumlmp's
        return None
    listed = set(record.files) | {OWNED, LOCK}
    try:
        entries = sorted(os.scandir(path), key=lambda e: e.name)
    except OSError:
        return "."
    for entry in entries:
        name = entry.name
        if entry.is_symlink():
            return name  # drumlmp never writes a link
        if entry.is_dir():
            # a folder is drumlmp's only by a record of its own: an analysis or an export made
            # here (analysis/), or a killed writer's partial folder. drumlmp writes no folder
            # under a listed name (a run.json/ folder is somebody's), and a run directory
            # inside this one is a run of its own, not part of this one
            inner_record = ownership(entry.path)
            if inner_record is None or inner_record.kind == "run":
                return name
            inner = foreign_entry(entry.path)
            if inner is not None:
                return f"{name}/{inner}"
            continue
        if not entry.is_file(follow_symlinks=False):  # a FIFO, a socket: not drumlmp's
            return name
        temp = _TEMPORARY.fullmatch(name)
        if name in listed or (temp and (temp["a"] or temp["b"]) in listed):
            continue
        return name
    return None


def is_ours(path: Path | str) -> bool:
    """Whether drumlmp made ``path`` and everything in it (by its ownership record), so
    that replacing it loses nothing of the user's."""
    path = Path(path)
    return path.is_dir() and not path.is_symlink() and foreign_entry(path) is None


def _legacy(path: Path) -> bool:
    """A directory an older drumlmp (before ownership records) seems to have made."""
    return any((path / name).is_file() for name in (INFO, SUMMARY_FILE, "export.json"))


NOT_OURS = "exists and is not a drumlmp run or analysis directory"


def check_replaceable(path: Path | str, what: str = "directory", kind: str | None = None,
                      not_ours: str = NOT_OURS) -> None:
    """Refuse (one line) unless ``path`` may be replaced: missing, an empty directory, or a
    directory drumlmp made (of ``kind``, when given), holding only what drumlmp wrote, whose
    run is not in progress. ``not_ours`` says what a directory without a record is not."""
    path = Path(path)
    if path.is_symlink():
        raise DrumlmpError(f"{what} {path}: is a symbolic link; drumlmp replaces only "
                           "directories it made")
    if not path.exists():
        return
    if not path.is_dir():
        raise DrumlmpError(f"{what} {path}: exists and is not a directory")
    try:
        empty = not any(path.iterdir())
    except OSError as exc:
        raise DrumlmpError(f"{what} {path}: cannot list it ({exc.strerror})") from None
    if empty:
        return
    foreign = foreign_entry(path)
    if foreign == OWNED:
        if _legacy(path):
            raise DrumlmpError(f"{what} {path}: {not_ours} by its record ({OWNED}; made by an "
                               "older drumlmp?); drumlmp replaces only what it made: move what "
                               "is yours out and delete it yourself, or choose another -o")
        raise DrumlmpError(f"{what} {path}: {not_ours}; drumlmp replaces only what it made "
                           "(choose another -o)")
    if foreign is not None:
        raise DrumlmpError(f"{what} {path}: holds {foreign!r}, which drumlmp did not write; "
                           "not replaced (move it out, or choose another -o)")
    record = ownership(path)
    if kind is not None and record is not None and record.kind not in (kind, "partial"):
        raise DrumlmpError(f"{what} {path}: is a drumlmp {record.kind} directory, not "
                           f"{'an' if kind[0] in 'aeiou' else 'a'} {kind} directory; not "
                           "replaced (choose another -o)")
    holder = lock_holder(path)
    if holder is not None:
        raise DrumlmpError(f"{what} {path}: its run is in progress ({holder}); not replaced")


def refuse_links(run_dir: Path | str, names: typing.Iterable[str] = ()) -> None:
    """Refuse a run directory where a file drumlmp or its run writes is a symbolic link: the
    write would land in the link's target, anybody's file. The names are the LAMMPS run's,
    ``names`` and every name the directory's ownership record lists (what its engine writes,
    LIGGGHTS's log and screen file)."""
    record = ownership(run_dir)
    listed = record.files if record is not None else []
    for name in dict.fromkeys((*RUN_FILES, *RUN_OUTPUTS, LOCK, OWNED, *names, *listed)):
        path = Path(run_dir) / name
        if path.is_symlink():
            raise DrumlmpError(f"run directory {run_dir}: {name} is a symbolic link; drumlmp "
                               "does not write through one (remove it)")


def damaged_run_dir(path: Path | str) -> list[str] | None:
    """The rendered files a run directory lacks (None: not a run directory at all, or a
    complete one). A run directory is one drumlmp marked as a run, or one holding any of the
    files render writes but the scene."""
    path = Path(path)
    if not path.is_dir():
        return None
    record = ownership(path)
    marked = record is not None and record.kind == "run"
    if not (marked or any((path / n).exists() for n in (DECK, DATA, INFO, META))):
        return None  # a folder holding only scene.toml is a scene, not a run directory
    missing = [n for n in RUN_FILES if not (path / n).is_file()]
    return missing or None


# --- the one writer of the directories drumlmp owns ------------------------------------------

def _clean_leftovers(parent: Path, name: str) -> None:
    """Remove the partial folders (``.NAME.*``) a killed writer of ``parent/name`` left: only
    those drumlmp marked as partial and whose writer's lock nobody holds any more."""
    try:
        candidates = [e for e in os.scandir(parent) if e.name.startswith(f".{name}.")]
    except OSError:
        return
    for entry in candidates:
        if entry.is_symlink() or not entry.is_dir():
            continue
        record = ownership(entry.path)
        lock = Path(entry.path) / LOCK
        if record is None or record.kind != "partial" or lock.is_symlink() \
                or not lock.is_file() or lock_holder(entry.path) is not None:
            continue
        shutil.rmtree(entry.path, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_owned(out: Path | str, kind: str, fill: typing.Callable[[Path], None], *,
                what: str = "directory", outputs: typing.Iterable[str] = ()) -> Path:
    """Write the directory ``out`` that drumlmp owns: ``fill(tmp)`` writes its files into a
    new folder beside ``out``, which then replaces ``out`` in one rename, so that a failure or
    a kill leaves ``out`` as it was. ``out`` must be missing, empty, or drumlmp's and idle
    (:func:`check_replaceable`, checked again just before the move). The new folder gets an
    ownership record (``kind``) listing every name ``fill`` wrote and ``outputs`` (the names
    the program drumlmp will run there writes). A killed writer's folder is removed by the
    next writer of ``out``. Missing parents made here are removed again on failure."""
    from drumlmp import __version__

    out = Path(out)
    check_replaceable(out, what, kind)
    parent = out.absolute().parent
    made = [p for p in (parent, *parent.parents) if not p.exists()]
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _clean_leftovers(parent, out.name)
        work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    except OSError as exc:
        raise DrumlmpError(f"{what} {out}: cannot create it in {parent} ({exc.strerror})"
                           ) from None
    old = None
    try:
        # the lock first, then the record: a partial folder with a record always had a live
        # writer holding its lock, so a free lock means the writer is gone
        fd = os.open(work / LOCK, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW
                     | getattr(os, "O_CLOEXEC", 0), 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            Ownership(kind="partial", drumlmp_version=__version__).save(work)
            new = work / "new"
            new.mkdir()
            new.chmod(0o777 & ~_umask())  # mkdtemp's 0700 would make the directory private
            fill(new)
            written = [n for n in os.listdir(new) if n != OWNED]
            Ownership(kind=kind, files=sorted({*written, *outputs}),
                      drumlmp_version=__version__).save(new)
            if out.exists() or out.is_symlink():
                check_replaceable(out, what, kind)
                if any(out.iterdir()):  # ours and idle: set aside until the new one is in
                    old = work / "old"
                    os.replace(out, old)
            try:
                os.replace(new, out)
            except OSError as exc:
                if old is not None:
                    os.replace(old, out)
                    old = None
                if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                    raise
                raise DrumlmpError(f"{what} {out}: another process wrote it meanwhile "
                                   "(choose another -o)") from None
        finally:
            os.close(fd)
    except BaseException as exc:
        if old is not None and not out.exists():
            os.replace(old, out)
        shutil.rmtree(work, ignore_errors=True)
        for folder in made:  # innermost first
            try:
                folder.rmdir()
            except OSError:
                break
        if isinstance(exc, OSError):
            raise DrumlmpError(f"{what} {out}: cannot write it ({exc.strerror})") from None
        raise
    shutil.rmtree(work, ignore_errors=True)
    return out


# --- the lock --------------------------------------------------------------------------------

def _holder_text() -> str:
    job = os.environ.get("SLURM_JOB_ID")
    return (f"pid {os.getpid()} on {socket.gethostname()}" + (f", Slurm job {job}" if job else "")
            + f": {' '.join(os.path.basename(a) if i == 0 else a for i, a in enumerate(sys.argv))}"
            )[:300]


def lock_holder(run_dir: Path | str) -> str | None:
    """Who holds the lock of ``run_dir`` ("pid 123 on host: drumlmp run ..."), or None."""
    path = Path(run_dir) / LOCK
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return None
    try:
        holder = _try_flock(fd, fcntl.LOCK_SH)
        if holder is None:
            fcntl.flock(fd, fcntl.LOCK_UN)
        return holder
    finally:
        os.close(fd)


LOCK_FD_ENV = "DRUMLMP_LOCK_FD"  # a Slurm task's job.sh: the fd of the lock it holds for us


def held_for_us(run_dir: Path | str) -> bool:
    """Whether the lock of ``run_dir`` is held for this process by its parent: the Slurm
    task's job script takes it on a descriptor it passes down (``DRUMLMP_LOCK_FD``), then
    runs and analyses the run under it. True only when that descriptor is open on this very
    lock file and its lock is that descriptor's (an inherited descriptor shares the lock);
    the variable alone proves nothing."""
    text = os.environ.get(LOCK_FD_ENV, "")
    if not (text.isascii() and text.isdigit() and len(text) < 6):
        return False
    fd = int(text)
    try:
        mine, lock = os.fstat(fd), os.stat(Path(run_dir) / LOCK, follow_symlinks=False)
    except OSError:
        return False
    if (mine.st_dev, mine.st_ino) != (lock.st_dev, lock.st_ino):
        return False
    return _try_flock(fd, fcntl.LOCK_EX) is None


def in_progress(run_dir: Path | str) -> str | None:
    """Who is running ``run_dir`` now (its lock's holder), or None: its files may still grow
    while held, so the analysis and the export refuse it. The Slurm task that holds it for
    this process (:func:`held_for_us`: it ran the run and analyses it now) does not count."""
    holder = lock_holder(run_dir)
    if holder is not None and held_for_us(run_dir):
        return None
    return holder


def _try_flock(fd: int, kind: int) -> str | None:
    """Take ``kind`` (LOCK_SH, LOCK_EX) on ``fd`` without waiting: None when taken, else the
    holder's line from the lock file."""
    try:
        fcntl.flock(fd, kind | fcntl.LOCK_NB)
    except OSError as exc:
        if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise
        return one_line(os.pread(fd, 400, 0).decode(errors="replace").strip()) or "unknown"
    return None


@contextlib.contextmanager
def hold(run_dir: Path | str) -> Iterator[None]:
    """Hold ``run_dir`` for this process (an exclusive ``fcntl.flock`` on ``.drumlmp.lock``,
    which the kernel releases when the process ends, however it ends).

    A second holder is refused with :class:`RunDirBusy` naming the first. Child processes
    started inside (mpirun ranks) run under the parent's hold; they must not take it again.
    """
    path = Path(run_dir) / LOCK
    if path.is_symlink():
        raise DrumlmpError(f"run directory {run_dir}: its lock {LOCK} is a symbolic link; "
                           "drumlmp does not write through one (remove it)")
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW
                     | getattr(os, "O_CLOEXEC", 0), 0o644)
    except OSError as exc:
        raise DrumlmpError(f"run directory {run_dir}: cannot open its lock ({exc.strerror})"
                           ) from None
    try:
        holder = _try_flock(fd, fcntl.LOCK_EX)
        if holder is not None:
            raise RunDirBusy(f"run directory {run_dir}: held by another process ({holder}); "
                             "one process per run directory")
        os.ftruncate(fd, 0)
        os.pwrite(fd, (_holder_text() + "\n").encode(), 0)
        yield
    finally:
        os.close(fd)  # closing the descriptor releases the lock
