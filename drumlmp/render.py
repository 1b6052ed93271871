"""Scene -> LAMMPS deck (Jinja templates) -> run directory.

All arithmetic happens here, in :func:`deck_context`; the templates only print values and
include a fragment when its piece of physics is in the scene. A run directory holds:

- ``scene.toml``  the resolved scene (every field, defaults filled in)
- ``in.drum``     the deck, plain LAMMPS (``lmp -in in.drum`` reproduces the run)
- ``data.drum``   the initial configuration (grains and wall grains)
- ``drum.json``   geometry, frame conventions and output files, for the analysis
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from drumlmp import __version__, physics, rundir
from drumlmp.deck import format_number, templates  # noqa: F401 (format_number: re-exported)
from drumlmp.deck_rules import MAX_ATOMS, check_lammps_scene  # noqa: F401 (MAX_ATOMS: re-exported)
from drumlmp.errors import DrumlmpError
from drumlmp.packing import Configuration, build_configuration, data_file_text, grain_d3_mean
from drumlmp.rundir import DATA, DECK, INFO, SCENE, DrumInfo
from drumlmp.scene import Scene

COHESION_REACH = 3.0  # the Gaussian force is computed out to rc + 3 sigma (paper: 1.02 d)
GUARD_EVERY = 100  # steps between speed checks
ESCAPE_GUARD_EVERY = 1000  # steps between escape checks
OVERLAP_GUARD_EVERY = 10000  # the overlap check builds an occasional neighbour list
MAX_OVERLAP = 0.1  # d: beyond this grains pass through each other


def ensure_plugin_for(*scenes: Scene) -> None:
    """Build (or find) the cohesion plugin when any of ``scenes`` is cohesive: the one place
    that asks for it before a deck of drumlmp's runs (a PluginError names what is missing)."""
    if any(scene.cohesive for scene in scenes):
        from drumlmp.plugin import ensure_plugin  # local: builds with cmake, loads nothing here

        ensure_plugin()


def scene_hash(scene: Scene) -> str:
    """Stable hash of the resolved scene (10 hex digits): names its run directory."""
    canonical = json.dumps(scene.data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:10]


def default_run_dir(scene: Scene, root: Path | str = "runs") -> Path:
    """``root/<scene name>-<scene hash>``: the same scene always lands in the same directory."""
    return Path(root) / f"{scene.scene.name}-{scene_hash(scene)}"


def deck_context(scene: Scene, *, engine: str = "lammps") -> dict[str, Any]:
    """Every value the templates print; a fragment renders only when its switch is true.

    ``engine`` is "lammps" unless drumlmp.engines.liggghts builds on this context. The lammps
    engine's rules (:func:`drumlmp.deck_rules.check_lammps_scene`) are checked first; another
    engine checks its own rules before it asks for this context. The context is the union of
    one builder per part of the deck, each named after the fragment it feeds; the step counts
    they compute are whole numbers (checked by those rules)."""
    if engine == "lammps":
        check_lammps_scene(scene)
    outputs = outputs_context(scene)
    return {
        **rundir.template_names(),  # the run directory's file names, from drumlmp.rundir
        **setup_context(scene),
        **contact_context(scene),
        **walls_context(scene),
        **rotation_context(scene),
        **stages_context(scene),
        **guards_context(scene),
        **outputs,
        **steady_state_context(scene, outputs),
    }


def setup_context(scene: Scene) -> dict[str, Any]:
    """in.drum.j2's header and set-up: the drum's description, box boundary, neighbour list,
    load balance and time step."""
    d = scene.drum
    return {
        "version": __version__,
        "name": scene.scene.name,
        "radius": d.radius,
        "width": d.width,
        "axis": d.axis,
        "wall_kind": "rough (frozen grains)" if d.wall == "particles" else "smooth",
        "grains": physics.grain_count(scene),
        "z_boundary": "p" if d.axis == "periodic" else "f",
        "skin": scene.numerics.skin,
        "balance_every": scene.numerics.balance_every,
        "dt": scene.numerics.dt,
    }


