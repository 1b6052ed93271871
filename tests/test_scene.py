"""Scene loading, defaults, overrides and the one-line refusal of bad values."""

from __future__ import annotations

import math

import pytest

from drumlmp import physics
from drumlmp.engines import REGISTRY
from drumlmp.engines.liggghts import COHESION_REFUSAL, SJKR_MAX_OVERLAP
from drumlmp.errors import SceneError
from drumlmp.scene import PRESETS, load_scene, parse_override

pytestmark = pytest.mark.unit


def test_presets_load_with_paper_defaults():
    for name in PRESETS:
        scene = load_scene(name)
        assert scene.contact.kn == 2e5
        assert scene.kt == pytest.approx(2.0 / 7.0 * 2e5)
        assert scene.contact.gamma_n == 50.0 and scene.contact.gamma_t == 0.0
        assert scene.contact.mu == 0.5 and scene.numerics.dt == 1e-4
        assert scene.cohesion.sigma == 0.01
    assert load_scene("paper-periodic").drum.radius == 142.0
    assert load_scene("paper-endwalls").drum.axis == "endwalls"
    assert load_scene("paper-endwalls").drum.width == 40.0


def test_paper_contact_numbers():
    """t_c = pi/sqrt(2kn - gamma_n^2/4) = 4.97e-3 and e_n = 0.883 (the paper's 0.88)."""
    tc = physics.collision_time(2e5, 50.0)
    assert tc == pytest.approx(math.pi / math.sqrt(4e5 - 625.0), rel=1e-12)
    assert tc == pytest.approx(4.971e-3, abs=1e-6)
    assert physics.restitution(2e5, 50.0) == pytest.approx(0.8831, abs=1e-4)


def test_grain_count_matches_the_paper_scale():
    n_periodic = physics.grain_count(load_scene("paper-periodic"))
    n_end = physics.grain_count(load_scene("paper-endwalls"))
    assert 4.5e5 < n_periodic < 6.5e5  # paper: about 5e5
    assert n_end == pytest.approx(2 * n_periodic, rel=1e-3)  # paper: about 1e6


def test_pull_off_forces():
    """2A/(e sigma) at contact: about 15 mg at A = 0.2 (the paper's 'up to 15 particles')."""
    assert physics.pull_off_at_contact(0.2, 0.01) == pytest.approx(14.72, abs=0.01)
    assert physics.max_cohesive_force(0.2, 0.01) == pytest.approx(17.16, abs=0.01)
    # the maximum of the analytic force law is where the formula says
    rs = [1.0 - 0.01 + 0.01 * k / 1000 for k in range(3000)]
    fmax = max(-physics.cohesion_force(r, 0.2, 0.01, 0.99) for r in rs)
    assert fmax == pytest.approx(physics.max_cohesive_force(0.2, 0.01), rel=1e-5)


def test_overrides_parse_toml_values_and_bare_words():
    assert parse_override("cohesion.A=0.1") == ("cohesion.A", 0.1)
    assert parse_override("drum.axis=endwalls") == ("drum.axis", "endwalls")
    assert parse_override("fill.seed=7") == ("fill.seed", 7)
    scene = load_scene("mini", {"cohesion.A": 0.1, "drum.axis": "endwalls"})
    assert scene.cohesion.A == 0.1 and scene.drum.axis == "endwalls"
    assert scene.wall_A == 0.1  # unset wall_A follows A


@pytest.mark.parametrize("key, value, words", [
    ("drum.radius", -3.0, "drum.radius = -3.0 is out of range"),
    ("drum.radius", 2.0, "drum.radius = 2.0 is out of range"),
    ("drum.width", 0.0, "drum.width = 0.0 is out of range"),
    ("grains.fill", 0.0, "grains.fill = 0.0 is out of range"),
    ("grains.fill", 0.65, "grains.fill = 0.65 is out of range"),
    ("drum.omega", -1e-3, "drum.omega = -0.001 is out of range"),
    ("cohesion.A", -0.1, "cohesion.A = -0.1 is out of range"),
    ("numerics.dt", 1e-3, "numerics.dt = 0.001 is above the stability bound"),
    ("drum.axis", "open", "drum.axis = 'open' is not allowed"),
    ("drum.radius", "big", "drum.radius = 'big' is not a number"),
    ("fill.seed", 1.5, "fill.seed = 1.5 is not a whole number"),
    ("contact.kn", float("nan"), "contact.kn = nan is not finite"),
    ("scene.name", "x\nshell rm -rf /", "scene.name = 'x\\nshell rm -rf /' is not allowed"),
    ("scene.name", "a b", "is not allowed"),
])
def test_bad_values_are_refused_with_field_value_and_range(key, value, words):
    with pytest.raises(SceneError) as err:
        load_scene("mini", {key: value})
    message = str(err.value)
    assert words in message
    assert "\n" not in message.replace("\\n", "")
    assert "allowed" in message


