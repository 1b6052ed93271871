"""Resume a killed run from its newest valid checkpoint.

``prepare(run_dir)`` (one process, before any MPI launch) finds the checkpoint
(``checkpoint.a.restart`` / ``checkpoint.b.restart``, the one with the larger step that LAMMPS
can read), truncates the outputs to what was written before that step (dump frames with
step < S, average blocks with step <= S, thermo rows of the rotation stages with step < S and
the equilibrate stage's closing row when S is where it ends), and renders ``in.resume``:
``read_restart``, the same settings, fixes and pair coefficients, dumps/averages appended, and
runs of exactly the remaining steps of each stage.
"""

from __future__ import annotations

import re
import sys
from datetime import datetime
from pathlib import Path

from drumlmp import rundir
from drumlmp.errors import DrumlmpError
from drumlmp.jsonfiles import write_text_atomic
from drumlmp.rundir import CHECKPOINTS, RESUME_DECK, ResumeInfo, RunMeta


def checkpoint_step(path: Path) -> int | None:
    """Timestep stored in a restart file, or None when LAMMPS cannot read it."""
    from drumlmp.lammps_env import open_lammps

    lmp = open_lammps()
    try:
        lmp.command(f"read_restart {path}")
        return int(lmp.extract_global("ntimestep"))
    except Exception:
        return None
    finally:
        lmp.close()


def newest_checkpoint(run_dir: Path) -> tuple[str, int] | None:
    """(file name, step) of the readable checkpoint with the larger step, or None."""
    found = []
    for name in CHECKPOINTS:
        path = run_dir / name
        if path.exists() and path.stat().st_size > 0:
            step = checkpoint_step(path)
            if step is not None:
                found.append((step, name))
    if not found:
        return None
    step, name = max(found)
    return name, step


def _truncate_dump(path: Path, step: int) -> int:
    """Keep the frames with timestep < step; return how many were kept."""
    if not path.exists():
        return 0
    data = path.read_bytes()
    marker = b"ITEM: TIMESTEP\n"
    frames, pos, cut = 0, data.find(marker), len(data)
    while pos >= 0:
        end = data.find(b"\n", pos + len(marker))
        try:
            frame_step = int(data[pos + len(marker):end])
        except ValueError:
            cut = pos
            break
        if frame_step >= step:
            cut = pos
            break
        frames += 1
        pos = data.find(marker, pos + 1)
    with open(path, "r+b") as fh:
        fh.truncate(cut)
    return frames


def _truncate_averages(path: Path, step: int) -> int:
    """Keep the header and the fix ave/chunk blocks with timestep <= step."""
    if not path.exists():
        return 0
    lines = path.read_text(encoding="ascii", errors="replace").splitlines(keepends=True)
    out, i, blocks = [], 0, 0
    while i < len(lines) and lines[i].startswith("#"):
        out.append(lines[i])
        i += 1
    while i < len(lines):
        if lines[i].startswith("#"):  # a header appended by an earlier resume
            i += 1
            continue
        parts = lines[i].split()
        if len(parts) != 3 or not parts[1].isdigit():
            break
        block_step, nchunk = int(parts[0]), int(parts[1])
        if block_step > step or i + 1 + nchunk > len(lines):
            break
        block = lines[i:i + 1 + nchunk]
        if not block[-1].endswith("\n"):
            break
        out.extend(block)
        blocks += 1
        i += 1 + nchunk
    write_text_atomic(path, "".join(out), encoding="ascii")
    return blocks


THERMO_ROW = re.compile(r"^\s*(\d+)\s+[-+0-9.eE]+\s")


def _truncate_log(path: Path, step: int, stage_end: bool = False) -> None:
    """Cut log.lammps after the last thermo row of the rotation stages with step < step.

    With ``stage_end`` (the checkpoint was written by the last step of the equilibrate stage)
    that stage's closing row at ``step`` is kept too: the resumed production run prints its
    own first row at the same step, as an uninterrupted run does.
    """
    if not path.exists():
        return
    lines = path.read_text(errors="replace").splitlines(keepends=True)
    reset = max((i for i, ln in enumerate(lines) if ln.startswith("reset_timestep")),
                default=None)
    if reset is None:
        return
    cut = None
    for i in range(reset + 1, len(lines)):
        m = THERMO_ROW.match(lines[i])
        if not m:
            continue
        row_step = int(m.group(1))
        if row_step < step:
            cut = i + 1
        else:
            if stage_end and row_step == step:
                cut = i + 1
            break
    if cut is not None:
        write_text_atomic(path, "".join(lines[:cut]))


