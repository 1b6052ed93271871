"""drumlmp.rundir: state-file records, the text check, is-ours, and the run-directory lock."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time

import pytest

from drumlmp import rundir
from drumlmp.errors import DrumlmpError
from drumlmp.rundir import (
    CampaignIndex,
    DrumInfo,
    ResumeInfo,
    RunMeta,
    SlurmJob,
    StateFileError,
)

pytestmark = pytest.mark.unit

DRUM = {"drumlmp_version": "0.1.0", "radius": 8.0, "width": 3.0, "omega": 0.02, "dt": 1e-4,
        "n_grains": 100, "production_start_step": 10, "production_end_step": 20}


def test_records_round_trip_and_keep_unknown_keys(tmp_path):
    info = DrumInfo.from_dict({**DRUM, "engine": "liggghts", "future_key": [1, 2]})
    assert info.engine == "liggghts" and info.extra == {"future_key": [1, 2]}
    info.save(tmp_path)
    again = DrumInfo.load(tmp_path)
    assert again == info and json.loads((tmp_path / "drum.json").read_text())["future_key"]
    ResumeInfo(checkpoint=None, step=0, from_scratch="no checkpoint").save(tmp_path)
    assert ResumeInfo.load(tmp_path / "resume.json").from_scratch == "no checkpoint"
    SlurmJob(job_id="12_0").save(tmp_path)
    assert SlurmJob.load(tmp_path).job_id == "12_0"


@pytest.mark.parametrize("record, text, words", [
    (RunMeta, "[1, 2]", "expected a JSON object, found list"),
    (RunMeta, '{"status": 3}', "status = 3 is not"),
    (RunMeta, '{"status": "sleeping"}', "is not one of running, done, failed"),
    (RunMeta, '{"pid": 5}', "key 'status' is missing"),
    (RunMeta, '{"status": "done", "total_steps": "many"}', "total_steps = 'many'"),
    (RunMeta, '{"status": ', "not valid JSON"),
    (DrumInfo, json.dumps({**DRUM, "radius": "big"}), "radius = 'big' is not float"),
    (DrumInfo, json.dumps({**DRUM, "radius": True}), "radius = True"),
    (DrumInfo, json.dumps({**DRUM, "dump_file": "../../etc/passwd"}), "not a file name"),
    (DrumInfo, json.dumps({**DRUM, "dt": 0}), "must be positive"),
    (DrumInfo, json.dumps({**DRUM, "average_samples": "ten"}),
     "average_samples = 'ten' is not int | None"),
    (DrumInfo, json.dumps({**DRUM, "average_samples": 2.5}), "average_samples = 2.5 is not int"),
    (DrumInfo, json.dumps({**DRUM, "average_samples": -1}), "average_samples = -1 is negative"),
    (DrumInfo, json.dumps({**DRUM, "grain_d3_mean": "one"}),
     "grain_d3_mean = 'one' is not float | None"),
    (DrumInfo, json.dumps({**DRUM, "grain_d3_mean": 0}), "grain_d3_mean = 0.0 must be positive"),
    (ResumeInfo, '{"checkpoint": 5, "step": 1}', "checkpoint = 5"),
    (SlurmJob, '"12_0"', "found str"),
    (CampaignIndex, '{"name": "x", "campaign_file": "c.toml", "runs": [{"label": 1}]}',
     "runs[0]"),
])
def test_bad_state_files_are_one_line_naming_the_file(tmp_path, record, text, words):
    path = tmp_path / record.FILE
    path.write_text(text)
    with pytest.raises(StateFileError) as exc:
        record.load(tmp_path)
    message = str(exc.value)
    assert str(path) in message and words in message and "\n" not in message


def test_drum_info_without_the_newer_fields_still_loads():
    """drum.json of a run directory rendered before grain_d3_mean and average_samples."""
    info = DrumInfo.from_dict(DRUM)
    assert info.grain_d3_mean is None and info.average_samples is None
    info = DrumInfo.from_dict({**DRUM, "grain_d3_mean": 1, "average_samples": 0})
    assert info.grain_d3_mean == 1.0 and isinstance(info.grain_d3_mean, float)
    assert info.average_samples == 0


def test_non_utf8_state_file(tmp_path):
    (tmp_path / "run.json").write_bytes(b'{"status": "\xff"}')
    with pytest.raises(StateFileError, match="not UTF-8"):
        RunMeta.load(tmp_path)


def test_save_refuses_a_bad_record(tmp_path):
    with pytest.raises(StateFileError):
        RunMeta(status="sleeping").save(tmp_path)
    assert not (tmp_path / "run.json").exists()


def test_check_text_refuses_control_characters():
    assert rundir.check_text("runs/a b", "path") == "runs/a b"
    for bad in ("r\ntouch X", "a\rb", "tab\there", "nul\x00", "del\x7f", "x\n"):
        with pytest.raises(DrumlmpError, match="control characters"):
            rundir.check_text(bad, "path")
    assert rundir.one_line("a\nb\tc") == "a\\nb\\tc"


def test_read_deck_names_a_non_ascii_byte(tmp_path):
    (tmp_path / "in.drum").write_bytes(b"units lj\nvariable x equal 1 # \xe9\n")
    with pytest.raises(DrumlmpError, match="line 2 holds a non-ASCII byte"):
        rundir.read_deck(tmp_path / "in.drum")


def test_is_ours_and_check_replaceable(tmp_path):
    rundir.check_replaceable(tmp_path / "missing")
    empty = tmp_path / "empty"
    empty.mkdir()
    rundir.check_replaceable(empty)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    assert not rundir.is_ours(mine)
    with pytest.raises(DrumlmpError, match="not a drumlmp run or analysis directory"):
        rundir.check_replaceable(mine)
    (mine / "drum.json").write_text('{"radius": 3}')  # not written by drumlmp
    assert not rundir.is_ours(mine)
    # a drum.json or summary.json of drumlmp's shape is no proof: only the ownership record
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    (legacy / "drum.json").write_text(json.dumps(DRUM))
    assert not rundir.is_ours(legacy)
    with pytest.raises(DrumlmpError, match="made by an older drumlmp"):
        rundir.check_replaceable(legacy)
    run = rundir.write_owned(tmp_path / "run", "run",
                             lambda d: (d / "drum.json").write_text(json.dumps(DRUM)))
    assert rundir.is_ours(run)
    rundir.check_replaceable(run)
    assert rundir.Ownership.load(run).files == ["drum.json"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(DrumlmpError, match="not a directory"):
        rundir.check_replaceable(tmp_path / "file")
    (tmp_path / "link").symlink_to(run)
    with pytest.raises(DrumlmpError, match="symbolic link"):
        rundir.check_replaceable(tmp_path / "link")
    with rundir.hold(run):
        with pytest.raises(DrumlmpError, match="in progress"):
            rundir.check_replaceable(run)


HOLDER = """
import sys, time
from drumlmp import rundir
with rundir.hold(sys.argv[1]):
    print("held", flush=True)
    time.sleep(60)