def contact_context(scene: Scene) -> dict[str, Any]:
    """fragments/contact.j2: the grain-grain contact law and the Gaussian well (the walls'
    fragments reuse its constants)."""
    d, c, coh = scene.drum, scene.contact, scene.cohesion
    return {
        "kn": c.kn,
        "kt": scene.kt,
        "gamma_n": c.gamma_n,
        "gamma_t": c.gamma_t,
        # pair granular's tangential damping is given as a fraction of the normal one
        "xgamma_t": c.gamma_t / c.gamma_n if c.gamma_n > 0 else 0.0,
        "mu": c.mu,
        "wall_mu": scene.wall_mu,
        "cohesion": coh.A > 0 or (scene.wall_A > 0 and d.wall == "particles"),
        "cohesion_reach": COHESION_REACH,
        "A": coh.A,
        "wall_A": scene.wall_A,
        "sigma": coh.sigma,
    }


def walls_context(scene: Scene) -> dict[str, Any]:
    """fragments/wall_particles.j2, wall_smooth.j2, end_walls.j2 and wall_cohesion.j2: which
    walls the drum has, whether they turn, and which of them pull on the grains."""
    d = scene.drum
    smooth_wall, end_walls = d.wall == "smooth", d.axis == "endwalls"
    wall_regions = (["drum_wall"] if smooth_wall else []) + (
        ["end_low", "end_high"] if end_walls else [])
    return {
        "wall_particles": d.wall == "particles",
        "smooth_wall": smooth_wall,
        "end_walls": end_walls,
        "rotate_region": d.rotation == "wall" and d.omega > 0,
        "wall_cohesion": scene.wall_A > 0 and bool(wall_regions),
        "wall_cohesion_regions": wall_regions,
    }


def rotation_context(scene: Scene) -> dict[str, Any]:
    """fragments/rotation_gravity.j2 or rotation_wall.j2 (``rotation_kind`` picks it): the
    rate, the period and the frame the dumps are in."""
    d = scene.drum
    return {
        "rotation_kind": d.rotation,
        "omega": d.omega,
        "omega_deg": math.degrees(d.omega),
        # a deck that loads the plugin for its cohesion turns gravity with the plugin's fix
        # gravity/rotating (same forces to the bit, no energy and virial on every step); a dry
        # deck keeps stock fix gravity with variables and runs on any LAMMPS
        "plugin_gravity": scene.cohesive,
        "period": 2 * math.pi / d.omega if d.omega > 0 else math.inf,
        "drum_frame": d.rotation == "gravity",
    }


def stages_context(scene: Scene) -> dict[str, Any]:
    """in.drum.j2's stages (settle, equilibrate, production): their durations and steps, and
    the steps the deck runs in each (all of them, unless drumlmp.resume continues a run)."""
    fill, st = scene.fill, scene.stages
    production_steps = physics.steps(scene, st.production)
    return {
        "settle_time": fill.settle_time,
        "settle_steps": physics.steps(scene, fill.settle_time),
        "settle_tilt": fill.tilt,
        "settle_gx": -math.sin(math.radians(fill.tilt)) + 0.0,
        "settle_gy": -math.cos(math.radians(fill.tilt)),
        "equilibrate_time": st.equilibrate,
        "equilibrate_steps": physics.steps(scene, st.equilibrate),
        "production_time": st.production,
        "production_steps": production_steps,
        "resume": False,
        "equilibrate_run": physics.steps(scene, st.equilibrate),
        "production_run": production_steps,
    }


def guards_context(scene: Scene) -> dict[str, Any]:
    """fragments/guards.j2: the blow-up guards (fix halt); why these bounds: the fragment."""
    d = scene.drum
    guard_speed = max(50.0, 5.0 * (2.0 * math.sqrt(d.radius) + d.omega * d.radius))
    return {
        "guard_every": GUARD_EVERY,
        "escape_every": ESCAPE_GUARD_EVERY,
        "overlap_every": OVERLAP_GUARD_EVERY,
        "guard_speed": guard_speed,
        "guard_ke": 0.5 * (1.0 + scene.grains.polydispersity) ** 3 * guard_speed**2,
        "guard_overlap": MAX_OVERLAP,
    }


