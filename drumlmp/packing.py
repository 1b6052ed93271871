"""Initial configuration: grains on a loose lattice inside the drum, and the rough wall.

The grains start on triangular layers in the x-y plane (spacing 1.05 of the largest diameter)
stacked along z (periodic: W / floor(W / 1.05 d) apart; packing 0.45-0.5), with a small random
jitter, in the lowest sites below a plane inclined by ``fill.tilt`` degrees (upper end on the
left), the whole lattice lowered until it touches the wall. The loose start compacts into a
random bed within about 7 tau of settling (under gravity tilted by ``fill.tilt``, see the
deck); denser, close-packed starts stay crystalline and do not flow. The wall grains sit on
rings of radius R + d_w/2, so the wall's inner surface is at R, alternate rings shifted by half
a spacing so that no grain fits through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumlmp import physics
from drumlmp.errors import DrumlmpError, SceneError
from drumlmp.scene import Scene

GRAIN_TYPE = 1
WALL_TYPE = 2
LATTICE_FACTOR = 1.05
JITTER = 0.015  # d; keeps every initial gap positive (1.05 - 2*0.015 > 1)
BOX_MARGIN = 0.5  # d beyond the outermost wall surface


@dataclass(frozen=True)
class Configuration:
    """Positions (n, 3), diameters (n,) and types (n,) of every atom, and the box bounds."""

    positions: np.ndarray
    diameters: np.ndarray
    types: np.ndarray
    box: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]

    @property
    def n_grains(self) -> int:
        return int(np.count_nonzero(self.types == GRAIN_TYPE))

    @property
    def n_wall(self) -> int:
        return int(np.count_nonzero(self.types == WALL_TYPE))


def box_bounds(scene: Scene) -> tuple[tuple[float, float], ...]:
    """The simulation box [d]: the drum (and its wall grains) plus a margin in x and y;
    z is the periodic width, or the width plus margins with end walls."""
    d = scene.drum
    outer = d.radius + (d.wall_particle_diameter if d.wall == "particles" else 0.0) + BOX_MARGIN
    z = (0.0, d.width) if d.axis == "periodic" else (-BOX_MARGIN, d.width + BOX_MARGIN)
    return (-outer, outer), (-outer, outer), z


def grain_sites(scene: Scene, d_max: float) -> np.ndarray:
    """Triangular-lattice sites (x, y, z) where a grain of diameter d_max fits inside the drum."""
    d = scene.drum
    a = LATTICE_FACTOR * d_max
    r_max = d.radius - d_max / 2.0 - JITTER - 0.01
    if d.axis == "periodic":
        nz = max(1, int(math.floor(d.width / a)))
        zs = (np.arange(nz) + 0.5) * d.width / nz
    else:
        lo, hi = d_max / 2.0 + JITTER + 0.01, d.width - d_max / 2.0 - JITTER - 0.01
        if hi < lo:
            raise SceneError(f"scene field drum.width = {d.width!r} is too narrow for grains "
                             "between end walls (allowed: >= 1.1 d)")
        nz = int(math.floor((hi - lo) / a)) + 1
        zs = np.linspace(lo, hi, nz) if nz > 1 else np.array([(lo + hi) / 2.0])
    dy = a * math.sqrt(3.0) / 2.0
    ny = int(math.ceil(r_max / dy))
    nx = int(math.ceil(r_max / a)) + 1
    iy, ix = np.meshgrid(np.arange(-ny, ny + 1), np.arange(-nx, nx + 1), indexing="ij")
    x = (ix + 0.5 * (iy % 2)) * a
    y = iy * dy
    inside = x**2 + y**2 <= r_max**2
    xy = np.column_stack([x[inside], y[inside]])
    sites = np.column_stack([np.tile(xy, (len(zs), 1)), np.repeat(zs, len(xy))])
    return sites


def wall_particles(scene: Scene) -> np.ndarray:
    """Centres [d] of the rough wall's frozen grains, on a lattice around the drum and along z."""
    d = scene.drum
    dw = d.wall_particle_diameter
    around, layers = physics.wall_lattice(scene)
    ring = d.radius + dw / 2.0
    k = np.arange(layers)
    z = (k + 0.5) * d.width / layers
    phase = (k % 2) * math.pi / around
    angles = 2.0 * math.pi * np.arange(around)[None, :] / around + phase[:, None]
    return np.column_stack([
        (ring * np.cos(angles)).ravel(),
        (ring * np.sin(angles)).ravel(),
        np.repeat(z, around),
    ])


