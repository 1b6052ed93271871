"""The micro-physics of softened cohesive contacts: a grain, or a vertical column of grains,
resting on a frozen wall grain under gravity, measured in LAMMPS with a drum's own contact
lines, against the well's law written here independently of the pair style.

The well (paper Eqs. 3-4, docs/model.md): U = -A exp(-(sigma - delta)^2/sigma^2) at overlap
delta (r = d - delta, rc = d - sigma); its attraction a(delta) = 2A (sigma - delta)/sigma^2
exp(-(sigma - delta)^2/sigma^2) (negative, i.e. repulsive, past delta = sigma). The resting
overlap of a contact carrying n grains solves k_n delta = n m g + a(delta)
(:func:`resting_overlap`, brentq); the pull-off is the largest tension a(delta) - k_n max(delta,
0) along the opening path from the resting overlap to separation (:func:`pull_off`, found
numerically); touching grains pull with 2A/(e sigma).

:func:`measure` runs one case (a :class:`ContactCase`: k_n, dt, gamma_n, A, sigma and the
rendered ``contact`` fragment of a deck; ``load_grains`` grains stacked on the wall grain):

- the resting overlap delta of every contact, once settled (fix viscous, then without it), from
  the grain positions; the bottom contact carries the weight of all ``load_grains`` grains;
- at rest: the bottom pair's energy (compute pair/local eng, the pair style's single()) over -A,
  the well depth the pair sees, and its force against the weight it carries;
- the pull-off: gravity is then turned smoothly from +1 to -1.5 F_c/load_grains (F_c = 2A/(e
  sigma)), so the column pulls on the bottom contact until it lets go; pulloff_measured is the
  largest tension of that contact over the run (the frozen grain's force before fix freeze
  zeroes it, every step), pulloff_load the weight load_grains*|g| at that step (it differs from
  the pair's tension by the column's m*a; pulloff_load_plus_inertia adds the quasi-static one,
  :func:`column_inertia`).

The caller gives the contact (the scene's numbers and its rendered fragment, with e_n and the
steps per collision of drumlmp.physics) and the LAMMPS factory (drumlmp.lammps_env.open_lammps):
the analysis imports neither the scene, the renderer nor LAMMPS. Units: d, m, tau, mg (the
weight of a grain is 1).
"""

from __future__ import annotations

import csv
import math
import textwrap
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

G = 1.0  # gravity, mg units: the weight of a grain is 1
DENSITY = 6.0 / math.pi  # grains of diameter 1 and mass 1 (the weights above)
LOADS = (1, 60)  # a grain under its own weight; the bottom of a column of 60 grains


# --- the well's law and the static balance (independent of the pair style) ----------------

def attraction(delta: float, A: float, sigma: float) -> float:
    """Attraction of the well at overlap delta (> 0 pulls the grains together) [mg]."""
    x = (sigma - delta) / sigma
    return 2.0 * A / sigma * x * math.exp(-x * x)


def well_depth_seen(delta: float, sigma: float) -> float:
    """-U(delta)/A: the fraction of the well's depth the pair sits in at overlap delta."""
    return math.exp(-(((sigma - delta) / sigma) ** 2))


def resting_overlap(kn: float, A: float, sigma: float, load: float) -> float:
    """The overlap delta > 0 of a contact carrying ``load`` (mg) at rest:
    k_n delta = load + a(delta), unique while k_n exceeds the well's steepest slope."""
    from scipy.optimize import brentq

    steepest = 4.0 * A / sigma**2 * math.exp(-1.5)  # max of da/d(delta), at x^2 = 3/2
    if not kn > steepest:
        raise ValueError(f"k_n = {kn:g} mg/d is not above the well's steepest slope "
                         f"{steepest:g}: the resting overlap is not unique")
    reach = math.sqrt(2.0 / math.e) * A / sigma  # the largest attraction
    hi = (load + reach) / kn * 1.001 + 1e-12
    return brentq(lambda d: kn * d - load - attraction(d, A, sigma), 0.0, hi,
                  xtol=1e-16, rtol=4 * np.finfo(float).eps)


