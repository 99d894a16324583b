"""cellctl: CAD-based robot cell programming with fuzzy-PI force control — the Rust core from Python.

Submodules: :mod:`cellctl.fuzzy` (controllers and control surfaces), :mod:`cellctl.sim`
(closed-loop experiments on the rapier plant), :mod:`cellctl.cad` (cell planning, HP6 kinematics),
:mod:`cellctl.log` (recorded runs), :mod:`cellctl.robot` (the HSES client and an emulated controller). Errors derive from :class:`cellctl.Error`; bad arguments raise
``ValueError``.
"""

from ._native import Error, LogError, PlanError, RobotError, SimError
from . import cad, fuzzy, log, robot, sim

__all__ = [
    "Error", "SimError", "PlanError", "LogError", "RobotError", "fuzzy", "sim", "cad", "log", "robot",
]
