"""Equilibration and averaging time, and the steady-state detector.

One long run of the mini drum at the paper's contact (kn = 2e5, dt = 1e-4; case "kn2e5" of
study_stiffness: equilibrate 0, 80 tau of production with dumps every 0.5 tau from the start of
rotation), plus the softened runs (kn = 2e4, 2e3) as a check that the transient is the same.

* Steady-state detector (drumlmp/analysis/steady.py) on the per-frame overall surface angle
  and on the kinetic energy of the thermo rows: steady time t_s.
* Observables and jackknife errors over windows [t_start, t_start + T] against the averaging
  time T, for t_start = 0 (no equilibration), 10 tau (the mini preset's equilibration) and t_s;
  the reference is the longest steady window [t_s, 80].
* Cost at equal results: CPU of t_s + T against the fixed equilibrations (mini 10 tau: biased;
  paper 2000 tau) for the T that reaches a given error.

Writes runs/results/study_sampling.{json,csv,png}; prints the conclusion.

    .venv/bin/python benchmarks/study_sampling.py
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import study_common as sc  # a sibling: the script's folder is on sys.path

from drumlmp.jsonfiles import json_safe  # noqa: E402

CASE = "kn2e5"
CHECKS = ("kn2e4", "kn2e3")
SPANS = (2.5, 5.0, 10.0, 20.0, 30.0, 40.0)


def nblocks_for(span: float) -> int:
    """Jackknife blocks of at least ~2.5 tau (the angle's correlation time is ~2-5 tau)."""
    return int(max(2, min(10, span // 2.5)))


def main() -> None:
    cases = sc.stiffness_cases()
    cost = sc.run_case(CASE, cases[CASE])
    run_dir = sc.RUNS / CASE
    ds = sc.production(run_dir)
    st = sc.steady_of_run(run_dir, ds)
    checks = {}
    for name in CHECKS:
        sc.run_case(name, cases[name])
        s = sc.steady_of_run(sc.RUNS / name)
        checks[name] = {"t_steady": s["t_steady"], "limiting": s["limiting"],
                        "angle": s["series"]["overall_angle"]["t_steady"],
                        "ke": s["series"]["kinetic_energy"]["t_steady"],
                        "mser_angle": s["series"]["overall_angle"]["mser_t"],
                        "mser_ke": s["series"]["kinetic_energy"]["mser_t"]}
    t_end = ds.t_span[1]
    t_s = st["t_steady"] if math.isfinite(st["t_steady"]) else t_end / 2
    ref = sc.window_summary(run_dir, (t_s, t_end), nblocks_for(t_end - t_s))
    rows = []
    for label, start in (("no equilibration", 0.0), ("mini 10 tau", 10.0),
                         ("detector t_s", t_s)):
        for span in SPANS:
            if start + span > t_end + 1e-9:
                continue
            w = sc.window_summary(run_dir, (start, start + span), nblocks_for(span))
            row = {"start": label, "t_start": start, "span": span}
            for k in sc.KEYS:
                row[k], row[k + "_err"] = w[k], w[k + "_err"]
                # deviation from the reference counts the reference's error too, except for
                # the windows inside it (then they are correlated and only the window's counts)
                inside = start >= t_s - 1e-9
                row[k + "_dev"] = sc.deviation(w[k], ref[k], w[k + "_err"],
                                               0.0 if inside else ref[k + "_err"])
            row["max_dev"] = max(row[k + "_dev"] for k in sc.MAIN_KEYS)
            row["cpu_s"] = (start + span) * cost["cpu_s_per_tau"]
            rows.append(row)
    # error against averaging time: err * sqrt(T) constant if the blocks are independent
    steady_rows = [r for r in rows if r["start"] == "detector t_s"]
    scaling = {k: [r[k + "_err"] * math.sqrt(r["span"]) for r in steady_rows]
               for k in sc.MAIN_KEYS}
    out = {"study": "equilibration and sampling", "case": CASE,
           "cpu_s_per_tau": cost["cpu_s_per_tau"], "t_steady": t_s, "t_end": t_end,
           "steady": sc.strip_scan(st), "checks": checks, "reference": ref, "rows": rows,
           "err_sqrt_T": scaling,
           "savings": savings(t_s, cost["cpu_s_per_tau"], ref, steady_rows)}
    text = json.dumps(json_safe(out), indent=1) + "\n"
    (sc.RESULTS / "study_sampling.json").write_text(text)
    with open(sc.RESULTS / "study_sampling.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(st, rows, ref, t_s, t_end)
    conclude(out, rows, checks)


def savings(t_s: float, cpu_per_tau: float, ref: dict, steady_rows: list[dict]) -> dict:
    """CPU at equal results: detector (t_s + T) against fixed equilibrations (+ T)."""
    # averaging time for a theta_top error of 0.5 deg, from err ~ c / sqrt(T)
    c = np.median([r["theta_top_err"] * math.sqrt(r["span"]) for r in steady_rows
                   if r["span"] >= 10 and np.isfinite(r["theta_top_err"])])
    T_half = (c / 0.5) ** 2
    return {"theta_top_err_times_sqrt_T": float(c), "T_for_theta_top_err_0.5deg": T_half,
            "detector_tau": t_s + T_half, "mini_fixed_tau": 10.0 + T_half,
            "paper_fixed_tau": 2000.0 + T_half,
            "detector_cpu_s": (t_s + T_half) * cpu_per_tau,
            "mini_fixed_cpu_s": (10.0 + T_half) * cpu_per_tau,
            "paper_fixed_cpu_s": (2000.0 + T_half) * cpu_per_tau,
            "note": "mini fixed 10 tau is cheaper but biased (rows 'mini 10 tau'); the paper's "
                    "2000 tau applied to this drum would spend (2000 - t_s) tau for nothing"}


def plot(st, rows, ref, t_s, t_end) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    data = st["series_data"]
    ax = axes[0, 0]
    ax.plot(data["t_frames"], data["overall_angle"], lw=0.8, label="per-frame overall angle")
    ax.axvline(t_s, color="r", ls="--", label=f"steady t_s = {t_s:g} tau")
    ax.axvline(10.0, color="k", ls=":", label="mini equilibration 10 tau")
    ax.set_xlabel("t [tau]")
    ax.set_ylabel("overall angle [deg]")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    ax.plot(data["t_thermo"], data["kinetic_energy"], lw=0.8, color="C1")
    ax.axvline(t_s, color="r", ls="--")
    ax.axvline(10.0, color="k", ls=":")
    ax.set_xlabel("t [tau]")
    ax.set_ylabel("kinetic energy (drum frame) [mgd]")
    for ax, k in zip([axes[0, 2], axes[1, 0], axes[1, 1], axes[1, 2]], sc.MAIN_KEYS):
        for j, label in enumerate(("no equilibration", "mini 10 tau", "detector t_s")):
            rr = [r for r in rows if r["start"] == label]
            ax.errorbar([r["span"] * (1 + 0.04 * (j - 1)) for r in rr], [r[k] for r in rr],
                        [r[k + "_err"] for r in rr], fmt="o-", capsize=3, label=label)
        ax.axhspan(ref[k] - ref[k + "_err"], ref[k] + ref[k + "_err"], color="0.85")
        ax.set_xscale("log")
        ax.set_xlabel("averaging time T [tau]")
        ax.set_title(f"{k} (band: {t_s:g}-{t_end:g} tau)", fontsize=9)
    axes[0, 2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sc.RESULTS / "study_sampling.png", dpi=100)


def conclude(out, rows, checks) -> None:
    s = out["steady"]
    print(f"{CASE}: steady after t_s = {out['t_steady']:g} tau (limiting series: "
          f"{s['limiting']}; angle {s['series']['overall_angle']['t_steady']:g}, kinetic energy "
          f"{s['series']['kinetic_energy']['t_steady']:g}; MSER-5 cross-check: angle "
          f"{s['series']['overall_angle']['mser_t']:g}, "
          f"ke {s['series']['kinetic_energy']['mser_t']:g})")
    for name, c in checks.items():
        print(f"  {name}: t_s = {c['t_steady']:g} (angle {c['angle']:g}, ke {c['ke']:g})")
    print(f"{'start':>17} {'T':>5}  " + "  ".join(f"{k:>24}" for k in sc.MAIN_KEYS) + "  max dev")
    for r in rows:
        vals = "  ".join(f"{r[k]:8.3f}+-{r[k + '_err']:6.3f} ({r[k + '_dev']:4.1f})"
                         for k in sc.MAIN_KEYS)
        print(f"{r['start']:>17} {r['span']:5g}  {vals}  {r['max_dev']:.1f}")
    sv = out["savings"]
    print(f"theta_top error ~ {sv['theta_top_err_times_sqrt_T']:.2f} deg / sqrt(T/tau): 0.5 deg "
          f"takes T = {sv['T_for_theta_top_err_0.5deg']:.0f} tau; detector t_s + T = "
          f"{sv['detector_tau']:.0f} tau ({sv['detector_cpu_s']:.0f} CPU s) against the paper's "
          f"2000 tau + T = {sv['paper_fixed_tau']:.0f} tau ({sv['paper_fixed_cpu_s']:.0f} CPU s);"
          f" the mini's 10 tau + T is {sv['mini_fixed_cpu_s']:.0f} CPU s but biased (see rows).")


if __name__ == "__main__":
    main()
