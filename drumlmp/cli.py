"""Command line: ``drumlmp render|run|info|build-plugin|demo`` here, and the subcommands
registered next to the code they drive: ``analyze|compare|export`` (:mod:`drumlmp.analysis`),
``sweep|status|collect|submit`` (:mod:`drumlmp.campaign_cli`), ``estimate``
(:mod:`drumlmp.estimate`).

Every user error (bad scene, bad file, missing compiler, LAMMPS error) ends in one line
``drumlmp: <problem>`` on stderr and exit code 2, with nothing half-written.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable
from pathlib import Path

from drumlmp.arguments import (  # noqa: F401 (re-exported: drumlmp.cli.count, ...)
    MAX_RANKS,
    count,
    path_text,
    plain_text,
    positive_number,
    set_text,
)
from drumlmp.errors import DrumlmpError
from drumlmp.rundir import is_run_dir, one_line

EXIT_USER_ERROR = 2


class ArgumentParser(argparse.ArgumentParser):
    """argparse, but usage errors exit with code 2 and one line (argparse's own code is 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        command = " ".join(self.prog.split()[1:])  # "drumlmp run" -> "run", "drumlmp" -> ""
        see = f"drumlmp {command} --help" if command else "drumlmp --help"
        self.exit(EXIT_USER_ERROR, f"drumlmp: {one_line(message)} (see {see})\n")


# argument types live in drumlmp.arguments (the campaign and estimate commands use them too)


def _overrides(pairs: list[str] | None) -> dict:
    from drumlmp.scene import parse_override

    return dict(parse_override(pair) for pair in pairs or [])


def _load(args: argparse.Namespace):
    from drumlmp.scene import load_scene

    return load_scene(args.scene, _overrides(args.set))


def cmd_render(args: argparse.Namespace) -> int:
    from drumlmp.engines import REGISTRY

    engine = REGISTRY[args.engine]
    scene = _load(args)
    if args.warm_start is not None:
        if args.engine != "lammps":
            raise DrumlmpError(f"--warm-start: the {args.engine} engine starts from a poured "
                               "bed only (a warm start writes a LAMMPS data file)")
        from drumlmp.render import render

        print(render(scene, args.output, overwrite=args.force, warm_start=args.warm_start))
        return 0
    print(engine.render(scene, args.output, overwrite=args.force))
    for note in engine.after_render(scene):
        print(f"warning: {note}", file=sys.stderr)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from drumlmp.runner import check_damaged, check_state_files

    target = Path(args.scene)
    check_damaged(target)  # a run directory that lost in.drum is not a scene to render again
    engine = args.engine
    if is_run_dir(target):
        from drumlmp.engines import engine_of_run_dir

        engine = engine_of_run_dir(target)  # a run directory is run by its own engine
        if args.set:
            raise DrumlmpError(f"{target} is a run directory: --set applies to scenes only")
        if args.output is not None:
            raise DrumlmpError(f"{target} is a run directory already: drop -o (it runs where "
                               "it is)")
        if args.force:
            raise DrumlmpError(f"{target} is a run directory: --force applies to scenes only "
                               "(it would replace the directory being run)")
    elif args.resume:
        raise DrumlmpError(f"--resume needs a run directory (holding in.drum); {target} is "
                           "not one")
    from drumlmp.engines import REGISTRY

    chosen = REGISTRY.get(engine, REGISTRY["lammps"])  # drum.json without a known engine
    run = chosen.run
    if is_run_dir(target):
        from drumlmp.rundir import hold

        check_state_files(target)  # before the lock: a refusal writes nothing
        # drumlmp.runner.run holds the lammps engine's directories itself
        with contextlib.nullcontext() if chosen.holds_run_dir else hold(target):
            result = run(target, np=args.np, progress=not args.quiet, resume=args.resume)
    else:
        result = run(_load(args), args.output, np=args.np, progress=not args.quiet,
                     overwrite=args.force)
    rate = result.steps / result.wall_time if result.wall_time else float("nan")
    print(f"{result.run_dir}: {result.steps} steps in {result.wall_time:.1f} s "
          f"({rate:.0f} steps/s)")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from drumlmp import accuracy, physics
    from drumlmp.estimate import cost_line

    scene = _load(args)
    nums = physics.scene_numbers(scene)
    if args.json:
        print(json.dumps({"scene": scene.to_dict(), **nums.as_dict(),
                          "accuracy": accuracy.scene_accuracy(scene)}, indent=2))
        return 0
    d = scene.drum
    rows = [
        ("scene", f"{scene.scene.name} ({scene.source})"),
        ("drum", f"R = {d.radius:g} d, W = {d.width:g} d, {d.axis}, {d.wall} wall, "
                 f"rotation by {d.rotation}"),
        ("grains N", f"{nums.grains} (+ {nums.wall_particles} wall grains)"),
        ("Omega", f"{d.omega:g} /tau,  Fr = R Omega^2/g = {nums.froude:.3g}"),
        ("contact t_c", f"{nums.collision_time:.4g} tau = {nums.steps_per_collision:.1f} steps "
                        f"of dt = {scene.numerics.dt:g}"),
        ("restitution e_n", f"{nums.restitution:.4f}"),
        ("largest dt", f"{nums.max_stable_dt:.3g} tau "
                       f"(t_c/{scene.numerics.min_steps_per_collision:g})"),
        ("cohesion", f"A = {scene.cohesion.A:g} mgd, sigma = {scene.cohesion.sigma:g} d, "
                     f"pull-off at contact {nums.pull_off_at_contact:.3g} mg, "
                     f"max {nums.max_cohesive_force:.3g} mg"),
        ("steps", f"{'at most ' if scene.stages.stop_when_steady else ''}{nums.total_steps} "
                  f"(settle {scene.fill.settle_time:g} + equilibrate "
                  f"{scene.stages.equilibrate:g} + production {scene.stages.production:g} tau)"),
        ("cost", cost_line(scene, nums)),
    ]
    rows += accuracy.info_rows(scene)
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"{key:>{width}}  {value}")
    warnings = physics.frame_warnings(scene, nums)
    warnings += [w for w in (accuracy.cohesive_softening(scene)[1],) if w]
    for warning in warnings:
        print(f"warning: {warning}")
    return 0


