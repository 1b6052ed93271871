"""LIGGGHTS-PUBLIC 3.8 as a second engine: the same scene, the same physics, the same outputs.

``render`` writes a run directory like :func:`drumlmp.render.render` does (scene.toml, in.drum,
data.drum, drum.json) but the deck comes from ``templates/liggghts/`` and is LIGGGHTS syntax;
``run`` starts ``liggghts -in in.drum`` (or ``mpirun -np N liggghts ...`` with the OpenMPI
``mpirun`` of :func:`system_mpirun`: Debian's LIGGGHTS is built with the system OpenMPI, not
with the mpich wheel the lammps wheel uses) in
the run directory, shows progress from its thermo output, and turns its ``ERROR:`` line into a
:class:`~drumlmp.errors.LammpsRunError`.

How the physics is kept the same (checked by tests/test_liggghts.py):

- contact: LIGGGHTS's ``model hooke/stiffness tangential history`` with ``absolute_damping``
  off computes F_n = kn delta - m_eff gamma_n v_n and F_t = -kt xi - m_eff gamma_t v_t with
  |F_t| <= mu |F_n|: the same formula and constants as ``pair_style gran/hooke/history`` (a
  head-on collision of two grains gives the same velocities to all printed digits on both
  engines; e_n = 0.8863 at dt = 1e-4 against exp(-gamma_n t_c/2) = 0.8831).
- rough wall: frozen grains of type 2 with ``fix freeze`` (LIGGGHTS's granular pair styles,
  like LAMMPS's, then use the moving grain's mass as m_eff).
- smooth and end walls: primitive walls (``fix wall/gran ... primitive type 3 zcylinder R 0 0``,
  ``zplane``) of material type 3, whose friction is ``contact.wall_mu``.
- rotation: rotating gravity g = (sin Omega t, -cos Omega t) with t = step*dt from the start of
  rotation (the drum frame of drum.json), or a turning wall (``fix move rotate`` of the wall
  grains; the wall grains' own spin is whatever LIGGGHTS's ``fix move`` gives them).
- cohesion (``liggghts.cohesion = "sjkr"``, an explicitly different model from the paper's):
  LIGGGHTS's ``cohesion sjkr`` adds, while two surfaces overlap, an attractive normal force
  F = k_c A with k_c = ``liggghts.cohesion_energy_density`` and A the area of the contact
  circle; LIGGGHTS 3.8 (src/cohesion_model_sjkr.h) takes A = -pi/4 (r-Ri-Rj)(r+Ri-Rj)(r-Ri+Rj)
  (r+Ri+Rj)/r^2 between spheres at distance r (equal spheres: pi (R delta - delta^2/4)) and
  A = pi (R^2 - r^2) for a sphere at distance r from a primitive wall. The walls (wall grains
  and primitive walls) get the grains' k_c, as cohesion.wall_A defaults to cohesion.A. With a
  Hooke spring the net normal force is (kn - 2 pi R* k_c) delta + O(delta^2): below k_c =
  kn/(2 pi R*) SJKR only softens the contact (no pull-off force, no resting overlap); above it
  touching grains are pulled in to a finite overlap (:func:`sjkr_rest_overlap`), refused beyond
  the overlap guard's 0.1 d.

What LIGGGHTS cannot do here, refused with one line by :func:`check_scene` (the engine's scene
check in drumlmp.engines.REGISTRY, run before the deck is built): the Gaussian cohesion of the
paper (no LIGGGHTS counterpart; LIGGGHTS's own ``cohesion sjkr`` is a different model, offered
as ``liggghts.cohesion = "sjkr"``, see :data:`COHESION_REFUSAL`),
turning end walls (primitive planes cannot rotate) and a turning smooth wall (``primitive ...
zcylinder ... shear x v`` moved a resting test grain along +x, i.e. counter-clockwise although
the manual says clockwise, at twice v: not trusted). In-situ grid
averages (``fix ave/chunk``) do not exist in LIGGGHTS 3.8: a LIGGGHTS run writes dumps only
(drum.json then names no averages file and the analysis reads the dumps). The blow-up guards
are thermo columns watched by drumlmp (LIGGGHTS has no ``fix halt``); the overlap guard of the
LAMMPS deck is not available.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from collections import deque
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from drumlmp import __version__, lammps_log, physics, rundir
from drumlmp.deck import LIGGGHTS_STAGE_LINE, format_number, templates
from drumlmp.deck_rules import check_deck_rules
from drumlmp.errors import DrumlmpError, LammpsRunError, LiggghtsNotFound, SceneError
from drumlmp.packing import build_configuration, data_file_text

# the SJKR helpers are pure physics (drumlmp.physics); importable here under their old names
from drumlmp.physics import sjkr_area, sjkr_rest_overlap  # noqa: F401 (re-exported)
from drumlmp.physics import sjkr_contacts as _sjkr_contacts  # noqa: F401 (re-exported)
from drumlmp.render import (
    DECK,
    MAX_OVERLAP,
    check_run_dir,
    deck_context,
    drum_info,
    scene_hash,
    write_run_directory,
)
from drumlmp.rundir import RunMeta
from drumlmp.scene import Scene, load_scene

ENGINE = "liggghts"
TEMPLATE = "liggghts/in.drum.j2"
MPIRUN_VARIABLE = "DRUMLMP_LIGGGHTS_MPIRUN"
LOG = "log.liggghts"
SCREEN = "screen.liggghts"
METADATA = rundir.META
OUTPUTS = (METADATA, LOG, SCREEN, rundir.DUMP)  # what a LIGGGHTS run writes besides the deck
NTYPES = 3  # 1 grains, 2 frozen wall grains, 3 primitive-wall material
NOT_FOUND = "liggghts not found: apt-get install liggghts"
STAGE_LINE = LIGGGHTS_STAGE_LINE
VERSION_LINE = re.compile(r"^LIGGGHTS \((.*)\)\s*$")
SJKR_MAX_OVERLAP = MAX_OVERLAP  # d: no deeper than the LAMMPS deck's overlap guard
COHESION_REFUSAL = (
    "the scene has cohesion (cohesion.A = {A:g}, wall_A = {wall_A:g}): the paper's Gaussian "
    "cohesion has no LIGGGHTS counterpart; use --engine lammps for it, or LIGGGHTS's own, "
    "different SJKR model with --set cohesion.A=0 --set liggghts.cohesion=sjkr "
    "--set liggghts.cohesion_energy_density=K (K in mg/d^2)")


def liggghts_path() -> Path:
    """The ``liggghts`` binary on PATH (LiggghtsNotFound when there is none)."""
    found = shutil.which("liggghts")
    if found is None:
        raise LiggghtsNotFound(NOT_FOUND)
    return Path(found)


def available() -> bool:
    """Whether a ``liggghts`` binary is on PATH."""
    return shutil.which("liggghts") is not None


def default_run_dir(scene: Scene, root: Path | str = "runs") -> Path:
    """``runs/<name>-<hash>-liggghts``: never the directory of the LAMMPS run of that scene."""
    return Path(root) / f"{scene.scene.name}-{scene_hash(scene)}-{ENGINE}"


def check_scene(scene: Scene) -> None:
    """The liggghts engine's rules: what LIGGGHTS cannot simulate with the same physics (one
    line each; why: the module docstring), then every deck's rules
    (:func:`drumlmp.deck_rules.check_deck_rules`)."""
    if scene.cohesive:
        raise SceneError(COHESION_REFUSAL.format(A=scene.cohesion.A, wall_A=scene.wall_A))
    lig = scene.liggghts
    if lig.cohesion == "none" and lig.cohesion_energy_density > 0:
        raise SceneError(f"scene field liggghts.cohesion_energy_density = "
                         f"{lig.cohesion_energy_density!r} has no effect with liggghts.cohesion "
                         "= 'none': add --set liggghts.cohesion=sjkr (or set it to 0)")
    if lig.cohesion == "sjkr":
        kn, kc = scene.contact.kn, lig.cohesion_energy_density
        for what, ri, rj in physics.sjkr_contacts(scene):
            if physics.sjkr_rest_overlap(kn, kc, ri, rj) > SJKR_MAX_OVERLAP:
                limit = kn * SJKR_MAX_OVERLAP / physics.sjkr_area(SJKR_MAX_OVERLAP, ri, rj)
                raise SceneError(
                    f"scene field liggghts.cohesion_energy_density = {kc!r} is too strong for "
                    f"contact.kn = {kn!r}: the SJKR pull would hold {what} at an overlap above "
                    f"{SJKR_MAX_OVERLAP:g} d (allowed: <= {limit:.6g} mg/d^2)")
    if scene.stages.stop_when_steady:
        raise SceneError("scene field stages.stop_when_steady = true is not available on "
                         "LIGGGHTS (drumlmp measures the bed between chunks of a LAMMPS run "
                         "in-process): set it to false, or use --engine lammps")
    d = scene.drum
    if d.rotation == "wall" and d.omega > 0 and d.wall == "smooth":
        raise SceneError("drum.rotation = 'wall' with drum.wall = 'smooth' is not available "
                         "on LIGGGHTS (its turning primitive cylinder, 'shear x', dragged a "
                         "test grain the wrong way at the wrong speed): use drum.rotation = "
                         "'gravity' or --engine lammps")
    if d.rotation == "wall" and d.omega > 0 and d.axis == "endwalls":
        raise SceneError("drum.rotation = 'wall' with drum.axis = 'endwalls' is not available "
                         "on LIGGGHTS (its primitive end planes cannot turn with the drum): "
                         "use drum.rotation = 'gravity' or --engine lammps")
    check_deck_rules(scene)


def notes(scene: Scene) -> list[str]:
    """What a LIGGGHTS run of ``scene`` leaves out (printed as warnings by the CLI)."""
    out = []
    lig = scene.liggghts
    if lig.cohesion == "sjkr":
        r = 0.5 * (1.0 + scene.grains.polydispersity)
        onset = scene.contact.kn / (math.pi * r)  # 2 pi R* k_c = kn for two grains
        if lig.cohesion_energy_density <= onset:
            out.append(f"liggghts.cohesion = 'sjkr' with k_c = {lig.cohesion_energy_density:g} "
                       f"<= kn/(pi R) = {onset:.6g} mg/d^2: with the Hooke spring SJKR only "
                       "softens grain-grain contacts (no pull-off force, no resting overlap)")
    if scene.output.average_interval > 0:
        out.append("output.average_interval is ignored on LIGGGHTS (no fix ave/chunk): the run "
                   "writes dumps only, and the analysis reads them")
    return out


def _matrix(value_of: callable) -> str:
    return " ".join(format_number(value_of(i, j)) for i in range(1, NTYPES + 1)
                    for j in range(1, NTYPES + 1))


def liggghts_context(scene: Scene) -> dict[str, Any]:
    """deck_context(scene) plus the LIGGGHTS-only values (per-type-pair matrices, guards).
    The engine's rules (:func:`check_scene`) are checked first: what LIGGGHTS cannot simulate
    is refused there."""
    check_scene(scene)
    ctx = deck_context(scene, engine=ENGINE)
    d = scene.drum
    sjkr = scene.liggghts.cohesion == "sjkr"
    kc = scene.liggghts.cohesion_energy_density

    def friction(i: int, j: int) -> float:
        return scene.wall_mu if NTYPES in (i, j) else scene.contact.mu

    ctx.update(
        ntypes=NTYPES,
        kn_matrix=_matrix(lambda i, j: ctx["kn"]),
        kt_matrix=_matrix(lambda i, j: ctx["kt"]),
        gamma_n_matrix=_matrix(lambda i, j: ctx["gamma_n"]),
        gamma_t_matrix=_matrix(lambda i, j: ctx["gamma_t"]),
        mu_matrix=_matrix(friction),
        sjkr=sjkr,
        cohesion_energy_density=kc,
        # every pair the same k_c: grain-grain, grain-wall grain (2), grain-primitive wall (3)
        kc_matrix=_matrix(lambda i, j: kc) if sjkr else "",
        # appended to pair_style gran and fix wall/gran
        cohesion_model=" cohesion sjkr" if sjkr else "",
        speed_bound=max(50.0, 5.0 * (2.0 * math.sqrt(d.radius) + d.omega * d.radius)),
        escape_bound=(d.radius + d.wall_particle_diameter / 2.0 if ctx["wall_particles"]
                      else d.radius),
    )
    return ctx


def render_deck(scene: Scene) -> str:
    """The LIGGGHTS input deck of ``scene`` as text."""
    return templates().get_template(TEMPLATE).render(**liggghts_context(scene))


def liggghts_data_text(config, title: str) -> str:
    """The LAMMPS data file of drumlmp (``atom_style sphere``: id type diameter density x y z,
    which LIGGGHTS 3.8 reads in the same column order) declaring a third atom type, the
    material of the primitive walls."""
    text = data_file_text(config, title)
    return text.replace("\n2 atom types\n", f"\n{NTYPES} atom types\n", 1)


def render(scene: Scene, out_dir: Path | str | None = None, *, overwrite: bool = False) -> Path:
    """Write the LIGGGHTS run directory of ``scene`` (default runs/<name>-<hash>-liggghts)."""
    out = Path(out_dir) if out_dir is not None else default_run_dir(scene)
    check_run_dir(out, overwrite)
    ctx = liggghts_context(scene)
    config = build_configuration(scene)
    info = drum_info(scene, ctx, config)
    info.pop("averages_grid", None)
    info.update(engine=ENGINE, averages_file=None, average_samples=0)
    if ctx["sjkr"]:
        info.update(liggghts_cohesion="sjkr",
                    cohesion_energy_density=ctx["cohesion_energy_density"])
    rundir.DrumInfo.from_dict(info, f"{out / rundir.INFO}")  # the shape the analysis reads
    return write_run_directory(out, {
        rundir.SCENE: scene.to_toml(),
        DECK: templates().get_template(TEMPLATE).render(**ctx),
        rundir.DATA: liggghts_data_text(config, f"drumlmp {scene.scene.name}"),
        rundir.INFO: json.dumps(info, indent=2) + "\n",
    }, outputs=OUTPUTS)


# ----------------------------------------------------------------------------------- run

def _is_open_mpi(mpirun: str) -> bool:
    try:
        out = subprocess.run([mpirun, "--version"], capture_output=True, text=True, timeout=30,
                             env=child_env())
    except (OSError, subprocess.SubprocessError):
        return False
    return "open mpi" in (out.stdout + out.stderr).lower() or "openrte" in out.stdout.lower()


def system_mpirun() -> Path:
    """The OpenMPI ``mpirun`` LIGGGHTS runs under: ``$DRUMLMP_LIGGGHTS_MPIRUN`` when set, else
    the ``mpirun`` beside the ``liggghts`` binary, else the first OpenMPI ``mpirun`` on PATH
    outside this environment (whose own ``mpirun`` is the mpich wheel's)."""
    chosen = os.environ.get(MPIRUN_VARIABLE)
    if chosen:
        path = Path(chosen)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise DrumlmpError(f"{MPIRUN_VARIABLE}={chosen} is not an executable file")
        return path
    beside = liggghts_path().parent / "mpirun"
    search = [str(beside)] if beside.is_file() else []
    on_path = shutil.which("mpirun", path=child_env().get("PATH", ""))
    if on_path and on_path not in search:
        search.append(on_path)
    for candidate in search:
        if _is_open_mpi(candidate):
            return Path(candidate)
    raise DrumlmpError("--np > 1 needs the OpenMPI mpirun LIGGGHTS is built with: none found "
                       f"beside {liggghts_path()} or on PATH (apt-get install openmpi-bin, or set "
                       f"{MPIRUN_VARIABLE} to it)")


def command(run_dir: Path, np: int = 1) -> list[str]:
    """The command line that runs ``run_dir/in.drum`` (run it inside ``run_dir``)."""
    exe = str(liggghts_path())
    base = [exe, "-in", DECK, "-log", LOG]
    if np == 1:
        return base
    return [str(system_mpirun()), "-np", str(np), *base]


def child_env() -> dict[str, str]:
    """Environment for LIGGGHTS: OpenMPI allowed to run as root; no mpich paths from the venv."""
    env = dict(os.environ)
    env.pop("LD_LIBRARY_PATH", None)
    venv_bin = str(Path(sys.executable).parent)
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep)
                                  if p != venv_bin)
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


