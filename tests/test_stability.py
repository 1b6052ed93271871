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
- kinetic energy (total, of all grains): at most the potential energy the bed holds above the
  drum's lowest point, sum of m g h_i (no dissipative bed can turn more into motion; a healthy
  flowing bed carries a few % of it), plus energy put in by the test (the kick, the initial
  overlaps' elastic energy, a turning wall). The check block prints `ke` with `norm no` (a new
  thermo_style resets the lj default `norm yes`, which would make it per atom) and the
  gravitational energy of fix gravity, -sum m g.r, from which sum m g h_i = sum m g (R - 1/2)
  + that.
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

pytestmark = pytest.mark.lammps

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
thermo_modify   norm no
run             0
print           "CHECK ke $(ke:%.10g) egrav $(f_gravity:%.10g) vmax $(c_chk_vmax:%.10g) rmax $(c_guard_rmax:%.10g) dmin $(c_chk_dmin:%.10g) atoms $(atoms)"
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


def run_checked(scene, out, *, before_rotation: str = "", before_checks: str = ""):
    """Render ``scene``, add ``before_rotation`` lines after the settle stage, then
    ``before_checks`` and the check block at the end, run it; return the CHECK values."""
    run_dir = render(scene, out)
    deck = (run_dir / "in.drum").read_text()
    if before_rotation:
        marker = "reset_timestep  0 time 0.0\n"
        assert marker in deck
        deck = deck.replace(marker, marker + before_rotation.strip() + "\n", 1)
    deck += before_checks + CHECKS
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


def potential_energy_above_the_bottom(scene, v) -> float:
    """sum m g h_i of the grains, h_i the height of grain i's centre above its lowest possible
    position (R - 1/2 from the axis along g); m = 1 for d = 1."""
    grains = physics.grain_count(scene)
    budget = grains * (scene.drum.radius - 0.5) + v["egrav"]
    assert 0.0 < budget < grains * 2 * scene.drum.radius  # every h_i lies within [0, 2R]
    return budget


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
    assert v["ke"] < potential_energy_above_the_bottom(scene, v) + e_extra, v
    assert v["vmax"] < speed
    if scene.cohesion.A > 0:
        fmax = physics.max_cohesive_force(A, scene.cohesion.sigma)
        assert -v["fcoh"] <= fmax * (1 + 1e-9)
        assert -v["fcoh"] > 0.5 * fmax  # touching cohesive pairs are in the well


def test_kinetic_energy_check_passes_a_healthy_bed_and_fails_a_heated_one(tmp_path):
    """Both sides of the energy bound, on the same tiny drum.

    Healthy: the settled, just-flowing bed. Heated: the same bed with every grain moving at
    3.5 sqrt(gd) (what an energy-gaining instability looks like before the guards fire): its
    kinetic energy, 6.1 mg d per grain, exceeds what the bed's 5.1 d of mean height could give,
    while every grain stays below the speed bound 2 sqrt(R) = 5.7: only the energy check sees it.
    """
    scene = tiny()
    healthy = run_checked(scene, tmp_path / "healthy")
    budget = potential_energy_above_the_bottom(scene, healthy)
    print(f"healthy: ke = {healthy['ke']:.4g}, bound = {budget:.4g}")
    assert 0.0 < healthy["ke"] < 0.1 * budget  # measured 35 against 1351
    assert_physical(scene, healthy)
    heated = run_checked(scene, tmp_path / "heated",
                         before_checks="velocity        grains set 3.5 0.0 0.0 units box\n")
    budget = potential_energy_above_the_bottom(scene, heated)
    print(f"heated: ke = {heated['ke']:.4g}, bound = {budget:.4g}")
    assert heated["vmax"] < 2 * math.sqrt(scene.drum.radius)
    assert heated["ke"] == pytest.approx(0.5 * 3.5**2 * physics.grain_count(scene), rel=1e-9)
    assert heated["ke"] > budget
    with pytest.raises(AssertionError):
        assert_physical(scene, heated)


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
    # a turning wall carries the grains at up to Omega R, and gives each up to m (Omega R)^2 / 2
    wall_energy = 0.5 * (omega * 8.0) ** 2 * physics.grain_count(scene) * (rotation == "wall")
    assert_physical(scene, run_checked(scene, tmp_path / "run"),
                    v_extra=2 * math.sqrt(8.0) + omega * 8.0, e_extra=wall_energy)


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
