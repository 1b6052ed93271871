"""The ``analyze``, ``compare`` and ``export`` subcommands (registered by drumlmp.cli through
add_cli).

Importing this module is cheap: the analysis itself is imported when a command runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def cmd_analyze(args: argparse.Namespace) -> int:
    """``drumlmp analyze RUNDIR [--source auto|dumps|averages] [-o OUT]``."""
    from drumlmp.analysis.pipeline import analyze_run

    out = Path(args.output) if args.output else None
    s = analyze_run(Path(args.run_dir), source=args.source, out_dir=out, movie=args.movie)
    target = out or Path(args.run_dir) / "analysis"

    def f(key: str, digits: int = 2) -> str:
        v, e = s.get(key), s.get(key + "_err")
        if v is None:
            return "n/a"
        return f"{v:.{digits}f}" + (f" ± {e:.{digits}f}" if e is not None else "")

    print(f"{target}: {s['source']}, {s['frames_used']} frames, t = "
          f"{s['time_span'][0]:g}-{s['time_span'][1]:g} tau")
    print(f"  paper's measure: theta_top {f('theta_top_paper', 1)}°, theta_bottom "
          f"{f('theta_bottom_paper', 1)}°, delta_theta {f('delta_theta_paper', 1)}° "
          f"({s.get('shape_paper', 'n/a')})")
    print(f"  thirds: theta_top {f('theta_top', 1)}°, theta_bottom {f('theta_bottom', 1)}°, "
          f"overall {f('overall_angle', 1)}°, delta_theta {f('delta_theta', 1)}° "
          f"({s['shape']})")
    print(f"  vortex core ({f('vortex_x')}, {f('vortex_y')}) d, delta/R "
          f"{f('delta_over_R', 3)}, flowing layer {f('flowing_layer_thickness', 1)} d")
    print(f"  plug w {f('plug_w')} d (Eq. 8: {f('plug_w_eq8')} d); mass flux down/up "
          f"{f('mass_flux_down', 3)} / {f('mass_flux_up', 3)} d sqrt(gd), imbalance "
          f"{f('mass_flux_imbalance', 2)}")
    print(f"  flow regime: {s.get('regime', 'unknown')}")
    if s.get("movie"):
        print(f"  movie: {target / s['movie']} ({s['movie_frames']} frames)")
    for warning in s.get("warnings", []):
        print(f"warning: {target}: {warning}", file=sys.stderr)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """``drumlmp compare RUNDIR... -o OUT``."""
    from drumlmp.analysis.pipeline import compare_runs

    table = compare_runs([Path(p) for p in args.run_dirs], Path(args.output))
    cols = [c for c in ("run", "omega", "cohesion_A", "theta_top", "delta_theta", "shape",
                        "delta_over_R", "plug_w", "mass_flux_imbalance") if c in table]
    print(table[cols].to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print(f"{args.output}: compare_summary.csv and figures")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    """``drumlmp export RUNDIR [--vtk] [--movie] [-o DIR] [-q]``."""
    from drumlmp.analysis.export import export_run

    r = export_run(Path(args.run_dir), Path(args.output) if args.output else None,
                   vtk=args.vtk, movie=args.movie, progress=not args.quiet)
    if r.frames:
        print(f"{r.out_dir}: {r.frames} frames as VTK points (grains.pvd), "
              f"{', '.join(f for f in r.files if f.endswith(('.vtu', '.vtk')))}")
    if r.movie is not None:
        print(f"{r.movie}: {r.movie_frames} frames")
    for note in r.missing:
        print(f"warning: not written: {note}", file=sys.stderr)
    return 0


def add_cli(subparsers: argparse._SubParsersAction) -> None:
    """Add ``analyze``, ``compare`` and ``export`` to an argparse subparsers object."""
    p = subparsers.add_parser("analyze", help="analyse a finished run: surface, angles, "
                              "velocity field, vortex core, plug (paper Figs. 1-6)")
    p.add_argument("run_dir", metavar="RUNDIR", help="run directory (holds drum.json)")
    p.add_argument("--source", choices=("auto", "dumps", "averages"), default="auto",
                   help="grain dumps (through MDAnalysis) or the in-situ grid averages; "
                        "auto: dumps if present")
    p.add_argument("-o", "--output", metavar="OUT", help="output directory "
                   "(default RUNDIR/analysis)")
    p.add_argument("--movie", action="store_true", help="also fig1_movie.gif: Fig. 1 over "
                   "the production stage (one more pass over the dump)")
    p.set_defaults(func=cmd_analyze)

    p = subparsers.add_parser("compare", help="overlay several analysed runs (an Omega or A "
                              "series) as in the paper's Figs. 2, 3, 5, 6")
    p.add_argument("run_dirs", metavar="RUNDIR", nargs="+", help="run directories")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output directory")
    p.set_defaults(func=cmd_compare)

    p = subparsers.add_parser("export", help="a run for ParaView (VTK points, grid, wall; "
                              "lab frame) and as a moving Fig. 1 (GIF)")
    p.add_argument("run_dir", metavar="RUNDIR", help="run directory (holds drum.json)")
    p.add_argument("--vtk", action="store_true", help="every production frame as VTK points "
                   "with a .pvd time series, the grid averages and the drum wall")
    p.add_argument("--movie", action="store_true", help="fig1_movie.gif: Fig. 1 over the "
                   "production stage")
    p.add_argument("-o", "--output", metavar="DIR", help="output directory (default "
                   "RUNDIR/export; an earlier export there is replaced, nothing else)")
    p.add_argument("-q", "--quiet", action="store_true", help="no frame counter")
    p.set_defaults(func=cmd_export)
