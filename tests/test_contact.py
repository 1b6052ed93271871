"""Contact physics of the rendered deck lines: restitution and Coulomb friction on each wall.

Each test builds a tiny system from the same fragments the drum deck uses, so what is checked is
what a drum run simulates.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drumlmp import physics
from drumlmp.lammps_env import open_lammps
from drumlmp.render import render_fragment
from drumlmp.scene import load_scene

pytestmark = [pytest.mark.lammps, pytest.mark.validation]

DENSITY = physics.GRAIN_DENSITY  # unit mass for unit diameter


def system(lmp, box: str, periodic: str) -> None:
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        boundary {periodic}
        newton off
        comm_modify vel yes
        region box block {box}
        create_box 2 box
        timestep 1e-4
        neighbor 0.1 bin
        neigh_modify delay 0 every 1 check yes
    """)


def add_grain(lmp, kind: int, x: float, y: float, z: float) -> None:
    lmp.command(f"create_atoms {kind} single {x} {y} {z} units box")
    lmp.command(f"set atom {lmp.get_natoms()} diameter 1.0 density {DENSITY}")


def velocities(lmp) -> np.ndarray:
    return np.array(lmp.numpy.extract_atom("v"), copy=True)


def head_on_collision(scene) -> np.ndarray:
    """Velocities after two grains of the scene's contact meet head-on at relative speed 2."""
    lmp = open_lammps()
    system(lmp, "-3 3 -3 3 -3 3", "f f f")
    lmp.commands_string(render_fragment("contact", scene))
    # the 0.2 d gap closes 0.3 of a step after step 1000: off the edge where round-off alone
    # decides in which step the contact starts (which moves e_n by 0.6 %, see test_accuracy)
    add_grain(lmp, 1, -0.60003, 0.0, 0.0)
    add_grain(lmp, 1, 0.60003, 0.0, 0.0)
    lmp.commands_string("""
        group left id 1
        group right id 2
        velocity left set 1.0 0 0
        velocity right set -1.0 0 0
        fix integrate all nve/sphere
        run 2000
    """)
    v = velocities(lmp)
    lmp.close()
    return v


def test_head_on_collision_restitution_is_0883():
    scene = load_scene("mini")
    expected = physics.restitution(scene.contact.kn, scene.contact.gamma_n)
    assert expected == pytest.approx(0.883, abs=5e-4)
    v = head_on_collision(scene)
    e_n = (v[1, 0] - v[0, 0]) / 2.0  # relative speed after / before
    # within the discrete contact's range over impact phases at 49.7 steps per collision,
    # -0.24 % ... +0.35 % (runs/results/contact_resolution.csv, checked in test_accuracy)
    assert -0.0025 < e_n / expected - 1 < 0.0036
    assert np.abs(v[:, 1:]).max() < 1e-12  # head-on: no sideways motion


def test_cohesive_deck_with_a_vanishing_well_is_the_plain_deck():
    """The cohesive deck (fused gran/hooke/history/gauss) at A = 1e-12 against the plain
    gran/hooke/history deck: the same collision to round-off. The well's pull, at most
    0.86 A/sigma = 9e-11 mg over the ~0.01 tau the grains spend within its reach, changes the
    speeds by ~1e-12; any other difference between the two decks' contacts would show."""
    from drumlmp.plugin import ensure_plugin

    ensure_plugin()
    cohesive = load_scene("mini", {"cohesion.A": 1e-12})
    assert "gran/hooke/history/gauss" in render_fragment("contact", cohesive)
    v = head_on_collision(cohesive)
    plain = head_on_collision(load_scene("mini"))
    assert np.abs(v - plain).max() < 1e-10
    assert (v[1, 0] - v[0, 0]) / 2.0 == pytest.approx(physics.restitution(2e5, 50.0), rel=5e-3)