class _Watcher:
    """Follows LIGGGHTS's screen output: stages, thermo steps, guards, errors."""

    def __init__(self, total: int, dt: float, guards: dict[str, float], progress: bool,
                 thermo_columns: list[str]):
        self.total, self.dt, self.guards = total, dt, guards
        self.thermo_columns = thermo_columns  # LIGGGHTS truncates the names in its header
        self.stage = "setup"
        self.done_before = 0
        self.stage_steps = 0
        self.run_start: int | None = None
        self.columns: list[str] | None = None
        self.error: str | None = None
        self.guard_tripped: str | None = None
        self.version: str | None = None
        self.finished = False
        self.tail: deque[str] = deque(maxlen=40)
        self.bar = None
        if progress and total > 0:
            from drumlmp.runner import progress_bar

            self.bar = progress_bar(total)

    def _show(self, done: int) -> None:
        from drumlmp.runner import show_progress

        show_progress(self.bar, self.stage, done, self.dt)

    def feed(self, line: str) -> None:
        text = line.strip()
        if not text:
            return
        self.tail.append(text)
        if self.version is None:
            m = VERSION_LINE.match(text)
            if m:
                self.version = m.group(1)
        if text.startswith("ERROR") and self.error is None:
            self.error = text
            return
        m = STAGE_LINE.match(text)
        if m:
            if self.run_start is not None:
                self.done_before += self.stage_steps
            self.stage, self.stage_steps, self.run_start = m.group(1), int(m.group(2)), None
            self.columns = None
            self._show(self.done_before)
            return
        if text == "drumlmp-done":
            self.finished = True
            self.done_before += self.stage_steps
            self.stage_steps, self.run_start = 0, None
            self._show(self.done_before)
            return
        words = text.split()
        if words[0] == "Step":
            self.columns = self.thermo_columns if len(words) == len(self.thermo_columns) \
                else words
            return
        if lammps_log.is_loop_line(text):
            self.columns = None
            return
        if self.columns is None or len(words) != len(self.columns):
            return
        try:
            values = [float(w) for w in words]
        except ValueError:
            return
        step = int(values[0])
        if self.run_start is None:
            self.run_start = step
        self._show(self.done_before + max(0, step - self.run_start))
        row = dict(zip(self.columns, values, strict=True))
        for column, bound in self.guards.items():
            value = row.get(column)
            if value is not None and not value <= bound:  # catches nan too
                self.guard_tripped = (
                    f"blow-up guard in stage '{self.stage}' at step {step}: {column} = "
                    f"{value:.6g} > {bound:.6g} (see {LOG})")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _guard_bounds(run_dir: Path) -> dict[str, float]:
    """Read the bounds back from the deck's comments (so a hand-edited deck is honoured)."""
    text = (run_dir / DECK).read_text(encoding="ascii")
    bounds = {}
    for column in ("c_guard_vmax", "c_guard_rmax"):
        m = re.search(rf"{column} > ([-+0-9.eE]+)", text)
        if m:
            bounds[column] = float(m.group(1))
    return bounds


