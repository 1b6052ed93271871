"""Cost estimates: arithmetic from a given rate, calibration cached per machine, campaigns."""

from __future__ import annotations

import json
import os
import sys

import pytest

from drumlmp import estimate as est
from drumlmp.scene import load_scene


def test_scene_cost_of_the_paper_drum_by_hand():
    """The paper's periodic drum priced by hand, not by the estimator's own formula: 561 366
    grains (0.40 pi 142^2 20 * 0.58 / (pi/6)) + 17 900 wall grains = 579 266 atoms (the count
    in its rendered data file), 60 + 2000 + 200 tau at dt = 1e-4 = 2.26e7 steps; at 5e6
    grain-steps per core-second (the frozen wall grains are not counted) 704.83 core-hours,
    11.0 h on 64 ranks; 21 dump frames of the grains at 80 bytes each."""
    cost = est.scene_cost(load_scene("paper-periodic"), rate=5e6, np=64)
    assert 0.40 * 142**2 * 20 * 0.58 * 6 == pytest.approx(cost["grains"], abs=1)
    assert cost["atoms"] == 579_266 and cost["grains"] == 561_366
    assert cost["steps"] == 22_600_000
    assert cost["core_hours"] == pytest.approx(561_366 * 22_600_000 / 5e6 / 3600)
    assert cost["core_hours"] == pytest.approx(704.83, abs=0.01)
    assert cost["wall_hours"] == pytest.approx(704.83 / 64, abs=1e-3)
    assert cost["disk"]["dumps"] == 21 * 561_366 * 80
    assert not cost["upper_bound"]
    # equilibration that ends when steady: the same arithmetic, flagged as an upper bound
    adaptive = est.scene_cost(load_scene("paper-periodic", {"stages.stop_when_steady": True}),
                              rate=5e6, np=64)
    assert adaptive["upper_bound"] and adaptive["core_hours"] == cost["core_hours"]


@pytest.mark.lammps
def test_cost_counts_what_the_rendered_run_does(tmp_path):
    """Atoms and steps against the rendered data file and deck, and the dump's disk estimate
    against the dump a short run writes: 80 bytes per grain and frame is sized for paper-size
    drums (three-digit coordinates), so on the mini drum (62 bytes here, 70 in a flowing bed)
    it must be an upper bound by less than a third."""
    import re

    from drumlmp.render import render
    from drumlmp.runner import run

    scene = load_scene("mini", {"fill.settle_time": 0.01, "stages.equilibrate": 0.0,
                                "stages.production": 0.02, "output.dump_interval": 0.01,
                                "output.average_interval": 0.0})
    cost = est.scene_cost(scene, rate=1e7)
    run_dir = render(scene, tmp_path / "run")
    data = (run_dir / "data.drum").read_text()
    assert cost["atoms"] == int(re.search(r"^(\d+) atoms$", data, re.M).group(1))
    deck = (run_dir / "in.drum").read_text()
    assert cost["steps"] == sum(int(n) for n in re.findall(r"^run\s+(\d+)", deck, re.M))
    run(str(run_dir), progress=False)
    dump = (run_dir / "dump.grains.lammpstrj").stat().st_size
    assert dump <= cost["disk"]["dumps"] < 1.35 * dump


@pytest.mark.lammps
def test_calibration_is_measured_once_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path))
    calls = []
    real_run = est._loop_rate

    def counting(log, grains):
        calls.append(log)
        rate = real_run(log, grains)
        loop = est.lammps_log.loops(log.read_text())[-1]  # the turning, after the settling
        assert grains == 1782 and loop.steps == round(est.CALIBRATION_TAU / 1e-4)
        assert rate == pytest.approx(loop.atom_steps_per_second * 1782 / loop.atoms)
        return rate

    monkeypatch.setattr(est, "_loop_rate", counting)
    monkeypatch.setattr(est, "CALIBRATION_TAU", 0.05)
    assert est.cached_rate(False) is None
    first = est.calibrate(cohesive=False)
    again = est.calibrate(cohesive=False)
    assert first == again and len(calls) == 1
    assert 1e5 < first["grain_steps_per_core_second"] < 1e9
    assert first["settle_tau"] == 8.0  # the mini preset's own settling
    stored = json.loads((tmp_path / "calibration.json").read_text())
    assert list(stored.values())[0] == first
    assert est.cached_rate(False) == first["grain_steps_per_core_second"]
    assert est.cached_rate(True) is None  # the cohesive rate is measured on its own


def test_an_older_atom_step_calibration_is_kept_and_not_used(tmp_path, monkeypatch):
    """A cache written before grain-steps (its keys without the version, its rate in
    atom-steps of a loose bed) is valid JSON of ours: read without complaint, never used."""
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path))
    old_key = est._key(False).removeprefix(est.CALIBRATION_VERSION + "|")
    (tmp_path / "calibration.json").write_text(json.dumps(
        {old_key: {"atom_steps_per_core_second": 1.44e7, "scene": "mini"}}))
    assert est.cached_rate(False) is None
    assert est.read_cache(tmp_path / "calibration.json")[old_key]["scene"] == "mini"


