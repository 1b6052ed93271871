"""Hostile but realistic input: nothing a user types runs a command, deletes their files or
corrupts a run; every bad input is one line, exit code 2, and nothing written.

One test (or one table) per class of drumlmp/rundir.py's mechanisms: the control-character
check, is-ours before replacing, the run-directory lock, the shape-checking state-file readers
and the argument types. tests/test_hostile_property.py draws scene fields at random.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from drumlmp import rundir
from drumlmp.cli import main
from drumlmp.render import render
from drumlmp.scene import load_scene

from .conftest import small_drum
from .test_campaign import write_campaign
from .test_rundir import HOLDER

REPO = Path(__file__).resolve().parents[1]


def tree(root: Path) -> dict[str, tuple[int, int]]:
    """Every path under ``root`` with its size and mtime: a change of anything shows."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            out[str(p.relative_to(root))] = (st.st_size, st.st_mtime_ns)
    return out


def refused(capsys, *args, words: str = "") -> str:
    """Run the CLI in-process; assert exit 2 with one line (containing ``words``)."""
    try:
        rc = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's usage errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("drumlmp: "), err
    assert "Traceback" not in err and words in lines[0], err
    return lines[0]


def refused_cleanly(capsys, root: Path, *args, words: str = "") -> str:
    before = tree(root)
    line = refused(capsys, *args, words=words)
    assert tree(root) == before, "something was written"
    return line


@pytest.fixture
def tiny_run(tmp_path):
    return render(load_scene(small_drum()), tmp_path / "run")


# --- commands in a job script or deck --------------------------------------------------------

def test_a_newline_in_a_root_or_name_never_reaches_a_job_script(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="inj")
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", "--root",
                    "r\ntouch X\n#", words="control characters")
    assert not (tmp_path / "X").exists()
    odd = tmp_path / "dir\ntouch X"
    odd.mkdir()
    inside = write_campaign(odd, '"drum.omega" = [0.01]', name="inj")
    refused_cleanly(capsys, tmp_path, "submit", inside, "--dry-run",
                    words="control characters")
    named = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="n")
    named.write_text(named.read_text().replace('name = "n"', 'name = "x\\n"'))
    refused_cleanly(capsys, tmp_path, "submit", named, "--dry-run", words="name = 'x\\n'")


def test_a_trailing_newline_is_not_a_name(tmp_path, capsys):
    refused_cleanly(capsys, tmp_path, "render", "mini", "--set", 'scene.name="drum\\n"', "-o",
                    tmp_path / "out", words="scene.name = 'drum\\n' is not allowed")
    refused_cleanly(capsys, tmp_path, "render", "mini", "--set", "scene.name=drum\n", "-o",
                    tmp_path / "out", words="control characters")


def test_job_script_passes_bash_n_and_quotes_odd_but_legal_paths(tmp_path, capsys):
    odd = tmp_path / "a dir with 'quotes' $HOME `and` \"more\""
    odd.mkdir()
    path = write_campaign(odd, '"drum.omega" = [0.01, 0.02]', name="q")
    path.write_text(path.read_text() + '[slurm]\nntasks = 2\nmodules = ["gcc/12"]\n'
                    'setup = ["X=$(touch /tmp/owned); echo"]\n')
    assert main(["submit", str(path), "--dry-run"]) == 0
    script = Path(capsys.readouterr().out.strip())
    text = script.read_text()
    assert subprocess.run(["bash", "-n", str(script)], capture_output=True).returncode == 0
    assert "export X='$(touch /tmp/owned); echo'" in text
    assert "flock -n 9" in text and rundir.LOCK in text
    for line in text.splitlines():
        if line.startswith("#SBATCH"):
            assert "$(" not in line and "`" not in line.replace("'`and`'", "")


@pytest.mark.parametrize("slurm, words", [
    ("modules = 5", "modules = 5: expected a list"),
    ("setup = 5", "setup = 5: expected a list"),
    ('modules = "gcc"', "modules = 'gcc': expected a list"),
    ('modules = ["gcc\\n"]', "is not a module name"),
    ('setup = ["A=1\\nrm -rf /"]', "is not NAME=value"),
    ('partition = "debug\\n"', "not a valid name"),
    ('time = "01:00:00\\n"', "expected [D-]HH:MM:SS"),
    ("ntasks = 100000000", "a whole number from 1"),
])
def test_bad_slurm_tables_are_refused(tmp_path, capsys, slurm, words):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="s")
    path.write_text(path.read_text() + f"[slurm]\n{slurm}\n")
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", words=words)


# --- deleting what is not ours ---------------------------------------------------------------

def test_force_and_demo_replace_only_what_drumlmp_made(tmp_path, capsys, tiny_run):
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "chapter1.tex").write_text("years of work")
    refused_cleanly(capsys, tmp_path, "render", "mini", "-o", mine, "--force",
                    words="not a drumlmp run or analysis directory")
    refused_cleanly(capsys, tmp_path, "demo", "-o", mine,
                    words="not a drumlmp run or analysis directory")
    (tmp_path / "link").symlink_to(tiny_run)
    refused_cleanly(capsys, tmp_path, "render", "mini", "-o", tmp_path / "link", "--force",
                    words="symbolic link")
    # a drumlmp run directory that nobody runs may be replaced
    assert main(["render", str(tiny_run), "--set", "drum.omega=0.03", "-o", str(tiny_run),
                 "--force"]) == 0
    assert "omega equal 0.03" in (tiny_run / "in.drum").read_text()


# --- two processes on one run directory ------------------------------------------------------

def test_a_held_run_directory_is_refused_naming_its_holder(tmp_path, capsys, tiny_run):
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(tiny_run)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        for args in (["run", tiny_run, "--resume"], ["run", tiny_run]):
            refused_cleanly(capsys, tmp_path, *args, "-q", words=f"pid {holder.pid}")
        refused_cleanly(capsys, tmp_path, "render", "mini", "-o", tiny_run, "--force",
                        words="in progress")
        refused_cleanly(capsys, tmp_path, "run", "mini", "-o", tiny_run, "--force",
                        words="in progress")
    finally:
        holder.kill()
        holder.wait()


