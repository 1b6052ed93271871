"""Run a rendered deck through the lammps Python module, with progress and clear errors.

The deck is executed command by command in-process (exactly what ``lmp -in in.drum`` does),
so that each ``run`` knows its stage for the progress bar (step, simulated tau, ETA) and a
LAMMPS error names the stage and the deck line. ``np > 1`` re-launches the same runner under
the mpich wheel's ``mpirun``; rank 0 shows progress and writes the metadata.
"""

from __future__ import annotations

import contextlib
import math
import os
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from drumlmp import __version__, rundir
from drumlmp.deck import CHUNKED_RUN, DeckCommand, parse_deck
from drumlmp.equilibration import run_chunks
from drumlmp.errors import DrumlmpError, LammpsRunError
from drumlmp.lammps_env import child_env, import_lammps, mpirun_path
from drumlmp.render import ensure_plugin_for, render
from drumlmp.rundir import DECK, RUN_FILES, ResumeInfo, RunMeta
from drumlmp.scene import Scene, load_scene

METADATA = rundir.META


@dataclass
class RunResult:
    """What a finished run left behind."""

    run_dir: Path
    wall_time: float
    steps: int
    metadata: dict = field(default_factory=dict)


def progress_bar(total: int):
    """The tqdm bar of a run: stage, percentage, steps, elapsed < ETA, simulated time."""
    from tqdm import tqdm

    return tqdm(total=total, unit="step", unit_scale=True, dynamic_ncols=True,
                file=sys.stderr, smoothing=0.1,
                bar_format="{desc} {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} "
                           "steps [{elapsed}<{remaining}, {rate_fmt}]{postfix}")


def show_progress(bar, stage: str, done: int, dt: float) -> None:
    """Move ``bar`` to ``done`` steps of ``stage`` (simulated time = done * dt)."""
    if bar is None:
        return
    bar.n = min(done, bar.total)
    bar.set_description_str(f"{stage:>11}", refresh=False)
    bar.set_postfix_str(f"t = {done * dt:.2f} tau", refresh=False)
    bar.refresh()


def progress_line(stage: str, done: int, total: int, dt: float, elapsed: float) -> str:
    """One line of progress for logs that are not a terminal (Slurm job files, nohup)."""
    frac = done / total if total else 1.0
    eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("nan")

    def hms(seconds: float) -> str:
        if not math.isfinite(seconds):
            return "?"
        s = int(round(seconds))
        return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"

    return (f"drumlmp: {stage:>11} {100 * frac:5.1f}%  step {done}/{total}  "
            f"t = {done * dt:.2f} tau  elapsed {hms(elapsed)}  ETA {hms(eta)}")


PROGRESS_LINE_SECONDS = 60.0  # DRUMLMP_PROGRESS_SECONDS overrides (tests)


def progress_seconds() -> float:
    """The interval of plain progress lines: DRUMLMP_PROGRESS_SECONDS (a positive number of
    seconds), else PROGRESS_LINE_SECONDS. Checked before a run writes anything."""
    text = os.environ.get("DRUMLMP_PROGRESS_SECONDS")
    if text is None:
        return PROGRESS_LINE_SECONDS
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise DrumlmpError(f"DRUMLMP_PROGRESS_SECONDS = {rundir.one_line(text)!r}: expected a "
                           "positive number of seconds")
    return value


