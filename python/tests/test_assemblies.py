"""CAD assemblies as exporters write them: glTF files written here by trimesh (an independent
exporter from PyPI) with sub-assemblies three levels deep, rotated groups, a file in millimetres
and unnamed nodes, planned through the wheel. Expected positions are computed here from the
transforms the test gave trimesh, not by the project's importer."""

import math

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from cellctl import cad  # noqa: E402

CUP_H = 0.09


def rot_z(deg):
    t = np.eye(4)
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    t[:2, :2] = [[c, -s], [s, c]]
    return t


def trans(x, y, z):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def build(path, scale=1.0, unnamed_obstacle=False):
    """The cell, Z up: world → cell → left rack (rotated 90°) → row → cups; world → cell → tray
    group (rotated −30°) → targets; a lamp box on its own at the side (matches no role).
    Returns {name: world transform} as given to trimesh (in metres)."""
    s = trimesh.Scene()
    world = {}

    def group(name, parent, t):
        s.graph.update(frame_from=parent, frame_to=name, matrix=t)
        world[name] = world.get(parent, np.eye(4)) @ t

    def box(name, parent, t, extents):
        m = trimesh.creation.box(extents=np.asarray(extents) * scale)
        # trimesh boxes are centred: lift so the node origin is the bottom centre.
        m.apply_translation([0, 0, extents[2] * scale / 2])
        s.add_geometry(m, node_name=name, geom_name=name + "_mesh", parent_node_name=parent, transform=scaled(t))
        world[name] = world.get(parent, np.eye(4)) @ t

    def scaled(t):
        u = t.copy()
        u[:3, 3] *= scale
        return u

    s.graph.update(frame_from=s.graph.base_frame, frame_to="cell", matrix=np.eye(4))
    world["cell"] = np.eye(4)
    g = lambda name, parent, t: (s.graph.update(frame_from=parent, frame_to=name, matrix=scaled(t)),
                                 world.__setitem__(name, world[parent] @ t))
    g("rack", "cell", trans(0.55, 0.30, 0.05) @ rot_z(90))
    g("row", "rack", trans(0.0, -0.05, 0.0))
    box("cup1", "row", trans(0.0, 0.0, 0.0), [0.06, 0.06, CUP_H])
    box("cup2", "row", trans(0.10, 0.0, 0.0), [0.06, 0.06, CUP_H])
    g("tray", "cell", trans(0.55, -0.30, 0.05) @ rot_z(-30))
    g("target1", "tray", trans(0.0, 0.05, 0.0))
    g("target2", "tray", trans(0.0, -0.05, 0.0))
    lamp_name = None if unnamed_obstacle else "lamp"
    box(lamp_name or "anon", "cell", trans(0.9, 0.6, 0.0), [0.05, 0.05, 0.3])
    data = s.export(file_type="glb")
    path.write_bytes(data)
    return world


def cell(tmp_path, glb, unit="m", unmatched=None):
    roles = f'unmatched = "{unmatched}"\n' if unmatched else ""
    text = f"""
job = "NESTED"
assembly = "{glb.name}"
up_axis = "z"
unit = "{unit}"
[robot]
tcp_z_m = 0.10
[roles]
pick = "cup*"
place = "target*"
obstacles = []
{roles}[motion]
approach_mm = 100.0
"""
    p = tmp_path / "cell.toml"
    p.write_text(text)
    return p


def expected_pick_place(world, frame_xyz):
    """Pick: top centre of each cup; place: the target origin + cup height (tool down), in the
    controller's robot frame (the HP6's base link, `frame_xyz` above the mounting face)."""
    out = {}
    for cup, target in (("cup1", "target1"), ("cup2", "target2")):
        top = world[cup] @ np.array([0, 0, CUP_H, 1.0])
        at = world[target] @ np.array([0, 0, CUP_H, 1.0])
        out[cup] = ((top[:3] - frame_xyz) * 1e3, (at[:3] - frame_xyz) * 1e3, target)
    return out


@pytest.mark.parametrize("scale,unit", [(1.0, "m"), (1000.0, "mm")])
def test_nested_rotated_groups_plan_with_composed_transforms(tmp_path, scale, unit):
    glb = tmp_path / "cell.glb"
    world = build(glb, scale=scale)
    p = cad.plan(cell(tmp_path, glb, unit=unit), rate_hz=20)
    frame = np.asarray(p.robot_frame_xyz_m)
    want = expected_pick_place(world, frame)
    got = {x["name"]: x for x in p.parts}
    assert set(got) == {"cup1", "cup2"}
    for cup, (pick, place, target) in want.items():
        assert got[cup]["target"] == target
        assert np.allclose(got[cup]["pick"][:3], pick, atol=1e-3), (cup, got[cup]["pick"], pick)
        assert np.allclose(got[cup]["place"][:3], place, atol=1e-3), (cup, got[cup]["place"], place)
        # tool straight down at both
        for pose in (got[cup]["pick"], got[cup]["place"]):
            assert abs(abs(pose[3]) - 180.0) < 1e-6 and abs(pose[4]) < 1e-6, pose


def test_unmatched_leaf_meshes_are_obstacles_or_refused(tmp_path, cellctl_bin):
    import json
    import subprocess

    glb = tmp_path / "cell.glb"
    build(glb)
    out = subprocess.run([cellctl_bin, "plan", str(cell(tmp_path, glb)), "--json"],
                         capture_output=True, text=True, check=True)
    u = json.loads(out.stdout)["unmatched"]
    assert [(x["name"], x["treated_as"]) for x in u] == [("lamp", "obstacle")], u
    assert "cell/lamp" in u[0]["origin"], u
    # Groups (cell, rack, row, tray) are neither parts nor unmatched.
    assert all(x["name"] not in ("cell", "rack", "row", "tray") for x in u)
    bad = subprocess.run([cellctl_bin, "plan", str(cell(tmp_path, glb, unmatched="error"))],
                         capture_output=True, text=True)
    assert bad.returncode == 1
    assert "`lamp`" in bad.stderr and "glTF node `cell/lamp`" in bad.stderr, bad.stderr
    assert "URDF" not in bad.stderr, bad.stderr


def test_an_unnamed_leaf_is_named_by_its_index_and_becomes_an_obstacle(tmp_path, cellctl_bin):
    import json
    import subprocess

    glb = tmp_path / "cell.glb"
    build(glb)
    scene = trimesh.load(glb, force="scene")
    files = trimesh.exchange.gltf.export_gltf(scene, embed_buffers=True)
    doc = json.loads(files["model.gltf"])
    lamp = [i for i, n in enumerate(doc["nodes"]) if n.get("name") == "lamp"]
    assert len(lamp) == 1
    del doc["nodes"][lamp[0]]["name"]
    gltf = tmp_path / "anon.gltf"
    gltf.write_text(json.dumps(doc))
    out = subprocess.run([cellctl_bin, "plan", str(cell(tmp_path, gltf)), "--json"],
                         capture_output=True, text=True, check=True)
    u = json.loads(out.stdout)["unmatched"]
    assert [(x["name"], x["treated_as"]) for x in u] == [(f"node{lamp[0]}", "obstacle")], u
