"""A run log carries the cell's 3D scene: the plant's bodies, where they are while the run goes,
and the contact force as an arrow at the TCP. Decoded with Foxglove's published protobuf schemas
(PyPI `foxglove-schemas-protobuf`); the checks compare channels that come from different parts of
the system: the bodies' poses are rapier's, the TCP is the robot servo's, the force is the
conditioned sensor's. The expected shapes are the scenario's published sizes (the paper's hammer,
the default cup), written here."""

import bisect
import json
import subprocess

import numpy as np
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from test_plan_scene import compose, qrot, tf_of

from cellctl.log import Decoder

# The claw hammer of the scenario: 300 mm handle of 25 mm section, 30 x 110 x 30 mm head; the
# cup 70 mm across, 90 mm tall.
HAMMER_BOXES = sorted([(0.30, 0.025, 0.025), (0.03, 0.11, 0.03)])
CUP = (0.07, 0.07, 0.09)
SCENE_HZ = 50
ARROW_M_PER_N = 0.01


def record_hammer(cellctl_bin, path):
    out = subprocess.run(
        [cellctl_bin, "experiment", "--scenario", "hammer", "--controller", "fuzzy-pi",
         "--record", str(path), "--json"],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def read(path):
    scenes, scene_tf, contact, tcp, filtered, events = [], [], [], [], {}, []
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        wrench = Decoder(schemas["/wrench/filtered"].name, "protobuf",
                         schemas["/wrench/filtered"].data, "protobuf")
        for _, channel, m in reader.iter_messages():
            t = m.log_time
            if channel.topic == "/scene":
                u = SceneUpdate()
                u.ParseFromString(m.data)
                scenes.append((t, u))
            elif channel.topic == "/scene/tf":
                u = FrameTransforms()
                u.ParseFromString(m.data)
                scene_tf.append((t, {x.child_frame_id: (x.parent_frame_id, tf_of(x)) for x in u.transforms}))
            elif channel.topic == "/scene/contact":
                u = SceneUpdate()
                u.ParseFromString(m.data)
                contact.append((t, u))
            elif channel.topic == "/tf":
                u = FrameTransform()
                u.ParseFromString(m.data)
                tcp.append((t, (u.parent_frame_id, u.child_frame_id), tf_of(u)))
            elif channel.topic == "/wrench/filtered":
                filtered[t] = wrench.decode(m.data)
            elif channel.topic == "/events":
                events.append((t, json.loads(m.data)))
    return schemas, scenes, scene_tf, contact, tcp, filtered, events


def test_the_run_log_shows_the_cell_its_bodies_moving_and_the_contact_force(cellctl_bin, workdir):
    log = workdir / "hammer.mcap"
    result = record_hammer(cellctl_bin, log)
    schemas, scenes, scene_tf, contact, tcp, filtered, events = read(log)
    assert schemas["/scene"].name == schemas["/scene/contact"].name == "foxglove.SceneUpdate"
    assert schemas["/scene/tf"].name == "foxglove.FrameTransforms"

    # The cell, once, at run time 0: every plant body in its own frame, with its shapes.
    assert len(scenes) == 1 and scenes[0][0] == 0
    entities = {e.id: e for e in scenes[0][1].entities}
    assert set(entities) == {"body/table", "body/gripper", "body/cup1", "body/tray", "body/hammer"}
    for e in entities.values():
        assert e.frame_id == e.id and e.frame_locked
        assert len(e.cubes) + len(e.cylinders) >= 1
    hammer = sorted((round(c.size.x, 6), round(c.size.y, 6), round(c.size.z, 6))
                    for c in entities["body/hammer"].cubes)
    assert hammer == HAMMER_BOXES
    (cup,) = entities["body/cup1"].cylinders
    assert np.allclose([cup.size.x, cup.size.y, cup.size.z], CUP)

    # Where the bodies are: every 20 ms, the base and every body, all from the world.
    assert abs(len(scene_tf) - SCENE_HZ * result["sim_time_s"]) <= 2
    assert all(b - a == 1_000_000_000 // SCENE_HZ for (a, _), (b, _) in zip(scene_tf, scene_tf[1:]))
    for _, frames in scene_tf:
        assert set(frames) == {"base"} | set(entities)
        assert all(parent == "world" for parent, _ in frames.values())

    # The table and the tray do not move; the cup is under the gripper from the start.
    _, first = scene_tf[0]
    for name in ("body/table", "body/tray"):
        p0 = first[name][1][0]
        assert all(np.allclose(f[name][1][0], p0, atol=1e-9) for _, f in scene_tf), name

    # While the gripper carries it, the cup's top is at the TCP the robot reports: rapier's body
    # against the servo's TCP (through world -> base), 1 mm at most (the grasp is a stiff spring).
    on = [t for t, e in events if e["kind"] == "vacuum" and e["on"]]
    touch = [t for t, e in events if e["kind"] == "touch"]
    assert on and touch
    carried = [(t, f) for t, f in scene_tf if on[0] + 500_000_000 < t < touch[0] - 100_000_000]
    assert len(carried) > 20
    tcp_times = [t for t, _, _ in tcp]
    for t, frames in carried:
        k = bisect.bisect_right(tcp_times, t) - 1
        _, names, base_tcp = tcp[k]
        assert names == ("base", "tcp")
        world_tcp = compose(frames["base"][1], base_tcp)
        p, q = frames["body/cup1"][1]
        top = p + qrot(q, [0, 0, CUP[2]])
        assert np.linalg.norm(top - world_tcp[0]) < 1e-3, (t, top, world_tcp[0])

    # The contact force as an arrow from the TCP, 10 mm per newton, every 20 ms, none below 0.2 N.
    assert abs(len(contact) - SCENE_HZ * result["sim_time_s"]) <= 2
    drawn = 0
    for t, u in contact:
        (e,) = u.entities
        assert e.frame_id == "tcp" and e.frame_locked
        w = filtered[t]
        f = np.linalg.norm([w["force"]["x"], w["force"]["y"], w["force"]["z"]])
        if f < 0.2:
            assert len(e.arrows) == 0, (t, f)
            continue
        (a,) = e.arrows
        drawn += 1
        assert abs(a.shaft_length + a.head_length - min(f * ARROW_M_PER_N, 0.3)) < 1e-9
        d = qrot(tf_of_pose(a.pose)[1], [1, 0, 0])
        assert np.allclose(d * f, [w["force"]["x"], w["force"]["y"], w["force"]["z"]], atol=1e-6)
    # The 5 N contact on the hammer is held for seconds.
    assert drawn > SCENE_HZ

    # The hammer yields on its mount by force / stiffness: its drop at the end (rapier's body)
    # against the conditioned sensor's force (through the cup), at the run's 20 kN/m.
    k = result["stiffness_n_per_m"]
    t_end, last = scene_tf[-1]
    drop = first["body/hammer"][1][0][2] - last["body/hammer"][1][0][2]
    fz = filtered[max(t for t in filtered if t <= t_end)]["force"]["z"]
    assert fz > 4.0 and abs(drop * k - fz) < 0.1 * fz, (drop, k, fz)


def tf_of_pose(p):
    return (np.array([p.position.x, p.position.y, p.position.z]),
            np.array([p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]))
