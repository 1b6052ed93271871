"""Ending equilibration at run time: when does ``stages.stop_when_steady`` stop, what does it
save, and are the results those of a long, fixed equilibration?

    .venv/bin/python benchmarks/study_adaptive.py [--run]

* Two mini drums (two random packings) with ``stages.stop_when_steady = true``, at most
  200 tau of equilibration, then 40 tau of production (dumps every 0.5 tau). ``--run`` runs
  them (about 4 min each, reused when finished).
* Their production observables against the reference of the sampling study (the 80 tau run
  kn2e5, window [t_s, 80] after its post-hoc steady time t_s), in units of the combined error.
* The compute: equilibration actually run against the paper's fixed 2000 tau.
* The online decision replayed on the 60-80 tau series of the stiffness and size studies
  (where their run directories exist): where a run with stop_when_steady would have stopped,
  against the post-hoc steady time of the whole series (inf: still drifting at its end).

Writes runs/results/study_adaptive.{json,csv} and study_adaptive_series.png.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import study_common as sc  # a sibling: the script's folder is on sys.path

from drumlmp.jsonfiles import json_safe  # noqa: E402

ADAPTIVE = {"stages.stop_when_steady": True, "stages.equilibrate": 200.0,
            "stages.production": 40.0, "output.dump_interval": 0.5,
            "output.average_interval": 0.0}
CASES = {"adaptive": dict(ADAPTIVE), "adaptive_seed2": {**ADAPTIVE, "fill.seed": 4242}}
REPLAY = ("kn2e5", "kn2e5_seed2", "kn2e4", "kn2e4_seed2", "kn2e3",
          *(f"size_R{r}_om{om}_kn2e5" for r, om in (("10", "0.01"), ("10", "0.01265"),
                                                    ("10", "0.02"), ("10", "0.0253"),
                                                    ("16", "0.01"), ("24", "0.00816"),
                                                    ("24", "0.01"), ("24", "0.01633"),
                                                    ("24", "0.02"))),
          "size_R10_W10_om0.02_kn2e5")
PAPER_EQUILIBRATE = 2000.0


def _run(item):
    name, over = item
    return sc.run_case(name, over)


def replay_online(run_dir: Path, check: float = 0.5) -> dict:
    """The decision drumlmp run takes, replayed on a finished run's per-frame series."""
    from drumlmp.equilibration import steady_decision

    ds = sc.production(run_dir)
    tk, ke = sc.thermo_series(run_dir)
    t = ds.series["time"]
    series = {"overall_angle": (t, ds.series["overall_angle"]),
              "flowing_layer_thickness": (t, ds.series["flowing_layer_thickness"]),
              "kinetic_energy": (t, np.interp(t, tk, ke))}
    posthoc = sc.steady_of_run(run_dir, ds)["t_steady"]
    for n in range(1, t.size + 1):
        v = steady_decision({k: (a[:n], b[:n]) for k, (a, b) in series.items()})
        if v:
            return {"t_stop": float(t[n - 1]), "t_steady": v["t_steady"],
                    "limiting": v["limiting"], "posthoc_t_steady": posthoc}
    return {"t_stop": None, "t_steady": None, "limiting": None, "posthoc_t_steady": posthoc}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", action="store_true", help="run the adaptive cases first")
    args = p.parse_args()
    if args.run:
        with ProcessPoolExecutor(max_workers=2) as pool:
            list(pool.map(_run, CASES.items()))
    ref_json = json.loads((sc.RESULTS / "study_sampling.json").read_text())
    ref = ref_json["reference"]
    rows = []
    for name in CASES:
        run_dir = sc.RUNS / name
        stop = json.loads((run_dir / "equilibrate.steady.json").read_text())
        w = sc.window_summary(run_dir)  # the whole production stage
        cost = json.loads((run_dir / "cost.json").read_text())
        row = {"case": name, "t_stop": stop["time"], "t_steady": stop.get("t_steady"),
               "cpu_s_per_tau": cost["cpu_s_per_tau"],
               "limiting": stop.get("limiting"), "stopped_by": stop["stopped_by"],
               "production": w["t1"] - w["t0"],
               "saving_vs_paper": (PAPER_EQUILIBRATE + 40.0) / (stop["time"] + 40.0)}
        for k in sc.MAIN_KEYS:
            row[k] = w[k]
            row[k + "_err"] = w[k + "_err"]
            row[k + "_dev_sigma"] = sc.deviation(w[k], ref[k], w[k + "_err"], ref[k + "_err"])
        rows.append(row)
    replay = {}
    for name in REPLAY:
        if (sc.RUNS / name / "dump.grains.lammpstrj").exists():
            replay[name] = replay_online(sc.RUNS / name)
    out = {"study": "stop equilibration when steady", "reference": ref, "rows": rows,
           "replay": replay, "paper_equilibrate_tau": PAPER_EQUILIBRATE}
    (sc.RESULTS / "study_adaptive.json").write_text(json.dumps(json_safe(out), indent=1)
                                                    + "\n")
    with open(sc.RESULTS / "study_adaptive.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    figure(rows)
    for r in rows:
        devs = ", ".join(f"{k} {r[k]:.3g} +- {r[k + '_err']:.2g} ({r[k + '_dev_sigma']:.1f} "
                         "sigma)" for k in sc.MAIN_KEYS)
        print(f"{r['case']}: stopped at t = {r['t_stop']:g} tau ({r['stopped_by']}; steady "
              f"since {r['t_steady']} tau, {r['limiting']} last); {devs}; "
              f"{r['saving_vs_paper']:.1f}x less compute than 2000 tau + production")
    for name, r in replay.items():
        print(f"replayed on {name}: would stop at t = {r['t_stop']} tau (post-hoc steady "
              f"time of the whole series: {r['posthoc_t_steady']} tau)")


def figure(rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = ("overall_angle", "flowing_layer_thickness", "kinetic_energy")
    units = {"overall_angle": "deg", "flowing_layer_thickness": "d", "kinetic_energy": "mgd"}
    fig, axes = plt.subplots(len(keys), 1, figsize=(7, 7), sharex=True)
    for r, color in zip(rows, ("C0", "C1")):
        with open(sc.RUNS / r["case"] / "equilibrate.steady.csv", newline="") as fh:
            data = list(csv.DictReader(fh))
        t = np.array([float(d["time"]) for d in data])
        for ax, k in zip(axes, keys):
            ax.plot(t, [float(d[k]) for d in data], color=color, lw=0.8, label=r["case"])
            ax.axvline(r["t_stop"], color=color, ls="--", lw=1)
            if r["t_steady"] is not None and math.isfinite(r["t_steady"]):
                ax.axvline(r["t_steady"], color=color, ls=":", lw=1)
            ax.set_ylabel(f"{k.replace('_', ' ')} [{units[k]}]", fontsize=8)
    axes[0].legend(fontsize=8)
    axes[0].set_title("mini drum, stop_when_steady: series checked every 0.5 tau; dashed: "
                      "stop, dotted: steady since", fontsize=8)
    axes[-1].set_xlabel("time since rotation started [tau]")
    fig.tight_layout()
    fig.savefig(sc.RESULTS / "study_adaptive_series.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