# --- one line, exit 2, nothing written -------------------------------------------------------

STATE_FILES = [
    ("run.json", '["done"]', "expected a JSON object"),
    ("run.json", '{"status": 7}', "status = 7"),
    ("run.json", "{nope", "not valid JSON"),
    ("slurm.json", '{"job_id": 12}', "job_id = 12"),
    ("analysis/summary.json", "[1]", "expected a JSON object"),
]


@pytest.mark.parametrize("name, text, words", STATE_FILES)
def test_damaged_state_files_in_a_campaign_are_named(tmp_path, capsys, name, text, words):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="st")
    assert main(["sweep", str(path)]) == 0
    capsys.readouterr()
    run = next((tmp_path / "runs" / "st").glob("omega*"))
    (run / name).parent.mkdir(exist_ok=True)
    (run / name).write_text(text)
    line = refused(capsys, "collect", path, words=words)
    assert name in line


def test_damaged_campaign_index_and_resume_json_are_named(tmp_path, capsys, tiny_run):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="ix")
    assert main(["sweep", str(path)]) == 0
    capsys.readouterr()
    (tmp_path / "runs" / "ix" / "campaign.json").write_text('{"name": 3}')
    refused(capsys, "status", tmp_path / "runs" / "ix", words="campaign.json")
    (tiny_run / "run.json").write_text('{"status": "running"}')
    (tiny_run / "resume.json").write_text('{"checkpoint": [], "step": "x"}')
    refused(capsys, "run", tiny_run, "--resume", "-q", words="resume.json")


def test_damaged_calibration_cache(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path))
    (tmp_path / "calibration.json").write_text('{"host": {"atom_steps_per_core_second": "x"}}')
    refused(capsys, "estimate", "mini", words="calibration.json")
    (tmp_path / "calibration.json").write_text('{"h": {"grain_steps_per_core_second": true}}')
    refused(capsys, "estimate", "mini", words="calibration.json")
    (tmp_path / "calibration.json").write_text("[]")
    refused(capsys, "estimate", "mini", words="calibration.json")


@pytest.mark.parametrize("args, words", [
    (["estimate", "mini", "--np", "0"], "--np: 0 is out of range"),
    (["estimate", "mini", "--rate", "0"], "must be a finite number > 0"),
    (["estimate", "mini", "--rate", "-5"], "must be a finite number > 0"),
    (["estimate", "mini", "--rate", "nan"], "must be a finite number > 0"),
    (["estimate", "mini", "--np", "-1"], "--np: -1 is out of range"),
    (["run", "mini", "--np", "0", "-o", "OUT"], "at least 1"),
    (["render", "mini", "-o", "/proc/drumlmp-test/run"], "cannot create it"),
    (["render", "mini", "--set", "drum.radius=5000", "--set", "drum.width=5000", "-o", "OUT"],
     "more than drumlmp renders"),
    (["render", "mini", "--set", "numerics.dt=1e-300", "-o", "OUT"], "more than LAMMPS runs"),
    (["frobnicate"], "(see drumlmp --help)"),
    (["run"], "(see drumlmp run --help)"),
])
def test_bad_arguments_write_nothing(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path / "cache"))
    refused_cleanly(capsys, tmp_path, *[tmp_path / "out" if a == "OUT" else a for a in args],
                    words=words)


def test_sweep_arguments_are_checked_before_any_run_directory(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]', name="sw")
    for args in (["--jobs", "0"], ["--jobs", "-1"], ["--np", "0"]):
        refused_cleanly(capsys, tmp_path, "sweep", path, "--run", *args, words="out of range")
    for np in ("-1", "0", "1e8", "100000000"):
        refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", "--np", np, words="--np")


def test_a_campaign_too_large_is_refused_before_it_is_built(tmp_path, capsys):
    big = write_campaign(tmp_path, '"drum.omega" = {start = 0.0, stop = 0.1, num = 1000000000000}'
                         , name="big")
    refused_cleanly(capsys, tmp_path, "sweep", big, words="out of range (allowed: 0 to 10000)")
    grid = write_campaign(tmp_path, '"drum.omega" = {start = 0.0, stop = 0.1, num = 1000}\n'
                          '"cohesion.A" = {start = 0.0, stop = 0.1, num = 1000}', name="grid")
    refused_cleanly(capsys, tmp_path, "sweep", grid, words="1e+06 state points")


def test_collect_onto_a_directory(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="co")
    (tmp_path / "somewhere").mkdir()
    refused_cleanly(capsys, tmp_path, "collect", path, "-o", tmp_path / "somewhere",
                    words="is a directory")


def test_progress_seconds_and_a_non_ascii_deck(tmp_path, capsys, monkeypatch, tiny_run):
    monkeypatch.setenv("DRUMLMP_PROGRESS_SECONDS", "abc")
    refused_cleanly(capsys, tmp_path, "run", "mini", "-o", tmp_path / "new", "-q",
                    words="DRUMLMP_PROGRESS_SECONDS = 'abc'")
    monkeypatch.delenv("DRUMLMP_PROGRESS_SECONDS")
    deck = tiny_run / "in.drum"
    deck.write_bytes(deck.read_bytes().replace(b"# ", "# \u00e9 ".encode(), 1))
    refused(capsys, "run", tiny_run, "-q", words="holds a non-ASCII byte")
    assert not (tiny_run / "run.json").exists()


# --- contradictions and messages that name the real problem ----------------------------------

def test_contradictory_requests_are_refused(tmp_path, capsys, tiny_run):
    refused_cleanly(capsys, tmp_path, "run", tiny_run, "-o", tmp_path / "other", words="drop -o")
    refused_cleanly(capsys, tmp_path, "run", "mini", "--resume", "-o", tmp_path / "x",
                    words="--resume needs a run directory")
    (tmp_path / "plain").mkdir()
    refused_cleanly(capsys, tmp_path, "run", tmp_path / "plain", "--resume",
                    words="--resume needs a run directory")
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="est")
    refused_cleanly(capsys, tmp_path, "estimate", path, "--set", "drum.omega=0.1", "--rate",
                    "1e6", words="--set applies to scenes")


