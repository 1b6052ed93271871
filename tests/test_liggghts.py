"""LIGGGHTS as a second engine: its deck, its refusals, its contact physics, a tiny drum run.

Tests that run LIGGGHTS skip (with the reason) where the ``liggghts`` binary is not installed
(``apt-get install liggghts``; .ci/install_liggghts.sh does it on CI).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from drumlmp import physics
from drumlmp.deck import templates
from drumlmp.engines import engine_of_run_dir
from drumlmp.engines import liggghts as lg
from drumlmp.errors import DrumlmpError, LammpsRunError, SceneError
from drumlmp.scene import load_scene

needs_liggghts = pytest.mark.skipif(not lg.available(),
                                    reason="liggghts not installed (apt-get install liggghts)")

TINY = {"drum.radius": 8.0, "drum.width": 3.0, "fill.settle_time": 1.0,
        "stages.equilibrate": 0.5, "stages.production": 0.5}


def tiny(**more):
    return load_scene("mini", {**TINY, **more})


def commands(deck: str) -> list[str]:
    return [ln.split("#", 1)[0].strip() for ln in deck.splitlines()
            if ln.split("#", 1)[0].strip()]


# ------------------------------------------------------------------ the rendered deck

def test_deck_has_the_same_contact_constants_and_no_cohesion():
    scene = tiny()
    deck = lg.render_deck(scene)
    cmds = commands(deck)
    assert "pair_style gran model hooke/stiffness tangential history" in " ".join(
        cmds[[c.startswith("pair_style") for c in cmds].index(True)].split())
    kn = [c for c in cmds if " kn peratomtypepair " in c][0].split()
    assert kn[kn.index("peratomtypepair") + 1] == "3" and kn[-9:] == ["200000"] * 9
    kt = [c for c in cmds if " kt peratomtypepair " in c][0].split()
    assert float(kt[-1]) == pytest.approx(scene.kt)
    gn = [c for c in cmds if " gamman peratomtypepair " in c][0].split()
    assert gn[-9:] == ["50"] * 9
    assert "absolute_damping" not in "\n".join(cmds)  # m_eff * gamma_n, as in gran/hooke/history
    assert not re.search(r"cohesion|sjkr|gauss", "\n".join(cmds))
    assert "fix             freeze_wall wall freeze" in deck
    assert "exclude group wall wall" in deck
    assert "primitive" not in "\n".join(cmds)  # rough wall: no primitive walls at all
    # rotating gravity, phase Omega * step * dt from the start of rotation
    assert f"variable        gx equal sin({scene.drum.omega:g}*step*0.0001)" in deck
    assert "fix             gravity grains gravity 1.0 vector v_gx v_gy 0.0" in deck
    assert "dump            grains grains custom 5000 dump.grains.lammpstrj id type x y z " \
           "vx vy vz radius" in deck and "dump_modify     grains sort id" in deck


def test_smooth_wall_and_end_walls_are_primitive_walls_of_wall_friction():
    scene = tiny(**{"drum.wall": "smooth", "drum.axis": "endwalls", "contact.wall_mu": 0.3})
    deck = lg.render_deck(scene)
    assert ("fix             wall_drum grains wall/gran model hooke/stiffness tangential "
            "history primitive type 3 zcylinder 8 0.0 0.0\n") in deck
    assert "primitive type 3 zplane 0.0\n" in deck and "primitive type 3 zplane 3\n" in deck
    assert "boundary        f f f" in deck and "freeze" not in deck
    mu = [c for c in commands(deck) if "coefficientFriction" in c][0].split()[-9:]
    # rows 1..3, columns 1..3: type 3 (primitive walls) pairs carry wall_mu
    assert mu == ["0.5", "0.5", "0.3", "0.5", "0.5", "0.3", "0.3", "0.3", "0.3"]
    plain = lg.render_deck(tiny(**{"drum.wall": "smooth"}))
    assert "zplane" not in plain and "boundary        f f p" in plain


def test_turning_wall_is_a_rotating_ring_of_wall_grains():
    deck = lg.render_deck(tiny(**{"drum.rotation": "wall"}))
    assert "fix             turn_wall wall move rotate 0.0 0.0 0.0 0.0 0.0 -1.0" in deck
    assert "vector 0.0 -1.0 0.0" in deck and "v_gx" not in deck


@pytest.mark.parametrize("overrides", [{"cohesion.A": 0.02}, {"cohesion.wall_A": 0.01}])
def test_cohesion_is_refused_with_one_clear_line(tmp_path, overrides):
    scene = tiny(**overrides)
    with pytest.raises(DrumlmpError, match="Gaussian cohesion has no LIGGGHTS counterpart.*"
                                           "--set liggghts.cohesion=sjkr --set "
                                           "liggghts.cohesion_energy_density="):
        lg.render(scene, tmp_path / "r")
    assert not (tmp_path / "r").exists()
    args = ["render", "mini", "--engine", "liggghts", "-o", str(tmp_path / "r")]
    for key, value in overrides.items():
        args += ["--set", f"{key}={value}"]
    proc = subprocess.run([sys.executable, "-m", "drumlmp.cli", *args], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drumlmp: ") and "sjkr" in lines[0]
    assert not (tmp_path / "r").exists()


SJKR = {"liggghts.cohesion": "sjkr", "liggghts.cohesion_energy_density": 5e4}


def test_sjkr_deck_says_it_is_not_the_papers_cohesion():
    scene = tiny(**SJKR, **{"drum.wall": "smooth", "drum.axis": "endwalls"})
    deck = lg.render_deck(scene)
    cmds = commands(deck)
    assert "pair_style      gran model hooke/stiffness tangential history cohesion sjkr" in cmds
    kc = [c for c in cmds if "cohesionEnergyDensity" in c]
    # grains, wall grains and primitive walls alike
    assert kc == ["fix             m_kc all property/global cohesionEnergyDensity "
                  "peratomtypepair 3 " + " ".join(["50000"] * 9)]
    walls = [c for c in cmds if "wall/gran" in c]
    assert len(walls) == 3 and all("tangential history cohesion sjkr primitive type 3" in c
                                   for c in walls)
    assert "LIGGGHTS's SJKR model (cohesion sjkr), NOT the paper's Gaussian well" in deck
    assert "# Cohesion: LIGGGHTS's SJKR model, k_c = 50000 mg/d^2" in deck
    # the default scene renders none of it (and says nothing about SJKR)
    assert "sjkr" not in lg.render_deck(tiny()).lower()


def test_sjkr_contact_area_is_the_one_of_liggghts_3_8():
    r, delta = 0.5, 0.01
    # equal spheres: pi (R delta - delta^2/4), the contact circle of radius^2 R^2 - (r/2)^2
    assert lg.sjkr_area(delta, r, r) == pytest.approx(math.pi * (r * delta - delta ** 2 / 4))
    assert lg.sjkr_area(delta, r, None) == pytest.approx(math.pi * (2 * r * delta - delta ** 2))
    # with a Hooke spring, no resting overlap below k_c = kn / (2 pi R*), R* = R/2 (grains)
    assert lg.sjkr_rest_overlap(2e5, 1.27e5, r, r) == 0.0
    assert lg.sjkr_rest_overlap(2e5, 1.3e5, r, r) == pytest.approx(
        4 * r * (1 - 2e5 / (math.pi * 1.3e5 * r)))


def test_sjkr_with_gaussian_cohesion_is_contradictory():
    with pytest.raises(SceneError, match=r"liggghts\.cohesion = 'sjkr' and cohesion\.A = 0\.02"):
        tiny(**SJKR, **{"cohesion.A": 0.02})


def test_sjkr_on_lammps_is_one_line(tmp_path):
    from drumlmp.render import render

    with pytest.raises(SceneError, match="sjkr' is LIGGGHTS's SJKR cohesion model"):
        render(tiny(**SJKR), tmp_path / "r")
    assert not (tmp_path / "r").exists()
    args = ["run", "mini", "-o", str(tmp_path / "r")]
    for key, value in SJKR.items():
        args += ["--set", f"{key}={value}"]
    proc = subprocess.run([sys.executable, "-m", "drumlmp.cli", *args], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drumlmp: ") and "--engine liggghts" in lines[0]
    assert not (tmp_path / "r").exists()


def test_sjkr_too_strong_or_unused_is_refused():
    # a flat wall pulls twice as hard as a grain at the same overlap: its limit comes first
    with pytest.raises(DrumlmpError, match=r"hold a grain and a flat wall at an overlap above "
                                           r"0\.1 d \(allowed: <= 70735"):
        lg.render_deck(tiny(**{**SJKR, "liggghts.cohesion_energy_density": 1e5,
                                  "drum.wall": "smooth"}))
    lg.render_deck(tiny(**{**SJKR, "liggghts.cohesion_energy_density": 1e5}))  # rough wall: ok
    with pytest.raises(DrumlmpError, match="no effect with liggghts.cohesion = 'none'"):
        lg.render_deck(tiny(**{"liggghts.cohesion_energy_density": 1e4}))
    assert any("only softens" in n for n in lg.notes(tiny(**SJKR)))


def test_turning_end_walls_and_turning_smooth_walls_are_refused():
    with pytest.raises(DrumlmpError, match="end planes cannot turn"):
        lg.render_deck(tiny(**{"drum.axis": "endwalls", "drum.rotation": "wall"}))
    with pytest.raises(DrumlmpError, match="turning primitive cylinder"):
        lg.render_deck(tiny(**{"drum.wall": "smooth", "drum.rotation": "wall"}))


def test_stop_when_steady_is_refused():
    with pytest.raises(DrumlmpError, match="stop_when_steady = true is not available on LIGGGHTS"):
        lg.render_deck(tiny(**{"stages.stop_when_steady": True, "stages.equilibrate": 40.0}))


def test_run_directory_matches_the_lammps_one(tmp_path):
    from drumlmp.render import render

    scene = tiny()
    lig = lg.render(scene, tmp_path / "lig")
    lmp = render(scene, tmp_path / "lmp")
    a = json.loads((lig / "drum.json").read_text())
    b = json.loads((lmp / "drum.json").read_text())
    assert a.pop("engine") == "liggghts" and a["averages_file"] is None
    assert a["average_samples"] == 0  # LIGGGHTS writes no in-situ averages
    for key in ("averages_file", "averages_grid", "average_samples"):
        a.pop(key, None)
        b.pop(key, None)
    assert a == b  # same geometry, grains (grain_d3_mean), frame, steps, dump file, interval
    data_l = (lig / "data.drum").read_text().splitlines()
    data_m = (lmp / "data.drum").read_text().splitlines()
    assert data_l[3] == "3 atom types" and data_m[3] == "2 atom types"
    assert data_l[:3] + data_l[4:] == data_m[:3] + data_m[4:]  # same atoms, same columns
    assert engine_of_run_dir(lig) == "liggghts" and engine_of_run_dir(lmp) == "lammps"
    assert lg.default_run_dir(scene).name.endswith("-liggghts")


def test_missing_liggghts_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setattr(lg.shutil, "which", lambda name: None)
    with pytest.raises(lg.LiggghtsNotFound, match=r"^liggghts not found: apt-get install "
                                                  r"liggghts$"):
        lg.run(tiny(), tmp_path / "r")
    assert not (tmp_path / "r").exists()


def _fake(folder, name, version_text):
    """An executable ``folder/name`` that prints ``version_text`` for --version."""
    folder.mkdir(parents=True, exist_ok=True)
    exe = folder / name
    exe.write_text(f"#!/bin/sh\necho '{version_text}'\n")
    exe.chmod(0o755)
    return exe


def test_mpirun_for_liggghts_is_found_not_hard_coded(tmp_path, monkeypatch):
    """The OpenMPI mpirun beside liggghts, else one on PATH (never this environment's mpich
    mpirun), else $DRUMLMP_LIGGGHTS_MPIRUN; none is one line naming the variable."""
    monkeypatch.delenv(lg.MPIRUN_VARIABLE, raising=False)
    lig = _fake(tmp_path / "opt" / "bin", "liggghts", "LIGGGHTS")
    monkeypatch.setattr(lg, "liggghts_path", lambda: lig)
    venv_bin = tmp_path / "venv" / "bin"
    _fake(venv_bin, "mpirun", "HYDRA build details: Version: 4.2 (MPICH)")
    other = _fake(tmp_path / "usr" / "bin", "mpirun", "mpirun (Open MPI) 4.1.4")
    monkeypatch.setattr(lg.sys, "executable", str(venv_bin / "python"))
    monkeypatch.setenv("PATH", f"{venv_bin}:{other.parent}")
    assert lg.system_mpirun() == other  # the venv's mpich mpirun is skipped
    beside = _fake(lig.parent, "mpirun", "mpirun (Open MPI) 4.1.4")
    assert lg.system_mpirun() == beside
    assert lg.command(tmp_path, np=2)[:3] == [str(beside), "-np", "2"]
    beside.unlink()
    _fake(lig.parent, "mpirun", "HYDRA build details (MPICH)")  # not OpenMPI: not taken
    monkeypatch.setenv("PATH", str(venv_bin))
    with pytest.raises(DrumlmpError, match=lg.MPIRUN_VARIABLE) as err:
        lg.command(tmp_path, np=2)
    assert "\n" not in str(err.value)
    monkeypatch.setenv(lg.MPIRUN_VARIABLE, str(other))
    assert lg.command(tmp_path, np=2)[0] == str(other)
    monkeypatch.setenv(lg.MPIRUN_VARIABLE, str(tmp_path / "nothing"))
    with pytest.raises(DrumlmpError, match="is not an executable file"):
        lg.system_mpirun()


# ------------------------------------------------------------------ LIGGGHTS itself

def _two_grain_setup(scene, contact: str) -> str:
    """LIGGGHTS set-up of the two-grain tests: box, data.two, the drum's contact lines."""
    return f"""units lj
atom_style sphere
atom_modify map array
boundary f f f
newton off
communicate single vel yes
read_data data.two
{contact}
neighbor 0.1 bin
neigh_modify delay 0
timestep {scene.numerics.dt}
"""