def _thermo_columns(run_dir: Path) -> list[str]:
    text = (run_dir / DECK).read_text(encoding="ascii")
    m = re.search(r"^thermo_style\s+custom\s+(.*)$", text, re.MULTILINE)
    return m.group(1).split() if m else []


def _total_steps(run_dir: Path) -> int:
    text = (run_dir / DECK).read_text(encoding="ascii")
    return sum(int(m.group(1)) for m in re.finditer(r"^run\s+(\d+)", text, re.MULTILINE))


def execute(run_dir: Path | str, *, np: int = 1, progress: bool = True):
    """Run ``run_dir/in.drum`` with LIGGGHTS; returns a :class:`drumlmp.runner.RunResult`."""
    from drumlmp.runner import RunResult

    run_dir = Path(run_dir).absolute()
    if np < 1:
        raise DrumlmpError(f"--np {np}: the number of MPI ranks must be at least 1")
    cmd = command(run_dir, np)
    scene = load_scene(run_dir / rundir.SCENE)
    total = _total_steps(run_dir)
    started = time.time()
    meta: dict = {
        "drumlmp_version": __version__,
        "engine": ENGINE,
        "engine_command": cmd,
        "command_line": sys.argv,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "slurm_job_id": os.environ.get("SLURM_JOB_ID"),
        "start_time": datetime.now(UTC).isoformat(timespec="seconds"),
        "status": "running",
        "mpi_ranks": np,
        "total_steps": total,
    }
    RunMeta.from_dict(meta).save(run_dir)
    watcher = _Watcher(total, scene.numerics.dt, _guard_bounds(run_dir), progress,
                       _thermo_columns(run_dir))
    try:
        with open(run_dir / SCREEN, "w", encoding="utf-8") as screen:
            proc = subprocess.Popen(cmd, cwd=run_dir, env=child_env(), stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True, errors="replace",
                                    bufsize=1)
            try:
                assert proc.stdout is not None
                for line in proc.stdout:
                    screen.write(line)
                    watcher.feed(line)
                    if watcher.guard_tripped:
                        proc.terminate()
                        break
                rc = proc.wait()
            except BaseException:
                proc.kill()
                proc.wait()
                raise
    finally:
        watcher.close()
    problem = None
    if watcher.guard_tripped:
        problem = f"LIGGGHTS stopped by drumlmp: {watcher.guard_tripped}"
    elif watcher.error or rc != 0 or not watcher.finished:
        detail = watcher.error or (watcher.tail[-1] if watcher.tail else f"exit code {rc}")
        problem = f"LIGGGHTS error in stage '{watcher.stage}': {detail}"
    meta.update(liggghts_version=watcher.version, end_time=datetime.now(UTC)
                .isoformat(timespec="seconds"), wall_time=round(time.time() - started, 3))
    if problem:
        meta.update(status="failed", error=problem)
        RunMeta.from_dict(meta).save(run_dir)
        raise LammpsRunError(problem)
    meta.update(status="done")
    RunMeta.from_dict(meta).save(run_dir)
    return RunResult(run_dir, meta["wall_time"], total, meta)