def test_scene_paths_are_named_for_what_they_are(tmp_path, capsys):
    (tmp_path / "adir").mkdir()
    refused(capsys, "info", tmp_path / "adir", words="is a directory without scene.toml")
    os.mkfifo(tmp_path / "fifo")
    refused(capsys, "info", tmp_path / "fifo", words="not a regular file")
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    refused(capsys, "info", tmp_path / "loop", words="loop of symbolic links")
    refused(capsys, "info", tmp_path / "new\nline.toml", words="'")  # one line, escaped


# --- losing progress silently ----------------------------------------------------------------

@pytest.mark.lammps
@pytest.mark.slow
def test_resume_without_a_readable_checkpoint_says_so_and_records_it(tmp_path):
    scene = load_scene(small_drum(output__restart_interval=0.5))
    run_dir = render(scene, tmp_path / "run")
    for name in rundir.CHECKPOINTS:
        (run_dir / name).write_bytes(b"not a restart file")
    rundir.RunMeta(status="running", host="elsewhere").save(run_dir)
    proc = subprocess.run([sys.executable, "-m", "drumlmp.cli", "run", str(run_dir), "-q",
                           "--resume"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    notes = [ln for ln in proc.stderr.splitlines() if "no readable checkpoint" in ln]
    assert len(notes) == 1 and "starting again from step 0" in notes[0]
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["status"] == "done" and meta["resumed"]["checkpoint"] is None
    assert "unreadable" in meta["resumed"]["from_scratch"]


# --- the analysis: drum.json, dumps, output places, compare ----------------------------------

def synthetic_run(where: Path, **kw) -> Path:
    """A small synthetic run directory (drumlmp.analysis.synthetic): no simulation."""
    from drumlmp.analysis.synthetic import make_run, tilted_surface

    kw.setdefault("n_frames", 4)
    kw.setdefault("frames_per_block", 2)
    return make_run(where, tilted_surface(25.0), None, radius=8.0, width=3.0, **kw)


@pytest.fixture
def syn_run(tmp_path):
    return synthetic_run(tmp_path / "syn")


DRUM_JSON = [
    ({"radius": "abc"}, "radius = 'abc' is not float"),
    ({"radius": float("nan")}, "radius = nan is not a finite number"),
    ({"radius": -3.0}, "radius = -3.0 must be > 0"),
    ({"radius": None}, "radius = None is not float"),
    ({"omega": "fast"}, "omega = 'fast' is not float"),
    ({"omega": float("nan")}, "omega = nan is not a finite number"),
    ({"omega": -0.01}, "omega = -0.01 is negative"),
    ({"dt": 0}, "dt = 0 must be > 0"),
    ({"dt": float("inf")}, "dt = inf is not a finite number"),
    ({"box": "x"}, "box = 'x' is not"),
    ({"box": [[0, 1]]}, "box = [[0, 1]] is not [[xlo, xhi]"),
    ({"n_grains": "5"}, "n_grains = '5' is not int"),
    ({"averages_grid": {"nx": 3}}, "averages_grid lacks"),
    ({"equilibrate": "x"}, "equilibrate = 'x' is not"),
    ({"production_start_step": 10, "production_end_step": 5}, "production steps 10..5"),
    ({"dump_file": "../elsewhere"}, "is not a file name"),
]


@pytest.mark.parametrize("change, words", DRUM_JSON)
def test_damaged_drum_json_is_named_by_analyze(tmp_path, capsys, syn_run, change, words):
    info = json.loads((syn_run / rundir.INFO).read_text())
    info.update(change)
    (syn_run / rundir.INFO).write_text(json.dumps(info))
    line = refused_cleanly(capsys, tmp_path, "analyze", syn_run, words=words)
    assert rundir.INFO in line


def test_drum_json_of_the_wrong_shape_is_named_by_analyze(tmp_path, capsys, syn_run):
    path = syn_run / rundir.INFO
    good = json.loads(path.read_text())
    for text, words in (("[1, 2]", "expected a JSON object"), ("{nope", "not valid JSON"),
                        (json.dumps({k: v for k, v in good.items() if k != "omega"}),
                         "key 'omega' is missing")):
        path.write_text(text)
        refused_cleanly(capsys, tmp_path, "analyze", syn_run, words=words)


def frame_line(lines: list[str], frame: int, k: int) -> int:
    """Index of line ``k`` of frame ``frame`` (0-based) in a dump's lines."""
    return frame * (int(lines[3]) + 9) + k


def lie(value: str, k: int):
    def change(lines):
        lines[frame_line(lines, 1, k)] = value + "\n"
    return change


def atom(text: str):
    return lie(text, 9)  # the first atom line of frame 2


def shift_frames(lines):
    """Frame 2 one atom short and frame 3 one atom long: the total line count holds."""
    lines.insert(frame_line(lines, 2, 10), lines.pop(frame_line(lines, 1, 10)))


DUMPS = [
    (atom("1 1 nan -5 1 0 0 0 0.5"), "x of 1 atom(s) is not finite"),
    (atom("1 1 0 -5 1 inf 0 0 0.5"), "vx of 1 atom(s) is not finite"),
    (atom("1 1 0 -5 1 0 0 0 nan"), "radius of 1 atom(s) is not finite"),
    (lie("175", 3), "frame 2 (step 1005000): header says '175' atoms"),
    (lie("-20 20", 5), "frame 2 (step 1005000): box x / y bounds -20 20"),
    (lie("ITEM: ATOMS id type x y z vx vy vz", 8), "column header differs"),
    (lie("ITEM: TIMESTEPS", 0), "frame 2 (step 1005000): bad frame header"),
    (lie("soon", 1), "frame 2: timestep 'soon' is not a whole number"),
    (shift_frames, "frame 3 starts at line"),
]


@pytest.mark.parametrize("change, words", DUMPS)
def test_bad_dump_frames_are_named_by_analyze(tmp_path, capsys, syn_run, change, words):
    path = syn_run / rundir.DUMP
    lines = path.read_text().splitlines(keepends=True)
    change(lines)
    path.write_text("".join(lines))
    line = refused_cleanly(capsys, tmp_path, "analyze", syn_run, "--source", "dumps",
                           words=words)
    assert rundir.DUMP in line


def test_non_finite_averages_are_named(tmp_path, capsys, syn_run):
    path = syn_run / rundir.AVERAGES
    lines = path.read_text().splitlines(keepends=True)
    lines[4] = "  1 nan 0 0 0 0\n"
    path.write_text("".join(lines))
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, "--source", "averages",
                    words="not finite")


def test_analysis_output_places_are_checked_first(tmp_path, capsys, syn_run):
    (tmp_path / "afile").write_text("mine")
    for out, words in (("/proc/drumlmp-test/analysis", "is under /proc"),
                       ("/sys/drumlmp-test", "is under /sys"),
                       (tmp_path / "afile", "exists and is not a directory"),
                       (tmp_path / "afile" / "sub", "afile is not a directory")):
        refused_cleanly(capsys, tmp_path, "analyze", syn_run, "-o", out, words=words)
        refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", out, words=words)


def test_compare_refuses_before_writing_anything(tmp_path, capsys, syn_run):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", mine,
                    words="is not a compare output")
    # a missing run after a valid one: the valid one is not analysed, OUT not made
    refused_cleanly(capsys, tmp_path, "compare", syn_run, tmp_path / "gone", "-o",
                    tmp_path / "cmp", words="gone: no such directory")
    (tmp_path / "empty").mkdir()
    refused_cleanly(capsys, tmp_path, "compare", syn_run, tmp_path / "empty", "-o",
                    tmp_path / "cmp", words="drum.json: missing")


