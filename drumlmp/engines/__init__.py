"""Simulation engines: the registry the command line picks from.

``lammps`` (the default) is :mod:`drumlmp.render` + :mod:`drumlmp.runner`;
``liggghts`` is :mod:`drumlmp.engines.liggghts` (LIGGGHTS-PUBLIC 3.8 from Debian, run as a
subprocess). Both write the same run directory layout (scene.toml, in.drum, data.drum,
drum.json, dump.grains.lammpstrj, run.json), so ``drumlmp analyze`` reads either.
Each engine's functions are imported when first used, so the registry costs nothing.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Engine:
    """An engine's entry points, as ``module:function`` names.

    ``render(scene, out_dir, *, overwrite)`` writes a run directory and returns it;
    ``run(scene_or_run_dir, out_dir=None, *, np, progress, overwrite, resume)`` runs one and
    returns a RunResult; ``after_render(scene)`` returns the warnings to print once a
    directory is rendered; ``holds_run_dir``: whether ``run`` takes the run directory's lock
    itself (else the caller holds it, :func:`drumlmp.rundir.hold`); ``check_scene(scene)``
    raises a SceneError for what this engine's deck cannot say (render checks it first).
    """

    name: str
    render_entry: str
    run_entry: str
    after_render_entry: str
    holds_run_dir: bool
    check_entry: str

    @staticmethod
    def _load(entry: str) -> Callable[..., Any]:
        module, function = entry.split(":")
        return getattr(importlib.import_module(module), function)

    @property
    def render(self) -> Callable[..., Path]:
        return self._load(self.render_entry)

    @property
    def run(self) -> Callable[..., Any]:
        return self._load(self.run_entry)

    def after_render(self, scene: Any) -> list[str]:
        return self._load(self.after_render_entry)(scene)

    def check_scene(self, scene: Any) -> None:
        self._load(self.check_entry)(scene)


def plugin_warnings(scene: Any) -> list[str]:
    """The lammps engine after rendering: build the cohesion plugin of a cohesive scene now, so
    that ``lmp -in in.drum`` finds its styles (gran/hooke/history/gauss, fix
    wall/gauss/cohesion, fix gravity/rotating) right away; a failure is a warning here (the
    run says it again as an error)."""
    from drumlmp.errors import PluginError
    from drumlmp.render import ensure_plugin_for

    try:
        ensure_plugin_for(scene)
    except PluginError as exc:
        return [f"the deck needs the cohesion plugin, which is not built: {exc}"]
    return []


REGISTRY: dict[str, Engine] = {
    "lammps": Engine("lammps", "drumlmp.render:render", "drumlmp.runner:run",
                     "drumlmp.engines:plugin_warnings", holds_run_dir=True,
                     check_entry="drumlmp.deck_rules:check_lammps_scene"),
    "liggghts": Engine("liggghts", "drumlmp.engines.liggghts:render",
                       "drumlmp.engines.liggghts:run", "drumlmp.engines.liggghts:notes",
                       holds_run_dir=False, check_entry="drumlmp.engines.liggghts:check_scene"),
}
ENGINES = tuple(REGISTRY)


def engine_of_run_dir(run_dir: Path | str) -> str:
    """The engine a run directory was rendered for (``drum.json``'s "engine", else lammps)."""
    from drumlmp.rundir import DrumInfo

    return DrumInfo.load(run_dir).engine  # a damaged drum.json is refused, naming it
