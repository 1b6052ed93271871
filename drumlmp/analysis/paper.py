"""Brewster, Grest & Levine (2009) from our own runs: the run table, the state points, the
error check, the two frames side by side, the softening comparison, warm-start pairs and the
paper's statements, each a pure pandas/numpy function of the committed run folders.

The commands that drive it (``harvest``, ``report``, ``docs``) are
:mod:`drumlmp.analysis.paper_report`; the figures :mod:`drumlmp.analysis.paper_figures`.

``harvest`` copies an analysed run directory's small tables (summary.json, the profiles, the
per-frame series, the steady-state record, scene.toml, run.json) into a committed folder
(``runs/results/campaign_runs/<campaign>/<run>/``; the first campaign's runs sit in
``runs/results/paper_runs/<run>/``). ``report`` needs nothing but those folders and writes,
into ``runs/results/``:

- ``paper_trends.csv``: one row per run (scene values, frame, every observable and its error,
  the regime, where equilibration stopped, CPU time);
- ``paper_points.csv``: one row per state point (R, W, k_n, dt, A, Omega, frame): the seed
  mean of every observable and its error (the larger of the seeds' scatter and the quoted
  errors combined with the packing scatter), the regimes of its runs;
- ``paper_errors.json``: are the quoted errors right? per frame, the pooled reduced chi^2 of
  the seeds about their state point's mean and the packing scatter sigma_p that the run's own
  errors do not hold;
- ``frame_study.csv``: every state point run in both frames, each observable in both, their
  difference and that difference in combined standard errors;
- figures: ``frame_study_observables.png`` (observables against Fr in both frames),
  ``frame_study_z.png`` (the frames' difference in sigma against Fr), the paper's Figs. 2-6
  from the frame that is right at the measured Fr, and the regime map of every run.

Runs analysed before the paper's angle measure existed (their summary.json has no
``theta_top_paper``) are re-measured from their ``surface_profile.csv`` by the same rule; the
error of such a re-measured angle is propagated from the profile's per-column errors h_err
by resampling (columns independent, ``PROFILE_DRAWS`` draws), marked ``angles_paper_from``.

Scaling: a drum of radius R keeps the paper's R/l_c (l_c = 2A/(e sigma), the cohesive length)
and Fr = R Omega^2/g with A' = A R/142 and Omega' = Omega sqrt(142/R); the tables give both the
simulated and the paper-equivalent values. Pure pandas/numpy on the committed files.
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import tomllib
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pandas as pd

from drumlmp import rundir
from drumlmp.analysis import surface
from drumlmp.analysis import uncertainty as unc
from drumlmp.errors import DrumlmpError

PAPER_R = 142.0
PAPER_FR_MAX = 3.6e-3  # the paper's fastest rate, Omega = 5e-3 at R = 142 d
PROFILE_DRAWS = 400
FIRST_CAMPAIGN = "paper-R24"  # its runs are the folders directly in paper_runs/
COPY = ("summary.json", "surface_profile.csv", "vtheta_profile.csv", "frame_series.csv",
        "velocity_field.csv")
RUN_FILES = (rundir.SCENE, rundir.STEADY_STOP, rundir.STEADY_SERIES, rundir.META,
             rundir.WARM_START)
ANGLES_PAPER = ("theta_top_paper", "theta_bottom_paper", "delta_theta_paper")
OBSERVABLES = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", *ANGLES_PAPER,
               "theta_local", "delta_over_R", "plug_w", "plug_w_shear", "plug_w_eq8",
               "flowing_layer_thickness", "mass_flux_imbalance")
CHECKED = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", *ANGLES_PAPER,
           "delta_over_R", "flowing_layer_thickness")
SCENE_FIELDS = (("cohesion", "A"), ("drum", "omega"), ("drum", "radius"), ("drum", "width"),
                ("drum", "rotation"), ("fill", "seed"), ("contact", "kn"),
                ("contact", "gamma_n"), ("numerics", "dt"))
SCENE_DEFAULTS = {"drum.rotation": "gravity", "contact.gamma_n": 50.0}
POINT_KEYS = ["drum.radius", "drum.width", "contact.kn", "numerics.dt", "cohesion.A",
              "drum.omega", "drum.rotation"]
GRID = {"drum.radius": 24.0, "drum.width": 5.0, "numerics.dt": 2.5e-4, "contact.kn": 2e5}


def default_results() -> Path:
    """runs/results/ of the source tree this module sits in."""
    return Path(__file__).resolve().parents[2] / "runs" / "results"


def cohesive_length(A: float, sigma: float) -> float:
    """l_c [d] = pull-off force at contact / mg = 2A / (e sigma) (A in mgd)."""
    return 2.0 * A / (math.e * sigma)


# --------------------------------------------------------------------------- harvest

def copy_tables(run_dir: Path, dest: Path) -> None:
    """Copy an analysed run directory's small tables (COPY from its analysis, RUN_FILES from
    the run) that exist into ``dest`` (made if missing); the committed form of a run."""
    run_dir, dest = Path(run_dir), Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    for folder, names in ((run_dir / rundir.ANALYSIS, COPY), (run_dir, RUN_FILES)):
        for name in names:
            if (folder / name).exists():
                shutil.copy2(folder / name, dest / name)


def harvest(run_dirs: list[Path], into: Path) -> list[Path]:
    """Copy each analysed run directory's small tables into ``into/<run name>/``."""
    kept = []
    for run_dir in run_dirs:
        run_dir = Path(run_dir)
        if not (run_dir / rundir.ANALYSIS / "summary.json").exists():
            print(f"{run_dir}: not analysed, skipped", file=sys.stderr)
            continue
        dest = Path(into) / run_dir.name
        copy_tables(run_dir, dest)
        kept.append(dest)
    return kept


# --------------------------------------------------------------------------- the run table

def kept_runs(results: Path) -> list[tuple[str, Path]]:
    """(campaign, folder) of every committed run: paper_runs/<run> and
    campaign_runs/<campaign>/<run>."""
    out = []
    first = results / "paper_runs"
    if first.is_dir():
        out += [(FIRST_CAMPAIGN, d) for d in sorted(first.iterdir())
                if (d / "summary.json").exists()]
    later = results / "campaign_runs"
    if later.is_dir():
        for camp in sorted(p for p in later.iterdir() if p.is_dir()):
            out += [(camp.name, d) for d in sorted(camp.iterdir())
                    if (d / "summary.json").exists()]
    return out


def remeasure_paper_angles(profile: pd.DataFrame, radius: float, draws: int = PROFILE_DRAWS,
                           seed: int = 0) -> dict[str, float]:
    """The paper's angles of a committed surface profile (x, h, h_err) and their errors by
    resampling h within h_err (columns independent)."""
    x, h = profile["x"].to_numpy(float), profile["h"].to_numpy(float)
    err = profile["h_err"].to_numpy(float) if "h_err" in profile else np.zeros_like(h)
    err = np.where(np.isfinite(err), err, 0.0)
    rng = np.random.default_rng(seed)
    draws = h[None, :] + rng.normal(0.0, 1.0, (draws, h.size)) * err[None, :]
    r, *resampled = surface.slope_regions_many(x, h, radius, draws)
    out = {"theta_top_paper": r.theta_top, "theta_bottom_paper": r.theta_bottom,
           "delta_theta_paper": r.delta_theta, "slope_break_x": r.x_break}
    for k, attr in zip(ANGLES_PAPER, ("theta_top", "theta_bottom", "delta_theta")):
        out[k + "_err"] = float(np.nanstd([getattr(d, attr) for d in resampled], ddof=1))
    return out


def coriolis_from_profile(path: Path, omega: float) -> float:
    """2 Omega u / g with u the fastest speed relative to the drum along the line through
    the core (the profile's dv), as the analysis records it in frame_forces; for runs
    analysed before it did."""
    if not path.exists():
        return math.nan
    dv = pd.read_csv(path)["dv"].abs()
    return 2.0 * omega * float(dv.max()) if dv.notna().any() else math.nan