def test_compare_replaces_only_its_own_output(tmp_path, capsys, syn_run):
    """A folder holding a compare_summary.csv is not proof that drumlmp wrote it: compare -o
    writes its ownership record, runs again over its own output, and refuses (touching
    nothing) a folder with a file it did not write, a user's compare_summary.csv included,
    and a link."""
    out = tmp_path / "cmp"
    assert main(["compare", str(syn_run), "-o", str(out)]) == 0, capsys.readouterr().err
    assert rundir.is_ours(out) and rundir.ownership(out).kind == "compare"
    assert main(["compare", str(syn_run), "-o", str(out)]) == 0  # its own: replaced
    capsys.readouterr()
    (out / "notes.txt").write_text("mine")
    refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", out, words="notes.txt")
    assert (out / "notes.txt").read_text() == "mine"
    users = tmp_path / "users"
    users.mkdir()
    (users / "compare_summary.csv").write_text("my,table\n")
    refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", users,
                    words="is not a compare output drumlmp wrote")
    assert (users / "compare_summary.csv").read_text() == "my,table\n"
    link = tmp_path / "link"
    link.symlink_to(users)
    refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", link,
                    words="symbolic link")


def test_compare_of_two_short_runs_draws_missing_error_bars(tmp_path, capsys):
    """One frame each: no block errors (null in summary.json), plotted without bars."""
    runs = [synthetic_run(tmp_path / f"short{k}", n_frames=1, frames_per_block=1,
                          averages=False, omega=om, seed=k)
            for k, om in enumerate((0.01, 0.02))]
    assert main(["compare", *map(str, runs), "-o", str(tmp_path / "cmp")]) == 0, \
        capsys.readouterr().err
    summary = json.loads((runs[0] / rundir.SUMMARY).read_text())
    assert summary["theta_top_err"] is None and summary["delta_over_R_err"] is None
    for name in ("compare_summary.csv", "fig3_compare_angles.png",
                 "fig5_compare_vortex_plug.png"):
        assert (tmp_path / "cmp" / name).stat().st_size > 0


# --- the LIGGGHTS engine holds its run directory ---------------------------------------------

@pytest.fixture
def liggghts_run(tmp_path):
    from drumlmp.engines import liggghts

    if not liggghts.available():
        pytest.skip(liggghts.NOT_FOUND)
    return liggghts.render(load_scene(small_drum()), tmp_path / "lig")


def test_liggghts_runs_hold_their_run_directory(tmp_path, capsys, monkeypatch, liggghts_run):
    from drumlmp.engines import liggghts
    from drumlmp.runner import RunResult

    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(liggghts_run)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        refused_cleanly(capsys, tmp_path, "run", liggghts_run, "-q", words=f"pid {holder.pid}")
        with pytest.raises(rundir.RunDirBusy, match=f"pid {holder.pid}"):
            liggghts.run(liggghts_run, progress=False)  # the engine itself, not only the CLI
    finally:
        holder.kill()
        holder.wait()
    seen = []

    def fake_execute(run_dir, np=1, progress=True):  # no simulation: who holds it meanwhile?
        seen.append(rundir.lock_holder(run_dir))
        return RunResult(Path(run_dir), 1.0, 1, {})

    monkeypatch.setattr(liggghts, "execute", fake_execute)
    assert main(["run", "mini", "--set", "drum.radius=8", "--set", "drum.width=3",
                 "--engine", "liggghts", "-o", str(tmp_path / "new"), "-q"]) == 0
    assert main(["run", str(liggghts_run), "-q"]) == 0
    assert len(seen) == 2 and all(h and h.startswith(f"pid {os.getpid()} ") for h in seen)
    assert rundir.lock_holder(tmp_path / "new") is None  # released at the end


def test_damaged_steady_stop_record_is_named(tmp_path):
    from drumlmp import equilibration

    (tmp_path / rundir.STEADY_STOP).write_text("[1]")
    with pytest.raises(rundir.StateFileError, match="equilibrate.steady.json: expected a JSON"):
        equilibration.load_stop(tmp_path)
    (tmp_path / rundir.STEADY_STOP).write_text("{nope")
    with pytest.raises(rundir.StateFileError, match="equilibrate.steady.json: not valid JSON"):
        equilibration.load_stop(tmp_path)


# --- nothing drumlmp did not make is deleted or overwritten ----------------------------------

