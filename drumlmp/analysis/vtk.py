"""VTK files for ParaView: grains as points (meshio, .vtu), a .pvd time series, the in-situ
grid averages as an image grid (legacy .vtk STRUCTURED_POINTS) and the drum wall as a surface.

Why meshio: it is 0.17 MB (numpy and rich only) against pyvista's 143 MB (pyvista + vtk), and
writes a 1e5-grain frame as uncompressed binary .vtu in about as long as the dump takes to
parse (docs/viewing.md has the numbers). meshio writes unstructured meshes only, so the image
grid and the .pvd collection, two short text formats, are written here directly.

Units: d, tau, sqrt(gd); lab frame. The geometry is pure numpy (:func:`wall_surface`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import IO
from xml.sax.saxutils import quoteattr

import numpy as np

from drumlmp.analysis.geometry import MeanField

WALL_SEGMENTS = 180  # facets around the drum: facet midpoints within 0.02 % of R


def write_grains(path: Path, positions: np.ndarray, point_data: dict[str, np.ndarray]) -> None:
    """One frame of grains as VTK points with vertex cells (ParaView draws them with the
    Point Gaussian representation, radius array ``radius``) in binary .vtu. Floats are
    written as float32: the dump holds 6 significant digits."""
    import meshio

    n = len(positions)
    cells = [("vertex", np.arange(n, dtype=np.int32).reshape(n, 1))]
    data = {k: (v.astype(np.float32) if v.dtype.kind == "f" else v)
            for k, v in point_data.items()}
    meshio.write_points_cells(str(path), np.asarray(positions, np.float32), cells,
                              point_data=data, file_format="vtu", binary=True,
                              compression=None)


class PvdWriter:
    """A ParaView collection (.pvd) of one file per time step, written as the frames come
    (nothing is kept per frame). ``close`` (or leaving the ``with`` block) ends the XML."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self._f: IO[str] | None = self.path.open("w", encoding="utf-8")
        self._f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
                      'byte_order="LittleEndian">\n  <Collection>\n')
        self.count = 0

    def add(self, time: float, file: str, part: int = 0) -> None:
        assert self._f is not None
        self._f.write(f'    <DataSet timestep="{time:.10g}" group="" part="{part}" '
                      f"file={quoteattr(file)}/>\n")
        self.count += 1

    def close(self) -> None:
        if self._f is not None:
            self._f.write("  </Collection>\n</VTKFile>\n")
            self._f.close()
            self._f = None

    def __enter__(self) -> PvdWriter:
        return self

    def __exit__(self, *exc) -> None:
        if exc[0] is None:
            self.close()
        elif self._f is not None:  # an error: the caller discards the unfinished file
            self._f.close()
            self._f = None


def write_grid(path: Path, field: MeanField, title: str) -> None:
    """A mean field as a legacy-VTK image grid (STRUCTURED_POINTS) of nx x ny x 1 cells
    spanning z = 0 .. depth, with cell data ``packing``, ``velocity`` (vx, vy, 0) [sqrt(gd)],
    ``speed`` and ``occupancy`` (grains per sample); empty cells (occupancy 0) have velocity 0."""
    g = field.grid
    n = g.ncells
    # empty cells get velocity 0, not NaN: VTK's legacy ASCII reader does not parse "nan"
    vx, vy = np.nan_to_num(field.vx.ravel()), np.nan_to_num(field.vy.ravel())
    vel = np.column_stack([vx, vy, np.zeros(n)])
    with Path(path).open("w", encoding="ascii") as f:
        f.write("# vtk DataFile Version 3.0\n")
        f.write(" ".join(title.split())[:250] + "\n")
        f.write("ASCII\nDATASET STRUCTURED_POINTS\n")
        f.write(f"DIMENSIONS {g.nx + 1} {g.ny + 1} 2\n")
        f.write(f"ORIGIN {g.xlo:.10g} {g.ylo:.10g} 0\n")
        f.write(f"SPACING {g.dx:.10g} {g.dy:.10g} {g.depth:.10g}\n")
        f.write(f"CELL_DATA {n}\n")
        for name, values in (("packing", field.phi), ("speed", np.hypot(vx, vy)),
                             ("occupancy", field.occupancy)):
            f.write(f"SCALARS {name} double 1\nLOOKUP_TABLE default\n")
            np.savetxt(f, np.asarray(values, np.float64).reshape(-1, 1), fmt="%.7g")
        f.write("VECTORS velocity double\n")
        np.savetxt(f, vel, fmt="%.7g")


def wall_surface(radius: float, zlo: float, zhi: float, end_walls: bool = False,
                 segments: int = WALL_SEGMENTS) -> tuple[np.ndarray, list[tuple[str, np.ndarray]]]:
    """The drum wall as a surface mesh: the cylinder r = ``radius`` from z = ``zlo`` to
    ``zhi`` in ``segments`` quads, plus with ``end_walls`` the two flat discs closing it (a
    triangle fan each about a point on the axis). Returns points (m, 3) [d] and meshio-style
    cell blocks."""
    phi = 2.0 * math.pi * np.arange(segments) / segments
    ring = np.column_stack([radius * np.cos(phi), radius * np.sin(phi)])
    points = np.vstack([np.column_stack([ring, np.full(segments, zlo)]),
                        np.column_stack([ring, np.full(segments, zhi)])])
    k = np.arange(segments)
    k1 = (k + 1) % segments
    cells: list[tuple[str, np.ndarray]] = [
        ("quad", np.column_stack([k, k1, k1 + segments, k + segments]))]
    if end_walls:
        centres = len(points) + np.arange(2)
        points = np.vstack([points, [[0.0, 0.0, zlo], [0.0, 0.0, zhi]]])
        cells.append(("triangle", np.vstack([
            np.column_stack([np.full(segments, centres[0]), k1, k]),
            np.column_stack([np.full(segments, centres[1]), k + segments, k1 + segments])])))
    return points, cells


def write_wall(path: Path, radius: float, zlo: float, zhi: float, end_walls: bool) -> None:
    """:func:`wall_surface` as a .vtu file."""
    import meshio

    points, cells = wall_surface(radius, zlo, zhi, end_walls)
    meshio.write_points_cells(str(path), points, cells, file_format="vtu", binary=True,
                              compression=None)


__all__ = ["PvdWriter", "WALL_SEGMENTS", "wall_surface", "write_grains", "write_grid",
           "write_wall"]
