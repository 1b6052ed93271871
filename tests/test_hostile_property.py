"""Property-based hostile input (hypothesis): every scene field, and the campaign's name and
[slurm] table, drawn in range, out of range, of the wrong type, and as injection attempts.

Whatever is drawn, ``drumlmp render`` / ``drumlmp submit --dry-run`` either exit 0 and write a
deck / a job script in which no drawn string is a command, or exit 2 with one line and write
nothing.
"""

from __future__ import annotations

import json
import math
import shlex
import subprocess
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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
