"""drumlmp: rotating drums of cohesive grains on LAMMPS.

The model is that of Brewster, Grest and Levine, Phys. Rev. E 79, 011305 (2009).
Simulation units throughout: mass m, diameter d and gravity g of one grain are 1, so
time is in tau = sqrt(d/g), force in mg and energy in mgd.

The public API is imported lazily: this package is also imported by the lammps wheel's
plugin entry point at every ``import lammps``, which must stay cheap.
"""

from __future__ import annotations

__version__ = "0.1.0"

_API = {  # public name: (module, attribute)
    "load_scene": ("drumlmp.scene", "load_scene"),
    "Scene": ("drumlmp.scene", "Scene"),
    "SceneError": ("drumlmp.errors", "SceneError"),
    "DrumlmpError": ("drumlmp.errors", "DrumlmpError"),
    "render": ("drumlmp.render", "render"),
    "run": ("drumlmp.runner", "run"),
    "analyze": ("drumlmp.analysis", "analyze_run"),
}


def __getattr__(name: str):
    if name in _API:
        import importlib

        module, attribute = _API[name]
        return getattr(importlib.import_module(module), attribute)
    raise AttributeError(f"module 'drumlmp' has no attribute {name!r}")


__all__ = list(_API)
