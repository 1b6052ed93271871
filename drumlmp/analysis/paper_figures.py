"""The reproduction's figures (Brewster, Grest & Levine 2009, Figs. 2-6, the regime map, the
frame study) from the tables of :mod:`drumlmp.analysis.paper`: each function takes the run
table or the state points and writes PNG files named after what they show into the results
folder (matplotlib, Agg backend, imported only when a figure is drawn).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from drumlmp.analysis import surface
from drumlmp.analysis.paper import (
    PAPER_FR_MAX,
    continuous_runs,
    on_grid,
    read_json_dict,
    right_frame,
)


def _fig(w=6.4, h=4.8, nrows=1, ncols=1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows),
                             constrained_layout=True, squeeze=False)
    return fig, axes.ravel()


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _froude_axis(ax, label: str = "Fr = R Omega^2 / g") -> None:
    """A log Fr axis labelled at the grid's rates (no overlapping minor labels)."""
    from matplotlib.ticker import FixedLocator, NullFormatter

    ax.set_xscale("log")
    ticks = [3.6e-3, 1e-2, 1.6e-2, 2.5e-2, 4e-2]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.set_xticklabels([f"{t:.2g}" for t in ticks], fontsize=7)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(label)


FRAME_STYLE = {"gravity": dict(marker="o", ls="--", mfc="none"),
               "wall": dict(marker="s", ls="-")}


def frame_figures(points: pd.DataFrame, comparison: pd.DataFrame, out: Path) -> list[Path]:
    """Observables against Fr in both frames, per A; and the difference in sigma."""
    written = []
    grid = on_grid(points)
    grid = grid[grid["all_continuous"]]
    keys = ("theta_top_paper", "theta_bottom_paper", "delta_theta_paper", "delta_theta",
            "overall_angle", "delta_over_R")
    labels = {"theta_top_paper": "theta_top (paper's measure) [deg]",
              "theta_bottom_paper": "theta_bottom (paper's measure) [deg]",
              "delta_theta_paper": "delta_theta (paper's measure) [deg], > 0 concave",
              "delta_theta": "delta_theta (thirds) [deg], > 0 concave",
              "overall_angle": "overall angle [deg]", "delta_over_R": "vortex depth delta / R"}
    fig, axes = _fig(5.0, 4.0, 2, 3)
    As = sorted(grid["paper_A"].round(4).unique())
    for ax, k in zip(axes, keys):
        for i, a in enumerate(As):
            for rot, style in FRAME_STYLE.items():
                g = grid[(grid["paper_A"].round(4) == a) & (grid["drum.rotation"] == rot)]
                g = g.sort_values("froude")
                if len(g):
                    ax.errorbar(g["froude"], g[k], g[k + "_err"], color=f"C{i}", capsize=2,
                                label=f"A = {a:.2g} (paper), {rot}", **style)
        if k.startswith("delta_theta"):
            ax.axhspan(-surface.SHAPE_THRESHOLD_DEG, surface.SHAPE_THRESHOLD_DEG, color="0.9",
                       zorder=-1)
        _froude_axis(ax)
        ax.set_ylabel(labels[k])
    axes[0].legend(fontsize=6)
    fig.suptitle("R = 24 d, W = 5 d: rotating gravity (open, dashed) against the turning wall "
                 "(filled); continuous state points, seed means", fontsize=10)
    written.append(_save(fig, out / "frame_study_observables.png"))

    if len(comparison):
        fig, axes = _fig(5.0, 4.0, 1, 2)
        for ax, ks in zip(axes, (("theta_top_paper", "theta_bottom_paper", "delta_theta_paper",
                                  "overall_angle"), ("delta_theta", "delta_over_R",
                                                     "flowing_layer_thickness"))):
            for j, k in enumerate(ks):
                c = comparison
                ax.scatter(c["froude"] * (1 + 0.04 * (j - 1)), c[f"{k}_z"], s=25, label=k,
                           marker="os^v"[j])
            ax.axhspan(-2, 2, color="0.9", zorder=-1)
            ax.axvline(PAPER_FR_MAX, color="0.4", lw=0.8, ls=":")
            _froude_axis(ax, "Fr = R Omega^2 / g (dotted: the paper's top rate)")
            ax.set_ylabel("(wall - gravity) / combined error")
            ax.legend(fontsize=7)
        fig.suptitle("Where the frames part: grey band |z| < 2", fontsize=10)
        written.append(_save(fig, out / "frame_study_z.png"))
    return written


