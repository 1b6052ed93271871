"""drumlmp export: VTK points read back (count, radius, ids, lab-frame positions and
velocities against the dump rotated by the known angle, the surface flag of Fig. 1), the .pvd
time series, the grid averages, the wall surface, memory that does not grow with the frames,
the moving Fig. 1, and hostile input (one line, exit 2, nothing written)."""

from __future__ import annotations

import inspect
import json
import math
import shutil
import tracemalloc
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from drumlmp import rundir
from drumlmp.analysis import surface
from drumlmp.analysis.export import export_run, write_vtk
from drumlmp.analysis.frames import check_frames, iter_frames, production_surface
from drumlmp.analysis.movie import frame_stride
from drumlmp.analysis.pipeline import analyze_dataset, load_dataset
from drumlmp.analysis.readers import load_run_info, read_averages
from drumlmp.analysis.synthetic import make_run, tilted_surface
from drumlmp.cli import main

from .conftest import read_dump
from .test_hostile import refused_cleanly, tree


@pytest.fixture(scope="module")
def exported(tiny_runs, tmp_path_factory):
    """The periodic tiny run exported (VTK and movie) without an earlier analysis, so the
    surface is measured from the dumps exactly as analyze measures it."""
    run = tiny_runs["periodic"]
    out = tmp_path_factory.mktemp("export") / "out"
    result = export_run(run, out, vtk=True, movie=True, progress=False)
    return run, out, result


def lab(x, y, vx, vy, t, omega):
    """The README's drum -> lab transform, written out: beta = -Omega t, r_lab = R(beta)
    r_drum, v_lab = R(beta) v_drum + (Omega y_lab, -Omega x_lab)."""
    c, s = math.cos(-omega * t), math.sin(-omega * t)
    xl, yl = c * x - s * y, s * x + c * y
    return xl, yl, c * vx - s * vy + omega * yl, s * vx + c * vy - omega * xl


@pytest.mark.lammps
def test_vtk_points_are_the_dump_in_the_lab_frame(exported):
    run, out, result = exported
    info = load_run_info(run)
    assert info.frame == "drum" and info.omega > 0
    frames = read_dump(run / rundir.DUMP)
    assert result.frames == len(frames) == 5
    for k, (step, raw) in enumerate(frames):
        mesh = meshio.read(out / f"grains_{k:06d}.vtu")
        n = len(raw)
        assert mesh.points.shape == (n, 3) == (info.n_grains, 3)
        assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == n
        pd = mesh.point_data
        np.testing.assert_array_equal(pd["id"], raw[:, 0])
        np.testing.assert_array_equal(pd["type"], raw[:, 1])
        np.testing.assert_allclose(pd["radius"], raw[:, 8], rtol=1e-6)
        x, y, vx, vy = lab(raw[:, 2], raw[:, 3], raw[:, 5], raw[:, 6], step * info.dt,
                           info.omega)
        angle = info.omega * step * info.dt
        assert angle > 0.04  # the rotation is large enough to show
        np.testing.assert_allclose(mesh.points[:, 0], x, atol=2e-5)
        np.testing.assert_allclose(mesh.points[:, 1], y, atol=2e-5)
        np.testing.assert_allclose(mesh.points[:, 2], raw[:, 4], atol=2e-5)
        np.testing.assert_allclose(pd["velocity"][:, 0], vx, atol=1e-6)
        np.testing.assert_allclose(pd["velocity"][:, 1], vy, atol=1e-6)
        np.testing.assert_allclose(pd["velocity"][:, 2], raw[:, 7], atol=1e-6)
        # the drum-frame positions are not what was written: the frame was changed
        assert np.abs(mesh.points[:, 0] - raw[:, 2]).max() > 0.1
        assert set(np.unique(pd["surface"])) == {0, 1}


@pytest.mark.lammps
def test_surface_flag_is_fig1s_classification(exported):
    """The last frame's flags are the blue grains of Fig. 1 (analyze's last snapshot,
    classified by analyze's surface) grain for grain."""
    run, out, result = exported
    assert result.surface_source == "dumps"
    r = analyze_dataset(load_dataset(load_run_info(run), "dumps"))
    m, snap = r.blocks.full, r.snapshot
    blue = surface.surface_grains(snap["x"], snap["y"], m.x, m.h, m.angles, 1.5)
    mesh = meshio.read(out / f"grains_{result.frames - 1:06d}.vtu")
    np.testing.assert_array_equal(mesh.point_data["surface"], blue.astype(int))
    assert 0.1 < blue.mean() < 0.6
    # surface grains lie above interior ones
    y = mesh.points[:, 1]
    assert y[blue].mean() > y[~blue].mean() + 2.0


