"""End equilibration when the drum is steady (scene field ``stages.stop_when_steady``).

``stages.equilibrate`` is then a cap, not a length. The deck's equilibrate stage reads
``run N pre no every M NULL``: N steps at most, as chunks of M steps (``stages.steady_check``)
with nothing done between them. ``drumlmp run`` executes those chunks one by one; after each
it measures the bed (overall surface angle and flowing-layer thickness of that instant, in the
lab frame, and the grains' kinetic energy in the drum frame) and appends them to
``equilibrate.steady.csv``.
Once :func:`drumlmp.analysis.steady.detect_steady` finds all three series steady (the same
detector and the same series as the post-hoc study in benchmarks/study_sampling.py), and the
step is a multiple of the output intervals (so production frames and averages start on their
grid), the stage ends there: ``equilibrate.steady.json`` records the decision, in.drum's line
becomes ``run S pre no every M NULL`` and drum.json's production steps move to S.

Why chunks in the deck too: every ``run`` boundary re-initialises LAMMPS's output and timing,
which changes the trajectory at the last bit and the chaotic flow grows that to O(d). A
chunked ``run ... pre no every M NULL`` is exactly the sequence the runner executes (LAMMPS's
run.cpp: full set-up before the first chunk, none after), so plain ``lmp -in in.drum`` of the
rewritten deck reproduces the run bit for bit (tests/test_equilibration.py).

The detector needs ``MIN_SAMPLES`` samples before it may stop, so the earliest stop is at
MIN_SAMPLES * steady_check (32 tau by default); a series that stays unsteady runs to the cap.
Why 64: the detector's reference is the second half of the series, and with 32 samples
(its own minimum: windows of 8) the online rule replayed on the 15 long runs of the accuracy
studies stopped the R = 10 d, Omega = 0.01 drum at 16.5 tau, which its full 60 tau series
shows still drifting (delta_theta of the next 20 tau 3.3 sigma off the [30, 60] tau mean);
64 samples move only the stops that came before 32 tau (benchmarks/study_adaptive.py).
Under MPI every rank gathers the same global arrays and takes the same decision; rank 0
writes the files.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis import steady as analysis_steady
from drumlmp.analysis.instant import bed_observables, drum_frame_kinetic_energy
from drumlmp.analysis.steady import STOP_MIN_CHECKS as MIN_SAMPLES
from drumlmp.deck import CHUNKED_RUN, set_chunked_run
from drumlmp.jsonfiles import write_text_atomic

SERIES_FILE = rundir.STEADY_SERIES
STOP_FILE = rundir.STEADY_STOP
SERIES = ("overall_angle", "flowing_layer_thickness", "kinetic_energy")
COLUMNS = ("step", "time", *SERIES)


# --- the decision (the bed's observables are measured by drumlmp.analysis.instant) -----------

def steady_decision(series: dict[str, tuple[np.ndarray, np.ndarray]],
                    flow: dict | None = None) -> dict | None:
    """The online rule's verdict (:func:`drumlmp.analysis.steady.steady_decision` with
    MIN_SAMPLES): a dict when the run may stop, else None."""
    return analysis_steady.steady_decision(series, flow, min_samples=MIN_SAMPLES)


flow_of = analysis_steady.flow_of
last_regime = analysis_steady.last_regime


# --- the run-time side ------------------------------------------------------------------------

@dataclass
class SteadyWatch:
    """Measures the bed between equilibrate chunks and decides when to stop.

    ``plan``: drum.json's ``equilibrate`` entry (check_steps, align_steps, max_steps).
    """

    run_dir: Path
    info: dict  # drum.json
    writer: bool  # rank 0
    rows: list[dict] = field(default_factory=list)

    @classmethod
    def open(cls, run_dir: Path, info: dict, writer: bool, step: int) -> SteadyWatch:
        """Start or continue (after a resume from ``step``) the series of ``run_dir``."""
        watch = cls(Path(run_dir), info, writer)
        path = watch.run_dir / SERIES_FILE
        if path.exists():
            with open(path, newline="") as fh:
                for row in csv.DictReader(fh):
                    try:
                        values = {k: float(row[k]) for k in COLUMNS}
                    except (KeyError, TypeError, ValueError):
                        break  # a row cut by a kill
                    if values["step"] <= step:
                        watch.rows.append(values)
        if writer:
            watch._write_all()
        return watch

    @property
    def plan(self) -> dict:
        return self.info["equilibrate"]

    def series(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        t = np.array([r["time"] for r in self.rows])
        return {k: (t, np.array([r[k] for r in self.rows])) for k in SERIES}

    def sample(self, lmp) -> dict:
        """Measure the bed now (collective under MPI: every rank gathers every grain)."""
        step = int(lmp.extract_global("ntimestep"))
        types = np.array(lmp.gather_atoms("type", 0, 1))
        x = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
        v = np.array(lmp.gather_atoms("v", 1, 3)).reshape(-1, 3)
        radius = np.array(lmp.gather_atoms("radius", 1, 1))
        mass = np.array(lmp.gather_atoms("rmass", 1, 1))
        grains = types == 1
        info = self.info
        t = step * float(info["dt"])
        obs = bed_observables(x[grains, 0], x[grains, 1], v[grains, 0], v[grains, 1],
                              2.0 * radius[grains], t, radius=float(info["radius"]),
                              width=float(info["width"]), omega=float(info["omega"]),
                              drum_frame=info["frame"] == "drum",
                              A=float(info.get("cohesion_A", 0.0)),
                              sigma=float(info.get("cohesion_sigma", 0.01)))
        # the drum-frame energy, as the analysis measures it: under a rotating wall the
        # velocities are lab values, whose solid-body part would make a bed at rest in the
        # drum look like a flowing one (and stop an intermittent bed as "steady")
        ke = drum_frame_kinetic_energy(x[grains, 0], x[grains, 1], v[grains, 0], v[grains, 1],
                                       v[grains, 2], mass[grains], float(info["omega"]),
                                       info["frame"])
        row = {"step": float(step), "time": t, **obs, "kinetic_energy": ke}
        self.rows = [r for r in self.rows if r["step"] < step] + [row]
        if self.writer:
            self._append(row)
        return row

    def decide(self, step: int) -> dict | None:
        """The detector's verdict when the run may stop at ``step`` (on the output grid)."""
        if step % int(self.plan["align_steps"]):
            return None
        return steady_decision(self.series(), flow_of(self.info))

    def _write_all(self) -> None:
        text = io.StringIO(newline="")
        out = csv.DictWriter(text, COLUMNS)
        out.writeheader()
        for r in self.rows:
            out.writerow(_csv_row(r))
        # a new temporary file of its own, renamed into place: never through a link (a fixed
        # NAME.tmp opened for writing would follow one put there)
        write_text_atomic(self.run_dir / SERIES_FILE, text.getvalue())

    def _append(self, row: dict) -> None:
        with open(self.run_dir / SERIES_FILE, "a", newline="") as fh:
            csv.DictWriter(fh, COLUMNS).writerow(_csv_row(row))