def oblique_collision(scene, vn: float, vt: float, dt: float) -> tuple[float, float]:
    """Two free grains meet with relative velocity (-2 vn, 2 vt) and no spin, their centres
    level at the moment of contact. Returns (e_n, e_t): the normal relative velocity and the
    tangential velocity of the contact points after / before (e_t = -1: tangential rebound)."""
    lmp = open_lammps()
    system(lmp, "-3 3 -3 3 -3 3", "f f f")
    lmp.command(f"timestep {dt}")
    lmp.commands_string(render_fragment("contact", scene))
    t_touch = 0.1 / vn  # the 0.2 d gap closes at 2 vn
    add_grain(lmp, 1, -0.6, vt * t_touch, 0.0)
    add_grain(lmp, 1, 0.6, -vt * t_touch, 0.0)
    lmp.commands_string(f"""
        group left id 1
        group right id 2
        velocity left set {vn} {-vt} 0
        velocity right set {-vn} {vt} 0
        fix integrate all nve/sphere
        run {round((t_touch + 0.01) / dt)}
    """)
    x = np.array(lmp.numpy.extract_atom("x")[:2], copy=True)
    v = velocities(lmp)[:2]
    omega = np.array(lmp.numpy.extract_atom("omega")[:2], copy=True)
    lmp.close()
    n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
    t = np.array([-n[1], n[0], 0.0])
    v_rel = v[1] - v[0]
    v_contact = v_rel - np.cross(0.5 * (omega[0] + omega[1]), n)  # radius 1/2, spin about z
    return float(v_rel @ n) / (2 * vn), float(v_contact @ t) / (2 * vt)


def tangential_restitution(kn: float, kt: float, gamma_t: float) -> float:
    """e_t of two unit grains (m = 1, I = m d^2/10) at gamma_n = 0 and no sliding.

    The contact points' relative tangential displacement xi obeys
    xi'' = -(1/m_eff + 2 (d/2)^2 / I) (kt xi + m_eff gamma_t xi') = -7 kt xi - 3.5 gamma_t xi'
    from xi = 0, xi' = v0, for the contact time t_c = pi / sqrt(2 kn) of the undamped normal
    spring: e_t = exp(-b t_c) (cos w t_c - (b / w) sin w t_c), b = 1.75 gamma_t,
    w = sqrt(7 kt - b^2)."""
    t_c = math.pi / math.sqrt(2 * kn)
    b = 1.75 * gamma_t
    w = math.sqrt(7 * kt - b * b)
    return math.exp(-b * t_c) * (math.cos(w * t_c) - b / w * math.sin(w * t_c))


@pytest.mark.parametrize("A", [0.0, 1e-12])  # gran/hooke/history, and the plugin's fused style
def test_oblique_collision_damps_the_tangential_rebound_by_gamma_t(A):
    """contact.gamma_t acts between grains (it needs dampflag 1 in the pair style).

    gamma_n = 0 keeps the normal force positive until the grains part, so the Coulomb limit
    (mu = 10) never cuts the tangential force and the closed form holds; with gamma_n > 0 the
    normal force crosses zero before the end of the contact and wipes the shear history there.
    """
    if A > 0:
        from drumlmp.plugin import ensure_plugin

        ensure_plugin()
    results = {}
    for gamma_t in (0.0, 20.0):
        scene = load_scene("mini", {"contact.gamma_t": gamma_t, "contact.gamma_n": 0.0,
                                    "contact.mu": 10.0, "cohesion.A": A})
        assert ("gauss" in render_fragment("contact", scene)) == (A > 0)
        # dt = 1e-5: 500 steps per collision; measured there the discrete contact and the
        # turning of the normal during the contact leave e_t within 9e-4 of the closed form
        # (at dt = 1e-4, 5e-3); a lost gamma_t = 20 would be 19 % off
        e_n, e_t = oblique_collision(scene, vn=0.1, vt=0.05, dt=1e-5)
        expected = tangential_restitution(scene.contact.kn, scene.kt, gamma_t)
        assert e_n == pytest.approx(1.0, abs=1e-4)  # elastic normal spring
        assert e_t == pytest.approx(expected, rel=2e-3)
        results[gamma_t] = e_t
    assert tangential_restitution(2e5, 2e5 * 2 / 7, 20.0) == pytest.approx(-0.8406, abs=1e-4)
    assert results[20.0] - results[0.0] > 0.15  # damping shortens the rebound


