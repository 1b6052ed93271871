"""The mini-drum demo: run the ``mini`` preset, analyse it, show its pictures, its movie and
its numbers."""

from __future__ import annotations

from pathlib import Path

from drumlmp import physics, rundir
from drumlmp.jsonfiles import write_json_atomic
from drumlmp.runner import run
from drumlmp.scene import load_scene


def demo(out_dir: Path, np: int = 1) -> int:
    """Run the mini drum into ``out_dir`` (replacing an earlier demo, and nothing else: a
    directory drumlmp did not make, or one whose run is in progress, is refused), analyse it,
    report."""
    from drumlmp.analysis import analyze_run

    rundir.check_replaceable(out_dir, "demo directory", "run")  # before the first word is printed
    scene = load_scene("mini")
    nums = physics.scene_numbers(scene)
    print(f"drumlmp demo: mini drum, R = {scene.drum.radius:g} d, W = {scene.drum.width:g} d, "
          f"{nums.grains} grains, Omega = {scene.drum.omega:g}/tau, "
          f"{nums.total_steps} steps (about {nums.core_hours * 3600:.0f} s on one core)")
    result = run(scene, out_dir, np=np, overwrite=True)
    print(f"simulated {result.steps} steps in {result.wall_time:.1f} s")
    summary = analyze_run(result.run_dir, movie=True)
    analysis = result.run_dir / rundir.ANALYSIS
    # the angles twice: the paper's measure (regions of constant slope, the wall shoulders
    # cut) and the fixed thirds (docs/analysis.md)
    keys = ("theta_top_paper", "theta_bottom_paper", "delta_theta_paper", "shape_paper",
            "theta_top", "theta_bottom", "delta_theta", "shape", "overall_angle",
            "delta_over_R", "flowing_layer_thickness", "mass_flux_imbalance", "regime")
    print("measured (lab frame, production stage):")
    for key in keys:
        if key in summary:
            value, err = summary[key], summary.get(f"{key}_err")
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            if isinstance(err, float):
                text += f" +- {err:.2g}"
            print(f"  {key:>24} = {text}")
    print(f"tables and figures: {analysis}")
    for png in sorted(analysis.glob("*.png")):
        print(f"  {png}")
    print(f"movie (Fig. 1 over the production stage, {summary['movie_frames']} frames, "
          f"{(analysis / summary['movie']).stat().st_size / 1e6:.1f} MB): "
          f"{analysis / summary['movie']}")
    rundir.own(analysis, ["demo.json"])  # recorded before it is written
    write_json_atomic(analysis / "demo.json", {"wall_time": result.wall_time,
                                               "steps": result.steps})
    return 0
