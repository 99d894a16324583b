"""Real ROS-Industrial URDFs (crates/cadpath/tests/data/ros-industrial, BSD, source in its README)
planned through the wheel, checked with a forward kinematics written here from the URDF text alone
(xml.etree + numpy), not with the project's kinematics:

- the planned TCP samples are FK(joints) · TCP offset, expressed in the controller's robot frame;
- the tool points straight down at every pick and place;
- every job position equals base → TCP at its move's joints within 0.5 mm and 0.1 degrees.
"""

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from cellctl import cad

DATA = Path(__file__).resolve().parents[2] / "crates" / "cadpath" / "tests" / "data" / "ros-industrial"
TCP_M = 0.08


def rot_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def homog(rot, xyz):
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = xyz
    return t


def axis_angle(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def floats(s, n):
    v = [float(x) for x in (s or " ".join(["0"] * n)).split()]
    assert len(v) == n
    return v


class Urdf:
    """The joints of a URDF by child link."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.by_child = {}
        for j in root.findall("joint"):
            o = j.find("origin")
            xyz = floats(o.get("xyz") if o is not None else None, 3)
            rpy = floats(o.get("rpy") if o is not None else None, 3)
            a = j.find("axis")
            self.by_child[j.find("child").get("link")] = {
                "parent": j.find("parent").get("link"),
                "type": j.get("type"),
                "origin": homog(rot_rpy(*rpy), xyz),
                "axis": floats(a.get("xyz") if a is not None else None, 3),
            }

    def chain(self, tip):
        out, link = [], tip
        while link in self.by_child:
            j = self.by_child[link]
            out.append(j)
            link = j["parent"]
        return list(reversed(out))

    def fk(self, tip, q):
        """Pose of `tip` in the root link for the revolute joints' values `q` (in chain order)."""
        t, i = np.eye(4), 0
        for j in self.chain(tip):
            t = t @ j["origin"]
            if j["type"] in ("revolute", "continuous"):
                t = t @ homog(axis_angle(j["axis"], q[i]), [0, 0, 0])
                i += 1
        return t


def cell_file(tmp_path, urdf, home_deg):
    """A small cell within reach of a 0.9 m arm: two cups and two targets in front of it."""
    text = f"""
job = "RITEST"
[robot]
urdf = "{urdf}"
tcp_z_m = {TCP_M}
tool_radius_m = 0.02
[roles]
pick = "cup*"
place = "target*"
obstacles = []
[motion]
approach_mm = 80.0
linear_mm_s = 100.0
joint_pct = 20.0
dwell_s = 0.2
vacuum_output = 1
home_deg = {home_deg}
[[part]]
name = "cup1"
shape = {{ cylinder = {{ radius_m = 0.03, height_m = 0.09 }} }}
xyz_m = [0.42, 0.15, 0.05]
[[part]]
name = "cup2"
shape = {{ cylinder = {{ radius_m = 0.03, height_m = 0.09 }} }}
xyz_m = [0.48, 0.20, 0.05]
[[part]]
name = "target1"
xyz_m = [0.42, -0.15, 0.08]
[[part]]
name = "target2"
xyz_m = [0.48, -0.20, 0.08]
"""
    p = tmp_path / "cell.toml"
    p.write_text(text)
    return p


def job_positions(jbi):
    return [
        [float(v) for v in m.group(1).split(",")]
        for m in re.finditer(r"^C\d{5}=([^\r\n]+)", jbi, re.M)
    ]


def rxyz_of(rot):
    """Fixed-axis X, Y, Z angles (degrees) with R = Rz·Ry·Rx."""
    ry = math.asin(max(-1.0, min(1.0, -rot[2, 0])))
    rx = math.atan2(rot[2, 1], rot[2, 2])
    rz = math.atan2(rot[1, 0], rot[0, 0])
    return np.degrees([rx, ry, rz])


def angle_between(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(a.T @ b) - 1) / 2))))


# (file, flange link, the flange normal in that link's frame, robot frame: link or L-axis height)
ROBOTS = [
    ("gp7.urdf", "tool0", [0, 0, 1], "base"),
    # MH5: no tool0 and no base link. The flange is link_t, facing its +X (its T axis is −X and
    # link_t lies 86.5 mm beyond the B axis along +X); the robot frame is at the L-axis height,
    # 0.199 + 0.131 m (its joint origins).
    ("mh5.urdf", "link_t", [1, 0, 0], 0.330),
]


@pytest.mark.parametrize("file,flange,normal,frame", ROBOTS)
def test_plans_of_ros_industrial_robots_match_an_independent_fk(tmp_path, file, flange, normal, frame):
    urdf = DATA / file
    p = cad.plan(cell_file(tmp_path, urdf, [0, 0, 0, 0, -90, 0]), rate_hz=50)
    model = Urdf(urdf)
    base = model.fk("base", []) if frame == "base" else homog(np.eye(3), [0, 0, frame])
    assert np.allclose(p.robot_frame_xyz_m, base[:3, 3], atol=1e-9), (p.robot_frame_xyz_m, base)
    inv_base = np.linalg.inv(base)
    n = np.asarray(normal, float)

    def tcp_in_robot_frame(q):
        f = model.fk(flange, q)
        tcp = f[:3, 3] + f[:3, :3] @ n * TCP_M
        return inv_base @ np.append(tcp, 1.0), inv_base[:3, :3] @ f[:3, :3]

    # The trajectory: every sample's TCP is FK(joints) · offset, in the robot frame.
    t, tcp, q, _ = p.trajectory()
    for i in range(0, len(t), max(1, len(t) // 60)):
        want, _ = tcp_in_robot_frame(q[i])
        assert np.linalg.norm(tcp[i] - want[:3]) < 1e-6, (i, tcp[i], want)

    # Every job position (mm, deg) is base → TCP at its move's joints.
    positions = job_positions(p.to_jbi())
    assert len(positions) == len(p.move_joints_deg) > 0
    for pos, qd in zip(positions, p.move_joints_deg):
        want, rot = tcp_in_robot_frame(np.radians(qd))
        assert np.linalg.norm(np.asarray(pos[:3]) - want[:3] * 1e3) < 0.5, (pos, want * 1e3)
        # The TCP axis is the flange normal: compare the approach direction always, and the whole
        # orientation where ROS-I defines the flange frame (tool0).
        got = rot_rpy(*np.radians(pos[3:6]))
        assert math.degrees(math.acos(min(1.0, got[:, 2] @ (rot @ n)))) < 0.1
        if flange == "tool0":
            assert angle_between(got, rot) < 0.1, (pos, rxyz_of(rot))

    # The tool points straight down at every pick and place (the 2nd and 5th move of each part).
    for k in range(len(p.parts)):
        for m in (2 + 6 * k, 5 + 6 * k):
            _, rot = tcp_in_robot_frame(np.radians(p.move_joints_deg[m]))
            down = rot @ n
            assert down[2] < -math.cos(math.radians(0.1)), (m, down)