def _lammps_two_grain_setup(scene, tmp_path) -> list[str]:
    """The LAMMPS counterpart of :func:`_two_grain_setup`: the drum deck's contact lines."""
    from drumlmp.render import render_fragment

    return ["units lj", "atom_style sphere", "atom_modify map array", "boundary f f f",
            "newton off", "comm_modify vel yes", f"read_data {tmp_path / 'data.two'}",
            *commands(render_fragment("contact", scene)), "neighbor 0.1 bin",
            "neigh_modify delay 0", f"timestep {scene.numerics.dt}"]


def _collision_deck(scene, v: float, offset: float = 0.0, spin: float = 0.0) -> str:
    """Two grains approaching along x at +-v (impact parameter ``offset``), the drum's
    contact lines, no gravity; prints the velocities after the collision."""
    ctx = lg.liggghts_context(scene)
    contact = templates().get_template("liggghts/contact.j2").render(**ctx)
    return _two_grain_setup(scene, contact) + f"""fix integ all nve/sphere
set atom 1 vx {v} omegaz {spin}
set atom 2 vx {-v}
variable vx1 equal vx[1]
variable vy1 equal vy[1]
variable wz1 equal omegaz[1]
run 3000
print "RESULT ${{vx1}} ${{vy1}} ${{wz1}}"
"""


