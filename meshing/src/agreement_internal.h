// Pieces of the agreement computation shared by its files (internal to meshing/).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "labelmesh/meshing/agreement.h"

namespace labelmesh::meshing::detail {

// A face of the voxel grid: between voxel (i, j, k) and (i, j, k) + e_axis; i, j or k may be -1
// (the face on the image border, outside counts as background).
struct VoxelFace {
  std::int32_t i, j, k;
  std::int32_t axis;
};

// The voxel boundary of every non-zero label: faces between voxels of different labels.
struct BoundaryFaces {
  std::vector<Label> labels;                   // ascending
  std::vector<std::vector<VoxelFace>> faces;   // per entry of labels
};
BoundaryFaces voxel_boundary_faces(const LabelVolume& volume);

// Distances (mm) between a label's voxel boundary faces and its mesh triangles, both ways:
// samples of the mesh (each used vertex once and each triangle's centroid) to the nearest face
// (a rectangle in physical space), and each face's centre to the nearest triangle. Fills
// distance, mesh_to_voxels, voxels_to_mesh, mesh_samples and boundary_faces of `out`.
void label_distances(const LabelVolume& volume, const std::vector<VoxelFace>& faces, const SurfaceMesh& mesh,
                     const std::vector<std::int32_t>& triangles, int threads, LabelAgreement& out);

// A connected component of one label in the input.
struct VoxelComponent {
  Label label = 0;
  std::int64_t voxels = 0;
  std::int64_t hit = 0;  // voxels whose centre lies in the mesh region of the same label
  std::array<double, 3> index_sum{0, 0, 0};
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
};
// Components of every non-zero label (connectivity 6 or 26), in scan order of their first voxel.
std::vector<VoxelComponent> voxel_components(const LabelVolume& volume, const std::vector<Label>& mesh_labels,
                                             int connectivity);

// Connected pieces of each label's surface: its triangles joined across edges that exactly two
// of them share (pieces touching along an edge or at a vertex stay apart, like 6-connectivity).
std::map<Label, std::int64_t> surface_components(const SurfaceMesh& surface);

}  // namespace labelmesh::meshing::detail