class Progress:
    """Progress of a run fed from a polling thread that reads LAMMPS's current step.

    ``mode`` "bar": a tqdm bar (a terminal); "lines": a plain line every
    PROGRESS_LINE_SECONDS and at each stage (a log file); None: silent.
    """

    def __init__(self, lmp, total_steps: int, dt: float, mode: str | None):
        self.lmp, self.total, self.dt = lmp, total_steps, dt
        self.mode = mode if total_steps > 0 else None
        self.enabled = self.mode is not None
        self.done_before = 0  # steps of finished runs
        self.run_start_step = 0
        self.stage = ""
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.bar = None
        self.started = time.time()
        self.every = progress_seconds()

    def __enter__(self) -> Progress:
        if self.enabled:
            if self.mode == "bar":
                self.bar = progress_bar(self.total)
            self.started = time.time()
            self._thread = threading.Thread(target=self._poll, daemon=True)
            self._thread.start()
        return self

    def start_run(self, stage: str, steps: int) -> None:
        self.stage = stage
        self.run_start_step = self._step()
        if self.mode == "lines":
            self._line(self.done_before)

    def end_run(self, steps: int) -> None:
        self.done_before += steps
        self._update(self.done_before)

    def drop(self, steps: int) -> None:
        """Take ``steps`` that will not run off the total (an equilibration ended early)."""
        self.total -= steps
        if self.bar is not None:
            self.bar.total = self.total

    def write(self, line: str) -> None:
        """Print one line above the bar (or alone when there is none)."""
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def _step(self) -> int:
        return int(self.lmp.extract_global("ntimestep"))

    def _line(self, done: int) -> None:
        print(progress_line(self.stage, min(done, self.total), self.total, self.dt,
                            time.time() - self.started), file=sys.stderr, flush=True)

    def _update(self, done: int) -> None:
        show_progress(self.bar, self.stage, done, self.dt)

    def _poll(self) -> None:
        interval = 0.5 if self.mode == "bar" else max(self.every, 0.05)
        while not self._stop.wait(interval):
            try:
                done = self.done_before + max(0, self._step() - self.run_start_step)
                if self.mode == "bar":
                    self._update(done)
                else:
                    self._line(done)
            except Exception:  # the instance may be closing; progress is cosmetic
                return

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)
        if self.bar is not None:
            self.bar.close()
        elif self.mode == "lines" and exc[0] is None:
            self.stage = "done"
            self._line(self.total)


def progress_mode(progress: bool | str) -> str | None:
    """True: a bar on a terminal, plain lines otherwise; or "bar"/"lines" as asked."""
    if progress in ("bar", "lines"):
        return progress
    if not progress:
        return None
    return "bar" if sys.stderr.isatty() else "lines"


@contextlib.contextmanager
def working_directory(path: Path):
    """Run the block with ``path`` as the current directory (LAMMPS opens files relative to it)."""
    old = Path.cwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def _plugin_version_or_none(scene: Scene) -> str | None:
    if not scene.cohesive:
        return None
    from drumlmp.plugin import plugin_version

    return plugin_version()


def execute_deck(run_dir: Path, *, progress: bool | str = True, dt: float | None = None,
                 deck: str = DECK) -> RunResult:
    """Run ``run_dir/in.drum`` in this process (one MPI rank, or one of many under mpirun).

    ``progress``: see :func:`progress_mode` (rank 0 only).

    ``deck="in.resume"`` continues a killed run (see drumlmp.resume); it logs by itself
    (``log log.lammps append``).
    """
    run_dir = Path(run_dir).absolute()
    progress_seconds()  # a bad DRUMLMP_PROGRESS_SECONDS fails here, before run.json says running
    scene = load_scene(run_dir / rundir.SCENE)
    ensure_plugin_for(scene)
    commands = parse_deck(rundir.read_deck(run_dir / deck))
    resuming = deck != DECK
    total_steps = sum(c.run_steps for c in commands)
    lammps = import_lammps()
    started = time.time()
    meta: dict = {
        "drumlmp_version": __version__,
        "lammps_wheel": lammps_wheel(),
        "plugin_version": _plugin_version_or_none(scene),
        "command_line": sys.argv,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "slurm_job_id": (f"{os.environ['SLURM_ARRAY_JOB_ID']}_{os.environ['SLURM_ARRAY_TASK_ID']}"
                         if "SLURM_ARRAY_TASK_ID" in os.environ
                         else os.environ.get("SLURM_JOB_ID")),
        "start_time": datetime.now(UTC).isoformat(timespec="seconds"),
        "status": "running",
        "total_steps": total_steps,
    }
    # a directory that was resumed (from a checkpoint, or from scratch when none was readable)
    # says so, and its steps and wall time cover the whole run, not only this segment
    resumed = ResumeInfo.load_if_exists(run_dir)
    if resumed is not None:
        meta["resumed"] = resumed.to_dict()
    with working_directory(run_dir):
        log = "none" if resuming else rundir.LOG
        lmp = lammps.lammps(cmdargs=["-nocite", "-log", log, "-screen", "none"])
        try:
            rank = int(lmp.extract_setting("world_rank"))
            nprocs = int(lmp.extract_setting("world_size"))
            meta.update(lammps_version=lmp.version(), mpi_ranks=nprocs)
            if rank == 0:
                RunMeta.from_dict(meta).save(run_dir)
            steps_run = 0  # fewer than total_steps when equilibration stopped when steady
            with Progress(lmp, total_steps, dt or scene.numerics.dt,
                          progress_mode(progress) if rank == 0 else None) as bar:
                for cmd in commands:
                    if cmd.run_steps:
                        bar.start_run(cmd.stage, cmd.run_steps)

                    def execute(text: str, cmd: DeckCommand = cmd) -> None:
                        try:
                            lmp.command(text)
                        except Exception as exc:  # the lammps module raises plain Exception
                            message = " ".join(str(exc).split())
                            raise LammpsRunError(
                                f"LAMMPS error in stage '{cmd.stage}' at {deck} line "
                                f"{cmd.line} ({cmd.text.split()[0]}): {message}") from None

                    ran = cmd.run_steps
                    if (scene.stages.stop_when_steady and cmd.stage == "equilibrate"
                            and CHUNKED_RUN.match(cmd.text)):
                        ran = run_chunks(lmp, cmd.text, run_dir, rank == 0, execute,
                                         bar.write if bar.enabled else None)
                        bar.drop(cmd.run_steps - ran)  # the steps equilibration did not need
                    else:
                        execute(cmd.text)
                    steps_run += ran
                    if ran:
                        bar.end_run(ran)
        except LammpsRunError as exc:
            if rank == 0:
                meta.update(status="failed", error=str(exc), **_times(started))
                RunMeta.from_dict(meta).save(run_dir)
            raise
        finally:
            lmp.close()
    meta.update(status="done", total_steps=steps_run, **_times(started))
    if resumed is not None:  # the settle stage, the rotation up to the checkpoint, this segment
        from drumlmp.physics import steps

        before = steps(scene, scene.fill.settle_time) + resumed.step if resumed.checkpoint else 0
        meta.update(segment_steps=steps_run, segment_wall_time=meta["wall_time"],
                    total_steps=before + steps_run,
                    wall_time=round(resumed.wall_time_before + meta["wall_time"], 3))
    if rank == 0 and resuming:
        from drumlmp.resume import finish

        finish(run_dir)
    if rank == 0:
        RunMeta.from_dict(meta).save(run_dir)
    # the summary line's rate: this segment's steps over this segment's time
    return RunResult(run_dir, meta.get("segment_wall_time", meta["wall_time"]), steps_run, meta)