def test_unknown_fields_and_sections(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[drum]\nradius = 10\nradiuss = 3\n")
    with pytest.raises(SceneError, match=r"unknown scene field drum.radiuss"):
        load_scene(bad)
    bad.write_text("[drums]\nradius = 10\n")
    with pytest.raises(SceneError, match=r"unknown scene section \[drums\]"):
        load_scene(bad)
    bad.write_text("[drum\nradius = 10\n")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(bad)
    with pytest.raises(SceneError, match="no such file or preset"):
        load_scene(tmp_path / "missing.toml")


def test_stability_bound_tightens_with_cohesion_curvature():
    soft = load_scene("mini", {"contact.kn": 2e3})
    strong = load_scene("mini", {"contact.kn": 2e3, "cohesion.A": 1.0, "numerics.dt": 1e-4})
    # well curvature 2A/sigma^2 = 2e4 > kn: the allowed dt shrinks by sqrt((kn + 2e4)/kn)
    ratio = physics.max_stable_dt(soft) / physics.max_stable_dt(strong)
    assert ratio == pytest.approx(math.sqrt((2e3 + 2e4) / 2e3), rel=1e-12)
    load_scene("mini", {"contact.kn": 2e3, "numerics.dt": 2e-3})  # allowed without the well
    with pytest.raises(SceneError, match="stability bound"):
        load_scene("mini", {"contact.kn": 2e3, "cohesion.A": 1.0, "numerics.dt": 2e-3})


def test_resolved_scene_round_trips(tmp_path):
    scene = load_scene("mini", {"cohesion.A": 0.05})
    path = tmp_path / "scene.toml"
    path.write_text(scene.to_toml())
    again = load_scene(path)
    assert again.data == scene.data


def test_liggghts_section_defaults_and_the_sjkr_gaussian_contradiction():
    scene = load_scene("mini")
    assert scene.liggghts.cohesion == "none" and scene.liggghts.cohesion_energy_density == 0.0
    sjkr = {"liggghts.cohesion": "sjkr", "liggghts.cohesion_energy_density": 5e4}
    assert load_scene("mini", sjkr).liggghts.cohesion == "sjkr"
    for gaussian in ({"cohesion.A": 0.02}, {"cohesion.wall_A": 0.01}):
        with pytest.raises(SceneError, match=r"liggghts\.cohesion = 'sjkr' and cohesion\.A = "
                                             r".*contradict each other"):
            load_scene("mini", {**sjkr, **gaussian})
    with pytest.raises(SceneError, match=r"liggghts\.cohesion = 'jkr' is not allowed"):
        load_scene("mini", {"liggghts.cohesion": "jkr"})
    with pytest.raises(SceneError, match=r"cohesion_energy_density = -1\.0 is out of range"):
        load_scene("mini", {"liggghts.cohesion_energy_density": -1.0})


@pytest.mark.parametrize("overrides, words", [
    ({"contact.gamma_t": 20.0, "contact.kt": 0.0}, "tangential spring"),
    ({"contact.gamma_t": 20.0, "contact.gamma_n": 0.0, "drum.wall": "smooth"}, "fraction"),
    ({"contact.gamma_t": 20.0, "contact.gamma_n": 0.0, "drum.axis": "endwalls"}, "fraction"),
])
def test_tangential_damping_that_cannot_act_is_refused(overrides, words):
    """gran/hooke/history divides by kt for gamma_t (NaN with kt = 0), and the granular walls
    take gamma_t as a fraction of gamma_n: both combinations would run wrong physics."""
    with pytest.raises(SceneError, match=words):
        load_scene("mini", overrides)
    # the same damping between grains of a rough-walled periodic drum is fine
    load_scene("mini", {"contact.gamma_t": 20.0, "contact.gamma_n": 0.0})


def test_the_docs_field_table_is_the_schema():
    """docs/scene.md's table is drumlmp.scene.field_table(): no field missing or stale."""
    from pathlib import Path

    from drumlmp.scene import field_table

    text = (Path(__file__).resolve().parents[1] / "docs" / "scene.md").read_text()
    start = text.index("-->\n", text.index("<!-- generated from drumlmp.scene.SCHEMA")) + 4
    end = text.index("<!-- end of the generated table -->")
    assert text[start:end] == field_table(), (
        "docs/scene.md's field table is stale: paste drumlmp.scene.field_table() between "
        "its markers")


@pytest.mark.parametrize("overrides, words", [
    ({"cohesion.A": 0.02}, COHESION_REFUSAL.format(A=0.02, wall_A=0.02)),
    ({"cohesion.wall_A": 0.01}, COHESION_REFUSAL.format(A=0.0, wall_A=0.01)),
    ({"liggghts.cohesion_energy_density": 1e4},
     "scene field liggghts.cohesion_energy_density = 10000.0 has no effect with "
     "liggghts.cohesion = 'none': add --set liggghts.cohesion=sjkr (or set it to 0)"),
    ({"liggghts.cohesion": "sjkr", "liggghts.cohesion_energy_density": 1e5,
      "drum.wall": "smooth"},
     "scene field liggghts.cohesion_energy_density = 100000.0 is too strong for contact.kn = "
     "200000.0: the SJKR pull would hold a grain and a flat wall at an overlap above 0.1 d "
     "(allowed: <= 70735.5 mg/d^2)"),
    ({"stages.stop_when_steady": True, "stages.equilibrate": 40.0},
     "scene field stages.stop_when_steady = true is not available on LIGGGHTS (drumlmp "
     "measures the bed between chunks of a LAMMPS run in-process): set it to false, or use "
     "--engine lammps"),
    ({"drum.rotation": "wall", "drum.wall": "smooth"},
     "drum.rotation = 'wall' with drum.wall = 'smooth' is not available on LIGGGHTS (its "
     "turning primitive cylinder, 'shear x', dragged a test grain the wrong way at the wrong "
     "speed): use drum.rotation = 'gravity' or --engine lammps"),
    ({"drum.rotation": "wall", "drum.axis": "endwalls"},
     "drum.rotation = 'wall' with drum.axis = 'endwalls' is not available on LIGGGHTS (its "
     "primitive end planes cannot turn with the drum): use drum.rotation = 'gravity' or "
     "--engine lammps"),
])
def test_what_liggghts_cannot_simulate_is_the_liggghts_engines_rule(overrides, words):
    """The LIGGGHTS refusals are the liggghts engine's scene check (through the registry), word
    for word, and its deck refuses through them; the lammps engine takes these scenes."""
    from drumlmp.engines import liggghts

    scene = load_scene("mini", overrides)
    if scene.liggghts.cohesion != "sjkr":
        REGISTRY["lammps"].check_scene(scene)  # LAMMPS has all of these
    with pytest.raises(SceneError) as exc:
        REGISTRY["liggghts"].check_scene(scene)
    assert str(exc.value) == words
    with pytest.raises(SceneError) as exc:
        liggghts.render_deck(scene)
    assert str(exc.value) == words


def test_the_sjkr_helpers_keep_their_old_names_on_the_engine():
    from drumlmp.engines import liggghts

    assert liggghts.sjkr_area is physics.sjkr_area
    assert liggghts.sjkr_rest_overlap is physics.sjkr_rest_overlap
    assert liggghts._sjkr_contacts is physics.sjkr_contacts
    assert SJKR_MAX_OVERLAP == 0.1


def test_the_scene_module_is_the_schema_and_the_rules_live_with_their_subjects():
    """scene.py keeps no deck or engine rule; each engine's check is its own module's."""
    from drumlmp import deck_rules, scene
    from drumlmp.engines import liggghts

    for name in ("check_deck_rules", "MAX_ATOMS", "MIN_SAMPLES", "COHESION_REFUSAL",
                 "SJKR_MAX_OVERLAP"):
        assert not hasattr(scene, name), name
    assert REGISTRY["lammps"]._load(REGISTRY["lammps"].check_entry) is deck_rules.check_lammps_scene
    assert REGISTRY["liggghts"]._load(REGISTRY["liggghts"].check_entry) is liggghts.check_scene