"""


def test_lock_is_exclusive_names_its_holder_and_dies_with_its_process(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(tmp_path)],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        holder = rundir.lock_holder(tmp_path)
        assert holder is not None and f"pid {proc.pid}" in holder
        with pytest.raises(rundir.RunDirBusy, match=f"held by another process .pid {proc.pid}"):
            with rundir.hold(tmp_path):
                pass
    finally:
        proc.kill()  # SIGKILL: no clean-up code runs, the kernel drops the lock
        proc.wait()
    deadline = time.time() + 5
    while rundir.lock_holder(tmp_path) is not None and time.time() < deadline:
        time.sleep(0.05)
    assert rundir.lock_holder(tmp_path) is None
    with rundir.hold(tmp_path):
        assert rundir.lock_holder(tmp_path) is not None
    assert rundir.lock_holder(tmp_path) is None


# --- ownership: what drumlmp made, and the one writer of it ----------------------------------

def _owned(where, files=("drum.json",), kind="run"):
    def fill(d):
        for name in files:
            (d / name).write_text("{}")
    return rundir.write_owned(where, kind, fill)


def test_only_the_ownership_record_makes_a_directory_drumlmps(tmp_path):
    run = _owned(tmp_path / "run", ("in.drum", "drum.json"))
    record = rundir.Ownership.load(run)
    assert record.kind == "run" and record.files == ["drum.json", "in.drum"]
    assert rundir.foreign_entry(run) is None
    # what drumlmp writes while it runs: listed names, its lock, an atomic write's temporary
    (run / rundir.LOCK).write_text("")
    (run / ".drum.json.k3j_x.tmp").write_text("")
    assert rundir.is_ours(run)
    for name, words in (("notes.txt", "'notes.txt'"), ("sub", "'sub'"),
                        (".hidden", "'.hidden'")):
        path = run / name
        path.mkdir() if name == "sub" else path.write_text("mine")
        assert not rundir.is_ours(run)
        with pytest.raises(DrumlmpError, match=f"holds {words}, which drumlmp did not write"):
            rundir.check_replaceable(run, "run directory")
        path.rmdir() if name == "sub" else path.unlink()
    # a folder of its own inside (analysis/) is drumlmp's by its own record, file by file
    ana = _owned(run / "analysis", ("summary.json",), kind="analysis")
    rundir.check_replaceable(run)
    (ana / "notes.txt").write_text("mine")
    with pytest.raises(DrumlmpError, match="holds 'analysis/notes.txt'"):
        rundir.check_replaceable(run)
    (ana / "notes.txt").unlink()
    (ana / rundir.OWNED).unlink()
    with pytest.raises(DrumlmpError, match="holds 'analysis'"):
        rundir.check_replaceable(run)
    shutil.rmtree(ana)
    # a folder under a name it lists (drumlmp writes files there), a FIFO, or a run
    # directory of its own inside are not drumlmp's part of this directory
    (run / "drum.json").unlink()
    (run / "drum.json").mkdir()
    (run / "drum.json" / "thesis.tex").write_text("mine")
    with pytest.raises(DrumlmpError, match="holds 'drum.json', which drumlmp did not write"):
        rundir.check_replaceable(run)
    shutil.rmtree(run / "drum.json")
    os.mkfifo(run / "drum.json")
    assert rundir.foreign_entry(run) == "drum.json"
    (run / "drum.json").unlink()
    (run / "drum.json").write_text("{}")
    _owned(run / "inner", ("in.drum",))
    assert rundir.foreign_entry(run) == "inner"
    shutil.rmtree(run / "inner")
    assert rundir.is_ours(run)
    # a symbolic link is never drumlmp's, even under a name it lists
    (run / "in.drum").unlink()
    (run / "in.drum").symlink_to(tmp_path / "elsewhere")
    assert rundir.foreign_entry(run) == "in.drum"


def test_a_damaged_or_linked_record_is_no_proof(tmp_path):
    run = _owned(tmp_path / "run")
    (run / rundir.OWNED).write_text('{"kind": "run", "files": ["../../etc"]}')
    assert not rundir.is_ours(run)
    (run / rundir.OWNED).unlink()
    fake = tmp_path / "fake.json"
    fake.write_text('{"kind": "run", "files": ["drum.json", "thesis.tex"]}')
    (run / rundir.OWNED).symlink_to(fake)
    assert rundir.ownership(run) is None and not rundir.is_ours(run)


def test_a_directory_of_another_kind_is_not_replaced(tmp_path):
    run = _owned(tmp_path / "run")
    with pytest.raises(DrumlmpError, match="is a drumlmp run directory, not an analysis"):
        rundir.check_replaceable(run, "output directory", "analysis")
    with pytest.raises(DrumlmpError, match="not an analysis"):
        _owned(run, ("summary.json",), kind="analysis")
    assert rundir.Ownership.load(run).kind == "run"


def test_write_owned_replaces_only_at_the_end_and_leaves_nothing_on_failure(tmp_path):
    run = _owned(tmp_path / "run", ("a.txt",))

    def fail(d):
        (d / "b.txt").write_text("half")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        rundir.write_owned(run, "run", fail)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert rundir.Ownership.load(run).files == ["a.txt"]
    deep = tmp_path / "new" / "deeper" / "out"
    with pytest.raises(RuntimeError):
        rundir.write_owned(deep, "export", fail)
    assert not (tmp_path / "new").exists()  # the parents it made go too
    _owned(run, ("c.txt",))
    assert sorted(p.name for p in run.iterdir()) == [rundir.OWNED, "c.txt"]


KILLED_WRITER = """
import os, signal, sys
from drumlmp import rundir
def fill(d):
    (d / "half.csv").write_text("x")
    os.kill(os.getpid(), signal.SIGKILL)
