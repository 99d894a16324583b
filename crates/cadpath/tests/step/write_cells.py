"""Writes STEP assemblies with OpenCASCADE's STEP writer through OCP (PyPI: cadquery-ocp-novtk),
an exporter independent of cadpath, and prints what each file must read as: every instance's
path, product, world placement and world bounds, computed here from the construction numbers with
plain matrix arithmetic (not by OCCT).

    python write_cells.py OUT_DIR   ->  OUT_DIR/*.step and OUT_DIR/expected.json:
                                         {file: {"unit": ..., "leaves": [...]}}
    python write_cells.py --example examples/cell/cell.step
                                    ->  the shipped example cell (cell.gltf's geometry) as STEP
    python write_cells.py --many 100 crates/cadpath/benches/data/cell100.step
                                    ->  the reader's benchmark cell: 100 instances of ten products

`unicode_x2.step` is `unicode_names.step` with every non-ASCII character of its strings written
as an ISO 10303-21 `\X2\` escape (the writer itself writes UTF-8).

Lengths in the JSON are millimetres; rotations are row-major 3 x 3.
"""

import json
import math
import sys
from pathlib import Path

from OCP.BRep import BRep_Builder
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt, gp_Trsf, gp_Vec
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.STEPCAFControl import STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_AsIs
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDocStd import TDocStd_Document
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Compound
from OCP.XCAFDoc import XCAFDoc_DocumentTool


