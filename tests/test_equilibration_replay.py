"""The online steady-state rule replayed on the committed equilibration series.

Every paper-R24 run (runs/results/paper_runs/*/) keeps the series its steady-state watch
recorded (equilibrate.steady.csv, one row per 0.5 tau check) up to where equilibration ended,
and the decision (equilibrate.steady.json). Replaying the rule of today on those series, at the
steps where it may stop (multiples of align_steps), must give the stop steps written below,
hard-coded from the committed records, not from the decision function itself. Which rule
ended each run: the records of four A' = 0.0338 runs hold no regime (the older, ungated
detector ended them); every other record holds the regime of its window (the gated detector).

A change to the decision (its window, the regime rule, the detector's thresholds) moves these
steps. Checked: the online regime judged on the whole series instead of [t_steady, now] fails
test_the_gated_records_are_reproduced for 12 of its 23 runs (and the ungated Fr = 1e-2 stop).
Not caught here: a minimum of 32 checks instead of 64 (no committed run became steady before
45 tau).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from drumlmp import equilibration as eq
from drumlmp.analysis.regime import classify
from drumlmp.analysis.steady import detect_steady

pytestmark = [pytest.mark.unit, pytest.mark.validation]

PAPER_RUNS = Path(__file__).resolve().parents[1] / "runs" / "results" / "paper_runs"

# stopped by the gated detector at the recorded step, and today's rule stops there too
REPRODUCED = {
    "seed1-A0-omega0.020412-e02004716f": 200000,
    "seed1-A0-omega0.02582-db2cc885be": 280000,
    "seed1-A0-omega0.032275-edc4e62924": 260000,
    "seed1-A0-omega0.040825-e59b067c6c": 260000,
    "seed1-A0.016901-omega0.020412-fe97e985c8": 200000,
    "seed1-A0.016901-omega0.02582-a3ef50eff6": 260000,
    "seed1-A0.016901-omega0.032275-302b9aadaa": 240000,
    "seed1-A0.016901-omega0.040825-dfb0592f6f": 260000,
    "seed1-A0.033803-omega0.02582-e2a54d532d": 240000,
    "seed1-A0.033803-omega0.040825-e2e37886a7": 260000,
    "seed2-A0-omega0.012162-f4b9e781c2": 220000,
    "seed2-A0-omega0.020412-2ba9766589": 240000,
    "seed2-A0-omega0.02582-e50046af16": 220000,
    "seed2-A0-omega0.040825-1e9ccc42f7": 260000,
    "seed2-A0.016901-omega0.020412-636472e033": 180000,
    "seed2-A0.016901-omega0.02582-f43b282eaa": 180000,
    "seed2-A0.016901-omega0.032275-684945e040": 320000,
    "seed2-A0.016901-omega0.040825-27b46a82eb": 200000,
    "seed2-A0.033803-omega0.02582-fcf37809e6": 320000,
    "seed2-A0.033803-omega0.032275-29ee07ac27": 300000,
    "seed2-A0.033803-omega0.040825-79f648da71": 320000,
    "seed3-b31f30a36b": 280000,
    "width10-e7d689ff5d": 240000,
}
# stopped by the gated detector before the uncertain verdict existed: at the recorded step the
# window [t_steady, stop] swings by 3.3-3.7 (in part the tail of the relaxation from the tilted
# start; seed2-A0.033803 at Fr = 1e-2 surges on a 35 tau cycle): today's rule goes on past it
HELD_BY_THE_MARGINS = {
    "dt0.0001-44e0f52e02": 500000,
    "seed2-A0.033803-omega0.020412-c2375d87ba": 200000,
    "seed4-6ebb89da4e": 220000,
}
# ran to the cap (80 tau) under the gated detector; today's rule does not stop them either
CAPPED = ("base-a8e17b3162", "seed1-A0-omega0.0060811-cd0dea7b52",
          "seed1-A0-omega0.012162-6cdf31ec3a", "seed1-A0.016901-omega0.0060811-7da37965db",
          "seed1-A0.016901-omega0.012162-a183056261", "seed2-A0-omega0.032275-b59137bb58")
# ended by the older, ungated detector (no regime in the record): (recorded step, today's stop)
UNGATED = {
    "seed1-A0.033803-omega0.0060811-97f3c808ef": (180000, None),  # Fr = 8.9e-4, stick-slip
    "seed1-A0.033803-omega0.012162-f0dc5b586e": (240000, None),  # Fr = 3.6e-3, intermittent
    "seed1-A0.033803-omega0.020412-f89597835f": (240000, 240000),  # Fr = 1e-2
    "seed1-A0.033803-omega0.032275-570a3b2e73": (240000, 240000),  # Fr = 2.5e-2
}


def load(run: str) -> tuple[dict, np.ndarray, dict, dict]:
    """(stop record, steps, {series: (t, y)}, flow) of a committed run."""
    d = PAPER_RUNS / run
    stop = json.loads((d / "equilibrate.steady.json").read_text())
    summary = json.loads((d / "summary.json").read_text())
    with open(d / "equilibrate.steady.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    steps = np.array([int(r["step"]) for r in rows])
    t = np.array([float(r["time"]) for r in rows])
    series = {k: (t, np.array([float(r[k]) for r in rows])) for k in eq.SERIES}
    flow = {"n_grains": summary["n_grains"], "omega": summary["omega"],
            "radius": summary["radius"]}
    return stop, steps, series, flow


def replay(steps: np.ndarray, series: dict, align: int, flow: dict | None) -> int | None:
    """The first step (a multiple of ``align``) at which the online rule stops, or None."""
    for i in np.flatnonzero(steps % align == 0):
        part = {k: (t[: i + 1], y[: i + 1]) for k, (t, y) in series.items()}
        if eq.steady_decision(part, flow) is not None:
            return int(steps[i])
    return None


def test_every_committed_run_is_in_one_list():
    runs = sorted(p.name for p in PAPER_RUNS.iterdir() if (p / "equilibrate.steady.csv").exists())
    listed = [*REPRODUCED, *HELD_BY_THE_MARGINS, *CAPPED, *UNGATED]
    assert sorted(listed) == runs and len(runs) == 36


@pytest.mark.parametrize("run", sorted(REPRODUCED))
def test_the_gated_records_are_reproduced(run):
    stop, steps, series, flow = load(run)
    assert stop["stopped_by"] == "steady-state detector" and "regime" in stop
    assert stop["step"] == REPRODUCED[run]
    assert replay(steps, series, stop["align_steps"], flow) == REPRODUCED[run]


@pytest.mark.parametrize("run", sorted(HELD_BY_THE_MARGINS))
def test_an_uncertain_window_is_not_called_steady(run):
    """The recorded stop: the detector is steady there and its window's regime was
    continuous by the thresholds alone, uncertain with the margins; today's rule does not
    stop by then (the record's series ends there)."""
    stop, steps, series, flow = load(run)
    assert stop["step"] == HELD_BY_THE_MARGINS[run]
    assert stop["regime"]["regime"] == "continuous"
    assert replay(steps, series, stop["align_steps"], flow) is None
    res = detect_steady(series)
    t, ke = series["kinetic_energy"]
    window = t >= res["t_steady"]
    reg = classify(t[window], ke[window], **flow)
    assert res["steady"] and reg.central == "continuous" and reg.regime == "uncertain"


@pytest.mark.parametrize("run", CAPPED)
def test_the_capped_runs_are_not_stopped(run):
    stop, steps, series, flow = load(run)
    assert stop["stopped_by"].startswith("cap") and stop["step"] == stop["max_steps"]
    assert replay(steps, series, stop["align_steps"], flow) is None


@pytest.mark.parametrize("run", sorted(UNGATED))
def test_the_ungated_stops(run):
    """The record holds no regime, and the detector without the regime stops exactly there;
    today's rule does not stop the avalanching beds at Fr = 8.9e-4 and 3.6e-3, and stops
    the Fr = 1e-2 and 2.5e-2 ones at the same steps."""
    recorded, today = UNGATED[run]
    stop, steps, series, flow = load(run)
    assert stop["stopped_by"] == "steady-state detector" and "regime" not in stop
    assert stop["step"] == recorded
    assert replay(steps, series, stop["align_steps"], None) == recorded
    assert replay(steps, series, stop["align_steps"], flow) == today
