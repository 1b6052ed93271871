"""Campaigns: one TOML file describing a sweep of scenes, run locally or on Slurm.

A campaign file::

    name = "omega-scan"            # optional (default: the file name without .toml)
    base = "mini"                  # preset name, or a scene TOML path relative to this file
    [set]                          # fixed overrides of the base scene
    "drum.radius" = 8.0
    [sweep]                        # axes; every combination is one state point
    "drum.omega" = [0.01, 0.02]
    "cohesion.A" = {start = 0.0, stop = 0.1, num = 3}     # linspace
    [slurm]                        # optional resources of `drumlmp submit`
    ntasks = 2
    time = "00:10:00"

State points live in ``<campaign dir>/runs/<name>/<label>-<scene hash>/`` (``--root`` moves
``<campaign dir>/runs``); ``campaign.json`` next to them lists the runs and their swept values.
Everything is validated before anything is written.
"""

from __future__ import annotations

import itertools
import math
import os
import re
import socket
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from drumlmp import rundir
from drumlmp.engines import REGISTRY
from drumlmp.errors import CampaignError, DrumlmpError, SceneError
from drumlmp.jsonfiles import write_text_atomic
from drumlmp.rundir import CampaignIndex, RunMeta, SlurmJob, check_text
from drumlmp.scene import (
    NAME_PATTERN,
    PRESETS,
    SCHEMA,
    Field,
    Scene,
    load_scene,
    parse_toml,
)

INDEX = rundir.CAMPAIGN_INDEX
LABEL_CHARS = re.compile(r"[^A-Za-z0-9_.+-]")
# State points of one campaign: each is a run directory and a Slurm array task (Slurm's
# MaxArraySize defaults to 1001; 10 000 is the most drumlmp plans, checks and lists at once)
MAX_POINTS = 10_000
MAX_TASKS = 100_000  # [slurm] nodes and ntasks
NAME_RULE = "letters, digits, '_', '.', '+', '-'"
# The campaign file's top-level keys; name defaults to the file's stem
TOP: dict[str, Field] = {
    "name": Field(None, str, "campaign name (default: the file name without .toml)",
                  pattern=NAME_PATTERN, optional=True,
                  expect=f"is not allowed ({NAME_RULE}, at most 64)"),
    "base": Field(None, str, "preset name or scene file (relative to the campaign file)",
                  pattern=re.compile(r".+", re.DOTALL)),
    "set": Field({}, dict, "fixed overrides of the base scene"),
    "sweep": Field({}, dict, "axes: a list of values or {start, stop, num}"),
    "slurm": Field({}, dict, "resources of drumlmp submit"),
    "warm_start": Field(None, str, "a finished run directory of the same drum (relative to the "
                        "campaign file) whose last frame every state point starts from "
                        "(drumlmp.warmstart)", pattern=re.compile(r".+", re.DOTALL),
                        optional=True),
}
COLLECT = "collect.csv"  # collect's table in runs/<name>/ (other -o files: campaign.json)
TOP_KEYS = tuple(TOP)
# [slurm]: what reaches a job script, each string matched whole (fullmatch)
SLURM: dict[str, Field] = {
    "nodes": Field(None, int, "nodes per task", lo=1, hi=MAX_TASKS, optional=True,
                   expect=f"a whole number from 1 to {MAX_TASKS}"),
    "ntasks": Field(None, int, "MPI ranks per task", lo=1, hi=MAX_TASKS, optional=True,
                    expect=f"a whole number from 1 to {MAX_TASKS}"),
    "time": Field(None, str, "time limit per task", pattern=re.compile(
        r"([0-9]+-)?[0-9]{1,3}(:[0-9]{2}){0,2}"), optional=True,  # ASCII digits, as sbatch
        expect="expected [D-]HH:MM:SS"),
    "partition": Field(None, str, "Slurm partition", pattern=NAME_PATTERN, optional=True,
                       expect=f"not a valid name ({NAME_RULE})"),
    "account": Field(None, str, "Slurm account", pattern=NAME_PATTERN, optional=True,
                     expect=f"not a valid name ({NAME_RULE})"),
    "modules": Field([], list, "environment modules to load", pattern=re.compile(
        r"[A-Za-z0-9][A-Za-z0-9_.+/-]{0,127}"), expect="a module name", example='"gcc/12"'),
    "setup": Field([], list, "environment lines NAME=value (value shell-quoted)",
                   pattern=re.compile(r"([A-Za-z_][A-Za-z0-9_]{0,63})=([^\x00-\x1f\x7f]*)"),
                   expect="NAME=value (no control characters)",
                   example='"OMP_NUM_THREADS=1"'),
    "launcher": Field("srun", str, "srun --mpi=pmi2, or the mpich wheel's mpirun",
                      choices=("srun", "mpirun"), expect="srun or mpirun"),
}
SLURM_KEYS = tuple(SLURM)


