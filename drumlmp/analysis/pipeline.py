"""analyze_run and compare_runs: from a run directory to tables, summary.json and figures.

Units: lengths d, times tau = sqrt(d/g), velocities sqrt(gd), angles degrees, fluxes
d sqrt(gd) (solid volume per unit time per unit axial length). Conventions and definitions:
:mod:`drumlmp.analysis.geometry`, :mod:`drumlmp.analysis.surface`,
:mod:`drumlmp.analysis.flow`. Standard errors (``<key>_err``) are jackknife errors over
blocks of consecutive frames (dumps: up to 10 blocks) or over the averaging intervals of the
in-situ averages (often only 2-4, so the error is itself uncertain).
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from drumlmp import rundir
from drumlmp.analysis import flow
from drumlmp.analysis.frame_forces import neglected_forces
from drumlmp.analysis.geometry import jackknife_field_error
from drumlmp.analysis.instant import FRAME_KEYS
from drumlmp.analysis.observables import SCALARS, BlockMeasurement, measure_blocks
from drumlmp.analysis.readers import (
    DataSet,
    RunInfo,
    load_run_info,
    read_averages,
    read_dumps,
    snapshot_from_dump,
)
from drumlmp.analysis.regime import classify
from drumlmp.analysis.results import RunAnalysis
from drumlmp.analysis.steady import production_trends
from drumlmp.analysis.surface import SHAPE_THRESHOLD_DEG
from drumlmp.analysis.uncertainty import inflation
from drumlmp.errors import DrumlmpError
from drumlmp.jsonfiles import json_safe

SOURCES = ("auto", "dumps", "averages")
DEFINITIONS = {
    "surface": "h(x): where the z- and time-averaged packing falls to half its bulk value",
    "angles": "atan(-dh/dx) of line fits: theta_top over the upper (left) third of the "
              "surface's x-range, theta_bottom over the lower third, overall_angle over the "
              "middle 80 %, theta_local over a third centred above the vortex core",
    "angles_paper": "the paper's regions of constant slope: the surface within 5 d of the "
                    "wall left out, then a continuous two-piece line with a free break (each "
                    "piece >= 20 % of the rest and 4 columns); theta_top_paper and "
                    "theta_bottom_paper are its upper and lower pieces, slope_break_x the break",
    "shape": "concave (inverted S) if delta_theta > +shape_threshold, convex if < "
             "-shape_threshold, else flat (shape_paper: the same of delta_theta_paper)",
    "frame_forces": "the rotating-gravity frame's neglected forces over g: centrifugal at "
                    "the wall R Omega^2, Coriolis 2 Omega u with u the fastest speed "
                    "relative to the drum along the line through the core",
    "vortex": "cell of smallest lab-frame |v| in the bed (phi >= phi_bulk/2, >= 1 d below "
              "the surface, >= 2 d from the wall, below the middle 60 % of the surface), "
              "refined by a local linear fit; delta = shortest distance to the surface",
    "v_theta": "counter-clockwise tangential velocity along the line from the axis through "
               "the core; solid body = -Omega r",
    "mass_flux": "down = int_0^R_v phi v_theta dr, up = int_R_v^R phi v_theta dr; imbalance ="
                 " (down + up) / ((down - up) / 2)",
    "continuity": "residual = (down + up - measured rate of change of the solid volume "
                  "counter-clockwise of the line) / ((down - up) / 2)",
    "flowing_layer": "from the surface along the line to where |v_theta + Omega r| < 0.1 "
                     "Omega R beyond the core",
    "plug": "depth below the surface along the line where |dv_theta/dr| first reaches 0.25 "
            "of its maximum in the flowing layer (plug_w_shear: 0.5 of it, a surface layer "
            "of weak shear); Eq. 8 w = A (e-1) / (e sigma sin theta_local)",
}
TABLES = ("surface_profile.csv", "velocity_field.csv", "vtheta_profile.csv")
WINDOW_TOLERANCE = 1e-6  # [steps]: a window's ends are times, rounded here to whole steps


def load_dataset(info: RunInfo, source: str = "auto", *,
                 window: tuple[float, float] | None = None,
                 nblocks: int | None = None) -> DataSet:
    """The coarse-grained fields of a run from ``source`` ("dumps", "averages" or "auto":
    dumps when the run has a dump file, else the in-situ averages).

    ``window`` = (t0, t1) [tau, the run's clock: step x dt, as ``time_span``]: only the dump
    frames with t0 <= t <= t1, or the averaging intervals lying wholly within it, are used:
    the data set (fields, jackknife blocks, per-frame series, time span, last frame) is the
    one of a run that holds only those. The window must lie within the production stage
    (:func:`production_window`). ``nblocks``: jackknife blocks of consecutive dump frames
    (default up to 10; the in-situ averages have one block per interval)."""
    if source not in SOURCES:
        raise DrumlmpError(f"--source {source!r}: choose one of {', '.join(SOURCES)}")
    if nblocks is not None and (not isinstance(nblocks, (int, np.integer))
                                or isinstance(nblocks, bool) or nblocks < 1):
        raise DrumlmpError(f"nblocks = {nblocks!r}: give a whole number >= 1")
    steps = production_window(info, window) if window is not None else None
    if source == "auto":
        if info.dump_path is not None and info.dump_path.exists():
            source = "dumps"
        elif info.averages_path is not None and info.averages_path.exists():
            source = "averages"
        else:
            status = info.run_status()
            raise DrumlmpError(f"run directory {info.run_dir}: no production data (neither a "
                               f"dump nor in-situ averages; run status: {status or 'unknown'})")
    if source == "dumps":
        return read_dumps(info, nblocks=int(nblocks) if nblocks else None, step_range=steps)
    if nblocks is not None:
        raise DrumlmpError(f"nblocks = {nblocks}: the in-situ averages of {info.run_dir} have "
                           "one jackknife block per averaging interval; nblocks is for dumps")
    return read_averages(info, step_range=steps)


def production_window(info: RunInfo, window) -> tuple[int, int]:
    """The steps lo..hi (inclusive) of the time window (t0, t1) [tau, step x dt]: two finite
    numbers, t0 < t1, both within the production stage (to 1e-6 of a step). Anything else is
    refused with one line."""
    try:
        t0, t1 = window
    except (TypeError, ValueError):
        raise DrumlmpError(f"window {rundir.one_line(repr(window))[:80]}: give two times "
                           "(t0, t1) in tau") from None
    for t in (t0, t1):
        if not isinstance(t, (int, float, np.integer, np.floating)) or isinstance(t, bool) \
                or not math.isfinite(t):
            raise DrumlmpError(f"window {rundir.one_line(repr(window))[:80]}: "
                               f"{rundir.one_line(repr(t))[:40]} is not a finite time in tau")
    t0, t1 = float(t0), float(t1)
    if not t0 < t1:
        raise DrumlmpError(f"window {t0:g}..{t1:g} tau: its start must come before its end")
    dt, first, last = info.dt, info.production_start_step, info.production_end_step
    lo, hi = t0 / dt, t1 / dt  # in steps
    if lo < first - WINDOW_TOLERANCE or hi > last + WINDOW_TOLERANCE:
        raise DrumlmpError(f"window {t0:g}..{t1:g} tau: not within the production stage "
                           f"{first * dt:g}..{last * dt:g} tau of {info.run_dir}")
    steps = (max(first, math.ceil(lo - WINDOW_TOLERANCE)),
             min(last, math.floor(hi + WINDOW_TOLERANCE)))
    if steps[0] > steps[1]:
        raise DrumlmpError(f"window {t0:g}..{t1:g} tau: holds no whole step (dt = {dt:g} tau)")
    return steps


def _mass_rate(ds: DataSet, line_angle: float) -> float:
    """d/dt of the solid volume counter-clockwise of the line [d sqrt(gd)] (see flow)."""
    if not np.isfinite(line_angle):
        return float("nan")
    width = ds.fields.grid.depth
    if ds.angle_first is not None and ds.angle_last is not None:
        t0, t1 = ds.t_span
        if t1 <= t0:
            return float("nan")
        m0 = flow.ccw_side_volume(ds.angle_first, line_angle, width)
        m1 = flow.ccw_side_volume(ds.angle_last, line_angle, width)
        return (m1 - m0) / (t1 - t0)
    used = ds.fields.used_blocks()
    if len(used) < 2:
        return float("nan")
    t0, t1 = ds.t_span
    times = t0 + (np.arange(len(used)) + 0.5) * (t1 - t0) / len(used)
    masses = [flow.ccw_side_volume_field(ds.fields.mean(only=int(b)), line_angle)
              for b in used]
    return float(np.polyfit(times, masses, 1)[0])


def _flow_speed(m) -> float:
    """The fastest speed relative to the drum along the line through the core [sqrt(gd)]."""
    dv = np.abs(np.asarray(m.radial.dv, float))
    return float(np.nanmax(dv)) if np.isfinite(dv).any() else float("nan")


def _counting_error(ds: DataSet, v: dict) -> float:
    """Rough error of the continuity residual from grain counting: 2/sqrt(N), N the number
    of grains carried across the line (down plus up) during the time span."""
    span = ds.t_span[1] - ds.t_span[0]
    grain = math.pi / 6.0 * ds.info.d3_mean
    n = (v["mass_flux_down"] - v["mass_flux_up"]) * ds.info.width * span / grain
    return 2.0 / math.sqrt(n) if np.isfinite(n) and n > 0 else float("nan")


def analyze_dataset(ds: DataSet, shape_threshold: float = SHAPE_THRESHOLD_DEG) -> RunAnalysis:
    """Measure every observable of a data set with jackknife errors; build the tables."""
    info = ds.info
    bm = measure_blocks(ds.fields, info.radius, info.omega, info.cohesion_A,
                        info.cohesion_sigma, ds.profile, ds.profile_window, shape_threshold)
    m = bm.full
    v, e = m.values, bm.errors
    line_angle = math.atan2(m.core.y, m.core.x) if m.core.found else float("nan")
    rate = _mass_rate(ds, line_angle)
    summary: dict = {}
    for key in SCALARS:
        summary[key] = v[key]
        summary[key + "_err"] = e[key]
    summary.update({
        "shape": m.angles.shape,
        "shape_paper": m.regions.shape,
        "frame_forces": neglected_forces(info.frame, info.radius, info.omega,
                                         _flow_speed(m)),
        "shape_threshold": shape_threshold,
        "mass_flux_net": v["mass_flux_down"] + v["mass_flux_up"],
        "mass_rate_ccw": rate,
        "mass_continuity_residual": flow.continuity(v["mass_flux_down"], v["mass_flux_up"],
                                                    rate),
        "mass_continuity_residual_err": _counting_error(ds, v),
        "frames_used": ds.frames_used,
        "blocks_used": ds.blocks_used,
        "time_span": [ds.t_span[0], ds.t_span[1]],
        "source": ds.source,
        "radius": info.radius, "width": info.width, "omega": info.omega,
        "frame": info.frame, "cohesion_A": info.cohesion_A,
        "cohesion_sigma": info.cohesion_sigma, "n_grains": info.n_grains,
        "froude": info.radius * info.omega**2,
        "grid": ds.fields.grid.as_dict(),
        "run_status": info.run_status(),
        "definitions": DEFINITIONS,
        "units": {"length": "d", "time": "tau = sqrt(d/g)", "velocity": "sqrt(gd)",
                  "angle": "deg", "mass_flux": "d sqrt(gd) (solid volume / time / axial "
                  "length)", "shear_rate": "1/tau"},
    })
    summary.update(_regime_and_errors(ds, summary))
    stop = info.raw.get("equilibrate", {})
    if "stopped_at_step" in stop:  # stages.stop_when_steady: where and why equilibration ended
        summary.update(equilibration_time=stop["stopped_at_step"] * info.dt,
                       equilibration_max_time=stop["max_steps"] * info.dt,
                       equilibration_stopped_by=_stop_reason(info.run_dir))
        eq_regime = _stop_record(info.run_dir).get("regime")
        if eq_regime:
            summary["equilibration_regime"] = eq_regime.get("regime")
    tables = _tables(m, bm, info)
    if ds.series is not None:
        tables["frame_series.csv"] = pd.DataFrame(ds.series)
    snapshot = ds.last_frame if ds.last_frame is not None else snapshot_from_dump(info)
    return RunAnalysis(info, ds, bm, summary, tables, snapshot)


def _regime_and_errors(ds: DataSet, summary: dict) -> dict:
    """The production window's flow regime (from the per-frame kinetic energy) and the
    jackknife errors scaled for correlations between blocks (see
    :mod:`drumlmp.analysis.uncertainty`); ``summary`` gets the scaled ``*_err``."""
    info = ds.info
    out: dict = {}
    series = ds.series
    if series is None or len(series["time"]) == 0:
        out.update(regime="unknown", avalanching=None, error_method="block jackknife "
                   "(no per-frame series: in-situ averages)")
        return out
    reg = classify(series["time"], series["kinetic_energy"], n_grains=info.n_grains,
                   omega=info.omega, radius=info.radius)
    out.update(reg.as_dict())
    out["avalanching"] = reg.avalanching  # None when unknown or uncertain
    if reg.regime == "uncertain":
        out.setdefault("warnings", []).append(
            f"flow regime uncertain ({reg.describe()}): the bed lies near a regime threshold "
            "or surges; the averages may describe a bed that is not in the paper's steady "
            "continuous regime (a longer window or another packing decides)")
    elif reg.regime not in ("continuous", "unknown"):
        out.setdefault("warnings", []).append(
            f"not continuous flow ({reg.describe()}): the averages describe a bed that "
            "avalanches, not the paper's steady continuous regime")
    trends = production_trends(series)
    out.update(production_trend_z=trends["trend_z"],
               production_trend_change=trends["trend_change"])
    if trends["drifting"]:
        what = ", ".join(f"{k} by {trends['trend_change'][k]:+.3g} (z = "
                         f"{trends['trend_z'][k]:.1f})" for k in trends["drifting"])
        out.setdefault("warnings", []).append(
            f"the production window trends: {what} over {series['time'][0]:g}-"
            f"{series['time'][-1]:g} tau; the bed may still be relaxing or swing as slowly as "
            "the window, and the averages depend on where the window starts (a longer "
            "equilibration or production decides)")
    factors, plateaus = {}, {}
    for key in FRAME_KEYS:
        factor, rb = inflation(series[key], max(ds.blocks_used, 2))
        factors[key], plateaus[key] = factor, rb.plateau
    f_max = max(factors.values())
    # The quoted *_err stay the block jackknife's: against the scatter of independent
    # packings (paper-R24, docs/paper.md) its reduced chi^2 is 0.3-1.4 +- 0.5 for the angles
    # and delta/R, while the correlation-scaled errors below come out 2-3x too large.
    scaled = {key: summary[key + "_err"] * factors.get(key, f_max) for key in SCALARS}
    out.update(errors_correlation_scaled=scaled, error_inflation=factors,
               error_plateau=plateaus,
               error_method="block jackknife over consecutive frames (errors_correlation_"
                            "scaled: x max(1, correlated SE / block SE) of the per-frame "
                            "series, a diagnostic)")
    return out


def _stop_record(run_dir: Path) -> dict:
    """equilibrate.steady.json (stages.stop_when_steady) through its typed record, {} when
    absent (a damaged one is refused, naming it)."""
    stop = rundir.SteadyStop.load_if_exists(run_dir)
    return stop.to_dict() if stop is not None else {}


def check_not_running(run_dir: Path, what: str = "analyse") -> None:
    """Refuse a run directory whose run is in progress (its lock held): its dump and
    averages are still being written."""
    holder = rundir.in_progress(run_dir)
    if holder is not None:
        raise DrumlmpError(f"run directory {run_dir}: its run is in progress ({holder}); "
                           f"{what} it when it has finished")


def _stop_reason(run_dir: Path) -> str | None:
    return _stop_record(run_dir).get("stopped_by")


def _tables(m, bm: BlockMeasurement, info: RunInfo) -> dict[str, pd.DataFrame]:
    parts = bm.parts
    h_err = jackknife_field_error([p.h for p in parts]) if parts else np.full_like(m.h, np.nan)
    surface = pd.DataFrame({"x": m.x, "h": m.h, "h_err": h_err})
    surface = surface[np.isfinite(surface["h"])].reset_index(drop=True)
    f = m.field
    X, Y = f.grid.centers()

    def err(attr: str) -> np.ndarray:
        if not parts:
            return np.full(f.grid.shape, np.nan)
        return jackknife_field_error([getattr(p.field, attr) for p in parts])

    field = pd.DataFrame({
        "x": X.ravel(), "y": Y.ravel(), "phi": f.phi.ravel(), "phi_err": err("phi").ravel(),
        "vx": f.vx.ravel(), "vx_err": err("vx").ravel(), "vy": f.vy.ravel(),
        "vy_err": err("vy").ravel(), "speed": f.speed.ravel(),
        "occupancy": f.occupancy.ravel(), "in_bed": m.mask.ravel(),
    })
    field = field[field["occupancy"] > 0].reset_index(drop=True)
    cols = m.radial.as_columns()
    if parts and m.core.found:
        vt = [flow.radial_profile(p.field, m.core, info.radius, info.omega, p.x, p.h).v_theta
              for p in parts]
        cols["v_theta_err"] = jackknife_field_error(vt)
    else:
        cols["v_theta_err"] = np.full_like(cols["r"], np.nan)
    order = ["r", "depth", "x", "y", "phi", "v_theta", "v_theta_err", "v_solid", "dv",
             "j_theta", "shear_rate"]
    vtheta = pd.DataFrame({k: cols[k] for k in order})
    return {"surface_profile.csv": surface, "velocity_field.csv": field,
            "vtheta_profile.csv": vtheta}


PSEUDO_FILE_SYSTEMS = ("/proc", "/sys", "/dev")


def save_figure(fig, path: Path) -> None:
    """Write a figure of drumlmp.analysis.figures as PNG (the only place figures are saved)."""
    from drumlmp.analysis.figures import DPI

    fig.savefig(path, dpi=DPI, format="png")  # also to a temporary name (.NAME.tmp)


def check_writable_place(out_dir: Path, *, inside: bool = False) -> None:
    """Refuse, before any work, an output directory that cannot be written: under /proc, /sys
    or /dev, below a file, or where this process cannot write (permissions, a read-only file
    system). Checked is the nearest existing folder holding ``out_dir`` (``inside``: holding
    or being it, for outputs written into an existing ``out_dir``)."""
    out_dir = Path(out_dir)
    rundir.check_text(out_dir, "output directory")
    try:
        resolved = Path(os.path.abspath(out_dir)).resolve()
    except (OSError, RuntimeError):
        raise DrumlmpError(f"output directory {out_dir}: cannot resolve it (a loop of "
                           "symbolic links?)") from None
    for top in map(Path, PSEUDO_FILE_SYSTEMS):
        if resolved == top or top in resolved.parents:
            raise DrumlmpError(f"output directory {out_dir}: is under {top}, a kernel file "
                               "system, not a place for results; choose another -o")
    place = resolved if inside else resolved.parent
    while not place.exists() and place != place.parent:
        place = place.parent
    if not place.is_dir():
        raise DrumlmpError(f"output directory {out_dir}: " + (
            "exists and is not a directory" if place == resolved else
            f"{place} is not a directory"))
    try:
        read_only = bool(os.statvfs(place).f_flag & os.ST_RDONLY)
    except OSError:
        read_only = False
    if read_only or not os.access(place, os.W_OK | os.X_OK):
        why = "a read-only file system" if read_only else "permission denied"
        raise DrumlmpError(f"output directory {out_dir}: cannot write in {place} ({why})")


def check_output_dir(out_dir: Path) -> None:
    """An existing output directory is replaced only if it is empty or an earlier analysis
    holding only what drumlmp wrote (by its ownership record), never an unrelated directory;
    the place must be writable."""
    check_writable_place(out_dir)
    if out_dir.exists() and not out_dir.is_dir() and not out_dir.is_symlink():
        raise DrumlmpError(f"{out_dir}: exists and is not a directory")
    rundir.check_replaceable(out_dir, "output directory", "analysis",
                             not_ours="exists and is not an analysis directory")


def write_outputs(result: RunAnalysis, out_dir: Path, figures: bool = True,
                  started: float | None = None, movie: bool = False) -> None:
    """Write tables, summary.json and figures into ``out_dir`` (atomically replaced, through
    :func:`drumlmp.rundir.write_owned`). ``started`` (a time.perf_counter() value) sets
    summary["analysis_seconds"]; ``movie`` adds fig1_movie.gif
    (:mod:`drumlmp.analysis.movie`, one more pass over the dump)."""
    out_dir = Path(out_dir)
    check_output_dir(out_dir)

    def fill(tmp: Path) -> None:
        for name, table in result.tables.items():
            table.to_csv(tmp / name, index=False, float_format="%.6g")
        if figures:
            from drumlmp.analysis import figures as figs

            for name, fig in figs.run_figures(result).items():
                save_figure(fig, tmp / name)
        if movie:
            _write_movie(result, tmp)
        if started is not None:
            result.summary["analysis_seconds"] = time.perf_counter() - started
        (tmp / rundir.SUMMARY_FILE).write_text(json.dumps(json_safe(result.summary), indent=2)
                                          + "\n", encoding="utf-8")

    rundir.write_owned(out_dir, "analysis", fill, what="output directory")


def _write_movie(result: RunAnalysis, tmp: Path) -> None:
    """Fig. 1 over the production stage, its grains coloured by this analysis's surface."""
    from drumlmp.analysis.frames import FreeSurface
    from drumlmp.analysis.movie import MOVIE_NAME, write_movie

    m = result.blocks.full
    t0 = time.perf_counter()
    frames = write_movie(result.info, FreeSurface(m.x, m.h, m.angles, "analysis"),
                         tmp / MOVIE_NAME)
    result.summary.update(movie=MOVIE_NAME, movie_frames=frames,
                          movie_seconds=time.perf_counter() - t0)


def analyze_run(run_dir: Path, *, source: str = "auto", out_dir: Path | None = None,
                figures: bool = True, movie: bool = False) -> dict:
    """Analyse one run directory and write ``out_dir`` (default ``RUNDIR/analysis/``).

    Writes surface_profile.csv (x, h [d]), velocity_field.csv (lab-frame grid: x, y [d],
    phi, vx, vy [sqrt(gd)] with errors), vtheta_profile.csv (along the line from the axis
    through the vortex core), summary.json (scalars with ``_err`` jackknife errors; see
    :mod:`drumlmp.analysis.flow` and :mod:`drumlmp.analysis.surface` for the definitions)
    and the figures fig1_snapshot.png ... fig6_vtheta.png. ``source``: "dumps", "averages"
    or "auto" (dumps if present). ``movie``: also fig1_movie.gif, Fig. 1 over the
    production stage (needs the dumps). Everything is written to a temporary directory
    first, so a failure leaves ``out_dir`` as it was. Returns the summary dict.
    """
    started = time.perf_counter()
    run_dir = Path(run_dir)
    info = load_run_info(run_dir)
    check_not_running(run_dir)
    target = Path(out_dir) if out_dir is not None else run_dir / rundir.ANALYSIS
    check_output_dir(target)
    if movie:
        from drumlmp.analysis.frames import check_frames

        check_frames(info)  # a run without (good) dumps has no movie: refused before work
    ds = load_dataset(info, source)
    result = analyze_dataset(ds)
    result.summary["run_dir"] = str(run_dir)
    write_outputs(result, target, figures, started, movie=movie)
    return json_safe(result.summary)


# --------------------------------------------------------------------------- compare

COMPARE_TABLE = "compare_summary.csv"
COMPARE_KEYS = ("omega", "cohesion_A", "radius", "theta_top", "delta_theta", "delta_over_R")


COMPARE_NUMBERS = (*COMPARE_KEYS, *SCALARS, *(f"{k}_err" for k in SCALARS))


def _read_previous(ana: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame] | None:
    """Summary and profiles of an earlier analysis in ``ana``, None when it is incomplete,
    damaged or from a drumlmp that wrote other keys (then the run is analysed again). An
    observable that is not a number (or null) is refused, naming the file and the key."""
    path = ana / rundir.SUMMARY_FILE
    try:
        summary = rundir.read_json(path)
        if not isinstance(summary, dict) or any(k not in summary for k in COMPARE_KEYS):
            return None
        tables = (pd.read_csv(ana / "surface_profile.csv"),
                  pd.read_csv(ana / "vtheta_profile.csv"))
    except (DrumlmpError, OSError, ValueError):  # pandas' parser errors are ValueErrors
        return None
    rundir.check_numbers(summary, path, COMPARE_NUMBERS)  # never drawn or tabled as a word
    return (summary, *tables)


def _load_or_analyze(run_dir: Path, out_dir: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame]:
    """Summary and profiles of a run: from RUNDIR/analysis when it is newer than the run's
    data files, else analysed afresh (into RUNDIR/analysis, or into OUT/<run name>/ when the
    run directory is not writable)."""
    run_dir = Path(run_dir)
    ana = run_dir / rundir.ANALYSIS
    data_files = [run_dir / n for n in (rundir.INFO, rundir.DUMP, rundir.AVERAGES)
                  if (run_dir / n).exists()]
    newest = max((p.stat().st_mtime for p in data_files), default=0.0)
    summary = ana / rundir.SUMMARY_FILE
    fresh = summary.exists() and all((ana / t).exists() for t in TABLES) and \
        summary.stat().st_mtime >= newest
    previous = _read_previous(ana) if fresh else None
    if previous is not None:
        return previous
    if os.access(run_dir, os.W_OK | os.X_OK):
        try:
            analyze_run(run_dir)
        except PermissionError:
            ana = None
    else:
        ana = None
    if ana is None:
        ana = out_dir / run_dir.name
        out_dir.mkdir(parents=True, exist_ok=True)
        rundir.own(out_dir, [run_dir.name], kind="compare")  # before writing into it
        analyze_run(run_dir, out_dir=ana)
    result = _read_previous(ana)
    if result is None:
        raise DrumlmpError(f"{ana}: the analysis just written cannot be read back")
    return result


def check_compare_output(out_dir: Path) -> None:
    """``compare -o``: missing, an empty directory or an earlier compare output drumlmp
    wrote (its ownership record, kind "compare", lists every file in it), in a writable
    place; never a file, a link or a folder holding anything drumlmp did not write."""
    check_writable_place(out_dir, inside=True)
    rundir.check_replaceable(out_dir, "-o", kind="compare",
                             not_ours="exists and is not a compare output drumlmp wrote")


def compare_runs(run_dirs: list[Path], out_dir: Path) -> pd.DataFrame:
    """Overlay several runs (an Omega or A series) as in the paper's Figs. 2, 3, 5 and 6.

    Each run is analysed (or its up-to-date RUNDIR/analysis is reused). Writes into
    ``out_dir``: compare_summary.csv (one row per run, the summary scalars), and
    fig2_compare_surface.png, fig3_compare_angles.png, fig5_compare_vortex_plug.png,
    fig6_compare_vtheta.png. Returns the summary table. Every run directory (its drum.json)
    and ``out_dir`` are checked before anything is analysed or written.
    """
    if not run_dirs:
        raise DrumlmpError("compare: give at least one run directory")
    out_dir = Path(out_dir)
    check_compare_output(out_dir)
    for rd in run_dirs:
        rundir.check_text(rd, "run directory")
        load_run_info(Path(rd))  # missing or damaged: refused before any write
        check_not_running(Path(rd), "compare")
    rows, surfaces, profiles = [], [], []
    for rd in run_dirs:
        summary, surf, prof = _load_or_analyze(Path(rd), out_dir)
        row = {"run": Path(rd).name, "run_dir": str(rd)}
        row.update({k: v for k, v in summary.items()
                    if not isinstance(v, (dict, list))})
        span = summary.get("time_span")
        row["t0"], row["t1"] = span if isinstance(span, list) and len(span) == 2 else (None,
                                                                                       None)
        rows.append(row)
        surfaces.append(surf)
        profiles.append(prof)
    table = pd.DataFrame(rows)
    from drumlmp.analysis import figures as figs

    figures = figs.compare_figures(table, surfaces, profiles)
    check_compare_output(out_dir)  # again: nothing foreign appeared while analysing
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        # the record first, so that every file (and its temporary .NAME.*.tmp) is drumlmp's
        rundir.own(out_dir, [COMPARE_TABLE, *figures], kind="compare")
        tmp = out_dir / f".{COMPARE_TABLE}.{os.getpid()}.tmp"
        table.to_csv(tmp, index=False, float_format="%.6g")
        os.replace(tmp, out_dir / COMPARE_TABLE)
        for name, fig in figures.items():
            tmp = out_dir / f".{name}.{os.getpid()}.tmp"
            save_figure(fig, tmp)
            os.replace(tmp, out_dir / name)
    except OSError as exc:
        raise DrumlmpError(f"-o {out_dir}: cannot write the comparison ({exc.strerror})"
                           ) from None
    return table
