"""Fused pair style gran/hooke/history/gauss against LAMMPS' own styles.

(1) A = 0: bit-for-bit the trajectory of gran/hooke/history (frozen floor grains, a restart
    through write_restart/read_restart in the middle);
(2) A > 0: the trajectory of hybrid/overlay gran/hooke/history + gauss/cohesion to 1e-9;
(3) single() (compute pair/local): contact + cohesion force and the cohesive energy;
(4) 2 MPI ranks against 1;
(5) bad arguments stop with error->all messages;
(6) the kernel's AVX2 clone gives the bits of a build without clones;
(7) equal radii (rc one number, not stored): the bits of the stored-rc path, and radii
    changed during a run (fix adapt) still follow hybrid/overlay.

The plugin is built here from the package's sources into a temporary folder (the same CMake
arguments as drumlmp.plugin) and loaded with `plugin load`, so the test does not depend on
what the auto-loaded copy contains.  Simulation units: m = d = g = 1.
"""

from __future__ import annotations

import math
import platform
import re
import shutil
import subprocess
import textwrap
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from drumlmp import plugin
from drumlmp.lammps_env import child_env, lmp_path, mpirun_path

pytestmark = pytest.mark.lammps

KN, KT, GN, GT, MU = 200000.0, 57142.857, 50.0, 0.0, 0.5
GRAN_ARGS = f"{KN} {KT} {GN} {GT} {MU} 0"
A, SIG = 0.1, 0.01


def build_plugin(src: Path, cxx_flags: str = "", *cmake_options: str) -> Path:
    """Build gausscohesionplugin.so from the package sources into src (extra CXX flags and
    CMake options)."""
    pkg = resources.files("drumlmp.pair_styles")
    for entry in pkg.iterdir():
        if entry.name.endswith((".cpp", ".h")) or entry.name == "CMakeLists.txt":
            (src / entry.name).write_bytes(entry.read_bytes())
    assert (src / "pair_gran_hooke_history_gauss.cpp").is_file()
    build = src / "build"
    cmake = plugin.find_cmake()
    cfg = [
        cmake, "-S", str(src), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
        f"-DCMAKE_CXX_COMPILER={plugin.find_compiler()}",
        f"-DLAMMPS_INCLUDE_DIR={plugin.lammps_include_dir()}",
        f"-DMPI_INCLUDE_DIR={plugin.mpi_include_dir()}",
        f"-DDRUMLMP_LAMMPS_VERSION={plugin.lammps_version_string()}",
        f"-DCMAKE_CXX_FLAGS={cxx_flags}", *cmake_options,
    ]  # fmt: skip
    for cmd in (cfg, [cmake, "--build", str(build), "-j", "2"]):
        res = subprocess.run(cmd, capture_output=True, text=True)
        assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    so = build / "gausscohesionplugin.so"
    assert so.is_file()
    return so


@pytest.fixture(scope="module")
def fused_so(tmp_path_factory) -> Path:
    """gausscohesionplugin.so with the fused style, built from the package sources."""
    return build_plugin(tmp_path_factory.mktemp("fused_src"))


@pytest.fixture(scope="module")
def small_batch_so(tmp_path_factory) -> Path:
    """The same with the well's batch cut at 5 pairs: batches end inside every neighbour list,
    and lists longer than a batch make it grow."""
    return build_plugin(tmp_path_factory.mktemp("fused_small_batch"), "-DDRUMLMP_WELL_CHUNK=5")


@pytest.fixture(scope="module")
def no_clones_so(tmp_path_factory) -> Path:
    """The same with the well's kernel built once, for baseline x86-64 (no AVX2 clone)."""
    return build_plugin(tmp_path_factory.mktemp("fused_no_clones"), "",
                        "-DDRUMLMP_KERNEL_CLONES=OFF")  # fmt: skip


def kernel_clones(so: Path) -> set[str]:
    """The target clones of the well's kernels that a built plugin holds (symbol names)."""
    names = re.findall(rb"GaussWellKernel\w+\.(avx2|default)\b", so.read_bytes())
    return {n.decode() for n in names}


def clone_instructions(so: Path) -> dict[str, list[str]]:
    """The disassembled instructions of each clone of the well's kernels (objdump)."""
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", str(so)],
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    clones: dict[str, list[str]] = {}
    current = None
    for line in out.splitlines():
        head = re.match(r"^[0-9a-f]+ <GaussWellKernel::\w+\(.*\) \[clone \.(\w+)\]>:$", line)
        if head:
            current = clones.setdefault(head.group(1), [])
        elif not line.strip():
            current = None
        elif current is not None:
            current.append(line)
    return clones


