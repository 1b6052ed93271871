"""The weak-shear surface layer w_shear of every committed run, from its v_theta profile.

    python benchmarks/plug_shear.py [--results runs/results] [--out CSV]

Reads each run's ``vtheta_profile.csv`` (the shear-rate column along the line from the axis
through the vortex core) and its ``summary.json`` (surface crossing, flowing-layer thickness),
and measures the strict plug w (0.25 of the maximum shear rate) and w_shear (0.5 of it) with
drumlmp.analysis.flow, as the analysis does on the mean field. The committed profiles carry
no leave-one-out parts, so there is no per-run error here (a re-analysis puts
``plug_w_shear_err`` in summary.json); the script prints the mean and its standard error over
the continuous runs at Fr >= 1e-2 for each A. Writes runs/results/plug_shear.csv.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from drumlmp.analysis import flow

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
COLUMNS = ("set", "run", "A", "froude", "regime", "plug_w", "plug_w_shear",
           "surface_shear_over_max", "max_shear_rate")


def measure(set_name: str, run_dir: Path) -> dict:
    s = json.loads((run_dir / "summary.json").read_text())
    with open(run_dir / "vtheta_profile.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    r = np.array([float(x["r"]) for x in rows])
    shear = np.array([float(x["shear_rate"]) if x["shear_rate"] else math.nan for x in rows])
    nan = np.full_like(r, np.nan)
    prof = flow.RadialProfile(r, nan, nan, nan, nan, nan, shear, 0.0, -1.0,
                              float(s["surface_r_s"]), float(s["vortex_r"]))
    r_f = s["surface_r_s"] + s["flowing_layer_thickness"]
    w, gmax = flow.plug_thickness(prof, r_f)
    sel = np.flatnonzero((r >= prof.r_s) & (r <= r_f) & np.isfinite(shear))
    return {"set": set_name, "run": run_dir.name, "A": s["cohesion_A"],
            "froude": s["froude"], "regime": s.get("regime", ""), "plug_w": round(w, 4),
            "plug_w_shear": round(flow.plug_thickness_shear(prof, r_f), 4),
            "surface_shear_over_max": round(float(shear[sel[0]] / gmax), 4) if sel.size
            else math.nan, "max_shear_rate": round(gmax, 4)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--out", type=Path, default=RESULTS / "plug_shear.csv")
    args = ap.parse_args(argv)
    dirs = [("paper_runs", d) for d in sorted((args.results / "paper_runs").glob("*/"))]
    dirs += [(f"campaign_runs/{d.parent.name}", d)
             for d in sorted((args.results / "campaign_runs").glob("*/*/"))]
    rows = [measure(s, d) for s, d in dirs
            if (d / "vtheta_profile.csv").exists() and (d / "summary.json").exists()]
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"{r['set']:28} {r['run']:44} A {r['A']:<8g} Fr {r['froude']:<7.2g} "
              f"{r['regime']:12} w {r['plug_w']:.3f}  w_shear {r['plug_w_shear']:.3f}")
    print("continuous paper_runs at Fr >= 1e-2 (mean +- standard error over runs):")
    for A in sorted({r["A"] for r in rows}):
        sel = [r for r in rows if r["A"] == A and r["set"] == "paper_runs"
               and r["regime"] == "continuous" and r["froude"] > 0.0099]
        v = np.array([r["plug_w_shear"] for r in sel])
        if v.size > 1:
            se = v.std(ddof=1) / math.sqrt(v.size)
            strict = sum(r["plug_w"] > 0 for r in sel)
            print(f"  A' = {A:g}: w_shear = {v.mean():.3f} +- {se:.3f} d over {v.size} runs "
                  f"(range {v.min():.2f}-{v.max():.2f}, {int(np.sum(v > 0))} of them > 0); "
                  f"strict w > 0 in {strict}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
