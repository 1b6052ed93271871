"""What the paper's drum costs here: rates measured on its own configuration and on flowing beds.

    python benchmarks/paper_rates.py [--steps 300] [--ranks 1 2] [--A 0.2]

Renders ``paper-periodic`` (R = 142 d, W = 20 d, 579 266 atoms with the rough wall) with
cohesion A, runs a short rotation of it at each rank count (the lammps wheel, mpirun of the
mpich wheel for 2 ranks) and reads the loop time of that run from log.lammps. The deck's
settle stage is replaced by ``--steps`` steps of rotation from the poured lattice: a bed that
has not settled has fewer contacts than a flowing one, so the script also reads the
production-stage rates of the settled, flowing R = 24 d beds of the paper-R24 campaign from
the run directories given with ``--campaign-runs`` (their log.lammps), and reports both.
The price is quoted in grain-steps per core-second (drumlmp/estimate.py: the frozen wall
grains cost little); ``--estimate-only`` recomputes it from the committed rates (those
measured before grain-steps were recorded are converted with the R = 24 d drum's 4009 grains
of 4774 atoms). Writes runs/results/paper_rates.json, which docs/paper.md quotes and passes
to ``drumlmp estimate --rate``. Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from drumlmp.lammps_log import read_loops
from drumlmp.physics import grain_count

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "runs" / "results" / "paper_rates.json"


def paper_deck_rate(A: float, steps: int, ranks: int) -> dict:
    from drumlmp.render import render
    from drumlmp.scene import load_scene

    with tempfile.TemporaryDirectory(prefix="paper-rate-") as tmp:
        scene = load_scene("paper-periodic", {"cohesion.A": A, "fill.settle_time": 0.0,
                                              "stages.equilibrate": steps * 1e-4,
                                              "stages.production": 1e-4,
                                              "output.dump_interval": 0.0,
                                              "output.restart_interval": 0.0,
                                              "output.average_interval": 0.0,
                                              "output.thermo_interval": steps * 1e-4})
        run_dir = render(scene, Path(tmp) / "run")
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                        "--np", str(ranks)], check=True)
        wall = time.perf_counter() - t0
        runs = read_loops(run_dir / "log.lammps")
        seconds, procs, n, atoms = max(runs, key=lambda r: r[2])  # the rotation stage
        return {"ranks": procs, "steps": n, "atoms": atoms, "loop_seconds": seconds,
                "atom_steps_per_second": n * atoms / seconds,
                "atom_steps_per_core_second": n * atoms / seconds / procs,
                "wall_seconds_with_setup": wall}


def reduced_drum_rate(A: float, omega: float, ranks: int, tau: float = 5.0) -> dict:
    """The settled, flowing reduced drum (runs/campaigns/reduced-R24.toml), measured alone:
    settle, then ``tau`` of rotation from the 35 deg tilt (the bed flows within 2 tau); the
    rate of that rotation stage."""
    from drumlmp.render import render
    from drumlmp.scene import load_scene

    with tempfile.TemporaryDirectory(prefix="reduced-rate-") as tmp:
        scene = load_scene(str(ROOT / "runs" / "campaigns" / "reduced-R24.toml"), {
            "cohesion.A": A, "drum.omega": omega, "stages.stop_when_steady": False,
            "stages.equilibrate": tau, "stages.production": 0.5, "output.dump_interval": 0.0,
            "output.average_interval": 0.0})
        run_dir = render(scene, Path(tmp) / "run")
        subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                        "--np", str(ranks)], check=True)
        runs = read_loops(run_dir / "log.lammps")
        seconds, procs, n, atoms = runs[-2]  # equilibrate: the flowing bed
        grains = grain_count(scene)
        return {"ranks": procs, "steps": n, "atoms": atoms, "grains": grains,
                "loop_seconds": seconds,
                "atom_steps_per_second": n * atoms / seconds,
                "atom_steps_per_core_second": n * atoms / seconds / procs,
                "grain_steps_per_core_second": n * grains / seconds / procs}


def campaign_rates(dirs: list[Path]) -> dict:
    """Production-stage rates of finished reduced-drum runs, cohesive and dry."""
    from drumlmp.scene import load_scene

    rates: dict[str, list[float]] = {"cohesive": [], "dry": []}
    for top in dirs:
        for log in sorted(top.glob("*/log.lammps")):
            scene = (log.parent / "scene.toml").read_text()
            kind = "dry" if re.search(r"^A = 0\.0$", scene, re.M) else "cohesive"
            grains = grain_count(load_scene(str(log.parent / "scene.toml")))
            runs = read_loops(log)
            if runs:
                seconds, procs, n, atoms = runs[-1]  # production
                if n >= 10000:
                    rates[kind].append(n * grains / seconds / procs)
    out = {}
    for kind, values in rates.items():
        if values:
            values.sort()
            out[kind] = {"runs": len(values), "grain_steps_median": values[len(values) // 2],
                         "grain_steps_min": values[0], "grain_steps_max": values[-1]}
    return out


def full_scale_estimate(rates: dict[str, float]) -> dict:
    """Core-hours per state point of the paper's grid at its protocol (60 tau settle + 2000 +
    200 tau at dt = 1e-4) at each measured per-core rate: a range, not one number (the rate
    at the 32 ranks the campaign asks for is not measured; the 2-rank efficiency is the
    nearest). No adaptive estimate: the reduced drums' stops are not set by the rotation
    (docs/paper.md, "Equilibration and relaxation"), so nothing measured carries their
    relaxation to R = 142 d."""
    grains = 561366  # rendered paper-periodic, without its rough wall (tests/test_estimate.py)
    steps = (60 + 2000 + 200) / 1e-4
    per_point = {name: steps * grains / rate / 3600 for name, rate in rates.items()}
    return {"grains": grains, "steps": steps, "grain_steps_per_core_second": rates,
            "core_hours_per_point": per_point,
            "grid_core_hours": {name: 25 * v for name, v in per_point.items()},
            "range_per_point": [min(per_point.values()), max(per_point.values())]}


R24_GRAINS = 4009  # grain_count of runs/campaigns/reduced-R24.toml (W = 5 d), 765 wall grains


def _grain_rate(entry: dict) -> float:
    """Grain-steps per core-second of a measurement; one written before grain-steps were
    recorded carries atom-steps of the R = 24 d drum (4774 atoms, 4009 of them grains)."""
    if "grain_steps_per_core_second" in entry:
        return entry["grain_steps_per_core_second"]
    return entry["atom_steps_per_core_second"] * R24_GRAINS / entry["atoms"]


def _rates(result: dict) -> dict[str, float]:
    """The per-core grain-step rates the full-scale price is quoted at."""
    alone = {r["ranks"]: _grain_rate(r) for r in result["reduced_R24_flowing_alone"]}
    campaign = result["reduced_R24_production_in_campaign"].get("cohesive", {})
    median = campaign.get("grain_steps_median")
    if median is None and campaign.get("median"):  # atom-steps of 4774-atom runs
        median = campaign["median"] * R24_GRAINS / 4774
    out = {"flowing_1_rank": alone.get(1), "flowing_2_ranks_per_core": alone.get(2),
           "campaign_median": median}
    return {k: v for k, v in out.items() if v}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--A", type=float, default=0.2)
    p.add_argument("--campaign-runs", type=Path, nargs="*", default=[])
    p.add_argument("--estimate-only", action="store_true",
                   help="keep the committed rates of paper_rates.json and recompute only the "
                        "full-scale price from them")
    args = p.parse_args(argv)
    if args.estimate_only:
        result = json.loads(OUT.read_text())
        result["full_scale"] = full_scale_estimate(_rates(result))
        OUT.write_text(json.dumps(result, indent=2) + "\n")
        lo, hi = result["full_scale"]["range_per_point"]
        print(f"a paper point at its protocol: {lo:.0f}-{hi:.0f} core-hours at the measured "
              f"per-core rates {result['full_scale']['grain_steps_per_core_second']}")
        return 0
    result = {"what": "atom-steps per second, loop time of LAMMPS (set-up excluded)",
              "paper_periodic": [paper_deck_rate(args.A, args.steps, r) for r in args.ranks],
              "paper_periodic_A": args.A,
              "reduced_R24_production_in_campaign": campaign_rates(args.campaign_runs),
              "reduced_R24_flowing_alone": [reduced_drum_rate(0.033803, 0.020412, r)
                                            for r in args.ranks]}
    # the estimate: the flowing cohesive bed measured alone on one rank (the paper deck's
    # first steps, from a lattice with few contacts, run faster than a flowing bed)
    if _rates(result):
        result["full_scale"] = full_scale_estimate(_rates(result))
    OUT.write_text(json.dumps(result, indent=2) + "\n")
    for r in result["paper_periodic"]:
        print(f"paper-periodic A = {args.A}: {r['ranks']} rank(s) "
              f"{r['atom_steps_per_second']:.3g} atom-steps/s "
              f"({r['atom_steps_per_core_second']:.3g} per core), {r['steps']} steps in "
              f"{r['loop_seconds']:.1f} s")
    for r in result["reduced_R24_flowing_alone"]:
        print(f"reduced R = 24 d, A = 0.2 equivalent, flowing, alone: {r['ranks']} rank(s) "
              f"{r['atom_steps_per_core_second']:.3g} atom-steps/s/core")
    for kind, r in result["reduced_R24_production_in_campaign"].items():
        print(f"reduced R = 24 d, {kind}, in the campaign (two runs side by side): median "
              f"{r['grain_steps_median']:.3g} grain-steps/s/core ({r['grain_steps_min']:.3g}-"
              f"{r['grain_steps_max']:.3g}, {r['runs']} runs)")
    if "full_scale" in result:
        f = result["full_scale"]
        lo, hi = f["range_per_point"]
        print(f"a paper point at its protocol: {lo:.0f}-{hi:.0f} core-hours at the measured "
              f"per-core rates {f['grain_steps_per_core_second']}")
    print(OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
