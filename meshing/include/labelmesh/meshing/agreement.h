// Agreement of a final mesh with the segmentation it was made from, per label: Dice and volume
// difference on the input grid, surface distance to the voxel boundary, and connected components
// (which input components the mesh lost). Works for a labelled tet mesh or a labelled surface,
// from labelmesh or from any other tool.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct AgreementOptions {
  // Worker threads; 0 = hardware concurrency. The result does not depend on it.
  int threads = 0;
  // Connectivity of the input's voxel components: 6 (faces) or 26 (faces, edges, corners).
  int connectivity = 6;
};

struct DistanceStats {
  double mean = 0, hd95 = 0, max = 0;  // mm; infinity when one side is empty
};

struct LostComponent {
  std::int64_t voxels = 0;
  Vec3 centroid_mm{0, 0, 0};  // physical centroid of its voxel centres
  std::array<std::int64_t, 3> index_min{0, 0, 0}, index_max{0, 0, 0};  // voxel index bounding box
};

struct LabelAgreement {
  Label label = 0;
  std::int64_t input_voxels = 0;    // voxels of the label in the input
  std::int64_t mesh_voxels = 0;     // voxel centres inside the label's mesh region
  std::int64_t overlap_voxels = 0;  // both
  double dice = 0;                  // 2 overlap / (input + mesh); 0 when both are empty
  double input_volume_mm3 = 0;      // input_voxels x voxel volume
  double mesh_volume_mm3 = 0;       // sum of |tet volumes|, or the volume the surface encloses
  double volume_difference_percent = 0;  // 100 (mesh - input) / input; 0 when input is empty
  // Symmetric: mean over the samples of both directions, HD95 the larger of the two directed
  // 95th percentiles, max the Hausdorff distance. mesh_to_voxels / voxels_to_mesh: one direction.
  DistanceStats distance, mesh_to_voxels, voxels_to_mesh;
  std::int64_t mesh_samples = 0;    // surface samples measured (vertices + triangle centroids)
  std::int64_t boundary_faces = 0;  // voxel boundary faces of the label
  std::int64_t input_components = 0;
  // Tets: regions of the label's tets connected through shared faces. Surfaces: pieces of the
  // label's triangles connected across edges that exactly two of them share.
  std::int64_t mesh_components = 0;
  std::vector<LostComponent> lost_components;  // input components with no voxel centre in the mesh region
};

struct AgreementReport {
  std::string source;             // "tets" or "surface"
  std::string voxelisation;       // one sentence: method and tie rule
  std::string distance_sampling;  // one sentence
  int connectivity = 6;
  std::vector<LabelAgreement> per_label;  // ascending label: every input label and every mesh label
  std::vector<Label> labels_missing;      // in the input, absent from the mesh
  std::vector<Label> labels_extra;        // in the mesh, absent from the input
  // Voxel centres claimed by more than one tet (or inside several labels' surfaces): 0 for a
  // conforming mesh. The tie goes to the lowest tet index (smallest label for surfaces).
  std::int64_t overlapping_voxels = 0;
  // Tets (surface lines) that could not be used: degenerate tets, or rays that cross a label's
  // surface an odd number of times (an open surface).
  std::int64_t degenerate_tets = 0;
  std::int64_t odd_crossing_lines = 0;
  double seconds = 0;                     // wall time of the computation
  // Its parts: voxelisation and counts; voxel boundary and distances; components (input
  // components and, for tets, the face matching that also gives the interface surface).
  double voxelise_seconds = 0, distance_seconds = 0, components_seconds = 0;
};

// Agreement of a labelled tet mesh (tets of label 0 are ignored) with `volume`. The interface
// surface measured for distances is made of the tet faces between different labels (and the
// faces on the mesh boundary).
AgreementReport agreement_with_tets(const LabelVolume& volume, const TetMesh& tets,
                                    const AgreementOptions& options = {});

// Agreement of a labelled surface (label pairs as in SurfaceMesh; each label's triangles must
// close its region) with `volume`.
AgreementReport agreement_with_surface(const LabelVolume& volume, const SurfaceMesh& surface,
                                       const AgreementOptions& options = {});

// Building blocks (also used by the tests).

// The label of the tet containing each voxel centre of `grid` (0 where none), indexed as
// grid.labels. Exact orientation predicates on the physical voxel centres; a centre on a face is
// given to the side it would be on after moving it by (d, d^2, d^3) for an infinitesimal d > 0,
// so each centre lies in exactly one tet of a conforming mesh. `overlaps` (may be null) receives
// the number of extra claims (centres inside several tets), `degenerate` the skipped flat tets.
std::vector<Label> voxelise_tets(const LabelVolume& grid, const TetMesh& tets, int threads,
                                 std::int64_t* overlaps = nullptr, std::int64_t* degenerate = nullptr);

// The label whose closed surface contains each voxel centre (0 where none): ray parity along
// the image's first axis in continuous index coordinates, a ray crossing a triangle's edge or
// vertex counted once (exact 2D orientation with a symbolic perturbation), a centre on a
// triangle counted as inside. A centre inside several labels goes to the smallest.
std::vector<Label> voxelise_surface(const LabelVolume& grid, const SurfaceMesh& surface, int threads,
                                    std::int64_t* overlaps = nullptr, std::int64_t* odd_lines = nullptr);

// The faces of `tets` between tets of different labels, and those on the mesh boundary, with
// label pairs as in SurfaceMesh (background 0 outside). Points are tets.points (unused ones
// included). `components` (may be null) receives the connected tet regions per label (tets of a
// label connected through shared faces), as a sorted list of (label, count). The faces are
// matched in passes of at most about `faces_per_pass` faces (0: 4 M; the output is the same for
// any value).
SurfaceMesh tet_interface_surface(const TetMesh& tets,
                                  std::vector<std::pair<Label, std::int64_t>>* components = nullptr,
                                  std::int64_t faces_per_pass = 0);

}  // namespace labelmesh::meshing
