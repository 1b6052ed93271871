"""Which bed should `drumlmp estimate` calibrate on? Loop rates of candidate calibration beds
against the beds campaigns run.

Each variant renders a scene, runs it on one rank (settling, then ``--measure`` tau of
rotation) and reads the rotation loop's rate from the LAMMPS log, in atom-steps and in
grain-steps (wall grains left out: wall-wall pairs are excluded from the neighbour lists, so
they cost next to nothing) per second. The variants, alternated over ``--repeats`` rounds:

- ``mini-short``: the calibration as it was (the mini drum after 3 tau of settling, 0.5 tau
  measured, outputs off);
- ``mini-settled``: the mini drum after its preset's 8 tau of settling, outputs off;
- ``mini-settled-kn6e4``: the same at the softened contact k_n = 6e4, dt = 4.55e-4;
- ``R24`` / ``R24-kn6e4``: the reduced drum of the campaigns (reduced-R24.toml, 4009 grains)
  with the campaigns' outputs on (dumps, averages, thermo), at both contacts.

All cohesive (A = 0.1 on the mini drum as the calibration has it, A' = 0.0338 at R = 24 d) or,
with ``--dry``, none. Run it on a quiet machine. Writes runs/results/calibration_beds.json.

    .venv/bin/python benchmarks/bench_calibration.py [--repeats 3] [--measure 2.0] [--dry]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path

from drumlmp.lammps_log import loops
from drumlmp.physics import grain_count, wall_particle_count
from drumlmp.runner import run
from drumlmp.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
R24 = str(ROOT / "runs" / "campaigns" / "reduced-R24.toml")
SOFT = {"contact.kn": 6e4, "numerics.dt": 4.545454545454545e-4, "contact.gamma_n": 27.386}
QUIET = {"stages.equilibrate": 0.0, "stages.stop_when_steady": False,
         "output.dump_interval": 0.0, "output.average_interval": 0.0}


def variants(measure: float, dry: bool) -> dict[str, tuple[str, dict]]:
    mini_a = {} if dry else {"cohesion.A": 0.1}
    r24_a = {} if dry else {"cohesion.A": 0.033803}
    campaign_outputs = {"stages.equilibrate": 0.0, "stages.stop_when_steady": False}
    return {
        "mini-short": ("mini", {**QUIET, **mini_a, "fill.settle_time": 3.0,
                                "stages.production": 0.5, "output.thermo_interval": 0.5}),
        "mini-settled": ("mini", {**QUIET, **mini_a, "stages.production": measure,
                                  "output.thermo_interval": measure}),
        "mini-settled-kn6e4": ("mini", {**QUIET, **mini_a, **SOFT, "stages.production": measure,
                                        "output.thermo_interval": measure}),
        "R24": (R24, {**campaign_outputs, **r24_a, "stages.production": measure}),
        "R24-kn6e4": (R24, {**campaign_outputs, **r24_a, **SOFT, "stages.production": measure}),
    }


def rotation_rate(name: str, overrides: dict) -> dict:
    scene = load_scene(name, overrides)
    n, nw = grain_count(scene), wall_particle_count(scene)
    with tempfile.TemporaryDirectory(prefix="drumlmp-calibration-bed-") as tmp:
        result = run(scene, Path(tmp) / "run", progress=False)
        last = loops((result.run_dir / "log.lammps").read_text())[-1]
    return {"atom_steps_per_s": last.atom_steps_per_second,
            "grain_steps_per_s": last.steps * n / last.seconds,
            "loop_s": last.seconds, "steps": last.steps, "grains": n, "wall_grains": nw}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--measure", type=float, default=2.0, help="tau of rotation timed")
    parser.add_argument("--dry", action="store_true", help="no cohesion")
    args = parser.parse_args()
    table = variants(args.measure, args.dry)
    samples: dict[str, list[dict]] = {k: [] for k in table}
    for round_ in range(args.repeats):
        for key, (name, overrides) in table.items():
            samples[key].append(rotation_rate(name, overrides))
            s = samples[key][-1]
            print(f"round {round_ + 1} {key}: {s['grain_steps_per_s']:.3g} grain-steps/s "
                  f"({s['loop_s']:.1f} s loop)", flush=True)
    out = {}
    for key, rows in samples.items():
        g = [r["grain_steps_per_s"] for r in rows]
        a = [r["atom_steps_per_s"] for r in rows]
        out[key] = {"grain_steps_per_s_median": statistics.median(g), "grain_steps_per_s": g,
                    "atom_steps_per_s_median": statistics.median(a), "atom_steps_per_s": a,
                    "loop_s": [r["loop_s"] for r in rows], "grains": rows[0]["grains"],
                    "wall_grains": rows[0]["wall_grains"], "steps": rows[0]["steps"]}
    result = {"what": "loop rate of the rotation after settling, one rank, variants alternated",
              "cohesive": not args.dry, "measured_tau": args.measure, "variants": out,
              "command": "python benchmarks/bench_calibration.py"
              + (" --dry" if args.dry else "")}
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = "calibration_beds_dry.json" if args.dry else "calibration_beds.json"
    (RESULTS / name).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