def sliding_deceleration(lmp, axis: int, v0: float) -> float:
    """Rest the grain, launch it along ``axis`` with no spin, fit dv/dt while it slides."""
    lmp.command("run 3000")  # come to rest on the wall (the overlap settles at mg/kn)
    lmp.command(f"velocity grains set {'{0} 0 0' if axis == 0 else '0 0 {0}'} ".format(v0)
                + "units box")
    lmp.command("set group grains omega 0 0 0")
    times, speeds = [], []
    for _ in range(30):  # 0.3 tau: sliding lasts 2 v0 / (7 mu g) = 0.57 tau
        lmp.command("run 100")
        times.append(len(times) * 0.01)
        speeds.append(velocities(lmp)[0, axis])
    slope = np.polyfit(times[3:], speeds[3:], 1)[0]
    return -slope


@pytest.mark.parametrize("mu", [0.5, 0.3])
def test_sliding_on_the_smooth_drum_wall_decelerates_at_mu_g(mu):
    """A grain at the bottom of the smooth cylinder, sliding along the axis: a = mu g."""
    scene = load_scene("mini", {"drum.wall": "smooth", "drum.radius": 10.0,
                                "contact.wall_mu": mu})
    lmp = open_lammps()
    system(lmp, "-11 11 -11 11 0 5", "f f p")
    add_grain(lmp, 1, 0.0, -9.5, 2.5)
    lmp.command("group grains type 1")
    lmp.commands_string(render_fragment("wall_smooth", scene))
    lmp.commands_string("""
        fix gravity grains gravity 1.0 vector 0 -1 0
        fix integrate grains nve/sphere
    """)
    a = sliding_deceleration(lmp, axis=2, v0=1.0)
    lmp.close()
    assert a == pytest.approx(mu, rel=0.02)


def test_sliding_on_an_end_wall_decelerates_at_mu_g():
    """A grain pressed on the z = 0 end wall by gravity along -z, sliding along x."""
    scene = load_scene("mini", {"drum.axis": "endwalls", "contact.wall_mu": 0.4})
    lmp = open_lammps()
    system(lmp, "-5 5 -5 5 -0.5 5.5", "f f f")
    add_grain(lmp, 1, -3.0, 0.0, 0.5)
    lmp.command("group grains type 1")
    lmp.commands_string(render_fragment("end_walls", scene))
    lmp.commands_string("""
        fix gravity grains gravity 1.0 vector 0 0 -1
        fix integrate grains nve/sphere
    """)
    a = sliding_deceleration(lmp, axis=0, v0=1.0)
    lmp.close()
    assert a == pytest.approx(0.4, rel=0.02)


def test_sliding_on_a_frozen_wall_grain_decelerates_at_mu_load():
    """A grain pressed on a frozen wall grain (the rough wall's contact) by a load of 1 mg
    along the line of centres, sliding across it: a = mu * load / m over a short slide."""
    scene = load_scene("mini")
    lmp = open_lammps()
    system(lmp, "-3 3 -3 3 -3 3", "f f f")
    add_grain(lmp, 2, 0.0, 0.0, 0.0)  # wall grain
    add_grain(lmp, 1, 0.0, 1.0 - 1.0 / scene.contact.kn, 0.0)
    lmp.commands_string(render_fragment("contact", scene))
    lmp.commands_string("""
        group wall type 2
        group grains type 1
    """)
    lmp.commands_string(render_fragment("wall_particles", scene))
    lmp.commands_string("""
        fix load grains addforce 0.0 -1.0 0.0
        fix integrate grains nve/sphere
        run 2000
        velocity grains set 0.1 0 0 units box
        set group grains omega 0 0 0
    """)
    times, speeds = [], []
    # 0.04 tau of the 2 v0/(7 mu g) = 0.057 tau of sliding; moving over the frozen grain's top
    # the grain needs a centripetal force m v^2/d, which lowers the normal force to 1 - v^2
    for k in range(9):
        lmp.command("run 50")
        times.append(k * 0.005)
        speeds.append(velocities(lmp)[1, 0])
    lmp.close()
    a = -np.polyfit(times[2:], speeds[2:], 1)[0]
    assert a == pytest.approx(scene.contact.mu * (1.0 - 0.1**2), rel=0.03)
    assert math.isfinite(a)