def cpu_has_avx2() -> bool:
    cpuinfo = Path("/proc/cpuinfo")
    return cpuinfo.is_file() and " avx2" in cpuinfo.read_text()


def own_plugin_env(workdir: Path) -> dict[str, str]:
    """child_env() with no plugin to auto-load.  The wheel's lmp loads every plugin of the
    drumlmp cache at start, and LAMMPS then ignores a `plugin load` of styles it already
    has ("Ignoring load of pair style ..."): the deck would run the cached build, not the
    one under test.  A plugin folder that does not exist leaves `plugin load` the only one;
    LAMMPS_PLUGIN_PATH goes too, since `import lammps` in this process has put the cache on
    it, and lmp would add the inherited path to its own."""
    env = dict(child_env(), DRUMLMP_PLUGIN_DIR=str(workdir / "no-plugins"))
    env.pop("LAMMPS_PLUGIN_PATH", None)
    return env


def run_lmp(deck: str, workdir: Path, name: str, np_: int = 1, check: bool = True):
    """Run `lmp -in` (optionally under mpirun) with the plugin the deck loads and no other;
    return (returncode, screen output)."""
    inp = workdir / f"in.{name}"
    inp.write_text(textwrap.dedent(deck))
    cmd = [str(lmp_path()), "-in", str(inp), "-log", str(workdir / f"log.{name}")]
    if np_ > 1:
        cmd = [str(mpirun_path()), "-np", str(np_)] + cmd
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True,
                         env=own_plugin_env(workdir), timeout=120)  # fmt: skip
    out = res.stdout + res.stderr
    assert "Ignoring load" not in out, "a cached plugin shadows the one under test"
    if check:
        assert res.returncode == 0, out[-3000:]
    return res.returncode, out


def empty_box(so: Path) -> str:
    """The start of a deck: the plugin, a 4 d box of one atom type, no atoms yet."""
    return textwrap.dedent(
        f"""
        plugin load {so}
        units lj
        atom_style sphere
        region box block -2 2 -2 2 -2 2
        create_box 1 box
        """
    )


def load_dump(path: Path) -> np.ndarray:
    """id x y z vx vy vz wx wy wz, sorted by id."""
    data = np.loadtxt(path, skiprows=9)
    return data[np.argsort(data[:, 0])]


def bed(so: Path, pair: str, steps: str, dump: str, restart_in: str | None = None,
        newton: str = "on", small: float = 0.9, extra: str = "") -> str:
    """A small settling bed: 150 mobile grains (100 of diameter ``small``, 50 of 1) thrown onto
    a frozen floor; ``extra``: commands after the diameters are set."""
    head = f"plugin load {so}\n"
    if restart_in:
        head += f"read_restart {restart_in}\n"
    else:
        head += textwrap.dedent(
            """
            units lj
            atom_style sphere
            boundary p p f
            newton {newton}
            region box block 0 7 0 7 -0.5 12
            create_box 2 box
            lattice sc 1.0
            region floor block 0 7 0 7 -0.1 0.1
            create_atoms 2 region floor
            region fill block 0.5 6.5 0.5 6.5 1.2 5.0
            create_atoms 1 random 150 4711 fill overlap 1.0 maxtry 200
            set type 1 diameter 1.0
            group small id <= 100
            set group small diameter {small}
            set type 2 diameter 1.0
            {extra}
            group wall type 2
            group grains type 1
            velocity grains create 2.0 12345 loop geom
            """
        ).format(newton=newton, small=small, extra=extra)
        head += pair + "\n"
    return head + textwrap.dedent(
        f"""
        comm_modify vel yes
        neighbor 0.1 bin
        neigh_modify delay 0 every 1 check yes exclude group wall wall
        timestep 0.0001
        fix 1 wall freeze
        fix 2 grains nve/sphere
        fix 3 grains gravity 1.0 vector 0.3 0.0 -1.0
        thermo 500
        {steps}
        write_dump all custom {dump} id x y z vx vy vz omegax omegay omegaz &
          modify sort id format float %.17g
        """
    )


def fused(a11: float, a12: float, args: str = GRAN_ARGS) -> str:
    return (
        f"pair_style gran/hooke/history/gauss {args}\n"
        f"pair_coeff 1 1 {a11} {SIG}\npair_coeff 1 2 {a12} {SIG}\npair_coeff 2 2 0.0 {SIG}"
    )


