"""Brewster, Grest & Levine (2009) from our own runs: the table, the error check, the figures.

Two steps, so that the campaign can span machines that are not kept:

    python benchmarks/paper_trends.py harvest RUNS_DIR...   # analysed run directories ->
                                                            # runs/results/paper_runs/ + table
    python benchmarks/paper_trends.py report                # committed files -> figures,
                                                            # state points, error check

``harvest`` copies, for every analysed run directory (a campaign's run folder, e.g.
runs/campaigns/runs/paper-R24), its summary.json, surface and v_theta profiles, per-frame
series and (for Fig. 4) the velocity field into runs/results/paper_runs/<run name>/ and
merges one row per run into runs/results/paper_trends.csv (keyed by the run name, which holds
the scene hash: a rerun of the same state point replaces its row, a new one adds a row).
``report`` needs nothing but those committed files and writes:

- runs/results/paper_points.csv: one row per state point (A, Omega, R, W): seed mean of every
  observable, the error from the seeds' scatter (std / sqrt(n)), the mean quoted error
  (sqrt(sum sigma_i^2) / n), and the regimes of its runs;
- runs/results/paper_errors.json: are the quoted errors right? Reduced chi^2 of the seeds of
  each state point about their mean, pooled per observable over the continuous state points,
  with its own standard deviation sqrt(2 / dof);
- the paper's figures as PNG (paper_fig2_surface_profiles.png, paper_fig3_theta_top.png,
  paper_fig4_velocity_field.png, paper_fig5a_vortex_depth.png, paper_fig5b_plug.png,
  paper_fig6_vtheta.png) and paper_regime_map.png (regime against Fr and R/l_c).

Scaling (docs/paper.md): a drum of radius R keeps the paper's R/l_c (l_c = 2A/(e sigma mg),
the cohesive length) and Fr = R Omega^2/g with A' = A R/142 and Omega' = Omega sqrt(142/R);
the table gives both the simulated values and the paper-equivalent ones.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
RUNS = RESULTS / "paper_runs"
TABLE = RESULTS / "paper_trends.csv"
POINTS = RESULTS / "paper_points.csv"
ERRORS = RESULTS / "paper_errors.json"
PAPER_R = 142.0
SIGMA_E = math.e  # l_c = 2 A / (e sigma)
COPY = ("summary.json", "surface_profile.csv", "vtheta_profile.csv", "frame_series.csv",
        "velocity_field.csv")
OBSERVABLES = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "delta_over_R",
               "plug_w", "plug_w_eq8", "flowing_layer_thickness", "mass_flux_imbalance")
CHECKED = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "delta_over_R",
           "flowing_layer_thickness")
SCENE_FIELDS = (("cohesion", "A"), ("drum", "omega"), ("drum", "radius"), ("drum", "width"),
                ("fill", "seed"), ("contact", "kn"), ("numerics", "dt"))


def cohesive_length(A: float, sigma: float) -> float:
    """l_c [d] = pull-off force at contact / mg = 2A / (e sigma) (A in mgd)."""
    return 2.0 * A / (SIGMA_E * sigma)


def row_of(run_dir: Path) -> dict | None:
    """The table row of one analysed run directory (None if it has no analysis)."""
    summary_path = run_dir / "analysis" / "summary.json"
    if not summary_path.exists():
        return None
    s = json.loads(summary_path.read_text())
    if "regime" not in s:  # analysed by a drumlmp without the regime: analyse it again
        print(f"{run_dir}: its analysis has no flow regime (older drumlmp): skipped",
              file=sys.stderr)
        return None
    scene = tomllib.loads((run_dir / "scene.toml").read_text())
    row: dict = {"run": run_dir.name}
    for section, key in SCENE_FIELDS:
        row[f"{section}.{key}"] = scene.get(section, {}).get(key)
    sigma = scene["cohesion"].get("sigma", 0.01)
    R, A, omega = row["drum.radius"], row["cohesion.A"], row["drum.omega"]
    row["froude"] = R * omega**2
    lc = cohesive_length(A, sigma)
    row["R_over_lc"] = R / lc if lc > 0 else math.inf
    row["paper_A"] = A * PAPER_R / R
    row["paper_omega"] = omega * math.sqrt(R / PAPER_R)
    for key in OBSERVABLES:
        row[key] = s.get(key)
        row[key + "_err"] = s.get(key + "_err")
        row[key + "_err_scaled"] = s.get("errors_correlation_scaled", {}).get(key)
    row["shape"] = s.get("shape")
    stop_path = run_dir / "equilibrate.steady.json"
    stop = json.loads(stop_path.read_text()) if stop_path.exists() else {}
    row["steady_time"] = stop.get("t_steady")  # detector: steady since (tau of rotation)
    row["equilibration_time"] = s.get("equilibration_time")
    row["equilibration_stopped_by"] = s.get("equilibration_stopped_by")
    row["equilibration_regime"] = (stop.get("regime") or {}).get("regime")
    for key in ("regime", "avalanching", "regime_swing", "regime_rest_fraction",
                "regime_ke_mean"):
        row[key] = s.get(key)
    # the run counts as the paper's regime only if production and (when recorded) the last
    # half of equilibration both flowed continuously
    row["continuous_throughout"] = row["regime"] == "continuous" and \
        row["equilibration_regime"] in (None, "continuous")
    row["t0"], row["t1"] = s.get("time_span", [None, None])
    meta_path = run_dir / "run.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    row["wall_time_s"] = meta.get("wall_time")  # one core (two runs side by side here)
    return row


def harvest(run_dirs: list[Path]) -> pd.DataFrame:
    """Copy the analysed runs' small tables into RUNS and merge their rows into TABLE."""
    rows = []
    for top in run_dirs:
        candidates = [top] if (top / "scene.toml").exists() else sorted(top.iterdir())
        for d in candidates:
            row = row_of(d) if d.is_dir() else None
            if row is None:
                continue
            dest = RUNS / d.name
            dest.mkdir(parents=True, exist_ok=True)
            for name in COPY:
                if (d / "analysis" / name).exists():
                    shutil.copy2(d / "analysis" / name, dest / name)
            for name in ("scene.toml", "equilibrate.steady.json", "equilibrate.steady.csv"):
                if (d / name).exists():
                    shutil.copy2(d / name, dest / name)
            rows.append(row)
    new = pd.DataFrame(rows)
    if TABLE.exists() and len(new):
        old = pd.read_csv(TABLE)
        new = pd.concat([old[~old["run"].isin(new["run"])], new], ignore_index=True)
    elif TABLE.exists():
        new = pd.read_csv(TABLE)
    new = new.sort_values(["drum.radius", "drum.width", "cohesion.A", "drum.omega",
                           "fill.seed"]).reset_index(drop=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    new.to_csv(TABLE, index=False, float_format="%.6g")
    print(f"{TABLE}: {len(new)} runs ({len(rows)} harvested now)")
    return new


# --------------------------------------------------------------------------- report

POINT_KEYS = ["drum.radius", "drum.width", "contact.kn", "numerics.dt", "cohesion.A",
              "drum.omega"]


def load_table() -> pd.DataFrame:
    table = pd.read_csv(TABLE)
    table["continuous"] = table["continuous_throughout"].astype(bool)
    return table


def state_points(table: pd.DataFrame, packing: dict[str, float] | None = None) -> pd.DataFrame:
    """Seed means per state point, with the error from the seeds and the quoted error.

    ``packing``: per observable, the scatter between packings that a run's own error does not
    hold (:func:`error_check`); each run's error as an estimate of its state point is then
    sqrt(sigma_run^2 + sigma_p^2)."""
    packing = packing or {}
    out = []
    for key, g in table.groupby(POINT_KEYS, sort=True):
        row = dict(zip(POINT_KEYS, key))
        row.update(froude=g["froude"].iloc[0], R_over_lc=g["R_over_lc"].iloc[0],
                   paper_A=g["paper_A"].iloc[0], paper_omega=g["paper_omega"].iloc[0],
                   seeds=len(g), regimes="/".join(sorted(set(g["regime"].astype(str)) | {
                       f"{e} (equilibration)" for e in g["equilibration_regime"].dropna()
                       if e != "continuous"})),
                   all_continuous=bool(g["continuous"].all()),
                   steady_time_mean=g["steady_time"].mean())
        for k in OBSERVABLES:
            v, e = g[k].astype(float), g[k + "_err"].astype(float)
            n = v.notna().sum()
            row[k] = v.mean()
            row[k + "_err_seeds"] = v.std(ddof=1) / math.sqrt(n) if n > 1 else math.nan
            sp = packing.get(k, 0.0)
            sp = 0.0 if not math.isfinite(sp) else sp
            row[k + "_err_quoted"] = math.sqrt((e**2 + sp**2).sum()) / n if n else math.nan
            row[k + "_err"] = np.nanmax([row[k + "_err_seeds"], row[k + "_err_quoted"]])
        shapes = g["shape"].astype(str)
        row["shape"] = shapes.iloc[0] if shapes.nunique() == 1 else "/".join(sorted(set(shapes)))
        out.append(row)
    return pd.DataFrame(out)


def error_check(table: pd.DataFrame) -> dict:
    """Pooled reduced chi^2 of the seeds about their state point's weighted mean."""
    from drumlmp.analysis import uncertainty as unc

    result: dict = {"definition": "per observable: sum over continuous state points with >= 2 "
                    "seeds of sum_i ((x_i - weighted mean) / sigma_i)^2, divided by the summed "
                    "degrees of freedom (n - 1 per point); 1 if the quoted errors are right, "
                    "its standard deviation sqrt(2 / dof). packing_sd: the between-packing "
                    "scatter sigma_p that makes that chi^2 equal its dof with errors "
                    "sqrt(sigma_i^2 + sigma_p^2) (Paule-Mandel), with the range for chi^2 = "
                    "dof -+ sqrt(2 dof)", "observables": {}}
    cont = table[table["continuous"]]
    for err_kind in ("_err", "_err_scaled"):
        for k in CHECKED:
            chi, dof = 0.0, 0
            largest = None
            for key, g in cont.groupby(POINT_KEYS):
                c, n = unc.reduced_chi2(g[k], g[k + err_kind])
                if n:
                    chi += c * n
                    dof += n
                    if largest is None or c > largest[1]:
                        largest = (dict(zip(POINT_KEYS, key)), c, n)
            entry = result["observables"].setdefault(k, {})
            name = "quoted" if err_kind == "_err" else "correlation_scaled"
            entry[name] = {"reduced_chi2": chi / dof if dof else None, "dof": dof,
                           "chi2_sd": math.sqrt(2.0 / dof) if dof else None}
            if largest is not None and dof > largest[2]:
                # how much one state point carries: the pooled value without it
                point, c, n = largest
                entry[name]["largest_point"] = {
                    "point": point, "reduced_chi2": c, "dof": n,
                    "reduced_chi2_without": (chi - c * n) / (dof - n)}
    # the packings' own scatter, beyond the quoted (block jackknife) errors
    for k in OBSERVABLES:
        groups = [(g[k], g[k + "_err"]) for _, g in cont.groupby(POINT_KEYS)]
        result["observables"].setdefault(k, {})["packing_sd"] = unc.packing_scatter(groups)
    return result


def packing_sds(check: dict) -> dict[str, float]:
    return {k: v["packing_sd"]["sigma"] for k, v in check["observables"].items()
            if "packing_sd" in v}


def _fig(w=6.4, h=4.8, n=1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(w * n, h), constrained_layout=True)
    return fig, np.atleast_1d(axes)


def _a_label(A_paper: float) -> str:
    return f"A = {A_paper:.2g} (paper)"


def _against_A(ax, cont: pd.DataFrame, key: str) -> None:
    """``key`` against the paper-equivalent A, one line per rotation rate."""
    for om in sorted(cont["paper_omega"].unique()):
        g = cont[np.isclose(cont["paper_omega"], om)].sort_values("paper_A")
        ax.errorbar(g["paper_A"], g[key], g[key + "_err"], marker="o", capsize=3,
                    label=f"Omega = {om * 1e3:.2g}e-3 (paper)")


GRID = {"drum.radius": 24.0, "drum.width": 5.0, "numerics.dt": 2.5e-4}  # the grid's drum


def on_grid(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows of the grid's drum (the W = 10 d and time-step checks are other drums)."""
    keep = np.ones(len(frame), bool)
    for key, value in GRID.items():
        keep &= np.isclose(frame[key].astype(float), value)
    return frame[keep]


def figures(table: pd.DataFrame, points: pd.DataFrame, out: Path) -> list[Path]:
    """The paper's figures from the grid's drum; the regime map from every run."""
    written = []
    all_runs, table, points = table, on_grid(table), on_grid(points)
    cont = points[points["all_continuous"]]
    As = sorted(points["paper_A"].round(4).unique())
    colors = {a: f"C{i}" for i, a in enumerate(As)}

    # regime map
    fig, (ax,) = _fig()
    marks = {"continuous": "o", "intermittent": "s", "stick-slip": "x"}
    for regime, mk in marks.items():
        sub = all_runs[all_runs["regime"] == regime]
        rl = np.where(np.isfinite(sub["R_over_lc"]), sub["R_over_lc"], 60.0)
        ax.scatter(sub["froude"], rl, marker=mk, s=60, label=regime,
                   c=["C0" if regime == "continuous" else "C3"] * len(sub))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Fr = R Omega^2 / g")
    ax.set_ylabel("R / l_c (cohesionless drawn at 60)")
    ax.axvspan(5.5e-5, 3.6e-3, color="0.9", zorder=-1, label="paper's Fr range")
    ax.legend(fontsize=8)
    radii = ", ".join(f"{r:g}" for r in sorted(all_runs["drum.radius"].unique()))
    ax.set_title(f"Flow regime, R = {radii} d")
    written.append(_save(fig, out / "paper_regime_map.png"))

    # Fig. 3: theta_top against Omega per A, inset delta_theta against A
    fig, (ax, bx) = _fig(n=2)
    for a in As:
        g = points[points["paper_A"].round(4) == a].sort_values("paper_omega")
        ok = g["all_continuous"]
        ax.errorbar(g["paper_omega"][ok] * 1e3, g["theta_top"][ok], g["theta_top_err"][ok],
                    marker="o", color=colors[a], label=_a_label(a), capsize=3)
        ax.plot(g["paper_omega"][~ok] * 1e3, g["theta_top"][~ok], "x", color=colors[a])
    ax.set_xlabel("paper-equivalent Omega [1e-3 / tau] (x: not continuous)")
    ax.set_ylabel("theta_top [deg]")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 3: upper-surface angle")
    _against_A(bx, cont, "delta_theta")
    bx.axhline(0, color="0.5", lw=0.8)
    bx.set_xlabel("paper-equivalent A [mgd]")
    bx.set_ylabel("delta_theta = theta_top - theta_bottom [deg] (> 0 concave)")
    bx.legend(fontsize=8)
    bx.set_title("Fig. 3 inset: shape")
    written.append(_save(fig, out / "paper_fig3_theta_top.png"))

    # Fig. 5a: delta/R against A per Omega; Fig. 5b: plug
    fig, (ax,) = _fig()
    _against_A(ax, cont, "delta_over_R")
    ax.set_xlabel("paper-equivalent A [mgd]")
    ax.set_ylabel("delta / R")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 5a: depth of the vortex core")
    written.append(_save(fig, out / "paper_fig5a_vortex_depth.png"))

    fig, (ax,) = _fig()
    runs = table[table["continuous"] & (table["cohesion.A"] > 0)]
    scale = math.e * 0.01 / runs["cohesion.A"]
    ax.errorbar(runs["overall_angle"], runs["plug_w"] * scale, runs["plug_w_err"] * scale,
                fmt="o", capsize=3, label="measured w e sigma / A")
    th = np.linspace(20, 45, 50)
    ax.plot(th, (math.e - 1) / np.sin(np.radians(th)), "k-", label="Eq. 8: (e - 1) / sin theta")
    ax.set_xlabel("surface angle [deg]")
    ax.set_ylabel("w e sigma / A")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 5b: surface plug")
    written.append(_save(fig, out / "paper_fig5b_plug.png"))

    # Fig. 2 and Fig. 6: profiles of seed 1 at the continuous Omega common to all A
    common = None
    for a in As:
        oms = set(np.round(cont[cont["paper_A"].round(4) == a]["paper_omega"], 7))
        common = oms if common is None else common & oms
    om = max(common) if common else None
    if om is not None:
        fig2, (ax2, bx2) = _fig(n=2)
        fig6, (ax6,) = _fig()
        for a in As:
            sel = table[(table["paper_A"].round(4) == a)
                        & np.isclose(table["paper_omega"], om) & table["continuous"]]
            for i, (_, r) in enumerate(sel.iterrows()):
                d = RUNS / r["run"]
                if (d / "surface_profile.csv").exists():
                    s = pd.read_csv(d / "surface_profile.csv")
                    ax2.plot(s["x"], s["h"], color=colors[a], lw=1.2,
                             label=_a_label(a) if i == 0 else None)
                    # the deviation from the chord shows the shape (convex: above it)
                    x, h = s["x"].to_numpy(), s["h"].to_numpy()
                    chord = h[0] + (h[-1] - h[0]) * (x - x[0]) / (x[-1] - x[0])
                    bx2.plot(x, h - chord, color=colors[a], lw=1.2)
                if (d / "vtheta_profile.csv").exists():
                    v = pd.read_csv(d / "vtheta_profile.csv")
                    ax6.plot(v["r"], v["v_theta"] - v["v_solid"], color=colors[a], lw=1.2,
                             label=_a_label(a) if i == 0 else None)
        ax2.set_xlabel("x [d]")
        ax2.set_ylabel("h [d]")
        ax2.set_aspect("equal")
        ax2.legend(fontsize=8)
        ax2.set_title(f"Fig. 2: free surfaces at Omega = {om * 1e3:.2g}e-3 (paper), all seeds")
        bx2.axhline(0, color="0.5", lw=0.8)
        bx2.set_xlabel("x [d]")
        bx2.set_ylabel("h - chord [d] (> 0: convex)")
        bx2.set_title("deviation from the straight chord")
        written.append(_save(fig2, out / "paper_fig2_surface_profiles.png"))
        ax6.axhline(0, color="0.5", lw=0.8)
        ax6.set_xlabel("r along the line from the axis through the core [d]")
        ax6.set_ylabel("v_theta + Omega r [sqrt(gd)]")
        ax6.legend(fontsize=8)
        ax6.set_title(f"Fig. 6: v_theta minus solid body, Omega = {om * 1e3:.2g}e-3 (paper)")
        written.append(_save(fig6, out / "paper_fig6_vtheta.png"))

    # Fig. 4: velocity field of the A = 0.1 equivalent at two Omega (seed 1)
    mid = [a for a in As if 0.05 < a < 0.15]
    if mid:
        sel = table[(table["paper_A"].round(4) == mid[0]) & table["continuous"]]
        sel = sel.sort_values(["paper_omega", "fill.seed"]).drop_duplicates("paper_omega")
        picks = [sel.iloc[0], sel.iloc[-1]] if len(sel) >= 2 else list(sel.itertuples())[:1]
        picks = [p for p in picks if (RUNS / p["run"] / "velocity_field.csv").exists()]
        if picks:
            fig, axes = _fig(w=5.2, h=5.0, n=len(picks))
            for ax, p in zip(axes, picks):
                f = pd.read_csv(RUNS / p["run"] / "velocity_field.csv")
                f = f[f["in_bed"].astype(bool) | (f["phi"] > 0.05)]
                s = json.loads((RUNS / p["run"] / "summary.json").read_text())
                ax.quiver(f["x"], f["y"], f["vx"], f["vy"], f["speed"], scale=None, width=0.004)
                ax.plot([0], [0], "kx", ms=9)
                ax.plot([s["vortex_x"]], [s["vortex_y"]], "ko", ms=7)
                R = p["drum.radius"]
                tt = np.linspace(0, 2 * np.pi, 200)
                ax.plot(R * np.cos(tt), R * np.sin(tt), "k-", lw=0.8)
                ax.set_aspect("equal")
                ax.set_title(f"A = {p['paper_A']:.2g}, Omega = {p['paper_omega'] * 1e3:.2g}e-3 "
                             "(paper)\naxis x, vortex core o", fontsize=9)
            written.append(_save(fig, out / "paper_fig4_velocity_field.png"))
    return written


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _pm(v: float, e: float, digits: int) -> str:
    if not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}f} ± {e:.{digits}f}" if np.isfinite(e) else f"{v:.{digits}f}"


