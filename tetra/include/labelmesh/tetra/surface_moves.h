// Moves of surface vertices along the surface, to raise the worst dihedral angles of the tets
// around them (issue 9).
//
// Nearly every tet that stays bad after the sliver pass has all four vertices on the surface, so
// nothing inside its region can help it (report.json quality.bad_tets: "2 faces on the
// surface"). Its surface vertices can move, though, without changing the surface's shape: a
// patch vertex (node class domain or interface) towards a point of one of its own triangles, a
// junction-curve vertex (junction or domain-junction, two curve neighbours) along one of its two
// curve edges. The moved vertex stays on the surface (and on its curve) as it was.
//
// A vertex with tets all around it (none of its triangles faces the background, label 0): the
// tets around it fill a ball, and when every one of them keeps its orientation (exact predicate)
// the new tets fill the same ball: nothing else changes, the tets stay a valid mesh, and the
// surface triangles, which are faces of them, meet nothing new.
//
// A vertex on the background (only when `crossing_free` is given): a move is kept only when
// `crossing_free` says that the vertex's triangles, moved, meet no other surface triangle (the
// pipeline passes meshing's exact self-intersection test). That is enough: the tets form a
// complex whose boundary is the background triangles, every tet keeps its orientation, and while
// that boundary stays embedded, every point inside it lies in exactly one tet (the boundary's
// winding number counts the positive tets over a point). So no tet overlaps another, and the tets
// still fill what the surface encloses.
//
// Candidates, per free vertex of a bad tet (a tet with a dihedral angle under min_dihedral_deg or
// over max_dihedral_deg), in rounds: steps of 5, 10, 20, 30 and 45% from where the vertex was
// before the first round towards each corner, edge mid-point and centroid of its triangles as
// they were (a curve vertex: towards its two curve neighbours as they were), so that every moved
// vertex lies on the surface, or its curve, as it was before any move. A
// move is kept when every tet around the vertex keeps its orientation, none of the vertex's
// triangles gets a smallest angle under min(min_triangle_angle_deg, the smallest its triangles
// had), no more of its tets are bad than before, every label's volume stays within
// max_volume_change of what it was (all moves added up), and the worst of (smallest dihedral
// angle, 180 - largest) over its tets rises; the best such candidate is taken (on the
// background, the best of the first four that crossing_free accepts). Vertices are visited in
// ascending id, one after another: the result does not depend on the thread count. A vertex
// that found no move is visited again only once a vertex sharing a tet with it has moved.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

struct SurfaceMoveOptions {
  double min_dihedral_deg = 10.0;   // a tet under this...
  double max_dihedral_deg = 165.0;  // ...or over this is bad
  double min_triangle_angle_deg = 15.0;
  int rounds = 4;
  bool curve_vertices = true;  // junction-curve vertices slide along their curves too
  // The most a label's tet volume may change, all moves added up, relative to it: a move along
  // the surface cuts chords across its curvature.
  double max_volume_change = 1e-4;
  // When set, vertices on the background move too, each move checked with it: true when the
  // given triangles of `surface` (a moved vertex's, at their new positions) meet no other
  // triangle of it except along shared edges and corners.
  std::function<bool(const SurfaceMesh& surface, std::span<const std::int32_t> triangles)> crossing_free;
  // When the caller has checked that `tets` conform to `surface` (SliverPassReport::surface_faces
  // of the same tets): each surface triangle as the ids of its corners among the tets' points.
  // The conformity check is then not run again; null: it is run.
  const std::vector<std::array<std::int32_t, 3>>* surface_faces = nullptr;
};

struct SurfaceMoveReport {
  std::int64_t bad_before = 0, bad_after = 0;
  double min_dihedral_before = 0, max_dihedral_before = 0;
  double min_dihedral_after = 0, max_dihedral_after = 0;
  std::int64_t vertices_moved = 0;  // distinct vertices
  std::int64_t background_vertices_moved = 0;  // of them, on the background
  std::int64_t crossing_vetoes = 0;  // best candidates crossing_free refused
  std::int64_t moves = 0;
  double largest_move_mm = 0;       // from a vertex's position before the first round
  int rounds_run = 0;
};

// Moves vertices of `surface` and the same points of `tets` (which must conform to it: every
// surface point is a tet point at the same position) together, so that they still conform.
// Labels, triangles and tets are unchanged.
Status move_surface_vertices(SurfaceMesh& surface, TetMesh& tets, const SurfaceMoveOptions& options,
                             SurfaceMoveReport* report = nullptr);

}  // namespace labelmesh::tetra
