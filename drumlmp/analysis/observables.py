"""All of the paper's observables from one mean field, and their jackknife errors.

:func:`measure` turns a :class:`MeanField` (and optionally a finer packing field for the
surface) into a :class:`Measurement`; :func:`measure_blocks` does it for the full data and
for every leave-one-block-out field, giving a standard error ``<key>_err`` for each scalar.
Definitions: :mod:`drumlmp.analysis.surface` and :mod:`drumlmp.analysis.flow`. Units: d,
tau, sqrt(gd); angles in degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drumlmp.analysis import flow, surface
from drumlmp.analysis.geometry import FieldBlocks, MeanField, jackknife_error

SCALARS = ("theta_top", "theta_bottom", "delta_theta", "overall_angle", "theta_local",
           "theta_top_paper", "theta_bottom_paper", "delta_theta_paper", "slope_break_x",
           "vortex_x", "vortex_y", "vortex_r", "delta", "delta_over_R",
           "flowing_layer_thickness", "plug_w", "plug_w_shear", "plug_w_eq8", "plug_w_eq8_overall",
           "mass_flux_down", "mass_flux_up", "mass_flux_imbalance", "phi_bulk",
           "surface_r_s", "max_shear_rate")


@dataclass
class Measurement:
    """One estimate of every observable (scalars in ``values``) plus the profiles behind it."""

    field: MeanField
    x: np.ndarray  # column centres [d]
    h: np.ndarray  # surface height [d]
    angles: surface.SurfaceAngles
    regions: surface.SlopeRegions
    core: flow.Core
    radial: flow.RadialProfile
    mask: np.ndarray
    values: dict[str, float]


def measure(field: MeanField, radius: float, omega: float, A: float = 0.0,
            sigma: float = 0.01, profile: MeanField | None = None, window: int = 1,
            shape_threshold: float = surface.SHAPE_THRESHOLD_DEG) -> Measurement:
    """Every scalar observable of one mean field (see module docstring).

    ``profile``: packing on the same columns with rows refined ``window`` times (dumps), used
    for the surface profile; default: the field itself.
    """
    g = field.grid
    phi_bulk = surface.bulk_packing(g, field.phi, radius)
    pg, pphi = (profile.grid, profile.phi) if profile is not None else (g, field.phi)
    x = g.xc
    h = np.full(g.nx, np.nan)
    for _ in range(3):
        values, ys = surface.column_profiles(pg, pphi, window if profile is not None else 1)
        h = surface.surface_profile(x, ys, values, phi_bulk, radius)
        new_bulk = surface.bulk_packing(g, field.phi, radius, x, h)
        if not np.isfinite(new_bulk) or abs(new_bulk - phi_bulk) < 1e-9:
            break
        phi_bulk = new_bulk
    angles = surface.surface_angles(x, h, shape_threshold)
    regions = surface.slope_regions(x, h, radius, threshold=shape_threshold)
    mask = flow.bed_mask(field, x, h, phi_bulk, radius)
    core = flow.find_core(field, mask)
    delta = surface.distance_to_surface(core.x, core.y, x, h)
    prof = flow.radial_profile(field, core, radius, omega, x, h)
    down, up, imbalance = flow.mass_fluxes(prof, radius)
    thickness, r_f = flow.flowing_layer(prof, omega, radius)
    w, gmax = flow.plug_thickness(prof, r_f)
    chord = angles.x_b - angles.x_a if np.isfinite(angles.x_a) else float("nan")
    # the surface point above the core: where the line from the axis crosses the surface
    x_above = prof.r_s * prof.ux if np.isfinite(prof.r_s) else core.x
    theta_local = surface.local_angle(x, h, x_above, chord / 6.0 if np.isfinite(chord) else 0)
    values = {
        "theta_top": angles.theta_top, "theta_bottom": angles.theta_bottom,
        "delta_theta": angles.delta_theta, "overall_angle": angles.overall_angle,
        "theta_local": theta_local,
        "theta_top_paper": regions.theta_top, "theta_bottom_paper": regions.theta_bottom,
        "delta_theta_paper": regions.delta_theta, "slope_break_x": regions.x_break,
        "vortex_x": core.x, "vortex_y": core.y, "vortex_r": core.r if core.found else math.nan,
        "delta": delta, "delta_over_R": delta / radius,
        "flowing_layer_thickness": thickness, "plug_w": w,
        "plug_w_shear": flow.plug_thickness_shear(prof, r_f),
        "plug_w_eq8": flow.plug_eq8(A, sigma, theta_local),
        "plug_w_eq8_overall": flow.plug_eq8(A, sigma, angles.overall_angle),
        "mass_flux_down": down, "mass_flux_up": up, "mass_flux_imbalance": imbalance,
        "phi_bulk": phi_bulk, "surface_r_s": prof.r_s, "max_shear_rate": gmax,
    }
    return Measurement(field, x, h, angles, regions, core, prof, mask,
                       {k: float(v) for k, v in values.items()})


@dataclass
class BlockMeasurement:
    """The full-data measurement, its jackknife partners and the per-key errors."""

    full: Measurement
    parts: list[Measurement]
    errors: dict[str, float]


def measure_blocks(fields: FieldBlocks, radius: float, omega: float, A: float = 0.0,
                   sigma: float = 0.01, profile: FieldBlocks | None = None, window: int = 1,
                   shape_threshold: float = surface.SHAPE_THRESHOLD_DEG) -> BlockMeasurement:
    """:func:`measure` on the full data and on each leave-one-block-out field (jackknife)."""
    def one(drop: int | None) -> Measurement:
        return measure(fields.mean(drop), radius, omega, A, sigma,
                       profile.mean(drop) if profile is not None else None, window,
                       shape_threshold)

    full = one(None)
    used = fields.used_blocks()
    parts = [one(int(b)) for b in used] if len(used) >= 2 else []
    errors = {k: jackknife_error(full.values[k], [p.values[k] for p in parts])
              for k in SCALARS}
    return BlockMeasurement(full, parts, errors)
