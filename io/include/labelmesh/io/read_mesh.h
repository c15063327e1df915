// Readers of labelled meshes made by labelmesh or by other tools, for `labelmesh validate`:
// tet meshes (.vtu, .msh, .mesh) and labelled surfaces (.vtp).
#pragma once

#include <cstdint>
#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

struct MeshFile {
  bool has_tets = false;  // true: `tets` holds the mesh; false: `surface` does
  TetMesh tets;
  SurfaceMesh surface;  // label pairs as in SurfaceMesh; node_classes empty
  std::string format;        // "vtu", "vtp", "msh 4.1", "msh 2.2", "medit"
  std::string label_source;  // where the labels came from, e.g. "cell data 'material'"
  std::int64_t ignored_cells = 0;  // cells of other kinds (triangles, lines, ... in a tet mesh)
  LabelTable names;          // label names found in the file (MSH physical names), may be empty
};

// Reads `path` by its extension:
//  .mesh  Medit ASCII: Vertices and Tetrahedra; the label of a tet is its reference number.
//  .msh   Gmsh MSH 4.1 or 2.2 ASCII: 4-node (or 10-node, corners used) tetrahedra; the label is
//         the element's first physical tag (4.1: of its entity), else its elementary tag.
//  .vtu   VTK XML UnstructuredGrid: VTK_TETRA (10) and VTK_QUADRATIC_TETRA (24, corners) cells;
//         labels from cell data "material", else the first one-component integer cell array
//         (e.g. "gmsh:physical", "medit:ref").
//  .vtp   VTK XML PolyData: polygons (fanned into triangles) with the 2-component cell data
//         "labels" (labelmesh's surface.vtp).
// VTK XML data may be ascii, inline base64 binary or appended (raw or base64), little- or
// big-endian, UInt32 or UInt64 headers, uncompressed or vtkZLibDataCompressor. Errors name the
// file: InvalidInput for malformed or unsupported content, IoError when it cannot be read.
StatusOr<MeshFile> read_mesh(const std::string& path);

StatusOr<MeshFile> read_mesh_medit(const std::string& path);
StatusOr<MeshFile> read_mesh_msh(const std::string& path);
StatusOr<MeshFile> read_mesh_vtk_xml(const std::string& path);  // .vtu or .vtp

}  // namespace labelmesh::io
