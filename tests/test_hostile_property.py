"""Property-based hostile input (hypothesis): every scene field, and the campaign's name and
[slurm] table, drawn in range, out of range, of the wrong type, and as injection attempts;
and run directories holding what a user or an accident leaves there (foreign files and
folders, symbolic links, missing files, reordered or repeated dump frames).

Whatever is drawn, ``drumlmp render`` / ``drumlmp submit --dry-run`` either exit 0 and write a
deck / a job script in which no drawn string is a command, or exit 2 with one line and write
nothing; and whatever a directory holds, ``render --force``, ``run``, ``run --resume``,
``demo``, ``analyze`` and ``export`` on it (each on a fresh copy of the same contents) exit 0
or 2 (one line), are refused where what the test planted says they must be (a foreign entry,
a missing rendered file, a link where the run writes: the test's own record, not drumlmp's
checks), write nothing when they refuse, and leave every file and folder drumlmp did not write
as it was (hashed before and after). A last test checks that both refusals and successes were
reached.
"""

from __future__ import annotations

import collections
import dataclasses
import functools
import hashlib
import json
import math
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from drumlmp import rundir
from drumlmp.cli import main
from drumlmp.scene import SCHEMA

from .test_hostile import tree

MARK = "PWNED"  # every injection attempt carries it: it must never be a command
INJECTIONS = [f"x\nshell touch {MARK}", f"x\rrun 1 {MARK}", f'x" {MARK}', f"x\n#SBATCH {MARK}",
              f"$(touch {MARK})", f"`{MARK}`", f"x; {MARK}", f"x\x00{MARK}", f"x\u2028{MARK}",
              f"x\n{MARK}\n", f"{MARK}\n", f"ok\t{MARK}", f"x\\\n{MARK}"]
hostile_text = st.one_of(st.sampled_from(INJECTIONS), st.text(max_size=12).map(
    lambda t: t + MARK))
wrong_type = st.one_of(st.booleans(), st.integers(-10**20, 10**20), st.just([1, 2]),
                       st.just({"a": 1}), st.sampled_from([math.nan, math.inf, -math.inf]),
                       hostile_text)
# sizes are drawn small when in range, so that a valid scene renders in well under a second;
# times and dt within the step counts LAMMPS runs (wider ones are drawn out of range)
SMALL = {"drum.radius": (4.0, 12.0), "drum.width": (1.0, 4.0), "numerics.dt": (1e-5, 2e-4),
         "fill.settle_time": (0.0, 50.0), "stages.equilibrate": (0.0, 500.0),
         "stages.production": (0.01, 500.0)}


def in_range(key: str):
    section, name = key.split(".")
    spec = SCHEMA[section][name]
    if spec.choices:
        return st.sampled_from(spec.choices)
    if spec.kind is bool:
        return st.booleans()
    if spec.kind is str:
        return st.from_regex(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,20}", fullmatch=True)
    lo, hi = SMALL.get(key, (spec.lo, spec.hi))
    if spec.kind is int:
        return st.integers(int(lo), int(hi))
    return st.floats(lo, hi, allow_nan=False)


def out_of_range(key: str):
    section, name = key.split(".")
    spec = SCHEMA[section][name]
    if spec.kind in (int, float) and spec.hi is not None:
        return st.one_of(st.floats(spec.hi * 1.0001 + 1e-9, 1e300), st.floats(-1e300,
                         (spec.lo or 0.0) - 1e-9)).map(
            lambda v, k=spec.kind: int(v) if k is int and abs(v) < 1e18 else v)
    return hostile_text


FIELDS = [f"{s}.{f}" for s, fields in SCHEMA.items() for f in fields]
field_value = st.sampled_from(FIELDS).flatmap(
    lambda k: st.tuples(st.just(k), st.one_of(in_range(k), in_range(k), in_range(k),
                                             out_of_range(k), wrong_type)))
valid_value = st.sampled_from(FIELDS).flatmap(lambda k: st.tuples(st.just(k), in_range(k)))


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)
    if isinstance(value, (int, list)):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's


def run_cli(*args) -> tuple[int, str]:
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as exc:
            rc = exc.code
    return rc, err.getvalue()


def commands(text: str) -> list[str]:
    """The non-comment part of every line (what LAMMPS executes)."""
    return [ln.split("#", 1)[0] for ln in text.splitlines()]


OUTCOMES: dict[str, int] = {"rendered": 0, "refused": 0}


