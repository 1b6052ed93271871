"""Numbers that follow from a scene: contact time, restitution, grain count, Froude number,
cohesive forces, stability bound and cost. Pure functions of the scene, no LAMMPS.

Units: m = d = g = 1 (mass and diameter of a grain, gravity); time in tau = sqrt(d/g).

physics sits below drumlmp.scene (the scene's rules use it) and imports nothing of it, not even
as a type: the functions take any :class:`SceneLike`, which drumlmp.scene.Scene
is.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Protocol

# one pair of thresholds for `drumlmp info`, the estimate and every run's summary.json
from drumlmp.analysis.frame_forces import (  # noqa: F401
    CORIOLIS_WARNING,
    FROUDE_WARNING,
    frame_warning,
    neglected_forces,
)


class SceneLike(Protocol):
    """What physics reads of a scene (drumlmp.scene.Scene is one): its sections, read as
    attributes (``scene.drum.radius``, ``scene.numerics.dt``, ...), and the walls' cohesion."""

    @property
    def drum(self) -> Any: ...  # radius, width, omega, rotation, axis, wall, wall_particle_diameter
    @property
    def grains(self) -> Any: ...  # fill, packing, polydispersity
    @property
    def contact(self) -> Any: ...  # kn, gamma_n
    @property
    def cohesion(self) -> Any: ...  # A, sigma
    @property
    def fill(self) -> Any: ...  # settle_time
    @property
    def stages(self) -> Any: ...  # equilibrate, production
    @property
    def numerics(self) -> Any: ...  # dt, min_steps_per_collision
    @property
    def wall_A(self) -> float: ...  # cohesion.wall_A, or cohesion.A when unset

GRAIN_DENSITY = 6.0 / math.pi  # a grain of diameter 1 has mass 1
# Cost is counted in grain-steps: the rough wall's grains are frozen and wall-wall pairs are
# left out of the neighbour lists, so they add little (drumlmp.estimate). The default is the
# mini drum's own rate without cohesion (its 580 000 steps of 1782 grains took 140 s); larger
# and cohesive beds run at 3.5-5 M per second (`drumlmp estimate` measures this machine).
DEFAULT_GRAIN_STEPS_PER_CORE_SECOND = 7.4e6


def collision_time(kn: float, gamma_n: float, m_eff: float = 0.5) -> float:
    """Duration of a damped Hookean contact, t_c = pi / sqrt(kn/m_eff - gamma_n^2/4) [tau].

    The dashpot force is m_eff*gamma_n*v_n (paper Eq. 1 with m_eff = m/2), so the overlap obeys
    x'' + gamma_n x' + (kn/m_eff) x = 0. Returns inf for an overdamped contact.
    """
    w2 = kn / m_eff - gamma_n**2 / 4.0
    return math.pi / math.sqrt(w2) if w2 > 0 else math.inf


def restitution(kn: float, gamma_n: float, m_eff: float = 0.5) -> float:
    """Normal coefficient of restitution e_n = exp(-gamma_n t_c / 2) of the Hookean contact."""
    tc = collision_time(kn, gamma_n, m_eff)
    return math.exp(-gamma_n * tc / 2.0) if math.isfinite(tc) else 0.0


def cohesion_force(r: float, A: float, sigma: float, rc: float) -> float:
    """Radial force of the Gaussian well (paper Eq. 4), positive = repulsive, at centre distance r.

    U(r) = -A exp(-(rc - r)^2 / sigma^2);  F_r = -dU/dr = 2A (rc - r)/sigma^2 exp(...)
    """
    u = rc - r
    return 2.0 * A * u / sigma**2 * math.exp(-(u / sigma) ** 2)


def pull_off_at_contact(A: float, sigma: float) -> float:
    """Attraction of two touching grains (r = d, rc = d - sigma): 2A/(e sigma) [mg]."""
    return 2.0 * A / (math.e * sigma)


def max_cohesive_force(A: float, sigma: float) -> float:
    """Largest attraction of the well, at r = rc + sigma/sqrt(2): sqrt(2/e) A/sigma [mg]."""
    return math.sqrt(2.0 / math.e) * A / sigma


