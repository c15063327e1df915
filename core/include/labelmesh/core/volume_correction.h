// Restores the volume enclosed by every closed piece of a labelled surface after its points were
// moved (by smoothing), by offsetting domain and interface nodes along their normals.
#pragma once

#include <vector>

#include "labelmesh/core/side_components.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct VolumeCorrectionOptions {
  int rounds = 8;                // Newton-like rounds; each re-measures the volumes
  double tolerance = 1e-7;       // stop when every piece is within this relative volume error
  double max_step_edges = 0.5;   // per round, no node moves more than this x the mean edge length
  int threads = 0;
};

// Signed volume enclosed by each piece (mm^3): positive for the outer boundary of a component,
// negative for a cavity wall seen from the component around it.
std::vector<double> piece_volumes(const SurfaceMesh& mesh, const SideComponents& pieces);

// Moves domain and interface nodes of `mesh` so that piece_volumes(mesh) approaches `target`.
// A node is moved when all its triangles separate the same two pieces; it moves by
// (c_P - c_Q) along its unit area-weighted normal, where P is behind and Q in front, and the
// offsets c (c = 0 for background pieces) solve the linearised system sum_v w_v (c_P - c_Q) =
// deficit_P (w_v = a third of the node's area vector length), assembled once per round over the
// graph of touching pieces and solved by Jacobi-preconditioned conjugate gradients.
// Returns the largest remaining relative volume error over pieces (of non-background labels).
double correct_piece_volumes(SurfaceMesh& mesh, const SideComponents& pieces,
                             const std::vector<double>& target,
                             const VolumeCorrectionOptions& options = {});
// The same with the mesh's vertex_triangles (core/mesh_measures.h), when the caller has them.
struct Csr;
double correct_piece_volumes(SurfaceMesh& mesh, const SideComponents& pieces,
                             const std::vector<double>& target, const Csr& tris,
                             const VolumeCorrectionOptions& options = {});

}  // namespace labelmesh::core