def assert_refused_cleanly(rc: int, err: str, root: Path, before: dict) -> None:
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("drumlmp: ") and "Traceback" not in err, err
    assert tree(root) == before, "a refused request wrote something"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(st.lists(field_value, min_size=1, max_size=4, unique_by=lambda kv: kv[0]),
                st.lists(valid_value, min_size=1, max_size=3, unique_by=lambda kv: kv[0])))
def test_any_scene_renders_a_clean_deck_or_is_refused_in_one_line(pairs):
    by_section: dict[str, list[str]] = {}
    for key, value in pairs:
        section, name = key.split(".")
        by_section.setdefault(section, []).append(f"{name} = {toml_value(value)}")
    text = "\n".join(f"[{s}]\n" + "\n".join(lines) for s, lines in by_section.items())
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        scene = root / "scene.toml"
        scene.write_text(text + "\n", encoding="utf-8")
        before = tree(root)
        rc, err = run_cli("render", scene, "-o", root / "out")
        if rc == 0:
            OUTCOMES["rendered"] += 1
            deck = (root / "out" / "in.drum").read_text(encoding="ascii")
            assert all(MARK not in c for c in commands(deck))
            assert "\r" not in deck
        else:
            OUTCOMES["refused"] += 1
            assert_refused_cleanly(rc, err, root, before)


SLURM_KEYS = {"partition": st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True),
              "account": st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True),
              "time": st.sampled_from(["00:10:00", "1-00:00:00", "90"]),
              "ntasks": st.integers(1, 8), "nodes": st.integers(1, 2),
              "modules": st.lists(st.sampled_from(["gcc/12", "openmpi"]), max_size=2),
              "setup": st.lists(st.sampled_from(["OMP_NUM_THREADS=1", "A=b c"]), max_size=2),
              "launcher": st.sampled_from(["srun", "mpirun"])}
slurm_value = st.sampled_from(list(SLURM_KEYS) + ["name"]).flatmap(
    lambda k: st.tuples(st.just(k), st.one_of(
        SLURM_KEYS.get(k, st.just("camp")), wrong_type, st.lists(hostile_text, max_size=2))))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(slurm_value, min_size=1, max_size=4, unique_by=lambda kv: kv[0]))
def test_no_drawn_string_is_a_command_of_the_job_script(pairs):
    values = dict(pairs)
    name = values.pop("name", "camp")
    slurm = "\n".join(f"{k} = {toml_value(v)}" for k, v in values.items())
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        path = root / "c.toml"
        path.write_text(f"name = {toml_value(name)}\nbase = \"mini\"\n[set]\n"
                        '"drum.radius" = 6.0\n"drum.width" = 2.0\n[sweep]\n'
                        f'"drum.omega" = [0.01, 0.02]\n[slurm]\n{slurm}\n', encoding="utf-8")
        before = tree(root)
        rc, err = run_cli("submit", path, "--dry-run")
        if rc != 0:
            OUTCOMES["refused"] += 1
            assert_refused_cleanly(rc, err, root, before)
            return
        OUTCOMES["rendered"] += 1
        script = next(root.glob("runs/*/slurm/job.sh"))
        assert subprocess.run(["bash", "-n", str(script)], capture_output=True).returncode == 0
        for line in script.read_text().splitlines():
            if MARK in line:  # only as the quoted value of an export: data, not a command
                words = shlex.split(line)
                assert len(words) == 2 and words[0] == "export", line


def test_both_outcomes_were_drawn():
    """Run after the properties (file order): they drew both valid and refused inputs."""
    print(f"hostile property tests: {OUTCOMES}")
    if sum(OUTCOMES.values()):
        assert OUTCOMES["rendered"] > 0 and OUTCOMES["refused"] > 0, OUTCOMES


# --- whatever a directory holds, what drumlmp did not write never changes ------------------

OUTSIDE = "outside.txt"  # a user's file next to the directory: what planted links point to
FOREIGN_FILES = ["notes.txt", "thesis.tex", ".hidden", "sub/data.csv", "analysis/notes.txt",
                 "export/my_wall.vtu", ".analysis.old/keep.txt", "analysis/sub/x.dat",
                 f"{rundir.META}/mine.txt", f"{rundir.LOG}/mine.txt"]  # folders, listed names
LINK_NAMES = [rundir.LOCK, rundir.META, rundir.LOG, rundir.DUMP, rundir.DECK, rundir.OWNED,
              rundir.RESUME_INFO, "analysis/summary.json", "export"]
# the names a run reads or writes: a link there must stop `drumlmp run` before it starts
RUN_WRITES = {rundir.LOCK, rundir.META, rundir.LOG, rundir.DUMP, rundir.DECK, rundir.OWNED,
              rundir.RESUME_INFO}
