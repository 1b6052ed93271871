"""Drum size R/d = 10, 16, 24 (W = 5 d; one W = 10 d check) against the
observables and the cost, and whether a small drum still shows the paper's trend (theta_top
rising with Omega).

Per size two rotation rates at the same Omega (0.01 and 0.02 /tau) and two at the mini's
Froude numbers Fr = R Omega^2 / g = 6.4e-3 and 1.6e-3 (at R = 16 these coincide). All at the
softened contact chosen by study_stiffness (--kn, default 2e4 with gamma_n and dt scaled so
that e_n = 0.883 and 49.7 steps per collision), equilibrate 0 and 60 tau of production with
dumps every 0.5 tau; each run is averaged from its own steady time (drumlmp/analysis/steady.py)
to the end. Reference (the most expensive setting): R = 24 d.

Writes runs/results/study_size.{json,csv,png}; prints the conclusion.

    .venv/bin/python benchmarks/study_size.py [--kn 2e4] [--width]
"""

from __future__ import annotations

import argparse
import csv
import json
import math

import study_common as sc  # a sibling: the script's folder is on sys.path

from drumlmp.jsonfiles import json_safe  # noqa: E402

OBS = ("theta_top", "delta_theta", "overall_angle", "delta_over_R", "flowing_layer_over_R")


