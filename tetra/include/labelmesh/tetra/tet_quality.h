// Quality measures of a labelled tet mesh: counts and volumes per label, dihedral angles,
// radius-edge ratio, aspect ratio, scaled Jacobian, inverted tets; the FE quality report.
#pragma once

#include <array>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

struct TetMeasures {
  std::int64_t tets = 0;
  std::map<Label, std::int64_t> count_per_label;
  std::map<Label, double> volume_per_label;  // mm^3, signed volumes summed
  // Over all tets with positive volume (0 when there is none):
  double min_dihedral_deg = 0, max_dihedral_deg = 0;  // degrees
  double max_radius_edge = 0;  // circumradius / shortest edge; 0.612 for a regular tet
  std::int64_t inverted = 0;   // tets with non-positive volume
};

TetMeasures measure_tets(const TetMesh& tets);

// Shape of one tet (a, b, c, d positively oriented for a positive volume). Conventions:
//   dihedral angles: the 6 interior angles between faces, degrees (70.53 for a regular tet);
//   radius_edge: circumradius / shortest edge (0.612 regular);
//   aspect_ratio: longest edge / (2 sqrt(6) inradius), 1 for a regular tet, -> inf for a sliver
//     (Verdict's tet aspect ratio);
//   scaled_jacobian: 6 V sqrt(2) / the largest product of the three edge lengths at a corner,
//     1 for a regular tet, 0 for a flat one, negative when inverted (Verdict's definition).
// For a tet of non-positive volume the dihedral angles are 0/180 and radius_edge, aspect_ratio
// are +inf.
struct TetShape {
  double volume = 0;  // mm^3, signed
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  // All six, at the edges between faces (f, g) = (0,1) (0,2) (0,3) (1,2) (1,3) (2,3), face f
  // opposite vertex f; zeros for a tet of non-positive volume.
  std::array<double, 6> dihedral_deg{};
  double radius_edge = 0, aspect_ratio = 0, scaled_jacobian = 0;
  double min_edge = 0, max_edge = 0;  // mm
};
TetShape tet_shape(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// What the passes over every tet need (volume, the extreme dihedral angles, the radius-edge
// ratio), with the same values as tet_shape's, at a third of its cost: two arc cosines instead
// of six (the angle grows with the cosine of the normals), one square root for the edges.
struct TetRange {
  double volume = 0;
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  double radius_edge = 0;
};
TetRange tet_range(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// The FE quality report (report.json "quality"), per label and for the surface.
struct QualityOptions {
  // Targets: a tet is listed in bad_tets when a dihedral angle is below min_dihedral_deg or
  // above max_dihedral_deg (degrees).
  double min_dihedral_deg = 10;
  double max_dihedral_deg = 165;
  std::size_t max_listed = 200;  // bad tets listed (the worst first); all are counted
};

struct LabelQuality {
  Label label = 0;
  std::int64_t tets = 0;
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  std::vector<std::int64_t> dihedral_histogram;  // all 6 angles of every tet, per bin
  double max_radius_edge = 0, max_aspect_ratio = 0, min_scaled_jacobian = 0;
  double edge_median_mm = 0, edge_min_mm = 0, edge_max_mm = 0;  // each edge counted once per label
};

struct BadTet {
  std::int64_t tet = 0;  // index into TetMesh::tets
  Label label = 0;
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  int surface_vertices = 0;  // vertices of the tet that are surface points (0..4)
  int surface_faces = 0;     // faces of the tet that are surface triangles (0..4)
  // Vertices of the tet that are frozen surface points (NodeClass::kFrozen: where regions touch
  // only along a voxel edge or at a corner); 0 when the surface has no node classes.
  int frozen_vertices = 0;
  std::string reason;
};

struct QualityReport {
  std::vector<double> dihedral_bins_deg;  // bin edges, 0 .. 180
  std::vector<LabelQuality> per_label;    // by label
  std::vector<double> triangle_angle_bins_deg;        // 0, 5, .., 180
  std::vector<std::int64_t> triangle_angle_histogram;  // the 3 angles of every surface triangle
  double min_triangle_angle_deg = 0;
  std::vector<BadTet> bad_tets;  // the worst max_listed, worst first
  std::int64_t bad_tets_total = 0;
};

// The dihedral bin edges of the report: 0,5,10,20,...,160,165,170,175,180.
std::vector<double> dihedral_bins_deg();

QualityReport measure_quality(const SurfaceMesh& surface, const TetMesh& tets,
                              const QualityOptions& options = {});

}  // namespace labelmesh::tetra
