"""Exceptions that reach the user as one line and exit code 2: every drumlmp error class."""

from __future__ import annotations


class DrumlmpError(Exception):
    """A problem the user can fix: bad scene, bad file, missing tool. Printed as one line."""


class SceneError(DrumlmpError):
    """A scene field is unknown, of the wrong type, or out of its allowed range."""


class PluginError(DrumlmpError):
    """The cohesion plugin cannot be built or loaded."""


class LammpsRunError(DrumlmpError):
    """LAMMPS stopped with an error; the message is LAMMPS's own."""


class StateFileError(DrumlmpError):
    """A state file (run.json, drum.json, ...) is unreadable or not of the expected shape."""


class RunDirBusy(DrumlmpError):
    """Another process holds the run directory."""


class CampaignError(DrumlmpError):
    """A campaign file is unreadable, or one of its state points is not a valid scene."""


class LiggghtsNotFound(DrumlmpError):
    """The ``liggghts`` binary is not on PATH."""