def plug_shear_from_profile(path: Path, summary: dict) -> float:
    """w_shear of a committed v_theta profile (no error: the profile holds no leave-one-out
    parts), as the analysis measures it on the mean field; for runs analysed before it did."""
    from drumlmp.analysis import flow

    prof = pd.read_csv(path)
    try:
        r_s, r_core = float(summary["surface_r_s"]), float(summary["vortex_r"])
        r_f = r_s + float(summary["flowing_layer_thickness"])
    except (KeyError, TypeError, ValueError):
        return math.nan
    r = prof["r"].to_numpy(float)
    nan = np.full_like(r, np.nan)
    radial = flow.RadialProfile(r, nan, nan, nan, nan, nan,
                                prof["shear_rate"].to_numpy(float), 0.0, -1.0, r_s, r_core)
    return float(flow.plug_thickness_shear(radial, r_f))


def regime_now(folder: Path, summary: dict, radius: float, omega: float
               ) -> tuple[str, float, float] | None:
    """(verdict, swing, rest fraction) of today's regime rule on the run's committed
    production series (frame_series.csv), so that runs analysed by an older rule are judged
    as new ones are; None without the series or the grain count."""
    from drumlmp.analysis.regime import classify

    path = folder / "frame_series.csv"
    if not path.exists() or "n_grains" not in summary:
        return None
    series = pd.read_csv(path)
    if not {"time", "kinetic_energy"} <= set(series.columns):
        return None
    reg = classify(series["time"].to_numpy(float), series["kinetic_energy"].to_numpy(float),
                   n_grains=int(summary["n_grains"]), omega=omega, radius=radius)
    return reg.regime, float(reg.swing), float(reg.rest_fraction)


def read_json_dict(path: Path) -> dict:
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    return data if isinstance(data, dict) else {}