def outputs_context(scene: Scene) -> dict[str, Any]:
    """in.drum.j2's thermo line and fragments/dump.j2, restart.j2 and averages.j2: the
    interval of each output in steps (0: none) and the averages' grid."""
    d, out = scene.drum, scene.output
    dump, restart, average = (physics.steps(scene, t) for t in (
        out.dump_interval, out.restart_interval, out.average_interval))
    # checkpoints on a multiple of the averaging interval: restarts do not keep partial sums
    rounded = bool(average and restart % average)
    ctx: dict[str, Any] = {
        "thermo_steps": max(1, physics.steps(scene, out.thermo_interval)),
        "dump_steps": dump,
        "restart_steps": restart,
        "average_steps": average,
        "checkpoint_rounded": rounded,
        "checkpoint_steps": -(-restart // average) * average if rounded else restart,
    }
    if average:
        every = physics.steps(scene, out.average_every)
        nx = int(math.ceil(2 * (d.radius + 1.0) / out.average_bin))
        ctx.update(average_every_steps=every, average_repeat=average // every,
                   average_bin=out.average_bin, average_nx=nx,
                   average_half=nx * out.average_bin / 2.0, average_cells=nx * nx,
                   average_bin_z=d.width)
    return ctx


def steady_state_context(scene: Scene, outputs: dict[str, Any]) -> dict[str, Any]:
    """in.drum.j2's chunked equilibrate run (stages.stop_when_steady): the steps between the
    steady-state checks and the grid a stop is aligned to (``outputs``: from
    :func:`outputs_context`)."""
    ctx: dict[str, Any] = {"stop_when_steady": scene.stages.stop_when_steady}
    if scene.stages.stop_when_steady:
        check = physics.steps(scene, scene.stages.steady_check)
        # equilibration may end only where production's dumps and averages start on their grid
        align = math.lcm(check, *(n for n in (outputs["dump_steps"], outputs["average_steps"])
                                  if n))
        ctx.update(steady_check_steps=check, steady_align_steps=align)
    return ctx


def resume_context(scene: Scene, step: int, restart_file: str,
                   stopped_at: int | None = None) -> dict[str, Any]:
    """The deck context of a run continued from the checkpoint ``restart_file`` written at
    ``step``: read the restart, issue the settings again, append the outputs, and run exactly
    the steps left of each stage. ``stopped_at``: the step at which the steady-state detector
    ended equilibration, once it has (the stage is then that long and no longer chunked)."""
    ctx = deck_context(scene)
    if stopped_at is not None and ctx["stop_when_steady"]:
        ctx.update(equilibrate_steps=stopped_at, stop_when_steady=False)
    eq, prod = ctx["equilibrate_steps"], ctx["production_steps"]
    ctx.update(resume=True, resume_step=step, restart_file=restart_file,
               equilibrate_run=max(0, eq - step), production_run=eq + prod - max(step, eq))
    return ctx


def deck_text(ctx: dict[str, Any]) -> str:
    """The deck (in.drum.j2) of a context from :func:`deck_context` or :func:`resume_context`."""
    return templates().get_template("in.drum.j2").render(**ctx)


def render_fragment(name: str, scene: Scene) -> str:
    """One fragment (``contact``, ``wall_smooth``, ...) of the deck of ``scene``, as text.

    Lets tests and notebooks build small systems with exactly the drum's physics lines.
    """
    return templates().get_template(f"fragments/{name}.j2").render(**deck_context(scene))


def render_deck(scene: Scene) -> str:
    """The LAMMPS input deck of ``scene`` as text."""
    return deck_text(deck_context(scene))


def drum_info(scene: Scene, ctx: dict[str, Any], config: Configuration) -> dict[str, Any]:
    """What the analysis needs to know about a run, without parsing the deck or the data file
    (``config``: the initial configuration written to data.drum)."""
    info = {
        "drumlmp_version": __version__,
        "scene_hash": scene_hash(scene),
        "radius": scene.drum.radius,
        "width": scene.drum.width,
        "axis": scene.drum.axis,
        "wall": scene.drum.wall,
        "omega": scene.drum.omega,
        "rotation_sense": "clockwise seen from +z",
        "frame": "drum" if ctx["drum_frame"] else "lab",
        "frame_note": ("positions and velocities in the dumps are in the drum frame: lab = "
                       "R(-omega*t) applied to them, plus the solid-body velocity "
                       "(omega*y, -omega*x) in lab coordinates; t = step*dt"
                       if ctx["drum_frame"] else "positions and velocities are lab values"),
        "drum_center": [0.0, 0.0],
        "box": [list(b) for b in config.box],
        "dt": scene.numerics.dt,
        "n_grains": config.n_grains,
        "n_wall_particles": config.n_wall,
        # <d^3> of the grains as data.drum holds them (the averages' volume fraction)
        "grain_d3_mean": grain_d3_mean(config),
        "cohesion_A": scene.cohesion.A,
        "cohesion_sigma": scene.cohesion.sigma,
        "production_start_step": ctx["equilibrate_steps"],
        "production_end_step": ctx["equilibrate_steps"] + ctx["production_steps"],
        "dump_file": rundir.DUMP if ctx["dump_steps"] else None,
        "dump_interval_steps": ctx["dump_steps"] or None,
        "averages_file": rundir.AVERAGES if ctx["average_steps"] else None,
        # samples per averaging interval: Nrepeat of the deck's fix ave/chunk (0: no averages)
        "average_samples": ctx["average_repeat"] if ctx["average_steps"] else 0,
    }
    if ctx["stop_when_steady"]:
        info["equilibrate"] = {"stop_when_steady": True, "max_steps": ctx["equilibrate_steps"],
                               "check_steps": ctx["steady_check_steps"],
                               "align_steps": ctx["steady_align_steps"]}
    if ctx["average_steps"]:
        info["averages_grid"] = {
            "nx": ctx["average_nx"], "ny": ctx["average_nx"], "bin": ctx["average_bin"],
            "xlo": -ctx["average_half"], "ylo": -ctx["average_half"],
            "depth": ctx["average_bin_z"], "interval_steps": ctx["average_steps"],
            "columns": ["xlab", "ylab", "vxlab", "vylab"],
        }
    return info


def check_run_dir(out: Path, overwrite: bool) -> None:
    """Refuse to write over a file, over a non-empty directory unless ``overwrite``, and, even
    with ``overwrite``, over anything drumlmp did not make or whose run is in progress."""
    out = Path(out)
    rundir.check_text(out, "run directory")
    if out.exists() and not out.is_dir():
        raise DrumlmpError(f"run directory {out}: exists and is not a directory")
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            raise DrumlmpError(f"run directory {out}: exists and is not empty "
                               "(choose another -o, or --force to replace it)")
    rundir.check_replaceable(out, "run directory", "run")


def write_run_directory(out: Path, files: dict[str, str], overwrite: bool = True,
                        outputs: tuple[str, ...] = rundir.RUN_OUTPUTS) -> Path:
    """Write ``files`` (name -> text) as the run directory ``out`` through
    :func:`drumlmp.rundir.write_owned` (a temporary sibling moved into place, with its
    ownership record listing ``files`` and the ``outputs`` its run writes). An existing
    ``out`` is replaced only when :func:`check_run_dir` allows it."""
    out = Path(out)
    check_run_dir(out, overwrite)

    def fill(tmp: Path) -> None:
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")

    return rundir.write_owned(out, "run", fill, what="run directory", outputs=outputs)


def render(scene: Scene, out_dir: Path | str | None = None, *, overwrite: bool = False,
           warm_start: Path | str | None = None) -> Path:
    """Write the run directory of ``scene`` (default ``runs/<name>-<hash>``) and return it.

    ``warm_start``: a finished run directory of the same drum whose last production frame
    is the new run's bed (:mod:`drumlmp.warmstart`; the settling stage is dropped).
    Everything is written to a temporary sibling first and moved into place at the end, so a
    failure leaves nothing half-written.
    """
    velocities, record = None, None
    if warm_start is not None:
        from drumlmp.warmstart import warm_configuration

        scene = scene.with_overrides({"fill.settle_time": 0.0})
    out = Path(out_dir) if out_dir is not None else default_run_dir(scene)
    check_run_dir(out, overwrite)
    ctx = deck_context(scene)
    config = build_configuration(scene)
    if warm_start is not None:
        config, velocities, record = warm_configuration(Path(warm_start), scene, config)
    info = drum_info(scene, ctx, config)
    DrumInfo.from_dict(info, f"{out / INFO}")  # the shape the analysis will read
    files = {
        SCENE: scene.to_toml(),
        DECK: deck_text(ctx),
        DATA: data_file_text(config, f"drumlmp {scene.scene.name}", velocities),
        INFO: json.dumps(info, indent=2) + "\n",
    }
    if record is not None:
        files[rundir.WARM_START] = json.dumps(record, indent=1) + "\n"
    return write_run_directory(out, files, overwrite)
