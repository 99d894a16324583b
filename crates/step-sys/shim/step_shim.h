/* The C interface of cellctl's STEP reader (OpenCASCADE's STEP/XCAF reader behind it).
 *
 * cs_read reads one file into a flat list of assembly nodes in the order of a depth-first walk
 * from the file's top-level shapes: sub-assemblies (group = 1) before their components, each
 * component's placement composed from its parents'. Lengths are in the reader's length unit
 * (unit_m metres each). Every string is UTF-8 and lives as long as the assembly. Nothing throws
 * across this boundary: a failure is a NULL assembly and a message in err. */
#ifndef CELLCTL_STEP_SHIM_H
#define CELLCTL_STEP_SHIM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct CsAssembly CsAssembly;

typedef struct CsNode {
  /* The instance's name (the component's, or the product's for a top-level shape). */
  const char *name;
  /* The product (part or sub-assembly definition) it is an instance of. */
  const char *product;
  /* Instance names from the top down, '/'-separated. */
  const char *path;
  /* Index of the parent node, or -1 at the top. */
  int64_t parent;
  /* 1 for a sub-assembly (its placement composes into its components; no geometry of its own). */
  int32_t group;
  /* 1 when the node has solid geometry (its bounds and mesh below). */
  int32_t has_geometry;
  /* World placement, row-major 3 x 4 (rotation | translation), translation in the unit. */
  double placement[12];
  /* Exact bounds of the placed geometry (world frame, the unit). */
  double lo[3];
  double hi[3];
  /* The placed geometry's tessellation: vertex_count xyz triples (world frame, the unit) and
   * triangle_count vertex-index triples. */
  const double *vertices;
  size_t vertex_count;
  const uint32_t *triangles;
  size_t triangle_count;
} CsNode;

/* Reads `path`; NULL on failure with a message (what was wrong, and where in the file) in err. */
CsAssembly *cs_read(const char *path, char *err, size_t err_len);
/* Metres per length unit of every node. */
double cs_unit_m(const CsAssembly *a);
size_t cs_node_count(const CsAssembly *a);
/* Node i (0 on success, -1 when i is out of range). */
int cs_node(const CsAssembly *a, size_t i, CsNode *out);
void cs_free(CsAssembly *a);

#ifdef __cplusplus
}
#endif

#endif