rundir.write_owned(sys.argv[1], "analysis", fill)
"""


def test_a_killed_writers_folder_is_removed_by_the_next_writer_only(tmp_path):
    out = tmp_path / "analysis"
    proc = subprocess.run([sys.executable, "-c", KILLED_WRITER, str(out)])
    assert proc.returncode == -9
    left = [p for p in tmp_path.iterdir() if p.name.startswith(".analysis.")]
    assert len(left) == 1 and rundir.Ownership.load(left[0]).kind == "partial"
    theirs = tmp_path / ".analysis.mine"  # the same pattern, but not drumlmp's
    theirs.mkdir()
    (theirs / "keep.txt").write_text("mine")
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(tmp_path / ".analysis.live")],
                            stdout=subprocess.PIPE, text=True)  # a writer still at work
    (tmp_path / ".analysis.live").mkdir()
    try:
        assert proc.stdout.readline().strip() == "held"
        rundir.Ownership(kind="partial").save(tmp_path / ".analysis.live")
        _owned(out, ("summary.json",), kind="analysis")
        names = sorted(p.name for p in tmp_path.iterdir())
        assert names == [".analysis.live", ".analysis.mine", "analysis"]
        assert (theirs / "keep.txt").read_text() == "mine"
    finally:
        proc.kill()
        proc.wait()


def test_state_files_are_not_written_through_links_nor_read_too_deep(tmp_path):
    target = tmp_path / "target.json"
    target.write_text("precious")
    (tmp_path / "run.json").symlink_to(target)
    with pytest.raises(DrumlmpError, match="symbolic link"):
        RunMeta(status="done").save(tmp_path)
    assert target.read_text() == "precious"
    (tmp_path / rundir.LOCK).symlink_to(target)
    with pytest.raises(DrumlmpError, match="symbolic link"):
        with rundir.hold(tmp_path):
            pass
    assert target.read_text() == "precious"
    (tmp_path / "drum.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(StateFileError, match="nested too deeply"):
        DrumInfo.load(tmp_path)


def test_the_steady_stop_record_is_typed(tmp_path):
    good = {"stopped_by": "cap (stages.equilibrate)", "step": 100, "time": 0.01,
            "max_steps": 100, "max_time": 0.01, "check_steps": 10, "align_steps": 10,
            "min_samples": 16, "regime": {"regime": "continuous"}}
    rundir.SteadyStop.write(tmp_path, good)
    assert json.loads((tmp_path / rundir.STEADY_STOP).read_text()) == good  # as written
    for change, words in (({"step": "x"}, "step = 'x' is not int"),
                          ({"step": 200}, "not within 0..max_steps"),
                          ({"regime": "calm"}, "regime = 'calm' is not an object")):
        (tmp_path / rundir.STEADY_STOP).write_text(json.dumps({**good, **change}))
        with pytest.raises(StateFileError, match=words):
            rundir.SteadyStop.load(tmp_path)


def test_a_lock_held_for_this_process_by_its_job_script_does_not_count(tmp_path):
    """A Slurm task holds the run directory's lock on a descriptor it passes down
    (DRUMLMP_LOCK_FD) and analyses the run under it: that holder is the child's own. Without
    the variable, or with it naming a descriptor of another file, the lock still counts."""
    import fcntl
    import os
    import subprocess
    import sys

    run = tmp_path / "run"
    run.mkdir()
    fd = os.open(run / rundir.LOCK, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    other_file = os.open(tmp_path / "elsewhere", os.O_WRONLY | os.O_CREAT)
    probe = "import sys; from drumlmp import rundir; print(rundir.in_progress(sys.argv[1]))"

    def child(env_fd: int | None) -> str:
        env = {k: v for k, v in os.environ.items() if k != rundir.LOCK_FD_ENV}
        if env_fd is not None:
            env[rundir.LOCK_FD_ENV] = str(env_fd)
        return subprocess.run([sys.executable, "-c", probe, str(run)], env=env, text=True,
                              capture_output=True, pass_fds=(fd, other_file)).stdout.strip()

    try:
        fcntl.flock(fd, fcntl.LOCK_EX)  # as job.sh's flock -n 9
        os.write(fd, b"pid 1 on host, Slurm job 1_0: job.sh")
        assert "Slurm job 1_0" in child(None)
        assert child(fd) == "None"
        assert "Slurm job 1_0" in child(other_file)
    finally:
        os.close(fd)
        os.close(other_file)
