"""Accuracy of one binary collision against steps per collision N (dt = t_c/N), next to what a
tau of the mini drum costs at that dt.

Collision: two unit grains head-on at relative speed 1, pair gran/hooke/history as in the deck
(kn = 2e5, kt = 2/7 kn, gamma_n = 50, mu = 0.5). e_n = |v_out/v_in| against the analytic
exp(-gamma_n t_c/2); the largest overlap against the analytic undamped v sqrt(m_eff/kn) (the
damped contact overlaps less); the energy error from the same collision with gamma_n = 0
(|KE_out - KE_in| / KE_in, zero for an exact integrator).

Impact phase: where inside a time step the grains first touch changes the discrete contact
(its first overlap lies anywhere in [0, v dt)), so each N is measured at --phases phases
phi = k/phases: the initial gap is 0.01 d + phi v dt. Whether the contact spans a whole number
of steps matters as much (at a whole N every phase gives nearly the same error, at N + 1/2 the
contacts last one step more or less), so each row also samples N + 1/2 (column n_spread). The
CSV keeps the median, smallest and largest e_n error over all of these (e_n_rel_error, _min,
_max) and the error at phi = 0, N itself (e_n_rel_error_phase0). One row is the paper's
dt = 1e-4 itself (N = 49.7, n_spread 0: that dt only).

CPU per tau: the mini drum settled for --settle tau, then --tau timed, at the same dt. That is a
timing (it needs an idle machine): with --keep-cpu the column is copied from the existing CSV
(rows of the same N) instead of measured, and rows without a value get NaN.
Writes runs/results/contact_resolution.csv and .png.

    .venv/bin/python benchmarks/bench_contact_resolution.py [--tau 0.05] [--phases 16]
        [--keep-cpu]
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import subprocess
import tempfile
from pathlib import Path

from drumlmp import physics
from drumlmp.lammps_env import child_env, lmp_path, open_lammps
from drumlmp.lammps_log import read_loops
from drumlmp.render import render
from drumlmp.scene import load_scene

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
KN, GAMMA = 2e5, 50.0
PAPER_DT = 1e-4
N_PAPER = physics.collision_time(KN, GAMMA) / PAPER_DT  # 49.7
NS = (5, 7, 10, 15, 20, N_PAPER, 50, 100, 200)


def collision(n: float, gamma_n: float, phase: float = 0.0) -> tuple[float, float, float]:
    """(e_n, max overlap, relative KE change) of a head-on collision at dt = t_c/n, the grains
    first touching ``phase`` of a step later than at phase 0."""
    tc = physics.collision_time(KN, GAMMA)  # same dt for both dampings
    dt = tc / n
    half_gap = 0.005 + 0.5 * phase * dt  # closing at relative speed 1
    lmp = open_lammps()
    try:
        for line in f"""units lj