def _paper_table(points: pd.DataFrame) -> pd.DataFrame:
    """State points as analysis.figures' comparison figures read a series: paper-equivalent
    A and Omega in the cohesion_A and omega columns."""
    t = points.copy()
    t["run"] = [f"A{a:.2g}-Om{o:.3g}" for a, o in zip(t["paper_A"], t["paper_omega"])]
    t["cohesion_A"] = t["paper_A"].round(4)
    t["omega"] = t["paper_omega"]
    t["radius"] = t["drum.radius"]
    t["cohesion_sigma"] = 0.01
    t["theta_local"] = np.nan
    return t


def paper_figures(table: pd.DataFrame, points: pd.DataFrame, results: Path) -> list[Path]:
    """The paper's figures in the frame that is right at each Fr, and the regime map."""
    from drumlmp.analysis import figures as figs

    out = results
    written = []
    grid = on_grid(points)
    right = grid[[right_frame(fr) == rot for fr, rot in zip(grid["froude"],
                                                             grid["drum.rotation"])]]
    cont = right[right["all_continuous"]]

    # the regime map: every run, both frames, W and the cohesionless row told apart
    fig, (ax,) = _fig(7.0, 5.0)
    marks = {"continuous": "o", "uncertain": "D", "intermittent": "s", "stick-slip": "x"}
    finite = table["R_over_lc"].replace(np.inf, np.nan)
    top = float(np.nanmax(finite)) * 2.0 if finite.notna().any() else 100.0
    for regime, mk in marks.items():
        for rot, color in (("gravity", "C0"), ("wall", "C3")):
            for width, size in ((5.0, 40), (10.0, 140)):
                sub = table[(table["regime"] == regime) & (table["drum.rotation"] == rot)
                            & np.isclose(table["drum.width"], width)]
                if not len(sub):
                    continue
                rl = np.where(np.isfinite(sub["R_over_lc"]), sub["R_over_lc"], top)
                jitter = 1.0 + 0.03 * (sub["fill.seed"].to_numpy(float) - 1.5)
                # W = 10 d: large open markers around the W = 5 d ones
                style = ({"color": color} if mk == "x" else
                         {"edgecolors": color,
                          "facecolors": "none" if width == 10.0 else color})
                ax.scatter(sub["froude"] * jitter, rl, marker=mk, s=size,
                           label=f"{regime}, {rot}, W = {width:g} d", **style)
    ax.axhline(top, color="0.7", lw=0.6)
    ax.text(6e-5, top / 1.1, "cohesionless (A = 0): no cohesive length", fontsize=7)
    ax.axvspan(5.5e-5, PAPER_FR_MAX, color="0.92", zorder=-1, label="paper's Fr range")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Fr = R Omega^2 / g")
    ax.set_ylabel("R / l_c")
    ax.legend(fontsize=6, ncol=2)
    ax.set_title("Flow regime of every run, R = 24 d (k_n = 2e5 and softened)")
    written.append(_save(fig, out / "paper_regime_map.png"))

    if len(cont):
        # Fig. 3 with both angle definitions, and Fig. 5a, through analysis.figures
        t = _paper_table(cont)
        fig, axes = _fig(5.5, 4.4, 1, 2)
        figs.compare_fig3(t.assign(theta_top=t["theta_top_paper"],
                                   theta_top_err=t["theta_top_paper_err"],
                                   delta_theta=t["delta_theta_paper"],
                                   delta_theta_err=t["delta_theta_paper_err"]), ax=list(axes))
        axes[0].set_xlabel("paper-equivalent Omega [1/tau] (turning wall above Fr = 3.6e-3)")
        axes[0].set_title("Fig. 3: theta_top, the paper's measure", fontsize=10)
        axes[1].set_xlabel("paper-equivalent A [mgd]")
        axes[1].set_title("Fig. 3 inset: delta_theta (paper's measure), > 0 concave",
                          fontsize=10)
        written.append(_save(fig, out / "paper_fig3_theta_top.png"))
        fig, axes = _fig(5.5, 4.4, 1, 2)
        figs.compare_fig3(t, ax=list(axes))
        axes[0].set_title("Fig. 3: theta_top over the upper third", fontsize=10)
        axes[1].set_title("delta_theta of the thirds", fontsize=10)
        written.append(_save(fig, out / "paper_fig3_theta_top_thirds.png"))
        fig, axes = _fig(5.5, 4.4, 1, 2)
        figs.compare_fig5(t, ax=list(axes))
        fig.delaxes(axes[1])  # Fig. 5b: profile_figures, with w_shear and every run
        axes[0].set_xlabel("paper-equivalent A [mgd]")
        axes[0].set_title("Fig. 5a: vortex depth (seed means, right frame)", fontsize=10)
        written.append(_save(fig, out / "paper_fig5a_vortex_depth.png"))
    return written


