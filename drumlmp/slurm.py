"""`drumlmp submit`: a campaign as one Slurm job array (templates/slurm/job.sh.j2).

Nothing from the campaign file reaches the script unchecked: partition, account and module
names must match a strict pattern, setup lines must be NAME=value (value shell-quoted), paths
are quoted with shlex.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys

from drumlmp.errors import DrumlmpError

SLURM_KEYS = ("nodes", "ntasks", "time", "partition", "account", "modules", "setup", "launcher")
WORD = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$")
MODULE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+/-]{0,127}$")
TIME = re.compile(r"^(\d+-)?\d{1,3}(:\d{2}){0,2}$")
ENV = re.compile(r"^([A-Za-z_][A-Za-z0-9_]{0,63})=(.*)$", re.S)


def check_resources(slurm: dict, where: str) -> None:
    unknown = set(slurm) - set(SLURM_KEYS)
    if unknown:
        raise DrumlmpError(f"{where} [slurm]: unknown key(s) {', '.join(sorted(unknown))} "
                           f"(known: {', '.join(SLURM_KEYS)})")
    for key in ("nodes", "ntasks"):
        if key in slurm and (not isinstance(slurm[key], int) or isinstance(slurm[key], bool)
                             or not 1 <= slurm[key] <= 100000):
            raise DrumlmpError(f"{where} [slurm] {key} = {slurm[key]!r}: a whole number >= 1")
    if "time" in slurm and not (isinstance(slurm["time"], str) and TIME.match(slurm["time"])):
        raise DrumlmpError(f"{where} [slurm] time = {slurm['time']!r}: expected [D-]HH:MM:SS")
    for key in ("partition", "account"):
        if key in slurm and not (isinstance(slurm[key], str) and WORD.match(slurm[key])):
            raise DrumlmpError(f"{where} [slurm] {key} = {slurm[key]!r}: not a valid name "
                               "(letters, digits, '_', '.', '+', '-')")
    for module in slurm.get("modules", []):
        if not (isinstance(module, str) and MODULE.match(module)):
            raise DrumlmpError(f"{where} [slurm] modules: {module!r} is not a module name")
    for line in slurm.get("setup", []):
        if not (isinstance(line, str) and ENV.match(line) and "\n" not in line):
            raise DrumlmpError(f"{where} [slurm] setup: {line!r} is not NAME=value")
    if slurm.get("launcher", "srun") not in ("srun", "mpirun"):
        raise DrumlmpError(f"{where} [slurm] launcher = {slurm['launcher']!r}: srun or mpirun")


def render_job(campaign, points, np: int | None = None) -> str:
    from drumlmp import __version__
    from drumlmp.lammps_env import mpirun_path
    from drumlmp.render import _environment

    s = campaign.slurm
    setup = []
    for line in s.get("setup", []):
        name, value = ENV.match(line).groups()
        setup.append(f"{name}={shlex.quote(value)}")
    launcher = s.get("launcher", "srun")
    return _environment().get_template("slurm/job.sh.j2").render(
        version=__version__, name=campaign.name, job_name=f"drumlmp-{campaign.name}",
        n_runs=len(points), log_dir=shlex.quote(str(campaign.dir / "slurm")),
        nodes=s.get("nodes"), ntasks=np or s.get("ntasks", 1), time=s.get("time"),
        partition=s.get("partition"), account=s.get("account"),
        modules=s.get("modules", []), setup=setup, python=shlex.quote(sys.executable),
        runs=[shlex.quote(str(p.run_dir.absolute())) for p in points], launcher=launcher,
        mpirun=shlex.quote(str(mpirun_path())) if launcher == "mpirun" else "")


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
        (p.run_dir / "slurm.json").write_text(json.dumps(
            {"job_id": f"{job_id}_{i}", "array_job": job_id, "script": str(script)}) + "\n")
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