def test_force_replaces_only_drumlmps_own_files(tmp_path, capsys, tiny_run):
    """A directory is drumlmp's by its ownership record alone, and only what it lists goes."""
    notes = tiny_run / "notes.txt"
    notes.write_text("my notes")
    for args in (["render", "mini", "-o", tiny_run, "--force"],
                 ["run", "mini", "-o", tiny_run, "--force", "-q"],
                 ["demo", "-o", tiny_run]):
        refused_cleanly(capsys, tmp_path, *args, words="holds 'notes.txt', which drumlmp did "
                                                       "not write")
    notes.unlink()
    (tiny_run / rundir.META).mkdir()  # a folder of the user's under a name drumlmp writes
    (tiny_run / rundir.META / "thesis.tex").write_text("years of work")
    refused_cleanly(capsys, tmp_path, "render", "mini", "-o", tiny_run, "--force",
                    words="holds 'run.json', which drumlmp did not write")
    import shutil

    shutil.rmtree(tiny_run / rundir.META)
    (tiny_run / "analysis").mkdir()
    (tiny_run / "analysis" / "thesis.tex").write_text("years of work")
    refused_cleanly(capsys, tmp_path, "render", "mini", "-o", tiny_run, "--force",
                    words="holds 'analysis'")
    # a summary.json (even {}) or a copied drum.json is no proof
    for name, text in (("summary.json", "{}"), ("drum.json", (tiny_run / "drum.json")
                                                  .read_text())):
        mine = tmp_path / f"mine-{name}"
        mine.mkdir()
        (mine / name).write_text(text)
        (mine / "thesis.tex").write_text("years of work")
        for args in (["render", "mini", "-o", mine, "--force"], ["demo", "-o", mine],
                     ["analyze", tiny_run, "-o", mine]):
            refused_cleanly(capsys, tmp_path, *args, words="older drumlmp")


def test_a_campaigns_runs_folder_is_never_replaced(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]', name="many")
    assert main(["sweep", str(path)]) == 0
    capsys.readouterr()
    for args in (["render", "mini", "-o", tmp_path / "runs", "--force"],
                 ["render", "mini", "-o", tmp_path / "runs" / "many", "--force"],
                 ["demo", "-o", tmp_path / "runs" / "many"]):
        refused_cleanly(capsys, tmp_path, *args, words="not a drumlmp run or analysis")


def test_reanalysis_and_export_replace_only_their_own_files(tmp_path, capsys, syn_run):
    assert main(["analyze", str(syn_run), "--source", "averages"]) == 0
    capsys.readouterr()
    record = rundir.Ownership.load(syn_run / rundir.ANALYSIS)
    assert record.kind == "analysis" and "summary.json" in record.files
    (syn_run / rundir.ANALYSIS / "notes.txt").write_text("mine")
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, "--source", "averages",
                    words="holds 'notes.txt'")
    # analysis onto a run directory (drumlmp's, of another kind) is refused too
    run = render(load_scene(small_drum()), tmp_path / "run")
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, "-o", run,
                    words="is a drumlmp run directory, not an analysis directory")
    out = tmp_path / "exp"
    assert main(["export", str(syn_run), "--vtk", "-o", str(out), "-q"]) == 0
    capsys.readouterr()
    (out / "wall.vtu").unlink()
    (out / "wall.vtu").write_text("my own wall")  # a name an export writes, but not listed?
    assert main(["export", str(syn_run), "--vtk", "-o", str(out), "-q"]) == 0  # listed: ours
    capsys.readouterr()
    (out / "my_wall.vtu").write_text("my own wall")
    refused_cleanly(capsys, tmp_path, "export", syn_run, "--vtk", "-o", out,
                    words="holds 'my_wall.vtu'")


def test_a_killed_analysis_leaves_a_folder_the_next_one_removes(tmp_path, capsys, syn_run):
    script = ("import os, signal, sys\nfrom drumlmp.analysis import pipeline\n"
              "pipeline.save_figure = lambda fig, path: os.kill(os.getpid(), signal.SIGKILL)\n"
              "pipeline.analyze_run(sys.argv[1], source='averages')\n")
    proc = subprocess.run([sys.executable, "-c", script, str(syn_run)])
    assert proc.returncode == -9
    assert [p.name for p in syn_run.glob(".analysis.*")]
    assert main(["analyze", str(syn_run), "--source", "averages"]) == 0
    assert not list(syn_run.glob(".analysis.*"))


def test_a_killed_export_leaves_a_folder_the_next_one_removes(tmp_path, capsys, syn_run):
    script = ("import os, signal, sys\nfrom drumlmp.analysis import export\n"
              "export._write_manifest = lambda *a: os.kill(os.getpid(), signal.SIGKILL)\n"
              "export.export_run(sys.argv[1], out_dir=sys.argv[2] if sys.argv[2:] else None, "
              "progress=False)\n")
    for out, args in ((syn_run / "export", []), (tmp_path / "exp", ["-o", tmp_path / "exp"])):
        proc = subprocess.run([sys.executable, "-c", script, str(syn_run), *map(str, args[1:])])
        assert proc.returncode == -9
        left = list(out.parent.glob(f".{out.name}.*"))
        assert left and not out.exists()
        assert main(["export", str(syn_run), "--vtk", "-q", *map(str, args)]) == 0
        assert not list(out.parent.glob(f".{out.name}.*")) and (out / "grains.pvd").exists()


def test_collect_never_overwrites_a_file_it_did_not_write(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="co")
    scene = tmp_path / "base.toml"  # the campaign's own base scene
    scene.write_text('[scene]\nname = "b"\n[drum]\nradius = 6.0\nwidth = 2.0\n')
    path.write_text(path.read_text().replace('base = "mini"', 'base = "base.toml"'))
    assert main(["sweep", str(path)]) == 0
    capsys.readouterr()
    index = tmp_path / "runs" / "co" / rundir.CAMPAIGN_INDEX
    theirs = tmp_path / "theirs.csv"
    theirs.write_text("a,b\n1,2\n")
    for out in (path, scene, index, theirs):
        refused_cleanly(capsys, tmp_path, "collect", path, "-o", out,
                        words="is not a table drumlmp collect wrote")
    (tmp_path / "link.csv").symlink_to(theirs)
    refused_cleanly(capsys, tmp_path, "collect", path, "-o", tmp_path / "link.csv",
                    words="symbolic link")
    assert main(["collect", str(path), "-o", str(tmp_path / "table.csv")]) == 0
    assert main(["collect", str(path), "-o", str(tmp_path / "table.csv")]) == 0  # its own
    assert main(["collect", str(path)]) == 0 and main(["collect", str(path)]) == 0


