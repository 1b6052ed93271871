"""Contact stiffness kn and time step against the drum's observables and cost.

The mini drum (1782 grains, R = 16 d, W = 5 d, Omega = 0.02/tau, A = 0) from the same settled
start, 80 tau of rotation with dumps every 0.5 tau, at
  * kn = 2e5 (the paper's; the reference), 2e4 and 2e3 mg/d with dt = 1e-4 sqrt(2e5/kn) (49.7
    steps per collision) and gamma_n = 50 sqrt(kn/2e5), which keeps gamma_n t_c and hence
    e_n = 0.883 (at fixed gamma_n, e_n = exp(-gamma_n t_c/2) would fall to 0.675 at 2e4 and
    0.29 at 2e3: a change of dissipation, not of stiffness);
  * kn = 2e5 with dt = 2.5e-4 and 5e-4 (19.9 and 9.9 steps per collision).
Every run is averaged over the same window [t_w, 80 tau], t_w the latest steady time the
detector (drumlmp/analysis/steady.py) finds in any of them, and over the mini preset's own
window [10, 20] tau. Deviations from the reference are in units of the combined jackknife error.
Cost: CPU seconds per tau of rotation (LAMMPS loop time x %CPU/100).

Writes runs/results/study_stiffness.{json,csv,png}; prints the conclusion.

    .venv/bin/python benchmarks/study_stiffness.py          # runs what is missing, serially
"""

from __future__ import annotations

import csv
import json
import math

import study_common as sc  # a sibling: the script's folder is on sys.path

from drumlmp.jsonfiles import json_safe  # noqa: E402

REF = "kn2e5"
NBLOCKS = 8  # jackknife blocks of the common window (>= one correlation time each)


def main() -> None:
    from drumlmp import physics
    from drumlmp.scene import load_scene

    cases = {**sc.stiffness_cases(), **sc.replica_cases()}
    costs = {name: sc.run_case(name, over) for name, over in cases.items()}
    steady, ends = {}, {}
    for name in cases:
        ds = sc.production(sc.RUNS / name)
        steady[name] = sc.steady_of_run(sc.RUNS / name, ds)
        ends[name] = ds.t_span[1]
    t_w = max(s["t_steady"] for s in steady.values())
    t_end = min(ends.values())
    if not math.isfinite(t_w) or t_w > t_end - 20:
        t_w = t_end / 2  # not steady everywhere: fall back to the second half
    rows = []
    for name, over in cases.items():
        scene = load_scene("mini", over)
        nums = physics.scene_numbers(scene)
        win = sc.window_summary(sc.RUNS / name, (t_w, t_end), NBLOCKS)
        mini = sc.window_summary(sc.RUNS / name, (10.0, 20.0), 5)
        rows.append({"case": name, "kn": scene.contact.kn, "gamma_n": scene.contact.gamma_n,
                     "dt": scene.numerics.dt, "steps_per_collision": nums.steps_per_collision,
                     "e_n": nums.restitution, "cpu_s_per_tau": costs[name]["cpu_s_per_tau"],
                     "n_atoms": costs[name]["n_atoms"],
                     "t_steady": steady[name]["t_steady"],
                     "t_steady_angle": steady[name]["series"]["overall_angle"]["t_steady"],
                     "t_steady_ke": steady[name]["series"]["kinetic_energy"]["t_steady"],
                     "window": [win["t0"], win["t1"]],
                     **{k: win[k] for k in win if k.split("_err")[0] in sc.KEYS},
                     **{"mini_" + k: mini[k] for k in mini if k.split("_err")[0] in sc.KEYS}})
    ref = next(r for r in rows if r["case"] == REF)
    for r in rows:
        for k in sc.KEYS:
            r[k + "_dev"] = sc.deviation(r[k], ref[k], r[k + "_err"], ref[k + "_err"]) \
                if r is not ref else 0.0
            r["mini_" + k + "_dev"] = sc.deviation(r["mini_" + k], ref[k], r["mini_" + k + "_err"],
                                                   ref[k + "_err"])
        r["max_dev"] = max(r[k + "_dev"] for k in sc.MAIN_KEYS)
        r["cost_ratio"] = r["cpu_s_per_tau"] / ref["cpu_s_per_tau"]
    seeds = seed_check(rows)
    write(rows, steady, t_w, t_end, seeds)
    conclude(rows, t_w, t_end, seeds)


def seed_check(rows) -> list[dict]:
    """Same state point from two packings: |x1 - x2| in combined jackknife errors, and the
    two-seed mean with an error that includes the seed-to-seed spread."""
    by = {r["case"]: r for r in rows}
    out = []
    for a, b in (("kn2e5", "kn2e5_seed2"), ("kn2e4", "kn2e4_seed2")):
        if a in by and b in by:
            ra, rb = by[a], by[b]
            for k in sc.MAIN_KEYS:
                mean = (ra[k] + rb[k]) / 2
                jack = math.hypot(ra[k + "_err"], rb[k + "_err"]) / 2
                spread = abs(ra[k] - rb[k]) / 2  # a 1-dof estimate of the mean's error
                out.append({"pair": f"{a}/{b}", "key": k, "a": ra[k], "b": rb[k],
                            "z": sc.deviation(ra[k], rb[k], ra[k + "_err"], rb[k + "_err"]),
                            "mean": mean, "mean_err": max(jack, spread)})
    if any(c["pair"] == "kn2e5/kn2e5_seed2" for c in out) and \
            any(c["pair"] == "kn2e4/kn2e4_seed2" for c in out):
        for k in sc.MAIN_KEYS:
            a = next(c for c in out if c["pair"] == "kn2e5/kn2e5_seed2" and c["key"] == k)
            b = next(c for c in out if c["pair"] == "kn2e4/kn2e4_seed2" and c["key"] == k)
            out.append({"pair": "seed means kn2e4 vs kn2e5", "key": k, "a": a["mean"],
                        "b": b["mean"], "z": sc.deviation(a["mean"], b["mean"], a["mean_err"],
                                                          b["mean_err"]),
                        "mean": math.nan, "mean_err": math.nan})
    return out