def _times(started: float) -> dict:
    return {"end_time": datetime.now(UTC).isoformat(timespec="seconds"),
            "wall_time": round(time.time() - started, 3)}


def lammps_wheel() -> str:
    """The lammps wheel's version, for run.json."""
    from drumlmp.plugin_path import lammps_wheel_version

    return lammps_wheel_version()


def _relay(stream, out, keep: int = 8192) -> str:
    """Copy a child's stderr to ``out`` as it comes (the rank-0 progress bar redraws with
    carriage returns, not newlines) and return its last ``keep`` characters."""
    tail = ""
    while chunk := os.read(stream.fileno(), 4096):
        text = chunk.decode(errors="replace")
        if out is not None:
            out.write(text)
            out.flush()
        tail = (tail + text)[-keep:]
    return tail


def run_mpi(run_dir: Path, np: int, *, progress: bool = True, deck: str = DECK) -> RunResult:
    """Run under the mpich wheel's mpirun with ``np`` ranks."""
    cmd = [str(mpirun_path()), "-np", str(np), sys.executable, "-m", "drumlmp.runner",
           str(run_dir), "--deck", deck]
    if not progress:
        cmd.append("--no-progress")
    elif not sys.stderr.isatty():  # the workers' stderr is our pipe: say what we are
        cmd.append("--progress-lines")
    proc = subprocess.Popen(cmd, env=child_env(), stderr=subprocess.PIPE)
    tail = _relay(proc.stderr, sys.stderr if progress else None)
    if proc.wait() != 0:
        lines = [ln for ln in tail.replace("\r", "\n").splitlines() if ln.strip()]
        message = next((ln for ln in reversed(lines) if ln.startswith("drumlmp: ")),
                       lines[-1] if lines else f"exit code {proc.returncode}")
        raise LammpsRunError(f"mpirun -np {np} failed: {message.removeprefix('drumlmp: ')}")
    return finished_result(run_dir)


def finished_result(run_dir: Path | str) -> RunResult:
    """The RunResult of a run directory from its run.json."""
    meta = RunMeta.load(run_dir)
    segment = meta.extra  # after a resume: the last segment's own steps and wall time
    steps = segment.get("segment_steps", meta.total_steps)
    wall = segment.get("segment_wall_time", meta.wall_time)
    return RunResult(Path(run_dir), float(wall or 0.0) if isinstance(wall, (int, float)) else
                     0.0, steps if isinstance(steps, int) else meta.total_steps, meta.to_dict())