def pull_off(kn: float, A: float, sigma: float, delta_rest: float) -> float:
    """The largest tension a(delta) - k_n max(delta, 0) the contact holds on its way from the
    resting overlap out to the well's edge (3 sigma past contact): the pull-off."""
    from scipy.optimize import minimize_scalar

    def tension(d: float) -> float:
        return attraction(d, A, sigma) - kn * max(d, 0.0)

    grid = np.linspace(-3.0 * sigma, delta_rest, 30001)
    values = np.array([tension(d) for d in grid])
    k = int(np.argmax(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = minimize_scalar(lambda d: -tension(d), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-15})
    return max(-best.fun, values[k])


def column_inertia(n: int, kn: float, g_end: float, duration: float, s: float) -> float:
    """Sum of m a_j over the column at ramp fraction s, if it follows gravity quasi-statically:
    contact i carries n - i + 1 weights, so grain j sits C_j = sum_(i<=j) (n - i + 1) g / k_n
    lower than at g = 0 and accelerates by -C_j g''/k_n; the bottom contact's tension is then
    the weight n m |g| plus g'' sum_j C_j / k_n (m = 1). The ramp g(s) = G + (g_end - G)
    (s - sin(2 pi s)/(2 pi)) over ``duration``; held at g_end (s >= 1) nothing accelerates."""
    if s >= 1.0:
        return 0.0
    c = np.cumsum(n - np.arange(n)).sum()
    g2 = (g_end - G) * 2.0 * math.pi / duration**2 * math.sin(2.0 * math.pi * s)
    return float(g2 * c / kn)


def settle_steps(omega1: float, dt: float) -> int:
    """Steps of fix viscous at rate 2 omega1 that settle the column to exp(-40), round-off."""
    return int(math.ceil(40.0 / (omega1 * dt)))


# --- the measurement ----------------------------------------------------------------------

@dataclass(frozen=True)
class ContactCase:
    """One contact to measure: a deck's ``contact`` fragment (the pair style and its
    coefficients, as rendered) with its numbers, and what drumlmp.physics says of it."""

    campaign: str
    kn: float  # [mg/d]
    dt: float  # [tau]
    gamma_n: float  # [1/tau]
    A: float  # well depth [mgd]
    sigma: float  # well width [d]
    skin: float  # neighbour skin [d]
    contact_lines: str  # LAMMPS commands: pair_style, pair_coeff, ...
    e_n: float  # restitution of the grain-grain contact
    steps_per_collision: float

    @classmethod
    def from_scene(cls, campaign: str, scene, contact_lines: str, *, e_n: float,
                   steps_per_collision: float) -> ContactCase:
        """The case of a resolved scene (read through its contact, numerics and cohesion
        sections) and its rendered ``contact`` fragment."""
        return cls(campaign, scene.contact.kn, scene.numerics.dt, scene.contact.gamma_n,
                   scene.cohesion.A, scene.cohesion.sigma, scene.numerics.skin,
                   contact_lines, e_n, steps_per_collision)


@dataclass
class Row:
    kn: float
    dt: float
    gamma_n: float
    A: float
    load_grains: int
    overlap: float  # bottom contact at rest, measured [d]
    overlap_analytic: float  # from the static balance [d]
    overlap_over_sigma: float
    overlap_rel_error: float  # measured / analytic - 1, bottom contact
    overlap_max_rel_error: float  # the same, worst contact of the column
    well_depth_seen_over_A: float  # -U/A of the bottom pair at rest, from single()
    well_depth_analytic_over_A: float  # exp(-(sigma - delta)^2/sigma^2) at the analytic delta
    cohesion_at_rest: float  # the well's attraction at the analytic resting overlap [mg]
    force_at_rest_over_load: float  # single()'s pair force at rest / the weight carried
    pulloff_measured: float  # largest tension of the bottom contact over the pull [mg]
    pulloff_analytic: float  # largest tension along the opening path, static [mg]
    pulloff_load: float  # load_grains * |g| at the step of largest tension [mg]
    pulloff_load_plus_inertia: float  # the same plus the column's quasi-static m*a [mg]
    released: bool  # the bottom contact let go (gap past the well's reach at the end)
    release_speed: float  # opening speed of the bottom contact at the step of largest tension
    e_n: float  # restitution of the campaign's grain-grain contact
    steps_per_collision: float


FIELDS = list(Row.__dataclass_fields__)


def measure(case: ContactCase, load_grains: int, open_lammps: Callable[[], Any]) -> Row:
    """One case in a fresh LAMMPS (``open_lammps()``, closed here): ``load_grains`` grains
    stacked on a frozen wall grain (see the module docstring)."""
    kn, dt, A, sigma = case.kn, case.dt, case.A, case.sigma
    n = load_grains
    # lowest mode of n equal masses on springs k_n, fixed at the bottom and free at the top
    omega1 = 2.0 * math.sqrt(kn) * math.sin(math.pi / (2 * (2 * n + 1)))
    gamma_v = 2.0 * omega1  # fix viscous: the lowest mode critically damped, all decay at omega1
    f_c = 2.0 * A / (math.e * sigma)
    g_end = -1.5 * f_c / n
    n_settle = settle_steps(omega1, dt)
    periods = 100 if n == 1 else 12  # of the lowest mode, over the pull
    n_pull = int(math.ceil(periods * 2.0 * math.pi / (omega1 * dt)))
    lmp = open_lammps()
    try:
        lmp.commands_string(textwrap.dedent(f"""
            units lj
            atom_style sphere
            atom_modify map array
            boundary f f m
            newton off
            comm_modify vel yes
            region box block -2 2 -2 2 -1 {n + 4}
            create_box 2 box
            timestep {dt!r}
            neighbor {case.skin} bin
            neigh_modify delay 0 every 1 check yes
        """))
        lmp.command("create_atoms 2 single 0 0 0 units box")
        for i in range(1, n + 1):
            lmp.command(f"create_atoms 1 single 0 0 {float(i)} units box")  # touching
        lmp.command(f"set group all diameter 1.0 density {DENSITY!r}")
        lmp.commands_string(case.contact_lines)
        lmp.commands_string(textwrap.dedent(f"""
            group wall type 2
            group mobile type 1
            group bottom id 1 2
            fix freeze_wall wall freeze
            fix integrate mobile nve/sphere
            variable g equal {G!r}
            fix grav mobile gravity v_g vector 0 0 -1
            fix drag mobile viscous {gamma_v!r}
            compute pl bottom pair/local dist eng force
            thermo_style custom step
            thermo {10 * (n_settle + n_pull)}
            run {n_settle}
            unfix drag
            run {max(n_settle // 4, 200)}
            run 0
        """))
        z = _z_by_id(lmp)
        overlaps = 1.0 - np.diff(z)  # contact k (k = 0 the bottom) carries n - k grains
        rows = np.atleast_2d(lmp.numpy.extract_compute("pl", 2, 2))
        if rows.shape != (1, 3):
            raise RuntimeError(f"compute pair/local of the bottom pair: shape {rows.shape}, "
                               "expected one pair of (dist, eng, force)")
        _, eng, force = rows[0]
        f_base = lmp.extract_fix("freeze_wall", 0, 1, 2)  # z force on the wall grain
        speed = float(np.abs(lmp.numpy.extract_atom("v")[: n + 1]).max())

        # the pull: gravity from +1 to g_end, rate rising and falling smoothly
        s = f"(elapsed/{n_pull})"
        lmp.commands_string(textwrap.dedent(f"""
            variable s equal "{s} - sin(2*PI*{s})/(2*PI)"
            variable g equal "{G!r} + ({g_end!r} - {G!r}) * v_s"
            variable tension equal f_freeze_wall[3]
            variable gap equal "z[2] - z[1] - 1.0"
            variable v_open equal vz[2]
            fix rec all vector 1 v_tension v_g v_gap v_v_open
            run {n_pull}
            variable g equal {g_end!r}
            fix halt all halt 10 v_gap > {3.0 * sigma!r} error continue
            run {n_pull}
            variable rec_t vector f_rec[1]
            variable rec_g vector f_rec[2]
            variable rec_gap vector f_rec[3]
            variable rec_v vector f_rec[4]
        """))
        final_gap = lmp.extract_variable("gap")
        rec = np.column_stack([np.array(lmp.numpy.extract_variable(name, vartype=2), copy=True)
                               for name in ("rec_t", "rec_g", "rec_gap", "rec_v")])
        if rec.shape[0] <= n_pull:  # steps 0 ... n_pull, then the hold
            raise RuntimeError(f"the pull recorded {rec.shape[0]} steps, fewer than its "
                               f"{n_pull + 1}")
    finally:
        lmp.close()

    if not (abs(f_base / (n * G) + 1.0) < 1e-9 and speed < 1e-9):
        raise RuntimeError(f"not at rest after settling: wall grain force {f_base} (weight "
                           f"{n * G}), largest speed {speed}")
    loads = n - np.arange(n)
    analytic = np.array([resting_overlap(kn, A, sigma, G * m) for m in loads])
    delta = float(overlaps[0])
    delta_a = float(analytic[0])
    k = int(np.argmax(rec[:, 0]))
    return Row(
        kn=kn, dt=dt, gamma_n=case.gamma_n, A=A, load_grains=n,
        overlap=delta, overlap_analytic=delta_a, overlap_over_sigma=delta / sigma,
        overlap_rel_error=delta / delta_a - 1.0,
        overlap_max_rel_error=float(np.abs(overlaps / analytic - 1.0).max()),
        well_depth_seen_over_A=-eng / A,
        well_depth_analytic_over_A=well_depth_seen(delta_a, sigma),
        cohesion_at_rest=attraction(delta_a, A, sigma),
        force_at_rest_over_load=force / (n * G),
        pulloff_measured=float(rec[k, 0]),
        pulloff_analytic=pull_off(kn, A, sigma, delta_a),
        pulloff_load=float(-n * rec[k, 1]),
        pulloff_load_plus_inertia=float(-n * rec[k, 1] + column_inertia(n, kn, g_end,
                                                                        n_pull * dt,
                                                                        k / n_pull)),
        released=bool(final_gap > 3.0 * sigma),
        release_speed=float(rec[k, 3]),
        e_n=case.e_n,
        steps_per_collision=case.steps_per_collision,
    )


def _z_by_id(lmp) -> np.ndarray:
    nlocal = lmp.extract_global("nlocal")
    ids = lmp.numpy.extract_atom("id")[:nlocal]
    x = np.array(lmp.numpy.extract_atom("x")[:nlocal])
    return x[np.argsort(ids), 2]


def measure_all(cases: list[ContactCase], open_lammps: Callable[[], Any],
                loads: tuple[int, ...] = LOADS) -> list[Row]:
    """:func:`measure` of every case under every load, in that order."""
    return [measure(c, n, open_lammps) for c in cases for n in loads]


# --- the table ------------------------------------------------------------------------------

def write_csv(rows: list[Row], path: Path) -> None:
    """The rows as CSV (floats written exactly, as repr)."""
    with Path(path).open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: (repr(float(v)) if isinstance(v, float) else v)
                        for k, v in asdict(row).items()})


def read_csv(path: Path) -> list[dict]:
    with Path(path).open() as fh:
        return list(csv.DictReader(fh))