def _g(v: float) -> str:
    return f"{v:.3g}" if np.isfinite(v) else "not steady"


def markdown(table: pd.DataFrame, points: pd.DataFrame, check: dict) -> str:
    """The tables docs/paper.md quotes, as markdown (runs/results/paper_summary.md)."""
    lines = ["# paper-R24: state points (written by benchmarks/paper_trends.py report)", "",
             "Seed means; errors: the larger of the seeds' scatter (std/sqrt(n)) and the "
             "quoted errors combined with the packing scatter (sqrt(sum (sigma_i^2 + "
             "sigma_p^2))/n, sigma_p below). Angles in degrees, w in d.", "",
             "| R, W | A (paper) | Omega (paper) | Fr | R/l_c | seeds | regime | theta_top | "
             "delta_theta | overall | shape | delta/R | flowing layer | w (Eq. 8) | "
             "steady at (tau) |", "|" + "---|" * 15]
    for _, r in points.iterrows():
        lines.append(
            f"| {r['drum.radius']:g}, {r['drum.width']:g} | {r['paper_A']:.2g} | "
            f"{r['paper_omega'] * 1e3:.3g}e-3 | {r['froude']:.2g} | {r['R_over_lc']:.3g} | "
            f"{int(r['seeds'])} | {r['regimes']} | {_pm(r['theta_top'], r['theta_top_err'], 1)}"
            f" | {_pm(r['delta_theta'], r['delta_theta_err'], 1)} | "
            f"{_pm(r['overall_angle'], r['overall_angle_err'], 1)} | {r['shape']} | "
            f"{_pm(r['delta_over_R'], r['delta_over_R_err'], 3)} | "
            f"{_pm(r['flowing_layer_thickness'], r['flowing_layer_thickness_err'], 1)} | "
            f"{r['plug_w']:.1f} ({r['plug_w_eq8']:.1f}) | {_g(r['steady_time_mean'])} |")
    lines += ["", "## Regime of every run", "",
              "| run | regime | K90/K10 | at rest | equilibration ended (tau) | steady since |",
              "|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(f"| {r['run']} | {r['regime']} | {r['regime_swing']:.3g} | "
                     f"{100 * r['regime_rest_fraction']:.0f} % | {r['equilibration_time']:g} "
                     f"({r['equilibration_stopped_by']}) | {_g(r['steady_time'])} |")
    lines += ["", "## Are the errors right? (seeds of the continuous state points)", "",
              "| observable | reduced chi^2 (quoted: block jackknife) | reduced chi^2 "
              "(correlation-scaled) | dof | without its largest point | packing scatter sigma_p "
              "(range) |", "|---|---|---|---|---|---|"]
    for k, v in check["observables"].items():
        q, j = v.get("quoted"), v.get("correlation_scaled")
        if q and q["dof"]:
            sp = v["packing_sd"]
            lines.append(f"| {k} | {q['reduced_chi2']:.2f} ± {q['chi2_sd']:.2f} | "
                         f"{j['reduced_chi2']:.2f} | {q['dof']} | "
                         f"{q['largest_point']['reduced_chi2_without']:.2f} | {sp['sigma']:.3g} "
                         f"({sp['low']:.3g}–{sp['high']:.3g}) |")
    return "\n".join(lines) + "\n"