@dataclass
class StatePoint:
    """One run of a campaign: its label, swept values, resolved scene, scene hash and run
    directory."""

    label: str
    values: dict[str, Any]  # swept field -> value
    scene: Scene
    hash: str
    run_dir: Path


@dataclass
class Campaign:
    """A loaded, checked campaign file (base scene, fixed overrides, axes, [slurm] table);
    its runs live in ``root/name``."""

    name: str
    path: Path
    base: str
    fixed: dict[str, Any]
    axes: list[tuple[str, list[Any]]]
    slurm: dict[str, Any] = field(default_factory=dict)
    root: Path = Path("runs")
    warm_start: Path | None = None  # the run every state point starts from (drumlmp.warmstart)

    @property
    def dir(self) -> Path:
        return self.root / self.name

    @property
    def fields(self) -> list[str]:
        return [name for name, _ in self.axes]


class Scheduler(Protocol):
    """What a campaign needs of a batch system (drumlmp.slurm is one)."""

    def render_job(self, name: str, runs: Sequence[Path], resources: Mapping[str, Any],
                   log_dir: Path, np: int | None = None) -> str: ...

    def sbatch(self, script: Path, cwd: Path) -> str: ...


# --- loading ---------------------------------------------------------------------------------

def _check_field_name(where: str, key: str) -> None:
    if not isinstance(key, str) or key.count(".") != 1:
        raise CampaignError(f"{where}: {key!r} is not a scene field (expected section.field, "
                            "e.g. drum.omega)")
    section, name = key.split(".")
    if section not in SCHEMA or name not in SCHEMA[section]:
        raise CampaignError(f"{where}: unknown scene field {key}")


def _axis_values(where: str, key: str, spec: Any) -> list[Any]:
    if isinstance(spec, list):
        values = list(spec)
    elif isinstance(spec, dict):
        extra = set(spec) - {"start", "stop", "num"}
        if extra or not {"start", "stop", "num"} <= set(spec):
            raise CampaignError(f"{where} {key}: a grid is {{start = ..., stop = ..., num = ...}}"
                                f" (got keys {', '.join(sorted(spec))})")
        start, stop, num = spec["start"], spec["stop"], spec["num"]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                   for v in (start, stop)) or not isinstance(num, int) or isinstance(num, bool):
            raise CampaignError(f"{where} {key}: start and stop must be numbers, num a whole "
                                "number")
        if not 0 <= num <= MAX_POINTS:
            raise CampaignError(f"{where} {key}: num = {num} is out of range (allowed: 0 to "
                                f"{MAX_POINTS})")
        if num == 1:
            values = [float(start)]
        else:
            values = [float(start) + (float(stop) - float(start)) * i / (num - 1)
                      for i in range(num)]
            values = [float(f"{v:.12g}") for v in values]  # 0.30000000000000004 -> 0.3
    else:
        raise CampaignError(f"{where} {key}: expected a list of values or "
                            "{start, stop, num}")
    if not values:
        raise CampaignError(f"{where} {key}: the axis is empty")
    if len(set(map(repr, values))) != len(values):
        raise CampaignError(f"{where} {key}: repeated values {values}")
    return values