def check_damaged(target: Scene | str | Path) -> None:
    """Refuse a run directory that lost one of its rendered files (in.drum, ...): it is
    damaged, not a scene to render afresh elsewhere."""
    if not isinstance(target, (str, Path)):
        return
    missing = rundir.damaged_run_dir(target)
    if missing:
        raise DrumlmpError(f"run directory {rundir.one_line(str(target))}: damaged (missing "
                           f"{', '.join(missing)}); not run: render it again, or remove it")


def check_state_files(run_dir: Path) -> None:
    """Read every state file of ``run_dir`` through its typed record (and its scene) before the
    run takes the lock or writes anything: a damaged one is refused, naming it."""
    rundir.refuse_links(run_dir)
    load_scene(run_dir / rundir.SCENE)
    rundir.DrumInfo.load(run_dir)
    RunMeta.load_if_exists(run_dir)
    ResumeInfo.load_if_exists(run_dir)
    rundir.SteadyStop.load_if_exists(run_dir)


def existing_run_dir(scene: Scene | str | Path, out_dir: Path | str | None) -> Path | None:
    """``scene`` itself when it names a complete run directory (then no -o), else None."""
    check_damaged(scene)
    if not (isinstance(scene, (str, Path)) and rundir.is_run_dir(scene)):
        return None
    run_dir = Path(scene)
    if out_dir is not None:
        raise DrumlmpError(f"{rundir.one_line(str(scene))} is a run directory already: drop -o "
                           "(it runs where it is)")
    missing = [f for f in RUN_FILES if not (run_dir / f).exists()]
    if missing:
        raise DrumlmpError(f"run directory {run_dir}: missing {', '.join(missing)}")
    check_state_files(run_dir)
    return run_dir


def check_np(np: int) -> None:
    """Refuse an MPI rank count below 1 (or not a whole number)."""
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise DrumlmpError(f"--np {np}: the number of MPI ranks must be at least 1")


def run(scene: Scene | str | Path, out_dir: Path | str | None = None, *, np: int = 1,
        progress: bool = True, overwrite: bool = False, resume: bool = False) -> RunResult:
    """Render ``scene`` into a run directory (unless it is one already) and run it.

    ``scene`` may be a :class:`Scene`, a preset name or TOML path, or an existing run
    directory holding ``in.drum`` (then it is run as it is). ``resume`` continues a run
    directory from its last checkpoint. The run directory is held by this process from
    before the first file it changes until the end (:func:`drumlmp.rundir.hold`); another
    process already holding it makes this one stop with one line, changing nothing.
    """
    check_np(np)
    progress_seconds()
    run_dir = existing_run_dir(scene, out_dir)
    if resume and run_dir is None:
        where = rundir.one_line(str(scene)) if isinstance(scene, (str, Path)) else "a scene"
        raise DrumlmpError(f"--resume needs a run directory (holding {DECK}); {where} is not "
                           "one")
    if run_dir is None:
        resolved = scene if isinstance(scene, Scene) else load_scene(scene)
        ensure_plugin_for(resolved)  # fail before writing anything when it cannot be built
        run_dir = render(resolved, out_dir, overwrite=overwrite)
    with rundir.hold(run_dir):
        deck = DECK
        if resume:
            from drumlmp.resume import prepare

            deck = prepare(run_dir)
            if not deck:  # finished already
                return finished_result(run_dir)
        if np == 1:
            return execute_deck(run_dir, progress=progress, deck=deck)
        return run_mpi(run_dir, np, progress=progress, deck=deck)


def _worker(argv: list[str]) -> int:
    """Entry point of each MPI rank: ``python -m drumlmp.runner RUNDIR [--deck DECK]
    [--no-progress | --progress-lines]`` (default: a bar, relayed to the parent's terminal)."""
    run_dir = Path(argv[0])
    deck = argv[argv.index("--deck") + 1] if "--deck" in argv else DECK
    progress: bool | str = ("lines" if "--progress-lines" in argv
                            else "--no-progress" not in argv and "bar")
    try:
        execute_deck(run_dir, progress=progress, deck=deck)
    except DrumlmpError as exc:
        # every rank raises the same LAMMPS error: one of them says it (PMI_RANK: MPICH)
        if os.environ.get("PMI_RANK", "0") == "0":
            print(f"drumlmp: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(_worker(sys.argv[1:]))