def _csv_row(r: dict) -> dict:
    return {k: (int(r[k]) if k == "step" else repr(float(r[k]))) for k in COLUMNS}


def record_stop(run_dir: Path, info: dict, step: int, verdict: dict | None,
                regime: dict | None = None) -> dict:
    """Write the decision, rewrite in.drum's chunked run line and drum.json's production
    steps (rank 0, before production starts). ``verdict`` None: ran to the cap."""
    run_dir = Path(run_dir)
    plan = info["equilibrate"]
    dt = float(info["dt"])
    stop = {
        "stopped_by": "steady-state detector" if verdict else "cap (stages.equilibrate)",
        "step": step, "time": step * dt,
        "max_steps": int(plan["max_steps"]), "max_time": int(plan["max_steps"]) * dt,
        "check_steps": int(plan["check_steps"]), "align_steps": int(plan["align_steps"]),
        "min_samples": MIN_SAMPLES,
    }
    if verdict and "regime" in verdict:
        stop["regime"] = verdict["regime"]
    elif regime is not None:
        stop["regime"] = regime
    if verdict:
        stop.update(t_steady=verdict["t_steady"], limiting=verdict["limiting"],
                    series={name: {"t_steady": s["t_steady"], "mean": s["mean_window"],
                                   "standard_error": s["se_window"], "drift_z": s["drift_z"]}
                            for name, s in verdict["series"].items()})
    rundir.SteadyStop.write(run_dir, stop)  # checked, then written whole
    # in.drum: the chunked line with the steps actually run, and why
    deck = run_dir / rundir.DECK
    why = (f"steady after t = {verdict['t_steady']:g} tau ({verdict['limiting']} last)"
           if verdict else "not steady")
    text = set_chunked_run(rundir.read_deck(deck), step,
                           f"drumlmp run stopped equilibration at step {step} "
                           f"(t = {step * dt:g} tau): {why}; see {STOP_FILE}")
    write_text_atomic(deck, text, encoding="ascii")
    production = int(info["production_end_step"]) - int(info["production_start_step"])
    info.update(production_start_step=step, production_end_step=step + production)
    info["equilibrate"] = {**plan, "stopped_at_step": step}
    rundir.DrumInfo.write(run_dir, info)
    return stop


