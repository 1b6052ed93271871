"""Synthetic run directories with known answers: a bed below a prescribed surface h(x) and a
prescribed lab-frame velocity field, written as a real LAMMPS text dump (in the drum frame
when ``frame = "drum"``, so the frame transform is exercised) and as a real
``fix ave/chunk`` file, with the drum.json that the analysis reads.

Used by the tests and the benchmark; handy in notebooks. Units: d, tau, sqrt(gd).
Conventions: see :mod:`drumlmp.analysis.geometry`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from drumlmp import rundir
from drumlmp.analysis.geometry import Grid, lab_to_drum

SurfaceFn = Callable[[np.ndarray], np.ndarray]
VelocityFn = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
BED_PACKING = 0.60


def tilted_surface(theta_deg: float, offset: float = -2.5) -> SurfaceFn:
    """A flat surface rising to the left at theta [deg], through (0, offset) [d]."""
    t = math.tan(math.radians(theta_deg))
    return lambda x: offset - t * np.asarray(x, float)


def kinked_surface(theta_left: float, theta_right: float, offset: float = -2.5) -> SurfaceFn:
    """Two straight pieces meeting at x = 0: angle theta_left [deg] for x < 0 (the upper part)
    and theta_right for x > 0 (the lower part). theta_left > theta_right: concave."""
    tl, tr = math.tan(math.radians(theta_left)), math.tan(math.radians(theta_right))
    return lambda x: offset - np.where(np.asarray(x) < 0, tl, tr) * np.asarray(x, float)


def bed_positions(rng: np.random.Generator, radius: float, width: float, surface: SurfaceFn,
                  packing: float = BED_PACKING, wall_gap: float = 0.5,
                  offset: np.ndarray | None = None, jitter: float = 0.2
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grain centres filling the drum below ``surface``: a cubic lattice of number density
    packing/(pi/6) shifted by ``offset`` (fractions of the spacing; random if None), each
    site jittered by up to ``jitter`` spacing (low-noise uniform density). Returns lab x, y,
    z [d]."""
    a = (math.pi / 6.0 / packing) ** (1.0 / 3.0)
    nz = max(1, int(round(width / a)))
    az = width / nz
    n = int(math.ceil(2 * radius / a)) + 2
    off = rng.uniform(0, 1, 3) if offset is None else np.asarray(offset, float)
    gx = (np.arange(n) + off[0]) * a - radius - a
    gy = (np.arange(n) + off[1]) * a - radius - a
    gz = (np.arange(nz) + off[2]) * az
    X, Y, Z = np.meshgrid(gx, gy, gz, indexing="ij")
    X, Y, Z = X.ravel(), Y.ravel(), Z.ravel() % width
    X = X + rng.uniform(-jitter, jitter, X.size) * a
    Y = Y + rng.uniform(-jitter, jitter, Y.size) * a
    keep = (np.hypot(X, Y) < radius - wall_gap) & (Y < surface(X))
    return X[keep], Y[keep], Z[keep]


def write_dump(path: Path, frames: list[dict], box: list[list[float]], *, omega: float,
               dt: float, frame: str) -> None:
    """Write a LAMMPS text dump ``id type x y z vx vy vz radius`` sorted by id.

    Each frame is a dict with ``step`` and lab-frame arrays ``x y z vx vy vz`` (and optional
    ``radius``); with ``frame = "drum"`` positions and velocities are converted to the drum
    frame at t = step*dt (the inverse of the analysis's transform).
    """
    with Path(path).open("w", encoding="ascii") as f:
        for fr in frames:
            x, y, vx, vy = fr["x"], fr["y"], fr["vx"], fr["vy"]
            if frame == "drum":
                x, y, vx, vy = lab_to_drum(x, y, vx, vy, fr["step"] * dt, omega)
            n = len(x)
            radius = fr.get("radius", np.full(n, 0.5))
            f.write(f"ITEM: TIMESTEP\n{fr['step']}\nITEM: NUMBER OF ATOMS\n{n}\n"
                    "ITEM: BOX BOUNDS ff ff pp\n")
            for lo, hi in box:
                f.write(f"{lo:.16e} {hi:.16e}\n")
            f.write("ITEM: ATOMS id type x y z vx vy vz radius\n")
            data = np.column_stack([np.arange(1, n + 1), np.ones(n), x, y, fr["z"], vx, vy,
                                    fr.get("vz", np.zeros(n)), radius])
            np.savetxt(f, data, fmt=["%d", "%d"] + ["%.9g"] * 7)


def write_chunks(path: Path, grid: Grid, blocks: list[tuple[int, list[dict]]]) -> None:
    """Write what ``fix ave/chunk ... v_xlab v_ylab v_vxlab v_vylab norm all`` would: per block
    (end step, list of lab-frame samples), Ncount = grains per sample, other columns the
    per-grain means over the block."""
    n = grid.ncells
    with Path(path).open("w", encoding="ascii") as f:
        f.write("# Chunk-averaged data for fix averages and group grains\n"
                "# Timestep Number-of-chunks Total-count\n"
                "# Chunk Ncount v_xlab v_ylab v_vxlab v_vylab\n")
        for step, samples in blocks:
            cnt, sums = np.zeros(n), np.zeros((4, n))
            for s in samples:
                idx = grid.cell_index(s["x"], s["y"])
                ok = idx >= 0
                cnt += np.bincount(idx[ok], minlength=n)
                for k, key in enumerate(("x", "y", "vx", "vy")):
                    sums[k] += np.bincount(idx[ok], weights=np.asarray(s[key])[ok],
                                           minlength=n)
            with np.errstate(invalid="ignore", divide="ignore"):
                means = np.where(cnt > 0, sums / np.maximum(cnt, 1), 0.0)
            ncount = cnt / len(samples)
            f.write(f"{step} {n} {ncount.sum():.16g}\n")
            data = np.column_stack([np.arange(1, n + 1), ncount, means.T])
            np.savetxt(f, data, fmt=["  %d"] + ["%.9g"] * 5)


