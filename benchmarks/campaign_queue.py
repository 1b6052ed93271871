"""Run campaigns one after another on one core and keep every finished state point.

    python benchmarks/campaign_queue.py [--keep DIR] CAMPAIGN.toml [CAMPAIGN.toml ...]

For each campaign: ``drumlmp sweep`` renders its run directories (nothing twice), then each
pending run is run on one core (``drumlmp run DIR -q``, resumed when a checkpoint exists),
analysed (``drumlmp analyze``), and its small tables are copied at once into
``runs/results/campaign_runs/<campaign>/<run>/`` (or ``DIR/<campaign>/<run>/``: a queue run
from a separate checkout, so that edits of the working tree do not reach its runs, keeps
into the tree it commits from) (summary.json, the profiles, the per-frame
series, the steady-state record, scene.toml, run.json, and cpu_time.json with the CPU seconds
of the run), so that a campaign spanning machines keeps what it finished: commit that folder
as runs finish. A run already copied is skipped. Two queues may run side by side (one core
each) on different campaigns.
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

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "runs" / "results" / "campaign_runs"
DRUMLMP = Path(sys.executable).with_name("drumlmp")
ANALYSIS_FILES = ("summary.json", "surface_profile.csv", "vtheta_profile.csv",
                  "frame_series.csv", "velocity_field.csv")
RUN_FILES = ("scene.toml", "equilibrate.steady.json", "equilibrate.steady.csv", "run.json")


def children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def keep(run_dir: Path, dest: Path, cpu_s: float | None) -> None:
    tmp = dest.with_name(dest.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for name in ANALYSIS_FILES:
        if (run_dir / "analysis" / name).exists():
            shutil.copy2(run_dir / "analysis" / name, tmp / name)
    for name in RUN_FILES:
        if (run_dir / name).exists():
            shutil.copy2(run_dir / name, tmp / name)
    if cpu_s is not None:
        (tmp / "cpu_time.json").write_text(json.dumps(
            {"cpu_s": cpu_s, "what": "user + system CPU seconds of `drumlmp run` (one core)",
             "host_load": os.getloadavg()}, indent=1) + "\n")
    os.replace(tmp, dest)


def run_campaign(campaign: Path, kept: Path = KEPT) -> None:
    name = tomllib.loads(campaign.read_text())["name"]
    subprocess.run([str(DRUMLMP), "sweep", str(campaign)], check=True)
    runs = campaign.parent / "runs" / name
    for run_dir in sorted(p for p in runs.iterdir() if (p / "in.drum").exists()):
        dest = kept / name / run_dir.name
        if dest.exists():
            continue
        print(f"[{time.strftime('%H:%M:%S')}] {name}/{run_dir.name}: run", flush=True)
        before = children_cpu()
        cmd = [str(DRUMLMP), "run", str(run_dir), "-q"]
        if (run_dir / "run.json").exists():
            cmd.append("--resume")
        if subprocess.run(cmd).returncode != 0:
            print(f"{run_dir}: run failed", flush=True)
            continue
        cpu = children_cpu() - before
        if subprocess.run([str(DRUMLMP), "analyze", str(run_dir)]).returncode != 0:
            print(f"{run_dir}: analysis failed", flush=True)
            continue
        keep(run_dir, dest, cpu)
        print(f"[{time.strftime('%H:%M:%S')}] {name}/{run_dir.name}: kept ({cpu:.0f} CPU s)",
              flush=True)


def main(argv: list[str]) -> int:
    kept = KEPT
    if argv[:1] == ["--keep"]:
        kept, argv = Path(argv[1]).resolve(), argv[2:]
    for campaign in argv:
        run_campaign(Path(campaign).resolve(), kept)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
