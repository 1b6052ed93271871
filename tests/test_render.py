"""The rendered deck: golden copies per preset, and only the physics a scene asks for."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from drumlmp import physics, rundir
from drumlmp.errors import DrumlmpError, SceneError
from drumlmp.packing import build_configuration
from drumlmp.render import render, render_deck, scene_hash
from drumlmp.scene import PRESETS, load_scene

pytestmark = pytest.mark.unit

GOLDEN = Path(__file__).parent / "golden"


def deck(**overrides) -> str:
    return render_deck(load_scene("mini", overrides))


def commands(text: str) -> list[str]:
    return [ln.split("#")[0].strip() for ln in text.splitlines() if ln.split("#")[0].strip()]


# What each preset must simulate, written from the paper (Brewster et al. 2009, Sec. II) and the
# preset files, independently of the renderer: the golden copies below only detect a change.
COMMON = ["pair_style      gran/hooke/history 200000 57142.85714 50 0 0.5 0",  # kt = 2/7 kn
          "timestep        0.0001", "fix             freeze_wall wall freeze"]
PAPER = COMMON + ["variable        omega equal 0.0025", "run             600000",
                  "run             20000000", "run             2000000",
                  "dump            grains grains custom 100000 dump.grains.lammpstrj"]
PRESET_FEATURES = {
    "mini": COMMON + ["boundary        f f p", "variable        omega equal 0.02",
                      "run             80000", "run             300000", "run             200000",
                      "dump            grains grains custom 5000 dump.grains.lammpstrj"],
    "paper-periodic": PAPER + ["boundary        f f p"],
    "paper-endwalls": PAPER + ["boundary        f f f",
                               "region          end_low plane 0.0 0.0 0.0 0.0 0.0 1.0 side in",
                               "region          end_high plane 0.0 0.0 40 0.0 0.0 -1.0 side in"],
}


@pytest.mark.parametrize("preset", PRESETS)
def test_golden_deck(preset):
    """The preset's physics first (the real check), then the golden copy (any change at all).

    Regenerate with DRUMLMP_UPDATE_GOLDEN=1 after an intended change and review the diff: the
    test then skips instead of passing, and the feature checks still run."""
    text = render_deck(load_scene(preset))
    lines = text.splitlines()
    missing = [f for f in PRESET_FEATURES[preset] if not any(ln.startswith(f) for ln in lines)]
    assert not missing, f"{preset}: the deck lacks {missing}"
    assert "gauss" not in text and "hybrid" not in text  # A = 0: no plugin style
    assert ("end_low" in text) == (preset == "paper-endwalls")
    path = GOLDEN / f"{preset}.in.drum"
    if os.environ.get("DRUMLMP_UPDATE_GOLDEN"):
        path.write_text(text)
        pytest.skip(f"{path.name} rewritten: review its diff")
    assert text == path.read_text()


def test_cohesionless_scene_loads_no_plugin_styles():
    text = deck(**{"cohesion.A": 0.0})
    assert "gauss" not in text and "hybrid" not in text and "plugin" not in text
    assert "pair_style      gran/hooke/history 200000 57142.85714 50 0 0.5 0" in text


def test_cohesive_scene_overlays_the_gaussian_well():
    text = deck(**{"cohesion.A": 0.1})
    assert ("pair_style      gran/hooke/history/gauss 200000 57142.85714 50 0 0.5 0 "
            "cutoff_extra 3") in text
    assert "pair_coeff      1 1 0.1 0.01" in text
    assert "pair_coeff      1 2 0.1 0.01" in text  # wall grains: wall_A = A
    text = deck(**{"cohesion.A": 0.1, "cohesion.wall_A": 0.0})
    assert "pair_coeff      1 2 0 0.01" in text
    smooth = deck(**{"cohesion.A": 0.1, "drum.wall": "smooth", "cohesion.wall_A": 0.0})
    assert "pair_coeff      * 2 0.0 0.01" in smooth  # the unused wall type needs coefficients


def test_tangential_damping_renders_dampflag_1_on_both_pair_styles():
    """dampflag 0 makes LAMMPS zero gamma_t: a scene's gamma_t > 0 must render dampflag 1
    (test_contact measures the damped tangential rebound this gives)."""
    plain = deck(**{"contact.gamma_t": 20.0})
    assert "pair_style      gran/hooke/history 200000 57142.85714 50 20 0.5 1" in plain
    fused = deck(**{"contact.gamma_t": 20.0, "cohesion.A": 0.1})
    assert ("pair_style      gran/hooke/history/gauss 200000 57142.85714 50 20 0.5 1 "
            "cutoff_extra 3") in fused
    # gamma_t = 0 keeps dampflag 0 (LAMMPS's default behaviour, the paper's gamma_t = 0)
    assert "pair_style      gran/hooke/history 200000 57142.85714 50 0 0.5 0\n" in deck()


def test_periodic_drum_has_no_end_walls_and_end_walls_are_rendered_when_asked():
    periodic = deck()
    assert "boundary        f f p" in periodic and "end_low" not in periodic
    closed = deck(**{"drum.axis": "endwalls"})
    assert "boundary        f f f" in closed
    assert closed.count("wall/gran/region granular hooke") == 2
    assert "region          end_high plane 0.0 0.0 5 0.0 0.0 -1.0 side in" in closed


def test_wall_kinds():
    rough = deck()
    assert "fix             freeze_wall wall freeze" in rough and "drum_wall" not in rough
    smooth = deck(**{"drum.wall": "smooth"})
    assert "group           wall" not in smooth and "freeze" not in smooth
    assert "region          drum_wall cylinder z 0.0 0.0 16 INF INF side in" in smooth
    assert ("fix             wall_drum grains wall/gran/region granular hooke 200000 50 "
            "tangential linear_history 57142.85714 0 0.5 damping mass_velocity region drum_wall"
            ) in smooth


def test_wall_cohesion_only_when_asked_and_only_on_smooth_walls():
    assert "wall/gauss/cohesion" not in deck(**{"drum.wall": "smooth", "cohesion.A": 0.1,
                                               "cohesion.wall_A": 0.0})
    text = deck(**{"drum.wall": "smooth", "cohesion.wall_A": 0.05, "drum.axis": "endwalls"})
    found = re.findall(r"wall/gauss/cohesion 0.05 0.01 region (\w+)", text)
    assert found == ["drum_wall", "end_low", "end_high"]
    assert "gauss/cohesion" not in text.split("wall/gauss/cohesion")[0]  # no pair part at A = 0


def test_rotation_kinds():
    gravity = deck()
    assert "fix             gravity grains gravity 1.0 vector v_gx v_gy 0.0" in gravity
    assert "variable        gx equal sin(v_omega*time)" in gravity and "move" not in gravity
    wall = deck(**{"drum.rotation": "wall", "drum.omega": 0.01})
    assert "fix             gravity grains gravity 1.0 vector 0.0 -1.0 0.0" in wall
    period = 2 * np.pi / 0.01
    assert f"move rotate 0.0 0.0 0.0 0.0 0.0 -1.0 {period:.10g}" in wall
    smooth_wall = deck(**{"drum.rotation": "wall", "drum.wall": "smooth"})
    assert "rotate v_drum_angle 0.0 0.0 0.0 0.0 0.0 -1.0" in smooth_wall
    # a deck that loads the plugin anyway turns gravity with its fix (the same forces, see
    # tests/test_fix_gravity_rotating.py), once and without the variables
    for cohesion in ({"cohesion.A": 0.1}, {"cohesion.A": 0.0, "cohesion.wall_A": 0.1}):
        cohesive = commands(deck(**cohesion))
        assert "fix             gravity grains gravity/rotating 1.0 0.02" in cohesive
        assert not any(c.startswith(("variable        gx", "variable        gy")) or
                       "vector v_gx" in c for c in cohesive)
    cohesive_wall = deck(**{"cohesion.A": 0.1, "drum.rotation": "wall", "drum.omega": 0.01})
    assert "gravity/rotating" not in cohesive_wall  # the wall turns: gravity stays put


def test_outputs_render_only_when_set():
    bare = deck(**{"output.dump_interval": 0.0, "output.average_interval": 0.0,
                   "output.restart_interval": 0.0})
    assert not re.search(r"^(dump|restart|write_restart|fix\s+averages)", bare, re.M)
    full = deck(**{"output.restart_interval": 5.0})
    assert "dump            grains grains custom 5000 dump.grains.lammpstrj" in full
    assert "restart         50000 checkpoint.a.restart checkpoint.b.restart" in full
    assert "fix             averages grains ave/chunk 500 100 50000 cells" in full


def test_stage_lengths_follow_the_scene():
    runs = [int(c.split()[1]) for c in commands(deck()) if c.startswith("run ")]
    scene = load_scene("mini")
    assert runs == [physics.steps(scene, scene.fill.settle_time),
                    physics.steps(scene, scene.stages.equilibrate),
                    physics.steps(scene, scene.stages.production)]


def test_no_scene_text_can_inject_commands():
    """Only the scene name is free text; it is restricted to a safe alphabet."""
    for name in ("x\nshell touch /tmp/pwned", "a;b", "$(x)", "a&", "a#b", "${v}", ""):
        with pytest.raises(SceneError):
            load_scene("mini", {"scene.name": name})
    for line in deck().splitlines():
        assert not line.strip().startswith(("shell", "python", "include"))


def test_intervals_must_be_whole_steps():
    with pytest.raises(SceneError, match="whole number of time steps"):
        deck(**{"output.dump_interval": 0.00015})


def test_initial_packing_is_reproducible_inside_the_drum_and_not_overlapping():
    scene = load_scene("mini")
    a, b = build_configuration(scene), build_configuration(scene)
    assert np.array_equal(a.positions, b.positions)
    other = build_configuration(load_scene("mini", {"fill.seed": 99}))
    assert not np.array_equal(a.positions, other.positions)
    grains = a.positions[a.types == 1]
    assert len(grains) == physics.grain_count(scene)
    r = np.hypot(grains[:, 0], grains[:, 1])
    assert r.max() + 0.5 < scene.drum.radius
    from scipy.spatial import cKDTree

    pairs = cKDTree(a.positions, boxsize=None).query_pairs(0.999)
    assert not pairs  # nothing closer than one diameter, walls included
    wall = a.positions[a.types == 2]
    assert np.allclose(np.hypot(wall[:, 0], wall[:, 1]), scene.drum.radius + 0.5)


def test_render_writes_a_complete_run_directory(tmp_path):
    scene = load_scene("mini")
    out = render(scene, tmp_path / "run")
    assert sorted(p.name for p in out.iterdir()) == [rundir.OWNED, "data.drum", "drum.json",
                                                    "in.drum", "scene.toml"]
    assert set(rundir.Ownership.load(out).files) == {*rundir.RUN_FILES, *rundir.RUN_OUTPUTS}
    info = json.loads((out / "drum.json").read_text())
    assert info["n_grains"] == physics.grain_count(scene) and info["frame"] == "drum"
    assert info["scene_hash"] == scene_hash(scene)
    assert load_scene(out).data == scene.data  # a run directory is a scene too
    with pytest.raises(DrumlmpError, match="exists and is not empty"):
        render(scene, out)


def test_drum_json_says_what_the_analysis_used_to_read_from_other_files(tmp_path):
    """grain_d3_mean is the <d^3> of data.drum's grains and average_samples the Nrepeat of
    in.drum's ave/chunk line, so the analysis reads neither file (only old run directories)."""
    from drumlmp.analysis.runinfo import _mean_cubed_diameter

    scene = load_scene("mini", {"grains.polydispersity": 0.1})
    out = render(scene, tmp_path / "run")
    info = json.loads((out / "drum.json").read_text())
    every, repeat, freq = re.search(r"ave/chunk\s+(\d+)\s+(\d+)\s+(\d+)",
                                    (out / "in.drum").read_text()).groups()
    assert info["average_samples"] == int(repeat) == int(freq) // int(every) == 100
    assert info["grain_d3_mean"] == _mean_cubed_diameter(out)  # data.drum read back, exactly
    p = load_scene(out).grains.polydispersity
    assert p == scene.grains.polydispersity == 0.1
    assert info["grain_d3_mean"] == pytest.approx(physics.mean_cubed_diameter(p), rel=0.02)
    plain = json.loads((render(load_scene("mini", {"output.average_interval": 0}),
                               tmp_path / "plain") / "drum.json").read_text())
    assert plain["average_samples"] == 0 and plain["averages_file"] is None
    assert plain["grain_d3_mean"] == 1.0  # monodisperse