# --- plain 4 x 4 homogeneous transforms (lists of rows) ---------------------------------------
def mat(rot_axis, angle_deg, t):
    """Rotation about a unit axis through the origin, then translation t (mm)."""
    x, y, z = rot_axis
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    a = math.radians(angle_deg)
    c, s, C = math.cos(a), math.sin(a), 1 - math.cos(a)
    r = [
        [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
        [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
        [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
    ]
    return [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def apply(m, p):
    return [sum(m[i][k] * p[k] for k in range(3)) + m[i][3] for i in range(3)]


IDENTITY = mat((0, 0, 1), 0, (0, 0, 0))


# --- solids: their local geometry and world bounds ------------------------------------------------
class Box:
    """A box of size (a, b, c) mm with its bottom face centred on the origin."""

    def __init__(self, a, b, c):
        self.size = (a, b, c)

    def shape(self):
        a, b, c = self.size
        return BRepPrimAPI_MakeBox(gp_Pnt(-a / 2, -b / 2, 0), a, b, c).Shape()

    def bounds(self, m):
        a, b, c = self.size
        pts = [apply(m, (sx * a / 2, sy * b / 2, z)) for sx in (-1, 1) for sy in (-1, 1) for z in (0, c)]
        return [min(p[i] for p in pts) for i in range(3)], [max(p[i] for p in pts) for i in range(3)]


class Cylinder:
    """A cylinder of radius r and height h mm standing on the origin along +Z."""

    def __init__(self, r, h):
        self.r, self.h = r, h

    def shape(self):
        return BRepPrimAPI_MakeCylinder(self.r, self.h).Shape()

    def bounds(self, m):
        # The two cap centres, each widened by r * sqrt(1 - d_i^2) along axis i (d: the axis).
        p0, p1 = apply(m, (0, 0, 0)), apply(m, (0, 0, self.h))
        d = [m[i][2] for i in range(3)]
        w = [self.r * math.sqrt(max(0.0, 1 - d[i] * d[i])) for i in range(3)]
        return (
            [min(p0[i], p1[i]) - w[i] for i in range(3)],
            [max(p0[i], p1[i]) + w[i] for i in range(3)],
        )


class Frame:
    """No solid: a place target."""

    def shape(self):
        c = TopoDS_Compound()
        BRep_Builder().MakeCompound(c)
        return c

    def bounds(self, m):
        return None


# --- the XCAF document -----------------------------------------------------------------------
def ext(s):
    return TCollection_ExtendedString(s, True)


class Doc:
    def __init__(self):
        self.doc = TDocStd_Document(ext("XmlXCAF"))
        self.tool = XCAFDoc_DocumentTool.ShapeTool_s(self.doc.Main())
        self.products = {}
        self.leaves = []

    def product(self, name, solid):
        if name not in self.products:
            label = self.tool.AddShape(solid.shape(), False)
            TDataStd_Name.Set_s(label, ext(name))
            self.products[name] = (label, solid)
        return self.products[name][0]

    def assembly(self, name):
        label = self.tool.NewShape()
        TDataStd_Name.Set_s(label, ext(name))
        return label

    def place(self, parent, child, instance, m):
        t = gp_Trsf()
        t.SetValues(*[m[i][j] for i in range(3) for j in range(4)])
        comp = self.tool.AddComponent(parent, child, TopLoc_Location(t))
        TDataStd_Name.Set_s(comp, ext(instance))
        return comp

    def write(self, path, unit):
        self.tool.UpdateAssemblies()
        Interface_Static.SetCVal_s("write.step.unit", unit)
        Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
        w = STEPCAFControl_Writer()
        w.SetNameMode(True)
        if not w.Transfer(self.doc, STEPControl_AsIs):
            raise SystemExit(f"transfer failed for {path}")
        if w.Write(str(path)) != IFSelect_RetDone:
            raise SystemExit(f"write failed for {path}")


def leaf(doc, path, product, solid, m):
    doc.leaves.append(
        {
            "path": path,
            "product": product,
            "translation": [m[i][3] for i in range(3)],
            "rotation": [[m[i][j] for j in range(3)] for i in range(3)],
            "bounds": solid.bounds(m),
        }
    )


def rack_cell(names_repeat=False, cup_name="cup", table_name="table"):
    """cell -> table (a box), rack (rotated 30 deg about Z) -> 8 instances of one cup product,
    tray (rotated 180 deg about Z, then tilted 90 deg about X inside) -> holder -> two targets."""
    d = Doc()
    root = d.assembly("cell")
    cup, table, frame = Cylinder(30.0, 90.0), Box(800.0, 1000.0, 40.0), Frame()
    m_table = mat((0, 0, 1), 0, (650.0, 180.0, -40.0))
    d.place(root, d.product(table_name, table), "table", m_table)
    leaf(d, "cell/table", table_name, table, m_table)
    if names_repeat:
        # Two racks, each with cup_1 .. cup_4: instance names repeat, paths do not.
        racks = [("rack_a", mat((0, 0, 1), 30, (450.0, 250.0, 0.0))), ("rack_b", mat((0, 0, 1), -15, (600.0, -200.0, 0.0)))]
        per_rack = 4
    else:
        racks = [("rack", mat((0, 0, 1), 30, (450.0, 250.0, 0.0)))]
        per_rack = 8
    rack_def = d.assembly("rack")
    for k in range(per_rack):
        m_local = mat((0, 0, 1), 10.0 * k, (100.0 * (k % 4), 100.0 * (k // 4), 0.0))
        inst = f"cup_{k + 1}" if names_repeat else f"cup{k + 1}"
        d.place(rack_def, d.product(cup_name, cup), inst, m_local)
    for rack_name, m_rack in racks:
        d.place(root, rack_def, rack_name, m_rack)
        for k in range(per_rack):
            m_local = mat((0, 0, 1), 10.0 * k, (100.0 * (k % 4), 100.0 * (k // 4), 0.0))
            inst = f"cup_{k + 1}" if names_repeat else f"cup{k + 1}"
            leaf(d, f"cell/{rack_name}/{inst}", cup_name, cup, mul(m_rack, m_local))
    tray, holder = d.assembly("tray"), d.assembly("holder")
    m_tray = mat((0, 0, 1), 180, (600.0, -200.0, 0.0))
    m_holder = mat((1, 0, 0), 90, (0.0, 20.0, 10.0))
    d.place(root, tray, "tray", m_tray)
    d.place(tray, holder, "holder", m_holder)
    for k, x in enumerate((-70.0, 70.0)):
        m_t = mat((0, 0, 1), 0, (x, 0.0, 0.0))
        d.place(holder, d.product("target", frame), f"target{k + 1}", m_t)
        leaf(d, f"cell/tray/holder/target{k + 1}", "target", frame, mul(mul(m_tray, m_holder), m_t))
    # A cup lying on its side in the holder: a rotated cylinder's bounds.
    m_side = mat((0, 1, 0), 90, (0.0, 50.0, 0.0))
    d.place(holder, d.product(cup_name, cup), "spare", m_side)
    leaf(d, "cell/tray/holder/spare", cup_name, cup, mul(mul(m_tray, m_holder), m_side))
    return d


def example_cell():
    """The shipped example cell (examples/cell/cell.gltf, written by cadpath's make_cell) as a CAD
    system would export it: Z up, millimetres, one `cup` product placed four times, the tray and
    its four targets a sub-assembly."""
    d = Doc()
    root = d.assembly("cell")
    table, fixture, cup = Box(800.0, 1000.0, 40.0), Box(100.0, 100.0, 150.0), Cylinder(35.0, 90.0)
    tray_plate, frame = Box(300.0, 300.0, 20.0), Frame()
    d.place(root, d.product("table", table), "table", mat((0, 0, 1), 0, (650.0, 0.0, 160.0)))
    d.place(root, d.product("fixture", fixture), "fixture1", mat((0, 0, 1), 0, (850.0, 0.0, 200.0)))
    for k, (x, y) in enumerate([(550.0, 250.0), (650.0, 250.0), (550.0, 350.0), (650.0, 350.0)]):
        d.place(root, d.product("cup", cup), f"cup{k + 1}", mat((0, 0, 1), 0, (x, y, 200.0)))
    tray = d.assembly("tray")
    d.place(root, tray, "tray", mat((0, 0, 1), 0, (600.0, -300.0, 200.0)))
    d.place(tray, d.product("tray_plate", tray_plate), "fixture_tray", IDENTITY)
    for k, (x, y) in enumerate([(-70.0, 70.0), (70.0, 70.0), (-70.0, -70.0), (70.0, -70.0)]):
        d.place(tray, d.product("target", frame), f"target{k + 1}", mat((0, 0, 1), 0, (x, y, 20.0)))
    return d


def many(n):
    """`n` instances of ten products (five boxes, five cylinders) in four sub-assemblies, each
    rotated: the STEP reader's benchmark cell."""
    d = Doc()
    root = d.assembly("cell")
    solids = [Box(40.0 + 10 * k, 30.0 + 5 * k, 20.0 + 8 * k) for k in range(5)]
    solids += [Cylinder(15.0 + 4 * k, 50.0 + 10 * k) for k in range(5)]
    groups = []
    for g in range(4):
        label = d.assembly(f"bay{g + 1}")
        d.place(root, label, f"bay{g + 1}", mat((0, 0, 1), 15.0 * g, (1000.0 * g, 0.0, 0.0)))
        groups.append(label)
    for k in range(n):
        solid = solids[k % len(solids)]
        product = d.product(f"part{k % len(solids)}", solid)
        m = mat((0, 0, 1), 7.0 * k, (120.0 * (k % 5), 120.0 * ((k // 5) % 5), 0.0))
        d.place(groups[k % 4], product, f"p{k + 1}", m)
    return d


def main():
    if sys.argv[1] == "--example":
        example_cell().write(Path(sys.argv[2]), "MM")
        return
    if sys.argv[1] == "--many":
        many(int(sys.argv[2])).write(Path(sys.argv[3]), "MM")
        return
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    cases = {
        "rack_mm.step": (rack_cell(), "MM"),
        "rack_inch.step": (rack_cell(), "INCH"),
        "repeated_names.step": (rack_cell(names_repeat=True), "MM"),
        "unicode_names.step": (rack_cell(cup_name="gobelet é", table_name="Tisch ü 台"), "MM"),
    }
    result = {}
    for name, (doc, unit) in cases.items():
        doc.write(out / name, unit)
        result[name] = {"unit": unit, "leaves": doc.leaves}
    text = (out / "unicode_names.step").read_text(encoding="utf-8")
    escaped = "".join(c if ord(c) < 128 else "\\X2\\%04X\\X0\\" % ord(c) for c in text)
    (out / "unicode_x2.step").write_text(escaped, encoding="ascii")
    result["unicode_x2.step"] = result["unicode_names.step"]
    (out / "expected.json").write_text(json.dumps(result, indent=1), encoding="utf-8")


if __name__ == "__main__":
    main()
