"""Run the simulations of the accuracy studies serially (one process at a time).

    .venv/bin/python benchmarks/study_runs.py stiffness replicas
    .venv/bin/python benchmarks/study_runs.py size --kn 2e5
    .venv/bin/python benchmarks/study_runs.py width --kn 2e5

Finished cases (same resolved scene) are reused. The study_*.py scripts analyse them.
"""

from __future__ import annotations

import argparse

import study_common as sc  # a sibling: the script's folder is on sys.path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("groups", nargs="+", choices=("stiffness", "replicas", "size", "width"))
    p.add_argument("--kn", type=float, default=2e5, help="contact stiffness of the size runs")
    p.add_argument("--only", nargs="*", help="case names to run (default all of the group)")
    args = p.parse_args()
    for g in args.groups:
        cases = {"stiffness": sc.stiffness_cases, "replicas": sc.replica_cases,
                 "size": lambda: sc.size_cases(args.kn),
                 "width": lambda: sc.width_cases(args.kn)}[g]()
        for name, over in cases.items():
            if args.only and name not in args.only:
                continue
            sc.run_case(name, over)


if __name__ == "__main__":
    main()