def test_info_prices_at_this_machines_calibration_or_says_it_is_a_default(tmp_path,
                                                                         monkeypatch):
    """drumlmp info runs nothing: its cost line uses a cached calibration of the scene's kind
    (dry or cohesive) when there is one, else the package default, and says which. The mini
    drum: 1782 grains x 580 000 steps at 5e6 grain-steps/s = 206.7 CPU s, 35.6 CPU s per
    tau... over dt = 1e-4: 1782 / 1e-4 / 5e6 = 3.564 CPU s per tau."""
    from drumlmp import physics

    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path))
    scene = load_scene("mini")
    nums = physics.scene_numbers(scene)
    line = est.cost_line(scene, nums)
    assert line.endswith("(a default; drumlmp estimate measures it)")
    assert f"{physics.DEFAULT_GRAIN_STEPS_PER_CORE_SECOND:.3g} grain-steps/s/core" in line
    (tmp_path / "calibration.json").write_text(json.dumps(
        {est._key(False): {"grain_steps_per_core_second": 5e6}}))
    line = est.cost_line(scene, nums)
    assert "1.03e+09 grain-steps = 0.0574 core-hours (3.56 CPU s per tau) at 5e+06" in line
    assert line.endswith("(this machine's calibration)")
    cohesive = load_scene("mini", {"cohesion.A": 0.1})
    assert "(a default" in est.cost_line(cohesive, physics.scene_numbers(cohesive))


def test_a_cohesive_calibration_is_not_reused_across_plugin_sources(monkeypatch):
    """The plugin's code sets the cohesive rate (its rotating-gravity fix took 13 % off a
    cohesive loop), so a cohesive calibration is keyed by the plugin's source hash; a dry one
    does not depend on the plugin."""
    from drumlmp import plugin

    keys = {}
    for digest in ("a" * 64, "b" * 64):
        monkeypatch.setattr(plugin, "source_hash", lambda version=None, d=digest: d)
        keys[digest] = (est._key(True), est._key(False))
    (coh_a, dry_a), (coh_b, dry_b) = keys.values()
    assert coh_a != coh_b and coh_a.endswith("plugin-" + "a" * 12)
    assert dry_a == dry_b and dry_a.endswith("|dry")


def test_campaign_estimate_sums_its_state_points(tmp_path):
    campaign = tmp_path / "omega.toml"
    campaign.write_text('name = "omega"\nbase = "mini"\n[sweep]\n"drum.omega" = [0.01, 0.02]\n')
    result = est.estimate(str(campaign), rate=4e6)
    assert [r["label"] for r in result["runs"]] == ["omega0.01", "omega0.02"]
    assert result["total"]["core_hours"] == pytest.approx(
        sum(r["core_hours"] for r in result["runs"]))
    single = est.estimate("mini", {"drum.omega": 0.01}, rate=4e6)
    assert single["runs"][0]["core_hours"] == pytest.approx(result["runs"][0]["core_hours"])


def test_calibration_cache_falls_back_from_a_read_only_home(tmp_path, monkeypatch):
    """An unwritable ~/.cache (here: under a plain file, which no user, root included, can
    create folders in): the calibration goes to the next cache root, as the plugin does, and
    is found there again; one already in the user's cache wins."""
    blocker = tmp_path / "home-is-a-file"
    blocker.write_text("")
    monkeypatch.delenv("DRUMLMP_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker / ".cache"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    monkeypatch.setattr(sys, "prefix", str(blocker / "venv"))
    path = est.cache_file()
    assert path == tmp_path / "tmp" / f"drumlmp-{os.getuid()}" / "calibration.json"
    path.parent.mkdir(parents=True)
    path.write_text("{}")
    assert est.cache_file() == path  # found there again
    home = tmp_path / "home" / ".cache"
    (home / "drumlmp").mkdir(parents=True)
    (home / "drumlmp" / "calibration.json").write_text("{}")
    monkeypatch.setenv("XDG_CACHE_HOME", str(home))
    assert est.cache_file() == home / "drumlmp" / "calibration.json"


def test_campaign_past_the_gravity_frame_is_told_before_it_runs(tmp_path, capsys):
    """Fr = R Omega^2 / g above 1e-2 or 2 Omega sqrt(gR) / g above 0.1 in the rotating-gravity
    frame: estimate says how many points and how far, on stderr and in its JSON; the same
    sweep in the wall frame, or at low rates, says nothing."""
    from drumlmp.cli import main

    R = load_scene("mini").drum.radius
    slow, fast = 0.01 / (2.0 * R**0.5), 0.2 / R**0.5  # Coriolis scale 0.01; Fr = 0.04 / R
    fast_fr = R * fast**2
    for rotation, omegas, expect in (("gravity", [slow, fast], "1 of 2"),
                                     ("gravity", [slow], None), ("wall", [slow, fast], None)):
        campaign = tmp_path / f"{rotation}{len(omegas)}.toml"
        campaign.write_text(f'name = "c{rotation}{len(omegas)}"\nbase = "mini"\n'
                            f'[set]\n"drum.rotation" = "{rotation}"\n'
                            f'[sweep]\n"drum.omega" = {omegas}\n')
        warning = est.estimate(str(campaign), rate=4e6)["frame_warning"]
        assert main(["estimate", str(campaign), "--rate", "4e6"]) == 0
        err = capsys.readouterr().err
        if expect is None:
            assert warning is None and "rotating-gravity" not in err
        else:
            assert warning.startswith(expect) and "Coriolis scale" in warning
            assert f"{max(fast_fr, R * slow**2):.3g}" in warning  # the largest Fr named
            assert "warning: " + warning in err