def cmd_build_plugin(args: argparse.Namespace) -> int:
    from drumlmp.plugin import ensure_plugin, plugin_version

    path = ensure_plugin(verbose=True)
    print(f"{path}  ({plugin_version()})")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from drumlmp.demo import demo

    return demo(Path(args.output), np=args.np)


def _scene_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", type=path_text,
                   help="preset name (mini, paper-periodic, paper-endwalls), a scene TOML "
                        "file, or a run directory")
    p.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE", type=set_text,
                   help="override a scene field (repeatable), e.g. --set cohesion.A=0.1")


def _engine_argument(p: argparse.ArgumentParser) -> None:
    from drumlmp.engines import ENGINES

    p.add_argument("--engine", choices=ENGINES, default="lammps",
                   help="lammps (the lammps wheel, default) or liggghts (LIGGGHTS-PUBLIC 3.8, "
                        "cohesionless scenes only; a run directory's own engine is used)")


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(prog="drumlmp", description="Rotating drums of cohesive grains "
                            "on LAMMPS (Brewster, Grest & Levine, PRE 79, 011305, 2009).")
    from drumlmp import __version__

    parser.add_argument("--version", action="version", version=f"drumlmp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)

    p = sub.add_parser("render", help="write a run directory (deck, data, scene) without running")
    _scene_arguments(p)
    p.add_argument("-o", "--output", type=path_text,
                   help="run directory (default runs/<name>-<hash>)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing run directory (only one drumlmp made, not running)")
    p.add_argument("--warm-start", type=path_text, metavar="RUN_DIR",
                   help="start from the last production frame of this finished run of the "
                        "same drum (no settling; see drumlmp.warmstart)")
    _engine_argument(p)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("run", help="render and run a scene (or run an existing run directory)")
    _scene_arguments(p)
    p.add_argument("-o", "--output", type=path_text,
                   help="run directory (default runs/<name>-<hash>)")
    p.add_argument("--np", type=count, default=1, help="MPI ranks (mpich wheel's mpirun)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing run directory (only one drumlmp made, not running)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", action="store_true",
                   help="continue a killed run directory from its last checkpoint")
    _engine_argument(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("info", help="grain count, Froude number, contact time, cost estimate")
    _scene_arguments(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("build-plugin", help="compile the Gaussian-cohesion LAMMPS plugin")
    p.set_defaults(func=cmd_build_plugin)

    p = sub.add_parser("demo", help="run the mini drum, analyse it and draw its picture")
    p.add_argument("-o", "--output", default="runs/demo-mini", type=path_text,
                   help="run directory (an earlier demo there is replaced; nothing else is)")
    p.add_argument("--np", type=count, default=1, help="MPI ranks")
    p.set_defaults(func=cmd_demo)

    for register in _extensions():
        register(sub)
    return parser


def _extensions() -> list[Callable]:
    """Subcommands defined next to the code they drive (analysis, campaigns, ...)."""
    found = []
    for module, name in (("drumlmp.analysis", "add_cli"), ("drumlmp.campaign_cli", "add_cli"),
                         ("drumlmp.estimate", "add_cli")):
        try:
            mod = __import__(module, fromlist=[name])
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            continue
        if hasattr(mod, name):
            found.append(getattr(mod, name))
    return found


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DrumlmpError as exc:
        print(f"drumlmp: {one_line(str(exc))}", file=sys.stderr)
        return EXIT_USER_ERROR
    except OSError as exc:  # a file the user named cannot be read or written
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"drumlmp: {one_line(where + (exc.strerror or str(exc)))}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("drumlmp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