def hybrid(a11: float, a12: float, args: str = GRAN_ARGS) -> str:
    return (
        f"pair_style hybrid/overlay gran/hooke/history {args} gauss/cohesion 3\n"
        "pair_coeff * * gran/hooke/history\n"
        f"pair_coeff 1 1 gauss/cohesion {a11} {SIG}\npair_coeff 1 2 gauss/cohesion {a12} {SIG}\n"
        f"pair_coeff 2 2 gauss/cohesion 0.0 {SIG}"
    )


GRAN = f"pair_style gran/hooke/history {GRAN_ARGS}\npair_coeff * *"


@pytest.mark.parametrize("newton", ["on", "off"])
def test_a0_is_gran_hooke_history_bitwise_with_restart(fused_so, tmp_path, newton):
    """A = 0: same trajectory as gran/hooke/history, bit for bit, across a restart."""
    res = {}
    for name, pair in (("gran", GRAN), ("fused", fused(0.0, 0.0))):
        run_lmp(bed(fused_so, pair, "run 1500\nwrite_restart half.restart\nrun 1500",
                    f"{name}.cont.dump", newton=newton), tmp_path, f"{name}_cont")  # fmt: skip
        run_lmp(bed(fused_so, pair, "run 1500\nwrite_restart r.restart", f"{name}.h.dump",
                    newton=newton), tmp_path, f"{name}_half")  # fmt: skip
        shutil.move(tmp_path / "r.restart", tmp_path / f"{name}.restart")
        run_lmp(bed(fused_so, "", "run 1500", f"{name}.rest.dump",
                    restart_in=f"{name}.restart"), tmp_path, f"{name}_rest")  # fmt: skip
        res[name] = {k: load_dump(tmp_path / f"{name}.{k}.dump") for k in ("cont", "rest")}
    g, f = res["gran"], res["fused"]
    # the grains did move and touch (a settling bed, not a frozen one)
    moved = np.abs(g["cont"][:, 1:4] - load_dump(tmp_path / "gran.h.dump")[:, 1:4]).max()
    assert moved > 0.05
    assert np.array_equal(g["cont"], f["cont"])  # uninterrupted runs: identical
    assert np.array_equal(g["rest"], f["rest"])  # through write_restart / read_restart
    # and the restart carried the shear history (else the runs would part)
    assert np.abs(f["rest"][:, 1:4] - f["cont"][:, 1:4]).max() <= 1e-10


def test_cohesive_restart_keeps_the_well(fused_so, tmp_path):
    """A > 0 (and A11 != A12) across write_restart / read_restart with no pair_style or
    pair_coeff after it: the restarted run follows the uninterrupted one, so the coefficients
    (and the shear history) came back from the restart file; a restart that lost A would
    follow the cohesionless bed instead."""
    pair = fused(A, 0.5 * A)
    run_lmp(bed(fused_so, pair, "run 1500\nrun 1500", "cont.dump"), tmp_path, "cont")
    run_lmp(bed(fused_so, pair, "run 1500\nwrite_restart r.restart", "half.dump"), tmp_path,
            "half")
    run_lmp(bed(fused_so, "", "run 1500", "rest.dump", restart_in="r.restart"), tmp_path, "rest")
    run_lmp(bed(fused_so, GRAN, "run 3000", "dry.dump"), tmp_path, "dry")
    cont, rest, dry = (load_dump(tmp_path / f"{k}.dump") for k in ("cont", "rest", "dry"))
    assert np.abs(rest[:, 1:4] - cont[:, 1:4]).max() <= 1e-10  # as at A = 0 above
    assert np.abs(dry[:, 1:4] - cont[:, 1:4]).max() > 1e-4  # the well changed the bed


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("a12", [A, 0.5 * A], ids=["one_well", "two_wells"])
def test_cohesive_matches_hybrid_overlay(fused_so, tmp_path, newton, a12):
    """A > 0: hybrid/overlay gran/hooke/history + gauss/cohesion, to <= 1e-9 in 2000 steps;
    with one well for grain-grain and grain-floor pairs (the batch keeps the separations
    alone, the constants are scalars) and with two (the batch keeps each pair's constants)."""
    for name, pair in (("hyb", hybrid(A, a12)), ("fused", fused(A, a12))):
        run_lmp(bed(fused_so, pair, "run 2000", f"{name}.dump", newton=newton), tmp_path, name)
    h = load_dump(tmp_path / "hyb.dump")
    f = load_dump(tmp_path / "fused.dump")
    assert np.abs(h[:, 1:4] - f[:, 1:4]).max() <= 1e-9
    vmax = np.abs(h[:, 4:7]).max()
    assert np.abs(h[:, 4:] - f[:, 4:]).max() <= 1e-7 * max(vmax, 1.0)
    # cohesion did something: the cohesionless bed differs
    run_lmp(bed(fused_so, GRAN, "run 2000", "gran.dump", newton=newton), tmp_path, "gran")
    assert np.abs(load_dump(tmp_path / "gran.dump")[:, 1:4] - f[:, 1:4]).max() > 1e-4


