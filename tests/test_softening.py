"""Softened cohesive contacts: the resting overlap, the well depth the pair sees and the pull-off of
a grain and of a column of 60 grains on a frozen wall grain, in LAMMPS, at each (k_n, dt, gamma_n)
of the softening study (runs/campaigns/soft-R24-kn*.toml) and both of its well depths, against
the static force balance k_n delta = n m g + a(delta) and the well's law (docs/model.md).

The measurements are drumlmp.analysis.softening's (the table of
benchmarks/softening_microphysics.py, runs/results/softening_microphysics.csv, is checked here
against a fresh run of the same cases); about 10 s.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from drumlmp import physics
from drumlmp.analysis import softening as sm
from drumlmp.lammps_env import open_lammps
from drumlmp.plugin import ensure_plugin
from drumlmp.render import render_fragment
from drumlmp.scene import load_scene

pytestmark = pytest.mark.validation

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGNS = [ROOT / "runs" / "campaigns" / f"soft-R24-kn{k}.toml"
             for k in ("2e5", "6e4", "2e4", "6e3")]
TABLE = ROOT / "runs" / "results" / "softening_microphysics.csv"
SIGMA = 0.01


def study_cases() -> list[sm.ContactCase]:
    """Each campaign's scene at each of its well depths, with its rendered contact fragment
    (the cases of the committed table, in its order)."""
    cases = []
    for path in CAMPAIGNS:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        for A in sorted(raw["sweep"]["cohesion.A"]):
            scene = load_scene(path.parent / raw["base"], {**raw["set"], "cohesion.A": A})
            kn, gamma = scene.contact.kn, scene.contact.gamma_n
            cases.append(sm.ContactCase.from_scene(
                raw["name"], scene, render_fragment("contact", scene),
                e_n=physics.restitution(kn, gamma),
                steps_per_collision=physics.collision_time(kn, gamma) / scene.numerics.dt))
    return cases


@pytest.fixture(scope="module")
def rows() -> list:
    ensure_plugin()
    return sm.measure_all(study_cases(), open_lammps)


def contact_pull_off(A: float) -> float:
    """Attraction of two touching grains, 2A/(e sigma) (paper Eq. 4 at r = d)."""
    return 2.0 * A / (math.e * SIGMA)


# ------------------------------------------------------------------ no LAMMPS


def test_the_study_keeps_restitution_and_steps_per_collision() -> None:
    """The four campaigns soften k_n with dt ~ 1/sqrt(k_n) and gamma_n ~ sqrt(k_n): e_n = 0.883
    and 20 steps per grain-grain collision within 1 % (t_c = pi/sqrt(2 k_n - gamma_n^2/4),
    m_eff = m/2)."""
    kns = []
    for path in CAMPAIGNS:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        kn, dt, gamma = (raw["set"][k] for k in ("contact.kn", "numerics.dt", "contact.gamma_n"))
        tc = math.pi / math.sqrt(2.0 * kn - gamma**2 / 4.0)
        assert math.exp(-gamma * tc / 2.0) == pytest.approx(0.883, abs=1e-3), path.name
        assert tc / dt == pytest.approx(20.0, rel=0.01), path.name  # 19.8 ... 20.1
        assert sorted(raw["sweep"]["cohesion.A"]) == pytest.approx([0.016901, 0.033803])
        kns.append(kn)
    assert kns == [2e5, 6e4, 2e4, 6e3]


def test_the_static_balance_has_the_known_answers() -> None:
    """The independent solution of the balance: without a well delta = load/k_n; at k_n sigma =
    60 mg the bottom of a 60-grain column sits at delta = sigma exactly, where the well's force
    vanishes; the pull-off along the opening path is the touching value 2A/(e sigma) while k_n
    exceeds the well's steepest slope 4A/sigma^2 e^-1.5, and larger for a contact softer than
    that (the largest attraction, sqrt(2/e) A/sigma, then lies on the path)."""
    A = 0.033803
    assert sm.resting_overlap(6e3, 0.0, SIGMA, 60.0) == pytest.approx(0.01, rel=1e-12)
    assert sm.resting_overlap(2e5, 0.0, SIGMA, 7.0) == pytest.approx(3.5e-5, rel=1e-12)
    for a in (0.016901, A):
        assert sm.resting_overlap(6e3, a, SIGMA, 60.0) == pytest.approx(SIGMA, rel=1e-12)
        assert sm.attraction(0.0, a, SIGMA) == pytest.approx(contact_pull_off(a), rel=1e-14)
    for kn in (2e5, 6e3):
        delta = sm.resting_overlap(kn, A, SIGMA, 1.0)
        assert sm.pull_off(kn, A, SIGMA, delta) == pytest.approx(contact_pull_off(A), rel=1e-9)
    steepest = 4 * A / SIGMA**2 * math.exp(-1.5)  # 302 mg/d
    soft = 0.3 * steepest  # from delta = sigma, the bottom of the well
    assert sm.pull_off(soft, A, SIGMA, SIGMA) > 1.02 * contact_pull_off(A)
    assert sm.pull_off(soft, A, SIGMA, SIGMA) < math.sqrt(2 / math.e) * A / SIGMA


# ------------------------------------------------------------------ LAMMPS


@pytest.mark.lammps
def test_sixteen_cases(rows) -> None:
    cases = {(r.kn, r.A, r.load_grains) for r in rows}
    assert cases == {(kn, A, n) for kn in (2e5, 6e4, 2e4, 6e3) for A in (0.016901, 0.033803)
                     for n in (1, 60)}


@pytest.mark.lammps
def test_resting_overlap_is_the_static_balance(rows) -> None:
    """Every contact of the settled column (fix viscous, then 1/4 of the settling without it)
    at the balance of the weight it carries and the well, to 1e-8: the settling ran e^-40 of
    the slowest mode, and positions near z = 60 round at 1e-14 d, 1e-9 of the smallest
    overlap (1.1e-5 d). Without the well's term the overlaps would be off by a(delta)/n m g
    (4 % at the bottom of a column, > 100 % under one grain)."""
    for r in rows:
        assert abs(r.overlap_max_rel_error) < 1e-8, r
        assert r.overlap / r.overlap_analytic - 1 == pytest.approx(0.0, abs=1e-8)
        assert r.overlap_over_sigma == pytest.approx(r.overlap / SIGMA, rel=1e-12)


@pytest.mark.lammps
def test_the_pair_at_rest_sees_the_well_of_its_overlap(rows) -> None:
    """single() of the bottom pair at rest: its energy over -A is exp(-(sigma - delta)^2/sigma^2)
    at the balance's delta, and its force is the weight carried (to 1e-8, from the overlap's
    1e-8). A grain under its own weight sits near the contact value e^-1 at every k_n; the bottom
    of a 60-grain column at k_n = 6e3 at the well's bottom (delta = sigma: depth 1, force 0)."""
    for r in rows:
        assert r.well_depth_seen_over_A == pytest.approx(r.well_depth_analytic_over_A, rel=1e-8)
        assert r.force_at_rest_over_load == pytest.approx(1.0, rel=1e-8)
        if r.load_grains == 1:
            assert math.exp(-1) < r.well_depth_seen_over_A < 0.42
        if r.load_grains == 60 and r.kn == 6e3:
            assert r.overlap_over_sigma == pytest.approx(1.0, abs=1e-8)
            assert r.well_depth_seen_over_A == pytest.approx(1.0, abs=1e-12)
            assert abs(r.cohesion_at_rest) < 1e-6


