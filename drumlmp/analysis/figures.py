"""Figures named after the paper's (Brewster, Grest & Levine 2009, Figs. 1-6).

Drawn with matplotlib's object API on the Agg canvas (no pyplot state, no GUI backend).
Axes in d, tau, sqrt(gd); lab frame, drum axis at (0, 0), clockwise rotation (surface rising
to the left).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure

from drumlmp.analysis import flow, surface
from drumlmp.analysis.results import RunAnalysis

if TYPE_CHECKING:
    import pandas as pd

DPI = 110
# Fig. 1's grains (grain_collection, also the movie's): surface blue, interior red
SURFACE_RGBA = (0.15, 0.3, 0.9, 1.0)
INTERIOR_RGBA = (0.85, 0.15, 0.1, 1.0)


def _figure(w: float = 6.4, h: float = 5.2, ncols: int = 1) -> tuple[Figure, list]:
    fig = Figure(figsize=(w, h), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, ncols, k + 1) for k in range(ncols)]
    return fig, axes


def _drum(ax, radius: float, **kw) -> None:
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(radius * np.cos(t), radius * np.sin(t), color=kw.pop("color", "0.5"),
            lw=kw.pop("lw", 1.0), **kw)


def _bed_axes(ax, radius: float) -> None:
    """The drum's circle and equal axes framing the bed (lower part of the drum), in d."""
    _drum(ax, radius)
    lim = radius + 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim * 0.6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [d]")
    ax.set_ylabel("y [d]")


def _fmt(v: float, e: float | None = None, digits: int = 1) -> str:
    if v is None or not np.isfinite(v):
        return "n/a"
    if e is None or not np.isfinite(e):
        return f"{v:.{digits}f}"
    return f"{v:.{digits}f} ± {e:.{digits}f}"


def _title(result: RunAnalysis) -> str:
    i = result.info
    t0, t1 = result.data.t_span
    text = (f"R = {i.radius:g} d, Omega = {i.omega:g}/tau, A = {i.cohesion_A:g} mgd "
            f"({result.data.source}, t = {t0:g}-{t1:g} tau)")
    regime = result.summary.get("regime", "unknown")
    if regime == "uncertain":
        text += "\nWARNING: flow regime uncertain (near a threshold or surging)"
    elif regime not in ("continuous", "unknown"):
        text += f"\nWARNING: {regime} flow, not the paper's continuous regime"
    return text


def _axes(ax, w: float, h: float, ncols: int = 1) -> tuple[Figure, list]:
    """The figure and axes to draw on: ``ax`` (one Axes, or ``ncols`` of them) when given,
    else a new figure of ``w`` x ``h`` inches."""
    if ax is None:
        return _figure(w, h, ncols)
    axes = list(ax) if isinstance(ax, (list, tuple)) else [ax]
    if len(axes) != ncols:
        raise ValueError(f"this figure draws on {ncols} axes, got {len(axes)}")
    return axes[0].figure, axes


def run_figures(result: RunAnalysis) -> dict[str, Figure]:
    """Figs. 1-6 of one analysed run, by file name (fig1_snapshot.png ... fig6_vtheta.png);
    the pipeline saves them."""
    return {f"{draw.__name__}.png": draw(result) for draw in RUN_FIGURES}


def grain_collection(ax, x: np.ndarray, y: np.ndarray, d: np.ndarray, blue: np.ndarray
                     ) -> EllipseCollection:
    """Grains of diameter ``d`` [d] at (x, y) as discs in ``ax``'s data units, the ``blue``
    (surface) ones blue and the others red, black edges: Fig. 1's look, also the movie's."""
    colors = np.where(np.asarray(blue)[:, None], [SURFACE_RGBA], [INTERIOR_RGBA])
    return EllipseCollection(d, d, np.zeros_like(d), units="xy",
                             offsets=np.column_stack([x, y]), offset_transform=ax.transData,
                             facecolors=colors, edgecolors="k", linewidths=0.2)


