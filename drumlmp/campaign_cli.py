"""The campaign subcommands ``sweep``, ``status``, ``collect`` and ``submit`` (registered by
drumlmp.cli through add_cli): drumlmp.campaign does the work, drumlmp.slurm is the scheduler.
"""

from __future__ import annotations

import argparse
import json
import sys

from drumlmp.arguments import count, path_text
from drumlmp.campaign import (
    MAX_POINTS,
    Campaign,
    campaign_status,
    check_submit,
    collect,
    load_campaign,
    run_pending,
    submit,
    sweep,
)
from drumlmp.jsonfiles import json_safe
from drumlmp.physics import campaign_frame_warning


def _campaign(args: argparse.Namespace) -> Campaign:
    return load_campaign(args.campaign, getattr(args, "root", None))


def cmd_sweep(args: argparse.Namespace) -> int:
    campaign = _campaign(args)
    if args.run:
        campaign_status(campaign)  # every run.json read before campaign.json is written
    points, created = sweep(campaign)
    print(f"{campaign.dir}: {len(points)} state points, {len(created)} new run directories")
    warning = campaign_frame_warning([p.scene for p in points])
    if warning:
        print(f"warning: {warning}", file=sys.stderr)
    if args.run:
        results = run_pending(campaign, args.jobs, args.np, retry=args.retry)
        failed = sum(1 for _, rc, _ in results if rc)
        print(f"{len(results) - failed} runs done, {failed} failed")
        return 1 if failed else 0
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    from drumlmp.slurm import squeue_states

    campaign = _campaign(args)
    rows = campaign_status(campaign, squeue_states)
    if args.json:
        print(json.dumps(json_safe(rows), indent=2, default=str))  # NaN is not JSON: null
        return 0
    width = max([len(r["label"]) for r in rows] + [5])
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
        extra = []
        if r.get("job_id"):
            extra.append(f"job {r['job_id']}" + (f" {r['slurm_state']}"
                                                 if r.get("slurm_state") else ""))
        if r.get("analysed"):
            extra.append("analysed")
        if r.get("error"):
            extra.append(str(r["error"])[:100])
        print(f"{r['label']:<{width}}  {r['status']:<9}  {'  '.join(extra)}".rstrip())
    print(", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    return 0


def cmd_collect(args: argparse.Namespace) -> int:
    campaign = _campaign(args)
    table, out = collect(campaign, args.output)
    print(f"{out}: {len(table)} runs")
    return 0


def cmd_submit(args: argparse.Namespace) -> int:
    from drumlmp import slurm

    campaign = _campaign(args)
    if not args.dry_run:
        slurm.check_available()  # before anything is written
    check_submit(campaign, slurm, args.np)  # a refusal writes no run directory
    points, _ = sweep(campaign)
    print(submit(campaign, points, slurm, dry_run=args.dry_run, np=args.np))
    return 0


def add_cli(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sweep``, ``status``, ``collect`` and ``submit`` to an argparse subparsers object."""
    def common(p):
        p.add_argument("campaign", type=path_text,
                       help="campaign TOML file (or its runs/<name> folder)")
        p.add_argument("--root", type=path_text,
                       help="folder holding runs/<name> (default: <campaign dir>/runs)")

    p = subparsers.add_parser("sweep", help="create the run directories of a campaign "
                                            "(--run: and run them locally)")
    common(p)
    p.add_argument("--run", action="store_true", help="run pending runs locally")
    p.add_argument("--jobs", type=lambda t: count(t, MAX_POINTS), default=1,
                   help="runs at a time (with --run)")
    p.add_argument("--np", type=count, default=1, help="MPI ranks per run (with --run)")
    p.add_argument("--retry", action="store_true", help="also rerun failed runs and resume "
                                                        "stale ones")
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser("status", help="pending/queued/running/done/failed per run")
    common(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_status)

    p = subparsers.add_parser("collect", help="every run's analysis summary in one CSV")
    common(p)
    p.add_argument("-o", "--output", type=path_text,
                   help="CSV file (default runs/<name>/collect.csv)")
    p.set_defaults(func=cmd_collect)

    p = subparsers.add_parser("submit", help="submit a campaign to Slurm as one job array")
    common(p)
    p.add_argument("--dry-run", action="store_true", help="write the job script, do not submit")
    p.add_argument("--np", type=count, default=None, help="MPI ranks (default [slurm] ntasks)")
    p.set_defaults(func=cmd_submit)
