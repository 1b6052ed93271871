"""`drumlmp submit`: a campaign as one Slurm job array (templates/slurm/job.sh.j2).

Nothing from the campaign file reaches the script unchecked: partition, account and module
names must match a strict pattern as a whole (``fullmatch``), setup lines must be NAME=value
(value shell-quoted), and every path and name is refused if it holds a control character
(:func:`drumlmp.rundir.check_text`; a newline would end a ``#SBATCH`` line and start a command)
and quoted with shlex. Each task holds its run directory's lock (``flock`` on the same
``.drumlmp.lock`` that ``drumlmp run`` takes), so two tasks, or a task and a local run, never
run one directory at once.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys

from drumlmp import rundir
from drumlmp.errors import DrumlmpError
from drumlmp.rundir import SlurmJob, check_text

SLURM_KEYS = ("nodes", "ntasks", "time", "partition", "account", "modules", "setup", "launcher")
WORD = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}")
MODULE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+/-]{0,127}")
TIME = re.compile(r"(\d+-)?\d{1,3}(:\d{2}){0,2}")
ENV = re.compile(r"([A-Za-z_][A-Za-z0-9_]{0,63})=([^\x00-\x1f\x7f]*)")
MAX_TASKS = 100_000


def _whole(pattern: re.Pattern, value: object) -> bool:
    return isinstance(value, str) and pattern.fullmatch(value) is not None


def check_resources(slurm: dict, where: str) -> None:
    unknown = set(slurm) - set(SLURM_KEYS)
    if unknown:
        raise DrumlmpError(f"{where} [slurm]: unknown key(s) {', '.join(sorted(unknown))} "
                           f"(known: {', '.join(SLURM_KEYS)})")
    for key in ("nodes", "ntasks"):
        if key in slurm and (not isinstance(slurm[key], int) or isinstance(slurm[key], bool)
                             or not 1 <= slurm[key] <= MAX_TASKS):
            raise DrumlmpError(f"{where} [slurm] {key} = {slurm[key]!r}: a whole number from 1 "
                               f"to {MAX_TASKS}")
    if "time" in slurm and not _whole(TIME, slurm["time"]):
        raise DrumlmpError(f"{where} [slurm] time = {slurm['time']!r}: expected [D-]HH:MM:SS")
    for key in ("partition", "account"):
        if key in slurm and not _whole(WORD, slurm[key]):
            raise DrumlmpError(f"{where} [slurm] {key} = {slurm[key]!r}: not a valid name "
                               "(letters, digits, '_', '.', '+', '-')")
    for key, pattern, what, example in (
            ("modules", MODULE, "a module name", '"gcc/12"'),
            ("setup", ENV, "NAME=value (no control characters)", '"OMP_NUM_THREADS=1"')):
        lines = slurm.get(key, [])
        if not isinstance(lines, list):
            raise DrumlmpError(f"{where} [slurm] {key} = {lines!r}: expected a list of "
                               f"strings, e.g. {key} = [{example}]")
        for line in lines:
            if not _whole(pattern, line):
                raise DrumlmpError(f"{where} [slurm] {key}: {line!r} is not {what}")
    if slurm.get("launcher", "srun") not in ("srun", "mpirun"):
        raise DrumlmpError(f"{where} [slurm] launcher = {slurm['launcher']!r}: srun or mpirun")


def _sbatch_path(folder) -> str:
    """The log folder as an ``#SBATCH`` line takes it: sbatch reads those lines itself (no
    shell), so a path that would need quoting is given relative to the job's working
    directory, the campaign folder where ``drumlmp submit`` runs sbatch."""
    text = check_text(str(folder), "campaign folder")
    return text if shlex.quote(text) == text else "slurm"


def render_job(campaign, points, np: int | None = None) -> str:
    from drumlmp import __version__
    from drumlmp.lammps_env import mpirun_path
    from drumlmp.render import _environment

    s = campaign.slurm
    setup = []
    for line in s.get("setup", []):
        name, value = ENV.fullmatch(line).groups()
        setup.append(f"{name}={shlex.quote(value)}")
    launcher = s.get("launcher", "srun")

    def path(value, what: str) -> str:  # every path: no control characters, shell-quoted
        return shlex.quote(check_text(str(value), what))

    if not _whole(WORD, campaign.name):
        raise DrumlmpError(f"campaign name {campaign.name!r}: not a valid name")
    ntasks = np or s.get("ntasks", 1)
    if isinstance(ntasks, bool) or not isinstance(ntasks, int) or not 1 <= ntasks <= MAX_TASKS:
        raise DrumlmpError(f"--np {ntasks!r}: a whole number from 1 to {MAX_TASKS}")
    return _environment().get_template("slurm/job.sh.j2").render(
        version=__version__, name=campaign.name, job_name=f"drumlmp-{campaign.name}",
        n_runs=len(points), log_dir=_sbatch_path(campaign.dir / "slurm"),
        nodes=s.get("nodes"), ntasks=ntasks, time=s.get("time"),
        partition=s.get("partition"), account=s.get("account"),
        modules=s.get("modules", []), setup=setup, python=path(sys.executable, "python"),
        runs=[path(p.run_dir.absolute(), "run directory") for p in points], launcher=launcher,
        mpirun=path(mpirun_path(), "mpirun") if launcher == "mpirun" else "",
        lock=rundir.LOCK)


def submit(campaign, points, *, dry_run: bool = False, np: int | None = None) -> str:
    from drumlmp.campaign import read_index, run_status, write_index

    todo = [p for p in points if run_status(p.run_dir)["status"] not in ("done",)]
    if not todo:
        return f"{campaign.dir}: every run is done, nothing to submit"
    folder = campaign.dir / "slurm"
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "job.sh"
    script.write_text(render_job(campaign, todo, np), encoding="utf-8")
    script.chmod(0o755)
    if dry_run:
        return str(script)
    if shutil.which("sbatch") is None:
        raise DrumlmpError("sbatch not found: is Slurm installed here?")
    proc = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True, text=True,
                          cwd=campaign.dir)
    if proc.returncode != 0:
        lines = [ln.strip() for ln in proc.stderr.splitlines() if ln.strip()]
        raise DrumlmpError(f"sbatch rejected the job: {lines[-1] if lines else proc.returncode}")
    job_id = proc.stdout.strip().split(";")[0]
    for i, p in enumerate(todo):
        SlurmJob(job_id=f"{job_id}_{i}", array_job=job_id, script=str(script)).save(p.run_dir)
    jobs = read_index(campaign).get("slurm_jobs", []) + [job_id]
    write_index(campaign, points, {"slurm_jobs": jobs})
    return f"{campaign.dir}: submitted job array {job_id} ({len(todo)} runs)"


def squeue_states() -> dict[str, str] | None:
    """{'123_0': 'RUNNING', ...} for this user's jobs, or None without squeue."""
    if shutil.which("squeue") is None:
        return None
    proc = subprocess.run(["squeue", "-h", "-r", "-o", "%i %T", "-u", str(os.getuid())],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        return None
    states = {}
    for line in proc.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2:
            states[parts[0]] = parts[1]
    return states



