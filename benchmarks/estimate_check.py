"""`drumlmp estimate` against what the committed campaign runs cost.

    python benchmarks/estimate_check.py [--rate-dry R] [--rate-cohesive R]

For every committed run with a ``cpu_time.json`` (runs/results/campaign_runs/*/*/: the CPU
seconds of its ``drumlmp run`` on one core, with a second run beside it), the cost estimate of
the steps it took (``run.json``'s total_steps, so an early stop of the equilibration is
counted as run) at this machine's cached calibration (or the rates given), against the CPU it
took. Groups by drum size, cohesion and contact; the ratio measured / estimated is 1 for a
perfect estimate. Runs on a crowded machine (a load above 2.5 on 2 cores at any of the three
samples of ``host_load``) are left out of the medians. Writes runs/results/estimate_check.csv
and estimate_check.json.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import sys
from pathlib import Path

from drumlmp import estimate
from drumlmp.physics import grain_count
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
CROWDED = 2.5  # host load on the 2-core machine above which a CPU time is not trusted


def rows(rates: dict[bool, float]) -> list[dict]:
    out = []
    for cpu_file in sorted((RESULTS / "campaign_runs").glob("*/*/cpu_time.json")):
        run = cpu_file.parent
        cpu = json.loads(cpu_file.read_text())
        record = json.loads((run / "run.json").read_text())
        scene = load_scene(str(run / "scene.toml"))
        grains = grain_count(scene)
        estimated = grains * record["total_steps"] / rates[scene.cohesive]
        load = max(cpu.get("host_load") or [0.0])
        out.append({"campaign": run.parent.name, "run": run.name,
                    "radius": scene.drum.radius, "cohesive": scene.cohesive,
                    "kn": scene.contact.kn, "dt": scene.numerics.dt, "grains": grains,
                    "steps": record["total_steps"], "cpu_s": cpu["cpu_s"],
                    "estimated_cpu_s": estimated, "ratio": cpu["cpu_s"] / estimated,
                    "grain_steps_per_cpu_s": grains * record["total_steps"] / cpu["cpu_s"],
                    "host_load_max": load, "crowded": load > CROWDED})
    return out


def groups(table: list[dict]) -> list[dict]:
    keys = sorted({(r["radius"], r["cohesive"], r["kn"]) for r in table})
    out = []
    for radius, cohesive, kn in keys:
        sel = [r for r in table if (r["radius"], r["cohesive"], r["kn"]) == (radius, cohesive, kn)
               and not r["crowded"]]
        if not sel:
            continue
        ratios = sorted(r["ratio"] for r in sel)
        out.append({"radius": radius, "cohesive": cohesive, "kn": kn, "runs": len(sel),
                    "ratio_median": statistics.median(ratios), "ratio_min": ratios[0],
                    "ratio_max": ratios[-1],
                    "grain_steps_per_cpu_s_median": statistics.median(
                        r["grain_steps_per_cpu_s"] for r in sel)})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate-dry", type=float, help="grain-steps per core-second, no cohesion")
    ap.add_argument("--rate-cohesive", type=float, help="the same with cohesion")
    args = ap.parse_args(argv)
    rates = {False: args.rate_dry or estimate.cached_rate(False),
             True: args.rate_cohesive or estimate.cached_rate(True)}
    if not all(rates.values()):
        print("no calibration cached: run drumlmp estimate mini and drumlmp estimate mini "
              "--set cohesion.A=0.1 first, or give --rate-dry and --rate-cohesive",
              file=sys.stderr)
        return 2
    table = rows(rates)
    with open(RESULTS / "estimate_check.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    summary = {"what": "CPU seconds of committed campaign runs against drumlmp estimate's "
                       "grain-steps at the calibration below (ratio = measured / estimated)",
               "calibration_grain_steps_per_core_second": {"dry": rates[False],
                                                           "cohesive": rates[True]},
               "crowded_load_above": CROWDED, "groups": groups(table),
               "command": "python benchmarks/estimate_check.py"}
    (RESULTS / "estimate_check.json").write_text(json.dumps(summary, indent=1) + "\n")
    for g in summary["groups"]:
        print(f"R = {g['radius']:g} d, {'cohesive' if g['cohesive'] else 'dry'}, "
              f"k_n = {g['kn']:g}: {g['runs']} runs, measured / estimated "
              f"{g['ratio_median']:.2f} ({g['ratio_min']:.2f}-{g['ratio_max']:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
