"""`drumlmp submit` on a real one-node Slurm on localhost (.ci/install_slurm.sh)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from drumlmp.campaign import campaign_status, load_campaign
from drumlmp.cli import main
from drumlmp.slurm import render_job, squeue_states

from .test_campaign import write_campaign

REPO = Path(__file__).resolve().parents[1]
SLURM = """
[slurm]
ntasks = 2
time = "00:05:00"
"""


START_SLURM = "DRUMLMP_START_SLURM"  # =1: the tests may start the local Slurm (as root)


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() == "true"


def _unavailable(reason: str):
    """In CI the README promises these tests run for real: fail; elsewhere skip."""
    if in_ci():
        pytest.fail(f"CI=true but {reason}", pytrace=False)
    pytest.skip(reason)


def _node_idle() -> bool:
    proc = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    return proc.returncode == 0 and "idle" in proc.stdout


@pytest.fixture(scope="session")
def slurm_cluster():
    """A Slurm with an idle node. .ci/install_slurm.sh (which, as root, rewrites
    /etc/slurm/slurm.conf) runs only in CI (CI=true) or when DRUMLMP_START_SLURM=1 opts in:
    never on a machine whose Slurm is someone's real cluster."""
    if shutil.which("sbatch") is None or shutil.which("slurmctld") is None:
        _unavailable("Slurm is not installed (sbatch/slurmctld missing): run "
                     "bash .ci/install_slurm.sh")
    if not _node_idle():
        if not (in_ci() or os.environ.get(START_SLURM) == "1"):
            pytest.skip(f"no idle Slurm node; set {START_SLURM}=1 to let the tests start a "
                        "one-node Slurm on localhost with .ci/install_slurm.sh (rewrites "
                        "/etc/slurm/slurm.conf)")
        proc = subprocess.run(["bash", str(REPO / ".ci" / "install_slurm.sh")],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, f"Slurm installed but would not start: {proc.stderr}"
    return True


def wait_for(campaign, states, timeout=150):
    deadline = time.time() + timeout
    while time.time() < deadline:
        rows = campaign_status(campaign, squeue_states)
        finished = "running" in states or not any(r.get("slurm_state") for r in rows)
        if finished and all(r["status"] in states for r in rows):
            return rows
        time.sleep(1)
    raise AssertionError(f"timeout: {[(r['label'], r['status']) for r in rows]}")


def test_job_script_quotes_and_validates(tmp_path, capsys):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', extra="", name="q")
    path.write_text(path.read_text() + SLURM + 'partition = "debug"\nmodules = ["gcc/12"]\n'
                    "setup = [\"OMP_NUM_THREADS=1; rm -rf /\"]\n")
    campaign = load_campaign(path)
    from drumlmp.campaign import state_points

    runs = [p.run_dir.absolute() for p in state_points(campaign)]
    script = render_job(campaign.name, runs, campaign.slurm, campaign.dir / "slurm")
    assert "#SBATCH --partition=debug" in script and "module load gcc/12" in script
    assert "export OMP_NUM_THREADS='1; rm -rf /'" in script
    assert "--account" not in script and "--nodes" not in script
    bad = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="bad")
    bad.write_text(bad.read_text() + SLURM + 'partition = "debug; reboot"\n')
    assert main(["submit", str(bad), "--dry-run"]) == 2
    assert "partition" in capsys.readouterr().err
    assert not (tmp_path / "runs" / "bad").exists()


def test_sbatch_rejection_is_one_line(tmp_path, capsys, slurm_cluster):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="rej")
    path.write_text(path.read_text() + SLURM + 'partition = "nosuchpartition"\n')
    assert main(["submit", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("drumlmp: sbatch rejected the job:") and err.count("\n") == 1


@pytest.mark.lammps
@pytest.mark.slow
def test_submit_sweep_and_cancel(tmp_path, capsys, slurm_cluster):
    path = write_campaign(tmp_path, '"drum.omega" = [0.01, 0.02]\n"cohesion.A" = [0.0, 0.01]',
                          name="grid")
    path.write_text(path.read_text() + SLURM)
    started = time.time()
    assert main(["submit", str(path)]) == 0
    assert "submitted job array" in capsys.readouterr().out
    campaign = load_campaign(path)
    rows = wait_for(campaign, {"done", "failed", "stale"})
    elapsed = time.time() - started
    assert [r["status"] for r in rows] == ["done"] * 4, rows
    for r in rows:
        meta = json.loads((Path(r["dir"]) / "run.json").read_text())
        assert meta["mpi_ranks"] == 2
    try:
        import drumlmp.analysis.pipeline  # noqa: F401
    except ImportError:
        pass
    else:
        assert all(r["analysed"] for r in rows), rows
    print(f"2x2 Slurm sweep: {elapsed:.1f} s")
    assert main(["submit", str(path)]) == 0
    assert "nothing to submit" in capsys.readouterr().out

    # a job cancelled while it runs (or before it starts) is reported, not left "running"
    slow = write_campaign(tmp_path, '"drum.omega" = [0.01]', name="cancel")
    slow.write_text(slow.read_text().replace('"stages.production" = 0.5',
                                             '"stages.production" = 200.0') + SLURM)
    assert main(["submit", str(slow)]) == 0
    capsys.readouterr()
    campaign = load_campaign(slow)
    job = json.loads(next((campaign.dir).glob("*/slurm.json")).read_text())["array_job"]
    wait_for(campaign, {"running"}, timeout=60)
    time.sleep(2)
    subprocess.run(["scancel", job], check=True)
    rows = wait_for(campaign, {"stale", "lost", "failed"}, timeout=60)
    assert rows[0]["status"] in ("stale", "lost")
    assert main(["status", str(slow)]) == 0
    assert rows[0]["status"] in capsys.readouterr().out


def test_submit_without_sbatch_writes_nothing(tmp_path, capsys, monkeypatch):
    """No sbatch on PATH: submit says so in one line before it writes a run directory, a job
    script or campaign.json (--dry-run still writes the script)."""
    from drumlmp.cli import main

    empty = tmp_path / "bin"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    campaign = tmp_path / "c.toml"
    campaign.write_text('name = "c"\nbase = "mini"\n[sweep]\n"drum.omega" = [0.01]\n')
    assert main(["submit", str(campaign)]) == 2
    err = capsys.readouterr().err
    assert "sbatch not found" in err and err.count("\n") == 1
    assert not (tmp_path / "runs").exists()