def fig1_snapshot(result: RunAnalysis, ax=None) -> Figure:
    """Last frame projected on x-y (lab frame): grains within 1.5 d of the free surface blue,
    interior grains red; wall grains are not dumped (hidden). Without dumps: the packing map."""
    m, info = result.blocks.full, result.info
    fig, (ax,) = _axes(ax, 6.4, 6.0)
    snap = result.snapshot
    if snap is not None:
        order = np.argsort(snap["z"])
        x, y, d = snap["x"][order], snap["y"][order], snap["d"][order]
        blue = surface.surface_grains(x, y, m.x, m.h, m.angles, 1.5)
        ax.add_collection(grain_collection(ax, x, y, d, blue))
        t = snap["step"] * info.dt
        ax.set_title(f"Fig. 1: snapshot at t = {t:g} tau ({int(blue.sum())} surface grains "
                     "blue)\n" + _title(result), fontsize=9)
    else:
        g = m.field.grid
        im = ax.pcolormesh(g.xlo + np.arange(g.nx + 1) * g.dx, g.ylo + np.arange(g.ny + 1)
                           * g.dy, m.field.phi, cmap="Reds", vmin=0, vmax=0.7)
        fig.colorbar(im, ax=ax, label="packing fraction")
        ax.plot(m.x, m.h, "b-", lw=2, label="free surface")
        ax.set_title("Fig. 1 (no dump: mean packing instead of a snapshot)\n" + _title(result),
                     fontsize=9)
    _drum(ax, info.radius, ls="--")
    lim = info.radius + 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [d]")
    ax.set_ylabel("y [d]")
    return fig


def fig2_surface_profile(result: RunAnalysis, ax=None) -> Figure:
    """Free surface h(x) with its jackknife error band, in the drum."""
    m, info = result.blocks.full, result.info
    tab = result.tables["surface_profile.csv"]
    fig, (ax,) = _axes(ax, 6.4, 5.0)
    ax.plot(tab["x"], tab["h"], "k-", lw=1.5, label="h(x): phi = phi_bulk/2")
    if np.isfinite(tab["h_err"]).any():
        ax.fill_between(tab["x"], tab["h"] - tab["h_err"], tab["h"] + tab["h_err"],
                        color="0.6", alpha=0.5, label="± 1 s.e.")
    _drum(ax, info.radius)
    ax.plot([0], [0], "kx", ms=8)
    ax.set_aspect("equal")
    lim = info.radius + 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim * 0.6)
    ax.set_xlabel("x [d]")
    ax.set_ylabel("h [d]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Fig. 2: free surface, phi_bulk = {m.values['phi_bulk']:.3f}\n"
                 + _title(result), fontsize=9)
    return fig


def fig3_surface_angles(result: RunAnalysis, ax=None) -> Figure:
    """Surface with the fitted lines of the upper third, lower third and middle 80 %."""
    m, s = result.blocks.full, result.summary
    fig, (ax,) = _axes(ax, 6.8, 4.8)
    ok = np.isfinite(m.h)
    ax.plot(m.x[ok], m.h[ok], "o", color="k", ms=3, label="h(x)")
    styles = {"top": ("tab:red", "theta_top"), "bottom": ("tab:blue", "theta_bottom"),
              "overall": ("tab:green", "overall_angle")}
    for name, (color, key) in styles.items():
        a, b, lo, hi = m.angles.fits.get(name, (np.nan,) * 4)
        if not np.isfinite(b):
            continue
        xx = np.array([lo, hi])
        ax.plot(xx, a + b * xx, "-", color=color, lw=2 if name != "overall" else 1,
                label=f"{key} = {_fmt(s[key], s[key + '_err'])}°")
    ax.set_xlabel("x [d]")
    ax.set_ylabel("h [d]")
    ax.legend(fontsize=8, loc="upper right")
    ax.text(0.02, 0.04, f"delta_theta = {_fmt(s['delta_theta'], s['delta_theta_err'])}°: "
            f"{s['shape']} (|delta_theta| > {s['shape_threshold']:g}° is not flat)",
            transform=ax.transAxes, fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Fig. 3: surface angles (upper / lower third of the chord)\n" + _title(result),
                 fontsize=9)
    return fig


