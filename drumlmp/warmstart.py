"""Warm starts: a new run begins from the flowing bed a finished run of the same drum ended with.

A campaign's state points differ in Omega or A but share the drum; equilibrating each from a
poured, settled bed repeats most of the same relaxation. ``drumlmp render SCENE --warm-start
RUN_DIR`` (and a campaign's ``warm_start``) writes the new run's data file from RUN_DIR's last
production frame instead:

- positions in the lab frame at that frame's time t (gravity -y), the rough wall's grains
  turned with the drum, R(-Omega_src t) applied to RUN_DIR's own wall grains, so that every
  grain keeps its place against the wall;
- velocities relative to the drum (the source's solid-body rotation taken out), plus the new
  run's solid-body rotation when it turns its wall (``drum.rotation = "wall"``, lab frame);
  spins start at zero;
- the settling stage is dropped (``fill.settle_time = 0``, written into the run's scene.toml)
  and rotation starts at once; ``warm_start.json`` records the source, its step and time,
  and what was carried over.

The source must be a run directory drumlmp made (its ownership record), marked done, with a
production frame, and of the same drum: radius, width, ends, wall, grain count and sizes.
Units: d, tau, sqrt(gd).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from drumlmp import rundir
from drumlmp.errors import DrumlmpError
from drumlmp.packing import GRAIN_TYPE, WALL_TYPE, Configuration, read_data_file
from drumlmp.scene import Scene, load_scene

RECORD = rundir.WARM_START
SAME_DRUM = ("drum.radius", "drum.width", "drum.axis", "drum.wall", "drum.wall_particle_diameter",
             "grains.polydispersity", "grains.fill", "grains.packing")


def _field(scene: Scene, dotted: str) -> Any:
    section, key = dotted.split(".")
    return getattr(getattr(scene, section, None), key, None)


def check_source(source: Path, scene: Scene) -> Scene:
    """The source run's scene, once ``source`` is a finished run directory drumlmp made of
    the same drum as ``scene``; otherwise one line naming what is wrong."""
    source = Path(source)
    if source.is_symlink() or not rundir.is_run_dir(source):
        raise DrumlmpError(f"--warm-start {source}: not a run directory")
    if not rundir.is_ours(source):
        raise DrumlmpError(f"--warm-start {source}: holds files drumlmp did not write (its "
                           "ownership record does not list them): not a run to start from")
    if rundir.status(source) != "done":
        raise DrumlmpError(f"--warm-start {source}: its run is not done "
                           f"({rundir.status(source)})")
    src_scene = load_scene(str(source / rundir.SCENE))
    for name in SAME_DRUM:
        a, b = _field(src_scene, name), _field(scene, name)
        if a != b:
            raise DrumlmpError(f"--warm-start {source}: another drum ({name} = {a!r} there, "
                               f"{b!r} here)")
    return src_scene


def warm_configuration(source: Path, scene: Scene, cold: Configuration
                       ) -> tuple[Configuration, np.ndarray, dict]:
    """The configuration and velocities (n, 3) of the new run, in the order of ``cold`` (the
    scene's own built configuration: its box, atom count and types), and the record."""
    from drumlmp.analysis.frames import iter_frames
    from drumlmp.analysis.runinfo import load_run_info

    src_scene = check_source(source, scene)
    info = load_run_info(Path(source))
    last = None
    for frame in iter_frames(info):
        last = frame
    if last is None:
        raise DrumlmpError(f"--warm-start {source}: its dump holds no production frame")
    src_data = read_data_file(Path(source) / rundir.DATA)
    wall = src_data.types == WALL_TYPE
    n_grains, n_wall = int(np.count_nonzero(~wall)), int(np.count_nonzero(wall))
    if last.n != n_grains or n_grains != cold.n_grains or n_wall != cold.n_wall:
        raise DrumlmpError(f"--warm-start {source}: {last.n} grains in its last frame and "
                           f"{n_grains} + {n_wall} wall grains in its data file, {cold.n_grains}"
                           f" + {cold.n_wall} here")
    omega_src, t = float(src_scene.drum.omega), float(last.time)
    beta = -omega_src * t  # the drum's turn since rotation started (clockwise)
    c, s = math.cos(beta), math.sin(beta)
    wall_xyz = src_data.positions[wall].copy()
    wx, wy = wall_xyz[:, 0].copy(), wall_xyz[:, 1].copy()
    wall_xyz[:, 0], wall_xyz[:, 1] = c * wx - s * wy, s * wx + c * wy
    grains = last.positions()
    v = last.velocities()
    # relative to the drum: v_lab - (Omega y, -Omega x) (drumlmp.analysis.geometry)
    v[:, 0] -= omega_src * grains[:, 1]
    v[:, 1] += omega_src * grains[:, 0]
    omega_new = float(scene.drum.omega)
    if scene.drum.rotation == "wall":
        v[:, 0] += omega_new * grains[:, 1]
        v[:, 1] -= omega_new * grains[:, 0]
    positions = np.vstack([grains, wall_xyz])
    diameters = np.concatenate([2.0 * last.radius, src_data.diameters[wall]])
    types = np.concatenate([np.full(n_grains, GRAIN_TYPE), np.full(n_wall, WALL_TYPE)])
    velocities = np.vstack([v, np.zeros((n_wall, 3))])
    (xlo, xhi), (ylo, yhi), _ = cold.box
    inside = ((positions[:, 0] > xlo) & (positions[:, 0] < xhi)
              & (positions[:, 1] > ylo) & (positions[:, 1] < yhi))
    if not inside.all():
        raise DrumlmpError(f"--warm-start {source}: {int((~inside).sum())} grains of its last "
                           "frame lie outside this drum's box")
    config = Configuration(positions=positions, diameters=diameters, types=types, box=cold.box)
    record = {"source": str(Path(source).resolve()), "source_step": int(last.step),
              "source_time": t, "source_omega": omega_src,
              "source_cohesion_A": float(src_scene.cohesion.A),
              "source_rotation": src_scene.drum.rotation,
              "drum_turned_rad": beta, "grains": n_grains, "wall_grains": n_wall,
              "velocities": "relative to the drum, plus this run's solid-body rotation when "
                            "its wall turns; spins 0",
              "settle_time": 0.0}
    return config, velocities, record


__all__ = ["RECORD", "SAME_DRUM", "check_source", "warm_configuration"]
