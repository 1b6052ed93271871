"""Run campaigns one after another on one core and keep every finished state point.

    python benchmarks/campaign_queue.py [--keep DIR] [--order A,B,...] [--wait-pid PID]
                                        CAMPAIGN.toml [CAMPAIGN.toml ...]

For each campaign: ``drumlmp sweep`` renders its run directories (nothing twice), then each
pending run is run on one core (``drumlmp run DIR -q``, resumed when a checkpoint exists),
analysed (``drumlmp analyze``), and its small tables are copied at once into
``runs/results/campaign_runs/<campaign>/<run>/`` (or ``DIR/<campaign>/<run>/``: a queue run
from a separate checkout, so that edits of the working tree do not reach its runs, keeps
into the tree it commits from) (summary.json, the profiles, the per-frame
series, the steady-state record, scene.toml, run.json, and cpu_time.json with the CPU seconds
of the run), so that a campaign spanning machines keeps what it finished: commit that folder
as runs finish. A run already copied is skipped. Two queues may run side by side (one core
each) on different campaigns. ``--order``: run first the run directories whose name holds
A, then B, ... (the rest after them, by name); ``--wait-pid``: start when that process has
ended (a run left by an earlier queue). A run whose run.json says done is analysed and kept
without running it again; a run held by another process is tried again at the end.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from drumlmp.analysis.paper import copy_tables

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "runs" / "results" / "campaign_runs"
DRUMLMP = Path(sys.executable).with_name("drumlmp")


def children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def keep(run_dir: Path, dest: Path, cpu_s: float | None) -> None:
    tmp = dest.with_name(dest.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    copy_tables(run_dir, tmp)  # what analysis.paper's harvest keeps, into a temporary folder
    if cpu_s is not None:
        (tmp / "cpu_time.json").write_text(json.dumps(
            {"cpu_s": cpu_s, "what": "user + system CPU seconds of `drumlmp run` (one core)",
             "host_load": os.getloadavg()}, indent=1) + "\n")
    os.replace(tmp, dest)


def status_of(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / "run.json").read_text()).get("status")
    except (OSError, ValueError, AttributeError):
        return None


def ordered(run_dirs: list[Path], order: list[str]) -> list[Path]:
    def rank(p: Path) -> tuple[int, str]:
        hits = [i for i, key in enumerate(order) if key in p.name]
        return (hits[0] if hits else len(order), p.name)
    return sorted(run_dirs, key=rank)


def run_campaign(campaign: Path, kept: Path = KEPT, order: list[str] | None = None) -> None:
    name = tomllib.loads(campaign.read_text())["name"]
    subprocess.run([str(DRUMLMP), "sweep", str(campaign)], check=True)
    runs = campaign.parent / "runs" / name
    pending = ordered([p for p in runs.iterdir() if (p / "in.drum").exists()], order or [])
    for _attempt in range(2):
        retry = []
        for run_dir in pending:
            if not keep_one(name, run_dir, kept / name / run_dir.name):
                retry.append(run_dir)
        if not retry:
            return
        pending = retry
        time.sleep(60)


def keep_one(name: str, run_dir: Path, dest: Path) -> bool:
    """Run (unless done), analyse and keep one run directory; False to try it again."""
    if dest.exists():
        return True
    cpu = None
    if status_of(run_dir) != "done":
        print(f"[{time.strftime('%H:%M:%S')}] {name}/{run_dir.name}: run", flush=True)
        before = children_cpu()
        cmd = [str(DRUMLMP), "run", str(run_dir), "-q"]
        if (run_dir / "run.json").exists():
            cmd.append("--resume")
        if subprocess.run(cmd).returncode != 0:
            print(f"{run_dir}: run failed", flush=True)
            return False
        cpu = children_cpu() - before
    if subprocess.run([str(DRUMLMP), "analyze", str(run_dir)]).returncode != 0:
        print(f"{run_dir}: analysis failed", flush=True)
        return True
    keep(run_dir, dest, cpu)
    print(f"[{time.strftime('%H:%M:%S')}] {name}/{run_dir.name}: kept", flush=True)
    return True


def refuse(problem: str) -> int:
    print(f"campaign_queue: {problem}", file=sys.stderr)
    return 2


def main(argv: list[str]) -> int:
    kept, order, wait = KEPT, [], None
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    while argv[:1] and argv[0].startswith("--"):
        if len(argv) < 2:
            return refuse(f"{argv[0]} needs a value")
        flag, value, argv = argv[0], argv[1], argv[2:]
        if flag == "--keep":
            kept = Path(value).resolve()
        elif flag == "--order":
            order = [v for v in value.split(",") if v]
        elif flag == "--wait-pid":
            if not value.isdigit():
                return refuse(f"--wait-pid {value!r} is not a process id")
            wait = int(value)
        else:
            return refuse(f"unknown option {flag}")
    while wait is not None and Path(f"/proc/{wait}").exists():
        time.sleep(10)
    for campaign in argv:
        run_campaign(Path(campaign).resolve(), kept, order)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
