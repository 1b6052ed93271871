"""What cohesion costs on a settled mini-drum bed: fused pair style, hybrid/overlay, none.

The mini scene (A = 0) is rendered and settled once; its bed is saved with write_restart.
Every variant then starts from that restart and runs the same steps under rotating gravity
(each a `lmp -in` run, variants alternated, repeated; medians of Pair and loop times):

  none        pair gran/hooke/history alone (the cohesionless reference)
  fused_A0    gran/hooke/history/gauss, A = 0 (must cost what `none` costs)
  fused_tiny  gran/hooke/history/gauss, A = 1e-12: every Gaussian evaluated, but the grains
              follow the cohesionless trajectory -> the kernel's own cost, same grains/steps
  fused_A     gran/hooke/history/gauss, A = 0.1 (cohesive dynamics: more contacts)
  hyb_A0      hybrid/overlay gran/hooke/history + gauss/cohesion 3, all A = 0
  hyb_tiny    the same with A = 1e-12
  hyb_A       the same with A = 0.1 (what contact.j2 rendered before the fused style)

Also counts the touching pairs (compute contact/atom) in none and fused_A: with A = 0.1 the
bed holds about twice as many contacts, and each costs a full Hookean-history evaluation.
Writes runs/results/cohesion_cost.json.

    .venv/bin/python benchmarks/bench_cohesion_cost.py [--repeats 5] [--steps 5000]
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.physics import grain_count
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
GOAL = 1.15
A_COH = 0.1
SIGMA = 0.01


def last_loop(log: str) -> dict:
    """Loop time and the Pair/Neigh/Comm/Modify rows of the last run in a LAMMPS log."""
    block = log.rsplit("Loop time of ", 1)[1]
    out = {"loop": float(block.split()[0])}
    for name in ("Pair", "Neigh", "Comm", "Modify", "Output", "Other"):
        m = re.search(rf"^{name}\s*\|\s*([0-9.eE+-]+)", block, re.M)
        if m:
            out[name] = float(m.group(1))
    m = re.search(r"Ave neighs/atom = ([0-9.eE+-]+)", block)
    if m:
        out["neighs_per_atom"] = float(m.group(1))
    return out


def lmp(run_dir: Path, deck: str) -> str:
    subprocess.run([str(lmp_path()), "-in", deck, "-screen", "none", "-log", f"log.{deck}"],
                   cwd=run_dir, env=child_env(), check=True)  # fmt: skip
    return (run_dir / f"log.{deck}").read_text()


def pair_lines(kind: str, gran_args: str, a: float) -> str:
    if kind == "none":
        return f"pair_style gran/hooke/history {gran_args}\npair_coeff * *"
    if kind == "fused":
        return (f"pair_style gran/hooke/history/gauss {gran_args}\n"
                f"pair_coeff 1 1 {a} {SIGMA}\npair_coeff 1 2 {a} {SIGMA}\n"
                f"pair_coeff 2 2 0.0 {SIGMA}")  # fmt: skip
    return (f"pair_style hybrid/overlay gran/hooke/history {gran_args} gauss/cohesion 3\n"
            "pair_coeff * * gran/hooke/history\n"
            f"pair_coeff 1 1 gauss/cohesion {a} {SIGMA}\npair_coeff 1 2 gauss/cohesion {a} {SIGMA}\n"  # noqa: E501
            f"pair_coeff 2 2 gauss/cohesion 0.0 {SIGMA}")  # fmt: skip


def variant_deck(pair: str, steps: int, omega: float, plugin_so: str | None, contacts: bool) -> str:
    head = f"plugin load {plugin_so}\n" if plugin_so else ""
    extra = ""
    if contacts:
        extra = ("compute cc all contact/atom\ncompute nc all reduce sum c_cc\n"
                 "thermo_style custom step c_nc\nthermo_modify norm no\n")  # fmt: skip
    return head + f"""read_restart settled.restart
