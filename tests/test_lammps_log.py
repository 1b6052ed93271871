"""drumlmp.lammps_log, the one reader of LAMMPS logs: loop lines, the timing breakdown, thermo
rows (through the wheel's lammps.formats.LogFile); no other module parses a log."""

from __future__ import annotations

from pathlib import Path

import pytest

from drumlmp import lammps_log

pytestmark = pytest.mark.unit

# two runs of a drumlmp deck as LAMMPS 2025.7 logs them (the first with its breakdown)
LOG = """\
Per MPI rank memory allocation (min/avg/max) = 10.72 | 10.72 | 10.72 Mbytes
   Step          Time         Atoms        KinEng         c_rke          PotEng
         0   0                    426   0              0              0
      5000   0.5                  426   33.170174      0.068377041    0
Loop time of 0.429493 on 1 procs for 5000 steps with 426 atoms

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.16053    | 0.16053    | 0.16053    |   0.0 | 37.38
Neigh   | 0.0013184  | 0.0013184  | 0.0013184  |   0.0 |  0.31
Other   |            | 0.03613    |            |       |  8.41

Ave neighs/atom = 1.7112676
unfix           gravity
   Step          Time         Atoms        KinEng         c_rke          PotEng
      5000   0.5                  426   33.170174      0.068377041    0
      7500   0.75                 426   40.5           0.07           0
Loop time of 0.285833 on 2 procs for 2500 steps with 426 atoms

Pair    | 0.1        | 0.1        | 0.1        |   0.0 | 37.38
"""


def test_loop_lines_are_read_in_order_and_unpack_as_tuples(tmp_path: Path):
    path = tmp_path / "log.lammps"
    path.write_text(LOG)
    first, second = lammps_log.read_loops(path)
    assert first == lammps_log.Loop(0.429493, 1, 5000, 426)
    seconds, procs, steps, atoms = second
    assert (seconds, procs, steps, atoms) == (0.285833, 2, 2500, 426)
    assert second.atom_steps_per_second == 2500 * 426 / 0.285833
    assert lammps_log.loops("no run here\n") == []


def test_the_breakdown_is_the_last_runs():
    assert lammps_log.breakdown(LOG) == {"loop": 0.285833, "Pair": 0.1}
    first_run = LOG.split("unfix")[0]
    assert lammps_log.breakdown(first_run) == {"loop": 0.429493, "Pair": 0.16053,
                                               "Neigh": 0.0013184, "neighs_per_atom": 1.7112676}


def test_thermo_rows_come_from_the_wheels_reader(tmp_path: Path):
    path = tmp_path / "log.lammps"
    path.write_text(LOG)
    runs = lammps_log.thermo_runs(path)
    assert [run["Step"] for run in runs] == [[0.0, 5000.0], [5000.0, 7500.0]]
    assert runs[-1]["KinEng"] == [33.170174, 40.5]


def test_a_growing_log_sees_the_end_of_a_run():
    assert lammps_log.is_loop_line("Loop time of 0.28 on 2 procs for 2500 steps with 426 atoms")
    assert not lammps_log.is_loop_line("   Step   Time")


def test_no_other_package_module_parses_loop_lines():
    package = Path(lammps_log.__file__).parent
    others = [p.relative_to(package).as_posix() for p in sorted(package.rglob("*.py"))
              if p.name != "lammps_log.py" and "Loop time" in p.read_text(encoding="utf-8")]
    assert others == [], f"read logs with drumlmp.lammps_log, not in {others}"