atom_style sphere
boundary f f f
newton off
comm_modify vel yes
region box block -3 3 -3 3 -3 3
create_box 1 box
create_atoms 1 single {-0.5 - half_gap!r} 0 0
create_atoms 1 single {0.5 + half_gap!r} 0 0
set type 1 diameter 1.0
set type 1 density {6 / math.pi}
pair_style gran/hooke/history {KN} {KN * 2 / 7} {gamma_n} 0 0.5 0
pair_coeff * *
neighbor 0.1 bin
timestep {dt}
fix 1 all nve/sphere
velocity all set 0 0 0
set atom 1 vx 0.5
set atom 2 vx -0.5
run 0 post no""".splitlines():
            lmp.command(line)
        overlap, steps = 0.0, 0
        while True:
            lmp.command("run 1 pre no post no")
            steps += 1
            x = lmp.numpy.extract_atom("x")
            overlap = max(overlap, 1.0 - (x[1][0] - x[0][0]))
            if (overlap > 0 and x[1][0] - x[0][0] > 1.0) or steps > 20 * n + 100:
                break
        v = lmp.numpy.extract_atom("v")
        e = (v[1][0] - v[0][0]) / 1.0  # v_in = -1 (approaching), v_out > 0
        ke = 0.5 * (v[0][0] ** 2 + v[1][0] ** 2)  # unit masses
        return e, overlap, abs(ke - 0.25) / 0.25
    finally:
        lmp.close()


def cpu_per_tau(n: int, settle: float, tau: float, tmp: Path) -> float:
    # the scene's bound counts the undamped t_c (slightly shorter): clamp N = 5 onto it
    dt = min(physics.collision_time(KN, GAMMA) / n, physics.collision_time(KN, 0.0) / 5)
    # whole numbers of steps: scene fields are rounded to dt multiples
    over = {"numerics.dt": dt, "numerics.min_steps_per_collision": 5.0,
            "fill.settle_time": round(settle / dt) * dt, "stages.equilibrate": 0.0,
            "stages.production": max(1, round(tau / dt)) * dt,
            "output.dump_interval": 0.0, "output.average_interval": 0.0,
            "output.thermo_interval": max(1, round(tau / dt)) * dt}
    scene = load_scene("mini", over)
    run_dir = render(scene, tmp / f"n{n}")
    subprocess.run([str(lmp_path()), "-in", "in.drum", "-screen", "none", "-log", "log.lammps"],
                   cwd=run_dir, env=child_env(), check=True)
    loop = read_loops(run_dir / "log.lammps")[-1].seconds
    return loop / scene.stages.production


def previous_cpu() -> dict[float, float]:
    """cpu_s_per_tau_mini of the existing CSV by steps per collision (for --keep-cpu)."""
    try:
        with open(RESULTS / "contact_resolution.csv", newline="") as fh:
            return {round(float(r["steps_per_collision"]), 6): float(r["cpu_s_per_tau_mini"])
                    for r in csv.DictReader(fh)}
    except (OSError, KeyError, ValueError):
        return {}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tau", type=float, default=0.05)
    parser.add_argument("--settle", type=float, default=0.3)
    parser.add_argument("--phases", type=int, default=16)
    parser.add_argument("--keep-cpu", action="store_true",
                        help="copy the CPU column from the existing CSV instead of timing")
    args = parser.parse_args()
    e_exact = physics.restitution(KN, GAMMA)
    d_exact = 1.0 * math.sqrt(0.5 / KN)
    kept = previous_cpu() if args.keep_cpu else {}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in NS:
            phases = [k / args.phases for k in range(args.phases)]
            spread = 0.0 if n == N_PAPER else 0.5  # the paper's dt: that dt alone
            errors = [collision(n + dn, GAMMA, phi)[0] / e_exact - 1
                      for phi in phases for dn in ((0.0, spread) if spread else (0.0,))]
            e, overlap, _ = collision(n, GAMMA)
            _, overlap0, energy_error = collision(n, 0.0)
            if args.keep_cpu:
                cpu = kept.get(round(n, 6), math.nan)
            else:
                cpu = cpu_per_tau(n, args.settle, args.tau, Path(tmp))
            rows.append({"steps_per_collision": n, "dt": physics.collision_time(KN, GAMMA) / n,
                         "e_n": e, "e_n_exact": e_exact,
                         "e_n_rel_error": statistics.median(errors),
                         "e_n_rel_error_min": min(errors), "e_n_rel_error_max": max(errors),
                         "e_n_rel_error_phase0": e / e_exact - 1, "phases": args.phases,
                         "n_spread": spread,
                         "max_overlap": overlap, "max_overlap_undamped": overlap0,
                         "overlap_undamped_exact": d_exact,
                         "energy_error_undamped": energy_error, "cpu_s_per_tau_mini": cpu})
            print(", ".join(f"{k} {v:.4g}" for k, v in rows[-1].items()))
    RESULTS.mkdir(parents=True, exist_ok=True)
    with open(RESULTS / "contact_resolution.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ns = [r["steps_per_collision"] for r in rows]
    ax.loglog(ns, [abs(r["e_n_rel_error"]) + 1e-16 for r in rows], "o-",
              label="|e_n/e_exact - 1|, median over impact phases")
    ax.fill_between(ns, [max(abs(r["e_n_rel_error_min"]), abs(r["e_n_rel_error_max"]))
                         for r in rows], 1e-16, color="C0", alpha=0.15,
                    label="largest |error| over phases")
    ax.loglog(ns, [abs(r["max_overlap_undamped"] / d_exact - 1) + 1e-16 for r in rows], "s-",
              label="|overlap/exact - 1| (undamped)")
    ax.loglog(ns, [r["energy_error_undamped"] + 1e-16 for r in rows], "^-",
              label="energy error (undamped)")
    ax.set_xlabel("steps per collision t_c/dt")
    ax.set_ylabel("relative error")
    ax2 = ax.twinx()
    ax2.loglog(ns, [r["cpu_s_per_tau_mini"] for r in rows], "k--", label="CPU s per tau (mini)")
    ax2.set_ylabel("CPU s per tau, mini drum")
    ax.legend(loc="lower left", fontsize=7)
    ax2.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "contact_resolution.png", dpi=100)


if __name__ == "__main__":
    main()
