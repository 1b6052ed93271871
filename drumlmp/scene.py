"""Scenes: a drum described in TOML, checked field by field, resolved with defaults.

A scene has sections ``[drum]``, ``[grains]``, ``[contact]``, ``[cohesion]``, ``[fill]``,
``[stages]``, ``[output]``, ``[numerics]`` and ``[liggghts]`` (read by ``--engine liggghts``
only; see ``SCHEMA`` for every field, its unit, default and allowed range). Lengths are in
grain diameters d, times in tau = sqrt(d/g), rates in 1/tau, energies in mgd.

Conventions: the drum axis is z, through x = y = 0. Viewed from +z, the drum turns
clockwise at rate ``omega`` (so the upper end of the free surface is on the left, as in the
paper's figures). The simulation runs in the drum frame with gravity rotating
counter-clockwise, unless ``drum.rotation = "wall"``.
"""

from __future__ import annotations

import copy
import errno
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from drumlmp import physics
from drumlmp.errors import DrumlmpError, SceneError
from drumlmp.rundir import number_too_long

# A name (scene.name, a campaign's name) becomes part of paths, deck comments and job names:
# always matched whole (fullmatch; "$" would let a trailing newline through).
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}")
# LAMMPS's `run N` takes at most MAXSMALLINT = 2^31 - 1 steps (run.cpp)
MAX_RUN_STEPS = 2**31 - 1


def is_name(value: object) -> bool:
    """Whether ``value`` is a name drumlmp puts in paths and files (NAME_PATTERN, whole)."""
    return isinstance(value, str) and NAME_PATTERN.fullmatch(value) is not None


@dataclass(frozen=True)
class Field:
    """One scene field: its default, type, allowed range or choices, unit and meaning."""

    default: Any
    kind: type
    doc: str
    unit: str = ""
    lo: float | None = None  # inclusive unless lo_open
    hi: float | None = None  # inclusive
    lo_open: bool = False
    choices: tuple[str, ...] | None = None
    optional: bool = False  # None allowed (means "derived", see doc)
    pattern: re.Pattern | None = None  # str (or each item of a list): matched whole
    expect: str = ""  # what a bad value is told it should be (tables other than the scene's)
    example: str = ""  # of one list item, in that message

    def accepts(self, value: Any) -> bool:
        """Whether ``value`` is of this field's kind, range, choices and pattern (for a
        ``list`` field: a list whose every item is a string matching the pattern)."""
        if value is None:
            return self.optional
        if self.kind is list:
            return isinstance(value, list) and all(self.accepts_item(v) for v in value)
        if self.kind is dict:
            return isinstance(value, dict)
        if self.kind in (int, float):
            if isinstance(value, bool) or not isinstance(value, (int, float) if self.kind is
                                                         float else int):
                return False
            too_low = self.lo is not None and (value <= self.lo if self.lo_open
                                               else value < self.lo)
            return not too_low and not (self.hi is not None and value > self.hi)
        if self.kind is str and not isinstance(value, str):
            return False
        if self.choices is not None and value not in self.choices:
            return False
        return self.accepts_item(value) if self.kind is str else isinstance(value, self.kind)

    def accepts_item(self, value: Any) -> bool:
        """A string that matches the pattern as a whole (any string without one)."""
        return isinstance(value, str) and (self.pattern is None
                                           or self.pattern.fullmatch(value) is not None)

    def describe_range(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind is str:
            return "a name of letters, digits, '_', '.', '+', '-' (at most 64)"
        if self.kind is bool:
            return "true or false"
        left = "(" if self.lo_open else "["
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{left}{lo}, {hi}]" + (" or unset" if self.optional else "")