def _bed_cells(result: RunAnalysis) -> np.ndarray:
    f = result.blocks.full.field
    pb = result.blocks.full.values["phi_bulk"]
    return (f.phi > 0.25 * pb) & np.isfinite(f.vx)


def fig4_velocity_field(result: RunAnalysis, ax=None) -> Figure:
    """Lab-frame velocity vectors (colour = speed), drum axis (black cross), vortex core
    (red dot), free surface."""
    m, info = result.blocks.full, result.info
    f = m.field
    X, Y = f.grid.centers()
    sel = _bed_cells(result)
    fig, (ax,) = _axes(ax, 6.8, 6.0)
    speed = f.speed[sel]
    vmax = float(np.nanmax(speed)) if speed.size else 1.0
    # arrow length ~ sqrt(|v|) so that the slow solid-body region stays visible
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.sqrt(speed / max(vmax, 1e-12)) * 0.95 * f.grid.dx / np.maximum(speed, 1e-12)
    q = ax.quiver(X[sel], Y[sel], f.vx[sel] * scale, f.vy[sel] * scale, speed,
                  cmap="viridis", pivot="mid", angles="xy", scale_units="xy", scale=1.0)
    fig.colorbar(q, ax=ax, shrink=0.8, label="|v| [sqrt(gd)] (arrow length ~ sqrt|v|)")
    ax.plot(m.x, m.h, "-", color="tab:blue", lw=1.5, label="free surface")
    ax.plot([0], [0], "kx", ms=10, mew=2, label="drum axis")
    if m.core.found:
        ax.plot([m.core.x], [m.core.y], "o", color="red", ms=8, label="vortex core")
    _bed_axes(ax, info.radius)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("Fig. 4: lab-frame velocity field (z and time averaged)\n" + _title(result),
                 fontsize=9)
    return fig


def _nearest_on_surface(m, px: float, py: float) -> tuple[float, float]:
    ok = np.isfinite(m.h)
    xs = np.linspace(m.x[ok].min(), m.x[ok].max(), 2000)
    hs = np.interp(xs, m.x[ok], m.h[ok])
    k = int(np.argmin(np.hypot(xs - px, hs - py)))
    return float(xs[k]), float(hs[k])


