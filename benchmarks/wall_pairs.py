"""How much of the pair work the rough wall's grains make: contact pairs in a run's last frame.

    python benchmarks/wall_pairs.py RUN_DIR [RUN_DIR ...]

Counts, in the last frame of each finished run's dump, the grain-grain pairs and the
grain-wall pairs closer than 1.13 d (contact, the cohesive well's reach of 3 sigma and a
neighbour skin of 0.1 d), the wall grains taken from the run's data file (the ring is uniform,
so its turn does not change the count; wall-wall pairs are excluded from LAMMPS's neighbour
lists, and wall grains are frozen). The cost estimate counts grain-steps because of this
(drumlmp/estimate.py). Writes runs/results/wall_pairs.json.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from drumlmp.packing import WALL_TYPE, read_data_file

RESULTS = Path(__file__).resolve().parents[1] / "runs" / "results"
CUT = 1.0 + 3 * 0.01 + 0.1  # d


def last_frame(dump: Path) -> np.ndarray:
    """Grain positions (x, y, z) of the last frame of a LAMMPS text dump."""
    with open(dump, "rb") as f:
        f.seek(0, 2)
        size = f.tell()
        f.seek(max(0, size - 16_000_000))
        text = f.read().decode()
    lines = text[text.rindex("ITEM: TIMESTEP"):].splitlines()
    n = int(lines[3])
    cols = lines[8].split()[2:]
    table = np.array([ln.split() for ln in lines[9:9 + n]], float)
    return table[:, [cols.index(c) for c in ("x", "y", "z")]]


def count(run: Path) -> dict:
    cfg = read_data_file(run / "data.drum")
    wall = cfg.positions[cfg.types == WALL_TYPE]
    grains = last_frame(run / "dump.grains.lammpstrj")
    gg = len(cKDTree(grains).query_pairs(CUT))
    gw = int(sum(len(x) for x in cKDTree(wall).query_ball_point(grains, CUT)))
    return {"run": run.name, "grains": len(grains), "wall_grains": len(wall),
            "wall_share_of_atoms": len(wall) / (len(grains) + len(wall)),
            "grain_grain_pairs": gg, "grain_wall_pairs": gw,
            "wall_share_of_pairs": gw / (gg + gw)}


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    rows = [count(Path(a)) for a in argv]
    for r in rows:
        print(f"{r['run']}: {r['grains']} grains, {r['wall_grains']} wall grains "
              f"({r['wall_share_of_atoms']:.1%} of the atoms, {r['wall_share_of_pairs']:.1%} "
              "of the pairs)")
    out = {"what": f"pairs closer than {CUT:g} d in the last frame (no periodic images)",
           "runs": rows, "command": "python benchmarks/wall_pairs.py RUN_DIR ..."}
    (RESULTS / "wall_pairs.json").write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