def test_nothing_is_written_through_a_symbolic_link(tmp_path, capsys, tiny_run):
    target = tmp_path / "target.txt"
    target.write_text("precious")
    target.chmod(0o600)
    for name in (rundir.LOCK, rundir.LOG, rundir.META):
        link = tiny_run / name
        link.symlink_to(target)
        refused_cleanly(capsys, tmp_path, "run", tiny_run, "-q", words=f"{name} is a symbolic "
                                                                        "link")
        link.unlink()
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="ln")
    (tmp_path / "runs" / "ln" / "slurm").mkdir(parents=True)
    (tmp_path / "runs" / "ln" / "slurm" / "job.sh").symlink_to(target)
    # refused before the sweep: no run directory, no campaign.json, no write or chmod
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run",
                    words="job.sh: is a symbolic link")
    assert target.read_text() == "precious" and target.stat().st_mode & 0o777 == 0o600
    (tmp_path / "runs" / "ln" / "slurm" / "job.sh").unlink()
    (tmp_path / "runs" / "ln" / "slurm").rmdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "runs" / "ln" / "slurm").symlink_to(tmp_path / "elsewhere")
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run",
                    words="slurm: is a symbolic link")
    assert not any((tmp_path / "elsewhere").iterdir())
    (tmp_path / "runs" / "ln" / "slurm").unlink()
    assert main(["submit", str(path), "--dry-run"]) == 0
    script = Path(capsys.readouterr().out.strip())
    assert script.stat().st_mode & 0o777 == 0o755 and not script.is_symlink()


# --- damaged state is never used -------------------------------------------------------------

@pytest.mark.parametrize("lost", rundir.RUN_FILES)
def test_a_run_directory_that_lost_its_deck_is_damaged(tmp_path, capsys, tiny_run,
                                                       monkeypatch, lost):
    monkeypatch.chdir(tmp_path)
    (tiny_run / lost).unlink()
    for args in (["run", tiny_run, "-q"], ["run", tiny_run, "-q", "--resume"]):
        line = refused_cleanly(capsys, tmp_path, *args, words=f"damaged (missing {lost})")
        assert not (tmp_path / "runs").exists() and "render it again" in line
        assert not (tiny_run / rundir.LOCK).exists()


def test_every_state_file_is_read_through_its_record(tmp_path, capsys, tiny_run, syn_run):
    (tiny_run / "drum.json").write_text("{nope")
    refused_cleanly(capsys, tmp_path, "run", tiny_run, "-q", words="drum.json: not valid JSON")
    assert not (tiny_run / rundir.LOCK).exists()  # a refusal writes nothing, not even a lock
    (tiny_run / "drum.json").write_text("[" * 100_000)
    refused_cleanly(capsys, tmp_path, "run", tiny_run, "-q", words="nested too deeply")
    good = (syn_run / rundir.INFO).read_text()  # any drum.json that loads
    (tiny_run / "drum.json").write_text(good)
    for name, text, words in ((rundir.META, "[]", "run.json: expected a JSON object"),
                              (rundir.SCENE, "{nope", "scene.toml: not valid TOML"),
                              (rundir.SCENE, "[drum]\nradius = 'x'\n", "drum.radius")):
        saved = (tiny_run / name).read_text() if (tiny_run / name).exists() else None
        (tiny_run / name).write_text(text)
        for args in (["run", tiny_run, "-q"], ["run", tiny_run, "-q", "--resume"]):
            refused_cleanly(capsys, tmp_path, *args, words=words)
            assert not (tiny_run / rundir.LOCK).exists()
        (tiny_run / name).unlink() if saved is None else (tiny_run / name).write_text(saved)
    (syn_run / "run.json").write_text("[]")
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, words="run.json: expected a JSON "
                                                                "object")
    (syn_run / "run.json").write_text('{"status": "done"}')
    (syn_run / rundir.STEADY_STOP).write_text('{"stopped_by": 1}')
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, words="equilibrate.steady.json")


def test_a_bad_resume_record_takes_no_lock(tmp_path, capsys, tiny_run):
    rundir.RunMeta(status="running", host="elsewhere").save(tiny_run)
    (tiny_run / "resume.json").write_text('{"checkpoint": 3}')
    refused_cleanly(capsys, tmp_path, "run", tiny_run, "--resume", "-q", words="resume.json")
    assert not (tiny_run / rundir.LOCK).exists()


def test_compare_refuses_an_observable_that_is_not_a_number(tmp_path, capsys, syn_run):
    assert main(["analyze", str(syn_run), "--source", "averages"]) == 0
    capsys.readouterr()
    path = syn_run / rundir.SUMMARY
    summary = json.loads(path.read_text())
    path.write_text(json.dumps({**summary, "theta_top": "abc"}))
    refused_cleanly(capsys, tmp_path, "compare", syn_run, "-o", tmp_path / "cmp",
                    words="theta_top = 'abc' is not a number")


def test_analyze_refuses_a_run_in_progress(tmp_path, capsys, syn_run):
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(syn_run)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        for args in (["analyze", syn_run], ["compare", syn_run, "-o", tmp_path / "cmp"],
                     ["export", syn_run, "--vtk"]):
            refused_cleanly(capsys, tmp_path, *args, words=f"in progress (pid {holder.pid}")
    finally:
        holder.kill()
        holder.wait()


def move_first_frame_to_the_end(lines):
    per = frame_line(lines, 1, 0)
    lines[:] = lines[per:] + lines[:per]


def repeat_second_frame(lines):
    per = frame_line(lines, 1, 0)
    lines[2 * per:3 * per] = lines[per:2 * per]