def run(scene: Scene | str | Path, out_dir: Path | str | None = None, *, np: int = 1,
        progress: bool = True, overwrite: bool = False, resume: bool = False):
    """Render ``scene`` for LIGGGHTS (unless it is a run directory already) and run it."""
    if resume:
        raise DrumlmpError("--resume is not available with --engine liggghts (its decks write "
                           "no checkpoints): run the directory again from the start")
    liggghts_path()  # fail before writing anything
    if np < 1:
        raise DrumlmpError(f"--np {np}: the number of MPI ranks must be at least 1")
    from drumlmp.runner import existing_run_dir

    run_dir = existing_run_dir(scene, out_dir)
    if run_dir is not None:
        from drumlmp.engines import engine_of_run_dir

        if engine_of_run_dir(run_dir) != ENGINE:
            raise DrumlmpError(f"run directory {run_dir} holds a LAMMPS deck: run it with "
                               "--engine lammps, or render the scene with --engine liggghts")
    else:
        resolved = scene if isinstance(scene, Scene) else load_scene(scene)
        run_dir = render(resolved, out_dir, overwrite=overwrite)
    rundir.refuse_links(run_dir, OUTPUTS)  # its log and screen file, written by LIGGGHTS
    # one process per run directory, as drumlmp.runner.run: another holder is refused (one
    # line, nothing changed); a caller of this process that holds it already keeps its hold
    held = contextlib.nullcontext() if _held_by_this_process(run_dir) else rundir.hold(run_dir)
    with held:
        return execute(run_dir, np=np, progress=progress)


def _held_by_this_process(run_dir: Path) -> bool:
    """Whether this process holds ``run_dir``'s lock already (rundir.hold names its holder
    "pid N on HOST: ..."; a second hold by the same process would refuse itself)."""
    holder = rundir.lock_holder(run_dir)
    me = re.escape(f"pid {os.getpid()} on {socket.gethostname()}")
    return holder is not None and re.match(me + "[:,]", holder) is not None
