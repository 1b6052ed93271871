"""What the committed accuracy studies say about a scene, for ``drumlmp info``.

Reads small result files written by ``benchmarks/`` into ``runs/results/`` and shipped with the
package in ``drumlmp/data/`` (copies, kept equal by tests/test_accuracy.py; nothing here runs a
simulation):

* ``contact_resolution.csv`` (benchmarks/bench_contact_resolution.py): e_n of one head-on
  collision against steps per collision N = t_c/dt, sampled over impact phases (where inside
  a step the grains first touch) and over N and N + 1/2. :func:`expected_en_error` interpolates
  the median relative error e_n/e_exact - 1, :func:`expected_en_error_range` its smallest and
  largest value over those samples, piecewise linearly in log N between the measured N
  (5 ... 200); above the largest N they fall off as 1/N (the measured trend); below the
  smallest N they are unknown (NaN: untested, close to the stability limit).
* ``accuracy_menu.json`` (benchmarks/study_menu.py): the measured CPU cost of the drum runs
  (atom-steps per CPU second) and, for each tested setting (kn, dt, R, averaging time), the
  deviation of the observables from the most expensive setting in units of its error.
* ``study_adaptive.json`` (benchmarks/study_adaptive.py): where stop_when_steady ended the
  mini drum's equilibration.
* ``accuracy_cohesive.json`` (``python -m drumlmp.analysis.paper_report report``): softened cohesive
  contacts against k_n = 2e5 at R = 24 d (the worst deviation in sigma, the CPU ratio,
  whether the row is validated); :func:`cohesive_softening` reads it.

Units: tau = sqrt(d/g), CPU seconds. Every function degrades gracefully (NaN / None) when the
result files are missing (e.g. a ``results`` directory without them).
"""

from __future__ import annotations

import csv
import json
import math
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from drumlmp.scene import Scene

# package data, so that an installed wheel has them too (the source tree's runs/ is not in it)
RESULTS = Path(__file__).resolve().parent / "data"
CONTACT_CSV = "contact_resolution.csv"
MENU_JSON = "accuracy_menu.json"
STEADY_JSON = "study_adaptive.json"
COHESIVE_JSON = "accuracy_cohesive.json"
TABLES = (CONTACT_CSV, MENU_JSON, STEADY_JSON, COHESIVE_JSON)


@lru_cache(maxsize=4)
def contact_rows(results: Path = RESULTS) -> tuple[tuple[float, float, float, float], ...]:
    """((N, median, smallest, largest relative e_n error), ...) from contact_resolution.csv,
    sorted by N; a file without the phase columns gives smallest = largest = the error."""
    path = Path(results) / CONTACT_CSV
    try:
        with open(path, newline="") as fh:
            rows = []
            for r in csv.DictReader(fh):
                err = float(r["e_n_rel_error"])
                rows.append((float(r["steps_per_collision"]), err,
                             float(r.get("e_n_rel_error_min") or err),
                             float(r.get("e_n_rel_error_max") or err)))
    except (OSError, KeyError, ValueError):
        return ()
    return tuple(sorted(rows))


def contact_table(results: Path = RESULTS) -> tuple[tuple[float, float], ...]:
    """((steps per collision, median relative e_n error), ...), sorted."""
    return tuple((r[0], r[1]) for r in contact_rows(Path(results)))


def _interpolate(ns: list[float], values: list[float], n: float) -> float:
    """Piecewise linear in log N inside the table, ~1/N above it, NaN below it."""
    if not ns or not (n > 0 and math.isfinite(n)) or n < ns[0]:
        return math.nan
    if n > ns[-1]:
        return values[-1] * ns[-1] / n
    for i in range(len(ns) - 1):
        if ns[i] <= n <= ns[i + 1]:
            if ns[i + 1] == ns[i]:
                return values[i]
            w = (math.log(n) - math.log(ns[i])) / (math.log(ns[i + 1]) - math.log(ns[i]))
            return values[i] + w * (values[i + 1] - values[i])
    return values[-1]