def _two_grains(path, offset: float = 0.0) -> None:
    rho = physics.GRAIN_DENSITY
    path.write_text(f"two grains\n\n2 atoms\n3 atom types\n\n-5 5 xlo xhi\n-5 5 ylo yhi\n"
                    f"-5 5 zlo zhi\n\nAtoms\n\n1 1 1.0 {rho:.10g} -0.6 0.0 0.0\n"
                    f"2 1 1.0 {rho:.10g} 0.6 {offset} 0.0\n")


def _liggghts(tmp_path, deck: str) -> list[float]:
    (tmp_path / "in.coll").write_text(deck)
    proc = subprocess.run([str(lg.liggghts_path()), "-in", "in.coll", "-log", "none"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60,
                          env=lg.child_env())
    assert proc.returncode == 0, proc.stdout[-2000:]
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
    return [float(w) for w in line.split()[1:]]


@pytest.mark.lammps
@pytest.mark.validation
@needs_liggghts
def test_binary_collision_restitution_matches_the_paper(tmp_path):
    scene = tiny()
    _two_grains(tmp_path / "data.two")
    vx1, _, _ = _liggghts(tmp_path, _collision_deck(scene, 1.0))
    e_n = -vx1 / 1.0
    expected = physics.restitution(scene.contact.kn, scene.contact.gamma_n)  # 0.8831
    assert expected == pytest.approx(0.8831, abs=1e-4)
    # 0.8863 at dt = 1e-4 (49.7 steps per contact): inside the discrete contact's range over
    # impact phases, -0.24 % ... +0.35 % (runs/results/contact_resolution.csv)
    assert -0.0025 < e_n / expected - 1 < 0.0036


@pytest.mark.lammps
@pytest.mark.validation
@needs_liggghts
def test_oblique_frictional_collision_matches_lammps(tmp_path, lmp):
    """Friction and spin too: the same outgoing velocities as gran/hooke/history."""
    scene = tiny()
    offset, v, spin = 0.5, 1.0, 3.0
    _two_grains(tmp_path / "data.two", offset)
    lig = _liggghts(tmp_path, _collision_deck(scene, v, offset, spin))
    for line in [*_lammps_two_grain_setup(scene, tmp_path), "fix integ all nve/sphere",
                 f"set atom 1 vx {v} omega 0 0 {spin}", f"set atom 2 vx {-v}", "run 3000"]:
        lmp.command(line)
    x = lmp.numpy.extract_atom("v")
    w = lmp.numpy.extract_atom("omega")
    ref = [x[0, 0], x[0, 1], w[0, 2]]
    assert abs(ref[1]) > 0.05 and abs(ref[2] - spin) > 0.05  # friction acted
    # LIGGGHTS takes lever arms at the contact radius r - delta/2, LAMMPS at r: the torque
    # differs by delta/d, on average (2/pi) delta_max = 2.0e-3 of it here (delta_max =
    # v_rel sqrt(m_eff/kn) = 3.2e-3 d). The spin may differ by that fraction (measured 1.6e-3);
    # the velocities only through the friction it feeds back, ~0.3 of the torque's share
    # (measured 2e-4 and 4e-4): 6e-4. Anything else (kt, gamma_t, the Coulomb limit) is larger.
    delta_max = 2 * v * math.sqrt(0.5 / scene.contact.kn)
    assert lig[2] == pytest.approx(ref[2], rel=2 / math.pi * delta_max)
    assert lig[:2] == pytest.approx(ref[:2], abs=6e-4)


def _wall_grain_collision(scene, tmp_path, lmp, offset: float, spin: float) -> tuple:
    """A grain (type 1, spin ``spin`` about z) hitting a frozen wall grain (type 2, ``fix
    freeze`` as in the drum decks) at impact parameter ``offset``, no gravity, on both engines:
    (LIGGGHTS, LAMMPS) of (vx, vy, omega_z) after the collision."""
    rho = physics.GRAIN_DENSITY
    (tmp_path / "data.two").write_text(
        f"grain and wall grain\n\n2 atoms\n3 atom types\n\n-5 5 xlo xhi\n-5 5 ylo yhi\n"
        f"-5 5 zlo zhi\n\nAtoms\n\n1 1 1.0 {rho:.10g} -0.6 0.0 0.0\n"
        f"2 2 1.0 {rho:.10g} 0.6 {offset} 0.0\n")
    contact = templates().get_template("liggghts/contact.j2").render(
        **lg.liggghts_context(scene))
    lig = _liggghts(tmp_path, _two_grain_setup(scene, contact) + f"""group grains type 1
group wall type 2
fix freeze_wall wall freeze
fix integ grains nve/sphere
set atom 1 vx 1.0 omegaz {spin}
variable vx1 equal vx[1]
variable vy1 equal vy[1]
variable wz1 equal omegaz[1]
run 5000
print "RESULT ${{vx1}} ${{vy1}} ${{wz1}}"
""")
    for line in [*_lammps_two_grain_setup(scene, tmp_path), "group grains type 1",
                 "group wall type 2", "fix freeze_wall wall freeze",
                 "fix integ grains nve/sphere", f"set atom 1 vx 1.0 omega 0 0 {spin}",
                 "run 5000"]:
        lmp.command(line)
    v = lmp.numpy.extract_atom("v")
    w = lmp.numpy.extract_atom("omega")
    return lig, [float(v[0, 0]), float(v[0, 1]), float(w[0, 2])]


@pytest.mark.lammps
@pytest.mark.validation
@needs_liggghts
@pytest.mark.parametrize("offset, spin", [(0.0, 0.0), (0.5, 3.0), (0.5, 8.0)])
def test_collision_with_a_frozen_wall_grain_matches_lammps(tmp_path, lmp, offset, spin):
    """The rough wall's contact on both engines: the frozen partner makes m_eff the moving
    grain's mass (head-on e_n = exp(-gamma_n t_c/2) with m_eff = m: 0.839, not the 0.883 of two
    free grains), and friction with the wall grain sticks (spin 3) or slides throughout (spin 8:
    tangential/normal speed 4.0 > 7/2 mu (1 + e_n))."""
    scene = tiny()
    lig, ref = _wall_grain_collision(scene, tmp_path, lmp, offset, spin)
    kn, gn = scene.contact.kn, scene.contact.gamma_n
    if offset == 0.0:
        e_n = math.exp(-gn / 2 * math.pi / math.sqrt(kn - gn ** 2 / 4))  # m_eff = m = 1
        assert e_n == pytest.approx(0.839, abs=1e-3)
        assert -lig[0] == pytest.approx(e_n, rel=0.004) and -ref[0] == pytest.approx(e_n,
                                                                                    rel=0.004)
        assert lig == pytest.approx(ref, abs=1e-6)  # no lever arm: the same to the digits
        return
    assert abs(ref[1]) > 0.05 and abs(ref[2] - spin) > 0.05  # friction acted
    # lever arms: LIGGGHTS's contact radius r - delta/2 against LAMMPS's r (see the oblique
    # grain-grain test): the change of spin differs by a fraction ~ delta_max/d (measured
    # 1.9e-3 sticking, 1.4e-3 sliding; delta_max = v_n sqrt(m/kn) <= 2.2e-3 d), the
    # velocities by less (measured <= 2.3e-4)
    delta_max = math.sqrt(1.0 / kn)
    assert lig[2] - spin == pytest.approx(ref[2] - spin, rel=2 * delta_max)
    assert lig[:2] == pytest.approx(ref[:2], abs=6e-4)


def _pair_deck(scene, tmp_path, overlap: float, press: float, pull: float) -> str:
    """Two grains at rest overlapping by ``overlap``, the drum's contact lines, no gravity:
    pressed together by +-``press`` for 2 tau, then pulled apart by +-``pull`` for 0.5 tau;
    prints the centre distance after each stage."""
    rho = physics.GRAIN_DENSITY
    x = 0.5 - overlap / 2
    (tmp_path / "data.two").write_text(
        f"two grains\n\n2 atoms\n3 atom types\n\n-50 50 xlo xhi\n-50 50 ylo yhi\n"
        f"-50 50 zlo zhi\n\nAtoms\n\n1 1 1.0 {rho:.10g} {-x} 0.0 0.0\n"
        f"2 1 1.0 {rho:.10g} {x} 0.0 0.0\n")
    contact = templates().get_template("liggghts/contact.j2").render(
        **lg.liggghts_context(scene))
    return _two_grain_setup(scene, contact) + f"""group one id 1
group two id 2
fix integ all nve/sphere
variable gap equal x[2]-x[1]
fix f1 one addforce {press} 0.0 0.0
fix f2 two addforce {-press} 0.0 0.0
run 20000
variable pressed equal ${{gap}}
unfix f1
unfix f2
fix f1 one addforce {-pull} 0.0 0.0
fix f2 two addforce {pull} 0.0 0.0
run 5000
print "RESULT ${{pressed}} ${{gap}}"
"""


def _root(f, lo: float, hi: float) -> float:
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.lammps
@pytest.mark.validation
@needs_liggghts
def test_sjkr_overlap_and_pull_off_follow_the_sjkr_law(tmp_path):
    """Hooke spring + SJKR between two grains of radius R = d/2: the net repulsion is
    f(delta) = kn delta - k_c pi (R delta - delta^2/4). Pressed by F, the overlap solves
    f = F; below k_c = kn/(pi R) there is no pull-off force, above it the grains rest at
    f = 0 and hold together up to a pull of max(-f) = (pi k_c R - kn)^2 / (pi k_c)."""
    kn, r, press = tiny().contact.kn, 0.5, 1000.0

    def net(kc):
        return lambda delta: kn * delta - kc * math.pi * (r * delta - delta ** 2 / 4)

    def run(kc, overlap, press, pull):
        scene = tiny(**{**SJKR, "liggghts.cohesion_energy_density": kc})
        pressed, final = _liggghts(tmp_path, _pair_deck(scene, tmp_path, overlap, press, pull))
        return 1.0 - pressed, 1.0 - final

    # pressed: the overlap grows with k_c as the law says (0.00500, 0.00944 d at k_c = 0, 6e4)
    measured = [run(kc, 0.001, press, 0.0)[0] for kc in (0.0, 6e4)]
    expected = [_root(lambda x, kc=kc: net(kc)(x) - press, 1e-9, 0.5) for kc in (0.0, 6e4)]
    assert expected[1] > 1.8 * expected[0]
    assert measured == pytest.approx(expected, rel=0.01)
    # below the onset a pull separates them at once, with SJKR as without
    assert run(6e4, 0.001, press, 1.0)[1] < 0 and run(0.0, 0.001, press, 1.0)[1] < 0

    kc = 1.3e5  # above the onset kn/(pi R) = 1.27e5: resting overlap 0.0412 d, pull-off 43.3 mg
    rest = lg.sjkr_rest_overlap(kn, kc, r, r)
    pull_off = (math.pi * kc * r - kn) ** 2 / (math.pi * kc)
    assert rest == pytest.approx(0.0412, abs=1e-4) and pull_off == pytest.approx(43.3, abs=0.1)
    at_rest, held = run(kc, 0.001, 0.0, 0.5 * pull_off)
    assert at_rest == pytest.approx(rest, rel=0.01)
    weakest = 2 * (math.pi * kc * r - kn) / (math.pi * kc)  # where -f is largest
    assert held == pytest.approx(_root(lambda x: net(kc)(x) + 0.5 * pull_off, weakest, rest),
                                 rel=0.01)
    assert run(kc, 0.001, 0.0, 1.5 * pull_off)[1] < 0  # beyond the pull-off force: apart
    assert run(0.0, 0.001, 0.0, 0.5 * pull_off)[1] < 0  # no cohesion: the same pull separates


@pytest.mark.lammps
@needs_liggghts
def test_tiny_sjkr_drum_runs(tmp_path):
    scene = tiny(**{**SJKR, "drum.wall": "smooth", "drum.axis": "endwalls"})
    result = lg.run(scene, tmp_path / "r", progress=False)
    info = json.loads((result.run_dir / "drum.json").read_text())
    assert info["liggghts_cohesion"] == "sjkr" and info["cohesion_energy_density"] == 5e4
    assert result.metadata["status"] == "done"


@pytest.mark.lammps
@needs_liggghts
def test_tiny_drum_keeps_every_grain_inside_and_writes_the_dump(tmp_path):
    scene = tiny()
    result = lg.run(scene, tmp_path / "r", progress=False)
    run_dir = result.run_dir
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["status"] == "done" and meta["engine"] == "liggghts"
    assert "LIGGGHTS-PUBLIC 3.8" in (meta["liggghts_version"] or "")
    info = json.loads((run_dir / "drum.json").read_text())
    frames = (run_dir / "dump.grains.lammpstrj").read_text().split("ITEM: TIMESTEP\n")[1:]
    steps = [int(f.split("\n", 1)[0]) for f in frames]
    assert steps == list(range(info["production_start_step"], info["production_end_step"] + 1,
                               info["dump_interval_steps"]))
    for frame in frames:
        lines = frame.splitlines()
        assert int(lines[2]) == info["n_grains"] and lines[7].split()[2:] == \
            ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius"]
        atoms = np.array([ln.split() for ln in lines[8:]], dtype=float)
        assert (atoms[:, 0] == np.arange(1, info["n_grains"] + 1)).all()  # sorted, grains only
        assert (atoms[:, 1] == 1).all()
        r = np.hypot(atoms[:, 2], atoms[:, 3])
        assert r.max() < scene.drum.radius  # grains nestle between wall grains, never beyond R
        assert (atoms[:, 4] >= 0).all() and (atoms[:, 4] <= scene.drum.width).all()
    # the bed sits in the lower half, rotated by gravity's phase Omega t at the last frame
    t = steps[-1] * scene.numerics.dt
    g = np.array([math.sin(scene.drum.omega * t), -math.cos(scene.drum.omega * t)])
    assert (atoms[:, 2:4] @ g).mean() > 2.0


@pytest.mark.lammps
@needs_liggghts
def test_liggghts_error_becomes_one_line(tmp_path):
    run_dir = lg.render(tiny(), tmp_path / "r")
    deck = (run_dir / "in.drum").read_text().replace("fix             integrate grains "
                                                     "nve/sphere",
                                                     "fix             integrate grains nve/nosuch")
    (run_dir / "in.drum").write_text(deck)
    with pytest.raises(LammpsRunError, match=r"LIGGGHTS error in stage 'setup': ERROR.*"
                                             r"[Ii]nvalid fix style"):
        lg.run(run_dir, progress=False)
    assert json.loads((run_dir / "run.json").read_text())["status"] == "failed"


@pytest.mark.lammps
@needs_liggghts
def test_blow_up_guard_stops_the_run(tmp_path):
    run_dir = lg.render(tiny(), tmp_path / "r")
    deck = (run_dir / "in.drum").read_text()
    deck = re.sub(r"c_guard_vmax > [0-9.]+", "c_guard_vmax > 0.01", deck)
    (run_dir / "in.drum").write_text(deck)
    with pytest.raises(LammpsRunError, match="blow-up guard in stage 'settle'.*c_guard_vmax"):
        lg.run(run_dir, progress=False)
