// Wedge order around non-manifold edges. Where three or more triangles share an edge, the space
// around the edge is cut into wedges; the two triangle sides facing one wedge must carry the same
// label. Geometry that folds one triangle past another around the edge (which no pairwise
// intersection test sees, since the triangles only share the edge) breaks this: the regions then
// overlap near the edge and no valid tet mesh exists.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

// One triangle on an edge a-b: the position of its third vertex, whether it runs a -> b in its
// own vertex order, and its label pair.
struct EdgeFanEntry {
  Vec3 third;
  bool forward;
  LabelPair labels;
};

// The storage-free form: true when the fan around the edge from pa to pb is in label order and,
// when min_wedge_rad > 0, no wedge between consecutive triangles is narrower than that (radians;
// also checked for two-triangle edges). A fan with fewer than two (or, without an angle bound,
// three) triangles is always consistent.
bool wedges_consistent(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan,
                       double min_wedge_rad = 0);

// The fan of two or more triangles in one sort: -1 when out of label order (or a zero-length edge,
// or a first triangle on the axis), 2 when in order and, with min_wedge_rad > 0, no wedge is
// narrower than that, else 1. The same as wedges_consistent without and then with the bound.
int fan_order_state(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan, double min_wedge_rad);

// True when the triangles `tris` (all containing the edge a-b) are ordered consistently with
// their labels around the edge. Edges with fewer than three triangles are always consistent.
bool edge_wedges_consistent(const SurfaceMesh& mesh, std::int32_t a, std::int32_t b,
                            std::span<const std::int32_t> tris);

// Every edge (a < b) of the mesh with three or more triangles whose wedges are inconsistent.
std::vector<std::array<std::int32_t, 2>> find_wedge_violations(const SurfaceMesh& mesh);

// A wedge of one label's region around an edge: between two consecutive triangles on the edge
// (for an edge with two triangles, the region's inner dihedral angle there). Every tet of that
// label on the edge has a dihedral angle at most angle_deg, whatever the tet mesher does, so
// narrow wedges bound the tets' quality from the surface alone.
struct Wedge {
  std::int32_t a, b;  // the edge, a < b
  Label label;        // the region filling the wedge (never 0)
  double angle_deg;
};

// One wedge of a fan: between the fan entries `before` and `after` (consecutive by angle about
// the edge axis a -> b, `after` at the larger angle), filled by `label`, `angle_rad` wide.
struct FanWedge {
  std::uint32_t before, after;
  Label label;
  double angle_rad;
};

// The wedges of a fan of two or more triangles, in angle order, into `out`. False (out empty)
// for a zero-length edge or a first triangle on the axis.
bool fan_wedges(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan, std::vector<FanWedge>& out);

// The wedges of non-background labels narrower than max_deg around every edge with two or more
// triangles, narrowest first. Assumes consistent wedge order (find_wedge_violations empty).
std::vector<Wedge> narrow_wedges(const SurfaceMesh& mesh, double max_deg);

// What narrow_wedges(mesh, max_deg) gives, from its result `before` on the same triangles with
// only the vertices `moved` at other positions since: the wedges on the edges of the triangles
// around them are measured again, the others kept. vertex_tris: core::vertex_triangles(mesh).
std::vector<Wedge> narrow_wedges_after_moves(const SurfaceMesh& mesh, double max_deg, const std::vector<Wedge>& before,
                                             const std::vector<std::int32_t>& moved, const core::Csr& vertex_tris);

}  // namespace labelmesh::meshing