def _right_runs(table: pd.DataFrame) -> pd.DataFrame:
    """Continuous runs of the grid's drum in the frame that is right at their Fr."""
    grid = on_grid(table)
    right = [right_frame(fr) == rot for fr, rot in zip(grid["froude"], grid["drum.rotation"])]
    return grid[np.asarray(right, bool) & continuous_runs(grid).to_numpy()]


def _first_seed(runs: pd.DataFrame) -> pd.DataFrame:
    """One run per state point (the lowest seed), so that a figure shows one curve each."""
    return runs.sort_values("fill.seed").drop_duplicates(["cohesion.A", "drum.omega"])


def _a_colors(As) -> dict:
    return {a: f"C{i}" for i, a in enumerate(sorted(As))}


def profile_figures(table: pd.DataFrame, results: Path) -> list[Path]:
    """Figs. 2, 4, 5b and 6 from the committed profiles of the runs in the right frame: (a)
    the cohesions at one rate, (b) the rates at the strongest cohesion."""
    from drumlmp.analysis import figures as figs

    runs = _first_seed(_right_runs(table))
    if not len(runs):
        return []
    runs = runs.assign(A_p=runs["paper_A"].round(4))
    colors = _a_colors(runs["A_p"].unique())
    rates = runs.groupby("A_p")["drum.omega"].apply(lambda s: set(s.round(7)))
    common = set.intersection(*rates.tolist())
    om_fixed = min(common) if common else runs["drum.omega"].min()
    a_fixed = runs["A_p"].max()
    at_rate = runs[np.isclose(runs["drum.omega"], om_fixed)].sort_values("A_p")
    at_a = runs[runs["A_p"] == a_fixed].sort_values("drum.omega")
    cmap = _cmap(len(at_a))
    written = []

    def label_a(r):
        return f"A = {r['paper_A']:.2g} (paper)"

    def label_om(r):
        return (f"Omega = {r['paper_omega'] * 1e3:.3g}e-3 (Fr = {r['froude']:.2g}, "
                f"{r['drum.rotation']})")

    # Fig. 2: the free surface h(x) with its error band, and its deviation from the chord
    fig, axes = _fig(5.6, 4.0, 2, 2)
    for col, (sel, color_of, label) in enumerate(
            ((at_rate, lambda i, r: colors[r["A_p"]], label_a),
             (at_a, lambda i, r: cmap(i), label_om))):
        for i, (_, r) in enumerate(sel.iterrows()):
            f = Path(r["folder"]) / "surface_profile.csv"
            if not f.exists():
                continue
            prof = pd.read_csv(f)
            x, h = prof["x"].to_numpy(float), prof["h"].to_numpy(float)
            err = prof["h_err"].to_numpy(float) if "h_err" in prof else np.zeros_like(h)
            chord = h[0] + (h[-1] - h[0]) * (x - x[0]) / (x[-1] - x[0])
            c = color_of(i, r)
            for ax, y in ((axes[col], h), (axes[2 + col], h - chord)):
                ax.plot(x, y, color=c, lw=1.2, label=label(r))
                ax.fill_between(x, y - err, y + err, color=c, alpha=0.25, lw=0)
        axes[col].set_ylabel("h [d]")
        axes[2 + col].set_ylabel("h - chord [d] (> 0 convex)")
        axes[2 + col].axhline(0, color="0.5", lw=0.8)
        for ax in (axes[col], axes[2 + col]):
            ax.set_xlabel("x [d] (along the mean surface)")
            ax.legend(fontsize=7)
    om_p = at_rate["paper_omega"].iloc[0] if len(at_rate) else math.nan
    axes[0].set_title(f"(a) Omega = {om_p * 1e3:.3g}e-3 (paper), seed 1; band: +-1 sigma",
                      fontsize=9)
    axes[1].set_title(f"(b) A = {a_fixed:.2g} (paper), seed 1", fontsize=9)
    fig.suptitle("Fig. 2: free surfaces, R = 24 d (turning wall above Fr = 3.6e-3)",
                 fontsize=10)
    written.append(_save(fig, results / "paper_fig2_surface_profiles.png"))

    # Fig. 4: the velocity field at the lowest and the highest rate of the middle cohesion
    mid = sorted(runs["A_p"].unique())[len(runs["A_p"].unique()) // 2]
    sel = runs[runs["A_p"] == mid].sort_values("drum.omega")
    picks = [r for _, r in sel.iloc[[0, -1]].drop_duplicates("run").iterrows()
             if (Path(r["folder"]) / "velocity_field.csv").exists()]
    if picks:
        fig, axes = _fig(5.6, 4.6, 1, len(picks))
        for ax, r in zip(axes, picks):
            f = pd.read_csv(Path(r["folder"]) / "velocity_field.csv")
            f = f[f["in_bed"].astype(bool) | (f["phi"] > 0.05)]
            sm = read_json_dict(Path(r["folder"]) / "summary.json")
            q = ax.quiver(f["x"], f["y"], f["vx"], f["vy"], f["speed"], cmap="viridis",
                          angles="xy", scale_units="xy", scale=0.5, width=0.004)
            ax.quiverkey(q, 0.78, 0.92, 1.0, "1 sqrt(gd)", labelpos="E",
                         fontproperties={"size": 7})
            fig.colorbar(q, ax=ax, shrink=0.7, label="|v| [sqrt(gd)]")
            R = float(r["drum.radius"])
            tt = np.linspace(0, 2 * np.pi, 200)
            ax.plot(R * np.cos(tt), R * np.sin(tt), "k-", lw=0.8)
            ax.plot([0], [0], "kx", ms=9, label="drum axis")
            if "vortex_x" in sm:
                ax.plot([sm["vortex_x"]], [sm["vortex_y"]], "o", color="red", ms=7,
                        label="vortex core")
            ax.set_xlim(-R - 1, R + 1)
            ax.set_ylim(-R - 1, 0.6 * R)
            ax.set_aspect("equal")
            ax.set_xlabel("x [d]")
            ax.set_ylabel("y [d]")
            ax.legend(fontsize=7, loc="upper left")
            ax.set_title(f"A = {r['paper_A']:.2g}, {label_om(r)}", fontsize=8)
        fig.suptitle("Fig. 4: velocity field (as velocity_field.csv holds it: z and time "
                     "averaged)", fontsize=10)
        written.append(_save(fig, results / "paper_fig4_velocity_field.png"))

    # Fig. 5b: the plug against the local surface angle, each A in its colour, with Eq. 8
    fig, (ax,) = _fig(6.4, 4.6)
    allruns = _right_runs(table)
    allruns = allruns.assign(A_p=allruns["paper_A"].round(4))
    th = np.linspace(15.0, 45.0, 100)
    for a, g in allruns.groupby("A_p"):
        c = colors.get(a, "k")
        ax.errorbar(g["theta_local"], g["plug_w"], g["plug_w_err"], fmt="o", color=c,
                    capsize=2, label=f"A = {a:.2g} (paper): strict w")
        ax.plot(g["theta_local"], g["plug_w_shear"], "^", mfc="none", color=c,
                label=f"A = {a:.2g}: w_shear")
        A_sim = float(g["cohesion.A"].iloc[0])
        if A_sim > 0:
            ax.plot(th, (math.e - 1.0) * A_sim / (math.e * 0.01 * np.sin(np.radians(th))),
                    "-", color=c, lw=1, label=f"Eq. 8, A' = {A_sim:.3g}")
    ax.set_xlabel("local surface angle theta_local [deg] (as the tables use it)")
    ax.set_ylabel("plug thickness [d]")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 5b: the surface plug, every continuous run in the right frame",
                 fontsize=10)
    written.append(_save(fig, results / "paper_fig5b_plug.png"))

    # Fig. 6: v_theta along the line through the core, (a) the cohesions, (b) the rates
    fig, axes = _fig(6.4, 4.8, 1, 2)
    for ax, sel in ((axes[0], at_rate), (axes[1], at_a)):
        rows = [r for _, r in sel.iterrows()
                if (Path(r["folder"]) / "vtheta_profile.csv").exists()]
        if not rows:
            continue
        t = pd.DataFrame(rows)
        t = t.assign(radius=t["drum.radius"], omega=t["paper_omega"], cohesion_A=t["A_p"],
                     run=[f"seed {int(sd)}" for sd in t["fill.seed"]])
        figs.compare_fig6(t, [pd.read_csv(Path(r["folder"]) / "vtheta_profile.csv")
                              for r in rows], ax=ax)
    axes[0].set_title(f"Fig. 6a: A varies, Omega = {om_p * 1e3:.3g}e-3 (paper)", fontsize=9)
    axes[1].set_title(f"Fig. 6b: Omega varies, A = {a_fixed:.2g} (paper)", fontsize=9)
    written.append(_save(fig, results / "paper_fig6_vtheta.png"))
    return written


def _cmap(n: int):
    import matplotlib

    cm = matplotlib.colormaps["plasma"]
    return lambda i: cm(0.1 + 0.75 * i / max(n - 1, 1))
