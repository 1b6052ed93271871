"""Drum frame and lab frame in OVITO: a pipeline modifier for the ``ovito`` Python module.

OVITO opens a run's dump as it is written: ``dump.grains.lammpstrj`` holds positions and
velocities in the frame drum.json names, the drum frame when gravity turns (``rotation =
"gravity"``, the default; the wall stands still and gravity turns) and the lab frame when the
wall turns (``rotation = "wall"``). :func:`frame_modifier` turns each OVITO frame into the
other frame with the same transform as the analysis (:mod:`drumlmp.analysis.geometry`):
beta = -Omega t with t = step * dt, r_lab = R(beta) r_drum, v_lab = R(beta) v_drum +
(Omega y_lab, -Omega x_lab)::

    from ovito.io import import_file
    from drumlmp.analysis.ovito_frames import frame_modifier
    pipeline = import_file("RUNDIR/dump.grains.lammpstrj")
    pipeline.modifiers.append(frame_modifier("RUNDIR", "lab"))

This module does not import ``ovito`` (an optional extra: ``pip install 'drumlmp[ovito]'``);
the modifier only uses the DataCollection that OVITO hands it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from drumlmp.analysis.geometry import drum_to_lab, lab_to_drum
from drumlmp.analysis.readers import load_run_info
from drumlmp.errors import DrumlmpError

FRAMES = ("lab", "drum")


def frame_modifier(run_dir: Path | str, frame: str = "lab") -> Callable[[int, Any], None]:
    """An OVITO Python modifier showing the run's dump in ``frame`` ("lab" or "drum").

    It reads Omega, dt and the dump's frame from RUNDIR/drum.json, and the step of each
    frame from OVITO's ``Timestep`` attribute; it rewrites Position, Velocity and Velocity
    Magnitude (z is the drum axis and does not change). A no-op when the dump already is in
    ``frame``.
    """
    if frame not in FRAMES:
        raise DrumlmpError(f"frame {frame!r}: choose lab or drum")
    info = load_run_info(Path(run_dir))
    transform = drum_to_lab if frame == "lab" else lab_to_drum
    omega, dt, same = info.omega, info.dt, info.frame == frame

    def modify(_frame: int, data: Any) -> None:
        if same:
            return
        t = float(data.attributes["Timestep"]) * dt
        particles = data.particles_
        pos = np.asarray(particles.positions, np.float64)
        if "Velocity" in particles:
            vel = np.asarray(particles.velocities, np.float64)
        else:
            vel = np.zeros_like(pos)
        x, y, vx, vy = transform(pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1], t, omega)
        particles_pos = particles.positions_
        particles_pos[:, 0], particles_pos[:, 1] = x, y
        if "Velocity" in particles:
            particles_vel = particles.velocities_
            particles_vel[:, 0], particles_vel[:, 1] = vx, vy
            if "Velocity Magnitude" in particles:
                particles["Velocity Magnitude_"][:] = np.sqrt(vx**2 + vy**2 + vel[:, 2]**2)
        data.attributes["drumlmp frame"] = frame

    return modify


__all__ = ["FRAMES", "frame_modifier"]
