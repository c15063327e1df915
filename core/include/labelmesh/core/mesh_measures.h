// Measures and adjacency of a labelled surface: enclosed volume per label, open edges,
// vertex neighbours. Used by every stage's checks and by the report.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::core {

// Volume (mm^3) enclosed by each non-zero label's boundary, from the signed volumes of the
// triangles: + for labels[0], - for labels[1]. Exact for a closed, consistently oriented region.
std::map<Label, double> enclosed_volume_per_label(const SurfaceMesh& mesh);

// For each non-zero label, the number of edges of its boundary that are used an odd number of
// times by that label's triangles (0 for a closed region). Labels with no open edge are listed
// with 0.
std::map<Label, std::int64_t> open_edges_per_label(const SurfaceMesh& mesh);

// Number of triangles per interface label pair.
std::map<LabelPair, std::int64_t> triangles_per_label_pair(const SurfaceMesh& mesh);

// Compressed adjacency: the neighbours of vertex v are ids[offsets[v] .. offsets[v+1]).
struct Csr {
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> ids;
  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

// Vertex -> distinct neighbouring vertices (through triangle edges), sorted ascending.
Csr vertex_neighbors(const SurfaceMesh& mesh);
// The same from the mesh's vertex_triangles (no second pass over the triangles).
Csr vertex_neighbors(const SurfaceMesh& mesh, const Csr& tris);

// Vertex -> incident triangles, ascending.
Csr vertex_triangles(const SurfaceMesh& mesh);

// The distinct labels of a surface (those appearing in any triangle's label pair, 0 excluded).
std::vector<Label> surface_labels(const SurfaceMesh& mesh);

// Node class counts, indexed by the NodeClass value (5 entries).
std::array<std::int64_t, 5> node_class_counts(const SurfaceMesh& mesh);

}  // namespace labelmesh::core
