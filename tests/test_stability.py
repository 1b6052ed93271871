"""Hard cases on a tiny drum, each a few seconds: the deck's guards stop blow-ups, and the
cases that must be stable stay within physical bounds.

Tiny drum: R = 8 d, W = 3 d periodic, about 150 grains, 1 tau settle + 0.5 + 0.5 tau of
rotation. After the last stage a check block is appended to the rendered deck: it reports the
kinetic energy, the largest grain speed and distance from the axis, the smallest centre
distance of touching pairs (monodisperse grains and wall grains of diameter d: the largest
overlap is 1 - that distance) and, with the pair style switched to gauss/cohesion alone, the
strongest cohesive pull of any pair (through compute pair/local, i.e. the plugin's single()).

Bounds (units m = d = g = 1, kn = 2e5, m_eff = 1/2 for two grains, up to m = 1 against the bed):
- overlap: an impact at v overlaps by v sqrt(m/kn); the fastest a grain gets in a drum is a fall
  across it, 2 sqrt(R); static loads add (weight of a column 2R high + the cohesive pull-off
  of ~6 neighbours, 6 * 2A/(e sigma)) / kn. DELTA_BOUND adds those with a factor 2.
- kinetic energy: at most every grain's fall across the drum (N * 2R) plus energy put in by the
  test (the kick, the initial overlaps' elastic energy).
- cohesive force: never above sqrt(2/e) A / sigma, the well's analytic maximum.
"""

from __future__ import annotations

import math
import re

import pytest

from drumlmp import physics
from drumlmp.errors import LammpsRunError
from drumlmp.render import render
from drumlmp.runner import run
from drumlmp.scene import load_scene

TINY = {"scene.name": "tiny", "drum.radius": 8.0, "drum.width": 3.0, "fill.settle_time": 1.0,
        "stages.equilibrate": 0.5, "stages.production": 0.5, "output.dump_interval": 0.0,
        "output.average_interval": 0.0, "output.thermo_interval": 0.1}

CHECKS = """
# --- stage: checks ---
variable        chk_speed atom sqrt(vx*vx+vy*vy+vz*vz)
compute         chk_vmax grains reduce max v_chk_speed
compute         chk_contacts all pair/local dist cutoff radius
compute         chk_dmin all reduce min c_chk_contacts inputs local
thermo_style    custom step ke c_chk_vmax c_guard_rmax c_chk_dmin
run             0
print           "CHECK ke $(ke:%.10g) vmax $(c_chk_vmax:%.10g) rmax $(c_guard_rmax:%.10g) dmin $(c_chk_dmin:%.10g) atoms $(atoms)"
"""

COHESION_CHECK = """
unfix           halt_overlap
uncompute       guard_fmax
uncompute       guard_pairs
pair_style      gauss/cohesion 3
pair_coeff      * * {wall_A} {sigma}
pair_coeff      1 1 {A} {sigma}
pair_coeff      2 2 0.0 {sigma}
compute         chk_coh all pair/local force
compute         chk_fmin all reduce min c_chk_coh inputs local
thermo_style    custom step c_chk_fmin
run             0
print           "CHECK fcoh $(c_chk_fmin:%.10g)"
"""


def tiny(**overrides):
    return load_scene("mini", {**TINY, **overrides})


def run_checked(scene, out, *, before_rotation: str = "", after_settle_edit=None):
    """Render ``scene``, add ``before_rotation`` lines after the settle stage and the check
    block at the end, run it; return the CHECK values from the log."""
    run_dir = render(scene, out)
    deck = (run_dir / "in.drum").read_text()
    if before_rotation:
        marker = "reset_timestep  0 time 0.0\n"
        assert marker in deck
        deck = deck.replace(marker, marker + before_rotation.strip() + "\n", 1)
    deck += CHECKS
    if scene.cohesion.A > 0 and scene.drum.wall == "particles":
        deck += COHESION_CHECK.format(A=scene.cohesion.A, wall_A=scene.wall_A,
                                      sigma=scene.cohesion.sigma)
    elif scene.cohesion.A > 0:
        deck += COHESION_CHECK.replace("pair_coeff      2 2 0.0 {sigma}\n", "").format(
            A=scene.cohesion.A, wall_A=scene.wall_A, sigma=scene.cohesion.sigma)
    (run_dir / "in.drum").write_text(deck)
    run(str(run_dir), progress=False)
    log = (run_dir / "log.lammps").read_text()
    values = {}
    for line in re.findall(r"^CHECK (.*)$", log, re.M):
        words = line.split()
        values.update({k: float(v) for k, v in zip(words[::2], words[1::2], strict=True)})
    assert "ERROR" not in log and "Lost atoms" not in log
    return values