def expected_en_error(steps_per_collision: float, results: Path = RESULTS) -> float:
    """Median relative error of e_n (e_n/e_exact - 1) expected at ``steps_per_collision``."""
    rows = contact_rows(Path(results))
    return _interpolate([r[0] for r in rows], [r[1] for r in rows], float(steps_per_collision))


def expected_en_error_range(steps_per_collision: float,
                            results: Path = RESULTS) -> tuple[float, float]:
    """(smallest, largest) relative e_n error over impact phases at ``steps_per_collision``."""
    rows = contact_rows(Path(results))
    ns, n = [r[0] for r in rows], float(steps_per_collision)
    return (_interpolate(ns, [r[2] for r in rows], n), _interpolate(ns, [r[3] for r in rows], n))


@lru_cache(maxsize=4)
def menu(results: Path = RESULTS) -> dict | None:
    """accuracy_menu.json as a dict, or None when it is missing or unreadable."""
    try:
        return json.loads((Path(results) / MENU_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def nearest_menu_entry(scene: Scene, results: Path = RESULTS) -> dict | None:
    """The tested setting closest to the scene in (log kn, log steps per collision, log R),
    with its measured deviation; None without a menu."""
    from drumlmp import physics

    m = menu(Path(results))
    if not m or not m.get("entries"):
        return None
    n_c = physics.collision_time(scene.contact.kn, scene.contact.gamma_n) / scene.numerics.dt

    def distance(e: dict) -> float:
        s = e.get("setting", {})
        try:
            return (math.log(scene.contact.kn / s["kn"]) ** 2
                    + math.log(n_c / s["steps_per_collision"]) ** 2
                    + math.log(scene.drum.radius / s["radius"]) ** 2)
        except (KeyError, TypeError, ValueError, ZeroDivisionError):
            return math.inf

    entries = [e for e in m["entries"] if e.get("study") in ("stiffness", "timestep", "size")]
    best = min(entries, key=distance, default=None)
    if best is None or not math.isfinite(distance(best)):
        return None
    return {**best, "distance": distance(best)}


def scene_accuracy(scene: Scene, results: Path = RESULTS) -> dict:
    """Steps per collision, e_n, its expected error and the nearest tested
    setting of ``scene`` (JSON-ready: unknown values are None, not NaN)."""
    from drumlmp import physics

    c = scene.contact
    n_c = physics.collision_time(c.kn, c.gamma_n) / scene.numerics.dt
    near = nearest_menu_entry(scene, Path(results))
    lo, hi = expected_en_error_range(n_c, Path(results))
    out = {
        "steps_per_collision": n_c,
        "e_n": physics.restitution(c.kn, c.gamma_n),
        "e_n_rel_error_expected": expected_en_error(n_c, Path(results)),
        "e_n_rel_error_min": lo,
        "e_n_rel_error_max": hi,
        "nearest_tested": None,
    }
    if near is not None:
        out["nearest_tested"] = {k: near.get(k) for k in ("label", "study", "setting",
                                                          "max_dev_sigma", "cost_ratio",
                                                          "distance")}
    m = menu(Path(results)) or {}
    if m.get("steady_time_tau") is not None:
        out["mini_steady_time_tau"] = m["steady_time_tau"]
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in out.items()}


def cohesive_rows(results: Path = RESULTS) -> list[dict]:
    """The softened cohesive rows of accuracy_cohesive.json ([] when missing/unreadable)."""
    try:
        data = json.loads((Path(results) / COHESIVE_JSON).read_text(encoding="utf-8"))
        rows = [r for r in data.get("rows", []) if isinstance(r, dict)
                and isinstance(r.get("kn"), (int, float)) and r["kn"] > 0]
    except (OSError, ValueError, AttributeError):
        return []
    return rows


def cohesive_softening(scene: Scene, results: Path = RESULTS) -> tuple[str | None, str | None]:
    """(info text, warning) for a cohesive scene's k_n: the nearest softened row (in log k_n)
    with its measured deviation and cost; a warning when k_n is softer than every validated
    row (or below the paper's 2e5 with no validated row at all). (None, None) for a
    cohesionless scene or the paper's stiffness."""
    kn = scene.contact.kn
    if scene.cohesion.A <= 0:
        return None, None
    rows = cohesive_rows(Path(results))
    validated = [r for r in rows if r.get("validated")]
    text = None
    if rows:
        near = min(rows, key=lambda r: abs(math.log(kn / r["kn"])))
        state = "validated" if near.get("validated") else "not validated"
        text = (f"nearest softened cohesive row k_n = {near['kn']:g} ({state}: largest "
                f"|z| {near.get('max_abs_z', float('nan')):.2f} over "
                f"{near.get('comparisons', 0)} comparisons, CPU x "
                f"{near.get('cpu_ratio', float('nan')):.2f} of k_n = 2e5; "
                "runs/results/accuracy_cohesive.json)")
    softest = min((r["kn"] for r in validated), default=None)
    warning = None
    if kn < 2e5 * 0.99 and (softest is None or kn < softest * 0.99):
        where = (f"the softest validated one is k_n = {softest:g}" if softest is not None
                 else "no softened row is validated yet")
        warning = (f"contact.kn = {kn:g} with cohesion is softer than any validated cohesive "
                   f"setting ({where}; runs/results/accuracy_cohesive.json): the overlap "
                   "under load approaches the well's width sigma")
    return text, warning


def _fmt_err(a: dict) -> str:
    """The e_n error range over impact phases, with its median."""
    lo, mid, hi = a["e_n_rel_error_min"], a["e_n_rel_error_expected"], a["e_n_rel_error_max"]
    if mid is None or lo is None or hi is None:
        return "untested (below the smallest measured N, or no contact_resolution.csv)"
    return f"{lo:+.2%} to {hi:+.2%} over impact phases (median {mid:+.2%})"


def info_rows(scene: Scene, results: Path = RESULTS) -> list[tuple[str, str]]:
    """Rows for ``drumlmp info``: (label, text)."""
    a = scene_accuracy(scene, Path(results))
    rows = [
        ("e_n error", f"{_fmt_err(a)} expected at "
                      f"{a['steps_per_collision']:.1f} steps per collision "
                      "(runs/results/contact_resolution.csv)"),
    ]
    near = a.get("nearest_tested")
    if near:
        dev = near.get("max_dev_sigma")
        if not isinstance(dev, (int, float)):
            text = "deviation not measured"
        elif dev == 0:
            text = "the reference setting of its study"
        else:
            text = f"observables within {dev:.1f} sigma of the study's reference"
        if near.get("distance", 0.0) > math.log(1.3) ** 2:
            text += "; but this scene's kn, steps per collision or R differ from it by > 30 %"
        rows.append(("nearest tested", f"{near['label']} ({near['study']} study): {text} "
                                       "(runs/results/accuracy_menu.json)"))
    softening, _ = cohesive_softening(scene, Path(results))
    if softening:
        rows.append(("cohesive k_n", softening))
    if scene.stages.stop_when_steady:
        rows.append(("equilibration", _steady_stop_text(scene, Path(results))))
    return rows


def _steady_stop_text(scene: Scene, results: Path) -> str:
    """When a stop_when_steady scene may end equilibration, and where the study's drums did."""
    from drumlmp.analysis.steady import STOP_MIN_CHECKS

    check = scene.stages.steady_check
    text = (f"ends when steady (checked every {check:g} tau, not before "
            f"{STOP_MIN_CHECKS * check:g} tau)")
    path = results / STEADY_JSON
    if path.exists():
        stops = [r["t_stop"] for r in json.loads(path.read_text()).get("rows", [])]
        if stops:
            text += (f"; the mini drum stopped at {min(stops):g}-{max(stops):g} tau "
                     "(runs/results/study_adaptive.json)")
    return text


__all__ = ["contact_rows", "contact_table", "expected_en_error", "expected_en_error_range", "menu",
           "nearest_menu_entry", "scene_accuracy", "info_rows",
           "cohesive_rows", "cohesive_softening"]
