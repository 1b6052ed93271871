"""drumlmp.rundir: state-file records, the text check, is-ours, and the run-directory lock."""

from __future__ import annotations

import json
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
    run = tmp_path / "run"
    run.mkdir()
    (run / "drum.json").write_text(json.dumps(DRUM))
    assert rundir.is_ours(run)
    rundir.check_replaceable(run)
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
