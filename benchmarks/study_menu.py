"""The user's menu, accuracy against cost for all the studies at once.

Reads runs/results/study_{stiffness,sampling,adaptive,size}.json and contact_resolution.csv (no
simulations) and writes runs/results/accuracy_menu.{json,png}:

* accuracy of a setting = the largest deviation of its observables (theta_top, delta_theta,
  delta/R, flowing-layer thickness; size study: flowing layer / R) from the most expensive
  setting of its study, in units of the combined jackknife error (<= 2: within error bars);
* cost = CPU seconds of the run that produced the result (LAMMPS loop time x %CPU/100): CPU per
  tau x rotation time (+ settling), so that equilibration and averaging time count too;
* the single-collision e_n error of contact_resolution.csv against CPU per tau, as a second
  panel (it has no statistical error: the y axis is the relative error itself).

drumlmp/accuracy.py reads the JSON for `drumlmp info` (atom_steps_per_cpu_second, entries).

    .venv/bin/python benchmarks/study_menu.py
"""

from __future__ import annotations

import csv
import json
import math
import statistics

import study_common as sc  # a sibling: the script's folder is on sys.path

from drumlmp.jsonfiles import json_safe  # noqa: E402


def load(name: str) -> dict | None:
    path = sc.RESULTS / name
    return json.loads(path.read_text()) if path.exists() else None


def main() -> None:
    entries, rates = [], []
    st = load("study_stiffness.json")
    if st:
        t0, t1 = st["window"]
        for r in st["rows"]:
            study = ("replica" if "seed" in r["case"] else
                     "timestep" if "_n" in r["case"] else "stiffness")
            settle = 8.0 * r["cpu_s_per_tau"]
            entries.append({
                "label": f"kn {r['kn']:.0e}, {r['steps_per_collision']:.0f} steps/collision",
                "study": study, "case": r["case"],
                "setting": {"kn": r["kn"], "gamma_n": r["gamma_n"], "dt": r["dt"],
                            "steps_per_collision": r["steps_per_collision"], "radius": 16.0,
                            "averaging_tau": [t0, t1]},
                "cpu_s_per_tau": r["cpu_s_per_tau"], "cpu_s": r["cpu_s_per_tau"] * t1 + settle,
                "cost_ratio": r["cost_ratio"], "max_dev_sigma": r["max_dev"],
                "dev_sigma": {k: r[k + "_dev"] for k in sc.MAIN_KEYS}})
            rates.append(r["n_atoms"] / r["dt"] / r["cpu_s_per_tau"])
    sa = load("study_sampling.json")
    if sa:
        ref_cost = sa["t_end"] * sa["cpu_s_per_tau"]
        for r in sa["rows"]:
            entries.append({
                "label": f"{r['start']}, average {r['span']:g} tau", "study": "sampling",
                "setting": {"kn": 2e5, "steps_per_collision": 49.7, "radius": 16.0,
                            "t_start": r["t_start"], "span": r["span"]},
                "cpu_s_per_tau": sa["cpu_s_per_tau"],
                "cpu_s": r["cpu_s"] + 8.0 * sa["cpu_s_per_tau"],  # + the 8 tau of settling
                "cost_ratio": r["cpu_s"] / ref_cost, "max_dev_sigma": r["max_dev"],
                "dev_sigma": {k: r[k + "_dev"] for k in sc.MAIN_KEYS}})
    ad = load("study_adaptive.json")
    if ad:
        for r in ad["rows"]:
            entries.append({
                "label": f"stop when steady ({r['t_stop']:g} tau), average {r['production']:g} tau",
                "study": "stop when steady", "case": r["case"],
                "setting": {"kn": 2e5, "steps_per_collision": 49.7, "radius": 16.0,
                            "t_start": r["t_stop"], "span": r["production"]},
                "cpu_s_per_tau": r["cpu_s_per_tau"],
                "cpu_s": r["cpu_s_per_tau"] * (r["t_stop"] + r["production"] + 8.0),
                "max_dev_sigma": max(r[k + "_dev_sigma"] for k in sc.MAIN_KEYS),
                "dev_sigma": {k: r[k + "_dev_sigma"] for k in sc.MAIN_KEYS}})
    sz = load("study_size.json")
    if sz:
        ref = max(r["cpu_s_per_tau"] for r in sz["rows"])
        for r in sz["rows"]:
            dev = r.get("max_dev_same_fr")
            if dev is None or (isinstance(dev, float) and math.isnan(dev)):
                dev = r.get("max_dev_same_omega")
            entries.append({
                "label": f"R {r['radius']:g} W {r['width']:g}, Omega {r['omega']:g}",
                "study": "size", "case": r["case"],
                "setting": {"kn": r["kn"], "radius": r["radius"], "width": r["width"],
                            "omega": r["omega"], "froude": r["froude"],
                            "steps_per_collision": 49.7},
                "cpu_s_per_tau": r["cpu_s_per_tau"],
                "cpu_s": r["cpu_s_per_tau"] * (r["window"][1] + 8.0),
                "cost_ratio": r["cpu_s_per_tau"] / ref, "max_dev_sigma": dev,
                "max_dev_same_omega_sigma": r.get("max_dev_same_omega"),
                "max_dev_same_fr_sigma": r.get("max_dev_same_fr")})
            rates.append(r["n_atoms"] / r["dt"] / r["cpu_s_per_tau"])
    contact = []
    with open(sc.RESULTS / "contact_resolution.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            contact.append({"steps_per_collision": float(r["steps_per_collision"]),
                            "e_n_rel_error": float(r["e_n_rel_error"]),
                            "cpu_s_per_tau_mini": float(r["cpu_s_per_tau_mini"])})
    out = {"what": "accuracy (largest deviation from the most expensive setting of each study, "
                   "in units of the combined jackknife error) against cost (CPU s of the run)",
           "atom_steps_per_cpu_second": statistics.median(rates) if rates else None,
           "steady_time_tau": sa["t_steady"] if sa else None,
           "entries": entries, "contact_resolution": contact}
    (sc.RESULTS / "accuracy_menu.json").write_text(json.dumps(json_safe(out), indent=1) + "\n")
    plot(entries, contact)
    for e in sorted(entries, key=lambda e: e["cpu_s"]):
        d = e["max_dev_sigma"]
        print(f"{e['study']:>9}  {e['label']:<42} {e['cpu_s']:8.1f} CPU s  "
              f"{'' if d is None else f'{d:5.1f} sigma'}")