def test_one_well_path_is_the_per_pair_path_bitwise(fused_so, tmp_path):
    """The batch of a style whose cohesive type pairs share one well keeps six numbers per
    pair; a second well anywhere (here floor-floor, whose pairs the list excludes, so the
    physics is the same) makes it keep each pair's constants.  Both must give the same bits."""
    one = fused(A, A)
    two = one.replace(f"pair_coeff 2 2 0.0 {SIG}", f"pair_coeff 2 2 {0.5 * A} {SIG}")
    assert one != two
    for name, pair in (("one", one), ("two", two)):
        run_lmp(bed(fused_so, pair, "run 2000", f"{name}.dump"), tmp_path, name)
    assert np.array_equal(load_dump(tmp_path / "one.dump"), load_dump(tmp_path / "two.dump"))


# one atom of another size, frozen, far above the bed: no pair of the bed changes, but the
# radii are no longer all equal
ODD_ATOM = (
    "create_atoms 2 single 3.5 3.5 11.5\n"
    "region far block 3 4 3 4 11 12\ngroup far region far\nset group far diameter 0.8"
)


def test_equal_radii_path_is_the_stored_rc_path_bitwise(fused_so, tmp_path):
    """All radii equal (the paper's monodisperse drum): the batch keeps no rc, the kernel
    takes rc = 2 r - sigma as one number.  The same bed with one odd-sized atom far away
    (which touches nothing) takes the stored-rc path: the same bits; and both follow
    hybrid/overlay to 1e-9."""
    pair = fused(A, A)
    for name, extra in (("equal", ""), ("odd", ODD_ATOM)):
        run_lmp(bed(fused_so, pair, "run 2000", f"{name}.dump", small=1.0, extra=extra),
                tmp_path, name)  # fmt: skip
    run_lmp(bed(fused_so, hybrid(A, A), "run 2000", "hyb.dump", small=1.0), tmp_path, "hyb")
    equal, odd, hyb = (load_dump(tmp_path / f"{k}.dump") for k in ("equal", "odd", "hyb"))
    assert len(odd) == len(equal) + 1
    assert np.array_equal(equal, odd[:-1])
    assert np.abs(hyb[:, 1:4] - equal[:, 1:4]).max() <= 1e-9
    run_lmp(bed(fused_so, GRAN, "run 2000", "gran.dump", small=1.0), tmp_path, "gran")
    assert np.abs(load_dump(tmp_path / "gran.dump")[:, 1:4] - equal[:, 1:4]).max() > 1e-4


@pytest.mark.parametrize("newton", ["on", "off"])
def test_radii_changed_between_list_builds(fused_so, tmp_path, newton):
    """fix adapt shrinks the grains (not the floor) on every step, between neighbour-list
    builds, so the radii part at once: the style scans the radii on every step and takes each
    pair's rc from then on, so the trajectory follows hybrid/overlay (which reads the radii
    on every step) to 1e-9, as with radii that never change.  (With the scan's answer fixed
    to "equal" this fails.)"""
    adapt = ("variable dia equal 1.0-0.1*elapsed/2000\n"
             "fix shrink grains adapt 1 atom diameter v_dia reset no\nrun 2000")  # fmt: skip
    for name, pair in (("hyb", hybrid(A, A)), ("fused", fused(A, A)), ("fixed", fused(A, A))):
        deck = bed(fused_so, pair, "run 2000" if name == "fixed" else adapt, f"{name}.dump",
                   newton=newton, small=1.0)  # fmt: skip
        # radii that change during a run need the dynamic sphere style
        run_lmp(deck.replace("atom_style sphere\n", "atom_style sphere 1\n"), tmp_path, name)
    h, f, fixed = (load_dump(tmp_path / f"{k}.dump") for k in ("hyb", "fused", "fixed"))
    assert np.abs(h[:, 1:4] - f[:, 1:4]).max() <= 1e-9
    assert np.abs(fixed[:, 1:4] - f[:, 1:4]).max() > 1e-4  # the shrinking did change the bed


