"""The reproduction's two commands and the docs' result blocks.

    python -m drumlmp.analysis.paper_report harvest RUN_DIR... --into DIR  # analysed runs ->
                                                                         # committed folders
    python -m drumlmp.analysis.paper_report report [--results DIR]         # committed folders
                                                                         # -> tables, figures
    python -m drumlmp.analysis.paper_report docs [--results DIR]           # -> the docs' tables

``report`` writes what :mod:`drumlmp.analysis.paper` computes (its docstring lists the files)
and the figures of :mod:`drumlmp.analysis.paper_figures`; ``docs`` rewrites every
``<!-- drumlmp:NAME -->`` block of docs/paper.md, accuracy.md and campaigns.md from the
committed result files only (:func:`doc_blocks`), so that no number in them drifts from the
files (tests/test_docs_numbers.py).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from drumlmp.analysis.paper import (
    build_table,
    continued,
    default_results,
    error_check,
    frame_comparison,
    harvest,
    has_cold_partner,
    is_continuation,
    is_repeat,
    on_grid,
    packing_sds,
    parting_froude,
    production_drift,
    repeat_pairs,
    size_comparison,
    softening_comparison,
    softening_menu,
    state_points,
    statements,
    surge_fits,
    thirds_without_shoulders,
    warm_start_pairs,
)
from drumlmp.analysis.paper_figures import frame_figures, paper_figures, profile_figures

DOCS = tuple(Path(__file__).resolve().parents[2] / "docs" / name
             for name in ("paper.md", "accuracy.md", "campaigns.md"))  # pages with result blocks


# --------------------------------------------------------------------------- summary text

def _pm(v: float, e: float, digits: int) -> str:
    if not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}f} ± {e:.{digits}f}" if np.isfinite(e) else f"{v:.{digits}f}"


def markdown(points: pd.DataFrame, comparison: pd.DataFrame, check: dict) -> str:
    lines = ["# The reduced drum: state points "
             "(python -m drumlmp.analysis.paper_report report)", "",
             "Seed means; errors: the larger of the seeds' scatter (std/sqrt(n)) and the "
             "quoted errors combined with the packing scatter of the frame. Angles in "
             "degrees: theta_top, delta_theta of the paper's measure (regions of constant "
             "slope) and of the thirds.", "",
             "| frame | W | k_n | A (paper) | Omega (paper) | Fr | seeds | regime | theta_top | "
             "delta_theta | theta_top (thirds) | delta_theta (thirds) | overall | shape | "
             "delta/R | flowing layer | CPU s |", "|" + "---|" * 17]
    for _, r in points.iterrows():
        lines.append(
            f"| {r['drum.rotation']} | {r['drum.width']:g} | {r['contact.kn']:.3g} | "
            f"{r['paper_A']:.2g} | "
            f"{r['paper_omega'] * 1e3:.3g}e-3 | {r['froude']:.2g} | {int(r['seeds'])} | "
            f"{r['regimes']} | {_pm(r['theta_top_paper'], r['theta_top_paper_err'], 1)} | "
            f"{_pm(r['delta_theta_paper'], r['delta_theta_paper_err'], 1)} | "
            f"{_pm(r['theta_top'], r['theta_top_err'], 1)} | "
            f"{_pm(r['delta_theta'], r['delta_theta_err'], 1)} | "
            f"{_pm(r['overall_angle'], r['overall_angle_err'], 1)} | {r['shape_paper']} | "
            f"{_pm(r['delta_over_R'], r['delta_over_R_err'], 3)} | "
            f"{_pm(r['flowing_layer_thickness'], r['flowing_layer_thickness_err'], 1)} | "
            f"{r['cpu_s_mean']:.0f} |")
    if len(comparison):
        lines += ["", "## The two frames (wall - gravity, in combined sigma)", "",
                  "| A (paper) | Fr | theta_top | theta_bottom | delta_theta | overall | "
                  "delta_theta (thirds) | delta/R | flowing layer | Coriolis 2 Omega u / g |",
                  "|" + "---|" * 10]
        for _, r in comparison.iterrows():
            cells = [f"{r[f'{k}_diff']:+.2f} ({r[f'{k}_z']:+.1f}σ)" for k in
                     ("theta_top_paper", "theta_bottom_paper", "delta_theta_paper",
                      "overall_angle", "delta_theta", "delta_over_R",
                      "flowing_layer_thickness")]
            lines.append(f"| {r['paper_A']:.2g} | {r['froude']:.2g} | " + " | ".join(cells)
                         + f" | {r['coriolis_flow_over_g']:.2f} |")
    lines += ["", "## Are the errors right? (seeds of the continuous state points)", "",
              "| frame | observable | reduced chi^2 (quoted) | dof | without its largest "
              "point | packing scatter sigma_p (range) |", "|---|---|---|---|---|---|"]
    for rot, frame in check["frames"].items():
        for k, v in frame.items():
            q = v.get("quoted")
            if q and q["dof"]:
                sp = v["packing_sd"]
                without = q.get("largest_point", {}).get("reduced_chi2_without", math.nan)
                lines.append(f"| {rot} | {k} | {q['reduced_chi2']:.2f} ± {q['chi2_sd']:.2f} | "
                             f"{q['dof']} | {without:.2f} | {sp['sigma']:.3g} "
                             f"({sp['low']:.3g}–{sp['high']:.3g}) |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- the docs' blocks

def _size_cell(r: pd.Series, k: str) -> str:
    """'small → large (z)' of one observable of a size_comparison row."""
    digits = 3 if k == "delta_over_R" else 2
    z = r[f"{k}_z"]
    return (f"{_pm(r[f'{k}_small'], r[f'{k}_small_err'], digits)} → "
            f"{_pm(r[f'{k}_large'], r[f'{k}_large_err'], digits)}"
            + (f" ({z:+.1f}σ)" if np.isfinite(z) else ""))


def _table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def doc_blocks(results: Path) -> dict[str, str]:
    """The tables docs/paper.md and docs/accuracy.md quote, from the committed result files
    only (paper_points.csv, frame_study.csv, paper_errors.json, accuracy_cohesive.json,
    softening_cohesive.csv, warm_start_pair.json, production_drift.json,
    thirds_without_shoulders.csv, repeat_pairs.json)."""
    results = Path(results)
    points = pd.read_csv(results / "paper_points.csv")
    blocks = {}
    st = statements(points)
    alt = statements(points, "seeds")["verdict"].tolist()
    blocks["statements"] = _table(
        ["frame", "the paper says", "measure", "here", "reproduced",
         "with the seeds' scatter alone"],
        [[r["frame"], r["statement"], r["measure"], r["numbers"], r["verdict"],
          a if a != r["verdict"] else "same"] for (_, r), a in zip(st.iterrows(), alt)])
    comp = pd.read_csv(results / "frame_study.csv") if (results / "frame_study.csv").stat(
    ).st_size > 1 else pd.DataFrame()
    rows = []
    for _, r in comp.iterrows():
        rows.append([f"{r['paper_A']:.2g}", f"{r['froude']:.2g}",
                     f"{int(r['seeds_gravity'])}/{int(r['seeds_wall'])}"]
                    + [f"{r[f'{k}_gravity']:.2f} → {r[f'{k}_wall']:.2f} ({r[f'{k}_z']:+.1f}σ)"
                       for k in ("delta_theta_paper", "theta_top_paper", "overall_angle",
                                 "delta_over_R")]
                    + [f"{r['coriolis_flow_over_g']:.2f} / {r['coriolis_scale_over_g']:.2f}"])
    blocks["frames"] = _table(
        ["A (paper)", "Fr", "packings (gravity/wall)", "Δθ (paper's measure)", "θ_top",
         "overall angle", "δ/R", "Coriolis 2Ωu/g measured / 2√Fr"], rows)
    surges = json.loads((results / "surge_fits.json").read_text())["runs"]
    blocks["swings"] = _table(["R [d]", "frame", "k_n", "A (paper)", "Fr",
                               "cold starts resolved",
                               "period P [tau]", "P Omega [rad]", "decay time [tau]",
                               "decay time x Omega [rad]"], surge_summary(surges))
    surges = [f for f in surges if f["drum.radius"] >= 60.0]
    rows = [[" → ".join(fit["chain"]), key, f"{fit['t_from']:.1f}–{fit['t_to']:g}",
             f"{fit[key]['period']:.1f} ({fit[key]['period_range'][0]:.1f}–"
             f"{fit[key]['period_range'][1]:.1f})",
             f"{fit[key]['tau']:.0f} ({fit[key]['tau_range'][0]:.0f}–"
             f"{fit[key]['tau_range'][1]:.0f})", f"{fit[key]['plateau']:.4g}",
             f"{fit[key]['amplitude_at_start']:.3g} → {fit[key]['amplitude_at_end']:.3g}",
             f"{fit[key]['noise']:.3g}"]
            for fit in surges for key in ("kinetic_energy", "overall_angle")]
    blocks["surges"] = _table(["run (continued by)", "series", "fitted over [tau]",
                               "period P [tau]", "decay time [tau]", "plateau",
                               "swing at start → at end", "noise"], rows)
    try:
        sizes = pd.read_csv(results / "size_comparison.csv")
    except pd.errors.EmptyDataError:  # no larger drum's point matches the grid yet
        sizes = pd.DataFrame()
    rows = []
    for _, r in sizes.iterrows():
        rows.append([f"{r['paper_A']:.2g}", f"{r['froude']:.2g}", r["drum.rotation"],
                     f"{r['regimes_small']} / {r['regimes_large']}"]
                    + [_size_cell(r, k) for k in ("theta_top_paper", "delta_theta_paper",
                                                  "overall_angle", "delta_over_R", "plug_w")])
    blocks["sizes"] = _table(
        ["A (paper)", "Fr", "frame", "regime (24 d / 60 d)", "θ_top (paper's)",
         "Δθ (paper's)", "overall angle", "δ/R", "plug w [d]"], rows)
    check = json.loads((results / "paper_errors.json").read_text())
    rows = []
    for rot in ("gravity", "wall", "both"):
        frame = check["frames"].get(rot, {})
        for k in ("theta_top_paper", "delta_theta_paper", "theta_top", "delta_theta",
                  "overall_angle", "delta_over_R", "flowing_layer_thickness"):
            q = frame.get(k, {}).get("quoted")
            if not q or not q["dof"]:
                continue
            sp = frame[k]["packing_sd"]
            rows.append([rot, k, f"{q['reduced_chi2']:.2f} ± {q['chi2_sd']:.2f}",
                         str(q["dof"]), f"{sp['sigma']:.3g} ({sp['low']:.3g}–{sp['high']:.3g})"])
    blocks["errors"] = _table(["frame", "observable", "reduced χ² of the seeds (quoted errors)",
                               "dof", "packing scatter σ_p (range)"], rows)
    sh = pd.read_csv(results / "thirds_without_shoulders.csv")
    blocks["shoulders"] = _table(
        ["frame", "Fr", "A (paper)", "packings", "Δθ thirds", "Δθ thirds, shoulders cut",
         "Δθ paper's measure"],
        [[r["drum.rotation"], f"{r['froude']:.3g}", f"{r['paper_A']:.2g}", str(r["packings"]),
          _pm(r["thirds"], r["thirds_err"], 1),
          _pm(r["thirds_without_shoulders"], r["thirds_without_shoulders_err"], 1),
          _pm(r["paper"], r["paper_err"], 1)] for _, r in sh.iterrows()])
    reps = json.loads((results / "repeat_pairs.json").read_text())["pairs"]
    shown = ("overall_angle", "theta_top_paper", "theta_top", "delta_theta_paper")
    blocks["repeats"] = _table(
        ["state point (seed)", "production windows [tau]", *(f"{k}: stopped → capped (z)"
                                                               for k in shown)],
        [[f"A' = {p['cohesion.A']:g}, Omega' = {p['drum.omega']:g}, {p['drum.rotation']} "
          f"({p['fill.seed']})", " → ".join(f"{a:g}–{b:g}" for a, b in p["windows"]),
          *(f"{p['original_value'][k]:.2f} → {p['repeat_value'][k]:.2f} ({p['z'][k]:+.1f})"
            for k in shown)] for p in reps]) if reps else "(no repeat run committed yet)"
    drift = json.loads((results / "production_drift.json").read_text())
    blocks["production_drift"] = _table(
        ["equilibration ended by", "observable", "runs", "median z", "largest z", "z > 2",
         "z > 3 (rising)", "change over the window where z > 3"],
        [[by, k, str(v["runs"]), f"{v['median']:.2f}", f"{v['max']:.2f}", str(v["above_2"]),
          f"{v['above_3']} ({v['rising_above_3']})", "—" if not v["change_above_3"] else
          f"{v['change_above_3'][0]:.3g}–{v['change_above_3'][1]:.3g}"]
         for by, obs in drift["groups"].items() for k, v in obs.items()])
    menu = json.loads((results / "accuracy_cohesive.json").read_text())
    rows = [[f"{r['kn']:g}", f"{r['dt']:.3g}", ", ".join(f"{a:g}" for a in r["cohesion_A"]),
             "/".join(str(n) for n in r["seeds"]) + " vs "
             + "/".join(str(n) for n in r["seeds_reference"]),
             f"{r['mean_z2']:.2f}", f"{r['max_abs_z']:.2f} ({r['worst']}; bound "
             f"{r['max_abs_z_bound']:.2f})",
             f"{r['combined_z'][r['worst_combined']]:+.2f} ({r['worst_combined']}; bound "
             f"{r['max_abs_combined_z_bound']:.2f})" if r.get("worst_combined") else "—",
             f"{r['within_1_sigma']:.0%}",
             ("same classes" if r["regime_classes_equal"] else "classes differ")
             + "; swing z " + ", ".join(f"{z:+.2f}" for z in r["log_swing_z"])
             + f" (bound {r['log_swing_z_bound']:.2f})",
             f"{r['cpu_ratio']:.2f}", "yes" if r["validated"] else "no"]
            for r in menu["rows"]]
    angles = ("theta_top_paper", "theta_bottom_paper", "theta_top", "theta_bottom",
              "overall_angle")
    blocks["softening_shifts"] = _table(
        ["k_n", *(f"{k} (z, both A)" for k in angles)],
        [[f"{r['kn']:g}", *(f"{r['combined_z'][k]:+.2f}" for k in angles)]
         for r in menu["rows"]])
    blocks["softening"] = _table(["k_n", "dt", "A'", "packings (soft vs 2e5)", "mean z²",
                                  "largest |z|", "largest shift common to both A (z)",
                                  "within 1σ", "regime (per A)", "CPU / CPU(2e5)",
                                  "validated"], rows)
    table = pd.read_csv(results / "paper_trends.csv")
    if "warm_start_from" in table:  # a warm start's relaxation is not a cold bed's
        table = table[table["warm_start_from"].isna()]
    rows = []
    for (radius, rot, kn), g in table.groupby(["drum.radius", "drum.rotation", "contact.kn"]):
        g = g[g["continuous_throughout"].astype(bool) & g["steady_time"].notna()]
        if not len(g):
            continue
        t, om = g["steady_time"].astype(float), g["drum.omega"].astype(float)
        rows.append([f"{radius:g}", rot, f"{kn:g}", str(len(g)), f"{om.min():.3g}–{om.max():.3g}",
                     f"{t.min():.1f}–{t.max():.1f} (mean {t.mean():.1f})",
                     f"{(om * t).min():.2f}–{(om * t).max():.2f}"])
    blocks["relaxation"] = _table(["R [d]", "frame", "k_n", "runs called steady",
                                   "Omega' [1/tau]", "t_steady [tau]",
                                   "Omega' t_steady [rad]"], rows)
    grid = points[(points["drum.rotation"] == "gravity") & np.isclose(points["contact.kn"], 2e5)
                  & np.isclose(points["cohesion.A"], 0.016901)
                  & np.isclose(points["drum.omega"], 0.020412)]
    base = grid[np.isclose(grid["drum.width"], 5.0) & np.isclose(grid["numerics.dt"], 2.5e-4)]
    rows = []
    for label, sel in (("W = 10 d", np.isclose(grid["drum.width"], 10.0)),
                       ("dt = 1e-4", np.isclose(grid["numerics.dt"], 1e-4))):
        other = grid[sel]
        if not len(other) or not len(base):
            continue
        o, b = other.iloc[0], base.iloc[0]
        cells = []
        for k in ("theta_top_paper", "delta_theta_paper", "theta_top", "delta_theta",
                  "overall_angle", "delta_over_R", "flowing_layer_thickness"):
            err = math.hypot(o[k + "_err"], b[k + "_err"])
            digits = 3 if k == "delta_over_R" else 1
            cells.append(f"{o[k]:.{digits}f} vs {b[k]:.{digits}f} ({(o[k] - b[k]) / err:+.1f}σ)")
        rows.append([label, f"{int(o['seeds'])} vs {int(b['seeds'])}", *cells])
    blocks["checks"] = _table(["check (A' = 0.0169, Fr = 1e-2, gravity frame)", "packings",
                               "θ_top (paper's)", "Δθ (paper's)", "θ_top (thirds)",
                               "Δθ (thirds)", "overall", "δ/R", "flowing layer [d]"], rows)
    warm = results / "warm_start_pair.json"
    if warm.exists():
        rows = []
        for w in json.loads(warm.read_text()).get("pairs", []):
            label = (f"A' = {w['cohesion.A']:g}, Omega' = {w['drum.omega']:g} "
                     f"({w['drum.rotation']}), seed {w['fill.seed']}, from {w['source']}")
            def cell(v):
                return f"{v:.3g}" if isinstance(v, (int, float)) and math.isfinite(v) else "—"

            for k in w["cold"]:
                rows.append([label, k, cell(w["cold"][k]), cell(w["warm"][k]),
                             f"{w['z'][k]:+.1f}σ" if k in w["z"] else ""])
                label = ""
        blocks["warm_start"] = _table(["pair", "", "cold start", "warm start",
                                       "difference"], rows)
    return blocks


BLOCK = re.compile(r"<!-- drumlmp:(?P<name>[a-z_]+) -->\n(?P<body>.*?)\n?"
                   r"<!-- /drumlmp:(?P=name) -->", re.S)


def update_docs(text: str, blocks: dict[str, str]) -> str:
    """``text`` with each <!-- drumlmp:NAME --> ... <!-- /drumlmp:NAME --> block replaced by
    ``blocks[NAME]`` (blocks the text does not hold are left out)."""
    def fill(m: re.Match) -> str:
        name = m.group("name")
        body = blocks.get(name, m.group("body")).strip("\n")
        return f"<!-- drumlmp:{name} -->\n{body}\n<!-- /drumlmp:{name} -->"

    return BLOCK.sub(fill, text)


def surge_table(table: pd.DataFrame, results: Path) -> dict:
    """The damped-swing fits (analysis.paper.surge_fits) of every run that flows
    continuously in its production window and that no committed run continues, over its
    chain of continuations; a warm start from another state point only with its own series."""
    runs = table[table["regime"].astype(str) == "continuous"]
    folders = [results / f if not Path(f).is_absolute() else Path(f) for f in runs["folder"]]
    warm = {f"{c}/{n}": w for c, n, w in zip(table["campaign"], table["run"],
                                              table["warm_start_from"], strict=True)}
    fits = []
    for (_, r), folder in zip(runs.iterrows(), folders, strict=True):
        fit = surge_fits(folder)
        fit.update({"drum.radius": r["drum.radius"], "drum.rotation": r["drum.rotation"],
                    "contact.kn": r["contact.kn"], "cohesion.A": r["cohesion.A"],
                    "paper_A": r["paper_A"], "drum.omega": r["drum.omega"],
                    "froude": r["froude"],
                    # the chain's first run started cold: its series holds the whole relaxation
                    "cold_start": bool(pd.isna(warm.get(fit["chain"][0], math.nan)))})
        fits.append(fit)
    inner = {name for fit in fits for name in fit["chain"][:-1]}
    return {"what": "kinetic energy and overall angle from t_from on, along each run's chain of "
                    "same-state-point warm starts: y = plateau + exp(-(t - t_from)/tau) "
                    "(A cos + B sin)(2 pi (t - t_from)/P), 1-sigma ranges from the fit's profile",
            "runs": [f for f in fits if f["chain"][-1] not in inner]}


def surge_summary(fits: list[dict]) -> list[list[str]]:
    """Rows of the relaxation-swing table: per drum, frame, contact, A and Fr, the period and
    decay time of the overall angle over the cold starts whose swing is resolved, also in
    radians of the drum's turn."""
    frame = pd.DataFrame([{**{k: f[k] for k in ("drum.radius", "drum.rotation", "contact.kn",
                                                  "paper_A", "drum.omega", "froude",
                                                  "cold_start")},
                           "period": f["overall_angle"]["period"],
                           "tau": f["overall_angle"]["tau"],
                           "resolved": f["overall_angle"]["resolved"]} for f in fits])
    rows = []
    if not len(frame):
        return rows
    frame = frame[frame["cold_start"]]
    keys = ["drum.radius", "drum.rotation", "contact.kn", "paper_A", "drum.omega"]
    for key, runs in frame.groupby(keys):
        radius, rot, kn, a, omega = key
        g = runs[runs["resolved"]]
        if not len(g):
            continue
        rows.append([f"{radius:g}", rot, f"{kn:g}", f"{a:.2g}", f"{g['froude'].iloc[0]:.2g}",
                     f"{len(g)} of {len(runs)}",
                     f"{g['period'].mean():.1f} ({g['period'].min():.1f}–"
                     f"{g['period'].max():.1f})", f"{(g['period'] * omega).mean():.2f}",
                     f"{g['tau'].median():.0f} ({g['tau'].min():.0f}–{g['tau'].max():.0f})",
                     f"{g['tau'].median() * omega:.2f}"])
    return rows


