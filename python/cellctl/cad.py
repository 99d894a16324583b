"""Cell planning (CAD → checked moves → INFORM job) and the shipped HP6's kinematics."""

import json as _json

from ._native import STEP, hp6_fk, hp6_ik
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
        #: TCP orientation of each trajectory sample (quaternion x, y, z, w).
        self.tcp_quat_xyzw = raw["tcp_quat_xyzw"]
        #: Which frame the parts, moves, job positions and trajectory are in (the controller's).
        self.frame = raw["frame"]
        #: The robot frame's origin in the URDF root (mounting-face) frame (m).
        self.robot_frame_xyz_m = raw["robot_frame_xyz_m"]
        #: How the flange frame was found.
        self.flange = raw["flange"]
        #: The job's tool number and the tool file to enter for it (X Y Z mm, Rx Ry Rz deg).
        self.tool = raw["tool"]
        self.tool_file = raw["tool_file"]

    def to_jbi(self):
        """The INFORM job text (CR LF line ends)."""
        return self._jbi

    def trajectory(self):
        """(t, tcp_m, joints_rad, vacuum) arrays at the rate given to :func:`plan`."""
        return self.t, self.tcp_m, self.joints_rad, self.vacuum


def plan(cell, rate_hz=100.0, robot=None):
    """Plans a cell file (``cell.toml``, ``.gltf``, ``.glb``, or a STEP assembly ``.step``/``.stp``
    when the wheel was built with the ``step`` feature: :data:`STEP`); raises
    :class:`cellctl.PlanError`."""
    return Plan(_plan(str(cell), rate_hz, None if robot is None else str(robot)))


__all__ = ["plan", "Plan", "hp6_fk", "hp6_ik", "STEP"]