def make_run(run_dir: Path, surface: SurfaceFn, velocity: VelocityFn | None = None, *,
             radius: float = 16.0, width: float = 5.0, omega: float = 0.01,
             frame: str = "drum", n_frames: int = 10, frames_per_block: int = 5,
             start_step: int = 1_000_000, dump_interval: int = 5000, dt: float = 1e-4,
             bin: float = 1.0, dump: bool = True, averages: bool = True,
             velocity_noise: float = 0.0, velocity_frame: str = "lab",
             packing: float = BED_PACKING, jitter: float = 0.0, seed: int = 1,
             cohesion_A: float = 0.0, cohesion_sigma: float = 0.01) -> Path:
    """Write a synthetic run directory (drum.json, run.json, dump and/or chunk averages).

    Every frame is a fresh random bed below ``surface`` (same grain count, so MDAnalysis can
    read it), with velocity ``velocity(x_lab, y_lab)`` plus Gaussian noise of rms
    ``velocity_noise`` [sqrt(gd)] per component (zero when ``velocity`` is None); the
    velocity is the lab-frame one, or with ``velocity_frame = "drum"`` the drum-frame one
    (so ``velocity=None, velocity_frame="drum"`` is solid-body rotation with the drum).
    The averages hold one block per ``frames_per_block`` frames, sampled at the same frames.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    # lattice offsets from a Kronecker sequence: the frames sample all offsets evenly, so the
    # mean density is uniform to high accuracy after a few frames
    kron = np.array([0.7548776662, 0.5698402910, 0.4142135624])
    start = rng.uniform(0, 1, 3)
    beds = [bed_positions(rng, radius, width, surface, packing, offset=(start + k * kron) % 1,
                          jitter=jitter) for k in range(n_frames)]
    n = min(len(b[0]) for b in beds)
    frames = []
    for k, (x, y, z) in enumerate(beds):
        keep = np.sort(rng.choice(len(x), n, replace=False))
        x, y, z = x[keep], y[keep], z[keep]
        if velocity is None:
            vx, vy = np.zeros(n), np.zeros(n)
        else:
            vx, vy = (np.asarray(v, float) * np.ones(n) for v in velocity(x, y))
        if velocity_noise:
            vx = vx + rng.normal(0, velocity_noise, n)
            vy = vy + rng.normal(0, velocity_noise, n)
        if velocity_frame == "drum":  # v_lab = R(beta) v_drum + (Omega y, -Omega x)
            beta = -omega * (start_step + k * dump_interval) * dt
            c, s = math.cos(beta), math.sin(beta)
            vx, vy = c * vx - s * vy + omega * y, s * vx + c * vy - omega * x
        frames.append({"step": start_step + k * dump_interval, "x": x, "y": y, "z": z,
                       "vx": vx, "vy": vy, "vz": np.zeros(n)})
    half = radius + 1.5
    box = [[-half, half], [-half, half], [0.0, width]]
    grid = Grid.for_drum(radius, width, bin)
    info = {
        "drumlmp_version": "synthetic", "radius": radius, "width": width,
        "axis": "periodic", "wall": "particles", "omega": omega,
        "rotation_sense": "clockwise seen from +z", "frame": frame, "drum_center": [0.0, 0.0],
        "box": box, "dt": dt, "n_grains": n, "cohesion_A": cohesion_A,
        "cohesion_sigma": cohesion_sigma, "production_start_step": start_step,
        "production_end_step": start_step + (n_frames - 1) * dump_interval,
        "dump_file": rundir.DUMP if dump else None,
        "dump_interval_steps": dump_interval if dump else None,
        "averages_file": rundir.AVERAGES if averages else None,
    }
    if averages:
        info["averages_grid"] = {"nx": grid.nx, "ny": grid.ny, "bin": bin, "xlo": grid.xlo,
                                 "ylo": grid.ylo, "depth": width,
                                 "interval_steps": frames_per_block * dump_interval,
                                 "columns": ["xlab", "ylab", "vxlab", "vylab"]}
    (run_dir / rundir.INFO).write_text(json.dumps(info, indent=2) + "\n")
    (run_dir / rundir.META).write_text(json.dumps({"status": "done", "wall_time": 1.0}) + "\n")
    if dump:
        write_dump(run_dir / rundir.DUMP, frames, box, omega=omega, dt=dt,
                   frame=frame)
    if averages:
        # block b holds frames (b*fpb, (b+1)*fpb]; its end step is that of its last frame
        blocks = []
        for b in range(n_frames // frames_per_block):
            sel = frames[b * frames_per_block:(b + 1) * frames_per_block]
            blocks.append((sel[-1]["step"], sel))
        write_chunks(run_dir / rundir.AVERAGES, grid, blocks)
        info["production_start_step"] = start_step - dump_interval
        (run_dir / rundir.INFO).write_text(json.dumps(info, indent=2) + "\n")
    return run_dir