def report(results: Path) -> dict[str, Path]:
    """Tables, error check, frame comparison and figures from the committed run folders."""
    results = Path(results)
    everything = build_table(results)
    # a warm-started run, or a repeat of a committed run, is not another packing of its state
    # point: each is compared on its own; a continuation of a run (the same bed, later)
    # stands for the run it continues; a warm start of a point no cold run has is its packing
    warm = has_cold_partner(everything) & ~is_continuation(everything)
    table = everything[~warm & ~is_repeat(everything) & ~continued(everything)]
    table = table.reset_index(drop=True)
    check = error_check(table)
    points = state_points(table, packing_sds(check))
    pairs = warm_start_pairs(everything, packing_sds(check))
    comparison = frame_comparison(on_grid(points))
    files = {"table": results / "paper_trends.csv", "points": results / "paper_points.csv",
             "errors": results / "paper_errors.json", "frames": results / "frame_study.csv",
             "parting": results / "frame_study.json", "summary": results / "paper_summary.md"}
    # the folder relative to the results folder: the committed table is the same on any machine
    root = results.resolve()
    written = everything.assign(folder=[
        Path(f).resolve().relative_to(root).as_posix() if Path(f).resolve().is_relative_to(root)
        else f for f in everything["folder"]])
    written.to_csv(files["table"], index=False, float_format="%.6g")
    files["warm"] = results / "warm_start_pair.json"
    files["warm"].write_text(json.dumps(pairs, indent=1, default=float) + "\n")
    points.to_csv(files["points"], index=False, float_format="%.6g")
    files["errors"].write_text(json.dumps(check, indent=1, default=float) + "\n")
    comparison.to_csv(files["frames"], index=False, float_format="%.6g")
    files["parting"].write_text(json.dumps(parting_froude(comparison), indent=1) + "\n")
    files["summary"].write_text(markdown(points, comparison, check))
    files["repeats"] = results / "repeat_pairs.json"
    files["repeats"].write_text(json.dumps(repeat_pairs(everything), indent=1,
                                           default=float) + "\n")
    files["shoulders"] = results / "thirds_without_shoulders.csv"
    thirds_without_shoulders(table).to_csv(files["shoulders"], index=False, float_format="%.6g")
    files["drift"] = results / "production_drift.json"
    files["drift"].write_text(json.dumps(production_drift(everything), indent=1) + "\n")
    files["surges"] = results / "surge_fits.json"
    files["surges"].write_text(json.dumps(surge_table(everything, results), indent=1) + "\n")
    files["sizes"] = results / "size_comparison.csv"
    size_comparison(points).to_csv(files["sizes"], index=False, float_format="%.6g")
    soft = softening_comparison(points)
    files["softening"] = results / "softening_cohesive.csv"
    soft.to_csv(files["softening"], index=False, float_format="%.6g")
    files["softening_menu"] = results / "accuracy_cohesive.json"
    files["softening_menu"].write_text(json.dumps(softening_menu(soft), indent=1) + "\n")
    package = Path(__file__).resolve().parents[1] / "data"
    if results.resolve() == default_results().resolve() and package.is_dir():
        # drumlmp info reads the package's copy (an installed wheel has no runs/)
        shutil.copy2(files["softening_menu"], package / files["softening_menu"].name)
    for p in (frame_figures(points, comparison, results)
              + paper_figures(table, points, results) + profile_figures(table, results)):
        files[p.stem] = p
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    h = sub.add_parser("harvest", help="analysed run directories -> committed folders")
    h.add_argument("runs", nargs="+", type=Path)
    h.add_argument("--into", type=Path, required=True, help="the committed campaign folder")
    r = sub.add_parser("report", help="committed folders -> tables, figures")
    r.add_argument("--results", type=Path, default=None)
    d = sub.add_parser("docs", help="rewrite the docs' result tables from the committed files")
    d.add_argument("--results", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.cmd == "docs":
        blocks = doc_blocks(args.results or default_results())
        for doc in DOCS:
            doc.write_text(update_docs(doc.read_text(encoding="utf-8"), blocks),
                           encoding="utf-8")
            print(doc)
        return 0
    if args.cmd == "harvest":
        for p in harvest(args.runs, args.into):
            print(p)
    else:
        for name, p in report(args.results or default_results()).items():
            print(f"{name:28s} {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
