"""fix gravity/rotating (the drumlmp plugin) against LAMMPS' fix gravity with equal-style
variables, the deck line it replaces:

(1) the same trajectory to the bit: gravity turning fast enough (omega = 40 /tau, 12 rad in
    the run) that a wrong phase, sign or clock would part the beds at once; after a
    reset_timestep with a time and through write_restart / read_restart (the clock is
    LAMMPS' elapsed time, as the variable keyword `time`);
(2) what it is for: LAMMPS tallies energy (hence every pair style computes energy and
    virial) on every step under the variables, and only on thermo steps under this fix;
(3) bad arguments stop with error->all messages.

The plugin is built from the package's sources (tests/test_fused_pair.build_plugin).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tests.test_fused_pair import GRAN, bed, build_plugin, fused, load_dump, own_plugin_env, run_lmp

pytestmark = pytest.mark.lammps

OMEGA = 40.0
STOCK = textwrap.dedent(
    f"""
    variable omega equal {OMEGA}
    variable gx equal sin(v_omega*time)
    variable gy equal -cos(v_omega*time)
    fix 3 grains gravity 1.0 vector v_gx v_gy 0.0"""
)
PLUGIN = f"\nfix 3 grains gravity/rotating 1.0 {OMEGA}"
FIXED = "fix 3 grains gravity 1.0 vector 0.3 0.0 -1.0"


@pytest.fixture(scope="module")
def so(tmp_path_factory) -> Path:
    return build_plugin(tmp_path_factory.mktemp("gravity_src"))


def turning(so: Path, pair: str, gravity: str, steps: str, dump: str,
            restart_in: str | None = None) -> str:
    deck = bed(so, pair, steps, dump, restart_in=restart_in)
    assert FIXED in deck
    return deck.replace(FIXED, gravity)


@pytest.mark.parametrize("pair", ["dry", "cohesive"])
def test_same_trajectory_as_fix_gravity_with_variables(so, tmp_path, pair):
    pair_text = GRAN if pair == "dry" else fused(0.1, 0.05)
    steps = "run 500\nreset_timestep 0 time 1.5\nrun 1500"
    for name, gravity in (("stock", STOCK), ("plugin", PLUGIN)):
        run_lmp(turning(so, pair_text, gravity, steps + "\nrun 1500", f"{name}.dump"),
                tmp_path, name)  # fmt: skip
        run_lmp(turning(so, pair_text, gravity, steps + "\nwrite_restart r.restart",
                        f"{name}.half.dump"), tmp_path, f"{name}_half")  # fmt: skip
        # the restarted deck defines gravity again (a fix is not in the restart file)
        run_lmp(turning(so, "", gravity, "run 1500", f"{name}.rest.dump",
                        restart_in="r.restart"), tmp_path, f"{name}_rest")  # fmt: skip
    stock, plug = load_dump(tmp_path / "stock.dump"), load_dump(tmp_path / "plugin.dump")
    assert np.array_equal(stock, plug)
    assert np.array_equal(load_dump(tmp_path / "stock.rest.dump"),
                          load_dump(tmp_path / "plugin.rest.dump"))  # fmt: skip
    # gravity did turn the bed: it differs from one under fixed gravity
    run_lmp(bed(so, pair_text, steps + "\nrun 1500", "fixed.dump"), tmp_path, "fixed")
    assert np.abs(load_dump(tmp_path / "fixed.dump")[:, 1:4] - plug[:, 1:4]).max() > 0.1


# a fix external callback on every step asks for the potential energy; LAMMPS refuses it
# ("Energy was not tallied on needed timestep") on a step where it was not tallied
TALLY = """
import sys
from lammps import lammps, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR
so, gravity = sys.argv[1], sys.argv[2]
lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
lmp.commands_string(f'''
plugin load {so}
units lj
atom_style sphere
region box block -3 3 -3 3 -3 3
create_box 1 box
create_atoms 1 random 20 123 box
pair_style gran/hooke/history/gauss 2000 NULL 50 NULL 0.5 0
pair_coeff * * 0.1 0.01
comm_modify vel yes
fix 1 all nve/sphere
variable gx equal sin(0.3*time)
variable gy equal -cos(0.3*time)
{gravity}
fix ext all external pf/callback 1 1
thermo 50
''')
tallied = []
def ask(caller, step, nlocal, tag, x, f):
    try:
        value = lmp.extract_compute("thermo_pe", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
    except Exception:
        value = None
    tallied.append(value is not None)
lmp.set_fix_external_callback("ext", ask, None)
lmp.command("run 200")
print(len(tallied), sum(tallied))
"""


@pytest.mark.parametrize("gravity, expected", [
    ("fix 3 all gravity 1.0 vector v_gx v_gy 0.0", 201),   # every step
    ("fix 3 all gravity/rotating 1.0 0.3", 5),             # steps 0, 50, 100, 150, 200
    ("fix 3 all gravity 1.0 vector 0.0 -1.0 0.0", 5),      # as constant gravity
])  # fmt: skip
def test_energy_is_tallied_only_when_output_needs_it(so, tmp_path, gravity, expected):
    script = tmp_path / "tally.py"
    script.write_text(TALLY)
    res = subprocess.run([sys.executable, str(script), str(so), gravity], capture_output=True,
                         text=True, env=own_plugin_env(tmp_path), timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    steps, tallied = (int(v) for v in res.stdout.split()[-2:])
    assert (steps, tallied) == (201, expected)


@pytest.mark.parametrize("line, message", [
    ("fix 3 grains gravity/rotating 1.0", "fix ID group gravity/rotating g omega"),
    ("fix 3 grains gravity/rotating 1.0 0.1 0.0", "fix ID group gravity/rotating g omega"),
    ("fix 3 grains gravity/rotating one 0.1", "Expected floating point parameter"),
    ("fix 3 grains gravity/rotating 1.0 1e999", "out of range"),
])  # fmt: skip
def test_bad_arguments(so, tmp_path, line, message):
    rc, out = run_lmp(turning(so, GRAN, "\n" + line, "run 10", "x.dump"), tmp_path, "bad",
                      check=False)  # fmt: skip
    assert rc != 0
    assert "ERROR" in out and message in out, out[-2000:]