def load_stop(run_dir: Path) -> dict | None:
    """The recorded decision of a run (read through :class:`drumlmp.rundir.SteadyStop`), or
    None when equilibration has not ended yet."""
    stop = rundir.SteadyStop.load_if_exists(run_dir)
    return stop.to_dict() if stop is not None else None


def run_chunks(lmp, text: str, run_dir: Path, writer: bool, command=None, report=None) -> int:
    """Execute ``run N pre no every M NULL`` (the equilibrate stage) chunk by chunk with the
    steady-state watch. Returns the steps run. Chunk ends lie on multiples of M (also after a
    resume from a step that is not one). ``command``: how to issue a LAMMPS command (default
    ``lmp.command``; the runner's adds the deck line to errors); ``report``: called with one
    line saying where and why the stage ended."""
    command = command or lmp.command
    m = CHUNKED_RUN.match(text.strip())
    if m is None:
        raise ValueError(f"not a chunked run command: {text!r}")
    total, every = int(m.group(1)), int(m.group(2))
    info = rundir.read_json(Path(run_dir) / rundir.INFO)
    start = int(lmp.extract_global("ntimestep"))
    end = start + total
    watch = SteadyWatch.open(run_dir, info, writer, start)
    step, first, verdict = start, True, None
    if start > 0 and start % every == 0 and not any(r["step"] == start for r in watch.rows):
        # resumed from a checkpoint written by a chunk's last step before its check was
        # recorded (killed in between): the restart holds that very state, so check it now
        watch.sample(lmp)
        verdict = watch.decide(start)
    while step < end and not verdict:
        n = min(every - step % every, end - step)
        command(f"run {n} post no" if first else f"run {n} pre no post no")
        first = False
        step += n
        if step % every == 0:
            watch.sample(lmp)
            verdict = watch.decide(step)
            if verdict:
                break
    if writer:
        regime = None
        if not verdict and len(watch.rows) >= 2:
            regime = last_regime(watch.series(), flow_of(info))
        stop = record_stop(run_dir, info, step, verdict, regime)
        if report is not None:
            why = (f"steady since t = {stop['t_steady']:g} tau, {stop['limiting']} last"
                   if verdict else "not steady by the cap")
            if not verdict and regime is not None and regime["regime"] != "continuous":
                why += f"; the bed's flow is {regime['regime']}, not continuous"
            report(f"equilibrate: ended at t = {stop['time']:g} tau of at most "
                   f"{stop['max_time']:g} ({why}); see {STOP_FILE}")
    return step - start