def write(rows, steady, t_w, t_end, seeds) -> None:
    out = {"study": "stiffness and time step", "reference": REF,
           "window": [t_w, t_end], "nblocks": NBLOCKS,
           "observables": list(sc.MAIN_KEYS),
           "deviation_unit": "|x - x_ref| / sqrt(err^2 + err_ref^2), jackknife errors",
           "gamma_n_rule": "gamma_n = 50 sqrt(kn/2e5): keeps e_n = 0.883",
           "dt_rule": "dt = 1e-4 sqrt(2e5/kn): keeps 49.7 steps per collision",
           "rows": rows, "seed_check": seeds,
           "steady": {k: sc.strip_scan(v) for k, v in steady.items()}}
    sc.RESULTS.mkdir(parents=True, exist_ok=True)
    text = json.dumps(json_safe(out), indent=1) + "\n"
    (sc.RESULTS / "study_stiffness.json").write_text(text)
    flat = [{k: (v if not isinstance(v, list) else f"{v[0]:g}-{v[1]:g}") for k, v in r.items()}
            for r in rows]
    with open(sc.RESULTS / "study_stiffness.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(flat[0]))
        w.writeheader()
        w.writerows(flat)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sc.MAIN_KEYS
    fig, axes = plt.subplots(1, len(keys) + 1, figsize=(4 * (len(keys) + 1), 3.6))
    soft = [r for r in rows if "_n" not in r["case"] and "seed" not in r["case"]]
    dts = [r for r in rows if r["case"].startswith("kn2e5") and "seed" not in r["case"]]
    reps = [r for r in rows if "seed" in r["case"]]
    for ax, k in zip(axes, keys):
        ax.errorbar([r["kn"] for r in soft], [r[k] for r in soft],
                    [r[k + "_err"] for r in soft], fmt="o-", capsize=3,
                    label=f"window {t_w:g}-{t_end:g} tau")
        ax.errorbar([r["kn"] * 1.08 for r in soft], [r["mini_" + k] for r in soft],
                    [r["mini_" + k + "_err"] for r in soft], fmt="s--", capsize=3, alpha=0.6,
                    label="mini window 10-20 tau")
        if reps:
            ax.errorbar([r["kn"] * 0.92 for r in reps], [r[k] for r in reps],
                        [r[k + "_err"] for r in reps], fmt="x", color="C3", capsize=3,
                        label="other packing (fill.seed)")
        ax.set_xscale("log")
        ax.set_xlabel("kn [mg/d] (49.7 steps/collision, e_n 0.883)")
        ax.set_title(k, fontsize=9)
        ax2 = ax.twiny()
        ax2.errorbar([r["steps_per_collision"] for r in dts], [r[k] for r in dts],
                     [r[k + "_err"] for r in dts], fmt="^:", color="C2", capsize=3,
                     label="kn 2e5, dt varied")
        ax2.set_xscale("log")
        ax2.set_xlabel("steps per collision (kn 2e5)", fontsize=7, color="C2")
    axes[0].legend(fontsize=6, loc="best")
    ax = axes[-1]
    for r in rows:
        ax.loglog(r["cpu_s_per_tau"], max(r["max_dev"], 0.05), "o")
        ax.annotate(r["case"], (r["cpu_s_per_tau"], max(r["max_dev"], 0.05)), fontsize=7)
    ax.axhline(2.0, color="k", ls=":", lw=0.8)
    ax.set_xlabel("CPU s per tau (mini drum)")
    ax.set_ylabel("largest deviation from kn 2e5 [sigma]")
    fig.tight_layout()
    fig.savefig(sc.RESULTS / "study_stiffness.png", dpi=100)


def conclude(rows, t_w, t_end, seeds) -> None:
    print(f"common averaging window {t_w:g}-{t_end:g} tau (latest steady time of the runs)")
    head = f"{'case':>11} {'kn':>7} {'dt':>9} {'N_c':>5} {'CPU/tau':>8} {'t_s':>5}  " + \
        "  ".join(f"{k:>22}" for k in sc.MAIN_KEYS) + "  max dev"
    print(head)
    for r in rows:
        vals = "  ".join(f"{r[k]:8.3f}+-{r[k + '_err']:6.3f} ({r[k + '_dev']:4.1f})"
                         for k in sc.MAIN_KEYS)
        print(f"{r['case']:>11} {r['kn']:7.0e} {r['dt']:9.3g} {r['steps_per_collision']:5.1f} "
              f"{r['cpu_s_per_tau']:8.3f} {r['t_steady']:5.1f}  {vals}  {r['max_dev']:.1f}")
    for c in seeds:
        print(f"  {c['pair']:>26} {c['key']:>24}: {c['a']:8.3f} vs {c['b']:8.3f} "
              f"({c['z']:.1f} sigma)")
    ok = [r["case"] for r in rows if r["case"] != REF and r["max_dev"] <= 2.0
          and "seed" not in r["case"]]
    bad = [r["case"] for r in rows if r["case"] != REF and r["max_dev"] > 2.0
           and "seed" not in r["case"]]
    print(f"within 2 sigma of kn = 2e5, dt = 1e-4 on all of {', '.join(sc.MAIN_KEYS)}: "
          f"{', '.join(ok) or 'none'}; outside: {', '.join(bad) or 'none'}")


if __name__ == "__main__":
    main()
