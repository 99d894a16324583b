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
