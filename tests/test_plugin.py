"""Gaussian-cohesion plugin: build, loading, and the physics against the closed forms.

U(r) = -A exp(-(r - rc)^2 / sigma^2), rc = ri + rj - sigma (Brewster et al. 2009, Eqs. 3-4).
Simulation units: m = d = g = 1.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from drumlmp import plugin
from drumlmp.errors import PluginError
from drumlmp.lammps_env import child_env, lmp_path, mpirun_path, open_lammps

A = 0.1
SIG = 0.01
KN = 200000.0
GRAN = f"gran/hooke/history {KN:g} NULL 50 NULL 0.5 0"
F_CONTACT = 2 * A / (math.e * SIG)  # force at touching contact r = d
F_MAX = math.sqrt(2 / math.e) * A / SIG  # largest attraction, at r = rc + sigma/sqrt(2)


def gauss(r: float, radsum: float, a: float = A, s: float = SIG) -> tuple[float, float]:
    """(U, F_r): energy and radial force on i along n_ij (> 0 repulsive)."""
    rc = radsum - s
    g = math.exp(-(((r - rc) / s) ** 2))
    return -a * g, -2 * a * (r - rc) / s**2 * g


@pytest.fixture(scope="module", autouse=True)
def built_plugin() -> Path:
    return plugin.ensure_plugin()


def two_spheres(
    d1: float = 1.0,
    d2: float = 1.0,
    sep: float = 1.0,
    pair: str = f"pair_style gauss/cohesion 3\npair_coeff * * {A} {SIG}",
    newton: str = "on",
    skin: float = 0.1,
    extra: str = "",
):
    """Two spheres on the x axis (1 at the origin, 2 at x = sep), each of mass 1."""
    lmp = open_lammps()
    lmp.commands_string(
        textwrap.dedent(
            f"""
            units lj
            atom_style sphere
            atom_modify map array
            newton {newton}
            comm_modify vel yes
            region box block -10 10 -10 10 -10 10
            create_box 2 box
            create_atoms 2 single 0 0 0
            create_atoms 1 single {sep} 0 0
            set atom 1 diameter {d1}
            set atom 2 diameter {d2}
            set group all mass 1.0
            neighbor {skin} bin
            neigh_modify every 1 delay 0 check yes
            """
        )
        + pair
        + "\nthermo_style custom step pe\n"
        + extra
        + "\nthermo_modify norm no\n"  # after extra: thermo_style resets it
    )
    return lmp


def forces_by_id(lmp) -> np.ndarray:
    n = lmp.extract_global("nlocal")
    ids = lmp.numpy.extract_atom("id")[:n]
    f = np.array(lmp.numpy.extract_atom("f")[:n])
    return f[np.argsort(ids)]


def set_x2(lmp, x: float) -> None:
    lmp.command(f"set atom 2 x {x!r}")
    lmp.command("run 0")


# ------------------------------------------------------------------ 1. single()


def test_pull_off_numbers() -> None:
    """The two pull-off numbers: at touching contact, and the true maximum."""
    d = 1.0
    _, f_d = gauss(d, d)
    assert -f_d == pytest.approx(F_CONTACT, rel=1e-14)
    assert F_CONTACT == pytest.approx(0.735759 * A / SIG, rel=1e-6)
    r_star = d - SIG + SIG / math.sqrt(2)
    _, f_star = gauss(r_star, d)
    assert -f_star == pytest.approx(F_MAX, rel=1e-14)
    assert F_MAX == pytest.approx(0.857764 * A / SIG, rel=1e-6)
    rs = np.linspace(d - 3 * SIG, d + 2 * SIG, 20001)
    assert max(-gauss(r, d)[1] for r in rs) == pytest.approx(F_MAX, rel=1e-7)


@pytest.mark.lammps
@pytest.mark.parametrize(("d1", "d2"), [(1.0, 1.0), (0.8, 1.0), (1.3, 0.7)])
def test_single_via_compute_pair_local(d1: float, d2: float) -> None:
    """single() at chosen r: in the well, at rc, max pull, contact, beyond, cutoff."""
    radsum = 0.5 * (d1 + d2)
    rc = radsum - SIG
    points = {
        "inside": rc - 0.5 * SIG,
        "rc": rc,
        "max pull": rc + SIG / math.sqrt(2),
        "contact": radsum,
        "beyond": rc + 2 * SIG,
        "below cutoff": rc + 3 * SIG * (1 - 1e-9),
        "past cutoff": rc + 3 * SIG * (1 + 1e-9),
    }
    lmp = two_spheres(d1, d2, sep=3.0, extra="compute pl all pair/local dist eng force")
    try:
        for name, r in points.items():
            set_x2(lmp, r)
            arr = lmp.numpy.extract_compute("pl", 2, 2)  # local array
            rows = [] if arr is None else np.atleast_2d(arr)
            dist, eng, force = rows[0] if len(rows) else (r, 0.0, 0.0)
            u_ref, f_ref = gauss(dist, radsum) if name != "past cutoff" else (0.0, 0.0)
            if name == "rc":
                assert abs(force) < 1e-12 * F_MAX
                assert eng == pytest.approx(-A, rel=1e-12)
            else:
                assert force == pytest.approx(f_ref, rel=1e-10, abs=1e-300), name
                assert eng == pytest.approx(u_ref, rel=1e-10, abs=1e-300), name
            if name == "contact":
                assert -force == pytest.approx(F_CONTACT, rel=1e-10)
            if name == "max pull":
                assert -force == pytest.approx(F_MAX, rel=1e-10)
            if name == "inside":
                assert force > 0  # the repulsive branch inside the well is the model's
    finally:
        lmp.close()


@pytest.mark.lammps
def test_energy_shift() -> None:
    """pair_modify shift yes subtracts U at the cutoff, rc + cutoff_extra * sigma."""
    sep = 1.006
    lmp = two_spheres(sep=sep, extra="pair_modify shift yes")
    try:
        lmp.command("run 0")
        pe = lmp.get_thermo("pe")
    finally:
        lmp.close()
    assert pe == pytest.approx(gauss(sep, 1.0)[0] + A * math.exp(-9.0), rel=1e-12)


@pytest.mark.lammps
def test_zero_depth_pairs() -> None:
    """A = 0 (as for frozen wall-wall pairs) is allowed and gives exactly nothing."""
    pair = f"pair_style gauss/cohesion 3\npair_coeff * * {A} {SIG}\npair_coeff 1 2 0.0 {SIG}"
    lmp = two_spheres(sep=1.005, pair=pair)
    try:
        lmp.command("run 0")
        assert np.all(forces_by_id(lmp) == 0.0)
        assert lmp.get_thermo("pe") == 0.0
    finally:
        lmp.close()


@pytest.mark.lammps
def test_pair_write_curve(tmp_path: Path) -> None:
    """pair_write (single() on atoms 0 and 1, here d = 0.8 and 1.0) over the whole range."""
    out = tmp_path / "table.txt"
    lmp = two_spheres(0.8, 1.0, sep=3.0)
    try:
        lmp.command(f"pair_write 1 2 301 r 0.86 0.93 {out} GAUSS")
    finally:
        lmp.close()
    rows = [ln.split() for ln in out.read_text().splitlines()]
    data = np.array(
        [[float(x) for x in row[1:]] for row in rows if len(row) == 4 and row[0].isdigit()]
    )
    assert data.shape == (301, 3)
    radsum = 0.9
    n_checked = 0
    for r, e, f in data:
        if r >= radsum + 2 * SIG:  # past rc + 3 sigma: cut off
            assert e == 0.0 and f == 0.0
            continue
        u_ref, f_ref = gauss(r, radsum)
        assert e == pytest.approx(u_ref, rel=1e-10)
        if abs(f_ref) > 1e-3 * F_MAX:  # %.15g print: relative error grows near F = 0
            assert f == pytest.approx(f_ref, rel=1e-10)
            n_checked += 1
    assert n_checked > 150


# ------------------------------------------------------------------ 2. forces in a run


@pytest.mark.lammps
@pytest.mark.parametrize("newton", ["on", "off"])
def test_two_sphere_forces_and_energy(newton: str) -> None:
    sep = 1.004
    lmp = two_spheres(sep=sep, newton=newton)
    try:
        lmp.command("run 0")
        f = forces_by_id(lmp)
        pe = lmp.get_thermo("pe")
    finally:
        lmp.close()
    u_ref, f_ref = gauss(sep, 1.0)
    # atom 1 at the origin, n_12 = -x: attraction pulls it toward +x
    assert f[0, 0] == pytest.approx(-f_ref, rel=1e-12)
    assert f[1, 0] == pytest.approx(f_ref, rel=1e-12)
    assert np.all(f[:, 1:] == 0.0)
    assert pe == pytest.approx(u_ref, rel=1e-12)


@pytest.mark.lammps
@pytest.mark.parametrize("newton", ["on", "off"])
def test_hybrid_overlay_with_granular(newton: str) -> None:
    hybrid = (
        f"pair_style hybrid/overlay {GRAN} gauss/cohesion 3\n"
        "pair_coeff * * gran/hooke/history\n"
        f"pair_coeff * * gauss/cohesion {A} {SIG}"
    )
    extra = "compute cp all pair gauss/cohesion\nthermo_style custom step pe c_cp"
    lmp = two_spheres(pair=hybrid, newton=newton, extra=extra)
    try:
        # apart (granular force zero): exactly the pure cohesion
        for sep in (1.003, 1.0 + 1.9 * SIG):
            set_x2(lmp, sep)
            u_ref, f_ref = gauss(sep, 1.0)
            f = forces_by_id(lmp)
            assert f[1, 0] == pytest.approx(f_ref, rel=1e-12)
            assert f[0, 0] == pytest.approx(-f_ref, rel=1e-12)
            assert lmp.extract_compute("cp", 0, 0) == pytest.approx(u_ref, rel=1e-12)
            assert lmp.get_thermo("pe") == pytest.approx(u_ref, rel=1e-12)
        # overlapping at rest: Hooke kn*delta plus the cohesion
        sep = 0.998
        set_x2(lmp, sep)
        _, f_coh = gauss(sep, 1.0)
        assert forces_by_id(lmp)[1, 0] == pytest.approx(2e5 * (1.0 - sep) + f_coh, rel=1e-10)
    finally:
        lmp.close()


@pytest.mark.lammps
@pytest.mark.parametrize("skin", [0.1, 0.3])
@pytest.mark.parametrize("mode", ["plain", "size"])
def test_neighbour_modes(mode: str, skin: float) -> None:
    """Both list modes give the same forces for pairs up to the cutoff, for both skins."""
    pair = f"pair_style gauss/cohesion 3 neigh {mode}\npair_coeff * * {A} {SIG}"
    lmp = two_spheres(0.9, 1.1, sep=3.0, pair=pair, skin=skin)
    try:
        for sep in (1.0 + 0.5 * SIG, 1.0 + 1.99 * SIG):
            set_x2(lmp, sep)
            assert forces_by_id(lmp)[1, 0] == pytest.approx(gauss(sep, 1.0)[1], rel=1e-12)
        # approach from far away within one run: the list must pick the pair up
        lmp.commands_string(
            "set atom 2 x 1.2 vx -1.0\nfix 1 all nve/sphere\ntimestep 1e-3\nrun 185\nunfix 1"
        )
        x = lmp.numpy.extract_atom("x")
        r = x[1, 0] - x[0, 0]
        assert r < 1.0 + 2 * SIG  # now in range
        assert forces_by_id(lmp)[1, 0] == pytest.approx(gauss(r, 1.0)[1], rel=1e-9)
    finally:
        lmp.close()


@pytest.mark.lammps
def test_size_mode_needs_skin_above_reach() -> None:
    pair = f"pair_style gauss/cohesion 3 neigh size\npair_coeff * * {A} {SIG}"
    lmp = two_spheres(pair=pair, skin=0.015)
    try:
        with pytest.raises(Exception, match="neighbor skin is only 0.015"):
            lmp.command("run 0")
    finally:
        lmp.close()


@pytest.mark.lammps
@pytest.mark.parametrize(
    ("command", "message"),
    [
        (f"pair_coeff * * -0.1 {SIG}", "A must be >= 0"),
        ("pair_coeff * * 0.1 0.0", "sigma must be > 0"),
        ("pair_coeff * * 0.1", "needs: pair_coeff I J A sigma"),
        ("pair_style gauss/cohesion -1", "cutoff_extra must be > 0"),
        ("pair_style gauss/cohesion 3 neigh bogus", "neigh must be plain or size"),
        ("fix w all wall/gauss/cohesion 0.1 0.01 region nosuch", "region nosuch does not exist"),
        ("fix w all wall/gauss/cohesion -0.1 0.01 region box", "A must be >= 0"),
        ("fix w all wall/gauss/cohesion 0.1 0.01 box", "usage fix ID group"),
        ("fix w all wall/gauss/cohesion 0.1 0.01 regio box", "expected keyword region"),
    ],
)
def test_bad_arguments(command: str, message: str) -> None:
    lmp = two_spheres()
    try:
        with pytest.raises(Exception, match=message):
            lmp.command(command)
    finally:
        lmp.close()


def _pe_after(lmp, commands: str) -> float:
    lmp.commands_string(commands + "\nthermo_modify norm no\nrun 0")
    return lmp.get_thermo("pe")


@pytest.mark.lammps
def test_restart_and_data_file(tmp_path: Path) -> None:
    """Coefficients and the global cutoff_extra survive restart and data files."""
    pure = f"pair_style gauss/cohesion 2.5\npair_coeff * * {A} {SIG}\npair_coeff 1 2 {2 * A} {SIG}"
    lmp = two_spheres(sep=1.005, pair=pure)
    try:
        pe0 = _pe_after(lmp, "")
        lmp.command(f"write_restart {tmp_path / 'r.bin'}")
        lmp.command(f"write_data {tmp_path / 'd.data'} pair ij")
    finally:
        lmp.close()
    assert pe0 == pytest.approx(gauss(1.005, 1.0, a=2 * A)[0], rel=1e-12)
    from_data = (
        f"units lj\natom_style sphere\npair_style gauss/cohesion 2.5\n"
        f"read_data {tmp_path / 'd.data'}"
    )
    for setup in (f"read_restart {tmp_path / 'r.bin'}", from_data):
        lmp = open_lammps()
        try:
            assert _pe_after(lmp, setup) == pytest.approx(pe0, rel=1e-14)
        finally:
            lmp.close()

    # hybrid keeps sub-style settings (cutoff_extra 2.5) but, as for any LAMMPS
    # hybrid, pair_coeff must be given again after read_restart
    hybrid = (
        f"pair_style hybrid/overlay {GRAN} gauss/cohesion 2.5\n"
        "pair_coeff * * gran/hooke/history\n"
        f"pair_coeff * * gauss/cohesion {A} {SIG}"
    )
    sep = 1.0 + 1.7 * SIG  # inside the default 3 sigma range, outside 2.5 sigma
    lmp = two_spheres(sep=sep, pair=hybrid)
    try:
        assert _pe_after(lmp, "") == 0.0
        lmp.command(f"write_restart {tmp_path / 'h.bin'}")
    finally:
        lmp.close()
    lmp = open_lammps()
    try:
        coeffs = "\n".join(hybrid.splitlines()[1:])
        assert _pe_after(lmp, f"read_restart {tmp_path / 'h.bin'}\n{coeffs}") == 0.0
        assert _pe_after(lmp, "pair_coeff * * gauss/cohesion 0.1 0.01 3") == pytest.approx(
            gauss(sep, 1.0)[0], rel=1e-12
        )
    finally:
        lmp.close()


# ------------------------------------------------------------------ 3. pull-off


def _pull(load: float, granular: bool) -> float:
    """Frozen sphere at the origin, free sphere pulled along +x; return the final gap r - d.

    The load is ramped up slowly (quasi-static), then held.
    """
    if granular:
        pair = (
            f"pair_style hybrid/overlay {GRAN} gauss/cohesion 3\n"
            "pair_coeff * * gran/hooke/history\n"
            f"pair_coeff * * gauss/cohesion {A} {SIG}"
        )
        dt, start, damp, ramp, hold = 1e-4, 1.0, "", 6000, 4000
    else:
        pair = f"pair_style gauss/cohesion 3\npair_coeff * * {A} {SIG}"
        # no contact model: the well's own repulsive branch holds the spheres apart;
        # fix viscous stands in for the contact damping
        dt, start, damp, ramp, hold = 1e-3, 1.0 - SIG, "fix damp free viscous 20", 1500, 1000
    lmp = two_spheres(sep=start, pair=pair)
    try:
        lmp.commands_string(
            textwrap.dedent(
                f"""
                group wall type 2
                group free type 1
                fix freeze wall freeze
                fix nve free nve/sphere
                {damp}
                timestep {dt}
                run {hold}
                variable load equal ramp(0.0,{load!r})
                fix pull free addforce v_load 0.0 0.0
                run {ramp}
                variable load equal {load!r}
                run {hold}
                """
            )
        )
        return float(lmp.numpy.extract_atom("x")[1, 0]) - 1.0
    finally:
        lmp.close()


@pytest.mark.lammps
@pytest.mark.validation
def test_pull_off_with_granular_contact() -> None:
    """With a stiff Hookean contact the pull-off is the force at touching contact,
    2A/(e sigma): the stronger sqrt(2/e) A/sigma lies inside the overlap, masked by kn.
    Held at 0.99 of it, separated at 1.01 (the README's numbers)."""
    gap = _pull(0.99 * F_CONTACT, granular=True)
    # held at rest in contact: kn delta balances the 1 % the load falls short of the well's
    # pull at contact (the well's own slope, ~A/sigma^2 = 1e3 against kn = 2e5, adds < 1 %)
    assert gap == pytest.approx(-0.01 * F_CONTACT / KN, rel=0.02)
    assert _pull(1.01 * F_CONTACT, granular=True) > 2 * SIG  # 1.01 F(d) is still < F_max
    assert 1.01 * F_CONTACT < F_MAX


def well_root(load: float) -> float:
    """The stable x = r - rc < sigma/sqrt(2) where the well's pull 2A x/sigma^2 exp(-x^2/sigma^2)
    equals ``load`` (bisection; the pull rises monotonically there)."""
    lo, hi = 0.0, SIG / math.sqrt(2)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if 2 * A * mid / SIG**2 * math.exp(-(mid / SIG) ** 2) < load:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.lammps
@pytest.mark.validation
def test_pull_off_pure_cohesion() -> None:
    """Without a contact model the pair holds up to the true maximum sqrt(2/e) A/sigma:
    at 0.99 of it at the well's stable root, at 1.01 it separates."""
    gap = _pull(0.99 * F_MAX, granular=False)
    # at rest where the pull equals the load: r - d = x - sigma (viscous drag gone at rest)
    assert gap == pytest.approx(well_root(0.99 * F_MAX) - SIG, abs=1e-6)
    assert -SIG < gap < -SIG + SIG / math.sqrt(2)  # on the stable side of the maximum
    assert 0.99 * F_MAX > F_CONTACT  # holds a load that breaks the granular pair
    assert _pull(1.01 * F_MAX, granular=False) > 2 * SIG


# ------------------------------------------------------------------ 4. wall fix


def _wall_run(region: str, atoms: list[tuple[float, float, float, float]]):
    lmp = open_lammps()
    lines = [
        "units lj",
        "atom_style sphere",
        "atom_modify map array",
        "region box block -10 10 -10 10 -10 10",
        "create_box 1 box",
        region,
    ]
    for k, (x, y, z, diam) in enumerate(atoms, start=1):
        lines += [f"create_atoms 1 single {x!r} {y!r} {z!r}", f"set atom {k} diameter {diam!r}"]
    lines += [
        f"fix w all wall/gauss/cohesion {A} {SIG} region wall",
        "fix_modify w energy yes",
        "thermo_style custom step pe f_w f_w[1] f_w[2] f_w[3]",
        "thermo_modify norm no",
        "run 0",
    ]
    lmp.commands_string("\n".join(lines))
    out = (
        forces_by_id(lmp),
        lmp.get_thermo("pe"),
        lmp.extract_fix("w", 0, 0),
        [lmp.extract_fix("w", 0, 1, k) for k in range(3)],
    )
    lmp.close()
    return out


@pytest.mark.lammps
def test_wall_plane() -> None:
    rad = 0.5
    rc = rad - SIG
    heights = [rc - 0.5 * SIG, rc, rc + SIG / math.sqrt(2), rad, rc + 2 * SIG, rc + 2.999 * SIG,
               rc + 3.001 * SIG, 3.0]  # fmt: skip
    atoms = [(-9.0 + 2.5 * k, 0.0, h, 2 * rad) for k, h in enumerate(heights)]
    f, pe, escalar, fwall = _wall_run("region wall plane 0 0 0 0 0 1", atoms)
    u_tot = 0.0
    for k, h in enumerate(heights):
        u, fr = gauss(h, rad) if h < rc + 3 * SIG else (0.0, 0.0)
        u_tot += u
        assert f[k, 2] == pytest.approx(fr, rel=1e-12, abs=1e-12 * F_MAX)
        assert f[k, 0] == 0.0 and f[k, 1] == 0.0
    assert -f[3, 2] == pytest.approx(F_CONTACT, rel=1e-12)
    assert -f[2, 2] == pytest.approx(F_MAX, rel=1e-12)
    assert escalar == pytest.approx(u_tot, rel=1e-12)
    assert pe == pytest.approx(u_tot, rel=1e-12)  # fix_modify energy yes
    assert fwall[2] == pytest.approx(-f[:, 2].sum(), rel=1e-12)


@pytest.mark.lammps
def test_wall_cylinder_inside() -> None:
    big_r = 5.0
    cases = [(0.8, 0.4 + 0.3 * SIG), (1.0, 0.5), (1.2, 0.6 + 1.5 * SIG), (1.0, 0.5 - 0.4 * SIG)]
    atoms = []
    for k, (diam, h) in enumerate(cases):
        th = 0.7 + 1.3 * k
        rho = big_r - h
        atoms.append((rho * math.cos(th), rho * math.sin(th), -4.0 + 2.5 * k, diam))
    f, pe, escalar, _ = _wall_run("region wall cylinder z 0 0 5.0 -10 10 side in", atoms)
    u_tot = 0.0
    for k, (diam, h) in enumerate(cases):
        u, fr = gauss(h, 0.5 * diam)
        u_tot += u
        th = 0.7 + 1.3 * k
        # F_r > 0 pushes away from the wall, i.e. toward the axis
        assert f[k, 0] == pytest.approx(-fr * math.cos(th), rel=1e-9)
        assert f[k, 1] == pytest.approx(-fr * math.sin(th), rel=1e-9)
        assert f[k, 2] == 0.0
    assert escalar == pytest.approx(u_tot, rel=1e-10)
    assert pe == pytest.approx(u_tot, rel=1e-10)


# ------------------------------------------------------------------ loading


_FRESH = """
from drumlmp import plugin
from drumlmp.lammps_env import open_lammps


def has_style() -> bool:
    lmp = open_lammps()
    try:
        lmp.commands_string(
            "units lj\\natom_style sphere\\nregion b block 0 2 0 2 0 2\\ncreate_box 1 b"
        )
        lmp.command("pair_style gauss/cohesion")
        return True
    except Exception:
        return False
    finally:
        lmp.close()


before = has_style()  # imports lammps: plugin folder on LAMMPS_PLUGIN_PATH, still empty
plugin.ensure_plugin()  # first use: builds into that folder
print("RESULT", before, has_style())
"""


@pytest.mark.lammps
def test_fresh_plugin_found_by_next_instance(tmp_path: Path) -> None:
    """A plugin built after `import lammps` is auto-loaded by the next instance (no plugin load)."""
    env = dict(child_env(), DRUMLMP_PLUGIN_DIR=str(tmp_path))
    env.pop("LAMMPS_PLUGIN_PATH", None)
    out = subprocess.run(
        [sys.executable, "-c", _FRESH],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert "RESULT False True" in out.stdout, out.stdout + out.stderr


@pytest.mark.lammps
def test_version_mismatch_refuses_to_register(tmp_path: Path) -> None:
    fake = tmp_path / "fake"
    so = plugin.ensure_plugin(plugin_dir=fake, lammps_version="1 Jan 2020")
    assert so.name == "gausscohesionplugin.so"
    assert plugin.is_built(fake, lammps_version="1 Jan 2020")
    assert not plugin.is_built(fake)  # stamped for another LAMMPS
    deck = tmp_path / "in.check"
    deck.write_text(
        "plugin list\nprint NONCOHESIVE-RUNS-FINE\n"
        "units lj\natom_style sphere\nregion b block 0 2 0 2 0 2\ncreate_box 1 b\n"
        "pair_style gauss/cohesion 3\n"
    )
    empty = tmp_path / "empty"
    env = dict(child_env(), DRUMLMP_PLUGIN_DIR=str(empty), LAMMPS_PLUGIN_PATH=str(fake))
    out = subprocess.run(
        [str(lmp_path()), "-in", str(deck), "-log", "none", "-nocite"],
        env=env, capture_output=True, text=True, timeout=60, cwd=tmp_path, check=False,
    )  # fmt: skip
    text = out.stdout + out.stderr
    assert (
        "drumlmp gauss/cohesion plugin was built for LAMMPS 1 Jan 2020 but this is "
        "LAMMPS 22 Jul 2025: rebuild it with `drumlmp build-plugin`" in text
    ), text
    assert "NONCOHESIVE-RUNS-FINE" in text  # a warning, not a fatal error
    assert "Unrecognized pair style 'gauss/cohesion'" in text
    assert "Currently loaded plugins: 0" in text  # `plugin list`


@pytest.mark.lammps
def test_missing_compiler(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "nothing-here"))
    monkeypatch.delenv("CXX", raising=False)
    with pytest.raises(PluginError) as exc:
        plugin.ensure_plugin(plugin_dir=tmp_path / "out")
    assert str(exc.value) == (
        "no C++ compiler found (looked for c++, g++, clang++): install g++ to use cohesion"
    )
    assert not (tmp_path / "out" / plugin.PLUGIN_FILE).exists()


@pytest.mark.lammps
def test_build_failure_reports_compiler_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = plugin._read_sources

    def broken() -> dict[str, bytes]:
        src = real()
        src["pair_gauss_cohesion.cpp"] += b"\nthis_is_not_cpp drumlmp_test_breakage;\n"
        return src

    monkeypatch.setattr(plugin, "_read_sources", broken)
    with pytest.raises(PluginError) as exc:
        plugin.ensure_plugin(plugin_dir=tmp_path)
    msg = str(exc.value)
    assert msg.startswith("building the gauss/cohesion plugin failed:")
    assert "error:" in msg and "this_is_not_cpp" in msg
    assert "\n" not in msg
    log = Path(msg.rsplit("full log: ", 1)[1].rstrip(")"))
    assert log.is_file() and "drumlmp_test_breakage" in log.read_text()
    assert not plugin.is_built(tmp_path)


@pytest.mark.lammps
def test_read_only_cache_falls_back_and_says_what_to_set(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A home whose ~/.cache cannot be written (here: a path under a regular file, which no
    user, root included, can create) falls back to the environment's var/ folder, then to
    $TMPDIR/drumlmp-<uid>, with one line naming DRUMLMP_PLUGIN_DIR; with nothing writable
    the error says to set it."""
    from drumlmp import plugin_path

    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.delenv("DRUMLMP_PLUGIN_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker / "cache"))
    monkeypatch.setattr(plugin_path.sys, "prefix", str(blocker / "venv"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    built = []
    monkeypatch.setattr(plugin, "_build", lambda folder, *a: (
        built.append(folder), (folder / plugin.PLUGIN_FILE).write_bytes(b"")))
    monkeypatch.setattr(plugin, "is_built", lambda folder, **k: bool(built))
    chosen = Path(plugin_path.plugin_dir())
    assert chosen.is_relative_to(tmp_path / "tmp" / f"drumlmp-{os.getuid()}")
    assert plugin.ensure_plugin() == chosen / plugin.PLUGIN_FILE and built == [chosen]
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not writable" in err[0] and "DRUMLMP_PLUGIN_DIR" in err[0]
    assert Path(plugin_path.plugin_dir()) == chosen  # every later start finds it there
    # the environment's own folder comes before the temporary one
    monkeypatch.setattr(plugin_path.sys, "prefix", str(tmp_path / "venv"))
    assert Path(plugin_path.plugin_dir()) == chosen  # already built: kept
    (chosen / plugin.PLUGIN_FILE).unlink()
    assert Path(plugin_path.plugin_dir()).is_relative_to(tmp_path / "venv" / "var" / "drumlmp")
    # nothing writable: one line that says what to set
    monkeypatch.setattr(plugin_path.sys, "prefix", str(blocker / "venv"))
    monkeypatch.setenv("TMPDIR", str(blocker / "tmp"))
    built.clear()
    with pytest.raises(PluginError, match=r"set DRUMLMP_PLUGIN_DIR to a writable folder") as exc:
        plugin.ensure_plugin()
    assert "\n" not in str(exc.value)


@pytest.mark.lammps
def test_cache_and_metadata(built_plugin: Path) -> None:
    assert built_plugin == plugin.plugin_file()
    assert plugin.is_built()
    stamp = json.loads((built_plugin.parent / plugin.STAMP_FILE).read_text())
    assert stamp["lammps_version"] == "22 Jul 2025"
    assert plugin.plugin_version().startswith("gauss/cohesion 0.1.0 ")
    assert plugin.plugin_version().endswith(" for LAMMPS 22 Jul 2025")
    assert plugin.ensure_plugin() == built_plugin  # cached: no rebuild
    assert plugin.lammps_include_dir().joinpath("pair.h").is_file()


# ------------------------------------------------------------------ sources


def test_source_list_is_the_folder() -> None:
    """CMakeLists.txt's DRUMLMP_PLUGIN_SOURCES, the one list that CMake compiles and drumlmp
    hashes and copies, names every *.h and *.cpp of pair_styles/, and nothing that is not
    there."""
    from importlib import resources

    folder = resources.files("drumlmp.pair_styles")
    on_disk = {e.name for e in folder.iterdir() if e.name.endswith((".h", ".cpp"))}
    names = plugin.plugin_sources()
    assert names[0] == plugin.CMAKE_FILE
    listed = names[1:]
    assert len(set(listed)) == len(listed)
    missing = sorted(n for n in listed if not folder.joinpath(n).is_file())
    assert not missing, f"listed in CMakeLists.txt but not in pair_styles/: {missing}"
    unlisted = sorted(on_disk - set(listed))
    assert not unlisted, f"in pair_styles/ but not in CMakeLists.txt's source list: {unlisted}"
    assert sorted(plugin._read_sources()) == sorted(names)


def test_source_list_parsing() -> None:
    text = textwrap.dedent(
        """\
        project(x)
        set(DRUMLMP_PLUGIN_SOURCES
          a.h   # a header (with a parenthesis)
          a.cpp b.cpp
          )
        add_library(x MODULE ${DRUMLMP_PLUGIN_SOURCES})
        """
    )
    assert plugin.parse_source_list(text) == ("a.h", "a.cpp", "b.cpp")
    assert plugin.parse_source_list("set(DRUMLMP_PLUGIN_SOURCES a.cpp)") == ("a.cpp",)
    bad_lists = [
        "set(OTHER a.cpp)",  # no list
        "set(DRUMLMP_PLUGIN_SOURCES a.cpp",  # not closed
        "set(DRUMLMP_PLUGIN_SOURCES)",  # empty
        "set(DRUMLMP_PLUGIN_SOURCES ${MORE} a.cpp)",  # a variable drumlmp cannot expand
        "set(DRUMLMP_PLUGIN_SOURCES a.cpp a.cpp)",
        "set(DRUMLMP_PLUGIN_SOURCES sub/a.cpp)",
        "set(DRUMLMP_PLUGIN_SOURCES notes.txt)",
    ]
    for bad in bad_lists:
        with pytest.raises(PluginError, match="DRUMLMP_PLUGIN_SOURCES"):
            plugin.parse_source_list(bad)


# ------------------------------------------------------------------ 7. MPI


_MPI_DECK = """
variable k    index 1 2 3 4
variable nwt  index on  off on   off
variable skn  index 0.1 0.3 0.3  0.1
variable mode index plain plain size size
label top
clear
units lj
atom_style sphere
atom_modify map array
newton ${nwt}
comm_modify vel yes
lattice sc 1.01
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.004 0.004 0.004 4871
variable dd atom 0.99+0.02*(id%5)/4
set group all diameter v_dd
set group all mass 1.0
pair_style hybrid/overlay gran/hooke/history 200000 NULL 50 NULL 0.5 0 &
           gauss/cohesion 3 neigh ${mode}
pair_coeff * * gran/hooke/history
pair_coeff * * gauss/cohesion 0.1 0.01
neighbor ${skn} bin
neigh_modify every 1 delay 0 check no
compute cp all pair gauss/cohesion
thermo_style custom step pe c_cp
thermo_modify norm no
timestep 1e-4
run 0
print "PE ${k} 0 $(pe:%.17g) $(c_cp:%.17g)" append pe.txt screen no
write_dump all custom f${k}_0.txt id fx fy fz modify sort id format float %.17g
fix 1 all nve/sphere
run 100
print "PE ${k} 100 $(pe:%.17g) $(c_cp:%.17g)" append pe.txt screen no
write_dump all custom f${k}_100.txt id fx fy fz modify sort id format float %.17g
next nwt skn mode k
jump SELF top
"""


def _mpi_run(folder: Path, nproc: int) -> tuple[dict, dict]:
    folder.mkdir()
    (folder / "in.mpi").write_text(_MPI_DECK)
    # no `plugin load` line: the wheel's lmp must auto-load the plugin
    cmd = [str(mpirun_path()), "-np", str(nproc), str(lmp_path()), "-in", "in.mpi", "-log", "none"]
    out = subprocess.run(
        cmd, cwd=folder, env=child_env(), capture_output=True, text=True, timeout=120, check=False
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "ERROR" not in out.stdout
    # neigh size under hybrid/overlay: the granular list is copied, not built twice
    assert "pair gauss/cohesion, perpetual, copy from" in out.stdout
    pe = {}
    for line in (folder / "pe.txt").read_text().splitlines():
        _, k, step, e, ec = line.split()
        pe[(k, step)] = (float(e), float(ec))
    forces = {}
    for path in folder.glob("f*_*.txt"):
        forces[path.stem] = np.loadtxt(path, skiprows=9)
    return pe, forces


@pytest.mark.lammps
def test_mpi_one_vs_two_ranks(tmp_path: Path) -> None:
    pe1, f1 = _mpi_run(tmp_path / "np1", 1)
    pe2, f2 = _mpi_run(tmp_path / "np2", 2)
    assert len(pe1) == 8 and pe1.keys() == pe2.keys()
    for key, (e1, c1) in pe1.items():
        e2, c2 = pe2[key]
        assert c1 < -1.0  # plenty of cohesive pairs
        assert e2 == pytest.approx(e1, rel=1e-8), key
        assert c2 == pytest.approx(c1, rel=1e-8), key
    for name, a1 in f1.items():
        a2 = f2[name]
        assert a1.shape == (216, 4)
        assert np.array_equal(a1[:, 0], a2[:, 0])
        scale = np.abs(a1[:, 1:]).max()
        assert np.abs(a1[:, 1:] - a2[:, 1:]).max() < 1e-8 * scale, name
    # all four (newton, skin, list mode) configurations see the same cohesion energy
    base = pe1[("1", "0")][1]
    for k in "234":
        assert pe1[(k, "0")][1] == pytest.approx(base, rel=1e-12)
