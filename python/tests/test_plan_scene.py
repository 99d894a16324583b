"""`cellctl plan --record`: the cell and its planned motion as a Foxglove scene, decoded with
Foxglove's published protobuf schemas (PyPI `foxglove-schemas-protobuf`) and the reference MCAP
reader; the transforms are composed here with our own quaternion arithmetic, not the project's."""

import subprocess
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

import cellctl

ROOT = Path(__file__).resolve().parents[2]
CELL = ROOT / "examples" / "cell" / "cell.toml"
RATE_HZ = 50.0


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def qrot(q, v):
    x, y, z, w = q
    u = np.array([x, y, z])
    return 2 * np.dot(u, v) * u + (w * w - np.dot(u, u)) * np.asarray(v) + 2 * w * np.cross(u, v)


def compose(a, b):
    """(t, q) of a∘b."""
    return a[0] + qrot(a[1], b[0]), qmul(a[1], b[1])


def angle(q):
    """Rotation angle of a unit quaternion, in [0, π]."""
    return 2 * np.arctan2(np.linalg.norm(q[:3]), abs(q[3]))


def tf_of(t):
    return (np.array([t.translation.x, t.translation.y, t.translation.z]),
            np.array([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w]))


def test_the_plan_scene_shows_the_cell_the_robot_and_the_path(cellctl_bin, workdir):
    out = workdir / "plan.mcap"
    r = subprocess.run([cellctl_bin, "plan", str(CELL), "--record", str(out), "--record-rate", str(RATE_HZ)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    plan = cellctl.cad.plan(str(CELL), rate_hz=RATE_HZ)
    parts = plan.parts

    tfs, scenes = [], []
    with open(out, "rb") as f:
        for schema, channel, m in make_reader(f).iter_messages():
            assert schema.encoding == "protobuf" and channel.message_encoding == "protobuf"
            if channel.topic == "/tf":
                assert schema.name == "foxglove.FrameTransforms"
                tfs.append((m.log_time, FrameTransforms.FromString(m.data)))
            elif channel.topic == "/scene":
                assert schema.name == "foxglove.SceneUpdate"
                scenes.append((m.log_time, SceneUpdate.FromString(m.data)))
    # The robot frame once, then one message per planned sample.
    static = tfs[0][1].transforms
    assert [(t.parent_frame_id, t.child_frame_id) for t in static] == [("world", "robot_frame")]
    robot_frame = tf_of(static[0])
    assert np.allclose(robot_frame[0], plan.robot_frame_xyz_m, atol=1e-9)
    motion = tfs[1:]
    assert len(motion) == len(plan.t)

    # The first update: the cell, every part, the robot's links, the path and the poses.
    first = {e.id: e for e in scenes[0][1].entities}
    for p in parts:
        assert first[f"part/{p['name']}"].frame_id == "world"
    assert sum(1 for k in first if k.startswith("robot/")) == 6 + 2  # six links, flange, tool
    assert any(k.startswith("cell/") for k in first)
    assert len(first["poses"].arrows) == 2 * len(parts)
    strip = first["path"].lines[0]
    points = np.array([[p.x, p.y, p.z] for p in strip.points])
    assert len(points) == len(plan.t)

    # Every job position (robot frame, mm) lies on the path strip (world).
    for move in plan.moves:
        world = compose(robot_frame, (np.asarray(move[:3]) / 1000.0, np.array([0, 0, 0, 1.0])))[0]
        assert np.min(np.linalg.norm(points - world, axis=1)) < 1e-3, move

    # Link transforms: the chain world → … → tcp at three samples is the planned TCP, and each
    # joint's local rotation moves by the planned joint angle.
    chain0 = {t.child_frame_id: t for t in motion[0][1].transforms}
    for k in (0, len(motion) // 2, len(motion) - 1):
        ts = motion[k][1].transforms
        by_child = {t.child_frame_id: t for t in ts}
        pose = (np.zeros(3), np.array([0, 0, 0, 1.0]))
        frame = "tcp"
        path = []
        while frame != "world":
            t = by_child[frame]
            path.append(t)
            frame = t.parent_frame_id
        for t in reversed(path):
            pose = compose(pose, tf_of(t))
        planned = compose(robot_frame, (plan.tcp_m[k], plan.tcp_quat_xyzw[k]))
        assert np.allclose(pose[0], planned[0], atol=1e-6), (k, pose[0], planned[0])
        assert angle(qmul(pose[1] * [-1, -1, -1, 1], planned[1])) < 1e-6
        by_parent = {t.parent_frame_id: t for t in ts}
        joints, frame = [], "world"
        for _ in range(6):  # the six joint frames, walked down from the world
            joints.append(by_parent[frame])
            frame = joints[-1].child_frame_id
        for i, t in enumerate(joints):
            q0, qk = tf_of(chain0[t.child_frame_id])[1], tf_of(t)[1]
            rel = qmul(q0 * [-1, -1, -1, 1], qk)
            dq = (plan.joints_rad[k][i] - plan.joints_rad[0][i] + np.pi) % (2 * np.pi) - np.pi
            assert abs(angle(rel) - abs(dq)) < 1e-7, (k, i)
        assert motion[k][0] == round(plan.t[k] * 1e9)

    # Each part is gripped (from then in the TCP frame) and set down later (in the world).
    moves = {}
    for t, u in scenes[1:]:
        for e in u.entities:
            moves.setdefault(e.id, []).append((t, e.frame_id))
    assert sorted(moves) == sorted(f"part/{p['name']}" for p in parts)
    for changes in moves.values():
        assert [f for _, f in changes] == ["tcp", "world"]
        assert changes[0][0] < changes[1][0]


def test_the_same_plan_records_the_same_bytes(cellctl_bin, workdir):
    a, b = workdir / "a.mcap", workdir / "b.mcap"
    for p in (a, b):
        subprocess.run([cellctl_bin, "plan", str(CELL), "--record", str(p)], check=True, capture_output=True)
    assert a.read_bytes() == b.read_bytes()


RI = ROOT / "crates" / "cadpath" / "tests" / "data" / "ros-industrial"


def small_cell(tmp_path, urdf):
    """Two cups and two targets within the MotoMINI's 350 mm reach."""
    text = f"""
job = "MINI"
[robot]
urdf = "{urdf}"
tcp_z_m = 0.05
tool_radius_m = 0.01
[roles]
pick = "cup*"
place = "target*"
obstacles = []
[motion]
approach_mm = 40.0
linear_mm_s = 50.0
joint_pct = 20.0
dwell_s = 0.2
vacuum_output = 1
home_deg = [0, 0, -30, 0, 120, 0]
[[part]]
name = "cup1"
shape = {{ cylinder = {{ radius_m = 0.02, height_m = 0.05 }} }}
xyz_m = [0.22, 0.06, 0.0]
[[part]]
name = "target1"
xyz_m = [0.22, -0.06, 0.02]
"""
    p = tmp_path / "cell.toml"
    p.write_text(text)
    return p


def urdf_visual_links(path):
    """Each link with a mesh visual on the chain: (the revolute joint whose frame it rides in, or
    'world'; the fixed transform from that frame to the visual as a 4x4; the mesh URI) — from the
    URDF text with xml.etree and numpy, not the project's parser."""
    import xml.etree.ElementTree as ET

    from test_ros_industrial import homog, rot_rpy

    root = ET.parse(path).getroot()
    parent_joint = {j.find("child").get("link"): j for j in root.iter("joint")}

    def origin(el):
        o = el.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        return homog(rot_rpy(*rpy), xyz)

    out = {}
    for link in root.iter("link"):
        vis = link.find("visual")
        if vis is None or vis.find("geometry/mesh") is None:
            continue
        fixed, name = np.eye(4), link.get("name")
        while name in parent_joint and parent_joint[name].get("type") == "fixed":
            j = parent_joint[name]
            fixed = origin(j) @ fixed
            name = j.find("parent").get("link")
        frame = parent_joint[name].get("name") if name in parent_joint else "world"
        out[link.get("name")] = (frame, fixed @ origin(vis), vis.find("geometry/mesh").get("filename"))
    return out


def test_the_plan_scene_draws_the_robot_from_its_urdf_meshes(cellctl_bin, workdir):
    urdf = RI / "motomini.urdf"
    out = workdir / "mini.mcap"
    r = subprocess.run([cellctl_bin, "plan", str(small_cell(workdir, urdf)), "--record", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "URDF visuals: 7 meshes" in r.stderr, r.stderr
    with open(out, "rb") as f:
        scene = next(SceneUpdate.FromString(m.data)
                     for _, ch, m in make_reader(f).iter_messages(topics=["/scene"]))
    entities = {e.id: e for e in scene.entities}
    want = urdf_visual_links(urdf)
    assert len(want) == 7
    assert not any(k.startswith("robot/joint") for k in entities)  # no cylinders
    for link, (frame, pose, uri) in want.items():
        e = entities[f"robot/link/{link}"]
        assert e.frame_id == frame and e.frame_locked, link
        (m,) = e.models
        assert m.media_type == "model/stl"
        # The mesh file's bytes, found here by the package's directory layout.
        pkg, rel = uri.removeprefix("package://").split("/", 1)
        assert m.data == (RI / pkg / rel).read_bytes(), link
        t = (np.array([m.pose.position.x, m.pose.position.y, m.pose.position.z]),
             np.array([m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                       m.pose.orientation.w]))
        assert np.allclose(t[0], pose[:3, 3], atol=1e-9), link
        for axis in np.eye(3):
            assert np.allclose(qrot(t[1], axis), pose[:3, :3] @ axis, atol=1e-9), link


def test_without_its_mesh_files_the_robot_is_drawn_as_cylinders(cellctl_bin, workdir):
    urdf = workdir / "motomini.urdf"
    urdf.write_bytes((RI / "motomini.urdf").read_bytes())  # no package beside it
    out = workdir / "mini.mcap"
    r = subprocess.run([cellctl_bin, "plan", str(small_cell(workdir, urdf)), "--record", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "mesh files not found or not drawable: package://motoman_motomini_support/" in r.stderr
    with open(out, "rb") as f:
        scene = next(SceneUpdate.FromString(m.data)
                     for _, ch, m in make_reader(f).iter_messages(topics=["/scene"]))
    ids = [e.id for e in scene.entities]
    assert sum(1 for k in ids if k.startswith("robot/joint_")) == 6
    assert not any(k.startswith("robot/link/") for k in ids)
