"""Cell planning (CAD → checked moves → INFORM job) and the shipped HP6's kinematics."""

import json as _json

from ._native import hp6_fk, hp6_ik
from ._native import plan as _plan


class Plan:
    """A planned cell: parts with pick/place frames, moves as arrays, the job, the trajectory."""

    def __init__(self, raw):
        self.parts = _json.loads(raw["parts_json"])
        self.moves = raw["moves"]
        self.move_joints_deg = raw["move_joints_deg"]
        self.cycle_time_s = raw["cycle_time_s"]
        self._jbi = raw["jbi"]
        self.t = raw["t"]
        self.tcp_m = raw["tcp_m"]
        self.joints_rad = raw["joints_rad"]
        self.vacuum = raw["vacuum"]

    def to_jbi(self):
        """The INFORM job text (CR LF line ends)."""
        return self._jbi

    def trajectory(self):
        """(t, tcp_m, joints_rad, vacuum) arrays at the rate given to :func:`plan`."""
        return self.t, self.tcp_m, self.joints_rad, self.vacuum


def plan(cell, rate_hz=100.0, robot=None):
    """Plans a cell file (``cell.toml``, ``.gltf`` or ``.glb``); raises :class:`cellctl.PlanError`."""
    return Plan(_plan(str(cell), rate_hz, None if robot is None else str(robot)))


__all__ = ["plan", "Plan", "hp6_fk", "hp6_ik"]
