"""Exceptions that reach the user as one line and exit code 2."""

from __future__ import annotations


class DrumlmpError(Exception):
    """A problem the user can fix: bad scene, bad file, missing tool. Printed as one line."""


class SceneError(DrumlmpError):
    """A scene field is unknown, of the wrong type, or out of its allowed range."""


class PluginError(DrumlmpError):
    """The cohesion plugin cannot be built or loaded."""


class LammpsRunError(DrumlmpError):
    """LAMMPS stopped with an error; the message is LAMMPS's own."""
