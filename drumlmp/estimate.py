"""Cost before running: core-hours and disk of a scene or a campaign.

Cost is counted in grain-steps (grains x steps). The rough wall's grains are frozen, they are
not integrated, and wall-wall pairs are left out of the neighbour lists, so a wall grain costs
only its few contacts with the bed: at fill 0.4 they are 1.5 % of the pairs at R = 60 d and
3.5 % at R = 24 d, while the wall makes 7 % and 16 % of the atoms (22 % in the mini drum;
benchmarks/wall_pairs.py, runs/results/wall_pairs.json). A rate in
atom-steps measured on a small drum therefore underprices a large one.

The cost per grain-step is measured once per machine by a calibration run (the mini drum's bed
after its preset's settling, turning; with and without cohesion) and stored in
``~/.cache/drumlmp/calibration.json`` (or ``$DRUMLMP_CACHE_DIR``; a read-only home falls back
as the plugin cache does, see :func:`cache_file`); ``--recalibrate`` measures again. How close
that comes to the runs of a campaign is measured in docs/campaigns.md ("What a run costs").
Core-hours assume the rate stays per core under MPI (ideal scaling), which holds within 0.2 %
for the R = 60 d drum on 2 ranks (runs/results/mpi_reduced-R60.json).
"""

from __future__ import annotations

import json
import math
import os
import socket
import sys
import tempfile
import tomllib
from pathlib import Path
from typing import Any

from drumlmp import lammps_log, physics
from drumlmp.errors import DrumlmpError
from drumlmp.jsonfiles import write_json_atomic
from drumlmp.rundir import StateFileError, read_json
from drumlmp.scene import Scene, load_scene

# Bytes on disk, measured on mini-drum outputs of this version: a text dump line of 9 columns
# 70 per grain (more for wider drums), a binary restart 192 per atom, a chunk line 26 per cell.
DUMP_BYTES_PER_GRAIN = 80
RESTART_BYTES_PER_ATOM = 200
AVERAGE_BYTES_PER_CELL = 30
CALIBRATION_TAU = 2.0  # rotation measured after the preset's settling (20 000 steps, ~5 s)
CALIBRATION_VERSION = "grain-steps"  # in the cache key: older, atom-step entries are not reused


CALIBRATION_FILE = "calibration.json"


def cache_file() -> Path:
    """Where the calibration is kept: ``$DRUMLMP_CACHE_DIR``, else the first cache root
    (:func:`drumlmp.plugin_path.candidate_roots`: the user's cache, the environment's
    ``var/drumlmp``, ``$TMPDIR``) that holds one already, else the first that can be written,
    so a read-only or shared home falls back as the plugin's cache does."""
    from drumlmp.plugin_path import candidate_roots, creatable

    override = os.environ.get("DRUMLMP_CACHE_DIR")
    if override:
        return Path(override) / CALIBRATION_FILE
    roots = candidate_roots()
    for root in roots:
        if (root / CALIBRATION_FILE).is_file():
            return root / CALIBRATION_FILE
    for root in roots:
        if creatable(root):
            return root / CALIBRATION_FILE
    return roots[0] / CALIBRATION_FILE


def _key(cohesive: bool) -> str:
    """The cache key of a calibration: host, lammps wheel and, for a cohesive one, the plugin's
    source hash (a plugin change, such as its rotating-gravity fix, changes the cohesive rate)."""
    from drumlmp.plugin_path import lammps_wheel_version

    key = f"{CALIBRATION_VERSION}|{socket.gethostname()}|lammps-{lammps_wheel_version()}|"
    if not cohesive:
        return key + "dry"
    from drumlmp.plugin import source_hash  # local: hashes the shipped sources, builds nothing

    return key + f"cohesive|plugin-{source_hash()[:12]}"


def _loop_rate(log: Path, grains: int) -> float:
    """Grain-steps per second of the last run in a LAMMPS log of ``grains`` grains."""
    loops = lammps_log.loops(log.read_text())
    if not loops:
        raise DrumlmpError(f"calibration: no completed run in {log}")
    return loops[-1].steps * grains / loops[-1].seconds


RATE_FIELDS = ("grain_steps_per_core_second", "atom_steps_per_core_second")  # now, before


