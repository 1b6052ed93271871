"""The flow-regime rule (drumlmp.analysis.regime) applied to every committed run.

    python benchmarks/regime_validation.py [--results runs/results] [--out CSV]

Reads the production kinetic-energy series of each run (``frame_series.csv``: one sample per
dump frame, 0.5 tau apart), the run's own Omega and R from its ``scene.toml`` and its grain
count from ``summary.json``, and classifies it. Two sets: ``paper_runs`` (the paper-R24
campaign, the runs the thresholds and margins were placed on) and every
``campaign_runs/<campaign>/<run>`` (later campaigns: the wall-frame and softening runs, which
the rule was not tuned on). Prints the table and writes runs/results/regime_validation.csv:
the recorded verdict (what the run's summary.json says, from the drumlmp that analysed it),
the central thresholds' verdict and the verdict with the margins, the swing, the surge swing
and the rest fraction.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tomllib
from pathlib import Path

import numpy as np

from drumlmp.analysis.regime import classify

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
COLUMNS = ("set", "run", "tuned_on", "rotation", "kn", "A", "omega", "froude", "seed",
           "samples", "recorded", "central", "verdict", "swing", "surge_swing",
           "rest_fraction")


def run_dirs(results: Path) -> list[tuple[str, Path]]:
    """(set, run directory) of every run with a production series, paper_runs first."""
    out = [("paper_runs", d) for d in sorted((results / "paper_runs").glob("*/"))]
    out += [(f"campaign_runs/{d.parent.name}", d)
            for d in sorted((results / "campaign_runs").glob("*/*/"))]
    return [(s, d) for s, d in out if (d / "frame_series.csv").exists()
            and (d / "summary.json").exists() and (d / "scene.toml").exists()]


def read_series(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time [tau], kinetic energy [mgd]) of a frame_series.csv."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return (np.array([float(r["time"]) for r in rows]),
            np.array([float(r["kinetic_energy"]) for r in rows]))


def validate(set_name: str, run_dir: Path) -> dict:
    """One row of the table: the run's own drum, its recorded verdict and the rule's."""
    summary = json.loads((run_dir / "summary.json").read_text())
    with open(run_dir / "scene.toml", "rb") as fh:
        scene = tomllib.load(fh)
    drum = scene["drum"]
    omega, radius = float(drum["omega"]), float(drum["radius"])
    t, ke = read_series(run_dir / "frame_series.csv")
    reg = classify(t, ke, n_grains=int(summary["n_grains"]), omega=omega, radius=radius)
    return {"set": set_name, "run": run_dir.name, "tuned_on": set_name == "paper_runs",
            "rotation": drum.get("rotation", ""), "kn": scene["contact"]["kn"],
            "A": scene["cohesion"]["A"], "omega": omega, "froude": radius * omega**2,
            "seed": scene["fill"]["seed"], "samples": reg.samples,
            "recorded": summary.get("regime", ""), "central": reg.central,
            "verdict": reg.regime, "swing": round(reg.swing, 4),
            "surge_swing": round(reg.surge_swing, 4),
            "rest_fraction": round(reg.rest_fraction, 4)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--out", type=Path, default=RESULTS / "regime_validation.csv")
    args = ap.parse_args(argv)
    rows = [validate(s, d) for s, d in run_dirs(args.results)]
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print(f"{'set':28} {'run':44} {'recorded':12} {'central':12} {'verdict':12} "
          f"{'swing':>8} {'surge':>8} {'rest':>6}")
    for r in rows:
        print(f"{r['set']:28} {r['run']:44} {r['recorded']:12} {r['central']:12} "
              f"{r['verdict']:12} {r['swing']:8.3g} {r['surge_swing']:8.3g} "
              f"{r['rest_fraction']:6.3f}")
    changed = [r for r in rows if r["verdict"] != r["recorded"]]
    for tuned in (True, False):
        sub = [r for r in rows if r["tuned_on"] is tuned]
        moved = [r for r in changed if r["tuned_on"] is tuned]
        print(f"{'tuned on' if tuned else 'not tuned on'}: {len(sub)} runs, "
              f"{len(moved)} change verdict: "
              + ", ".join(f"{r['run']} {r['recorded']} -> {r['verdict']}" for r in moved))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