mutation = st.one_of(
    st.tuples(st.just("file"), st.sampled_from(FOREIGN_FILES)),
    st.tuples(st.just("link"), st.sampled_from(LINK_NAMES)),
    st.tuples(st.just("remove"), st.sampled_from([*rundir.RUN_FILES, rundir.OWNED, rundir.DUMP,
                                                  rundir.INFO, "analysis/.drumlmp-owned.json"])),
    st.tuples(st.just("frames"), st.sampled_from(["reorder", "repeat"])),
    st.tuples(st.just("nest"), st.sampled_from(["inner", "analysis/inner"])))


@functools.cache
def templates() -> Path:
    """Made once: a rendered run directory, and a synthetic run with a drumlmp analysis and
    export (no simulation)."""
    from drumlmp.analysis.synthetic import make_run, tilted_surface
    from drumlmp.render import render
    from drumlmp.scene import load_scene

    from .conftest import small_drum

    root = Path(tempfile.mkdtemp(prefix="drumlmp-property-"))
    render(load_scene(small_drum()), root / "rendered")
    syn = make_run(root / "synthetic", tilted_surface(25.0), None, radius=8.0, width=3.0,
                   n_frames=4, frames_per_block=2)
    assert run_cli("analyze", syn, "--source", "averages")[0] == 0
    assert run_cli("export", syn, "--vtk", "-q")[0] == 0
    return root


def digest(path: Path) -> tuple:
    """What a user's entry is: a link's target, or a file's bytes."""
    if path.is_symlink():
        return ("link", os.readlink(path))
    return ("file", hashlib.sha256(path.read_bytes()).hexdigest())


@dataclasses.dataclass
class Planted:
    """What the test itself did to a directory (its oracle: nothing here asks drumlmp)."""

    base: str
    theirs: set[str] = dataclasses.field(default_factory=set)  # the user's entries, relative
    removed: set[str] = dataclasses.field(default_factory=set)
    links: set[str] = dataclasses.field(default_factory=set)

    def foreign(self) -> bool:
        """Something in the directory is not drumlmp's: no record at the top (a synthetic
        run, or its record removed) or an entry of the user's."""
        return self.base == "synthetic" or rundir.OWNED in self.removed or bool(self.theirs)

    def run_refused(self) -> bool:
        """`drumlmp run DIR` must refuse: no deck of drumlmp's (a synthetic run), a rendered
        file missing (damaged) or a link where the run reads or writes."""
        return (self.base == "synthetic" or bool(self.removed & set(rundir.RUN_FILES))
                or bool(self.links & RUN_WRITES))


def plant(d: Path, kind: str, name: str, outside: Path, planted: Planted) -> None:
    """Apply one mutation to run directory ``d``, recording it in ``planted``."""
    path = d / name
    if kind == "file":
        if path.parent.is_symlink() or (path.parent.exists() and not path.parent.is_dir()):
            return
        for parent in reversed(Path(name).parents[:-1]):  # folders made here are the user's
            if not (d / parent).exists():
                planted.theirs.add(str(parent))
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"the user's {name}")
        planted.theirs.add(name)
        return
    if kind == "link":
        if not path.parent.is_dir() or path.parent.is_symlink():
            return
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)  # what the user had planted inside is gone with it
            planted.theirs = {t for t in planted.theirs if not t.startswith(f"{name}/")}
        elif path.exists() or path.is_symlink():
            path.unlink()
        path.symlink_to(outside)
        planted.theirs.add(name)
        planted.links.add(name)
        return
    if kind == "nest":  # a run directory of drumlmp's that the user put inside this one
        if path.exists() or path.is_symlink() or not path.parent.is_dir() \
                or path.parent.is_symlink():
            return
        shutil.copytree(templates() / "rendered", path)
        planted.theirs |= {name, *(f"{name}/{n}" for n in os.listdir(path))}
        return
    if kind == "remove":
        if path.is_file() and not path.is_symlink():
            path.unlink()
            planted.removed.add(name)
        return
    dump = d / rundir.DUMP
    if dump.is_file() and not dump.is_symlink():  # frames: reorder or repeat, keep the size
        lines = dump.read_text().splitlines(keepends=True)
        per = int(lines[3]) + 9
        frames = [lines[i:i + per] for i in range(0, len(lines), per)]
        frames = frames[1:] + frames[:1] if name == "reorder" else [frames[0], *frames[:-1]]
        dump.write_text("".join(sum(frames, [])))