@pytest.mark.lammps
def test_pull_off_is_the_touching_value_whatever_the_load_and_stiffness(rows) -> None:
    """Gravity turned smoothly from +1 to -1.5 F_c/n: the bottom contact lets go (its gap
    passes the well's reach), and the largest tension it held is the pull-off along the opening
    path, 2A/(e sigma), under one grain or 60 and at every k_n. The reading differs from the
    static value by the dashpot m_eff gamma_n v (m_eff = m against the frozen grain) and by the
    step's sampling of the kink at delta = 0, k_n v dt, both at the opening speed v there: the
    bound used; it is below 1e-3 of F_c in every case."""
    for r in rows:
        f_c = contact_pull_off(r.A)
        assert r.released, r
        assert r.pulloff_analytic == pytest.approx(f_c, rel=1e-9)
        bound = (r.gamma_n + r.kn * r.dt) * r.release_speed
        assert abs(r.pulloff_measured - r.pulloff_analytic) <= bound, r
        assert r.pulloff_measured == pytest.approx(f_c, rel=1e-3)


@pytest.mark.lammps
def test_the_weight_at_release_is_the_pull_off(rows) -> None:
    """The external load at the step of largest tension, n m |g| plus the column's
    quasi-static inertia g'' sum_j C_j / k_n, against the pair's tension: a grain follows the
    slow ramp (100 contact periods) to 1e-5; a column, pulled over 12 periods of its slowest
    mode, to 0.5 % (its slowest modes ring after the ramp's start, damped by gamma_n at a
    damping ratio ~1e-3; measured 0.2 %). Without the inertia the column's reading is 3 % low."""
    for r in rows:
        tol = 1e-5 if r.load_grains == 1 else 5e-3
        assert r.pulloff_load_plus_inertia == pytest.approx(r.pulloff_measured, rel=tol), r


@pytest.mark.lammps
def test_the_committed_table_is_what_the_script_measures(rows) -> None:
    committed = sm.read_csv(TABLE)
    assert list(committed[0]) == sm.FIELDS
    assert len(committed) == len(rows)
    for saved, r in zip(committed, rows):
        for name in ("kn", "dt", "gamma_n", "A", "load_grains", "overlap_over_sigma",
                     "well_depth_seen_over_A", "cohesion_at_rest", "pulloff_measured",
                     "pulloff_analytic", "pulloff_load", "release_speed"):
            assert float(saved[name]) == pytest.approx(float(getattr(r, name)), rel=1e-6), name
        assert saved["released"] == str(r.released)
