"""What the rotating-gravity frame leaves out, in units of g.

With ``drum.rotation = "gravity"`` (the paper's method) the drum stands still and gravity
turns; the frame's fictitious forces are dropped. They are, per unit mass: the centrifugal
force Omega^2 r, largest at the wall (Fr = R Omega^2 / g), and the Coriolis force 2 Omega u
on a grain moving at u relative to the drum, largest in the flowing layer. With a turning
wall (``"wall"``, lab frame) both act. Pure arithmetic; lengths d, times tau, g = 1.
"""

from __future__ import annotations

import math

FROUDE_WARNING = 1e-2  # Fr above this: the neglected centrifugal force is > 1 % of g
CORIOLIS_WARNING = 0.1  # 2 Omega u / g above this: the neglected Coriolis force is > 10 % of g


def neglected_forces(frame: str, radius: float, omega: float,
                     flow_speed: float | None = None) -> dict:
    """The frame's fictitious forces over g and whether the run leaves them out.

    ``frame``: drum.json's frame ("drum": rotating gravity, the forces are neglected; "lab":
    turning wall, they act). ``flow_speed`` [sqrt(gd)]: the fastest speed relative to the drum
    measured in the flowing layer (None: unknown; the scale sqrt(gR) is given beside it)."""
    fr = radius * omega * omega
    out = {
        "rotation": "gravity" if frame == "drum" else "wall",
        "neglected": frame == "drum",
        "centrifugal_at_wall_over_g": fr,
        "coriolis_scale_over_g": 2.0 * omega * math.sqrt(radius),  # u = sqrt(gR)
        "coriolis_flow_over_g": (2.0 * omega * flow_speed
                                 if flow_speed is not None and math.isfinite(flow_speed)
                                 else float("nan")),
    }
    out["warning"] = frame_warning(out) if out["neglected"] else None
    return out


def frame_warning(forces: dict) -> str | None:
    """One line when the neglected forces exceed FROUDE_WARNING or CORIOLIS_WARNING, else
    None (the measured Coriolis force when known, else its sqrt(gR) scale)."""
    coriolis = forces["coriolis_flow_over_g"]
    if not math.isfinite(coriolis):
        coriolis = forces["coriolis_scale_over_g"]
    parts = []
    if forces["centrifugal_at_wall_over_g"] > FROUDE_WARNING:
        parts.append(f"centrifugal force at the wall {forces['centrifugal_at_wall_over_g']:.3g} g")
    if coriolis > CORIOLIS_WARNING:
        parts.append(f"Coriolis force in the flow {coriolis:.3g} g")
    if not parts:
        return None
    return ("the rotating-gravity frame neglects a " + " and a ".join(parts)
            + "; the drum's own frame (drum.rotation = \"wall\") keeps them")