@pytest.mark.skipif(platform.machine() != "x86_64", reason="the clones are for x86-64")
def test_avx2_clone_gives_the_baseline_bits(fused_so, no_clones_so, tmp_path):
    """The well's kernel carries an AVX2 clone that the loader picks on a CPU with AVX2; it
    has no FMA, so every operation rounds as in the baseline build: the same trajectory bit
    for bit, with one well and with two (both kernels)."""
    assert kernel_clones(fused_so) == {"avx2", "default"}
    assert kernel_clones(no_clones_so) == set()
    if shutil.which("objdump"):
        # the clone a CPU without AVX2 runs holds no 256-bit instruction; the other does
        code = clone_instructions(fused_so)
        assert {"default", "avx2"} <= set(code), f"objdump shows the clones {sorted(code)}"
        assert code["default"] and not any("ymm" in ins for ins in code["default"])
        assert any("ymm" in ins for ins in code["avx2"])
        assert not any("vfmadd" in ins or "vfnmadd" in ins for ins in code["avx2"])
    if not cpu_has_avx2():
        pytest.skip("this CPU has no AVX2: the loader picks the baseline clone")
    one = fused(A, A)
    two = one.replace(f"pair_coeff 2 2 0.0 {SIG}", f"pair_coeff 2 2 {0.5 * A} {SIG}")
    for wells, pair in (("one", one), ("two", two)):
        for label, so in (("clones", fused_so), ("baseline", no_clones_so)):
            run_lmp(bed(so, pair, "run 2000",
                        f"{wells}_{label}.dump"), tmp_path, f"{wells}_{label}")  # fmt: skip
        assert np.array_equal(load_dump(tmp_path / f"{wells}_clones.dump"),
                              load_dump(tmp_path / f"{wells}_baseline.dump"))  # fmt: skip
    # and the well acted: the cohesive trajectory is not the cohesionless one
    run_lmp(bed(fused_so, GRAN, "run 2000", "gran.dump"), tmp_path, "gran")
    assert np.abs(load_dump(tmp_path / "gran.dump")[:, 1:4]
                  - load_dump(tmp_path / "one_clones.dump")[:, 1:4]).max() > 1e-4  # fmt: skip


def test_short_cutoff_matches_hybrid_overlay(fused_so, tmp_path):
    """cutoff_extra 0.5 < 1: the well ends inside contact (at ri + rj - sigma/2), so touching
    pairs closer than that have the well and the others not; both styles cut it there."""
    fused_short = fused(A, A, f"{GRAN_ARGS} cutoff_extra 0.5")
    hybrid_short = hybrid(A, A).replace("gauss/cohesion 3", "gauss/cohesion 0.5")
    for name, pair in (("hyb", hybrid_short), ("fused", fused_short), ("full", fused(A, A))):
        run_lmp(bed(fused_so, pair, "run 2000", f"{name}.dump"), tmp_path, name)
    h, f, full = (load_dump(tmp_path / f"{k}.dump") for k in ("hyb", "fused", "full"))
    assert np.abs(h[:, 1:4] - f[:, 1:4]).max() <= 1e-9
    assert np.abs(full[:, 1:4] - f[:, 1:4]).max() > 1e-6  # the shorter well did differ


ENERGY_VIRIAL = """
compute pe all pe pair
compute press all pressure NULL virial
compute peatom all pe/atom pair
compute satom all stress/atom NULL pair
compute sums all reduce sum c_peatom c_satom[1] c_satom[2] c_satom[3] c_satom[4] c_satom[5] &
  c_satom[6]
thermo_style custom step c_pe c_press[1] c_press[2] c_press[3] c_press[4] c_press[5] &
  c_press[6] c_sums[1] c_sums[2] c_sums[3] c_sums[4] c_sums[5] c_sums[6] c_sums[7]
thermo_modify format float %.17g norm no
"""