def _number(value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v


def row_of(campaign: str, folder: Path) -> dict | None:
    """The table row of one committed run folder (None without a regime: too old)."""
    s = read_json_dict(folder / "summary.json")
    if "regime" not in s:
        return None
    try:
        scene = tomllib.loads((folder / rundir.SCENE).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise DrumlmpError(f"{folder / rundir.SCENE}: not a scene drumlmp wrote "
                           f"({type(exc).__name__})") from None
    row: dict = {"run": folder.name, "campaign": campaign, "folder": str(folder)}
    for section, key in SCENE_FIELDS:
        name = f"{section}.{key}"
        row[name] = scene.get(section, {}).get(key, SCENE_DEFAULTS.get(name))
    sigma = scene.get("cohesion", {}).get("sigma", 0.01)
    R, A, omega = row["drum.radius"], row["cohesion.A"], row["drum.omega"]
    row["froude"] = R * omega**2
    lc = cohesive_length(A, sigma)
    row["R_over_lc"] = R / lc if lc > 0 else math.inf
    row["paper_A"] = A * PAPER_R / R
    row["paper_omega"] = omega * math.sqrt(R / PAPER_R)
    if "theta_top_paper" not in s and (folder / "surface_profile.csv").exists():
        s = {**s, **remeasure_paper_angles(pd.read_csv(folder / "surface_profile.csv"), R)}
        row["angles_paper_from"] = "surface_profile.csv (h_err resampled)"
    else:
        row["angles_paper_from"] = "analysis (block jackknife)"
    if "plug_w_shear" not in s and (folder / "vtheta_profile.csv").exists():
        s = {**s, "plug_w_shear": plug_shear_from_profile(folder / "vtheta_profile.csv", s)}
    scaled = s.get("errors_correlation_scaled", {}) or {}
    for key in OBSERVABLES:
        row[key] = _number(s.get(key))
        row[key + "_err"] = _number(s.get(key + "_err"))
        row[key + "_err_scaled"] = _number(scaled.get(key, row[key + "_err"]))
    row["slope_break_x"] = _number(s.get("slope_break_x"))
    row["shape"] = s.get("shape")
    row["shape_paper"] = (s.get("shape_paper")
                          or surface.classify_shape(row["delta_theta_paper"]))
    stop = read_json_dict(folder / rundir.STEADY_STOP)
    row["steady_time"] = stop.get("t_steady")
    row["equilibration_time"] = s.get("equilibration_time")
    row["equilibration_stopped_by"] = s.get("equilibration_stopped_by")
    row["equilibration_regime"] = (stop.get("regime") or {}).get("regime")
    for key in ("regime", "avalanching", "regime_swing", "regime_rest_fraction",
                "regime_ke_mean"):
        row[key] = s.get(key)
    row["regime_recorded"] = row["regime"]
    current = regime_now(folder, s, R, omega)
    if current is not None:  # the rule of today's drumlmp, on the committed K(t) series
        row["regime"], row["regime_swing"], row["regime_rest_fraction"] = current
        row["avalanching"] = None if row["regime"] == "uncertain" else \
            row["regime"] != "continuous"
    row["continuous_throughout"] = row["regime"] == "continuous" and \
        row["equilibration_regime"] in (None, "continuous")
    forces = s.get("frame_forces") or {}
    row["coriolis_flow_over_g"] = _number(forces.get("coriolis_flow_over_g"))
    if not math.isfinite(row["coriolis_flow_over_g"]):
        row["coriolis_flow_over_g"] = coriolis_from_profile(folder / "vtheta_profile.csv",
                                                            omega)
    row["t0"], row["t1"] = (s.get("time_span") or [None, None])[:2]
    meta = read_json_dict(folder / rundir.META)
    row["wall_time_s"] = meta.get("wall_time")
    row["plugin_version"] = meta.get("plugin_version")
    row["cpu_s"] = read_json_dict(folder / "cpu_time.json").get("cpu_s")
    warm = read_json_dict(folder / rundir.WARM_START)
    row["warm_start_from"] = Path(warm["source"]).name if warm.get("source") else None
    row["equilibration_stop_time"] = stop.get("time")
    row["equilibration_stopped_by_detector"] = str(stop.get("stopped_by", "")).startswith(
        "steady")
    return row


def build_table(results: Path) -> pd.DataFrame:
    rows = [r for camp, d in kept_runs(results) if (r := row_of(camp, d)) is not None]
    table = pd.DataFrame(rows)
    table = table.sort_values(["drum.rotation", "drum.radius", "drum.width", "contact.kn",
                               "cohesion.A", "drum.omega", "fill.seed", "campaign"])
    return table.reset_index(drop=True)


# --------------------------------------------------------------------------- state points

def continuous_runs(table: pd.DataFrame) -> pd.Series:
    return table["continuous_throughout"].astype(bool)


def state_points(table: pd.DataFrame, packing: dict[str, float] | None = None
                 ) -> pd.DataFrame:
    """Seed means per state point, with the error from the seeds and the quoted error.

    ``packing``: per observable, the scatter between packings that a run's own error does
    not hold (:func:`error_check`, pooled over both frames); each run's error as an estimate
    of its state point is then sqrt(sigma_run^2 + sigma_p^2)."""
    packing = packing or {}
    out = []
    for key, g in table.groupby(POINT_KEYS, sort=True):
        row = dict(zip(POINT_KEYS, key))
        row.update(froude=g["froude"].iloc[0], R_over_lc=g["R_over_lc"].iloc[0],
                   paper_A=g["paper_A"].iloc[0], paper_omega=g["paper_omega"].iloc[0],
                   seeds=len(g), regimes="/".join(sorted(set(g["regime"].astype(str)) | {
                       f"{e} (equilibration)" for e in g["equilibration_regime"].dropna()
                       if e != "continuous"})),
                   regimes_window="/".join(sorted(set(g["regime"].astype(str)))),
                   all_continuous=bool(continuous_runs(g).all()),
                   steady_time_mean=pd.to_numeric(g["steady_time"], errors="coerce").mean(),
                   cpu_s_mean=pd.to_numeric(g["cpu_s"], errors="coerce").mean(),
                   coriolis_flow_over_g=g["coriolis_flow_over_g"].mean())
        log_swing = np.log(pd.to_numeric(g.get("regime_swing", pd.Series(dtype=float)),
                                         errors="coerce").dropna().to_numpy(float))
        row.update(log_swing_mean=float(log_swing.mean()) if log_swing.size else math.nan,
                   log_swing_sd=float(log_swing.std(ddof=1)) if log_swing.size > 1
                   else math.nan, log_swing_n=int(log_swing.size))
        for k in OBSERVABLES:
            v, e = g[k].astype(float), g[k + "_err"].astype(float)
            n = int(v.notna().sum())
            row[k] = v.mean()
            row[k + "_err_seeds"] = v.std(ddof=1) / math.sqrt(n) if n > 1 else math.nan
            sp = packing.get(k, 0.0)
            sp = 0.0 if not math.isfinite(sp) else sp
            row[k + "_err_quoted"] = math.sqrt((e**2 + sp**2).sum()) / n if n else math.nan
            row[k + "_err_quoted_plain"] = math.sqrt((e**2).sum()) / n if n else math.nan
            row[k + "_err"] = np.nanmax([row[k + "_err_seeds"], row[k + "_err_quoted"]])
        for col in ("shape", "shape_paper"):
            shapes = g[col].astype(str)
            row[col] = shapes.iloc[0] if shapes.nunique() == 1 else "/".join(sorted(set(shapes)))
        row["shape_paper_of_mean"] = surface.classify_shape(row["delta_theta_paper"])
        out.append(row)
    return pd.DataFrame(out)


def error_check(table: pd.DataFrame) -> dict:
    """Per frame: the pooled reduced chi^2 of the seeds about their state point's weighted
    mean, and the packing scatter sigma_p (Paule-Mandel) that the quoted errors do not hold."""
    result: dict = {"definition": "per frame (and both frames pooled) and observable: sum "
                    "over continuous state points with >= 2 seeds of sum_i ((x_i - weighted "
                    "mean) / sigma_i)^2, divided by "
                    "the summed degrees of freedom (n - 1 per point); 1 if the quoted errors "
                    "are right, its standard deviation sqrt(2 / dof). packing_sd: the "
                    "between-packing scatter sigma_p that makes that chi^2 equal its dof with "
                    "errors sqrt(sigma_i^2 + sigma_p^2) (Paule-Mandel), with the range for "
                    "chi^2 = dof -+ sqrt(2 dof)", "frames": {}}
    cont = table[continuous_runs(table)]
    groups = [(rot, runs) for rot, runs in cont.groupby("drum.rotation")]
    for rotation, runs in groups + [("both", cont)]:
        result["frames"][rotation] = _check_runs(runs)
    return result


def _check_runs(runs: pd.DataFrame) -> dict:
    """The reduced chi^2 and the packing scatter of one set of continuous runs."""
    frame: dict = {}
    for err_kind, name in (("_err", "quoted"), ("_err_scaled", "correlation_scaled")):
        for k in CHECKED:
            chi, dof, largest = 0.0, 0, None
            for key, g in runs.groupby(POINT_KEYS):
                c, n = unc.reduced_chi2(g[k], g[k + err_kind])
                if n:
                    chi += c * n
                    dof += n
                    if largest is None or c > largest[1]:
                        largest = (dict(zip(POINT_KEYS, key)), c, n)
            entry = frame.setdefault(k, {})
            entry[name] = {"reduced_chi2": chi / dof if dof else None, "dof": dof,
                           "chi2_sd": math.sqrt(2.0 / dof) if dof else None}
            if largest is not None and dof > largest[2]:
                point, c, n = largest
                entry[name]["largest_point"] = {
                    "point": point, "reduced_chi2": c, "dof": n,
                    "reduced_chi2_without": (chi - c * n) / (dof - n)}
    for k in OBSERVABLES:
        groups = [(g[k], g[k + "_err"]) for _, g in runs.groupby(POINT_KEYS)]
        frame.setdefault(k, {})["packing_sd"] = unc.packing_scatter(groups)
    return frame


def packing_sds(check: dict) -> dict[str, float]:
    """sigma_p per observable, pooled over both frames (the packing scatter is a property of
    the packing; the wall frame alone has few degrees of freedom)."""
    frame = check["frames"].get("both", {})
    return {k: v["packing_sd"]["sigma"] for k, v in frame.items() if "packing_sd" in v}


def on_grid(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows of the grid's drum (R = 24 d, W = 5 d, k_n = 2e5, dt = 2.5e-4)."""
    keep = np.ones(len(frame), bool)
    for key, value in GRID.items():
        keep &= np.isclose(frame[key].astype(float), value)
    return frame[keep]


def right_frame(froude: float) -> str:
    """The frame whose physics holds at this Fr: the paper's rotating gravity inside the
    paper's range (Fr <= 3.6e-3), the turning wall above it."""
    return "gravity" if froude <= PAPER_FR_MAX * 1.01 else "wall"


# --------------------------------------------------------------------------- the two frames

FRAME_OBSERVABLES = ("theta_top", "theta_bottom", "delta_theta", "overall_angle",
                     *ANGLES_PAPER, "delta_over_R", "flowing_layer_thickness", "plug_w")


def frame_comparison(points: pd.DataFrame) -> pd.DataFrame:
    """Every state point run in both frames: each observable in both, the difference
    (wall - gravity), its combined error and the difference in sigma."""
    keys = [k for k in POINT_KEYS if k != "drum.rotation"]
    grav = points[points["drum.rotation"] == "gravity"].set_index(keys)
    wall = points[points["drum.rotation"] == "wall"].set_index(keys)
    common = grav.index.intersection(wall.index)
    rows = []
    for idx in common:
        g, w = grav.loc[idx], wall.loc[idx]
        row = dict(zip(keys, idx))
        row.update(froude=g["froude"], paper_A=g["paper_A"], paper_omega=g["paper_omega"],
                   seeds_gravity=int(g["seeds"]), seeds_wall=int(w["seeds"]),
                   regimes_gravity=g["regimes"], regimes_wall=w["regimes"],
                   continuous_both=bool(g["all_continuous"] and w["all_continuous"]),
                   coriolis_flow_over_g=w["coriolis_flow_over_g"],
                   coriolis_scale_over_g=2.0 * row["drum.omega"] * math.sqrt(row["drum.radius"]))
        for k in FRAME_OBSERVABLES:
            diff = w[k] - g[k]
            err = math.hypot(g[k + "_err"], w[k + "_err"])
            row.update({f"{k}_gravity": g[k], f"{k}_gravity_err": g[k + "_err"],
                        f"{k}_wall": w[k], f"{k}_wall_err": w[k + "_err"],
                        f"{k}_diff": diff, f"{k}_diff_err": err,
                        f"{k}_z": diff / err if err > 0 else math.nan})
        rows.append(row)
    out = pd.DataFrame(rows)
    return out.sort_values(["cohesion.A", "drum.omega"]).reset_index(drop=True) if len(out) \
        else out


SIZE_OBSERVABLES = ("theta_top_paper", "delta_theta_paper", "theta_top", "delta_theta",
                    "overall_angle", "delta_over_R", "plug_w", "plug_w_shear", "plug_w_eq8")


def size_comparison(points: pd.DataFrame, radius: float = 60.0) -> pd.DataFrame:
    """The drum of ``radius`` against the reduced grid (R = 24 d, W = 5 d, k_n = 2e5) at the
    same Fr, R / l_c (the paper's A) and frame: each observable at both sizes, the difference
    (large - reduced), its combined error and the difference in sigma. A one-packing point's
    error holds the packing scatter sigma_p (:func:`state_points`)."""
    big = points[np.isclose(points["drum.radius"].astype(float), radius)]
    grid = on_grid(points)
    rows = []
    for _, b in big.iterrows():
        match = grid[(grid["drum.rotation"] == b["drum.rotation"])
                     & np.isclose(grid["paper_A"].astype(float), b["paper_A"], atol=1e-3)
                     & np.isclose(grid["froude"].astype(float), b["froude"], rtol=0.02)]
        if len(match) != 1:
            continue
        r = match.iloc[0]
        row = {"paper_A": b["paper_A"], "froude": b["froude"], "drum.rotation": b["drum.rotation"],
               "R_small": r["drum.radius"], "R_large": b["drum.radius"],
               "kn_small": r["contact.kn"], "kn_large": b["contact.kn"],
               "packings_small": int(r["seeds"]), "packings_large": int(b["seeds"]),
               "regimes_small": r["regimes"], "regimes_large": b["regimes"]}
        for k in SIZE_OBSERVABLES:
            diff = b[k] - r[k]
            err = math.hypot(r[k + "_err"], b[k + "_err"])
            row.update({f"{k}_small": r[k], f"{k}_small_err": r[k + "_err"],
                        f"{k}_large": b[k], f"{k}_large_err": b[k + "_err"],
                        f"{k}_diff": diff, f"{k}_z": diff / err if err > 0 else math.nan})
        rows.append(row)
    out = pd.DataFrame(rows)
    return out.sort_values(["drum.rotation", "froude", "paper_A"]).reset_index(drop=True) \
        if len(out) else out


SURGE_SERIES = ("kinetic_energy", "overall_angle")
SURGE_FROM = 0.2  # rad of the drum's turn: the tilted fill starts to flow (R = 60 d: 15 tau)
SURGE_RESOLVED = 3.0  # a swing is resolved when its amplitude is this many times the noise
SURGE_PERIODS = np.linspace(8.0, 150.0, 143)  # tau
SURGE_TAUS = np.geomspace(10.0, 5000.0, 90)  # tau


def run_series(folder: Path) -> pd.DataFrame:
    """A committed run's series over its whole run: the detector's checks during
    equilibration (equilibrate.steady.csv) and the production frames (frame_series.csv),
    times in tau from the run's start."""
    parts = [pd.read_csv(folder / name)[["time", *SURGE_SERIES]]
             for name in (rundir.STEADY_SERIES, "frame_series.csv") if (folder / name).exists()]
    if not parts:
        return pd.DataFrame(columns=["time", *SURGE_SERIES])
    out = pd.concat(parts).sort_values("time")
    return out.drop_duplicates("time").reset_index(drop=True)


def chained_series(folder: Path) -> tuple[pd.DataFrame, list[str]]:
    """The series of a run and of the runs of the same state point it was warm-started from
    (a continuation: the same A, Omega and frame), one after another (a warm start's time
    counted on from its source's time), back to a cold start or another state point; and the
    chain of campaign/run names, oldest first. The sources are looked up beside the run's
    campaign folder (the committed campaign_runs/<campaign>/<run>)."""
    series, names = run_series(folder), [f"{folder.parent.name}/{folder.name}"]

    def continued_from(folder: Path) -> dict:
        """The warm start record of ``folder`` if it continues its source's state point."""
        path = folder / rundir.WARM_START
        warm = read_json_dict(path) if path.exists() else {}
        scene = tomllib.loads((folder / rundir.SCENE).read_text(encoding="utf-8"))
        same = (math.isclose(warm.get("source_omega", math.nan), scene["drum"]["omega"])
                and math.isclose(warm.get("source_cohesion_A", math.nan),
                                 scene["cohesion"]["A"], abs_tol=1e-12)
                and warm.get("source_rotation") == scene["drum"].get("rotation", "gravity"))
        return warm if same else {}

    warm = continued_from(folder)
    while warm.get("source"):
        source = next(folder.parent.parent.glob(f"*/{Path(warm['source']).name}"), None)
        if source is None:
            break
        start = float(warm["source_time"])
        series = pd.concat([run_series(source)[lambda d, s=start: d["time"] < s],
                            series.assign(time=series["time"] + start)], ignore_index=True)
        names.insert(0, f"{source.parent.name}/{source.name}")
        folder = source
        warm = continued_from(folder)
    return series, names


def surge_fits(folder: Path) -> dict:
    """The damped surge (:func:`drumlmp.analysis.steady.fit_damped_surge`) of a run's chained
    series from ``SURGE_FROM`` radians of the drum's turn on, per series of ``SURGE_SERIES``:
    the decay time and period with their 1-sigma ranges, the plateau, the swing's amplitude
    at the start of the fit and left at the end of the chain, and whether the swing is
    resolved (``SURGE_RESOLVED`` times the noise, 1.5 periods, ranges inside the grids)."""
    from drumlmp.analysis.steady import fit_damped_surge

    series, chain = chained_series(folder)
    scene = tomllib.loads((folder / rundir.SCENE).read_text(encoding="utf-8"))
    t_from = SURGE_FROM / float(scene["drum"]["omega"])
    series = series[series["time"] >= t_from]
    out: dict = {"chain": chain, "t_from": t_from,
                 "t_to": float(series["time"].max()) if len(series) else math.nan}
    for key in SURGE_SERIES:
        fit = fit_damped_surge(series["time"], series[key], SURGE_PERIODS, SURGE_TAUS)
        inside = (SURGE_PERIODS[0] < fit.period_range[0] <= fit.period_range[1]
                  < SURGE_PERIODS[-1] and SURGE_TAUS[0] < fit.tau_range[0]
                  <= fit.tau_range[1] < SURGE_TAUS[-1])
        out[key] = {"tau": fit.tau, "tau_range": list(fit.tau_range), "period": fit.period,
                    "period_range": list(fit.period_range), "plateau": fit.plateau,
                    "amplitude_at_start": fit.amplitude,
                    "amplitude_at_end": float(fit.envelope(out["t_to"])),
                    "noise": fit.noise, "inefficiency": fit.inefficiency,
                    # a swing of several times the noise, over at least one and a half
                    # periods, with both ranges inside the grids
                    "resolved": bool(inside and fit.amplitude >= SURGE_RESOLVED * fit.noise
                                     and out["t_to"] - t_from >= 1.5 * fit.period)}
    return out


def parting_froude(comparison: pd.DataFrame, z: float = 2.0) -> dict:
    """Per observable: the smallest Fr from which every continuous state point's frames
    differ by more than ``z`` sigma (None if none does), and the largest |z| below it."""
    out = {}
    cont = comparison[comparison["continuous_both"]] if len(comparison) else comparison
    for k in FRAME_OBSERVABLES:
        if not len(cont):
            out[k] = None
            continue
        by_fr = cont.groupby(cont["froude"].round(6))[f"{k}_z"].apply(
            lambda s: float(s.abs().min()) if s.notna().any() else math.nan)
        parted = None
        for fr in sorted(by_fr.index, reverse=True):
            if by_fr[fr] > z:
                parted = fr
            else:
                break
        out[k] = {"parted_from_froude": parted,
                  "min_abs_z_by_froude": {f"{fr:.3g}": round(v, 2) for fr, v in by_fr.items()}}
    return out


# --------------------------------------------------------------------------- warm starts

WARM_OBSERVABLES = ("theta_top_paper", "delta_theta_paper", "theta_top", "delta_theta",
                    "overall_angle", "delta_over_R", "flowing_layer_thickness")


def _same_run(candidates: pd.DataFrame, run: pd.Series, keys: list[str]) -> pd.Series | None:
    """The first of ``candidates`` whose ``keys`` equal ``run``'s (compared as text), or None."""
    same = np.ones(len(candidates), bool)
    for k in keys:
        same &= (candidates[k].astype(str) == str(run[k])).to_numpy()
    return candidates[same].iloc[0] if same.any() else None


def is_continuation(table: pd.DataFrame) -> pd.Series:
    """Warm starts that carry on a committed run of the same state point and packing (its
    bed, later): the same run, not a warm start from a neighbouring point."""
    keys = [f"{s}.{k}" for s, k in SCENE_FIELDS]
    out = pd.Series(False, index=table.index)
    for i, w in table[table["warm_start_from"].notna()].iterrows():
        source = table[table["run"] == w["warm_start_from"]]
        out[i] = _same_run(source, w, keys) is not None
    return out


def has_cold_partner(table: pd.DataFrame) -> pd.Series:
    """Warm starts whose state point has a cold run of the same packing seed (a warm-start
    pair, compared on its own); a warm start without one is its point's own packing."""
    out = pd.Series(False, index=table.index)
    for i, w in table[table["warm_start_from"].notna()].iterrows():
        out[i] = _cold_partner(table, w) is not None
    return out


def _cold_partner(table: pd.DataFrame, run: pd.Series) -> pd.Series | None:
    """The cold run (not a repeat) of ``run``'s state point and packing seed, or None."""
    cold = table[table["warm_start_from"].isna() & ~is_repeat(table)]
    return _same_run(cold, run, [f"{s}.{k}" for s, k in SCENE_FIELDS])


def continued(table: pd.DataFrame) -> pd.Series:
    """Runs that a committed continuation carries on (:func:`is_continuation`): the
    continuation, later in the same bed, stands for them."""
    carried_on = is_continuation(table)
    return table["run"].isin(set(table.loc[carried_on, "warm_start_from"])) & ~carried_on


def warm_start_pairs(table: pd.DataFrame, packing: dict[str, float]) -> dict:
    """Each warm-started run against the cold run of the same state point and packing seed:
    where equilibration ended (detector or cap), when the bed was called steady, and every
    observable in combined sigma (run errors and the packing scatter)."""
    pairs = []
    for _, w in table[table["warm_start_from"].notna() & ~is_continuation(table)].iterrows():
        c = _cold_partner(table, w)
        if c is None:
            continue
        pair = {"run": w["run"], "cold_run": c["run"], "source": w["warm_start_from"],
                "cohesion.A": w["cohesion.A"], "drum.omega": w["drum.omega"],
                "drum.rotation": w["drum.rotation"], "fill.seed": w["fill.seed"],
                "regimes": [c["regime"], w["regime"]], "cold": {}, "warm": {}, "z": {}}
        for side, r in (("cold", c), ("warm", w)):
            pair[side]["equilibration [tau]"] = _number(r["equilibration_stop_time"])
            pair[side]["steady at [tau]"] = _number(r["steady_time"])
            pair[side]["stopped by the detector"] = float(
                bool(r["equilibration_stopped_by_detector"]))
        for k in WARM_OBSERVABLES:
            sp = packing.get(k, 0.0) if math.isfinite(packing.get(k, 0.0)) else 0.0
            err = math.sqrt(c[k + "_err"] ** 2 + w[k + "_err"] ** 2 + 2 * sp**2)
            pair["cold"][k], pair["warm"][k] = float(c[k]), float(w[k])
            pair["z"][k] = (w[k] - c[k]) / err if err > 0 else math.nan
        pairs.append(pair)
    return {"what": "warm-started runs (drumlmp render --warm-start) against the cold run of "
            "the same state point and seed: equilibration until the detector's stop or the "
            "cap, the steady time, and each observable's difference over sqrt(sigma_cold^2 + "
            "sigma_warm^2 + 2 sigma_p^2)", "pairs": pairs}


# --------------------------------------------------------------------------- repeats

REPEAT_PREFIX = "check-"  # campaigns that rerun a committed run another way (not a packing)


def is_repeat(table: pd.DataFrame) -> pd.Series:
    """Runs of a repeat campaign (its name starts with REPEAT_PREFIX): the same packing as a
    committed run, run another way, so not another packing of its state point."""
    return table["campaign"].astype(str).str.startswith(REPEAT_PREFIX)


def repeat_pairs(table: pd.DataFrame) -> dict:
    """Each repeat run against the committed run of its state point and packing: where each
    equilibration ended, each observable in both and their difference over sqrt(sigma_1^2 +
    sigma_2^2) (the same packing, so no packing scatter: what differs is the time window)."""
    keys = [*POINT_KEYS, "fill.seed"]
    base = table[~is_repeat(table) & table["warm_start_from"].isna()]
    pairs = []
    for _, rep in table[is_repeat(table)].iterrows():
        b = _same_run(base, rep, keys)
        if b is None:
            continue
        pair = {"run": rep["run"], "campaign": rep["campaign"], "original": b["run"],
                "original_campaign": b["campaign"], "cohesion.A": rep["cohesion.A"],
                "drum.omega": rep["drum.omega"], "drum.rotation": rep["drum.rotation"],
                "fill.seed": rep["fill.seed"], "regimes": [b["regime"], rep["regime"]],
                "windows": [[b["t0"], b["t1"]], [rep["t0"], rep["t1"]]], "original_value": {},
                "repeat_value": {}, "z": {}}
        for k in WARM_OBSERVABLES:
            err = math.hypot(b[k + "_err"], rep[k + "_err"])
            pair["original_value"][k], pair["repeat_value"][k] = float(b[k]), float(rep[k])
            pair["z"][k] = float((rep[k] - b[k]) / err) if err > 0 else math.nan
        pairs.append(pair)
    return {"what": "repeat runs (campaigns check-*) against the committed run of the same "
            "state point and packing: each observable and (repeat - original) / sqrt(sigma_1^2 "
            "+ sigma_2^2)", "pairs": pairs}


# --------------------------------------------------------------------------- the wall shoulders

def thirds_without_shoulders(table: pd.DataFrame) -> pd.DataFrame:
    """Do the wall shoulders make the thirds' delta_theta fall with A? Per continuous run of
    the grid's drum above Fr = 2e-2: the thirds' delta_theta of the whole surface (as the
    analysis measures it) and of the surface with the shoulders cut by the paper measure's
    rule (points within surface.SHOULDER of the wall left out), from the committed
    surface_profile.csv; then the seed means (and their standard errors) per frame, Fr and
    A, with the paper's measure beside them."""
    grid = on_grid(table)
    grid = grid[(grid["froude"] > 2e-2) & (grid["regime"] == "continuous")
                & grid["warm_start_from"].isna()]
    rows = []
    for _, r in grid.iterrows():
        path = Path(r["folder"]) / "surface_profile.csv"
        if not path.exists():
            continue
        prof = pd.read_csv(path)
        x, h = prof["x"].to_numpy(float), prof["h"].to_numpy(float)
        keep = r["drum.radius"] - np.hypot(x, h) >= surface.SHOULDER
        rows.append({"drum.rotation": r["drum.rotation"], "froude": round(r["froude"], 4),
                     "cohesion.A": r["cohesion.A"], "paper_A": r["paper_A"],
                     "thirds": surface.surface_angles(x, h).delta_theta,
                     "thirds_without_shoulders": surface.surface_angles(x[keep],
                                                                        h[keep]).delta_theta,
                     "paper": r["delta_theta_paper"]})
    runs = pd.DataFrame(rows)
    if not len(runs):
        return runs
    out = []
    for key, g in runs.groupby(["drum.rotation", "froude", "cohesion.A"]):
        row = dict(zip(["drum.rotation", "froude", "cohesion.A"], key),
                   paper_A=g["paper_A"].iloc[0], packings=len(g))
        for k in ("thirds", "thirds_without_shoulders", "paper"):
            row[k] = float(g[k].mean())
            row[k + "_err"] = float(g[k].std(ddof=1) / math.sqrt(len(g))) if len(g) > 1 \
                else math.nan
        out.append(row)
    return pd.DataFrame(out)


# --------------------------------------------------------------------------- production drift

DRIFT_OBSERVABLES = ("overall_angle", "theta_top", "flowing_layer_thickness", "kinetic_energy")


def production_drift(table: pd.DataFrame) -> dict:
    """Did equilibration end too early? Per continuous run, the linear trend of each
    production series (frame_series.csv) over its error (analysis.steady.trend_z: about
    |N(0, 1)| when steady; a relaxation still under way shows as a trend), for the runs the
    steady-state detector stopped and for those that ran to the cap."""
    from drumlmp.analysis.steady import production_trends

    groups: dict[str, dict[str, list[float]]] = {}
    for _, r in table.iterrows():
        path = Path(r["folder"]) / "frame_series.csv"
        if r["regime"] != "continuous" or not path.exists():
            continue
        series = pd.read_csv(path)
        by = "detector" if r["equilibration_stopped_by_detector"] else "cap"
        trends = production_trends({k: series[k].to_numpy(float) for k in series})
        for k in DRIFT_OBSERVABLES:
            if k in trends["trend_z"]:
                groups.setdefault(by, {}).setdefault(k, []).append(
                    (trends["trend_z"][k], trends["trend_change"][k]))
    out = {"what": "each continuous run's production window: its linear trend over the "
           "trend's error (analysis.steady.trend_z), by what ended equilibration; "
           "change_above_3: the range of |the line's change over the window| where z > 3",
           "groups": {}}
    for by, obs in sorted(groups.items()):
        out["groups"][by] = {}
        for k, pairs in obs.items():
            z, change = (np.array(v, float) for v in zip(*pairs))
            big = np.abs(change[z > 3.0])
            rising = int(np.sum(change[z > 3.0] > 0))
            out["groups"][by][k] = {
                "runs": int(z.size), "median": float(np.median(z)), "max": float(np.max(z)),
                "above_2": int(np.sum(z > 2.0)), "above_3": int(np.sum(z > 3.0)),
                "rising_above_3": rising,
                "change_above_3": [float(big.min()), float(big.max())] if big.size else None}
    return out


# --------------------------------------------------------------------------- softening

SOFTENING_OBSERVABLES = ("theta_top_paper", "theta_bottom_paper", "delta_theta_paper",
                         "theta_top", "theta_bottom", "delta_theta", "overall_angle",
                         "delta_over_R", "flowing_layer_thickness", "plug_w", "plug_w_shear")
REFERENCE_KN = 2e5  # the paper's contact


def regime_classes(regimes: str) -> frozenset[str]:
    """The definite regimes (continuous, intermittent, stick-slip) among a state point's
    packings ("a/b"), judged on their production windows; "uncertain" (a bed near a
    threshold) counts only when no packing is definite."""
    found = frozenset(r for r in str(regimes).split("/") if r)
    definite = found - {"uncertain"}
    return definite or found


def swing_z(soft: pd.Series, ref: pd.Series) -> float:
    """The difference of the mean log K90/K10 swing (the regime rule's measure) of two state
    points over its error from the packings' scatter (Welch); NaN with < 2 packings a side."""
    if soft.get("log_swing_n", 0) < 2 or ref.get("log_swing_n", 0) < 2:
        return math.nan
    err = math.sqrt(soft["log_swing_sd"] ** 2 / soft["log_swing_n"]
                    + ref["log_swing_sd"] ** 2 / ref["log_swing_n"])
    diff = soft["log_swing_mean"] - ref["log_swing_mean"]
    return diff / err if err > 0 else (0.0 if diff == 0 else math.inf)


def softening_comparison(points: pd.DataFrame) -> pd.DataFrame:
    """Each softened state point (R = 24 d, W = 5 d, k_n < 2e5) against the same (A, Omega,
    frame) at k_n = 2e5: every observable in both, the difference in combined sigma, the
    largest |z|, the regimes, the CPU time per run and its ratio to the reference's."""
    drum = points[np.isclose(points["drum.radius"], 24.0) & np.isclose(points["drum.width"], 5.0)]
    keys = ["cohesion.A", "drum.omega", "drum.rotation"]
    ref = drum[np.isclose(drum["contact.kn"], REFERENCE_KN)
               & np.isclose(drum["numerics.dt"], GRID["numerics.dt"])].set_index(keys)
    soft = drum[drum["contact.kn"] < REFERENCE_KN * 0.99]
    rows = []
    for _, sp in soft.iterrows():
        key = tuple(sp[k] for k in keys)
        if key not in ref.index:
            continue
        r = ref.loc[key]
        row = {"contact.kn": sp["contact.kn"], "numerics.dt": sp["numerics.dt"],
               "cohesion.A": key[0], "drum.omega": key[1], "drum.rotation": key[2],
               "paper_A": sp["paper_A"], "froude": sp["froude"], "seeds": int(sp["seeds"]),
               "seeds_reference": int(r["seeds"]), "regimes": sp["regimes"],
               "regimes_reference": r["regimes"],
               "continuous_both": bool(sp["all_continuous"] and r["all_continuous"]),
               "regimes_window": sp["regimes_window"],
               "regimes_window_reference": r["regimes_window"],
               "regime_classes_equal": regime_classes(sp["regimes_window"])
               == regime_classes(r["regimes_window"]),
               "log_swing_z": swing_z(sp, r),
               "cpu_s": sp["cpu_s_mean"], "cpu_s_reference": r["cpu_s_mean"],
               "cpu_ratio": sp["cpu_s_mean"] / r["cpu_s_mean"]
               if r["cpu_s_mean"] and np.isfinite(r["cpu_s_mean"]) else math.nan}
        zs = []
        for k in SOFTENING_OBSERVABLES:
            diff = sp[k] - r[k]
            err = math.hypot(sp[k + "_err"], r[k + "_err"])
            z = diff / err if err > 0 else (0.0 if diff == 0 else math.nan)
            row.update({k: sp[k], f"{k}_err": sp[k + "_err"], f"{k}_reference": r[k],
                        f"{k}_reference_err": r[k + "_err"], f"{k}_diff": diff,
                        f"{k}_z": z})
            if math.isfinite(z):
                zs.append(abs(z))
        row["max_abs_z"] = max(zs) if zs else math.nan
        row["worst"] = (SOFTENING_OBSERVABLES[int(np.nanargmax(
            [abs(row[f"{k}_z"]) if math.isfinite(row[f"{k}_z"]) else -1
             for k in SOFTENING_OBSERVABLES]))] if zs else None)
        rows.append(row)
    out = pd.DataFrame(rows)
    return out.sort_values(["cohesion.A", "contact.kn"], ascending=[True, False]) \
        .reset_index(drop=True) if len(out) else out


def softening_menu(comparison: pd.DataFrame) -> dict:
    """The cohesive rows of the accuracy menu: per softened k_n, the worst |z| over the
    observables and cohesions where both the softened and the reference points have >= 2
    packings, the CPU ratio, and whether every bed kept its regime; ``drumlmp info`` reads
    it (drumlmp/data/accuracy_cohesive.json)."""
    rows = []
    if len(comparison):
        for kn, g in comparison.groupby("contact.kn"):
            zs = np.array([g[f"{k}_z"].to_numpy(float) for k in SOFTENING_OBSERVABLES]).ravel()
            zs = zs[np.isfinite(zs)]
            n = int(zs.size)
            # n comparisons: the largest |z| of n standard normals stays below this in 95 %
            bound = NormalDist().inv_cdf(1.0 - 0.025 / n) if n else math.nan
            chi2 = float(np.mean(zs**2)) if n else math.nan
            # a shift common to the cohesions: per observable, the z of both A combined
            # (sum z / sqrt(n_A)), against the 95 % bound of the largest of the observables'
            combined = {}
            for k in SOFTENING_OBSERVABLES:
                zk = g[f"{k}_z"].to_numpy(float)
                zk = zk[np.isfinite(zk)]
                if zk.size:
                    combined[k] = float(zk.sum() / math.sqrt(zk.size))
            worst_k = max(combined, key=lambda k: abs(combined[k])) if combined else None
            comb_bound = (NormalDist().inv_cdf(1.0 - 0.025 / len(combined)) if combined
                          else math.nan)
            # the regime: the same definite classes in the production windows, and the
            # swing of K (the regime rule's measure) within the 95 % bound of the largest of
            # the cohesions' z (not the label strings: the equilibration stop's label and
            # packings near a threshold differ among the reference's own packings)
            swings = g["log_swing_z"].to_numpy(float)
            swing_bound = NormalDist().inv_cdf(1.0 - 0.025 / len(g))
            regime_kept = bool(g["regime_classes_equal"].all()
                               and np.all(np.abs(swings[np.isfinite(swings)]) <= swing_bound))
            rows.append({
                "combined_z": combined, "worst_combined": worst_k,
                "max_abs_combined_z": abs(combined[worst_k]) if worst_k else math.nan,
                "max_abs_combined_z_bound": comb_bound,
                "comparisons": n, "mean_z2": chi2, "max_abs_z_bound": bound,
                "within_1_sigma": float(np.mean(np.abs(zs) <= 1.0)) if n else math.nan,
                "kn": float(kn), "dt": float(g["numerics.dt"].iloc[0]),
                "cohesion_A": [float(a) for a in g["cohesion.A"]],
                "seeds": [int(n) for n in g["seeds"]],
                "seeds_reference": [int(n) for n in g["seeds_reference"]],
                "max_abs_z": float(g["max_abs_z"].max()),
                "worst": g.loc[g["max_abs_z"].idxmax(), "worst"],
                "cpu_ratio": float(g["cpu_ratio"].mean()),
                "regime_classes_equal": bool(g["regime_classes_equal"].all()),
                "log_swing_z": [float(z) for z in g["log_swing_z"]],
                "log_swing_z_bound": swing_bound,
                "regime_kept": regime_kept,
                "validated": bool((g["seeds"] >= 2).all() and (g["seeds_reference"] >= 2).all()
                                  and n > 0 and float(np.max(np.abs(zs))) <= bound
                                  and chi2 <= 1.0 + 2.0 * math.sqrt(2.0 / n)
                                  and (worst_k is None
                                       or abs(combined[worst_k]) <= comb_bound)
                                  and regime_kept),
            })
    return {"what": "softened cohesive contacts (k_n, dt ~ 1/sqrt(k_n), gamma_n ~ "
            "sqrt(k_n)) against k_n = 2e5 at R = 24 d, W = 5 d, Fr = 1e-2: the largest "
            "|difference| / combined error over the observables and cohesions (z); "
            "validated: >= 2 packings on both sides, the regime kept (the same definite "
            "regimes in the production windows, uncertain beds aside, and the mean log "
            "K90/K10 swing within the 95 % bound of the largest of the cohesions' z, its "
            "error from the packings' scatter), mean z^2 within "
            "1 + 2 sqrt(2/n) and the largest |z| within the 95 % bound of the largest of n "
            "standard normals (n comparisons; the observables are correlated, so this is "
            "lenient), and no shift common to the cohesions: per observable the z of all A "
            "combined (sum z / sqrt(n_A)) within the 95 % bound of the largest of the "
            "observables'; within_1_sigma: the fraction of |z| <= 1 "
            "(python -m drumlmp.analysis.paper_report report)", "reference_kn": REFERENCE_KN,
            "rows": sorted(rows, key=lambda r: -r["kn"])}


# --------------------------------------------------------------------------- the docs' numbers

Z_TREND = 2.0  # a trend is claimed at 2 standard errors (as tests/test_paper_trends.py)
PLUG_RESOLUTION = 0.25 / math.sqrt(12.0)  # the v_theta profile's 0.25 d grid, rounded


def weighted_slope(x, y, e) -> tuple[float, float]:
    """Weighted least-squares slope and its standard error (NaN with < 2 finite points)."""
    x, y, e = (np.asarray(a, float) for a in (x, y, e))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(e) & (e > 0)
    x, y, e = x[ok], y[ok], e[ok]
    if x.size < 2:
        return math.nan, math.nan
    w = 1.0 / e**2
    xm = (w * x).sum() / w.sum()
    sxx = (w * (x - xm) ** 2).sum()
    slope = (w * (x - xm) * (y - (w * y).sum() / w.sum())).sum() / sxx
    return float(slope), float(1.0 / math.sqrt(sxx))


CROSSOVER_RATES = 3  # the crossover is read off a line through each A's highest rates


def crossover_omega(omega, dtheta, err, rates: int = CROSSOVER_RATES) -> tuple[float, float]:
    """Where delta_theta crosses 0 upwards (convex -> concave) and its standard error: the
    weighted least-squares line through the ``rates`` highest Omega, y = a + b (Omega -
    Omega_w) with Omega_w the weighted mean (a and b then independent), Omega_c = Omega_w -
    a/b, var = (var a + (a/b)^2 var b) / b^2. (NaN, NaN) unless the slope is positive by
    Z_TREND errors (no crossing is resolved) or with fewer than ``rates`` points."""
    om, y, e = (np.asarray(v, float) for v in (omega, dtheta, err))
    ok = np.isfinite(om) & np.isfinite(y) & np.isfinite(e) & (e > 0)
    om, y, e = om[ok], y[ok], e[ok]
    if om.size < rates:
        return math.nan, math.nan
    top = np.argsort(om)[-rates:]
    om, y, w = om[top], y[top], 1.0 / e[top] ** 2
    om_w = (w * om).sum() / w.sum()
    sxx = (w * (om - om_w) ** 2).sum()
    a, var_a = (w * y).sum() / w.sum(), 1.0 / w.sum()
    b, var_b = (w * (om - om_w) * y).sum() / sxx, 1.0 / sxx
    if not b > Z_TREND * math.sqrt(var_b):
        return math.nan, math.nan
    return float(om_w - a / b), float(math.sqrt(var_a + (a / b) ** 2 * var_b) / abs(b))


def statement_points(points: pd.DataFrame, frame: str, errors: str = "point") -> pd.DataFrame:
    """The grid's continuous state points in ``frame``: "gravity" (the paper's method at
    every Fr) or "right" (the frame that is right at each Fr). ``errors``: "point" (the
    state point's error, with the packing scatter) or "seeds" (the seeds' own scatter where
    a point has two or more, else the quoted errors without the packing scatter)."""
    p = on_grid(points)
    p = p[p["all_continuous"].astype(bool)].copy()
    p["A"] = p["paper_A"].round(4)
    if errors == "seeds":
        for k in OBSERVABLES:
            if k + "_err_seeds" in p:
                p[k + "_err"] = p[k + "_err_seeds"].where(
                    p[k + "_err_seeds"].notna() & (p[k + "_err_seeds"] > 0),
                    p[k + "_err_quoted_plain"] if k + "_err_quoted_plain" in p
                    else p[k + "_err_quoted"])
    if frame == "gravity":
        return p[p["drum.rotation"] == "gravity"]
    keep = [right_frame(fr) == rot for fr, rot in zip(p["froude"], p["drum.rotation"])]
    return p[np.asarray(keep, bool)]


def crossing(g: pd.DataFrame, measure: str) -> tuple[str, float, float]:
    """One cohesion's crossover from its rates (rows of ``g``): ("at", Omega_c, error) when
    :func:`crossover_omega` finds it inside the fitted rates; ("above", Omega_max, 0) when
    the bed is still convex at its highest rate by Z_TREND errors (the crossing lies beyond
    the rates measured); ("below", Omega_min, 0) when already concave by Z_TREND errors at
    the lowest fitted rate; ("none", NaN, NaN) otherwise (no crossing resolved, or one only
    an extrapolation finds)."""
    g = g.sort_values("paper_omega")
    top = g.iloc[-CROSSOVER_RATES:]
    om, y, e = (top[k].to_numpy(float) for k in ("paper_omega", measure, measure + "_err"))
    if y[-1] + Z_TREND * e[-1] < 0:
        return "above", float(om[-1]), 0.0
    if y[0] - Z_TREND * e[0] > 0:
        return "below", float(om[0]), 0.0
    c, ce = crossover_omega(om, y, e)
    if math.isfinite(c) and om[0] <= c <= om[-1]:
        return "at", c, ce
    return "none", math.nan, math.nan


def crossover_shift(g0: pd.DataFrame, g1: pd.DataFrame, measure: str
                    ) -> tuple[float, float, float]:
    """How far the crossover of ``g1`` (a stronger cohesion) lies above that of ``g0``, in
    Omega, with its standard error, and the Froude number it is read at: the difference of
    their delta_theta at their highest common rate over the slope d delta_theta / d Omega
    (each cohesion's weighted slope through its ``CROSSOVER_RATES`` highest rates, pooled by
    inverse variance), -d/s; var = (e_d/s)^2 + (d e_s/s^2)^2. It needs no crossing inside the
    rates of either, only that both lines are near parallel there. (NaN, NaN, NaN) without a
    common rate or unless the pooled slope is positive by Z_TREND errors."""
    nan = (math.nan, math.nan, math.nan)
    r0, r1 = (g.assign(_om=g["paper_omega"].round(7)).set_index("_om") for g in (g0, g1))
    common = r0.index.intersection(r1.index)
    if not len(common):
        return nan
    top = max(common)
    d = float(r1.loc[top, measure] - r0.loc[top, measure])
    e_d = math.hypot(float(r1.loc[top, measure + "_err"]), float(r0.loc[top, measure + "_err"]))
    slopes = []
    for g in (g0, g1):
        h = g.sort_values("paper_omega").iloc[-CROSSOVER_RATES:]
        slopes.append(weighted_slope(h["paper_omega"], h[measure], h[measure + "_err"]))
    w = np.array([1.0 / e**2 if np.isfinite(e) and e > 0 else 0.0 for _, e in slopes])
    if w.sum() <= 0:
        return nan
    slope = float(sum(wi * si for wi, (si, _) in zip(w, slopes)) / w.sum())
    e_slope = float(1.0 / math.sqrt(w.sum()))
    if not slope > Z_TREND * e_slope:
        return nan
    shift = -d / slope
    err = math.sqrt((e_d / slope) ** 2 + (d * e_slope / slope**2) ** 2)
    return shift, err, float(r0.loc[top, "froude"])


def _crossing_text(g: pd.DataFrame, c: tuple[str, float, float]) -> str:
    kind, om, err = c
    if kind == "at":
        return f"Omega_c = {om:.4f} ± {err:.4f} (Fr {_froude_at(g, om):.3g})"
    if kind == "above":
        return f"still convex at Omega = {om:.4f} (Fr {_froude_at(g, om):.3g})"
    if kind == "below":
        return f"already concave at Omega = {om:.4f} (Fr {_froude_at(g, om):.3g})"
    return "no crossing resolved"


def _froude_at(g: pd.DataFrame, paper_omega: float) -> float:
    """The Froude number at ``paper_omega`` on this drum (Fr grows as Omega^2)."""
    r = g.iloc[0]
    return float(r["froude"] * (paper_omega / r["paper_omega"]) ** 2)


def _sl(s: float, e: float) -> str:
    return "n/a" if not np.isfinite(s) else f"{s:.3g} ± {e:.2g} ({s / e:+.1f}σ)"


def statements(points: pd.DataFrame, errors: str = "point") -> pd.DataFrame:
    """The paper's statements with the numbers behind each verdict, in both frames and with
    both angle definitions (the rule of tests/test_paper_trends.py: 2 standard errors);
    ``errors`` as :func:`statement_points`."""
    rows = []

    def add(frame, statement, measure, numbers, verdict):
        rows.append({"frame": frame, "statement": statement, "measure": measure,
                     "numbers": numbers, "verdict": verdict})

    def slopes_in_omega(three, measure):
        return [(a, *weighted_slope(g["paper_omega"], g[measure], g[measure + "_err"]))
                for a, g in three]

    def add_rising(frame, statement, measure, sl):
        """'statement' holds when every A's slope in Omega is above Z_TREND errors."""
        add(frame, statement, measure,
            "; ".join(f"A = {a:g}: {_sl(s, e)}" for a, s, e in sl) or "too few rates",
            ("yes" if all(s > Z_TREND * e for _, s, e in sl) else "no") if sl else
            "not measured")

    for frame in ("gravity", "right"):
        p = statement_points(points, frame, errors)
        by_a = [(a, g.sort_values("paper_omega")) for a, g in p.groupby("A")]
        three = [(a, g) for a, g in by_a if len(g) >= 3]
        for measure in ("theta_top_paper", "theta_top"):
            sl = slopes_in_omega(three, measure)
            add_rising(frame, "theta_top rises with Omega at every A", measure, sl)
            if len(sl) >= 2:
                ok = all(s0 - s1 > Z_TREND * math.hypot(e0, e1)
                         for (_, s0, e0), (_, s1, e1) in zip(sl, sl[1:]))
                add(frame, "the slope of theta_top(Omega) falls with A", measure,
                    ", ".join(f"{s:.3g}" for _, s, _ in sl) + " deg tau at A = "
                    + ", ".join(f"{a:g}" for a, _, _ in sl), "yes" if ok else "no")
            full = [om for om, g in p.groupby(p["paper_omega"].round(7)) if len(g) >= 3]
            if full:
                g = p[p["paper_omega"].round(7) == min(full)].sort_values("A")
                s, e = weighted_slope(g["A"], g[measure], g[measure + "_err"])
                add(frame, "theta_top rises with A at the lowest rate", measure,
                    f"Fr = {g['froude'].iloc[0]:.2g}: " + ", ".join(
                        f"{v:.1f}" for v in g[measure]) + f" deg; slope {_sl(s, e)}",
                    "yes" if s > Z_TREND * e else "no")
        for measure in ("delta_theta_paper", "delta_theta"):
            add_rising(frame, "delta_theta rises with Omega (convex toward concave)", measure,
                       slopes_in_omega(three, measure))
            cross = [(a, g, crossing(g, measure)) for a, g in three]
            verdict, shift_text = "not measured", ""
            if len(three) >= 2:
                (a0, g0), (a1, g1) = three[0], three[-1]
                sh, she, fr = crossover_shift(g0, g1, measure)
                if math.isfinite(sh):
                    verdict = "yes" if sh > Z_TREND * she else "no"
                    shift_text = (f"; shift A = {a0:g} -> {a1:g} from their difference at Fr "
                                  f"{fr:.2g}: {_sl(sh, she)}")
            add(frame, "the convex -> concave crossover moves to larger Omega with A", measure,
                ("; ".join(f"A = {a:g}: {_crossing_text(g, c)}" for a, g, c in cross)
                 + shift_text) or "too few rates", verdict)
            concave = p[p[measure] - Z_TREND * p[measure + "_err"] > surface.SHAPE_THRESHOLD_DEG]
            add(frame, "a concave (inverted-S) bed appears", measure,
                (", ".join(f"A = {r['A']:g} at Fr = {r['froude']:.2g}"
                           for _, r in concave.iterrows()) or
                 f"none: delta_theta {p[measure].min():.1f} to {p[measure].max():.1f} deg")
                if len(p) else "no points", "yes" if len(concave) else "no")
        per_rate = [(om, g.sort_values("A")) for om, g in p.groupby(p["paper_omega"].round(7))
                    if len(g) >= 3]
        sl = [(g["froude"].iloc[0], *weighted_slope(g["A"], g["delta_over_R"],
                                                     g["delta_over_R_err"]))
              for _, g in per_rate]
        add(frame, "delta/R rises with A at every Omega", "delta_over_R",
            "; ".join(f"Fr = {fr:.2g}: {_sl(s, e)}" for fr, s, e in sl) or
            "no rate with all three A", ("yes" if all(s > Z_TREND * e for _, s, e in sl)
                                         else "no") if sl else "not measured")
        sl = slopes_in_omega(three, "delta_over_R")
        verdict = "not measured"
        if len(sl) >= 2 and sl[0][0] == 0.0:
            (_, s0, e0), (_, s1, e1) = sl[0], sl[-1]
            verdict = "yes" if (all(s > Z_TREND * e for _, s, e in sl)
                                and s0 - s1 > Z_TREND * math.hypot(e0, e1)) else "no"
        add(frame, "delta/R grows with Omega, more slowly as A grows", "delta_over_R",
            "; ".join(f"A = {a:g}: {_sl(s, e)}" for a, s, e in sl) or "too few rates", verdict)
        if len(p):
            a_max = p["A"].max()
            dry = p[p["A"] == 0].set_index(p["paper_omega"].round(7)[p["A"] == 0])
            wet = p[p["A"] == a_max]
            wet = wet.set_index(wet["paper_omega"].round(7))
            common = dry.index.intersection(wet.index)
            if a_max > 0 and len(common):
                diff = wet.loc[common, "plug_w_shear"] - dry.loc[common, "plug_w_shear"]
                err = np.hypot(np.hypot(wet.loc[common, "plug_w_shear_err"].fillna(0),
                                        PLUG_RESOLUTION),
                               np.hypot(dry.loc[common, "plug_w_shear_err"].fillna(0),
                                        PLUG_RESOLUTION))
                w = 1.0 / err**2
                m, me = float((w * diff).sum() / w.sum()), float(1 / math.sqrt(w.sum()))
                add(frame, "a weakly sheared surface layer with cohesion, none without",
                    "plug_w_shear", f"w_shear(A = {a_max:g}) - w_shear(0) = {m:.2f} ± "
                    f"{me:.2f} d over {len(common)} rate(s)", "yes" if m > Z_TREND * me
                    else "no")
            coh = p[p["A"] > 0]
            if len(coh):
                ratio = coh["plug_w"] / coh["plug_w_eq8"]
                add(frame, "the plug follows Eq. 8 (within 20 %)", "plug_w",
                    f"w / w_Eq8 = {ratio.min():.2f} to {ratio.max():.2f} (Eq. 8: "
                    f"{coh['plug_w_eq8'].min():.1f} to {coh['plug_w_eq8'].max():.1f} d)",
                    "yes" if ((ratio - 1).abs() <= 0.2).all() else "no")
    return pd.DataFrame(rows)
