"""What cohesion costs on a settled mini-drum bed: fused pair style, hybrid/overlay, the peers.

The mini scene (A = 0) is rendered and settled once; its bed is saved with write_restart.
Every variant then starts from that restart and runs the same steps under rotating gravity
(each a `lmp -in` run, variants alternated, repeated; medians of Pair and loop times, and the
spread of every ratio over the repeats):

  none        pair gran/hooke/history alone (the cohesionless reference)
  fused_A0    gran/hooke/history/gauss, A = 0 (must cost what `none` costs)
  fused_tiny  gran/hooke/history/gauss, A = 1e-12: every Gaussian evaluated, but the grains
              follow the cohesionless trajectory -> the well's own cost, same grains/steps
  fused_A     gran/hooke/history/gauss, A = 0.1 (cohesive dynamics: more contacts)
  hyb_A0      hybrid/overlay gran/hooke/history + gauss/cohesion 3, all A = 0
  hyb_tiny    the same with A = 1e-12
  hyb_A       the same with A = 0.1 (what contact.j2 rendered before the fused style)
  dmt_A       LAMMPS's own cohesive contact, pair granular dmt (Hertz + a constant pull),
              with our pull-off force (4 pi gamma R = sqrt(2/e) A / sigma) and a Hertz
              stiffness equal to k_n at the overlap k_n would need to carry that force
  jkr_A       pair granular jkr, the same pull-off (3 pi gamma R) and modulus
  none_gconst, fused_A_gconst   none and fused_A under a constant gravity vector: what the
              energy and virial tallied on every step under variable gravity cost
  none_grot, fused_tiny_grot, fused_A_grot, dmt_A_grot, jkr_A_grot   the same decks with the
              plugin's fix gravity/rotating instead of fix gravity with variables (what
              drumlmp renders for a cohesive scene): the same forces, energy and virial on
              thermo steps only

With --plugin-dir LABEL=DIR (repeatable) the fused variants also run with the plugin of that
folder (a DRUMLMP_PLUGIN_DIR, e.g. an older or a -march build), as fused_tiny@LABEL etc.
--min-seconds sets the steps so that the `none` loop lasts at least that long.
Also counts the touching pairs (compute contact/atom) in none and fused_A: with A = 0.1 the
bed holds about twice as many contacts, and each costs a full Hookean-history evaluation.
Writes runs/results/cohesion_cost.json.

    .venv/bin/python benchmarks/bench_cohesion_cost.py [--repeats 5] [--min-seconds 5]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp.lammps_env import child_env, lmp_path
from drumlmp.lammps_log import breakdown, thermo_runs
from drumlmp.physics import grain_count
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
GOAL = 1.25  # the well's own cost (fused_tiny / none)
A_COH = 0.1
SIGMA = 0.01


def lmp(run_dir: Path, deck: str, plugin_dir: str | None = None) -> str:
    env = child_env()
    if plugin_dir:
        env["DRUMLMP_PLUGIN_DIR"] = plugin_dir
    subprocess.run([str(lmp_path()), "-in", deck, "-screen", "none", "-log", f"log.{deck}"],
                   cwd=run_dir, env=env, check=True)  # fmt: skip
    return (run_dir / f"log.{deck}").read_text()


def peer_lines(model: str, gran_args: str, a: float) -> str:
    """pair granular dmt/jkr with our pull-off force and contact stiffness (see the docstring)."""
    kn, kt, gamma_n, _gamma_t, mu, _damp = (float(v) for v in gran_args.split())
    r_eff = 0.25  # d = 1 grains
    pull_off = math.sqrt(2.0 / math.e) * a / SIGMA
    gamma = pull_off / ((4.0 if model == "dmt" else 3.0) * math.pi * r_eff)
    overlap = pull_off / kn
    e_eff = kn / (2.0 * math.sqrt(r_eff * overlap))  # dF/d(delta) of 4/3 E R^1/2 delta^3/2
    nu = 0.3
    young = 2.0 * (1.0 - nu * nu) * e_eff  # E_eff = E / (2 (1 - nu^2)) for like grains
    return ("pair_style granular\n"
            f"pair_coeff * * {model} {young:.6g} {gamma_n} {nu} {gamma:.6g} "
            f"tangential linear_history {kt} 0.0 {mu} damping mass_velocity")  # fmt: skip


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


def pair_for(kind: str, gran_args: str, a: float) -> str:
    """The pair lines of a variant kind: none, fused, hybrid, or the peers dmt and jkr."""
    if kind in ("dmt", "jkr"):
        return peer_lines(kind, gran_args, a)
    return pair_lines(kind, gran_args, a)


GRAVITY = {
    "variable": "fix 3 grains gravity 1.0 vector v_gx v_gy 0.0",
    "constant": "fix 3 grains gravity 1.0 vector 0.0 -1.0 0.0",
    "rotating": "fix 3 grains gravity/rotating 1.0 {omega}",
}


# a variant's name ends in the suffix of its gravity (none for the variables)
GRAVITY_SUFFIX = {"constant": "_gconst", "rotating": "_grot", "variable": ""}


def gravity_of(name: str) -> str:
    """The gravity a variant runs under, from its name's suffix (before any @LABEL)."""
    base = name.split("@", 1)[0]
    return next(kind for kind, suffix in GRAVITY_SUFFIX.items() if base.endswith(suffix))