def check_resources(slurm: dict, where: str) -> None:
    """Check a campaign's [slurm] table against SLURM (``where`` names the file)."""
    unknown = set(slurm) - set(SLURM)
    if unknown:
        raise DrumlmpError(f"{where} [slurm]: unknown key(s) {', '.join(sorted(unknown))} "
                           f"(known: {', '.join(SLURM)})")
    for key, spec in SLURM.items():
        if key not in slurm:
            continue
        value = slurm[key]
        if spec.kind is not list:
            if not spec.accepts(value):
                raise DrumlmpError(f"{where} [slurm] {key} = {value!r}: {spec.expect}")
            continue
        if not isinstance(value, list):
            raise DrumlmpError(f"{where} [slurm] {key} = {value!r}: expected a list of "
                               f"strings, e.g. {key} = [{spec.example}]")
        for line in value:
            if not spec.accepts_item(line):
                raise DrumlmpError(f"{where} [slurm] {key}: {line!r} is not {spec.expect}")


def load_campaign(path: str | Path, root: str | Path | None = None) -> Campaign:
    """Read and check a campaign file (or a campaign's runs/<name> folder): top-level keys,
    [set], [sweep] and [slurm]. ``root``: the folder holding runs/<name> (default: <campaign
    dir>/runs). Raises CampaignError (one line) on the first problem; writes nothing."""
    path = Path(check_text(path, "campaign"))
    if path.is_dir() and (path / INDEX).exists():  # a campaign's run folder: use its file
        path = Path(CampaignIndex.load(path).campaign_file)
    if not path.is_file():
        raise CampaignError(f"campaign {path}: no such file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise CampaignError(f"campaign {path}: not valid TOML ({exc})") from None
    raw = parse_toml(text, f"campaign {path}", CampaignError)
    where = f"campaign {path}"
    unknown = set(raw) - set(TOP_KEYS)
    if unknown:
        raise CampaignError(f"{where}: unknown key(s) {', '.join(sorted(unknown))} "
                            f"(known: {', '.join(TOP_KEYS)})")
    name = raw.get("name", path.stem)
    if name is None or not TOP["name"].accepts(name):
        raise CampaignError(f"{where}: name = {name!r} {TOP['name'].expect}")
    base = raw.get("base")
    if not TOP["base"].accepts(base):
        raise CampaignError(f"{where}: base must be a preset name ({', '.join(PRESETS)}) or a "
                            "scene file")
    check_text(base, f"{where}: base")  # it reaches every state point's scene.toml
    if base not in PRESETS or (path.parent / base).exists():
        base_path = path.parent / base
        if not base_path.is_file():
            raise CampaignError(f"{where}: base = {base!r} is neither a preset "
                                f"({', '.join(PRESETS)}) nor a file next to the campaign")
        base = str(base_path.resolve())
    fixed = raw.get("set", {})
    sweep = raw.get("sweep", {})
    slurm = raw.get("slurm", {})
    for key, table in (("set", fixed), ("sweep", sweep), ("slurm", slurm)):
        if not TOP[key].accepts(table):
            raise CampaignError(f"{where}: [{key}] must be a table")
    for key in fixed:
        _check_field_name(f"{where} [set]", key)
    axes = []
    for key, spec in sweep.items():
        _check_field_name(f"{where} [sweep]", key)
        if key in fixed:
            raise CampaignError(f"{where}: {key} is both in [set] and in [sweep]")
        axes.append((key, _axis_values(f"{where} [sweep]", key, spec)))
    n_points = math.prod(len(values) for _, values in axes)
    if n_points > MAX_POINTS:
        raise CampaignError(f"{where}: {n_points:.3g} state points ("
                            f"{' x '.join(str(len(v)) for _, v in axes)}) is more than a "
                            f"campaign may have (at most {MAX_POINTS}); split it")
    if slurm:
        check_resources(slurm, where)
    # absolute: the job script's #SBATCH --output is read by sbatch in the campaign folder
    root = Path(root).absolute() if root is not None else path.parent.absolute() / "runs"
    # the campaign's paths reach its job script and its runs' decks' directories
    check_text(path.absolute(), "campaign file")
    check_text(root.absolute(), "--root")
    warm = raw.get("warm_start")
    if warm is not None:
        if not TOP["warm_start"].accepts(warm):
            raise CampaignError(f"{where}: warm_start must be the path of a run directory")
        check_text(warm, f"{where}: warm_start")
        warm = (path.parent / warm).absolute()
        if not (warm / rundir.DECK).is_file():
            raise CampaignError(f"{where}: warm_start = {str(warm)!r} is not a run directory")
    return Campaign(name, path.absolute(), base, dict(fixed), axes, dict(slurm), root, warm)


# --- state points ----------------------------------------------------------------------------

def _short_names(fields: list[str]) -> dict[str, str]:
    last = [f.split(".")[1] for f in fields]
    return {f: (s if last.count(s) == 1 else f.replace(".", "_")) for f, s in zip(fields, last)}


def format_value(value: Any) -> str:
    """A swept value as run labels show it (floats with 6 significant digits)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def label_of(values: dict[str, Any], short: dict[str, str]) -> str:
    """The run label of a state point: short field names and values, e.g.
    ``omega0.01-A0.02`` ("base" without axes), at most 120 characters."""
    if not values:
        return "base"
    text = "-".join(f"{short[k]}{format_value(v)}" for k, v in values.items())
    return LABEL_CHARS.sub("_", text)[:120]


def state_points(campaign: Campaign) -> list[StatePoint]:
    """Every state point, resolved and validated (raises on the first bad one, naming it)."""
    from drumlmp.render import scene_hash

    short = _short_names(campaign.fields)
    combos = itertools.product(*(values for _, values in campaign.axes))
    points, seen = [], {}
    for combo in combos:
        values = dict(zip(campaign.fields, combo, strict=True))
        label = label_of(values, short)
        try:
            scene = load_scene(campaign.base, {**campaign.fixed, **values})
            REGISTRY["lammps"].check_scene(scene)  # the rules its deck adds (whole steps, ...)
        except SceneError as exc:
            raise CampaignError(f"campaign {campaign.name}: state point {label}: {exc}"
                                ) from None
        h = scene_hash(scene)
        if h in seen:
            raise CampaignError(f"campaign {campaign.name}: state points {seen[h]} and {label} "
                                "are the same scene")
        seen[h] = label
        points.append(StatePoint(label, values, scene, h, campaign.dir / f"{label}-{h}"))
    return points


def read_index(campaign: Campaign) -> dict:
    """campaign.json as a dict ({} before the first sweep); a damaged one is named."""
    index = CampaignIndex.load_if_exists(campaign.dir)
    return index.to_dict() if index is not None else {}


def write_index(campaign: Campaign, points: list[StatePoint], extra: dict | None = None
                ) -> Path:
    """Write campaign.json (the runs and their swept values; ``extra`` adds or replaces keys,
    e.g. slurm_jobs). Returns its path."""
    old = read_index(campaign)
    index = {
        "name": campaign.name,
        "campaign_file": str(campaign.path),
        "base": campaign.base,
        "set": campaign.fixed,
        "sweep": {k: v for k, v in campaign.axes},
        "runs": [{"label": p.label, "hash": p.hash, "dir": p.run_dir.name, "values": p.values}
                 for p in points],
        "slurm_jobs": old.get("slurm_jobs", []),
    }
    index.update(extra or {})
    campaign.dir.mkdir(parents=True, exist_ok=True)
    return CampaignIndex.from_dict(index).save(campaign.dir)


def sweep(campaign: Campaign) -> tuple[list[StatePoint], list[StatePoint]]:
    """Create the run directory of every state point that has none. Returns (all, created)."""
    from drumlmp.render import ensure_plugin_for, render

    points = state_points(campaign)  # everything validated before anything is written
    ensure_plugin_for(*(p.scene for p in points))
    created = []
    for p in points:
        if not (p.run_dir / rundir.SCENE).exists():
            # a leftover without scene.toml is replaced only when drumlmp made it
            render(p.scene, p.run_dir, overwrite=True, warm_start=campaign.warm_start)
            created.append(p)
    write_index(campaign, points)
    return points, created


# --- status ----------------------------------------------------------------------------------

def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def run_status(run_dir: Path, queue: dict[str, str] | None = None) -> dict[str, Any]:
    """Status of one run from its files: pending, queued, running, done, failed, stale."""
    run_dir = Path(run_dir)
    info: dict[str, Any] = {"status": "pending",
                            "analysed": (run_dir / rundir.SUMMARY).exists()}
    job = SlurmJob.load_if_exists(run_dir)
    job_state = None
    if job and queue is not None:
        job_state = queue.get(job.job_id)
        info["job_id"] = job.job_id
        if job_state:
            info["slurm_state"] = job_state
    if not run_dir.exists():
        info["status"] = "missing"
        return info
    meta = RunMeta.load_if_exists(run_dir)
    if meta is not None:
        info.update(status=meta.status, wall_time=meta.wall_time)
        if meta.status == "failed":
            info["error"] = meta.error
        if meta.status == "running":
            holder = rundir.lock_holder(run_dir)
            if meta.slurm_job_id and queue is not None:
                if str(meta.slurm_job_id) not in queue:
                    info["status"] = "stale"
            elif holder is None and meta.host == socket.gethostname() and (
                    (run_dir / rundir.LOCK).exists()  # held once, by a process now gone
                    or meta.pid is None or not _pid_alive(meta.pid)):
                info["status"] = "stale"
            if info["status"] == "stale":
                info["error"] = "its process is gone (killed?): drumlmp run RUNDIR --resume"
    elif job_state is not None:
        info["status"] = "queued" if job_state in ("PENDING", "CONFIGURING") else "running"
    elif job is not None and queue is not None:
        info["status"] = "lost"  # submitted, never started, no longer queued (cancelled?)
        info["error"] = "its Slurm job is gone before it started: submit again"
    return info


def campaign_status(campaign: Campaign,
                    queue_states: Callable[[], dict[str, str] | None] | None = None
                    ) -> list[dict[str, Any]]:
    """One row per state point (:func:`run_status`). ``queue_states`` (e.g.
    drumlmp.slurm.squeue_states) is asked once the campaign has submitted jobs."""
    points = state_points(campaign)
    queue = None
    if queue_states is not None and read_index(campaign).get("slurm_jobs"):
        queue = queue_states()
    rows = []
    for p in points:
        row = {"label": p.label, "dir": str(p.run_dir), **run_status(p.run_dir, queue)}
        rows.append(row)
    return rows


# --- local runs ------------------------------------------------------------------------------

def analyze(run_dir: Path) -> str:
    """Analyse a finished run if the analysis package is there: 'done', 'absent' or an error."""
    try:
        try:
            from drumlmp.analysis import analyze_run
        except ImportError:
            from drumlmp.analysis.pipeline import analyze_run
    except ImportError:
        return "absent"
    try:
        analyze_run(Path(run_dir))
    except Exception as exc:  # analysis failing must not fail the run
        return f"failed: {' '.join(str(exc).split())[:300]}"
    return "done"


def _run_one(run_dir: Path, np: int, resume: bool) -> tuple[Path, int, str]:
    cmd = [sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q", "--np", str(np)]
    if resume:
        cmd.append("--resume")
    proc = subprocess.run(cmd, capture_output=True, text=True)
    message = (proc.stderr.strip().splitlines() or [""])[-1]
    if proc.returncode == 0:
        message = analyze(run_dir)
    return run_dir, proc.returncode, message


def run_pending(campaign: Campaign, jobs: int = 1, np: int = 1, *, retry: bool = False,
                echo=print) -> list[tuple[Path, int, str]]:
    """Run every pending run (and stale/failed ones with ``retry``), ``jobs`` at a time."""
    if jobs < 1 or np < 1:
        raise CampaignError("--jobs and --np must be at least 1")
    rows = campaign_status(campaign)
    todo = [(Path(r["dir"]), r["status"] != "pending") for r in rows
            if r["status"] == "pending" or (retry and r["status"] in ("failed", "stale"))]
    results = []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_run_one, d, np, resume) for d, resume in todo]
        for fut in futures:
            run_dir, rc, message = fut.result()
            echo(f"{run_dir.name}: {'done' if rc == 0 else 'failed'}"
                 + (f" (analysis {message})" if rc == 0 else f": {message}"))
            results.append((run_dir, rc, message))
    return results


# --- collect ---------------------------------------------------------------------------------

def collect(campaign: Campaign, out: Path | None = None):
    """One CSV row per run: label, swept values, status, and the analysis summary scalars."""
    import pandas as pd

    default = campaign.dir / COLLECT
    out = Path(out) if out is not None else default
    check_text(out, "collect -o")
    rundir.refuse_symlink(out)
    if out.is_dir() or (out.exists() and not out.is_file()):
        raise CampaignError(f"collect -o {out}: is a directory (or not a regular file); give "
                            "the CSV file to write")
    collected = read_index(campaign).get("collected", [])
    where = str(out.absolute())
    if out.exists() and out.absolute() != default.absolute() and where not in collected:
        raise CampaignError(f"collect -o {out}: exists and is not a table drumlmp collect "
                            f"wrote (those are listed in {rundir.CAMPAIGN_INDEX}); not "
                            "overwritten: choose another -o")
    points = state_points(campaign)
    rows = []
    for p in points:
        row: dict[str, Any] = {"label": p.label, **p.values,
                               "status": run_status(p.run_dir)["status"], "dir": str(p.run_dir)}
        data = rundir.read_summary(p.run_dir)
        if data is not None:
            for key, value in data.items():
                if isinstance(value, (int, float, str, bool)) or value is None:
                    row.setdefault(key, value)
                elif isinstance(value, list) and len(value) <= 4 and all(
                        isinstance(v, (int, float)) for v in value):
                    for i, v in enumerate(value):
                        row.setdefault(f"{key}_{i}", v)
        rows.append(row)
    table = pd.DataFrame(rows)
    out.parent.mkdir(parents=True, exist_ok=True)
    if where not in collected and out.absolute() != default.absolute():
        write_index(campaign, points, {"collected": [*collected, where]})  # before it exists
    write_text_atomic(out, table.to_csv(index=False))
    return table, out


# --- batch submission ----------------------------------------------------------------------

def job_script(campaign: Campaign) -> Path:
    """Where ``submit`` writes the job script (runs/<name>/slurm/job.sh); refused when it or
    its folder is a symbolic link."""
    folder = rundir.refuse_symlink(campaign.dir / "slurm")
    return rundir.refuse_symlink(folder / "job.sh")


def check_submit(campaign: Campaign, scheduler: Scheduler, np: int | None = None) -> None:
    """Everything ``submit`` could refuse, checked before ``sweep`` writes a run directory or
    campaign.json: the job script's place, every run's state files (run.json, slurm.json)
    and the script of every state point."""
    script = job_script(campaign)
    points = state_points(campaign)
    for p in points:
        run_status(p.run_dir)
    scheduler.render_job(campaign.name, [p.run_dir.absolute() for p in points],
                         campaign.slurm, script.parent, np)


def submit(campaign: Campaign, points: list[StatePoint], scheduler: Scheduler, *,
           dry_run: bool = False, np: int | None = None) -> str:
    """Submit every run not done yet as one job array of ``scheduler``; record each task in
    its run directory (slurm.json) and the array in campaign.json. Returns what was done, or
    the script's path with ``dry_run``."""
    todo = [p for p in points if run_status(p.run_dir)["status"] not in ("done",)]
    if not todo:
        return f"{campaign.dir}: every run is done, nothing to submit"
    script = job_script(campaign)
    folder = script.parent
    text = scheduler.render_job(campaign.name, [p.run_dir.absolute() for p in todo],
                                campaign.slurm, folder, np)
    folder.mkdir(parents=True, exist_ok=True)
    # a new file in its place, executable before it is renamed there: never through a link
    write_text_atomic(script, text, mode=0o755)
    if dry_run:
        return str(script)
    job_id = scheduler.sbatch(script, campaign.dir)
    for i, p in enumerate(todo):
        SlurmJob(job_id=f"{job_id}_{i}", array_job=job_id, script=str(script)).save(p.run_dir)
    jobs = read_index(campaign).get("slurm_jobs", []) + [job_id]
    write_index(campaign, points, {"slurm_jobs": jobs})
    return f"{campaign.dir}: submitted job array {job_id} ({len(todo)} runs)"


# --- python -m drumlmp.campaign (the job script's analysis step) -----------------------------

def _main(argv: list[str]) -> int:
    """``python -m drumlmp.campaign analyze RUNDIR``: analyse if the analysis is installed."""
    if len(argv) == 2 and argv[0] == "analyze":
        result = analyze(Path(argv[1]))
        print(f"{argv[1]}: analysis {result}")
        return 0 if result in ("done", "absent") else 1
    print("usage: python -m drumlmp.campaign analyze RUNDIR", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
