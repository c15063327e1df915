// Surface edges that make slivers: where a tet on the surface is flat, a vertex of it usually
// lies inside the diametral ball of one of its surface edges (it sees the edge at more than 90
// degrees). TetGen must keep that edge (-Y), so the tet stays; splitting the edge at its
// mid-point (meshing::split_edges, which does not change the surface's shape) removes the
// encroachment, as Delaunay refinement splits encroached boundary segments.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

// The surface edges (pairs of surface vertex ids, smaller first, sorted) of tets with a dihedral
// angle under min_dihedral_deg or over max_dihedral_deg that another vertex of the same tet sees
// at more than 90 degrees. Tet points are matched to surface points by position (the tets of
// tetrahedralize keep the surface's points exactly).
std::vector<std::array<std::int32_t, 2>> encroached_edges_of_bad_tets(const SurfaceMesh& surface, const TetMesh& tets,
                                                                      double min_dihedral_deg, double max_dihedral_deg);

}  // namespace labelmesh::tetra
