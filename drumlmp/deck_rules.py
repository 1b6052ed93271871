"""The rules a deck adds to a valid scene: what :func:`drumlmp.scene.resolve` lets through but
a deck cannot say.

:func:`check_deck_rules` holds for every deck drumlmp renders (the LIGGGHTS deck builds on the
same context, drumlmp.render.deck_context): every output interval a whole number of time
steps, averages on a multiple of their sampling, at most :data:`MAX_ATOMS` atoms.
:func:`check_lammps_scene` adds what the LAMMPS deck does not have (LIGGGHTS's SJKR cohesion);
it is the lammps engine's scene check (drumlmp.engines.REGISTRY), as
``drumlmp.engines.liggghts.check_scene`` is LIGGGHTS's. drumlmp.render checks them before it
renders; a campaign checks each state point with them before it writes.
"""

from __future__ import annotations

from drumlmp import physics
from drumlmp.errors import SceneError
from drumlmp.scene import Scene

# Atoms (grains + wall grains) of the largest deck rendered: 9 times the paper's end-wall drum
# (1.16 M), about 1.5 GB of data file and as much memory to build it. Checked before anything
# is allocated; the scene ranges alone allow R = W = 5000 d, which needs terabytes.
MAX_ATOMS = 10_000_000


def whole_steps(scene: Scene, name: str, interval: float) -> int:
    """Steps of the interval ``interval`` [tau] of field ``name``; refuses one that is not a
    whole number of time steps."""
    n = physics.steps(scene, interval)
    if interval > 0 and abs(n * scene.numerics.dt - interval) > 1e-6 * interval:
        raise SceneError(f"scene field {name} = {interval!r} is not a whole number of time "
                         f"steps (numerics.dt = {scene.numerics.dt!r})")
    return n


def check_deck_rules(scene: Scene) -> None:
    """The rules of every deck drumlmp renders: at most MAX_ATOMS atoms, whole numbers of steps
    for every output interval, averages on a multiple of their sampling."""
    d, out = scene.drum, scene.output
    atoms = physics.grain_count(scene) + physics.wall_particle_count(scene)
    if atoms > MAX_ATOMS:
        raise SceneError(f"scene {scene.scene.name}: {atoms:.3g} atoms (drum.radius = "
                         f"{d.radius:g}, drum.width = {d.width:g}, grains.fill = "
                         f"{scene.grains.fill:g}) is more than drumlmp renders (at most "
                         f"{MAX_ATOMS:.0e} atoms, about 1.5 GB of data file)")
    for name, interval in (("stages.production", scene.stages.production),
                           ("output.thermo_interval", out.thermo_interval),
                           ("output.dump_interval", out.dump_interval),
                           ("output.restart_interval", out.restart_interval),
                           ("output.average_interval", out.average_interval)):
        whole_steps(scene, name, interval)
    if scene.stages.stop_when_steady:
        whole_steps(scene, "stages.steady_check", scene.stages.steady_check)
    average = physics.steps(scene, out.average_interval)
    if average:
        every = whole_steps(scene, "output.average_every", out.average_every)
        if average % every:
            raise SceneError(f"scene field output.average_interval = {out.average_interval!r} "
                             f"is not a multiple of output.average_every = "
                             f"{out.average_every!r}")


def check_lammps_scene(scene: Scene) -> None:
    """The lammps engine's rules: no LIGGGHTS SJKR cohesion, then :func:`check_deck_rules`."""
    if scene.liggghts.cohesion == "sjkr":
        raise SceneError("scene field liggghts.cohesion = 'sjkr' is LIGGGHTS's SJKR cohesion "
                         "model, which the LAMMPS deck does not have: run it with --engine "
                         "liggghts, or use the paper's Gaussian cohesion (cohesion.A) on LAMMPS")
    check_deck_rules(scene)