def fig5_vortex_depth(result: RunAnalysis, ax=None) -> Figure:
    """(a) vortex depth delta: the shortest segment from the core to the surface;
    (b) shear rate along the line from the axis through the core, with the plug thickness w,
    the weak-shear layer w_shear and Eq. 8's prediction."""
    m, s, info = result.blocks.full, result.summary, result.info
    fig, (ax, bx) = _axes(ax, 11.0, 4.8, ncols=2)
    f = m.field
    g = f.grid
    speed = np.where(_bed_cells(result), f.speed, np.nan)
    im = ax.pcolormesh(g.xlo + np.arange(g.nx + 1) * g.dx, g.ylo + np.arange(g.ny + 1) * g.dy,
                       speed, cmap="magma_r")
    fig.colorbar(im, ax=ax, shrink=0.8, label="|v| [sqrt(gd)]")
    ax.plot(m.x, m.h, "-", color="tab:blue", lw=1.5)
    ax.plot([0], [0], "kx", ms=10, mew=2)
    if m.core.found and np.isfinite(s["delta"]):
        qx, qy = _nearest_on_surface(m, m.core.x, m.core.y)
        ax.plot([m.core.x, qx], [m.core.y, qy], "c-", lw=2,
                label=f"delta = {_fmt(s['delta'], s['delta_err'], 2)} d")
        ax.plot([m.core.x], [m.core.y], "o", color="red", ms=8)
        r = m.radial
        ax.plot([0, info.radius * r.ux], [0, info.radius * r.uy], "k:", lw=1,
                label="line axis-core")
        ax.legend(fontsize=8, loc="upper right")
    _bed_axes(ax, info.radius)
    ax.set_title(f"Fig. 5a: delta/R = {_fmt(s['delta_over_R'], s['delta_over_R_err'], 3)}",
                 fontsize=9)
    r = m.radial
    if np.isfinite(r.r_s):
        depth = r.r - r.r_s
        sel = depth >= 0
        bx.plot(depth[sel], r.shear[sel], "k-", label="|d v_theta / dr|")
        gmax = s.get("max_shear_rate")
        if gmax is not None and np.isfinite(gmax):
            bx.axhline(flow.PLUG_FRACTION * gmax, color="0.5", ls=":",
                       label=f"{flow.PLUG_FRACTION:g} x max")
            bx.axhline(flow.PLUG_SHEAR_FRACTION * gmax, color="0.5", ls="--", lw=0.8,
                       label=f"{flow.PLUG_SHEAR_FRACTION:g} x max")
        if np.isfinite(s["plug_w"]):
            bx.axvline(s["plug_w"], color="tab:red", ls="--",
                       label=f"w = {_fmt(s['plug_w'], s['plug_w_err'], 2)} d")
        if np.isfinite(s.get("plug_w_shear", np.nan)):
            bx.axvline(s["plug_w_shear"], color="tab:orange", ls="--",
                       label=f"w_shear = {_fmt(s['plug_w_shear'], s['plug_w_shear_err'], 2)} d")
        if np.isfinite(s["plug_w_eq8"]):
            bx.axvline(s["plug_w_eq8"], color="tab:green", ls="-.",
                       label=f"Eq. 8: {s['plug_w_eq8']:.2f} d")
        if np.isfinite(r.r_v):
            bx.axvline(r.r_v - r.r_s, color="red", lw=0.8, label="vortex core")
        bx.set_xlim(0, max(1.0, (info.radius - r.r_s)))
        bx.legend(fontsize=8)
    bx.set_xlabel("depth below the surface along the line [d]")
    bx.set_ylabel("shear rate [1/tau]")
    bx.set_title("Fig. 5b: surface plug from the shear-rate profile", fontsize=9)
    fig.suptitle(_title(result), fontsize=9)
    return fig


def fig6_vtheta(result: RunAnalysis, ax=None) -> Figure:
    """v_theta(r) along the line from the axis through the core; inset: v_theta - v_solid."""
    m, s, info = result.blocks.full, result.summary, result.info
    tab = result.tables["vtheta_profile.csv"]
    fig, (ax,) = _axes(ax, 6.8, 5.0)
    ax.plot(tab["r"], tab["v_theta"], "k-", lw=1.5, label="v_theta")
    if np.isfinite(tab["v_theta_err"]).any():
        ax.fill_between(tab["r"], tab["v_theta"] - tab["v_theta_err"],
                        tab["v_theta"] + tab["v_theta_err"], color="0.6", alpha=0.5)
    ax.plot(tab["r"], tab["v_solid"], "b--", lw=1, label="solid body -Omega r")
    ax.axhline(0, color="0.7", lw=0.8)
    r = m.radial
    for val, name, color in ((r.r_s, "surface", "tab:blue"), (r.r_v, "vortex core", "red")):
        if np.isfinite(val):
            ax.axvline(val, color=color, ls=":", lw=1, label=name)
    thick = s["flowing_layer_thickness"]
    if np.isfinite(thick) and np.isfinite(r.r_s):
        ax.axvspan(r.r_s, r.r_s + thick, color="orange", alpha=0.15,
                   label=f"flowing layer {thick:.1f} d")
    ax.set_xlim(0, info.radius)
    ax.set_xlabel("r [d] (from the drum axis through the vortex core)")
    ax.set_ylabel("v_theta [sqrt(gd)]")
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title("Fig. 6: tangential velocity; fluxes down / up = "
                 f"{_fmt(s['mass_flux_down'], None, 3)} / {_fmt(s['mass_flux_up'], None, 3)}"
                 f" d sqrt(gd)\n" + _title(result), fontsize=9)
    ins = ax.inset_axes([0.6, 0.6, 0.37, 0.35])
    ins.plot(tab["r"], tab["dv"], "k-", lw=1)
    ins.axhline(0, color="0.7", lw=0.8)
    ins.set_xlim(0, info.radius)
    ins.set_xlabel("r [d]", fontsize=7)
    ins.set_ylabel("v_theta + Omega r", fontsize=7)
    ins.tick_params(labelsize=6)
    return fig