@pytest.mark.lammps
def test_pvd_lists_every_frame_at_its_time(exported):
    run, out, result = exported
    info = load_run_info(run)
    root = ET.parse(out / "grains.pvd").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    sets = root.find("Collection").findall("DataSet")
    steps = [step for step, _ in read_dump(run / rundir.DUMP)]
    assert [d.get("file") for d in sets] == [f"grains_{k:06d}.vtu" for k in range(len(steps))]
    np.testing.assert_allclose([float(d.get("timestep")) for d in sets],
                               [s * info.dt for s in steps], rtol=1e-9)
    assert all((out / d.get("file")).is_file() for d in sets)
    manifest = json.loads((out / "export.json").read_text())
    assert manifest["frames"] == len(steps) and manifest["frame"] == "lab"


@pytest.mark.lammps
def test_grid_averages_are_an_image_grid(exported):
    run, out, _ = exported
    info = load_run_info(run)
    text = (out / "averages.vtk").read_text()
    assert "DATASET STRUCTURED_POINTS" in text
    mesh = meshio.read(out / "averages.vtk")
    g = info.averages_grid
    n = g["nx"] * g["ny"]
    phi = np.concatenate(mesh.cell_data["packing"]).ravel()
    vel = np.concatenate(mesh.cell_data["velocity"]).reshape(-1, 3)
    assert phi.size == n and vel.shape == (n, 3)
    mean = read_averages(info).fields.mean()
    np.testing.assert_allclose(phi, mean.phi.ravel(), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(vel[:, 0], np.nan_to_num(mean.vx.ravel()), rtol=1e-6,
                               atol=1e-9)
    assert phi.max() > 0.3  # the bed is there
    lo, hi = mesh.points.min(axis=0), mesh.points.max(axis=0)
    np.testing.assert_allclose(lo, [g["xlo"], g["ylo"], 0.0])
    np.testing.assert_allclose(hi, [g["xlo"] + g["nx"] * g["bin"],
                                    g["ylo"] + g["ny"] * g["bin"], info.width])


@pytest.mark.lammps
@pytest.mark.parametrize("axis", ["periodic", "endwalls"])
def test_wall_is_a_surface_at_radius_R(tiny_runs, tmp_path, axis):
    run = tiny_runs[axis]
    info = load_run_info(run)
    out = tmp_path / "out"
    write_vtk_only = export_run(run, out, progress=False)
    assert write_vtk_only.movie is None
    mesh = meshio.read(out / "wall.vtu")
    r = np.hypot(mesh.points[:, 0], mesh.points[:, 1])
    on_axis = r < 1e-9
    np.testing.assert_allclose(r[~on_axis], info.radius, rtol=1e-12)
    np.testing.assert_allclose(sorted(set(mesh.points[:, 2])), [0.0, info.width])
    types = {c.type for c in mesh.cells}
    assert "quad" in types
    assert ("triangle" in types) == (axis == "endwalls") == bool(on_axis.any())


def test_frames_stream_one_at_a_time(tmp_path):
    """iter_frames is a generator, and the export's memory does not grow with the number of
    frames (tracemalloc over the writing of 4 and 32 frames of the same drum; the dump check
    before it reads in chunks of at most 16 MB)."""
    peaks = {}
    for n in (4, 32):
        run = make_run(tmp_path / f"r{n}", tilted_surface(25.0), None, radius=8.0, width=3.0,
                       n_frames=n, frames_per_block=n, averages=False)
        info = load_run_info(run)
        assert inspect.isgenerator(iter_frames(info))
        surf, header = production_surface(info), check_frames(info)
        for name in ("warm", "out"):
            (tmp_path / f"{name}{n}").mkdir()
        write_vtk(info, surf, tmp_path / f"warm{n}", header=header, progress=False)
        tracemalloc.start()
        assert write_vtk(info, surf, tmp_path / f"out{n}", header=header, progress=False) == n
        peaks[n] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peaks[32] < 1.15 * peaks[4] + 50_000, peaks


@pytest.mark.lammps
def test_movie_has_every_production_frame_and_is_small(exported):
    from PIL import Image

    run, out, result = exported
    gif = out / "fig1_movie.gif"
    assert result.movie == gif and result.movie_frames == 5
    with Image.open(gif) as im:
        assert im.n_frames == len(read_dump(run / rundir.DUMP))
        assert im.size == (352, 352)
    assert gif.stat().st_size < 300_000


@pytest.mark.lammps
def test_analyze_movie(tiny_runs, tmp_path, capsys):
    run = tmp_path / "run"
    shutil.copytree(tiny_runs["endwalls"], run)
    assert main(["analyze", str(run), "--movie"]) == 0
    printed = capsys.readouterr()
    assert f"movie: {run / 'analysis' / 'fig1_movie.gif'} (5 frames)" in printed.out
    assert "movie frame 5/5" in printed.err  # the frame counter
    summary = json.loads((run / "analysis" / "summary.json").read_text())
    assert summary["movie_frames"] == 5
    # an export after the analysis takes the analysis's surface (no second measurement)
    assert main(["export", str(run), "--vtk", "-q"]) == 0
    manifest = json.loads((run / "export" / "export.json").read_text())
    assert manifest["surface_source"] == "analysis/surface_profile.csv"
    assert capsys.readouterr().err == ""  # -q: no counter


def test_frame_stride():
    assert [frame_stride(n, 200) for n in (1, 200, 201, 450)] == [1, 1, 2, 3]


@pytest.mark.lammps
def test_export_replaces_an_earlier_export_only(tiny_runs, tmp_path, capsys):
    run = tiny_runs["periodic"]
    out = tmp_path / "out"
    assert main(["export", str(run), "--movie", "-o", str(out), "-q"]) == 0
    assert main(["export", str(run), "--vtk", "-o", str(out), "-q"]) == 0
    assert (out / "grains.pvd").exists() and not (out / "fig1_movie.gif").exists()
    capsys.readouterr()
    (out / "notes.txt").write_text("mine")
    refused_cleanly(capsys, tmp_path, "export", run, "--vtk", "-o", out,
                    words="holds 'notes.txt'")


# --- hostile input: one line, exit 2, nothing written ----------------------------------------

@pytest.fixture
def run_copy(tiny_runs, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(tiny_runs["periodic"], run)
    return run


def test_missing_run_dir(tmp_path, capsys):
    refused_cleanly(capsys, tmp_path, "export", tmp_path / "nope", "--vtk",
                    words="no such directory")


@pytest.mark.lammps
def test_run_dir_without_dumps(run_copy, tmp_path, capsys):
    (run_copy / rundir.DUMP).unlink()
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", words="dump file missing")
    info = json.loads((run_copy / rundir.INFO).read_text())
    info["dump_file"] = None
    (run_copy / rundir.INFO).write_text(json.dumps(info))
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--movie", words="wrote no dumps")
    refused_cleanly(capsys, tmp_path, "analyze", run_copy, "--movie", words="wrote no dumps")


def _replace(lines: list[str], k: int, text: str) -> list[str]:
    return lines[:k] + [text] + lines[k + 1:]


@pytest.mark.lammps
@pytest.mark.parametrize("damage, words", [
    (lambda lines: lines[:-3], "truncated"),
    (lambda lines: lines[:12] + ["3 1 x y z 0 0 0 0.5"] + lines[13:], "cannot read it"),
    (lambda lines: _replace(lines, int(lines[3]) + 21, "3 1 x y z 0 0 0 0.5"), "cannot be read"),
    (lambda lines: ["garbage"] + lines[1:], "not a LAMMPS text dump"),
])
def test_corrupt_dump(run_copy, tmp_path, capsys, damage, words):
    path = run_copy / rundir.DUMP
    path.write_text("\n".join(damage(path.read_text().splitlines())) + "\n")
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "--movie", words=words)


@pytest.mark.lammps
def test_nan_in_a_late_frame_leaves_nothing(run_copy, tmp_path, capsys):
    """Found only while streaming, after four frames were written: all of them go."""
    path = run_copy / rundir.DUMP
    lines = path.read_text().splitlines()
    n = int(lines[3])
    k = 4 * (n + 9) + 9 + 5  # frame 5, its sixth atom
    parts = lines[k].split()
    parts[2] = "nan"
    lines[k] = " ".join(parts)
    path.write_text("\n".join(lines) + "\n")
    line = refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-q",
                           words="not finite")
    assert "step 20000" in line
    # nor the missing folders above -o that the export made
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-q", "-o",
                    tmp_path / "new" / "deeper" / "out", words="not finite")


@pytest.mark.lammps
def test_bad_output_places(run_copy, tmp_path, capsys):
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-o", afile,
                    words="not a directory")
    foreign = tmp_path / "theirs"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("x")
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-o", foreign,
                    words="holds 'thesis.tex'")
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-o",
                    tmp_path / "bad\nname", words="control characters")


@pytest.mark.lammps
def test_bad_run_dir_names_and_requests(run_copy, tmp_path, capsys):
    weird = tmp_path / "run\nx"
    shutil.copytree(run_copy, weird)
    refused_cleanly(capsys, tmp_path, "export", weird, "--vtk", words="control characters")
    refused_cleanly(capsys, tmp_path, "export", run_copy, words="--vtk, --movie or both")


@pytest.mark.lammps
def test_a_run_in_progress_is_not_exported(run_copy, tmp_path, capsys):
    with rundir.hold(run_copy):
        refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk",
                        words="in progress")


@pytest.mark.lammps
def test_unwritable_place_is_refused_before_work(run_copy, tmp_path, capsys):
    before = tree(run_copy)
    refused_cleanly(capsys, tmp_path, "export", run_copy, "--vtk", "-o", "/proc/x",
                    words="kernel file system")
    assert tree(run_copy) == before