def variant_deck(pair: str, steps: int, omega: float, plugin_so: str | None, contacts: bool,
                 gravity_kind: str = "variable") -> str:
    head = f"plugin load {plugin_so}\n" if plugin_so else ""
    # gravity through equal-style variables (the drum's rotation) makes LAMMPS tally energy
    # and virial on every step; a constant vector does not (the *_gconst variants: what that
    # costs; over these few tau the bed turns by < 3 degrees, so the work is the same), nor
    # does the plugin's fix gravity/rotating (the *_grot variants: the same forces)
    gravity = GRAVITY[gravity_kind].format(omega=omega)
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
{gravity}
{extra}thermo {max(steps // 5, 1)}
run {steps}
"""


def mini_bed_scene(settle: float = 1.5, tilt: float = 2.0):
    """The mini scene, settled for ``settle`` tau and rotated for ``tilt`` tau, no output."""
    return load_scene("mini", {"fill.settle_time": settle, "stages.equilibrate": 0.0,
                               "stages.production": tilt, "output.dump_interval": 0.0,
                               "output.average_interval": 0.0,
                               "output.thermo_interval": 0.5})  # fmt: skip


def settled_bed(scene, run_dir: Path) -> tuple[Path, str, float]:
    """Render and run ``scene`` into ``run_dir``, saving its bed as settled.restart; returns
    the run directory, the deck's gran/hooke/history arguments and its Omega."""
    run_dir = render(scene, run_dir)
    deck = (run_dir / "in.drum").read_text()
    gran_args = re.search(r"^pair_style\s+gran/hooke/history\s+(.+)$", deck, re.M).group(1)
    omega = float(re.search(r"^variable\s+omega equal ([0-9.eE+-]+)", deck, re.M).group(1))
    (run_dir / "in.drum").write_text(deck + "\nwrite_restart settled.restart\n")
    lmp(run_dir, "in.drum")
    return run_dir, gran_args, omega


def cached_bed(root: Path) -> tuple[Path, dict]:
    """The settled mini bed kept in root/mini (settled on first use, then reused) and its
    deck's numbers, {"gran": gran/hooke/history arguments, "omega": Omega}, in root/meta.json."""
    run_dir, meta_file = root / "mini", root / "meta.json"
    if not (run_dir / "settled.restart").exists() or not meta_file.exists():
        _, gran, omega = settled_bed(mini_bed_scene(), run_dir)
        meta_file.write_text(json.dumps({"gran": gran, "omega": omega}))
    return run_dir, json.loads(meta_file.read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--min-seconds", type=float, default=5.0,
                        help="steps so that the `none` loop lasts at least this long")  # fmt: skip
    parser.add_argument("--settle", type=float, default=1.5, help="settling time (tau)")
    parser.add_argument("--tilt", type=float, default=2.0,
                        help="rotation before the bed is saved (tau)")  # fmt: skip
    parser.add_argument("--plugin-dir", action="append", default=[], metavar="LABEL=DIR",
                        help="also run the fused variants with this plugin folder")  # fmt: skip
    parser.add_argument("--only", default="",
                        help="comma-separated variant names (default: all)")  # fmt: skip
    parser.add_argument("--output", default=str(RESULTS / "cohesion_cost.json"))
    args = parser.parse_args()
    extra_dirs = dict(item.split("=", 1) for item in args.plugin_dir)

    scene = mini_bed_scene(args.settle, args.tilt)
    n = grain_count(scene)
    base = {
        "none": ("none", 0.0, None), "fused_A0": ("fused", 0.0, None),
        "fused_tiny": ("fused", 1e-12, None), "fused_A": ("fused", A_COH, None),
        "hyb_A0": ("hybrid", 0.0, None), "hyb_tiny": ("hybrid", 1e-12, None),
        "hyb_A": ("hybrid", A_COH, None), "dmt_A": ("dmt", A_COH, None),
        "jkr_A": ("jkr", A_COH, None), "none_gconst": ("none", 0.0, None),
        "fused_A_gconst": ("fused", A_COH, None), "none_grot": ("none", 0.0, None),
        "fused_tiny_grot": ("fused", 1e-12, None), "fused_A_grot": ("fused", A_COH, None),
        "dmt_A_grot": ("dmt", A_COH, None), "jkr_A_grot": ("jkr", A_COH, None),
    }  # fmt: skip
    variants = dict(base)
    for label, folder in extra_dirs.items():
        for name in ("fused_A0", "fused_tiny", "fused_A", "fused_tiny_grot", "fused_A_grot"):
            kind, a, _ = base[name]
            variants[f"{name}@{label}"] = (kind, a, os.path.abspath(folder))
    if args.only:
        keep = {"none", *args.only.split(",")}
        variants = {k: v for k, v in variants.items() if k in keep}

    times: dict[str, list[dict]] = {k: [] for k in variants}
    contacts: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        run_dir, gran_args, omega = settled_bed(scene, Path(tmp) / "mini")

        # calibrate: steps for a `none` loop of at least --min-seconds
        (run_dir / "in.calib").write_text(
            variant_deck(pair_for("none", gran_args, 0.0), 2000, omega, None, False))
        loop = breakdown(lmp(run_dir, "in.calib"))["loop"]
        steps = max(2000, int(math.ceil(args.min_seconds / loop * 2000 / 1000.0)) * 1000)
        for name, (kind, a, _) in variants.items():
            pair = pair_for(kind, gran_args, a)
            (run_dir / f"in.{name}").write_text(
                variant_deck(pair, steps, omega, None, False, gravity_of(name)))
            if name in ("none", "fused_A"):
                (run_dir / f"in.count_{name}").write_text(
                    variant_deck(pair, steps, omega, None, True))
                lmp(run_dir, f"in.count_{name}")
                vals = thermo_runs(run_dir / f"log.in.count_{name}")[-1]["c_nc"]
                # contact/atom counts each touching pair twice; report pairs per atom
                contacts[name] = [v / 2 / n for v in vals]
        for rep in range(args.repeats):
            for name, (_, _, folder) in variants.items():
                times[name].append(breakdown(lmp(run_dir, f"in.{name}", folder)))
            print(f"repeat {rep + 1}/{args.repeats} done", flush=True)

    med = {k: {part: statistics.median(t[part] for t in v) for part in v[0]}
           for k, v in times.items()}  # fmt: skip

    def ratios(num: str, den: str, part: str) -> list[float]:
        return [a[part] / b[part] for a, b in zip(times[num], times[den])]

    def summary(num: str, den: str, part: str) -> dict:
        r = ratios(num, den, part)
        return {"median": statistics.median(r), "min": min(r), "max": max(r)}

    others = [k for k in variants if k != "none"]
    result = {
        "grains": n, "steps": steps, "repeats": args.repeats, "A": A_COH, "sigma": SIGMA,
        "plugin_dirs": extra_dirs,
        "median_breakdown_s": med,
        # every repeat's loop time, in the order run, so any ratio can be formed afterwards
        "loop_s": {k: [t["loop"] for t in v] for k, v in times.items()},
        "ratios_loop_over_none": {k: summary(k, "none", "loop") for k in others},
        "ratios_pair_over_none": {k: summary(k, "none", "Pair") for k in others},
        "atom_step_rate_M": {k: n * steps / m["loop"] / 1e6 for k, m in med.items()},
        "contact_pairs_per_grain_during_run": {k: [round(x, 3) for x in v]
                                                for k, v in contacts.items()},  # fmt: skip
        "goal_well_cost": GOAL,
        "note": ("fused_tiny/none is the well's own cost on identical grains and steps; "
                 "fused_A/none also contains the cohesive bed's extra contacts; dmt_A and "
                 "jkr_A are pair granular with our pull-off force"),
    }  # fmt: skip
    for k in variants:
        m = med[k]
        print(f"{k:>22}: loop {m['loop']:.3f} s  Pair {m.get('Pair', 0):.3f}  "
              f"Neigh {m.get('Neigh', 0):.3f}  neighs/atom {m.get('neighs_per_atom', 0):.2f}")
    for k in others:
        r, q = result["ratios_loop_over_none"][k], result["ratios_pair_over_none"][k]
        print(f"loop {k}/none = {r['median']:.3f} ({r['min']:.3f}-{r['max']:.3f})   "
              f"Pair {q['median']:.3f}")
    # ratios between variants under the same gravity, and what a user of each deck feels
    pairs = [("dmt_A", "fused_A"), ("jkr_A", "fused_A"), ("dmt_A_grot", "fused_A_grot"),
             ("jkr_A_grot", "fused_A_grot"),
             ("dmt_A", "fused_A_grot"), ("fused_tiny_grot", "none_grot"),
             ("fused_A_grot", "none_grot"), ("fused_A_grot", "fused_A"),
             ("none_grot", "none"), ("fused_tiny_grot", "fused_tiny")]
    for label in extra_dirs:
        pairs += [(f"fused_tiny_grot@{label}", "none_grot"), (f"fused_A_grot@{label}", "none_grot")]
    for num, den in pairs:
        if num in times and den in times:
            r = summary(num, den, "loop")
            result[f"{num}_over_{den}_loop"] = r
            print(f"{num} / {den} (loop) = {r['median']:.3f} ({r['min']:.3f}-{r['max']:.3f})")
    print("contact pairs per grain:", result["contact_pairs_per_grain_during_run"])
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