F = Field
SCHEMA: dict[str, dict[str, Field]] = {
    "scene": {
        "name": F("drum", str, "label of the scene (used in run directory names)"),
    },
    "drum": {
        "radius": F(20.0, float, "inner radius R of the drum", "d", lo=4.0, hi=5000.0),
        "width": F(5.0, float, "axial width W of the drum", "d", lo=1.0, hi=5000.0),
        "axis": F("periodic", str, "periodic along z, or closed by two flat frictional end walls",
                  choices=("periodic", "endwalls")),
        "wall": F("particles", str, "rough wall of frozen grains, or a smooth frictional wall",
                  choices=("particles", "smooth")),
        "wall_particle_diameter": F(1.0, float, "diameter of the frozen wall grains", "d",
                                    lo=0.25, hi=4.0),
        "rotation": F("gravity", str,
                      "rotate the gravity vector (drum frame) or the wall itself (lab frame)",
                      choices=("gravity", "wall")),
        "omega": F(5e-3, float, "rotation rate Omega (clockwise seen from +z)", "1/tau",
                   lo=0.0, hi=1.0),
    },
    "grains": {
        "polydispersity": F(0.0, float, "diameters uniform in d*(1 +- p)", "", lo=0.0, hi=0.3),
        "fill": F(0.40, float, "fraction of the drum volume taken by the settled bed", "",
                  lo=0.0, hi=0.6, lo_open=True),
        "packing": F(0.58, float, "solid fraction of the settled bed (sets the grain count)",
                     "", lo=0.3, hi=0.74),
    },
    "contact": {
        "kn": F(2e5, float, "normal spring constant", "mg/d", lo=0.0, lo_open=True, hi=1e9),
        "kt": F(None, float, "tangential spring constant (unset: 2/7 kn)", "mg/d",
                lo=0.0, hi=1e9, optional=True),
        "gamma_n": F(50.0, float, "normal damping", "1/tau", lo=0.0, hi=1e6),
        "gamma_t": F(0.0, float, "tangential damping", "1/tau", lo=0.0, hi=1e6),
        "mu": F(0.5, float, "grain-grain friction coefficient", "", lo=0.0, hi=10.0),
        "wall_mu": F(None, float, "friction of smooth and end walls (unset: mu)", "",
                     lo=0.0, hi=10.0, optional=True),
    },
    "cohesion": {
        "A": F(0.0, float, "depth of the Gaussian cohesive well between grains", "mgd",
               lo=0.0, hi=100.0),
        "sigma": F(0.01, float, "width of the cohesive well", "d", lo=1e-4, hi=0.1),
        "wall_A": F(None, float, "well depth between grains and the walls (unset: A)", "mgd",
                    lo=0.0, hi=100.0, optional=True),
    },
    "fill": {
        "seed": F(12345, int, "random seed of the initial packing", "", lo=1, hi=2**31 - 1),
        "tilt": F(0.0, float, "inclination of the settled bed's surface when rotation starts "
                  "(upper end left; the bed settles under gravity tilted by this angle)", "deg",
                  lo=0.0, hi=40.0),
        "settle_time": F(5.0, float, "time to settle the poured bed before rotation", "tau",
                         lo=0.0, hi=1e5),
    },
    "stages": {
        "equilibrate": F(2000.0, float, "rotation before data are taken (with "
                         "stop_when_steady: at most)", "tau", lo=0.0, hi=1e6),
        "stop_when_steady": F(False, bool, "end equilibration once the steady-state detector "
                              "finds the surface angle, flowing layer and kinetic energy "
                              "steady (drumlmp run only; see drumlmp/equilibration.py)"),
        "steady_check": F(0.5, float, "interval of the steady-state checks", "tau",
                          lo=0.0, lo_open=True, hi=1e5),
        "production": F(200.0, float, "rotation while data are taken", "tau",
                        lo=0.0, lo_open=True, hi=1e6),
    },
    "output": {
        "thermo_interval": F(1.0, float, "thermo output interval", "tau",
                             lo=0.0, lo_open=True, hi=1e6),
        "dump_interval": F(1.0, float, "dump interval during production (0: no dumps)", "tau",
                           lo=0.0, hi=1e6),
        "restart_interval": F(0.0, float, "checkpoint interval (0: no checkpoints)", "tau",
                              lo=0.0, hi=1e6),
        "average_interval": F(0.0, float,
                              "in-situ lab-frame grid averages: output interval (0: none)",
                              "tau", lo=0.0, hi=1e6),
        "average_bin": F(1.0, float, "bin size of the in-situ averages", "d", lo=0.1, hi=100.0),
        "average_every": F(0.1, float, "sampling interval of the in-situ averages", "tau",
                           lo=0.0, lo_open=True, hi=1e6),
    },
    "numerics": {
        "dt": F(1e-4, float, "time step", "tau", lo=0.0, lo_open=True, hi=1.0),
        "skin": F(0.1, float, "neighbour-list skin", "d", lo=0.03, hi=1.0),
        "balance_every": F(1000, int, "steps between MPI load balancing (0: never); the bed "
                           "moves around the drum frame as gravity turns", "", lo=0, hi=10**9),
        "min_steps_per_collision": F(10.0, float,
                                     "smallest allowed t_c/dt (stability guard)", "",
                                     lo=5.0, hi=1e4),
    },
    # read by --engine liggghts only (the LAMMPS deck refuses cohesion = "sjkr")
    "liggghts": {
        "cohesion": F("none", str, "LIGGGHTS's native cohesion model: none, or SJKR (F = k_c "
                      "times the contact area; not the paper's Gaussian well); `--engine "
                      "liggghts` only, refused by the LAMMPS deck and together with "
                      "`cohesion.A > 0`",
                      choices=("none", "sjkr")),
        "cohesion_energy_density": F(0.0, float, "SJKR cohesion energy density k_c, between "
                                     "grains and with the walls", "mg/d^2", lo=0.0, hi=1e9),
    },
}
del F

