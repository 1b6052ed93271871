"""The micro-physics of softened cohesive contacts at each (k_n, dt, gamma_n) of the softening
study (runs/campaigns/soft-R24-kn*.toml) and each of its well depths A: a grain, and a column
of 60 grains, resting on a frozen wall grain under gravity, then pulled off, in LAMMPS with the
campaign's own contact lines (the rendered ``contact`` fragment: gran/hooke/history/gauss, wall
grain frozen as in the deck), against the well's law and the static balance
k_n delta = n m g + a(delta). The measurement and the law are drumlmp.analysis.softening's;
this script picks the study's contacts and writes the table.

Writes runs/results/softening_microphysics.csv (tests/test_softening.py measures the same
cases and compares with that file).

    DRUMLMP_PLUGIN_DIR=... .venv/bin/python benchmarks/softening_microphysics.py [--out CSV]
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

from drumlmp import physics
from drumlmp.analysis import softening
from drumlmp.lammps_env import open_lammps
from drumlmp.render import render_fragment
from drumlmp.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
CSV_PATH = RESULTS / "softening_microphysics.csv"
CAMPAIGNS = [ROOT / "runs" / "campaigns" / f"soft-R24-kn{k}.toml"
             for k in ("2e5", "6e4", "2e4", "6e3")]


def study_contacts() -> list[softening.ContactCase]:
    """(k_n, dt, gamma_n) of each softening campaign, at each of its well depths: the
    campaign's scene at that A (base + [set] + cohesion.A) and its rendered contact."""
    out = []
    for path in CAMPAIGNS:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        for A in sorted(raw["sweep"]["cohesion.A"]):
            scene = load_scene(path.parent / raw["base"], {**raw["set"], "cohesion.A": A})
            kn, gamma_n = scene.contact.kn, scene.contact.gamma_n
            out.append(softening.ContactCase.from_scene(
                raw["name"], scene, render_fragment("contact", scene),
                e_n=physics.restitution(kn, gamma_n),
                steps_per_collision=physics.collision_time(kn, gamma_n) / scene.numerics.dt))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=CSV_PATH)
    args = parser.parse_args()
    rows = softening.measure_all(study_contacts(), open_lammps)
    softening.write_csv(rows, args.out)
    for r in rows:
        print(f"kn {r.kn:8.0f} A {r.A:.6f} n {r.load_grains:2d}  delta/sigma "
              f"{r.overlap_over_sigma:.5f} (err {r.overlap_rel_error:+.1e})  depth "
              f"{r.well_depth_seen_over_A:.4f}/{r.well_depth_analytic_over_A:.4f}  pull-off "
              f"{r.pulloff_measured:.4f}/{r.pulloff_analytic:.4f} load {r.pulloff_load:.4f}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