def thermo_rows(log: str) -> list[list[float]]:
    """Every thermo row (step first) of a LAMMPS log."""
    rows, inside = [], False
    for line in log.splitlines():
        parts = line.split()
        if parts[:1] == ["Step"]:
            inside = True
        elif inside and parts and parts[0].isdigit():
            rows.append([float(v) for v in parts])
        else:
            inside = False
    return rows


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("which", ["default", "small_batch"])
@pytest.mark.parametrize("wells", ["one", "two"])
def test_cohesive_energy_and_virial_match_hybrid(fused_so, small_batch_so, tmp_path, newton,
                                                 which, wells):  # fmt: skip
    """The well's energy and virial, global and per atom: the fused style (which sums the
    well of its batches itself) against hybrid/overlay gran/hooke/history + gauss/cohesion
    (LAMMPS' ev_tally on every pair) on the same positions, to 1e-12 relative.  1728 grains
    of two sizes on a jittered lattice of spacing 0.995 d: about 5000 pairs inside the well,
    touching or not, so the default batch (1024) ends several times and the 5-pair one in
    every neighbour list.  A deck that turns gravity through variables (stock fix gravity)
    makes LAMMPS ask for energy and virial on every step, so this path can run on every step.
    With two wells the small grains are a second type, with A/2 to the large ones (and none
    among themselves), so the batch keeps each pair's constants."""
    so = fused_so if which == "default" else small_batch_so
    # kt = 0: no tangential force, whose history a switch of pair style would drop
    frictionless = f"{KN} 0 {GN} 0 {MU} 0"
    a12 = A if wells == "one" else 0.5 * A
    deck = textwrap.dedent(
        f"""
        plugin load {so}
        units lj
        atom_style sphere
        newton {newton}
        lattice sc 1.0
        region box block 0 11.94 0 11.94 0 11.94
        create_box 1 box
        lattice sc 0.995
        create_atoms 1 box
        set type 1 diameter 1.0
        group small id <= 600
        set group small diameter 0.99
        displace_atoms all random 0.01 0.01 0.01 4242 units box
        comm_modify vel yes
        neighbor 0.1 bin
        """
    ) + ENERGY_VIRIAL + (f"{fused(A, a12, frictionless)}\nrun 0\n"
                          f"{hybrid(A, a12, frictionless)}\nrun 0\n")  # fmt: skip
    if wells == "one":
        deck = deck.replace("pair_coeff 1 2 ", "#").replace("pair_coeff 2 2 ", "#")
    else:
        small = "set group small diameter 0.99"
        deck = deck.replace("create_box 1 box", "create_box 2 box").replace(
            small, f"{small}\nset group small type 2")
    run_lmp(deck, tmp_path, "ev")
    rows = thermo_rows((tmp_path / "log.ev").read_text())
    fused_row, hyb_row = np.array(rows[-2][1:]), np.array(rows[-1][1:])
    assert fused_row[0] < -1000 * A  # thousands of pairs inside the well (measured -130)
    scale = np.abs(hyb_row).max()
    assert np.all(np.abs(fused_row - hyb_row) <= 1e-12 * scale), (fused_row, hyb_row)
    assert fused_row[7] == pytest.approx(fused_row[0], rel=1e-12)  # per-atom sum = global


def test_dampflag_1_applies_gamma_t_as_gran_hooke_history_does(fused_so, tmp_path):
    """dampflag 1 with gamma_t = 20: A = 0 is still gran/hooke/history bit for bit, A > 0 still
    the hybrid overlay to 1e-9, and the tangential damping changed the bed (dampflag 0 zeroes
    gamma_t in both styles)."""
    damped = f"{KN} {KT} {GN} 20.0 {MU} 1"
    ignored = f"{KN} {KT} {GN} 20.0 {MU} 0"  # gamma_t given, dampflag 0: gamma_t = 0
    decks = {
        "gran": f"pair_style gran/hooke/history {damped}\npair_coeff * *",
        "fused0": fused(0.0, 0.0, damped),
        "gran_ignored": f"pair_style gran/hooke/history {ignored}\npair_coeff * *",
        "fused0_ignored": fused(0.0, 0.0, ignored),
        "plain": GRAN,
        "hyb": hybrid(A, A, damped),
        "fusedA": fused(A, A, damped),
    }
    out = {}
    for name, pair in decks.items():
        run_lmp(bed(fused_so, pair, "run 2000", f"{name}.dump"), tmp_path, name)
        out[name] = load_dump(tmp_path / f"{name}.dump")
    assert np.array_equal(out["gran"], out["fused0"])
    assert np.array_equal(out["gran_ignored"], out["plain"])
    assert np.array_equal(out["fused0_ignored"], out["plain"])
    assert np.abs(out["hyb"][:, 1:4] - out["fusedA"][:, 1:4]).max() <= 1e-9
    # gamma_t acted: the damped bed parts from the undamped one (measured 0.03 d in 2000 steps;
    # a lost gamma_t gives exactly 0)
    assert np.abs(out["gran"][:, 1:4] - out["plain"][:, 1:4]).max() > 1e-3