def drawn_commands(d: Path, planted: Planted) -> list[tuple[list, bool | None]]:
    """The commands run on ``d``, each with whether it must be refused (True), must succeed
    (False) or may do either (None). A command that would start a simulation is run only
    where it must be refused (no real run in this test)."""
    out: list[tuple[list, bool | None]] = [
        (["render", "mini", "--set", "drum.radius=8", "--set", "drum.width=3", "-o", d,
          "--force"], planted.foreign()),
        (["analyze", d, "--source", "averages"], None),
        (["analyze", d, "-o", d], True),  # an analysis never replaces a run directory
        (["export", d, "--vtk", "-q"], None),
        (["export", d, "--vtk", "-q", "-o", d / rundir.ANALYSIS], True)]
    if planted.run_refused():
        out += [(["run", d, "-q"], True), (["run", d, "-q", "--resume"], True)]
    if planted.foreign():  # somebody else's files inside: never replaced
        out += [(["demo", "-o", d], True), (["run", "mini", "-o", d, "--force", "-q"], True)]
    return out


DIR_OUTCOMES: collections.Counter = collections.Counter()  # (command, exit code) reached


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(base=st.sampled_from(["rendered", "synthetic"]),
       mutations=st.lists(mutation, min_size=1, max_size=4))
# the refusals every run of the test reaches, whatever is drawn
@example(base="rendered", mutations=[("file", "notes.txt")])
@example(base="rendered", mutations=[("remove", rundir.DECK)])
@example(base="rendered", mutations=[("remove", rundir.OWNED)])
@example(base="rendered", mutations=[("link", rundir.LOCK)])
@example(base="rendered", mutations=[("file", f"{rundir.META}/mine.txt")])
@example(base="rendered", mutations=[("nest", "inner")])
@example(base="synthetic", mutations=[("file", "analysis/notes.txt")])
@example(base="synthetic", mutations=[("frames", "reorder")])
@example(base="synthetic", mutations=[("link", "export"), ("file", "export/my_wall.vtu")])
def test_no_file_drumlmp_did_not_write_ever_changes(base, mutations, monkeypatch_figures):
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        outside = root / OUTSIDE
        outside.write_text("the user's file outside")
        made = root / "made"
        shutil.copytree(templates() / base, made, symlinks=True)
        planted = Planted(base)
        for kind, name in mutations:
            plant(made, kind, name, outside, planted)
        d = root / "d"
        for args, must_refuse in drawn_commands(d, planted):
            shutil.copytree(made, d, symlinks=True)  # every command on the same contents
            theirs = [outside, *(d / t for t in sorted(planted.theirs))]
            before = {p: digest(p) for p in theirs if p.is_symlink() or p.is_file()}
            listing = tree(root)
            rc, err = run_cli(*args)
            DIR_OUTCOMES[(args[0], rc)] += 1
            event(f"{args[0]} exit {rc}")  # --hypothesis-show-statistics: what was drawn
            assert rc in (0, 2), err
            assert "Traceback" not in err, err
            if must_refuse is not None:
                assert (rc == 2) == must_refuse, f"{args}: exit {rc} {err}"
            if rc == 2:
                lines = [ln for ln in err.splitlines() if ln.startswith("drumlmp: ")]
                assert len(lines) == 1, err
                assert tree(root) == listing, f"{args}: refused, but wrote something"
            for path, was in before.items():
                assert (path.exists() or path.is_symlink()) and digest(path) == was, \
                    f"{args}: {path} changed"
            for t in planted.theirs:  # the user's folders stay too
                assert (d / t).exists() or (d / t).is_symlink(), f"{args}: {t} is gone"
            shutil.rmtree(d)


def test_the_directory_property_reached_refusals_and_successes():
    """Run after the property (file order): every command was refused somewhere, and the
    ones that may succeed did somewhere (a property that never reaches a refusal, or never
    gets past one, holds vacuously)."""
    print(f"directory property: {dict(DIR_OUTCOMES)}")
    if not DIR_OUTCOMES:
        pytest.skip("the property did not run (deselected)")
    for command in ("render", "analyze", "export", "run", "demo"):
        assert DIR_OUTCOMES[(command, 2)] > 0, (command, DIR_OUTCOMES)
    for command in ("render", "analyze", "export"):
        assert DIR_OUTCOMES[(command, 0)] > 0, (command, DIR_OUTCOMES)


@pytest.fixture(scope="module")
def monkeypatch_figures():
    """No figures in the property test (the slowest part of an analysis, and nothing it
    writes decides what is replaced)."""
    from drumlmp.analysis import figures

    saved = figures.run_figures
    figures.run_figures = lambda result: {}
    yield
    figures.run_figures = saved
