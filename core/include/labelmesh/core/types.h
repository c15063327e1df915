// Plain types that cross module boundaries: a label volume, a labelled surface, a tet mesh.
// Coordinates are physical millimetres in ITK's LPS frame unless a comment says otherwise.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace labelmesh {

using Label = std::int32_t;  // 0 = background; materials are 1 .. 2^31-1
using Vec3 = std::array<double, 3>;
using Triangle = std::array<std::int32_t, 3>;  // vertex ids, counter-clockwise seen from the front
using Tet = std::array<std::int32_t, 4>;       // vertex ids, positive orientation
using LabelPair = std::array<Label, 2>;        // [0] behind the triangle, [1] where its normal points

// Called with a fraction in [0, 1] as a long stage makes progress. May be empty.
using ProgressCallback = std::function<void(double fraction)>;

// A 3D label image. Voxel (i, j, k) is labels[i + dims[0] * (j + dims[1] * k)].
// The physical position of voxel centre (i, j, k) is origin + direction * (spacing .* (i, j, k)),
// where direction is a row-major 3x3 matrix whose columns are the image axes (ITK convention).
struct LabelVolume {
  std::array<std::int64_t, 3> dims{0, 0, 0};
  Vec3 spacing{1.0, 1.0, 1.0};  // mm
  Vec3 origin{0.0, 0.0, 0.0};   // mm, LPS
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<Label> labels;

  std::size_t voxel_count() const {
    return static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) *
           static_cast<std::size_t>(dims[2]);
  }
  std::size_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k));
  }
  // Label at (i, j, k); 0 (background) outside the image.
  Label at(std::int64_t i, std::int64_t j, std::int64_t k) const {
    if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2]) return 0;
    return labels[index(i, j, k)];
  }
  // Physical position (mm, LPS) of a continuous index (voxel centres at integers).
  Vec3 index_to_physical(double i, double j, double k) const {
    const double a = i * spacing[0], b = j * spacing[1], c = k * spacing[2];
    return {origin[0] + direction[0] * a + direction[1] * b + direction[2] * c,
            origin[1] + direction[3] * a + direction[4] * b + direction[5] * c,
            origin[2] + direction[6] * a + direction[7] * b + direction[8] * c};
  }
  // Determinant of the direction matrix (+1 or -1 for a proper image).
  double direction_determinant() const {
    const auto& d = direction;
    return d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) +
           d[2] * (d[3] * d[7] - d[4] * d[6]);
  }
  // Volume of one voxel in mm^3.
  double voxel_volume() const {
    double det = direction_determinant();
    return spacing[0] * spacing[1] * spacing[2] * (det < 0 ? -det : det);
  }
};

// Node classes of the paper (Reitinger et al. 2005, section 3.2.2), plus frozen vertices.
// The integer values are part of the output contract (point data `node_class` in surface.vtp).
enum class NodeClass : std::uint8_t {
  kDomain = 0,          // D: on the boundary between one material and the background
  kInterface = 1,       // I: between exactly two materials
  kJunction = 2,        // J: where three or more materials meet, no background
  kDomainJunction = 3,  // DJ: where two or more materials meet the background
  kFrozen = 4,          // regions touch only through an edge or corner here; never moved
};

// An indexed triangle set, possibly non-manifold. Every triangle is an interface between two
// labels: labels[t][0] behind it, labels[t][1] in front (where its normal points). Convention
// (as VTK SurfaceNets): background (0) is always [1]; between two materials the smaller is [0].
// So every triangle is outward-facing for the region labels[t][0].
struct SurfaceMesh {
  std::vector<Vec3> points;
  std::vector<Triangle> triangles;
  std::vector<LabelPair> labels;        // one per triangle
  std::vector<NodeClass> node_classes;  // one per point, or empty when not classified
};

// Name and colour of a label, from a label table or the segmentation file itself.
struct LabelInfo {
  std::string name;                  // empty when unknown; writers then use "label_<value>"
  std::array<double, 3> color{-1, -1, -1};  // RGB in [0, 1]; negative when unknown
};
using LabelTable = std::map<Label, LabelInfo>;

// A tetrahedral mesh; every tet carries the input label of the region it fills.
struct TetMesh {
  std::vector<Vec3> points;
  std::vector<Tet> tets;
  std::vector<Label> labels;  // one per tet
};

}  // namespace labelmesh