PRESETS = ("mini", "paper-periodic", "paper-endwalls")


class Section(SimpleNamespace):
    """One section of a resolved scene, read-only: a changed value would no longer be what
    the scene hashes and writes (change it with :meth:`Scene.with_overrides`)."""

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"scene fields are read-only ({name} = {value!r}): use "
                             "scene.with_overrides({...}) for a changed scene")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"scene fields are read-only (del {name})")


class Scene:
    """A resolved, validated scene. Sections read as attributes: ``scene.drum.radius``
    (read-only; :meth:`with_overrides` makes a changed scene)."""

    def __init__(self, data: dict[str, dict[str, Any]], source: str = "<dict>"):
        self.data = data
        self.source = source
        for section, values in data.items():
            setattr(self, section, Section(**values))

    # --- derived values, used by templates (through the renderer) and by `info` ---
    @property
    def kt(self) -> float:
        c = self.contact
        return c.kt if c.kt is not None else 2.0 / 7.0 * c.kn

    @property
    def wall_mu(self) -> float:
        c = self.contact
        return c.wall_mu if c.wall_mu is not None else c.mu

    @property
    def wall_A(self) -> float:
        c = self.cohesion
        return c.wall_A if c.wall_A is not None else c.A

    @property
    def cohesive(self) -> bool:
        """True when any cohesion is simulated (the plugin is then needed)."""
        return self.cohesion.A > 0.0 or self.wall_A > 0.0

    def with_overrides(self, overrides: dict[str, Any]) -> Scene:
        data = copy.deepcopy(self.data)
        apply_overrides(data, overrides)
        return resolve(data, self.source)

    def to_toml(self) -> str:
        """The resolved scene as TOML (unset optional fields are omitted)."""
        lines = [f"# resolved drumlmp scene (from {self.source})"]
        for section, values in self.data.items():
            lines.append(f"\n[{section}]")
            for key, value in values.items():
                if value is not None:
                    lines.append(f"{key} = {toml_value(value)}")
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return copy.deepcopy(self.data)