def report() -> None:
    table = load_table()
    check = error_check(table)
    points = state_points(table, packing_sds(check))
    points.to_csv(POINTS, index=False, float_format="%.6g")
    ERRORS.write_text(json.dumps(check, indent=2, default=float) + "\n")
    (RESULTS / "paper_summary.md").write_text(markdown(table, points, check))
    written = figures(table, points, RESULTS)
    print(f"{POINTS}: {len(points)} state points; {ERRORS}")
    for k, v in check["observables"].items():
        q, j = v.get("quoted"), v.get("correlation_scaled")
        if q and q["dof"]:
            sp = v["packing_sd"]
            print(f"  {k:24s} reduced chi2 {q['reduced_chi2']:.2f} +- {q['chi2_sd']:.2f} "
                  f"(dof {q['dof']}, {q['largest_point']['reduced_chi2_without']:.2f} without "
                  f"its largest point); correlation-scaled errors {j['reduced_chi2']:.2f}; "
                  f"packing sd {sp['sigma']:.3g} ({sp['low']:.3g}-{sp['high']:.3g})")
    for p in written:
        print(f"  {p}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    h = sub.add_parser("harvest", help="analysed run directories -> committed tables")
    h.add_argument("runs", nargs="+", type=Path)
    sub.add_parser("report", help="committed tables -> state points, error check, figures")
    args = parser.parse_args(argv)
    if args.cmd == "harvest":
        harvest(args.runs)
    else:
        report()
    return 0


if __name__ == "__main__":
    sys.exit(main())