def build_configuration(scene: Scene) -> Configuration:
    """The reproducible initial configuration of ``scene`` (same seed, same atoms)."""
    rng = np.random.default_rng(scene.fill.seed)
    p = scene.grains.polydispersity
    n = physics.grain_count(scene)
    diameters = rng.uniform(1.0 - p, 1.0 + p, n) if p > 0 else np.ones(n)
    sites = grain_sites(scene, float(diameters.max()))
    if len(sites) < n:
        raise SceneError(
            f"scene field grains.fill = {scene.grains.fill!r} needs {n} grains but only "
            f"{len(sites)} fit on the initial lattice (lower grains.fill or grains.packing)")
    tilt = math.radians(scene.fill.tilt)
    height = sites[:, 1] * math.cos(tilt) + sites[:, 0] * math.sin(tilt)
    # lowest sites first; ties broken by a seeded shuffle so z layers fill evenly
    order = np.lexsort((rng.permutation(len(sites)), np.round(height, 9)))
    chosen = sites[order[:n]]
    # lower the whole lattice until its lowest grain touches the wall: no free fall at start
    r_max = scene.drum.radius - float(diameters.max()) / 2.0 - JITTER - 0.01
    chosen[:, 1] -= np.min(chosen[:, 1] + np.sqrt(np.maximum(r_max**2 - chosen[:, 0] ** 2, 0)))
    grains = chosen + rng.uniform(-JITTER, JITTER, (n, 3))
    if scene.drum.axis == "periodic":
        grains[:, 2] %= scene.drum.width
    parts = [grains]
    types = [np.full(n, GRAIN_TYPE)]
    dias = [diameters]
    if scene.drum.wall == "particles":
        wall = wall_particles(scene)
        parts.append(wall)
        types.append(np.full(len(wall), WALL_TYPE))
        dias.append(np.full(len(wall), scene.drum.wall_particle_diameter))
    return Configuration(np.vstack(parts), np.concatenate(dias), np.concatenate(types),
                         box_bounds(scene))


def grain_d3_mean(config: Configuration) -> float:
    """<d^3> [d^3] of the grains (type GRAIN_TYPE) with their diameters as
    :func:`data_file_text` prints them (8 significant digits), summed in the file's order: the
    value a reader of data.drum finds (drum.json's ``grain_d3_mean``)."""
    d3, n = 0.0, 0
    for t, dia in zip(config.types, config.diameters, strict=True):
        if t == GRAIN_TYPE:
            d3 += float(f"{dia:.8g}") ** 3
            n += 1
    return d3 / n if n else 1.0


def write_data_file(config: Configuration, path: Path, title: str) -> None:
    """Write :func:`data_file_text` to ``path``."""
    path.write_text(data_file_text(config, title), encoding="ascii")


def read_data_file(path: Path) -> Configuration:
    """The atoms of a data file :func:`data_file_text` wrote (types, diameters, positions,
    box); one line naming the file when it is not such a file."""
    try:
        lines = Path(path).read_text(encoding="ascii").splitlines()
        box = {}
        for line in lines[:12]:
            parts = line.split()
            if len(parts) == 4 and parts[2] in ("xlo", "ylo", "zlo"):
                box[parts[2][0]] = (float(parts[0]), float(parts[1]))
        start = lines.index("Atoms # sphere") + 2
        rows = []
        for line in lines[start:]:
            if not line.strip():
                break
            rows.append([float(v) for v in line.split()[:7]])
        table = np.asarray(rows, float)
        if table.ndim != 2 or table.shape[1] != 7 or set(box) != {"x", "y", "z"}:
            raise ValueError("no atoms or no box")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise DrumlmpError(f"{path}: not a data file drumlmp wrote ({exc})") from None
    table = table[np.argsort(table[:, 0])]
    return Configuration(positions=table[:, 4:7], diameters=table[:, 2],
                         types=table[:, 1].astype(int), box=(box["x"], box["y"], box["z"]))


def data_file_text(config: Configuration, title: str,
                   velocities: np.ndarray | None = None) -> str:
    """A LAMMPS data file for ``atom_style sphere`` (id type diameter density x y z), with a
    Velocities section (id vx vy vz wx wy wz, spins 0) when ``velocities`` (n, 3) is given."""
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = config.box
    lines = [
        f"LAMMPS data file: {title}",
        "",
        f"{len(config.types)} atoms",
        "2 atom types",
        "",
        f"{xlo:.6f} {xhi:.6f} xlo xhi",
        f"{ylo:.6f} {yhi:.6f} ylo yhi",
        f"{zlo:.6f} {zhi:.6f} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    density = physics.GRAIN_DENSITY
    body = "\n".join(
        f"{i + 1} {t} {dia:.8g} {density:.10g} {x:.8f} {y:.8f} {z:.8f}"
        for i, (t, dia, (x, y, z)) in enumerate(zip(config.types, config.diameters,
                                                    config.positions, strict=True))
    )
    text = "\n".join(lines) + "\n" + body + "\n"
    if velocities is not None:
        vel = "\n".join(f"{i + 1} {vx:.8g} {vy:.8g} {vz:.8g} 0 0 0"
                        for i, (vx, vy, vz) in enumerate(np.asarray(velocities, float)))
        text += "\nVelocities\n\n" + vel + "\n"
    return text
