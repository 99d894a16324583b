// cellctl's STEP reader: OpenCASCADE's STEP/XCAF reader walked into the flat node list of
// step_shim.h. Every OCCT exception is caught here; nothing throws across the C boundary.

#include "step_shim.h"

#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <BRepBndLib.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <Message_PrinterOStream.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPCAFControl_ExternFile.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TCollection_ExtendedString.hxx>
#include <TDF_Label.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDF_Tool.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopLoc_Location.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <gp_Trsf.hxx>

namespace {

struct Node {
  std::string name, product, path;
  int64_t parent = -1;
  bool group = false;
  bool has_geometry = false;
  gp_Trsf world;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  std::vector<double> vertices;
  std::vector<uint32_t> triangles;
};

struct Failure {
  std::string message;
};

/// Keeps the reader's failure and alarm messages (its syntax errors name the line) instead of
/// printing them.
class Capture : public Message_Printer {
 public:
  std::string first_failures() const {
    std::string out;
    for (size_t i = 0; i < lines_.size() && i < 3; ++i) {
      out += (i ? "; " : "") + lines_[i];
    }
    return out;
  }

 protected:
  void send(const TCollection_AsciiString &text, const Message_Gravity gravity) const override {
    if (gravity >= Message_Fail) {
      std::string line(text.ToCString());
      while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) {
        line.pop_back();
      }
      if (!line.empty()) {
        lines_.push_back(line);
      }
    }
  }

 private:
  mutable std::vector<std::string> lines_;
};

std::string utf8(const TCollection_ExtendedString &s) {
  std::vector<char> buf(static_cast<size_t>(s.LengthOfCString()) + 1, '\0');
  Standard_PCharacter p = buf.data();
  s.ToUTF8CString(p);
  return std::string(buf.data());
}

std::string entry(const TDF_Label &l) {
  TCollection_AsciiString e;
  TDF_Tool::Entry(l, e);
  return e.ToCString();
}

std::string label_name(const TDF_Label &l) {
  Handle(TDataStd_Name) n;
  if (!l.IsNull() && l.FindAttribute(TDataStd_Name::GetID(), n)) {
    return utf8(n->Get());
  }
  return std::string();
}

/// The placed shape's faces, tessellated (the mesh is stored with the shape: repeated instances
/// of one part are meshed once), as world-frame vertices and triangles.
void tessellate(const TopoDS_Shape &shape, const gp_Trsf &world, Node &n) {
  BRepMesh_IncrementalMesh mesher(shape, 0.01, Standard_True, 0.5, Standard_False);
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face &face = TopoDS::Face(ex.Current());
    TopLoc_Location loc;
    Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull()) {
      continue;
    }
    gp_Trsf t = world * loc.Transformation();
    const uint32_t base = static_cast<uint32_t>(n.vertices.size() / 3);
    for (Standard_Integer i = 1; i <= tri->NbNodes(); ++i) {
      gp_Pnt p = tri->Node(i).Transformed(t);
      n.vertices.push_back(p.X());
      n.vertices.push_back(p.Y());
      n.vertices.push_back(p.Z());
    }
    const bool reversed = face.Orientation() == TopAbs_REVERSED;
    for (Standard_Integer i = 1; i <= tri->NbTriangles(); ++i) {
      Standard_Integer a, b, c;
      tri->Triangle(i).Get(a, b, c);
      if (reversed) {
        std::swap(b, c);
      }
      n.triangles.push_back(base + static_cast<uint32_t>(a - 1));
      n.triangles.push_back(base + static_cast<uint32_t>(b - 1));
      n.triangles.push_back(base + static_cast<uint32_t>(c - 1));
    }
  }
}

void walk(const Handle(XCAFDoc_ShapeTool) &st, const TDF_Label &def, const TDF_Label &instance,
          const gp_Trsf &world, const std::string &parent_path, int64_t parent,
          std::vector<Node> &out, int depth, const std::string &externs) {
  if (depth > 64) {
    throw Failure{"the assembly tree is deeper than 64 levels under `" + parent_path +
                  "` (a product that contains itself?)"};
  }
  Node n;
  n.product = label_name(def);
  n.name = instance.IsNull() ? n.product : label_name(instance);
  if (n.name.empty()) {
    n.name = n.product.empty() ? "label" + entry(instance.IsNull() ? def : instance) : n.product;
  }
  n.path = parent_path.empty() ? n.name : parent_path + "/" + n.name;
  n.parent = parent;
  n.world = world;
  if (st->IsAssembly(def)) {
    n.group = true;
    const int64_t self = static_cast<int64_t>(out.size());
    out.push_back(n);
    const std::string path = n.path;
    TDF_LabelSequence components;
    st->GetComponents(def, components, Standard_False);
    for (Standard_Integer i = 1; i <= components.Length(); ++i) {
      const TDF_Label &c = components.Value(i);
      TDF_Label referred;
      if (!st->GetReferredShape(c, referred)) {
        throw Failure{"component `" + label_name(c) + "` of `" + path +
                      "` refers to no product (label " + entry(c) + ")"};
      }
      const gp_Trsf local = st->GetLocation(c).Transformation();
      walk(st, referred, c, world * local, path, self, out, depth + 1, externs);
    }
    return;
  }
  TopoDS_Shape shape = st->GetShape(def);
  Bnd_Box box;
  if (!shape.IsNull()) {
    BRepBndLib::AddOptimal(shape.Moved(TopLoc_Location(world)), box, Standard_False,
                           Standard_False);
  }
  if (box.IsVoid() && !externs.empty()) {
    throw Failure{"`" + n.path + "` (product `" + n.product +
                  "`) has no geometry in this file: the assembly references external file(s) " +
                  externs + " (DOCUMENT_FILE) for it; export the assembly as one file with its "
                  "parts in it"};
  }
  if (!box.IsVoid()) {
    n.has_geometry = true;
    box.Get(n.lo[0], n.lo[1], n.lo[2], n.hi[0], n.hi[1], n.hi[2]);
    tessellate(shape, world, n);
  }
  out.push_back(n);
}