def analyse(name: str, over: dict, cost: dict) -> dict:
    from drumlmp.scene import load_scene

    scene = load_scene("mini", over)
    run_dir = sc.RUNS / name
    ds = sc.production(run_dir)
    st = sc.steady_of_run(run_dir, ds)
    t_end = ds.t_span[1]
    t_s = st["t_steady"]
    start = t_s if math.isfinite(t_s) and t_s <= t_end - 15.0 else t_end / 2
    span = t_end - start
    w = sc.window_summary(run_dir, (start, t_end), int(max(2, min(10, span // 3))))
    R = scene.drum.radius
    row = {"case": name, "radius": R, "width": scene.drum.width, "omega": scene.drum.omega,
           "froude": R * scene.drum.omega**2, "kn": scene.contact.kn, "dt": scene.numerics.dt,
           "n_atoms": cost["n_atoms"], "cpu_s_per_tau": cost["cpu_s_per_tau"],
           "t_steady": t_s, "t_steady_revolutions": t_s * scene.drum.omega / (2 * math.pi),
           "limiting": st["limiting"], "window": [start, t_end],
           **{k: w[k] for k in w if k.split("_err")[0] in sc.KEYS}}
    row["flowing_layer_over_R"] = w["flowing_layer_thickness"] / R
    row["flowing_layer_over_R_err"] = w["flowing_layer_thickness_err"] / R
    return row


def trends(rows: list[dict]) -> list[dict]:
    """theta_top(high Omega) - theta_top(low Omega) per size and pairing, in sigma."""
    out = []
    for R in sorted({r["radius"] for r in rows if r["width"] == 5.0}):
        by_om = {r["omega"]: r for r in rows if r["radius"] == R and r["width"] == 5.0}
        fr_hi, fr_lo = (round(math.sqrt(sc.FR_MINI / R), 5),
                        round(math.sqrt(sc.FR_MINI / 4 / R), 5))
        for label, (lo, hi) in (("same Omega 0.01 -> 0.02", (0.01, 0.02)),
                                ("same Fr 1.6e-3 -> 6.4e-3", (fr_lo, fr_hi))):
            if lo in by_om and hi in by_om:
                a, b = by_om[lo], by_om[hi]
                for k in ("theta_top", "delta_theta"):
                    diff = b[k] - a[k]
                    err = math.hypot(a[k + "_err"], b[k + "_err"])
                    out.append({"radius": R, "pairing": label, "key": k, "omega_lo": lo,
                                "omega_hi": hi, "diff": diff, "err": err,
                                "z": diff / err if err > 0 else math.nan})
    return out


def deviations(rows: list[dict]) -> None:
    """Deviation of each (R, pairing) from R = 24 at the same Omega or the same Fr [sigma]."""
    ref_R = max(r["radius"] for r in rows)
    refs = [r for r in rows if r["radius"] == ref_R and r["width"] == 5.0]
    for r in rows:
        same_om = next((q for q in refs if abs(q["omega"] - r["omega"]) < 1e-9), None)
        same_fr = next((q for q in refs if abs(q["froude"] / r["froude"] - 1) < 0.01), None)
        for tag, q in (("same_omega", same_om), ("same_fr", same_fr)):
            if q is None:
                r[f"max_dev_{tag}"] = math.nan
                continue
            devs = {k: sc.deviation(r[k], q[k], r[k + "_err"], q[k + "_err"]) for k in OBS}
            for k, v in devs.items():
                r[f"{k}_dev_{tag}"] = v if q is not r else 0.0
            r[f"max_dev_{tag}"] = max(devs.values()) if q is not r else 0.0
    for r in rows:  # the wider drum against W = 5 d at the same R and Omega
        if r["width"] != 5.0:
            q = next((q for q in rows if q["width"] == 5.0 and q["radius"] == r["radius"]
                      and abs(q["omega"] - r["omega"]) < 1e-9), None)
            if q is not None:
                devs = {k: sc.deviation(r[k], q[k], r[k + "_err"], q[k + "_err"]) for k in OBS}
                r["dev_vs_W5"] = devs
                r["max_dev_vs_W5"] = max(devs.values())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--kn", type=float, default=2e4)
    p.add_argument("--width", action="store_true", help="include the W = 10 d check")
    args = p.parse_args()
    cases = sc.size_cases(args.kn)
    if args.width:
        cases.update(sc.width_cases(args.kn))
    rows = []
    for name, over in cases.items():
        cost = sc.run_case(name, over)
        rows.append(analyse(name, over, cost))
    deviations(rows)
    tr = trends(rows)
    out = {"study": "drum size", "kn": args.kn, "observables": list(OBS),
           "reference": "R = 24 d (W = 5 d) at the same Omega or the same Froude number",
           "rows": rows, "trends": tr}
    (sc.RESULTS / "study_size.json").write_text(json.dumps(json_safe(out), indent=1) + "\n")
    flat = [{k: (v if not isinstance(v, list) else f"{v[0]:g}-{v[1]:g}") for k, v in r.items()}
            for r in rows]
    keys = sorted({k for r in flat for k in r}, key=lambda k: list(flat[0]).index(k)
                  if k in flat[0] else 999)
    with open(sc.RESULTS / "study_size.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(flat)
    plot(rows)
    conclude(rows, tr)


def plot(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    for i, R in enumerate(sorted({r["radius"] for r in rows})):
        rr = sorted([r for r in rows if r["radius"] == R and r["width"] == 5.0],
                    key=lambda r: r["omega"])
        for ax, k in zip(axes[:2], ("theta_top", "delta_theta")):
            ax.errorbar([r["froude"] for r in rr], [r[k] for r in rr],
                        [r[k + "_err"] for r in rr], fmt="o-", capsize=3, color=f"C{i}",
                        label=f"R = {R:g} d")
        axes[2].errorbar([r["omega"] for r in rr], [r["theta_top"] for r in rr],
                         [r["theta_top_err"] for r in rr], fmt="o-", capsize=3, color=f"C{i}")
    for r in rows:
        if r["width"] != 5.0:
            axes[0].errorbar([r["froude"]], [r["theta_top"]], [r["theta_top_err"]], fmt="k*",
                             ms=10, label=f"R = {r['radius']:g}, W = {r['width']:g}")
    for ax, (xl, yl) in zip(axes[:3], (("Fr = R Omega^2/g", "theta_top [deg]"),
                                       ("Fr = R Omega^2/g", "delta_theta [deg]"),
                                       ("Omega [1/tau]", "theta_top [deg]"))):
        ax.set_xscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
    axes[0].legend(fontsize=7)
    ax = axes[3]
    for r in rows:
        ax.loglog(r["n_atoms"], r["cpu_s_per_tau"], "o", color="C0")
    ax.set_xlabel("atoms (grains + wall grains)")
    ax.set_ylabel("CPU s per tau")
    fig.tight_layout()
    fig.savefig(sc.RESULTS / "study_size.png", dpi=100)


def conclude(rows, tr) -> None:
    print(f"{'case':>28} {'R':>3} {'Om':>7} {'Fr':>7} {'CPU/tau':>7} {'t_s':>5}  "
          + "  ".join(f"{k:>16}" for k in OBS) + "  dev(same Om, same Fr)")
    for r in sorted(rows, key=lambda r: (r["radius"], r["width"], r["omega"])):
        vals = "  ".join(f"{r[k]:7.3f}+-{r[k + '_err']:5.3f}" for k in OBS)
        print(f"{r['case']:>28} {r['radius']:3g} {r['omega']:7.4f} {r['froude']:7.2e} "
              f"{r['cpu_s_per_tau']:7.3f} {r['t_steady']:5.1f}  {vals}  "
              f"{r['max_dev_same_omega']:.1f}, {r['max_dev_same_fr']:.1f}")
    print("trend theta_top(Omega high) - theta_top(Omega low):")
    for t in tr:
        if t["key"] == "theta_top":
            print(f"  R = {t['radius']:g} {t['pairing']}: {t['diff']:+.2f} +- {t['err']:.2f} deg "
                  f"({t['z']:+.1f} sigma)")
    for r in rows:
        if "dev_vs_W5" in r:
            print(f"W = {r['width']:g} d against W = 5 d (R = {r['radius']:g}, Omega = "
                  f"{r['omega']:g}): " + ", ".join(f"{k} {v:.1f}" for k, v in
                                                    r["dev_vs_W5"].items()) + " sigma")
    shown = sorted({t["radius"] for t in tr if t["key"] == "theta_top" and t["z"] > 2})
    print(f"sizes whose theta_top rises with Omega by more than 2 sigma in some pairing: "
          f"{', '.join(f'{R:g}' for R in shown) or 'none'}")


if __name__ == "__main__":
    main()
