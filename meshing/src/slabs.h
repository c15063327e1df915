// Slabs of a surface along one axis, for the stages that work block by block (the
// simplification's blocks, simplify/blocks.cpp; the patch relaxation's, patch_relaxation.cpp).
//
// Slab j is [cuts[j-1], cuts[j]) along `axis`, with -inf and +inf at the ends; a vertex lies in
// the slab of its coordinate. Slab j's block holds every triangle that reaches into the closed
// slab [cuts[j-1], cuts[j]]: all that a triangle with its corners in the slab could meet, and the
// whole star of every vertex in the slab. A vertex is pinned in every block when it lies on a
// triangle whose corners lie in different slabs (`crossing`): it is next to another slab's
// vertex, which that slab's block may move. Internal to meshing.
#pragma once

#include <cstdint>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "labelmesh/core/parallel.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

// The axis along which the surface's bounding box is longest.
int longest_axis(const SurfaceMesh& mesh);

// `blocks` - 1 cuts (fewer where they coincide) along `axis` at quantiles of the triangle
// centroids: they depend on the surface only, never on a thread count.
std::vector<double> quantile_cuts(const SurfaceMesh& mesh, int axis, std::int64_t blocks);

struct Slabs {
  int axis = 0;
  std::vector<double> cuts;
  std::vector<std::int32_t> slab;      // per vertex
  std::vector<std::uint8_t> crossing;  // per vertex: pinned in every block
  // Per slab, the triangles that reach into it, in id order: bucket[bucket_begin[j] ..
  // bucket_begin[j + 1]).
  std::vector<std::int64_t> bucket_begin;
  std::vector<std::int32_t> bucket;

  std::int64_t count() const { return static_cast<std::int64_t>(cuts.size()) + 1; }
  std::int32_t slab_of(double x) const;
  // The slab of a triangle's centroid: each triangle is taken from that one slab's block.
  std::int32_t slab_of(const SurfaceMesh& mesh, const Triangle& t) const {
    return slab_of((mesh.points[t[0]][axis] + mesh.points[t[1]][axis] + mesh.points[t[2]][axis]) / 3.0);
  }
  // A vertex a block may move: in slab j and not crossing.
  bool free_in(std::int32_t v, std::int64_t j) const { return slab[v] == j && !crossing[v]; }
};

Slabs make_slabs(const SurfaceMesh& mesh, int axis, std::vector<double> cuts);

// Slabs of about `block_triangles` triangles each along the longest axis, cut at quantiles.
Slabs slabs_of(const SurfaceMesh& mesh, std::int64_t block_triangles);

// Slab j's block of `mesh`: its triangles (local point ids), labels, points, and per local point
// its id in `mesh` (point_ids). `local` is a scratch array of mesh.points.size() entries, all -1
// (reset before return), kept by the caller across blocks (one per worker: a fresh one per block
// of a large surface would zero-fill gigabytes).
void extract_block(const SurfaceMesh& mesh, const Slabs& slabs, std::int64_t j, std::vector<std::int32_t>& local,
                   SurfaceMesh& sub, std::vector<std::int32_t>& point_ids);

// Calls body(j, sub, ids) for every slab j's block, in parallel on `threads` threads
// (core::parallel_for_chunks): `sub` is the block (extract_block), with node_classes kFrozen for
// every vertex that is not free in j and the mesh's class (kInterface without classes) for the
// others; ids[v] is local point v's id in `mesh`. Blocks without triangles are skipped.
template <class Body>
void for_each_block(const SurfaceMesh& mesh, const Slabs& slabs, int threads, Body&& body) {
  tbb::enumerable_thread_specific<std::vector<std::int32_t>> scratch;
  core::parallel_for_chunks(0, slabs.count(), 1, threads, [&](std::int64_t j, std::int64_t, std::int64_t) {
    std::vector<std::int32_t>& local = scratch.local();
    if (local.size() != mesh.points.size()) local.assign(mesh.points.size(), -1);
    SurfaceMesh sub;
    std::vector<std::int32_t> ids;
    extract_block(mesh, slabs, j, local, sub, ids);
    if (sub.triangles.empty()) return;
    sub.node_classes.resize(sub.points.size());
    for (std::size_t v = 0; v < ids.size(); ++v)
      sub.node_classes[v] = !slabs.free_in(ids[v], j) ? NodeClass::kFrozen
                            : mesh.node_classes.empty() ? NodeClass::kInterface
                                                        : mesh.node_classes[ids[v]];
    body(j, sub, ids);
  });
}

}  // namespace labelmesh::meshing::detail