def test_bad_scene_writes_nothing(tmp_path):
    with pytest.raises(SceneError):
        render(load_scene("mini", {"grains.fill": 0.6, "grains.packing": 0.74}), tmp_path / "r")
    assert list(tmp_path.iterdir()) == []


def test_hash_names_the_resolved_state_point():
    a = load_scene("mini")
    assert scene_hash(a) == scene_hash(load_scene("mini"))
    assert scene_hash(a) != scene_hash(load_scene("mini", {"cohesion.A": 0.01}))
    # an explicit default is the same state point as an implicit one
    assert scene_hash(a) == scene_hash(load_scene("mini", {"contact.kn": 2e5}))


def test_templates_compute_nothing():
    """Every number a template prints comes from Python (render.deck_context): no arithmetic
    inside {{ }} or {% %} of any template (deck, fragments, LIGGGHTS deck, Slurm job)."""
    root = Path(__file__).resolve().parents[1] / "templates"
    tag = re.compile(r"\{\{.*?\}\}|\{%.*?%\}", re.S)
    # an operator between operands ('~' joins strings and '|' applies a filter: allowed)
    arithmetic = re.compile(r"[\w)\]'\"]\s*(\*\*|//|[-+*/%])\s*[\w(\['\"]")
    found = []
    for path in sorted(root.rglob("*.j2")):
        for match in tag.finditer(path.read_text()):
            inner = re.sub(r"(['\"]).*?\1", "''", match.group()[2:-2])  # string literals
            if arithmetic.search(inner):
                found.append(f"{path.relative_to(root)}: {match.group()}")
    assert not found, "arithmetic in templates (compute it in deck_context):\n" + "\n".join(found)
