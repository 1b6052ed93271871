"""Observables of one instant of the bed: what the run measures between equilibration chunks
and what the analysis records for every dump frame (the series behind the flow regime and
the errors of the time averages). Pure numpy; lengths d, velocities sqrt(gd), angles deg,
energies mgd.
"""

from __future__ import annotations

import numpy as np

from drumlmp.analysis.geometry import FieldBlocks, Grid, drum_to_lab
from drumlmp.analysis.observables import measure

PROFILE_REFINE = 4  # sub-rows per cell for the surface profile (as for the dumps)
FRAME_KEYS = ("theta_top", "theta_bottom", "delta_theta", "overall_angle",
              "flowing_layer_thickness", "theta_top_paper", "theta_bottom_paper",
              "delta_theta_paper")


def lab_observables(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                    d: np.ndarray, *, radius: float, width: float, omega: float,
                    A: float = 0.0, sigma: float = 0.01,
                    keys: tuple[str, ...] = FRAME_KEYS) -> dict[str, float]:
    """``keys`` of :func:`drumlmp.analysis.observables.measure` for one instant, from the
    lab-frame positions [d], velocities [sqrt(gd)] and diameters [d] of the mobile grains,
    binned on the analysis's 1 d grid exactly as one dump frame."""
    grid = Grid.for_drum(radius, width, 1.0)
    d3 = np.asarray(d, float) ** 3
    fields = FieldBlocks(grid, 1)
    profile = FieldBlocks(grid.refined_y(PROFILE_REFINE), 1)
    fields.add_frame(0, x, y, vx, vy, d3)
    profile.add_frame(0, x, y, None, None, d3)
    m = measure(fields.mean(), radius, omega, A, sigma, profile.mean(), PROFILE_REFINE)
    return {k: m.values[k] for k in keys}


def bed_observables(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                    d: np.ndarray, t: float, *, radius: float, width: float, omega: float,
                    drum_frame: bool, A: float = 0.0, sigma: float = 0.01) -> dict[str, float]:
    """Overall surface angle [deg] and flowing-layer thickness [d] of one instant.

    Positions [d] and velocities [sqrt(gd)] of the mobile grains, in the drum frame when
    ``drum_frame`` (rotating gravity; lab = R(-omega t) applied, plus the solid-body
    velocity), else lab values.
    """
    if drum_frame:
        x, y, vx, vy = drum_to_lab(x, y, vx, vy, t, omega)
    return lab_observables(x, y, vx, vy, d, radius=radius, width=width, omega=omega, A=A,
                           sigma=sigma, keys=("overall_angle", "flowing_layer_thickness"))


def kinetic_energy(vx: np.ndarray, vy: np.ndarray, vz: np.ndarray, mass: np.ndarray) -> float:
    """Translational kinetic energy [mgd] (the thermo column ``ke`` of the grains)."""
    return float(0.5 * np.sum(mass * (vx * vx + vy * vy + vz * vz)))


def drum_frame_kinetic_energy(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                              vz: np.ndarray, mass: np.ndarray, omega: float,
                              frame: str) -> float:
    """Kinetic energy [mgd] relative to the drum's solid-body rotation: the thermo ``ke`` of
    a rotating-gravity run (``frame`` "drum"); for lab-frame velocities (``frame`` "lab",
    the drum turning clockwise at ``omega``) the solid-body velocity (omega y, -omega x) is
    taken off first. Zero for a bed at rest in the drum."""
    if frame == "lab":
        vx, vy = vx - omega * y, vy + omega * x
    return kinetic_energy(vx, vy, vz, mass)