def field_table() -> str:
    """The table of every scene field (default, unit, allowed range, meaning) in Markdown, as
    docs/scene.md shows it (tests/test_scene.py checks that it does)."""
    rows = ["| field | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    for section, fields in SCHEMA.items():
        for key, spec in fields.items():
            default = "unset" if spec.default is None else repr(spec.default)
            rows.append(f"| `{section}.{key}` | {default} | {spec.unit} | "
                        f"{spec.describe_range()} | {spec.doc} |")
    return "\n".join(rows) + "\n"


def toml_value(value: Any) -> str:
    """``value`` as a TOML literal (scene.toml)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _check_field(section: str, key: str, spec: Field, value: Any) -> Any:
    where = f"{section}.{key}"
    if value is None:
        if spec.optional:
            return None
        raise SceneError(f"scene field {where} must be set ({spec.describe_range()})")
    if spec.kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"scene field {where} = {value!r} is not a number "
                             f"(allowed: {spec.describe_range()})")
        value = float(value)
        if not math.isfinite(value):
            raise SceneError(f"scene field {where} = {value!r} is not finite "
                             f"(allowed: {spec.describe_range()})")
    elif spec.kind is int:
        if isinstance(value, bool) or not (isinstance(value, int)
                                           or (isinstance(value, float) and value.is_integer())):
            raise SceneError(f"scene field {where} = {value!r} is not a whole number "
                             f"(allowed: {spec.describe_range()})")
        value = int(value)
    elif spec.kind is bool:
        if not isinstance(value, bool):
            raise SceneError(f"scene field {where} = {value!r} is not true/false")
    elif spec.kind is str:
        if not isinstance(value, str):
            raise SceneError(f"scene field {where} = {value!r} is not a string "
                             f"(allowed: {spec.describe_range()})")
        if spec.choices is None and not is_name(value):
            raise SceneError(f"scene field {where} = {value!r} is not allowed "
                             f"(allowed: {spec.describe_range()})")
    if spec.choices is not None and value not in spec.choices:
        raise SceneError(f"scene field {where} = {value!r} is not allowed "
                         f"(allowed: {spec.describe_range()})")
    if spec.kind in (int, float):
        too_low = spec.lo is not None and (value <= spec.lo if spec.lo_open else value < spec.lo)
        too_high = spec.hi is not None and value > spec.hi
        if too_low or too_high:
            raise SceneError(f"scene field {where} = {value!r} is out of range "
                             f"(allowed: {spec.describe_range()} {spec.unit})".rstrip())
    return value


def resolve(raw: dict[str, Any], source: str = "<dict>") -> Scene:
    """Check every field of ``raw`` against SCHEMA, fill defaults, check the cross-field rules."""
    if not isinstance(raw, dict):
        raise SceneError(f"{source}: a scene must be a TOML table")
    for section, values in raw.items():
        if section not in SCHEMA:
            raise SceneError(f"{source}: unknown scene section [{section}] "
                             f"(known: {', '.join(SCHEMA)})")
        if not isinstance(values, dict):
            raise SceneError(f"{source}: scene section [{section}] must be a table")
        for key in values:
            if key not in SCHEMA[section]:
                raise SceneError(f"{source}: unknown scene field {section}.{key} "
                                 f"(known in [{section}]: {', '.join(SCHEMA[section])})")
    data: dict[str, dict[str, Any]] = {}
    for section, fields in SCHEMA.items():
        given = raw.get(section, {})
        data[section] = {
            key: _check_field(section, key, spec, given.get(key, spec.default))
            for key, spec in fields.items()
        }
    scene = Scene(data, source)
    _check_consistency(scene)
    return scene


def _check_consistency(scene: Scene) -> None:
    d = scene.drum
    if d.rotation == "wall" and d.omega == 0.0:
        pass  # a resting drum is a valid (if dull) scene
    if scene.output.average_interval > 0.0:
        if scene.output.average_interval < scene.output.average_every:
            raise SceneError("scene field output.average_interval = "
                             f"{scene.output.average_interval!r} is shorter than "
                             f"output.average_every = {scene.output.average_every!r}")
    if scene.liggghts.cohesion == "sjkr" and (scene.cohesion.A > 0.0 or scene.wall_A > 0.0):
        raise SceneError(
            f"scene fields liggghts.cohesion = 'sjkr' and cohesion.A = {scene.cohesion.A!r} "
            f"(cohesion.wall_A = {scene.wall_A!r}) contradict each other: choose either the "
            "paper's Gaussian cohesion (cohesion.A, LAMMPS) or LIGGGHTS's SJKR "
            "(liggghts.cohesion_energy_density), not both")
    dt_max = physics.max_stable_dt(scene)
    if scene.numerics.dt > dt_max * (1 + 1e-9):
        raise SceneError(
            f"scene field numerics.dt = {scene.numerics.dt!r} is above the stability bound "
            f"(allowed: (0, {dt_max:.4g}] tau = t_c/{scene.numerics.min_steps_per_collision:g} "
            "for these kn, gamma_n, masses and cohesion)")
    for name, interval in (("output.thermo_interval", scene.output.thermo_interval),
                           ("output.dump_interval", scene.output.dump_interval),
                           ("output.restart_interval", scene.output.restart_interval),
                           ("output.average_every", scene.output.average_every)):
        if interval > 0 and interval < scene.numerics.dt * (1 - 1e-9):
            raise SceneError(f"scene field {name} = {interval!r} is shorter than one time step "
                             f"(numerics.dt = {scene.numerics.dt!r})")
    for name, duration in (("fill.settle_time", scene.fill.settle_time),
                           ("stages.equilibrate", scene.stages.equilibrate),
                           ("stages.production", scene.stages.production)):
        n = physics.steps(scene, duration)
        if n > MAX_RUN_STEPS:
            raise SceneError(f"scene field {name} = {duration!r} is {n:.3g} steps of numerics.dt "
                             f"= {scene.numerics.dt!r}, more than LAMMPS runs at once "
                             f"(allowed: at most {MAX_RUN_STEPS} steps, i.e. "
                             f"{MAX_RUN_STEPS * scene.numerics.dt:.4g} tau)")
    c = scene.contact
    if c.gamma_t > 0.0 and scene.kt == 0.0:
        raise SceneError(f"scene fields contact.gamma_t = {c.gamma_t!r} and contact.kt = 0 "
                         "contradict each other: tangential damping needs a tangential spring "
                         "(allowed: gamma_t = 0, or kt > 0)")
    if c.gamma_t > 0.0 and c.gamma_n == 0.0 and (d.wall == "smooth" or d.axis == "endwalls"):
        raise SceneError(f"scene field contact.gamma_t = {c.gamma_t!r} needs contact.gamma_n > 0 "
                         "with smooth or end walls: LAMMPS's granular wall takes the tangential "
                         "damping as a fraction of the normal one (allowed: gamma_t = 0, or "
                         "gamma_n > 0)")
    st = scene.stages
    if st.stop_when_steady:
        # here, not at the top: the detector loads numpy, which most scenes never need
        from drumlmp.analysis.steady import STOP_MIN_CHECKS

        if st.equilibrate < STOP_MIN_CHECKS * st.steady_check * (1 - 1e-9):
            raise SceneError(
                f"scene field stages.equilibrate = {st.equilibrate!r} is too short for "
                f"stages.stop_when_steady: the detector needs {STOP_MIN_CHECKS} checks "
                f"(allowed: >= {STOP_MIN_CHECKS * st.steady_check:g} tau with "
                f"stages.steady_check = {st.steady_check!r})")
        if st.steady_check < scene.numerics.dt * (1 - 1e-9):
            raise SceneError(f"scene field stages.steady_check = {st.steady_check!r} is "
                             f"shorter than one time step (numerics.dt = "
                             f"{scene.numerics.dt!r})")
    if d.radius < 4 * d.wall_particle_diameter:
        raise SceneError(f"scene field drum.radius = {d.radius!r} is too small for wall "
                         f"particles of diameter {d.wall_particle_diameter!r} "
                         f"(allowed: >= {4 * d.wall_particle_diameter:g} d)")


def parse_toml(text: str, where: str, error: type[DrumlmpError] = SceneError
               ) -> dict[str, Any]:
    """The TOML document ``text``, or ``error`` naming ``where`` (one line) when it is not
    valid TOML, is nested deeper than the parser recurses, or holds an integer of more digits
    than Python converts (4300)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{where}: not valid TOML ({exc})") from None
    except RecursionError:  # tomllib recurses once per nested array or table
        raise error(f"{where}: nested too deeply to be a drumlmp file") from None
    except ValueError as exc:
        raise error(f"{where}: not readable ({number_too_long(exc)})") from None


def parse_override(text: str) -> tuple[str, Any]:
    """``section.field=value`` -> (``section.field``, value); value parsed as TOML if it can be."""
    if "=" not in text:
        raise SceneError(f"--set {text!r}: expected section.field=value")
    key, raw_value = (part.strip() for part in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw_value}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw_value  # a bare word such as endwalls
    except RecursionError:
        raise SceneError(f"--set {text[:60]}...: nested too deeply") from None
    except ValueError as exc:  # an integer of more digits than Python converts
        raise SceneError(f"--set {text[:60]}...: {number_too_long(exc)}") from None
    return key, value


def apply_overrides(data: dict[str, dict[str, Any]], overrides: dict[str, Any]) -> None:
    """Put ``{"section.field": value}`` into the raw scene ``data`` (checked later by
    :func:`resolve`); an unknown field is refused here."""
    for key, value in overrides.items():
        if key.count(".") != 1:
            raise SceneError(f"--set {key}: expected section.field (e.g. cohesion.A)")
        section, field = key.split(".")
        if section not in SCHEMA or field not in SCHEMA[section]:
            raise SceneError(f"--set {key}: unknown scene field")
        data.setdefault(section, {})[field] = value


def preset_path(name: str) -> Path:
    """The TOML file of preset ``name`` (shipped in drumlmp.presets)."""
    return Path(str(resources.files("drumlmp.presets").joinpath(f"{name}.toml")))


def _check_scene_file(path: Path, text_name: str) -> None:
    """Refuse, naming the real problem, a scene path that is not a readable regular file."""
    try:
        mode = os.stat(path).st_mode
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise SceneError(f"scene {text_name!r}: a loop of symbolic links") from None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            raise SceneError(f"scene {text_name!r}: no such file or preset "
                             f"(presets: {', '.join(PRESETS)})") from None
        raise SceneError(f"scene {text_name!r}: {exc.strerror}") from None
    if stat.S_ISDIR(mode):
        raise SceneError(f"scene {text_name!r}: is a directory without scene.toml (not a run "
                         "directory; give a scene TOML file or a preset)")
    if not stat.S_ISREG(mode):
        raise SceneError(f"scene {text_name!r}: is not a regular file (a FIFO or a device?)")


def load_scene(scene: str | Path | dict | Scene, overrides: dict[str, Any] | None = None
               ) -> Scene:
    """Load a scene from a preset name, a TOML path or a dict, apply overrides and check it.

    >>> load_scene("mini", {"cohesion.A": 0.02}).cohesion.A
    0.02
    """
    if isinstance(scene, Scene):
        return scene.with_overrides(overrides or {})
    if isinstance(scene, dict):
        raw, source = copy.deepcopy(scene), "<dict>"
    else:
        text_name = str(scene)
        path = Path(text_name)
        if text_name in PRESETS and not path.exists():
            path, source = preset_path(text_name), f"preset {text_name}"
        else:
            source = str(path)
        if path.is_dir() and (path / "scene.toml").exists():
            path = path / "scene.toml"  # a run directory holds its resolved scene
        _check_scene_file(path, text_name)
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise SceneError(f"scene {path}: not valid TOML ({exc})") from None
        except OSError as exc:
            raise SceneError(f"scene {path}: cannot read it ({exc.strerror})") from None
        raw = parse_toml(text, f"scene {path}")
    apply_overrides(raw, overrides or {})
    return resolve(raw, source)