def assert_physical(scene, v, *, v_extra=0.0, e_extra=0.0):
    """No lost grain, nothing NaN, every grain inside the drum, overlap, KE and cohesive force
    below the bounds in the module docstring."""
    n = physics.grain_count(scene) + physics.wall_particle_count(scene)
    assert v["atoms"] == n
    assert all(math.isfinite(x) for x in v.values()), v
    R, kn = scene.drum.radius, scene.contact.kn
    A = max(scene.cohesion.A, scene.wall_A)
    if scene.drum.wall == "particles":
        assert v["rmax"] < R - 0.15  # the deepest pocket of the rough wall is at R - 0.21
    else:
        assert v["rmax"] < R - 0.5 + 0.02  # touching the smooth wall at R - 1/2
    speed = max(2 * math.sqrt(R), v_extra)
    static = 2 * R + 6 * physics.pull_off_at_contact(A, scene.cohesion.sigma)
    delta_bound = 2 * (speed * math.sqrt(1.0 / kn) + static / kn)
    overlap = 1.0 - v["dmin"]
    assert overlap < delta_bound, (overlap, delta_bound)
    grains = physics.grain_count(scene)
    assert v["ke"] < grains * 2 * R + e_extra, v["ke"]
    assert v["vmax"] < speed
    if scene.cohesion.A > 0:
        fmax = physics.max_cohesive_force(A, scene.cohesion.sigma)
        assert -v["fcoh"] <= fmax * (1 + 1e-9)
        assert -v["fcoh"] > 0.5 * fmax  # touching cohesive pairs are in the well


# --- the guards stop blow-ups ----------------------------------------------------------------

def edited(tmp_path, old, new, **overrides):
    run_dir = render(tiny(**overrides), tmp_path / "run")
    deck = (run_dir / "in.drum").read_text()
    assert old in deck
    (run_dir / "in.drum").write_text(deck.replace(old, new, 1))
    return run_dir


def test_time_step_far_above_the_bound_halts_with_the_step(tmp_path):
    # dt = 0.004 = 0.8 t_c (the bound is t_c/10 = 5e-4): the contacts blow up in a few steps
    run_dir = edited(tmp_path, "timestep        0.0001", "timestep        0.004")
    with pytest.raises(LammpsRunError) as err:
        run(str(run_dir), progress=False)
    message = str(err.value)
    assert "halt_speed" in message and re.search(r"met on step \d+", message)
    assert "stage 'settle'" in message


def test_huge_kick_halts(tmp_path):
    run_dir = edited(tmp_path, "reset_timestep  0 time 0.0\n",
                     "reset_timestep  0 time 0.0\nvelocity grains set 0.0 -200.0 0.0\n")
    with pytest.raises(LammpsRunError, match=r"halt_speed met on step 100 "):
        run(str(run_dir), progress=False)


def test_escape_guard_reads_the_outermost_grain(tmp_path):
    # a grain put through the wall would first be kicked by the wall grains (halt_speed) or
    # leave the box (lost atoms, an error too); with the bound lowered from the wall grains'
    # centres (R + 1/2) to R - 1 the guard fires on the settled bed, whose outermost grains
    # rest in the wall's pockets at R - 0.21 or more inside
    run_dir = edited(tmp_path, "v_guard_rmax > $(bound(wall,xmax))", "v_guard_rmax > 7.0")
    with pytest.raises(LammpsRunError) as err:
        run(str(run_dir), progress=False)
    match = re.search(r"halt_escape met on step \d+ with value ([0-9.eE+-]+)", str(err.value))
    assert match and 7.0 < float(match.group(1)) < 8.0 - 0.15


