// Writers for the labelled interface surface (SurfaceMesh). Each writes plain to `path` (the
// pipeline passes OutputSet::stage() paths) and returns IoError "<path>: <reason>" on failure, or
// InvalidInput when the mesh arrays are inconsistent. Coordinates are written as given (physical
// mm, LPS). Label names come from `table`; unnamed labels are "label_<value>", an unnamed 0 is
// "background". Sanitised names keep only [A-Za-z0-9_] and start with a letter.
#pragma once

#include <string>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"
#include "labelmesh/io/output_set.h"

namespace labelmesh::io {

// VTK XML PolyData (VTK 9.1 reads it; raw appended binary, header_type UInt64, little endian).
// Points Float64; Polys (triangles only); cell data `labels` Int32 x 2 = mesh.labels; point data
// `node_class` UInt8 = mesh.node_classes (omitted when empty); field data `label_values` (Int32)
// and `label_names` (String) for the labels present, 0 included.
Status write_surface_vtp(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table);

// Legacy VTK 4.2 binary POLYDATA with the same points, triangles, `labels` (int, 2 components)
// and `node_class` (unsigned_char) arrays; readable by VTK and meshio.
Status write_surface_vtk(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table);

// Wavefront OBJ: one group ("g") per interface label pair in ascending pair order, named
// "<name0>__<name1>" from sanitised names, e.g. liver__background. 1-based vertex ids.
Status write_surface_obj(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table);

// Binary little-endian PLY: vertex x y z (double) [+ node_class (uchar)], face vertex_indices
// (list uchar int) + label0 label1 (int) = mesh.labels.
Status write_surface_ply(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table);

// One closed binary STL per non-zero label: that label's boundary triangles, oriented outward
// (triangles where the label is labels[1] are flipped), staged in `outputs` as
// "labels/<sanitised name>.stl" (made unique by appending "_<value>"). Returns the relative names
// written, in ascending label order. Coordinates are stored as float32 (STL has nothing else).
StatusOr<std::vector<std::string>> write_label_stls(OutputSet& outputs, const SurfaceMesh& mesh,
                                                    const LabelTable& table);

}  // namespace labelmesh::io