def frame_before_production(lines):
    lines[1] = "5\n"


@pytest.mark.parametrize("change, words", [
    (move_first_frame_to_the_end, "frame 4 (step 1000000) is not after frame 3 (step 1015000)"),
    (repeat_second_frame, "frame 3 (step 1005000) is not after frame 2 (step 1005000)"),
    (frame_before_production, "frame 1 (step 5) lies outside the production stage"),
])
def test_frames_repeated_reordered_or_outside_production_are_refused(tmp_path, capsys, syn_run,
                                                                     change, words):
    path = syn_run / rundir.DUMP
    lines = path.read_text().splitlines(keepends=True)
    change(lines)
    path.write_text("".join(lines))
    for args in (["analyze", syn_run, "--source", "dumps"], ["export", syn_run, "--vtk"]):
        refused_cleanly(capsys, tmp_path, *args, words=words)


def test_export_of_a_run_without_an_average_says_what_is_missing(tmp_path, capsys, syn_run):
    path = syn_run / rundir.AVERAGES
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:3]))  # header only
    assert main(["export", str(syn_run), "--vtk", "-q"]) == 0
    err = capsys.readouterr().err
    assert "not written: averages.vtk" in err and "shorter than output.average_interval" in err
    out = syn_run / "export"
    assert (out / "grains.pvd").exists() and not (out / "averages.vtk").exists()
    assert json.loads((out / "export.json").read_text())["missing"]
    # analyze from those averages names the field too, and says what to do instead
    refused_cleanly(capsys, tmp_path, "analyze", syn_run, "--source", "averages",
                    words="shorter than output.average_interval")


# --- job scripts and campaigns ---------------------------------------------------------------

def test_a_relative_root_is_absolute_in_the_job_script(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c").mkdir()
    path = write_campaign(tmp_path / "c", '"drum.omega" = [0.01]', name="rel")
    assert main(["submit", str(path), "--dry-run", "--root", "elsewhere"]) == 0
    script = Path(capsys.readouterr().out.strip())
    output = next(ln for ln in script.read_text().splitlines() if "--output" in ln)
    assert output == f"#SBATCH --output={tmp_path}/elsewhere/rel/slurm/%A_%a.out"


def test_control_characters_in_the_campaign_base_are_refused(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="b")
    (tmp_path / "x\n[pwn]").write_text('[scene]\nname = "b"\n')
    path.write_text(path.read_text().replace('base = "mini"', 'base = "x\\n[pwn]"'))
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", words="control characters")


@pytest.mark.parametrize("args, words", [
    (["estimate", "mini", "--np", "1_0"], "'1_0' is not a whole number"),
    (["estimate", "mini", "--np", "\u0661\u0660"], "is not a whole number"),
    (["estimate", "mini", "--rate", "\u0661\u0660\u0660\u0660\u0660\u0660\u0660\u0660"],
     "is not a number"),
    (["estimate", "mini", "--rate", "1_000_000"], "is not a number"),
    (["run", "mini", "--np", "\u0662", "-o", "OUT"], "is not a whole number"),
    (["demo", "-o", "OUT", "--np", "1_0"], "'1_0' is not a whole number"),
    (["sweep", "CAMPAIGN", "--run", "--jobs", "\uff11"], "is not a whole number"),
    (["submit", "CAMPAIGN", "--dry-run", "--np", "1_0"], "'1_0' is not a whole number"),
    (["render", "mini", "--set", "drum.radius=" + "9" * 20_000, "-o", "OUT"],
     "Exceeds the limit"),
])
def test_ascii_digits_only_and_no_giant_numbers(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path / "cache"))
    places = {"OUT": tmp_path / "out",
              "CAMPAIGN": write_campaign(tmp_path, '"drum.omega" = [0.01]', name="num")}
    refused_cleanly(capsys, tmp_path, *[places.get(a, a) for a in args], words=words)


@pytest.mark.parametrize("time", ["\u0661\u0662:\u0660\u0660:\u0660\u0660", "1_0:00:00",
                                  "\uff11\uff10:00:00", "10:00:00 "])
def test_unicode_digits_in_a_slurm_time_are_refused(tmp_path, capsys, time):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="t")
    path.write_text(path.read_text() + f'[slurm]\ntime = "{time}"\n')
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", words="[D-]HH:MM:SS")


def test_status_json_is_json_and_retry_reads_before_it_writes(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="js")
    assert main(["sweep", str(path)]) == 0
    run = next((tmp_path / "runs" / "js").glob("omega*"))
    (run / "run.json").write_text('{"status": "failed", "wall_time": NaN}')
    capsys.readouterr()
    assert main(["status", str(path), "--json"]) == 0

    def no_constants(word):
        raise AssertionError(f"{word} is not JSON")

    rows = json.loads(capsys.readouterr().out, parse_constant=no_constants)
    assert rows[0]["wall_time"] is None
    (run / "run.json").write_text("[]")
    refused_cleanly(capsys, tmp_path, "sweep", path, "--run", "--retry", words="run.json")
    refused_cleanly(capsys, tmp_path, "submit", path, "--dry-run", words="run.json")


def test_after_a_resume_the_rate_is_the_segments(tmp_path, capsys, tiny_run):
    rundir.RunMeta(status="done", total_steps=100_000, wall_time=1000.0,
                   extra={"segment_steps": 600, "segment_wall_time": 2.0}).save(tiny_run)
    assert main(["run", str(tiny_run), "--resume", "-q"]) == 0
    assert capsys.readouterr().out.strip().endswith(": 600 steps in 2.0 s (300 steps/s)")