@pytest.mark.parametrize("sep", [0.999, 0.9995, 1.004, 1.012, 1.025])
@pytest.mark.parametrize("shift", ["no", "yes"])
@pytest.mark.parametrize("tally", ["global", "atom"])
def test_single_gives_contact_plus_cohesion(fused_so, tmp_path, sep, shift, tally):
    """compute pair/local (single()) and compute pe / the atom forces agree with the closed form;
    with pair_modify shift yes the energy is U(r) - U(rc + 3 sigma) inside the cut, 0 beyond.
    The batch sums the energy itself unless per-atom energy is asked for (tally = atom: then
    through LAMMPS' ev_tally), so both ways are checked."""
    per_atom = ("compute pea all pe/atom pair\ncompute spe all reduce sum c_pea\n"
                if tally == "atom" else "")  # fmt: skip
    deck = textwrap.dedent(
        f"""
        plugin load {fused_so}
        units lj
        atom_style sphere
        atom_modify map array
        comm_modify vel yes
        region box block -5 5 -5 5 -5 5
        create_box 1 box
        create_atoms 1 single 0 0 0
        create_atoms 1 single {sep} 0 0
        set type 1 diameter 1.0
        set type 1 mass 1.0
        pair_style gran/hooke/history/gauss {GRAN_ARGS}
        pair_coeff 1 1 {A} {SIG}
        pair_modify shift {shift}
        neighbor 0.1 bin
        compute pl all pair/local dist eng force
        compute sum all reduce sum c_pl[2] c_pl[3] inputs local
        compute pe all pe pair
        {{per_atom}}variable fx1 equal fx[1]
        thermo_style custom step c_sum[1] c_sum[2] c_pe v_fx1{{spe}}
        thermo_modify norm no format float %.17g
        run 0
        """
    ).replace("{per_atom}", per_atom).replace("{spe}", " c_spe" if per_atom else "")
    _, out = run_lmp(deck, tmp_path, "single")
    lines = out.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.split()[:1] == ["Step"])
    _, eng_single, f_single, pe, fx1, *spe = (float(v) for v in lines[i + 1].split())
    r, radsum = sep, 1.0
    rc = radsum - SIG
    inside = r < rc + 3 * SIG
    g = math.exp(-(((r - rc) / SIG) ** 2)) if inside else 0.0
    u = -A * g
    if shift == "yes" and inside:
        u += A * math.exp(-9.0)  # minus U at the cut, rc + 3 sigma
    if tally == "atom":
        assert spe[0] == pytest.approx(u, rel=1e-12, abs=1e-300)
    f_coh = -2 * A * (r - rc) / SIG**2 * g  # radial force on atom 1 along (x1 - x2) / r
    f_contact = KN * (radsum - r) if r < radsum else 0.0  # at rest: no damping, no shear
    f_tot = f_contact + f_coh
    assert eng_single == pytest.approx(u, rel=1e-12, abs=1e-300)
    assert pe == pytest.approx(u, rel=1e-12, abs=1e-300)
    # pair/local force = fforce * r (signed: > 0 repulsive)
    assert f_single == pytest.approx(f_tot, rel=1e-10, abs=1e-12)
    # atom 1 sits at x = 0, atom 2 at x = sep: a repulsive force pushes atom 1 to -x
    assert fx1 == pytest.approx(-f_tot, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("mix", ["geometric", "arithmetic"])
@pytest.mark.parametrize("style", ["gauss/cohesion", "gran/hooke/history/gauss"])
def test_unequal_types_mix_the_well(fused_so, tmp_path, style, mix):
    """Types 1 and 2 with their own A, sigma and cutoff_extra and no 1-2 coefficients: the 1-2
    pair gets A12 = sqrt(A1 A2) and sigma12 = sqrt(s1 s2) (geometric) or (s1 + s2)/2
    (arithmetic), as LAMMPS mixes epsilon and sigma, and the larger cutoff_extra (4 here)."""
    a1, s1, a2, s2 = 0.1, 0.01, 0.4, 0.02
    a12 = math.sqrt(a1 * a2)
    s12 = math.sqrt(s1 * s2) if mix == "geometric" else (s1 + s2) / 2
    args = "3" if style == "gauss/cohesion" else f"{GRAN_ARGS} cutoff_extra 3"
    rc = 1.0 - s12
    for k, x in enumerate((1.35, 3.5)):  # (r - rc)/sigma12; 3.5 lies only inside the 4 of type 2
        sep = rc + x * s12
        deck = empty_box(fused_so).replace("create_box 1 box", "create_box 2 box") + f"""
comm_modify     vel yes
create_atoms    1 single 0 0 0
create_atoms    2 single {sep!r} 0 0
set             group all diameter 1.0
set             group all mass 1.0
pair_style      {style} {args}
pair_modify     mix {mix}
pair_coeff      1 1 {a1} {s1}
pair_coeff      2 2 {a2} {s2} 4
neighbor        0.1 bin
compute         pl all pair/local eng force
compute         sum all reduce sum c_pl[1] c_pl[2] inputs local
thermo_style    custom step c_sum[1] c_sum[2]
thermo_modify   norm no format float %.17g
run             0
"""
        _, out = run_lmp(deck, tmp_path, f"mix{k}")
        lines = out.splitlines()
        i = next(n for n, ln in enumerate(lines) if ln.split()[:1] == ["Step"])
        _, eng, force = (float(v) for v in lines[i + 1].split())
        g = math.exp(-x * x)
        assert eng == pytest.approx(-a12 * g, rel=1e-12)
        # pair/local force, signed (> 0 repulsive): -dU/dr = -2 A12 (r - rc) / s12^2 g
        assert force == pytest.approx(-2 * a12 * x / s12 * g, rel=1e-10)


@pytest.mark.parametrize("newton", ["on", "off"])
def test_two_ranks_agree_with_one(fused_so, tmp_path, newton):
    for np_ in (1, 2):
        run_lmp(bed(fused_so, fused(A, A), "run 1500", f"np{np_}.dump", newton=newton),
                tmp_path, f"np{np_}", np_=np_)  # fmt: skip
    a = load_dump(tmp_path / "np1.dump")
    b = load_dump(tmp_path / "np2.dump")
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() <= 1e-9


@pytest.mark.parametrize(
    "pair, message",
    [
        ("pair_style gran/hooke/history/gauss 1 2 3", "needs: kn kt gamman gammat xmu dampflag"),
        (f"pair_style gran/hooke/history/gauss {GRAN_ARGS} bogus", "unknown argument bogus"),
        ("pair_style gran/hooke/history/gauss 200000 NULL 50 NULL 0.5 2", "dampflag must be 0 or 1"),  # noqa: E501
        ("pair_style gran/hooke/history/gauss -1 NULL 50 NULL 0.5 0", "must be >= 0"),
        (f"pair_style gran/hooke/history/gauss {GRAN_ARGS} cutoff_extra 0", "cutoff_extra must be > 0"),  # noqa: E501
        (f"pair_style gran/hooke/history/gauss {GRAN_ARGS}\npair_coeff 1 1 0.1", "needs: pair_coeff I J A sigma"),  # noqa: E501
        (f"pair_style gran/hooke/history/gauss {GRAN_ARGS}\npair_coeff 1 1 -0.1 0.01", "A must be >= 0"),  # noqa: E501
        (f"pair_style gran/hooke/history/gauss {GRAN_ARGS}\npair_coeff 1 1 0.1 0", "sigma must be > 0"),  # noqa: E501
    ],
)  # fmt: skip
def test_bad_arguments(fused_so, tmp_path, pair, message):
    deck = empty_box(fused_so) + pair + "\n"
    rc, out = run_lmp(deck, tmp_path, "bad", check=False)
    assert rc != 0
    assert "ERROR" in out and message in out, out[-2000:]


def test_needs_ghost_velocity(fused_so, tmp_path):
    deck = empty_box(fused_so) + textwrap.dedent(
        f"""
        create_atoms 1 single 0 0 0
        pair_style gran/hooke/history/gauss {GRAN_ARGS}
        pair_coeff * * 0.1 0.01
        run 0
        """
    )
    rc, out = run_lmp(deck, tmp_path, "ghostvel", check=False)
    assert rc != 0 and "comm_modify vel yes" in out, out[-2000:]