def read_cache(path: Path) -> dict[str, dict[str, Any]]:
    """The calibration cache: {key: {"grain_steps_per_core_second": rate > 0, ...}} (an entry
    of an older drumlmp holds atom_steps_per_core_second instead; it is kept, not used)."""
    if not path.exists():
        return {}
    stored = read_json(path)
    hint = "remove it, or drumlmp estimate --recalibrate"
    if not isinstance(stored, dict):
        raise StateFileError(f"{path}: expected a JSON object, found {type(stored).__name__} "
                             f"({hint})")
    for key, entry in stored.items():
        field = next((f for f in RATE_FIELDS if isinstance(entry, dict) and f in entry),
                     RATE_FIELDS[0])
        rate = entry.get(field) if isinstance(entry, dict) else None
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (
                math.isfinite(rate) and rate > 0):
            raise StateFileError(f"{path}: entry {key!r} has no positive {field} ({hint})")
    return stored


def cached_rate(cohesive: bool) -> float | None:
    """This machine's calibrated grain-steps per core-second, if one is cached (nothing is
    run; an unreadable cache counts as none)."""
    try:
        entry = read_cache(cache_file()).get(_key(cohesive))
    except (StateFileError, OSError):
        return None
    return entry["grain_steps_per_core_second"] if entry else None


def calibrate(cohesive: bool, *, force: bool = False, progress: bool = False) -> dict[str, Any]:
    """Grain-steps per core-second of the mini drum's settled bed turning (cached per host and
    wheel, and for a cohesive drum per plugin source)."""
    path = cache_file()
    try:
        stored = read_cache(path)
    except StateFileError:
        if not force:
            raise
        stored = {}  # --recalibrate writes a damaged cache anew
    key = _key(cohesive)
    if key in stored and not force:
        return stored[key]
    from drumlmp.runner import run

    # the preset's own settling (8 tau): after 3 tau the poured bed is still loosening onto
    # the wall, with fewer contacts than the bed of a run (benchmarks/bench_calibration.py
    # compares such beds)
    overrides = {"stages.equilibrate": 0.0, "stages.stop_when_steady": False,
                 "stages.production": CALIBRATION_TAU, "output.dump_interval": 0.0,
                 "output.average_interval": 0.0, "output.thermo_interval": CALIBRATION_TAU}
    if cohesive:
        overrides["cohesion.A"] = 0.1
    scene = load_scene("mini", overrides)
    with tempfile.TemporaryDirectory(prefix="drumlmp-calibration-") as tmp:
        result = run(scene, Path(tmp) / "run", progress=progress)
        rate = _loop_rate(result.run_dir / "log.lammps", physics.grain_count(scene))
    entry = {"grain_steps_per_core_second": rate, "scene": "mini", "cohesion_A":
             overrides.get("cohesion.A", 0.0), "settle_tau": scene.fill.settle_time,
             "measured_tau": CALIBRATION_TAU}
    stored[key] = entry
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(path, stored)
    return entry


def cost_line(scene: Scene, nums: physics.SceneNumbers) -> str:
    """The cost line of ``drumlmp info``: at this machine's calibrated rate when one is cached
    (info runs nothing), else at the package's default, saying which."""
    rate = cached_rate(scene.cohesive)
    source = "this machine's calibration" if rate else "a default; drumlmp estimate measures it"
    rate = rate or physics.DEFAULT_GRAIN_STEPS_PER_CORE_SECOND
    hours = nums.grain_steps / rate / 3600.0
    per_tau = nums.grains / scene.numerics.dt / rate
    return (f"{'at most ' if scene.stages.stop_when_steady else ''}{nums.grain_steps:.3g} "
            f"grain-steps = {hours:.3g} core-hours ({per_tau:.3g} CPU s per tau) at "
            f"{rate:.3g} grain-steps/s/core ({source})")


def scene_cost(scene: Scene, rate: float, np: int = 1) -> dict[str, Any]:
    """Core-hours, wall-hours on ``np`` ranks, and disk [bytes] of one scene at ``rate``."""
    nums = physics.scene_numbers(scene, rate)
    out = scene.output
    frames = (math.floor(scene.stages.production / out.dump_interval) + 1
              if out.dump_interval > 0 else 0)
    blocks = (math.floor(scene.stages.production / out.average_interval)
              if out.average_interval > 0 else 0)
    cells = (math.ceil(2 * (scene.drum.radius + 1.0) / out.average_bin) ** 2
             if blocks else 0)
    disk = {
        "dumps": frames * nums.grains * DUMP_BYTES_PER_GRAIN,
        "averages": blocks * cells * AVERAGE_BYTES_PER_CELL,
        "checkpoints": (3 if out.restart_interval > 0 else 0)
        * (nums.grains + nums.wall_particles) * RESTART_BYTES_PER_ATOM,
    }
    return {
        "grains": nums.grains,
        "atoms": nums.grains + nums.wall_particles,
        "steps": nums.total_steps,
        "grain_steps": nums.grain_steps,
        "grain_steps_per_core_second": rate,
        "core_hours": nums.core_hours,
        "wall_hours": nums.core_hours / np,
        "disk_bytes": sum(disk.values()),
        "disk": disk,
        # stages.stop_when_steady: equilibration may end early, so these are upper bounds
        "upper_bound": scene.stages.stop_when_steady,
    }