def test_overlap_guard_reads_the_largest_overlap(tmp_path):
    # with the threshold lowered to 1e-6 d the guard fires at the first check after the poured
    # grains touch and reports the largest normal force over kn: the overlap of grains
    # landing at v ~ 1 sqrt(gd), ~ v sqrt(m_eff/kn) = 1.6e-3 d
    run_dir = edited(tmp_path, "v_guard_overlap > 0.1", "v_guard_overlap > 1e-6")
    with pytest.raises(LammpsRunError) as err:
        run(str(run_dir), progress=False)
    match = re.search(r"halt_overlap met on step (\d+) with value ([0-9.eE+-]+)", str(err.value))
    assert match and int(match.group(1)) % 1000 == 0 and 1e-6 < float(match.group(2)) < 1e-2


# --- hard cases that must stay stable --------------------------------------------------------

@pytest.mark.parametrize("A", [0.2, 0.5, 1.0])
@pytest.mark.parametrize("wall", ["particles", "smooth"])
def test_strong_cohesion(tmp_path, A, wall):
    scene = tiny(**{"cohesion.A": A, "drum.wall": wall, "cohesion.wall_A": A})
    assert_physical(scene, run_checked(scene, tmp_path / "run"))


@pytest.mark.parametrize("omega,rotation", [(5e-3, "gravity"), (1e-2, "gravity"),
                                            (0.1, "gravity"), (0.5, "wall")])
def test_fast_rotation(tmp_path, omega, rotation):
    scene = tiny(**{"drum.omega": omega, "drum.rotation": rotation})
    # a turning wall carries the grains at up to Omega R
    assert_physical(scene, run_checked(scene, tmp_path / "run"),
                    v_extra=2 * math.sqrt(8.0) + omega * 8.0)


def test_overfilled_drum(tmp_path):
    scene = tiny(**{"grains.fill": 0.55})
    assert_physical(scene, run_checked(scene, tmp_path / "run"))


@pytest.mark.parametrize("A", [0.0, 0.5])
def test_largest_allowed_time_step_is_stable(tmp_path, A):
    base = tiny(**{"cohesion.A": A})
    dt = physics.max_stable_dt(base)
    # keep the stage lengths whole numbers of steps
    steps = {k: max(1, round(getattr(base.stages, k.split(".")[1]) / dt)) * dt
             for k in ("stages.equilibrate", "stages.production")}
    scene = tiny(**{"cohesion.A": A, "numerics.dt": dt, "output.thermo_interval": 100 * dt,
                    **steps})
    assert scene.numerics.dt == pytest.approx(physics.collision_time(2e5, 0.0) / 10, rel=0.2)
    assert_physical(scene, run_checked(scene, tmp_path / "run"))


def test_fast_impact_into_the_bed(tmp_path):
    # the grains of the top 0.5 d of the bed shot down into it at 10 sqrt(gd)
    shot = """
variable        ytop equal bound(grains,ymax)
region          shot block INF INF $(v_ytop-0.5) INF INF INF
group           shot region shot
velocity        shot set 0.0 -10.0 0.0
"""
    scene = tiny(**{"cohesion.A": 0.2})
    v = run_checked(scene, tmp_path / "run", before_rotation=shot)
    assert_physical(scene, v, v_extra=10.0, e_extra=0.5 * 10.0**2 * 30)


def test_overlapping_start(tmp_path):
    # every grain moved by up to sigma/2 along each axis after settling: touching pairs start
    # overlapping by up to ~sigma; the elastic energy released is < pairs * kn sigma^2 / 2
    scene = tiny(**{"cohesion.A": 0.2})
    jolt = "displace_atoms  grains random 0.005 0.005 0.005 4321 units box\n"
    n = physics.grain_count(scene)
    v = run_checked(scene, tmp_path / "run", before_rotation=jolt)
    assert_physical(scene, v, e_extra=3 * n * 2e5 * 0.01**2 / 2)