def finish(run_dir: Path | str) -> None:
    """After a resumed run: drop the header fix ave/chunk wrote again when appending."""
    path = Path(run_dir) / rundir.AVERAGES
    if not path.exists():
        return
    lines = path.read_text(encoding="ascii", errors="replace").splitlines(keepends=True)
    first_data = next((i for i, ln in enumerate(lines) if not ln.startswith("#")), len(lines))
    kept = lines[:first_data] + [ln for ln in lines[first_data:] if not ln.startswith("#")]
    if len(kept) != len(lines):
        write_text_atomic(path, "".join(kept), encoding="ascii")


def _segment_seconds(meta: RunMeta | None, checkpoint: Path) -> float:
    """Wall time [s] the last segment spent up to writing ``checkpoint`` (0 when unknown, or
    when the checkpoint is older than the segment)."""
    if meta is None or meta.start_time is None:
        return 0.0
    try:
        start = datetime.fromisoformat(meta.start_time).timestamp()
    except ValueError:
        return 0.0
    return max(0.0, checkpoint.stat().st_mtime - start)


def prepare(run_dir: Path | str) -> str:
    """Make ``run_dir`` ready to continue. Returns the deck to execute ('' when done).

    With no readable checkpoint the run starts again from step 0: said in one line on stderr
    and recorded in resume.json (``from_scratch``), which run.json then carries."""
    from drumlmp.render import deck_text, ensure_plugin_for, resume_context
    from drumlmp.scene import load_scene

    run_dir = Path(run_dir).absolute()
    if not rundir.is_run_dir(run_dir):
        raise DrumlmpError(f"{run_dir}: not a run directory (no {rundir.DECK}); --resume "
                           "continues a run directory")
    rundir.refuse_links(run_dir)  # the outputs it cuts back are rewritten in place
    meta = RunMeta.load_if_exists(run_dir)
    if meta is not None and meta.status == "done":
        return ""
    old = ResumeInfo.load_if_exists(run_dir)
    resumes = (old.resumes if old is not None else 0) + 1
    scene = load_scene(run_dir / rundir.SCENE)
    ensure_plugin_for(scene)
    found = newest_checkpoint(run_dir)
    if found is None:  # killed before the first checkpoint, or none is readable
        present = [n for n in CHECKPOINTS if (run_dir / n).exists()]
        why = (f"{' and '.join(present)} unreadable" if present
               else "the run was stopped before its first checkpoint")
        if meta is not None or present:  # a run had started: its progress is lost, say so
            print(f"drumlmp: {run_dir}: no readable checkpoint ({why}): starting again from "
                  "step 0", file=sys.stderr, flush=True)
            ResumeInfo(checkpoint=None, step=0, resumes=resumes,
                       from_scratch=f"no readable checkpoint: {why}").save(run_dir)
        return rundir.DECK
    name, step = found
    # equilibrate is as long as the steady-state detector made it when it has decided (else
    # the resumed run goes on deciding)
    from drumlmp.equilibration import load_stop

    stop = load_stop(run_dir) if scene.stages.stop_when_steady else None
    ctx = resume_context(scene, step, name, None if stop is None else int(stop["step"]))
    frames = _truncate_dump(run_dir / rundir.DUMP, step)
    blocks = _truncate_averages(run_dir / rundir.AVERAGES, step)
    _truncate_log(run_dir / rundir.LOG, step, stage_end=step == ctx["equilibrate_steps"])
    deck = deck_text(ctx)
    write_text_atomic(run_dir / RESUME_DECK, deck, encoding="ascii")
    before = (old.wall_time_before if old is not None and old.checkpoint is not None else 0.0)
    ResumeInfo(checkpoint=name, step=step, dump_frames_kept=frames,
               average_blocks_kept=blocks, resumes=resumes,
               wall_time_before=round(before + _segment_seconds(meta, run_dir / name), 3)
               ).save(run_dir)
    return RESUME_DECK


def _main(argv: list[str]) -> int:
    """``python -m drumlmp.resume RUNDIR``: prepare, print the deck to run (or 'done')."""
    if len(argv) != 1:
        print("usage: python -m drumlmp.resume RUNDIR", file=sys.stderr)
        return 2
    try:
        deck = prepare(argv[0])
    except DrumlmpError as exc:
        print(f"drumlmp: {exc}", file=sys.stderr)
        return 2
    print(deck or "done")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