# --------------------------------------------------------------------------- compare

def _label(row) -> str:
    return f"{row['run']}: R={row['radius']:g}, Omega={row['omega']:g}, A={row['cohesion_A']:g}"


COMPARE_NUMBERS = ("radius", "omega", "cohesion_A", "cohesion_sigma", "theta_top",
                   "theta_top_err", "delta_theta", "delta_theta_err", "delta_over_R",
                   "delta_over_R_err", "theta_local", "overall_angle", "plug_w")


def _numeric(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with the plotted columns as floats: a value summary.json holds as null (an
    error a short run cannot estimate) becomes NaN, and so does a negative error."""
    import pandas as pd

    table = table.copy()
    for key in COMPARE_NUMBERS:
        col = (pd.to_numeric(table[key], errors="coerce") if key in table
               else pd.Series(np.nan, index=table.index))
        table[key] = col.astype(float)
        if key.endswith("_err"):
            table.loc[~(table[key] >= 0), key] = np.nan
    return table


def _errorbar(ax, x, y, err, **kw) -> None:
    """``ax.errorbar`` that draws the points without bars where the error is NaN."""
    err = np.asarray(err, float)
    ax.errorbar(np.asarray(x, float), np.asarray(y, float),
                yerr=None if np.isnan(err).all() else err, **kw)


def compare_figures(table: pd.DataFrame, surfaces: list[pd.DataFrame],
                    profiles: list[pd.DataFrame]) -> dict[str, Figure]:
    """Overlays of several runs, Figs. 2, 3, 5 and 6 of the paper, by file name; the pipeline
    saves them. A missing value or error (NaN, or null in summary.json) is drawn without a
    point or without an error bar."""
    table = _numeric(table)
    return {"fig2_compare_surface.png": compare_fig2(table, surfaces),
            "fig3_compare_angles.png": compare_fig3(table),
            "fig5_compare_vortex_plug.png": compare_fig5(table),
            "fig6_compare_vtheta.png": compare_fig6(table, profiles)}


def _rows(table: pd.DataFrame) -> list:
    return [table.iloc[k] for k in range(len(table))]


def compare_fig2(table: pd.DataFrame, surfaces: list[pd.DataFrame], ax=None) -> Figure:
    """Fig. 2 of a series: the free-surface profiles h(x) [d]; ``table`` as compare_figures
    makes it (one row per run, plotted columns numeric)."""
    fig, (ax,) = _axes(ax, 6.8, 5.0)
    rows = _rows(table)
    for row, surf in zip(rows, surfaces, strict=True):
        ax.plot(surf["x"], surf["h"], "-", lw=1.5, label=_label(row))
    ax.set_xlabel("x [d]")
    ax.set_ylabel("h [d]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 2: free-surface profiles", fontsize=10)
    return fig


def compare_fig3(table: pd.DataFrame, ax=None) -> Figure:
    """Fig. 3 of a series: theta_top against Omega per A, delta_theta against A per Omega
    [deg]; ``ax``: two axes."""
    fig, (ax, bx) = _axes(ax, 11.0, 4.6, ncols=2)
    for A, grp in table.groupby("cohesion_A"):
        grp = grp.sort_values("omega")
        _errorbar(ax, grp["omega"], grp["theta_top"], grp["theta_top_err"], marker="o",
                  capsize=3, label=f"A = {A:g} mgd")
    ax.set_xlabel("Omega [1/tau]")
    ax.set_ylabel("theta_top [deg]")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 3: upper-section angle", fontsize=10)
    for om, grp in table.groupby("omega"):
        grp = grp.sort_values("cohesion_A")
        _errorbar(bx, grp["cohesion_A"], grp["delta_theta"], grp["delta_theta_err"],
                  marker="s", capsize=3, label=f"Omega = {om:g}/tau")
    bx.axhline(0, color="0.6", lw=0.8)
    bx.set_xlabel("A [mgd]")
    bx.set_ylabel("delta_theta = theta_top - theta_bottom [deg]")
    bx.legend(fontsize=8)
    bx.set_title("Fig. 3 inset: > 0 concave (inverted S), < 0 convex", fontsize=10)
    return fig


def compare_fig5(table: pd.DataFrame, ax=None) -> Figure:
    """Fig. 5 of a series: delta/R against A per Omega, the plug w/A [d/mgd] against the
    surface angle with Eq. 8; ``ax``: two axes."""
    fig, (ax, bx) = _axes(ax, 11.0, 4.6, ncols=2)
    for om, grp in table.groupby("omega"):
        grp = grp.sort_values("cohesion_A")
        _errorbar(ax, grp["cohesion_A"], grp["delta_over_R"], grp["delta_over_R_err"],
                  marker="o", capsize=3, label=f"Omega = {om:g}/tau")
    ax.set_xlabel("A [mgd]")
    ax.set_ylabel("delta / R")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 5a: vortex depth", fontsize=10)
    coh = table[table["cohesion_A"] > 0]
    if len(coh):
        for A, grp in coh.groupby("cohesion_A"):
            bx.plot(grp["theta_local"], grp["plug_w"] / A, "o", mfc="none",
                    label=f"A = {A:g}, local angle")
            bx.plot(grp["overall_angle"], grp["plug_w"] / A, "o", label=f"A = {A:g}, overall")
        th = np.linspace(10, 45, 100)
        for sigma in sorted(set(coh["cohesion_sigma"].dropna())):
            bx.plot(th, (math.e - 1) / (math.e * sigma * np.sin(np.radians(th))), "k-",
                    lw=1, label=f"Eq. 8, sigma = {sigma:g} d")
        bx.legend(fontsize=8)
    else:
        bx.text(0.5, 0.5, "no cohesive run (A = 0): no plug", ha="center",
                transform=bx.transAxes)
    bx.set_xlabel("surface angle [deg]")
    bx.set_ylabel("w / A [d / mgd]")
    bx.set_title("Fig. 5b: surface plug", fontsize=10)
    return fig


def compare_fig6(table: pd.DataFrame, profiles: list[pd.DataFrame], ax=None) -> Figure:
    """Fig. 6 of a series: v_theta(r) [sqrt(gd)], with v_theta + Omega r in the inset."""
    fig, (ax,) = _axes(ax, 6.8, 5.0)
    rows = _rows(table)
    ins = ax.inset_axes([0.6, 0.6, 0.37, 0.35])
    for row, prof in zip(rows, profiles, strict=True):
        line = ax.plot(prof["r"], prof["v_theta"], "-", lw=1.3, label=_label(row))[0]
        ins.plot(prof["r"], prof["dv"], "-", lw=1, color=line.get_color())
    ax.axhline(0, color="0.7", lw=0.8)
    ins.axhline(0, color="0.7", lw=0.8)
    ax.set_xlabel("r [d]")
    ax.set_ylabel("v_theta [sqrt(gd)]")
    ins.set_ylabel("v_theta + Omega r", fontsize=7)
    ins.tick_params(labelsize=6)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title("Fig. 6: v_theta along the line from the axis through the core", fontsize=10)
    return fig


RUN_FIGURES = (fig1_snapshot, fig2_surface_profile, fig3_surface_angles, fig4_velocity_field,
               fig5_vortex_depth, fig6_vtheta)