def plot(entries, contact) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [2, 1]})
    marks = {"stiffness": "o", "timestep": "^", "sampling": "s", "size": "D", "replica": "x",
             "stop when steady": "*"}
    for i, study in enumerate(marks):
        es = [e for e in entries if e["study"] == study and e["max_dev_sigma"] is not None]
        if not es:
            continue
        ax.scatter([e["cpu_s"] for e in es], [max(e["max_dev_sigma"], 0.03) for e in es],
                   marker=marks[study], color=f"C{i}", label=study, s=36)
        for e in es:
            ax.annotate(e["label"], (e["cpu_s"], max(e["max_dev_sigma"], 0.03)), fontsize=5.5,
                        xytext=(3, 2), textcoords="offset points")
    ax.axhline(2.0, color="k", ls=":", lw=0.8)
    ax.text(0.01, 2.1, "2 sigma: within error bars", fontsize=7,
            transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU seconds of the run (LAMMPS loop x %CPU)")
    ax.set_ylabel("largest deviation from the study's most expensive setting [sigma]")
    ax.set_title("accuracy menu (points at 0.03: the reference itself)", fontsize=9)
    ax.legend(fontsize=8)
    bx.loglog([c["cpu_s_per_tau_mini"] for c in contact],
              [abs(c["e_n_rel_error"]) for c in contact], "ko-")
    for c in contact:
        bx.annotate(f"{c['steps_per_collision']:g}", (c["cpu_s_per_tau_mini"],
                                                      abs(c["e_n_rel_error"])), fontsize=7)
    bx.set_xlabel("CPU s per tau, mini drum (contact_resolution.csv)")
    bx.set_ylabel("|e_n / e_exact - 1| of one collision")
    bx.set_title("contact resolution: steps per collision (labels)", fontsize=9)
    fig.tight_layout()
    fig.savefig(sc.RESULTS / "accuracy_menu.png", dpi=100)


if __name__ == "__main__":
    main()