void fill(char *err, size_t len, const std::string &m) {
  if (err == nullptr || len == 0) {
    return;
  }
  const size_t k = m.size() < len - 1 ? m.size() : len - 1;
  std::memcpy(err, m.data(), k);
  err[k] = '\0';
}

}  // namespace

struct CsAssembly {
  double unit_m = 0.001;
  std::vector<Node> nodes;
};

extern "C" CsAssembly *cs_read(const char *path, char *err, size_t err_len) {
  const std::string file = path ? path : "";
  try {
    {
      std::ifstream probe(file, std::ios::binary | std::ios::ate);
      if (!probe) {
        fill(err, err_len, "cannot be opened");
        return nullptr;
      }
      if (probe.tellg() == 0) {
        fill(err, err_len, "the file is empty");
        return nullptr;
      }
    }
    // The reader's progress and warnings go to standard output by default: keep it for the
    // caller's own output, and its failures for the error.
    const Handle(Message_Messenger) &messenger = Message::DefaultMessenger();
    messenger->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    Handle(Capture) capture = new Capture();
    messenger->AddPrinter(capture);
    struct Detach {
      const Handle(Message_Messenger) &m;
      Handle(Capture) c;
      ~Detach() { m->RemovePrinter(c); }
    } detach{messenger, capture};
    STEPCAFControl_Reader reader;
    reader.SetNameMode(Standard_True);
    const IFSelect_ReturnStatus status = reader.ReadFile(file.c_str());
    if (status != IFSelect_RetDone) {
      std::string why = status == IFSelect_RetVoid
                            ? "the file has no STEP data"
                            : "not a readable STEP (ISO 10303-21) file: truncated, a syntax error, "
                              "or another format";
      const std::string said = capture->first_failures();
      if (!said.empty()) {
        why += " (the reader: " + said + ")";
      }
      fill(err, err_len, why);
      return nullptr;
    }
    Handle(XCAFApp_Application) app = XCAFApp_Application::GetApplication();
    Handle(TDocStd_Document) doc;
    app->NewDocument("MDTV-XCAF", doc);
    if (!reader.Transfer(doc)) {
      app->Close(doc);
      fill(err, err_len, "the STEP data has no shape OpenCASCADE could translate");
      return nullptr;
    }
    // Files the assembly names for its parts (DOCUMENT_FILE): a part without geometry of its own
    // is then one whose geometry is in one of them.
    std::string externs;
    {
      const auto &files = reader.ExternFiles();
      for (NCollection_DataMap<TCollection_AsciiString, Handle(STEPCAFControl_ExternFile)>::Iterator
               it(files);
           it.More(); it.Next()) {
        externs += (externs.empty() ? "`" : ", `") + std::string(it.Key().ToCString()) + "`";
      }
    }
    Handle(XCAFDoc_ShapeTool) st = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
    TDF_LabelSequence roots;
    st->GetFreeShapes(roots);
    auto *a = new CsAssembly();
    Standard_Real unit = 0.0;
    if (XCAFDoc_DocumentTool::GetLengthUnit(doc, unit) && unit > 0.0) {
      a->unit_m = unit;
    }
    try {
      for (Standard_Integer i = 1; i <= roots.Length(); ++i) {
        walk(st, roots.Value(i), TDF_Label(), gp_Trsf(), std::string(), -1, a->nodes, 0, externs);
      }
    } catch (const Failure &f) {
      delete a;
      app->Close(doc);
      fill(err, err_len, f.message);
      return nullptr;
    }
    app->Close(doc);
    if (a->nodes.empty()) {
      delete a;
      fill(err, err_len, "the file has no product (no shape to place)");
      return nullptr;
    }
    return a;
  } catch (const Standard_Failure &e) {
    fill(err, err_len,
         std::string("OpenCASCADE failed reading it: ") + e.DynamicType()->Name() + ": " +
             (e.GetMessageString() ? e.GetMessageString() : ""));
  } catch (const std::exception &e) {
    fill(err, err_len, e.what());
  } catch (...) {
    fill(err, err_len, "unknown failure in the STEP reader");
  }
  return nullptr;
}

extern "C" double cs_unit_m(const CsAssembly *a) { return a ? a->unit_m : 0.0; }

extern "C" size_t cs_node_count(const CsAssembly *a) { return a ? a->nodes.size() : 0; }

extern "C" int cs_node(const CsAssembly *a, size_t i, CsNode *out) {
  if (a == nullptr || out == nullptr || i >= a->nodes.size()) {
    return -1;
  }
  const Node &n = a->nodes[i];
  out->name = n.name.c_str();
  out->product = n.product.c_str();
  out->path = n.path.c_str();
  out->parent = n.parent;
  out->group = n.group ? 1 : 0;
  out->has_geometry = n.has_geometry ? 1 : 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      out->placement[r * 4 + c] = n.world.Value(r + 1, c + 1);
    }
    out->placement[r * 4 + 3] = n.world.Value(r + 1, 4);
  }
  for (int k = 0; k < 3; ++k) {
    out->lo[k] = n.lo[k];
    out->hi[k] = n.hi[k];
  }
  out->vertices = n.vertices.data();
  out->vertex_count = n.vertices.size() / 3;
  out->triangles = n.triangles.data();
  out->triangle_count = n.triangles.size() / 3;
  return 0;
}

extern "C" void cs_free(CsAssembly *a) { delete a; }
