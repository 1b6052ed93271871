"""Slurm, as a scheduler adapter: render a job-array script, submit it, read the queue.

It knows no campaign (drumlmp.campaign decides what to submit and records it; the campaign
file's [slurm] table is checked where the file is loaded). What it is given still reaches a
shell script, so it is checked again here: the job name must be a name, every path is refused
if it holds a control character (:func:`drumlmp.rundir.check_text`; a newline would end a
``#SBATCH`` line and start a command) and quoted with shlex, and setup values are
shell-quoted. Each task holds its run directory's lock (``flock`` on the same
``.drumlmp.lock`` that ``drumlmp run`` takes), so two tasks, or a task and a local run, never
run one directory at once.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from drumlmp import rundir
from drumlmp.errors import DrumlmpError
from drumlmp.rundir import check_text
from drumlmp.scene import is_name

MAX_TASKS = 100_000  # MPI ranks of one task, as [slurm] ntasks


def _sbatch_path(folder: Path | str) -> str:
    """The log folder as an ``#SBATCH`` line takes it: sbatch reads those lines itself (no
    shell), so a path that would need quoting is given relative to the job's working
    directory, the campaign folder where ``drumlmp submit`` runs sbatch."""
    text = check_text(str(folder), "campaign folder")
    return text if shlex.quote(text) == text else "slurm"


def render_job(name: str, runs: Sequence[Path], resources: Mapping[str, Any],
               log_dir: Path, np: int | None = None) -> str:
    """The job-array script: task i runs (or resumes) ``runs[i]``, then analyses it.

    ``resources``: a checked [slurm] table (nodes, ntasks, time, partition, account, modules,
    setup as NAME=value lines, launcher); ``log_dir``: where the tasks' output files go;
    ``np``: MPI ranks per task (default ``resources["ntasks"]``, else 1).
    """
    from drumlmp import __version__
    from drumlmp.deck import templates
    from drumlmp.lammps_env import mpirun_path

    s = resources
    setup = []
    for line in s.get("setup", []):
        key, value = line.split("=", 1)  # a NAME holds no '='
        setup.append(f"{key}={shlex.quote(value)}")
    launcher = s.get("launcher", "srun")

    def path(value, what: str) -> str:  # every path: no control characters, shell-quoted
        return shlex.quote(check_text(str(value), what))

    if not is_name(name):
        raise DrumlmpError(f"campaign name {name!r}: not a valid name")
    ntasks = np or s.get("ntasks", 1)
    if isinstance(ntasks, bool) or not isinstance(ntasks, int) or not 1 <= ntasks <= MAX_TASKS:
        raise DrumlmpError(f"--np {ntasks!r}: a whole number from 1 to {MAX_TASKS}")
    return templates().get_template("slurm/job.sh.j2").render(
        version=__version__, name=name, job_name=f"drumlmp-{name}",
        n_runs=len(runs), last_task=len(runs) - 1, log_dir=_sbatch_path(log_dir),
        nodes=s.get("nodes"), ntasks=ntasks, time=s.get("time"),
        partition=s.get("partition"), account=s.get("account"),
        modules=s.get("modules", []), setup=setup, python=path(sys.executable, "python"),
        runs=[path(r, "run directory") for r in runs], launcher=launcher,
        mpirun=path(mpirun_path(), "mpirun") if launcher == "mpirun" else "",
        lock=rundir.LOCK)


def check_available() -> None:
    """Refuse (one line) when there is no sbatch on PATH: said before a submission writes
    any run directory or job script."""
    if shutil.which("sbatch") is None:
        raise DrumlmpError("sbatch not found: is Slurm installed here? (--dry-run writes the "
                           "job script without submitting it)")


def sbatch(script: Path, cwd: Path) -> str:
    """Submit ``script`` from ``cwd``; returns the job id (sbatch's refusal: one line)."""
    check_available()
    proc = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True, text=True,
                          cwd=cwd)
    if proc.returncode != 0:
        lines = [ln.strip() for ln in proc.stderr.splitlines() if ln.strip()]
        raise DrumlmpError(f"sbatch rejected the job: {lines[-1] if lines else proc.returncode}")
    return proc.stdout.strip().split(";")[0]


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