def mean_cubed_diameter(polydispersity: float) -> float:
    """<d^3> for diameters uniform in [1-p, 1+p]: 1 + p^2."""
    return 1.0 + polydispersity**2


def smallest_mass(polydispersity: float) -> float:
    """Mass [m] of the smallest grain, diameter 1 - p."""
    return (1.0 - polydispersity) ** 3


def sjkr_area(delta: float, ri: float, rj: float | None = None) -> float:
    """LIGGGHTS 3.8's SJKR contact area at overlap ``delta`` of a sphere of radius ``ri`` with
    a sphere of radius ``rj`` (``None``: with a primitive wall), as src/cohesion_model_sjkr.h
    computes it."""
    if rj is None:
        r = ri - delta
        return math.pi * (ri * ri - r * r)
    r = ri + rj - delta
    return -math.pi / 4 * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / (r * r)


def sjkr_rest_overlap(kn: float, kc: float, ri: float, rj: float | None = None) -> float:
    """The overlap at which a Hooke spring kn delta balances the SJKR pull kc A(delta) under no
    load (0 when the pull never wins: kc <= kn / (2 pi R*))."""
    def net(delta: float) -> float:
        return kn * delta - kc * sjkr_area(delta, ri, rj)

    lo, hi = 1e-12, (ri if rj is None else min(ri, rj))  # net < 0 just above 0 iff pulled in
    if kc <= 0 or net(lo) >= 0:
        return 0.0
    if net(hi) < 0:
        return math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if net(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def sjkr_contacts(scene: SceneLike) -> list[tuple[str, float, float | None]]:
    """(name, ri, rj) of each kind of contact the drum has, with its largest grains (rj None:
    a flat wall)."""
    d = scene.drum
    r = 0.5 * (1.0 + scene.grains.polydispersity)
    out: list[tuple[str, float, float | None]] = [("two grains", r, r)]
    if d.wall == "particles":
        out.append(("a grain and a wall grain", r, 0.5 * d.wall_particle_diameter))
    if d.wall == "smooth" or d.axis == "endwalls":
        out.append(("a grain and a flat wall", r, None))
    return out


def max_stable_dt(scene: SceneLike) -> float:
    """Largest time step allowed: (pi / omega_max) / min_steps_per_collision [tau].

    omega_max is the undamped frequency of the stiffest, lightest contact: two of the smallest
    grains (m_eff = m_min/2), with the cohesive well's curvature 2A/sigma^2 added to kn.
    """
    c, coh = scene.contact, scene.cohesion
    well = 2.0 * max(coh.A, scene.wall_A) / coh.sigma**2
    m_eff = smallest_mass(scene.grains.polydispersity) / 2.0
    omega_max = math.sqrt((c.kn + well) / m_eff)
    return math.pi / omega_max / scene.numerics.min_steps_per_collision


def drum_volume(scene: SceneLike) -> float:
    """Inner volume of the drum, pi R^2 W [d^3]."""
    return math.pi * scene.drum.radius**2 * scene.drum.width


def grain_count(scene: SceneLike) -> int:
    """N = fill * V_drum * packing / <v_grain>."""
    g = scene.grains
    v_grain = math.pi / 6.0 * mean_cubed_diameter(g.polydispersity)
    return max(1, round(g.fill * drum_volume(scene) * g.packing / v_grain))


def wall_lattice(scene: SceneLike) -> tuple[int, int]:
    """(grains around, layers along z) of the rough wall; spacing >= one wall-grain diameter."""
    d = scene.drum
    dw = d.wall_particle_diameter
    around = int(math.floor(2.0 * math.pi * (d.radius + dw / 2.0) / dw))
    layers = max(1, int(math.floor(d.width / dw)))
    return around, layers


def wall_particle_count(scene: SceneLike) -> int:
    """Frozen grains of the rough wall (0 for a smooth wall)."""
    if scene.drum.wall != "particles":
        return 0
    around, layers = wall_lattice(scene)
    return around * layers


def steps(scene: SceneLike, duration: float) -> int:
    """Number of time steps covering ``duration`` tau (rounded to the nearest step)."""
    return int(round(duration / scene.numerics.dt))


@dataclass(frozen=True)
class SceneNumbers:
    """What `drumlmp info` prints (times in tau, forces in mg, cost in core-hours)."""

    grains: int
    wall_particles: int
    collision_time: float
    steps_per_collision: float
    restitution: float
    froude: float
    coriolis_ratio: float
    cohesive_length: float
    pull_off_at_contact: float
    max_cohesive_force: float
    max_stable_dt: float
    total_steps: int
    grain_steps: float
    core_hours: float

    def as_dict(self) -> dict:
        return asdict(self)


def scene_numbers(scene: SceneLike, grain_steps_per_core_second: float | None = None
                  ) -> SceneNumbers:
    """Everything `drumlmp info` prints."""
    c, d = scene.contact, scene.drum
    tc = collision_time(c.kn, c.gamma_n)
    n, nw = grain_count(scene), wall_particle_count(scene)
    total = sum(steps(scene, t) for t in (scene.fill.settle_time, scene.stages.equilibrate,
                                          scene.stages.production))
    rate = grain_steps_per_core_second or DEFAULT_GRAIN_STEPS_PER_CORE_SECOND
    grain_steps = float(n) * total
    fmax = max_cohesive_force(scene.cohesion.A, scene.cohesion.sigma)
    return SceneNumbers(
        grains=n,
        wall_particles=nw,
        collision_time=tc,
        steps_per_collision=tc / scene.numerics.dt,
        restitution=restitution(c.kn, c.gamma_n),
        froude=d.radius * d.omega**2,
        # Coriolis acceleration 2 Omega v of a grain at the speed scale v = sqrt(gR), over g
        coriolis_ratio=2.0 * d.omega * math.sqrt(d.radius),
        cohesive_length=fmax,  # pull-off force over mg, in d
        pull_off_at_contact=pull_off_at_contact(scene.cohesion.A, scene.cohesion.sigma),
        max_cohesive_force=fmax,
        max_stable_dt=max_stable_dt(scene),
        total_steps=total,
        grain_steps=grain_steps,
        core_hours=grain_steps / rate / 3600.0,
    )


def frame_warnings(scene: SceneLike, numbers: SceneNumbers) -> list[str]:
    """Why the rotating-gravity frame may be a poor approximation for this scene."""
    if scene.drum.rotation != "gravity":
        return []
    out = []
    if numbers.froude > FROUDE_WARNING:
        out.append(f"Fr = R*Omega^2/g = {numbers.froude:.3g} > {FROUDE_WARNING:g}: the rotating "
                   "gravity frame neglects a centrifugal force of that size; consider "
                   "drum.rotation = \"wall\"")
    if numbers.coriolis_ratio > CORIOLIS_WARNING:
        out.append(f"2*Omega*sqrt(gR)/g = {numbers.coriolis_ratio:.3g} > {CORIOLIS_WARNING:g}: "
                   "Coriolis forces neglected by the rotating-gravity frame may matter; consider "
                   "drum.rotation = \"wall\"")
    return out


def campaign_frame_warning(scenes: list[SceneLike]) -> str | None:
    """One line for a set of state points (a campaign) when any of them lies past the
    rotating-gravity frame's validity (:func:`frame_warnings`), with how many and how far;
    None when none does. Said before core-hours are spent (``estimate``, ``sweep``)."""
    past = []
    for scene in scenes:
        d = scene.drum
        if d.rotation != "gravity":
            continue
        forces = neglected_forces("drum", d.radius, d.omega)  # the analysis's own formulas
        if frame_warning(forces) is not None:
            past.append((forces["centrifugal_at_wall_over_g"],
                         forces["coriolis_scale_over_g"]))
    if not past:
        return None
    fr = max(p[0] for p in past)
    co = max(p[1] for p in past)
    return (f"{len(past)} of {len(scenes)} state point(s) run in the rotating-gravity frame "
            f"past its validity (Fr up to {fr:.3g}, limit {FROUDE_WARNING:g}; Coriolis scale "
            f"2*Omega*sqrt(gR)/g up to {co:.3g}, limit {CORIOLIS_WARNING:g}): the neglected "
            "forces change the surface there; consider drum.rotation = \"wall\" "
            "(docs/paper.md, the frame study)")
