// The closed pieces of the regions of a labelled non-manifold surface: every triangle has two
// sides (behind it: labels[t][0]; in front: labels[t][1]); two sides belong to one piece when
// they face the same wedge of space around an edge. A piece is one connected boundary sheet of
// one volumetric component of one label (a component with a cavity has two pieces: its outer
// boundary and the cavity wall). Regions that touch only along an edge or at a vertex stay apart.
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct SideComponents {
  // Piece of side s of triangle t at s = 2 t (behind) and s = 2 t + 1 (in front).
  std::vector<std::int32_t> piece_of_side;
  std::vector<Label> piece_label;  // label of each piece
  // The first side (in side order) whose label differs from that of the first side of its set,
  // and that first label; -1 when every set is of one label (a closed, consistent surface).
  std::int64_t mixed_side = -1;
  Label mixed_with = 0;
  std::int32_t count() const { return static_cast<std::int32_t>(piece_label.size()); }
};

// Pieces from the wedges around every edge (incident triangles sorted by angle about the edge).
// Deterministic: pieces are numbered in order of their first side. Cost O(n log n).
// The surface must be closed and consistently labelled for the pieces to be meaningful; sides of
// one piece that carry different labels are kept apart by label (no error is raised here).
SideComponents side_components(const SurfaceMesh& mesh);
// The same from the mesh's vertex_triangles (core/mesh_measures.h), when the caller has them.
struct Csr;
SideComponents side_components(const SurfaceMesh& mesh, const Csr& tris);

}  // namespace labelmesh::core
