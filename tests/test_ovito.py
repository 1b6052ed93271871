"""OVITO reads our dumps: particle count, Radius, velocities and the cell of a periodic and an
end-wall drum, in the drum frame that the dump is written in (README, drum.json's ``frame``);
drumlmp.analysis.ovito_frames turns them into the lab frame, where they match the ParaView
export, and back.

Needs the ``ovito`` Python module (the ``ovito`` extra, also part of ``test``); skipped with
the reason when it cannot be imported (no wheel for this platform, or a library missing)."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from drumlmp import rundir
from drumlmp.analysis.export import export_run
from drumlmp.analysis.geometry import lab_to_drum
from drumlmp.analysis.ovito_frames import frame_modifier
from drumlmp.analysis.readers import load_run_info
from drumlmp.analysis.synthetic import make_run, tilted_surface
from drumlmp.errors import DrumlmpError

from .conftest import read_dump

# ImportError, not only ModuleNotFoundError: an installed ovito whose libraries cannot load
ovito_io = pytest.importorskip(
    "ovito.io", reason="the ovito Python module is not installed or cannot load here "
    "(pip install 'drumlmp[ovito]'; docs/viewing.md)",
    exc_type=ImportError)


@pytest.mark.lammps
@pytest.mark.parametrize("axis, pbc", [("periodic", (False, False, True)),
                                       ("endwalls", (False, False, False))])
def test_ovito_imports_the_dump_as_written(tiny_runs, axis, pbc):
    run = tiny_runs[axis]
    info = load_run_info(run)
    assert info.frame == "drum"  # rotation = "gravity": the dump is in the drum frame
    frames = read_dump(run / rundir.DUMP)
    pipeline = ovito_io.import_file(str(run / rundir.DUMP))
    assert pipeline.source.num_frames == len(frames) == 5
    for k, (step, raw) in enumerate(frames):
        data = pipeline.compute(k)
        p = data.particles
        assert data.attributes["Timestep"] == step
        assert p.count == info.n_grains == len(raw)
        np.testing.assert_array_equal(p.identifiers, raw[:, 0])
        np.testing.assert_allclose(p["Radius"], raw[:, 8])
        np.testing.assert_allclose(p.velocities, raw[:, 5:8], rtol=1e-6)
        np.testing.assert_allclose(p.positions, raw[:, 2:5], rtol=1e-6, atol=1e-6)
    assert tuple(data.cell.pbc) == pbc
    box = np.array(info.box)
    np.testing.assert_allclose(data.cell[:, 3], box[:, 0])  # the cell's origin
    np.testing.assert_allclose(np.diag(data.cell[:, :3]), box[:, 1] - box[:, 0])


@pytest.mark.lammps
@pytest.mark.parametrize("axis", ["periodic", "endwalls"])
def test_lab_frame_in_ovito_is_the_paraview_export(tiny_runs, tmp_path, axis):
    run = tiny_runs[axis]
    export_run(run, tmp_path / "vtk", progress=False)
    pipeline = ovito_io.import_file(str(run / rundir.DUMP))
    pipeline.modifiers.append(frame_modifier(run, "lab"))
    for k in range(pipeline.source.num_frames):
        data = pipeline.compute(k)
        mesh = meshio.read(tmp_path / "vtk" / f"grains_{k:06d}.vtu")
        p = data.particles
        assert data.attributes["drumlmp frame"] == "lab"
        np.testing.assert_allclose(p.positions, mesh.points, atol=2e-5)
        np.testing.assert_allclose(p.velocities, mesh.point_data["velocity"], atol=2e-6)
        np.testing.assert_allclose(p["Velocity Magnitude"],
                                   np.linalg.norm(mesh.point_data["velocity"], axis=1),
                                   atol=2e-6)


def test_drum_frame_of_a_lab_frame_dump(tmp_path):
    """A lab-frame dump (rotation = "wall") seen in the drum frame; the drum modifier is a
    no-op on a drum-frame dump."""
    run = make_run(tmp_path / "lab", tilted_surface(25.0), None, radius=8.0, width=3.0,
                   frame="lab", omega=0.05, n_frames=3, frames_per_block=3, averages=False)
    info = load_run_info(run)
    pipeline = ovito_io.import_file(str(run / rundir.DUMP))
    pipeline.modifiers.append(frame_modifier(run, "drum"))
    for k, (step, raw) in enumerate(read_dump(run / rundir.DUMP)):
        p = pipeline.compute(k).particles
        x, y, vx, vy = lab_to_drum(raw[:, 2], raw[:, 3], raw[:, 5], raw[:, 6],
                                   step * info.dt, info.omega)
        np.testing.assert_allclose(p.positions[:, 0], x, atol=2e-5)
        np.testing.assert_allclose(p.positions[:, 1], y, atol=2e-5)
        np.testing.assert_allclose(p.velocities[:, 0], vx, atol=2e-6)
        assert np.abs(x - raw[:, 2]).max() > 0.1
    unchanged = ovito_io.import_file(str(run / rundir.DUMP))
    unchanged.modifiers.append(frame_modifier(run, "lab"))
    np.testing.assert_allclose(unchanged.compute(1).particles.positions,
                               read_dump(run / rundir.DUMP)[1][1][:, 2:5], atol=1e-6)
    with pytest.raises(DrumlmpError, match="choose lab or drum"):
        frame_modifier(run, "rotating")