def test_nesting_and_digits_past_what_the_parsers_take_are_one_line(tmp_path, capsys,
                                                                      monkeypatch, tiny_run,
                                                                      syn_run):
    """100 000 nested levels (the parsers recurse once per level) and 20 000 digits (Python
    converts at most 4300) in a scene, a campaign, a --set value and the state files."""
    monkeypatch.setenv("DRUMLMP_CACHE_DIR", str(tmp_path / "cache"))
    deep, digits = "[" * 100_000 + "]" * 100_000, "9" * 20_000
    scene = tmp_path / "deep.toml"
    scene.write_text(f"[drum]\nradius = {deep}\n")
    for args in (["render", scene, "-o", tmp_path / "out"], ["info", scene],
                 ["estimate", scene, "--rate", "1e6"],
                 ["render", "mini", "--set", f"drum.radius={deep}", "-o", tmp_path / "out"],
                 ["estimate", "mini", "--rate", "1e6", "--set", f"drum.radius={deep}"]):
        refused_cleanly(capsys, tmp_path, *args, words="nested too deeply")
    campaign = write_campaign(tmp_path, f'"drum.omega" = {deep}', name="deep")
    refused_cleanly(capsys, tmp_path, "sweep", campaign, words="nested too deeply")
    scene.write_text(f"[drum]\nradius = {digits}\n")
    for args in (["render", scene, "-o", tmp_path / "out"],
                 ["estimate", "mini", "--rate", "1e6", "--set", f"fill.seed={digits}"]):
        line = refused_cleanly(capsys, tmp_path, *args, words="value has 20000 digits")
        assert "set_int_max_str_digits" not in line  # not the user's to change
    (tiny_run / rundir.INFO).write_text(f'{{"n_grains": {digits}}}')
    refused_cleanly(capsys, tmp_path, "run", tiny_run, "-q", words="drum.json: not readable")
    assert not (tiny_run / rundir.LOCK).exists()
    (syn_run / rundir.META).write_text(f'{{"status": "done", "total_steps": {digits}}}')
    for args in (["analyze", syn_run], ["export", syn_run, "--vtk"]):
        refused_cleanly(capsys, tmp_path, *args, words="run.json: not readable")


def finished_run(run_dir: Path, capsys) -> Path:
    """``run_dir`` (rendered by drumlmp) as a finished and analysed run: a synthetic run's
    drum.json, run.json, dump and averages (names its record lists), a log, then analyze."""
    import shutil

    syn = synthetic_run(run_dir.parent / "syn-source")
    for name in (rundir.INFO, rundir.META, rundir.DUMP, rundir.AVERAGES):
        shutil.copy(syn / name, run_dir / name)
    shutil.rmtree(syn)
    (run_dir / rundir.LOG).write_text("LAMMPS\n")
    assert main(["analyze", str(run_dir), "--source", "averages"]) == 0
    capsys.readouterr()
    assert rundir.is_ours(run_dir) and rundir.Ownership.load(run_dir / "analysis").files
    return run_dir


@pytest.mark.parametrize("theirs", ["thesis.tex", "sub/", "notes.txt", "analysis/notes.txt",
                                    "analysis/sub/"])
def test_a_finished_run_with_the_users_files_inside_is_never_replaced(tmp_path, capsys,
                                                                      tiny_run, theirs):
    run = finished_run(tiny_run, capsys)
    path = run / theirs.rstrip("/")
    path.mkdir() if theirs.endswith("/") else path.write_text("the user's")
    words = f"holds '{theirs.rstrip('/')}', which drumlmp did not write"
    for args in (["render", "mini", "-o", run, "--force"],
                 ["run", "mini", "-o", run, "--force", "-q"],
                 ["demo", "-o", run], ["analyze", run, "-o", run]):
        refused_cleanly(capsys, tmp_path, *args, words=words)
    if theirs.startswith("analysis/"):  # its own analysis is not replaced either
        for args in (["analyze", run, "--source", "averages"],
                     ["analyze", run, "-o", run / "analysis"]):
            refused_cleanly(capsys, tmp_path, *args,
                            words=f"holds '{theirs.split('/')[1].rstrip('/')}'")
    else:  # the run's analysis is replaced: the user's file beside it stays
        assert main(["analyze", str(run), "--source", "averages"]) == 0
        assert path.exists()
    path.rmdir() if theirs.endswith("/") else path.unlink()
    assert main(["render", "mini", "-o", str(run), "--force"]) == 0  # all drumlmp's now
    assert not (run / "analysis").exists() and not (run / rundir.META).exists()


def test_a_users_own_export_folder_is_never_replaced(tmp_path, capsys, syn_run):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "wall.vtu").write_text("the user's own wall")  # a name an export writes
    for args in (["export", syn_run, "--vtk", "-q", "-o", mine],
                 ["analyze", syn_run, "-o", mine], ["render", "mini", "-o", mine, "--force"],
                 ["demo", "-o", mine]):
        line = refused_cleanly(capsys, tmp_path, *args)
        assert "wall.vtu" in line or "not a drumlmp run or analysis directory" in line \
            or "not an analysis directory" in line, line
    assert (mine / "wall.vtu").read_text() == "the user's own wall"


def test_liggghts_logs_and_the_steady_series_are_never_written_through_a_link(
        tmp_path, capsys, monkeypatch):
    """LIGGGHTS's own log and screen file (not names of the LAMMPS run), and the temporary
    file of the steady-state series, put there as links: refused, or not used."""
    from drumlmp.engines import liggghts
    from drumlmp.equilibration import SERIES_FILE, SteadyWatch

    target = tmp_path / "target.txt"
    target.write_text("precious")
    run = liggghts.render(load_scene(small_drum()), tmp_path / "lig")
    monkeypatch.setattr(liggghts, "liggghts_path", lambda: Path("/bin/true"))
    monkeypatch.setattr(liggghts, "execute", lambda *a, **k: pytest.fail("it ran"))
    for name in (liggghts.LOG, liggghts.SCREEN):
        (run / name).symlink_to(target)
        refused_cleanly(capsys, tmp_path, "run", run, "-q", words=f"{name} is a symbolic link")
        (run / name).unlink()
    assert target.read_text() == "precious"
    (tmp_path / f"{SERIES_FILE}.tmp").symlink_to(target)
    (tmp_path / SERIES_FILE).write_text("step,time\n0,0.0\n")
    SteadyWatch.open(tmp_path, {}, writer=True, step=0)
    assert target.read_text() == "precious"
    series = tmp_path / SERIES_FILE
    assert not series.is_symlink() and series.read_text().startswith("step,time,")
