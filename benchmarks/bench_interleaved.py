"""Loop-time ratios from short chunks of persistent LAMMPS processes, interleaved.

bench_cohesion_cost.py runs each variant as a whole `lmp` run of several seconds, one after
the other; on a machine whose speed drifts (the same loop took 3.4 to 7.1 s within an hour)
two runs a few seconds apart see different machines, and a ratio spreads by +-15-25 %.
Here every variant is one `lmp` process that reads the deck from a pipe and then waits; the
driver sends each process `run CHUNK` in turn, round after round, so the chunks that make a
ratio lie a fraction of a second apart.  Each chunk's time is LAMMPS's own "Loop time"; the
ratio of a round is its variant's chunk over the reference's chunk of the same round; the
result is the median over the rounds, its spread (quartiles, min-max) and a confidence
interval of the median (order statistics, distribution-free).  The order of the variants is
rotated every round, so no variant always runs right after the same neighbour.

The variants are those of bench_cohesion_cost.py (same settled mini bed, same decks, the
plugin's rotating gravity); --plugin-dir LABEL=DIR adds fused variants run with another
plugin build, named VARIANT@LABEL.

    .venv/bin/python benchmarks/bench_interleaved.py [--rounds 60] [--chunk-seconds 0.4]
        [--only none_grot,fused_tiny_grot] [--output runs/results/cohesion_cost_interleaved.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bench_cohesion_cost as bench  # a sibling: the script's folder is on sys.path

from drumlmp import lammps_log  # noqa: E402
from drumlmp.benchstats import summarise  # noqa: E402
from drumlmp.lammps_env import child_env, lmp_path  # noqa: E402

VARIANTS = {
    "none_grot": ("none", 0.0),
    "none_again_grot": ("none", 0.0),  # a second reference process: the A/A check
    "fused_A0_grot": ("fused", 0.0),
    "fused_tiny_grot": ("fused", 1e-12),
    "fused_A_grot": ("fused", bench.A_COH),
    "dmt_A_grot": ("dmt", bench.A_COH),
    "jkr_A_grot": ("jkr", bench.A_COH),
}
REFERENCE = "none_grot"


class Worker:
    """One `lmp` process that has read a deck (all but its `run`) and runs chunks on demand."""

    def __init__(self, run_dir: Path, setup: str, plugin_dir: str | None) -> None:
        env = child_env()
        if plugin_dir:
            env["DRUMLMP_PLUGIN_DIR"] = plugin_dir
        self.proc = subprocess.Popen([str(lmp_path()), "-log", "none", "-echo", "none"],
                                     cwd=run_dir, env=env, text=True, bufsize=1,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)  # fmt: skip
        self.first = True
        self.marks = 0
        self.atoms = 0
        self._send(setup)

    def _send(self, text: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(text)
        self.proc.stdin.flush()

    def run(self, steps: int) -> float:
        """Run ``steps`` steps; return LAMMPS's loop time of them (s)."""
        self.marks += 1
        mark = f"drumlmp-chunk-done-{self.marks}"
        # `pre no` once set up: the chunk then times the steps, not a re-initialisation
        pre = "yes" if self.first else "no"
        self.first = False
        self._send(f"run {steps} pre {pre} post no\nprint {mark}\n")
        loop = None
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            hit = lammps_log.loops(line)
            if hit:
                loop, self.atoms = hit[0].seconds, hit[0].atoms
            if line.strip() == mark:
                break
        else:
            raise RuntimeError(f"lmp stopped (exit {self.proc.wait()}) before {mark}")
        if loop is None:
            raise RuntimeError("no 'Loop time' line in a chunk's output")
        return loop

    def close(self) -> None:
        if self.proc.poll() is None:
            self._send("quit\n")
            self.proc.wait(timeout=60)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=60)
    parser.add_argument("--chunk-seconds", type=float, default=0.4,
                        help="steps per chunk: a reference chunk lasts about this (s)")  # fmt: skip
    parser.add_argument("--warmup", type=int, default=3, help="rounds run and discarded")
    parser.add_argument("--only", default="none_grot,fused_tiny_grot,fused_A_grot")
    parser.add_argument("--plugin-dir", action="append", default=[], metavar="LABEL=DIR")
    parser.add_argument("--bed", default="", help="keep the settled bed in this folder")
    parser.add_argument("--output", default=str(bench.RESULTS / "cohesion_cost_interleaved.json"))
    args = parser.parse_args()
    if args.rounds < 3 or args.warmup < 0 or args.chunk_seconds <= 0:
        parser.error("needs --rounds >= 3 (the thirds), --warmup >= 0, --chunk-seconds > 0")

    if any("=" not in item for item in args.plugin_dir):
        parser.error("--plugin-dir takes LABEL=DIR")
    names = args.only.split(",")
    if REFERENCE not in names:
        names.insert(0, REFERENCE)
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        sys.exit(f"unknown variant(s): {', '.join(unknown)} (known: {', '.join(VARIANTS)})")
    jobs: dict[str, tuple[str, float, str | None]] = {n: (*VARIANTS[n], None) for n in names}
    for item in args.plugin_dir:
        label, folder = item.split("=", 1)
        for n in names:
            if VARIANTS[n][0] == "fused":
                jobs[f"{n}@{label}"] = (*VARIANTS[n], os.path.abspath(folder))

    with tempfile.TemporaryDirectory() as tmp:
        run_dir, meta = bench.cached_bed(Path(args.bed) if args.bed else Path(tmp))

        def setup(kind: str, a: float) -> str:
            lines = bench.pair_for(kind, meta["gran"], a)
            deck = bench.variant_deck(lines, 1, meta["omega"], None, False, "rotating")
            return deck.rsplit("run ", 1)[0]  # every line but the run

        workers = {key: Worker(run_dir, setup(kind, a), folder)
                   for key, (kind, a, folder) in jobs.items()}  # fmt: skip
        try:
            probe = workers[REFERENCE].run(1000)
            steps = max(200, int(round(args.chunk_seconds / probe * 1000 / 100.0)) * 100)
            for key, worker in workers.items():
                if key != REFERENCE:
                    worker.run(1000)  # each sets up once, outside the timed rounds
            keys = list(workers)
            loops: dict[str, list[float]] = {k: [] for k in keys}
            total = args.warmup + args.rounds
            started = time.monotonic()
            for rnd in range(total):
                shift = rnd % len(keys)
                order = keys[shift:] + keys[:shift]
                times = {k: workers[k].run(steps) for k in order}
                if rnd >= args.warmup:
                    for k in keys:
                        loops[k].append(times[k])
                if (rnd + 1) % 10 == 0 or rnd + 1 == total:
                    print(f"round {rnd + 1}/{total} ({time.monotonic() - started:.0f} s)",
                          flush=True)
            atoms = workers[REFERENCE].atoms
        finally:
            for worker in workers.values():
                worker.close()

    ratios = {k: [a / b for a, b in zip(loops[k], loops[REFERENCE])]
              for k in keys if k != REFERENCE}  # fmt: skip
    # a build against the default build, variant by variant, round by round: the A/B itself
    builds = {k: [a / b for a, b in zip(loops[k], loops[k.split("@", 1)[0]])]
              for k in keys if "@" in k and k.split("@", 1)[0] in loops}  # fmt: skip
    result = {
        "atoms": atoms, "steps_per_chunk": steps, "rounds": args.rounds,
        "warmup_rounds": args.warmup,
        "reference": REFERENCE, "plugin_dirs": dict(i.split("=", 1) for i in args.plugin_dir),
        "chunk_loop_s": {k: summarise(v) for k, v in loops.items()},
        "ratio_over_reference": {k: summarise(v) for k, v in ratios.items()},
        # the bed keeps evolving from the saved restart (each process its own trajectory), and
        # with it the pairs per contact: the median of each third of the rounds shows a trend
        "build_over_default": {k: summarise(v) for k, v in builds.items()},
        "ratio_median_by_third": {k: [statistics.median(v[t * len(v) // 3:(t + 1) * len(v) // 3])
                                      for t in range(3)] for k, v in ratios.items()},
        "loop_s": loops,
        "goal_well_cost": bench.GOAL,
        "command": " ".join(["python", "benchmarks/bench_interleaved.py", *sys.argv[1:]]),
    }  # fmt: skip
    for k in loops:
        s = result["chunk_loop_s"][k]
        print(f"{k:>26}: chunk {s['median']:.4f} s ({s['min']:.4f}-{s['max']:.4f})")
    for k, s in result["ratio_over_reference"].items():
        lo, hi = s["ci95_median"]
        thirds = " ".join(f"{x:.3f}" for x in result["ratio_median_by_third"][k])
        print(f"{k:>26} / {REFERENCE}: {s['median']:.4f}  95% CI of median {lo:.4f}-{hi:.4f}"
              f"  quartiles {s['quartiles'][0]:.4f}-{s['quartiles'][1]:.4f}  thirds {thirds}")
    for k, s in result["build_over_default"].items():
        lo, hi = s["ci95_median"]
        print(f"{k:>26} / {k.split('@', 1)[0]}: {s['median']:.4f}  95% CI of median "
              f"{lo:.4f}-{hi:.4f}")
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