def is_campaign_file(path: Path) -> bool:
    if path.suffix != ".toml" or not path.is_file():
        return False
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (ValueError, RecursionError):  # not TOML, not UTF-8, too deep, too many digits:
        return False  # not a campaign (loading it as a scene names the problem)
    return "base" in data or "sweep" in data


def estimate(target: str, overrides: dict | None = None, *, np: int = 1,
             rate: float | None = None, recalibrate: bool = False) -> dict[str, Any]:
    """Cost of a scene (preset, TOML, run directory) or of every state point of a campaign."""
    path = Path(target)
    if np < 1 or (rate is not None and not (math.isfinite(rate) and rate > 0)):
        raise DrumlmpError(f"estimate: --np {np} must be at least 1 and --rate {rate} a finite "
                           "number > 0")
    if is_campaign_file(path):
        from drumlmp.campaign import load_campaign, state_points

        if overrides:
            raise DrumlmpError(f"estimate {target}: --set applies to scenes; a campaign's "
                               "values are set in its file ([set], [sweep])")
        scenes = [(p.label, p.scene) for p in state_points(load_campaign(path))]
    else:
        scenes = [(None, load_scene(target, overrides))]
    rates: dict[bool, float] = {}
    rows = []
    for label, scene in scenes:
        if rate is None and scene.cohesive not in rates:
            rates[scene.cohesive] = calibrate(scene.cohesive, force=recalibrate)[
                "grain_steps_per_core_second"]
        cost = scene_cost(scene, rate or rates[scene.cohesive], np)
        rows.append({"label": label or scene.scene.name, **cost})
    total = {key: sum(r[key] for r in rows) for key in ("core_hours", "wall_hours",
                                                        "disk_bytes", "grain_steps")}
    return {"runs": rows, "total": total, "np": np,
            "frame_warning": physics.campaign_frame_warning([s for _, s in scenes])}


def _human_bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} TB"


def cmd_estimate(args) -> int:
    from drumlmp.scene import parse_override

    overrides = dict(parse_override(p) for p in args.set or [])
    result = estimate(args.target, overrides, np=args.np, rate=args.rate,
                      recalibrate=args.recalibrate)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    for row in result["runs"]:
        print(f"{row['label']:>28}: {row['grains']} grains x {row['steps']} steps = "
              f"{row['grain_steps']:.3g} grain-steps at "
              f"{row['grain_steps_per_core_second']:.3g}/s "
              f"-> {'at most ' if row.get('upper_bound') else ''}{row['core_hours']:.3g} "
              f"core-hours, {_human_bytes(row['disk_bytes'])}")
    total = result["total"]
    print(f"{'total':>28}: {total['core_hours']:.3g} core-hours ({total['wall_hours']:.3g} h on "
          f"{result['np']} rank(s) each), {_human_bytes(total['disk_bytes'])} on disk")
    if result["frame_warning"]:
        print(f"warning: {result['frame_warning']}", file=sys.stderr)
    return 0


def add_cli(subparsers) -> None:
    from drumlmp.arguments import count, path_text, positive_number, set_text

    p = subparsers.add_parser("estimate", help="core-hours and disk of a scene or campaign, "
                                               "from a calibration run on this machine")
    p.add_argument("target", type=path_text,
                   help="preset, scene TOML, run directory or campaign TOML")
    p.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE", type=set_text,
                   help="override a scene field (scenes only)")
    p.add_argument("--np", type=count, default=1, help="MPI ranks per run (for wall-hours)")
    p.add_argument("--rate", type=positive_number,
                   help="grain-steps per core-second (skip calibration)")
    p.add_argument("--recalibrate", action="store_true", help="measure the rate again")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_estimate)