comm_modify vel yes
pair_style none
{pair}
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes exclude group wall wall
timestep 0.0001
fix 1 wall freeze
fix 2 grains nve/sphere
variable gx equal sin({omega}*time)
variable gy equal -cos({omega}*time)
fix 3 grains gravity 1.0 vector v_gx v_gy 0.0
{extra}thermo {max(steps // 5, 1)}
run {steps}
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--settle", type=float, default=1.5, help="settling time (tau)")
    parser.add_argument("--tilt", type=float, default=2.0,
                        help="rotation before the bed is saved (tau)")  # fmt: skip
    parser.add_argument("--plugin", default=None,
                        help="plugin .so to `plugin load` (default: the auto-loaded one)")  # fmt: skip  # noqa: E501
    args = parser.parse_args()

    scene = load_scene("mini", {"fill.settle_time": args.settle, "stages.equilibrate": 0.0,
                                "stages.production": args.tilt, "output.dump_interval": 0.0,
                                "output.average_interval": 0.0,
                                "output.thermo_interval": 0.5})  # fmt: skip
    n = grain_count(scene)
    variants = {
        "none": ("none", 0.0), "fused_A0": ("fused", 0.0), "fused_tiny": ("fused", 1e-12),
        "fused_A": ("fused", A_COH), "hyb_A0": ("hybrid", 0.0), "hyb_tiny": ("hybrid", 1e-12),
        "hyb_A": ("hybrid", A_COH),
    }  # fmt: skip
    times: dict[str, list[dict]] = {k: [] for k in variants}
    contacts: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = render(scene, Path(tmp) / "mini")
        deck = (run_dir / "in.drum").read_text()
        gran_args = re.search(r"^pair_style\s+gran/hooke/history\s+(.+)$", deck, re.M).group(1)
        omega = float(re.search(r"^variable\s+omega equal ([0-9.eE+-]+)", deck, re.M).group(1))
        (run_dir / "in.drum").write_text(deck + "\nwrite_restart settled.restart\n")
        lmp(run_dir, "in.drum")
        for name, (kind, a) in variants.items():
            (run_dir / f"in.{name}").write_text(
                variant_deck(pair_lines(kind, gran_args, a), args.steps, omega, args.plugin, False))
            if name in ("none", "fused_A"):
                (run_dir / f"in.count_{name}").write_text(
                    variant_deck(pair_lines(kind, gran_args, a), args.steps, omega, args.plugin,
                                 True))  # fmt: skip
                log = lmp(run_dir, f"in.count_{name}")
                block = log.rsplit("Step", 1)[1].split("Loop time")[0].split("\n")[1:]
                vals = [float(ln.split()[1]) for ln in block if ln.strip()]
                # contact/atom counts each touching pair twice; report pairs per atom
                contacts[name] = [v / 2 / (n + 0) for v in vals]
        for _ in range(args.repeats):
            for name in variants:
                times[name].append(last_loop(lmp(run_dir, f"in.{name}")))

    med = {k: {part: statistics.median(t[part] for t in v) for part in v[0]}
           for k, v in times.items()}  # fmt: skip

    def ratio(num: str, den: str, part: str) -> float:
        return statistics.median(a[part] / b[part] for a, b in zip(times[num], times[den]))

    result = {
        "grains": n, "steps": args.steps, "repeats": args.repeats, "A": A_COH, "sigma": SIGMA,
        "median_breakdown_s": med,
        "ratios_loop_over_none": {k: ratio(k, "none", "loop") for k in variants if k != "none"},
        "ratios_pair_over_none": {k: ratio(k, "none", "Pair") for k in variants if k != "none"},
        "contact_pairs_per_grain_during_run": {k: [round(x, 3) for x in v]
                                                for k, v in contacts.items()},  # fmt: skip
        "goal": GOAL,
        "note": ("fused_tiny/none is the cost of the cohesion kernel on identical grains and "
                 "steps; fused_A/none also contains the cohesive bed's extra contacts"),
    }
    for k in variants:
        m = med[k]
        print(f"{k:>10}: loop {m['loop']:.3f} s  Pair {m.get('Pair', 0):.3f}  "
              f"Neigh {m.get('Neigh', 0):.3f}  neighs/atom {m.get('neighs_per_atom', 0):.2f}")
    for k, v in result["ratios_loop_over_none"].items():
        print(f"loop {k}/none = {v:.3f}   Pair {result['ratios_pair_over_none'][k]:.3f}")
    print(f"goal: cohesive/cohesionless <= {GOAL}")
    print("contact pairs per grain:", result["contact_pairs_per_grain_during_run"])
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "cohesion_cost.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
