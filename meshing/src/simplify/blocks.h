// Block-wise simplification (internal to meshing; simplify_surface calls it for surfaces of more
// than SimplifyOptions::block_triangles triangles).
//
// The surface is cut into slabs along its longest axis at quantiles of the triangle centroids
// (the cut depends on the surface and block_triangles only, never on the thread count). Each
// slab's block holds every triangle that reaches into the slab; a vertex is pinned (frozen for
// that run) when it lies outside the slab or shares a triangle with a vertex outside it. Then:
// - a collapse removes a free vertex, whose neighbours all lie in the slab, joins its neighbours
//   to the kept one and places that one inside the slab (a placement outside it is refused): a
//   free vertex never leaves the slab nor gains a neighbour outside it, so
//   every triangle a block makes has all its corners in the slab (half-open along the axis),
//   and blocks' new triangles cannot meet;
// - every triangle that could meet a new triangle reaches into the slab, so it is in the block
//   (as it was, or as the block changed it), and the self-intersection guard sees it; so do the
//   wedge-order and link checks, as every star they read is whole;
// - a triangle is taken from the block whose slab holds its centroid, so each one appears once.
// A block may run without the per-collapse self-intersection search and have its result
// checked as a whole instead (the validator's exact check; the argument above says every
// crossing it could make is between its own triangles); a result that crosses itself is thrown
// away and the block runs again from its input, searching only in zones around the crossings
// found (twice at most, then everywhere). Two probe blocks decide, before the others start,
// whether that pays: when both had to run again, the others search everywhere from the start
// (on itk_KmeansT1PrelimSeg and TotalSegmentator fast every block crosses).
// Each block of the first pass stops at twice its share of the target. A second pass of blocks
// (SimplifyOptions::second_pass; when the merged surface still makes two blocks or more) cuts
// the merged surface in the middle of the first pass' slabs, so that the first pass' seams,
// pinned there, now lie inside a block; each of its blocks starts from the quadrics and
// original points its vertices carry and stops at 1.25 times its share. One last run over the
// merged surface, with every vertex's quadric carried over from its block (errors keep being
// measured against the original planes), removes the rest in the order of its errors over the
// whole surface. Unless both probes crossed, the second pass' blocks too go without the
// per-collapse search (except in the first pass' zones in their slab) and are checked as a
// whole; the last run does so only when no block crossed, and otherwise searches everywhere
// (SimplifyReport::second_pass_searched_again, last_run_searched_again, full_search_runs). The blocks run in
// parallel (core::parallel_for_chunks); the last run, on one thread, used to take 20 of the
// atlas phantom's 49.5 s of simplification, at about three times a block's cost per collapse.
// Atlas phantom (13.7 M -> 1.37 M triangles, 2 threads, one run each): 55 + 15 blocks, 49.5 ->
// 41.4 s, Hausdorff distance to the smoothed surface 0.376 mm both; liver 320 smoothed (2.07 M,
// bench/simplify_bench.cpp, median of 3): 9 + 2 blocks, 9.02 -> 8.46 s, Hausdorff to the input
// 0.0169 mm both.
#pragma once

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"
#include "labelmesh/meshing/simplify.h"

namespace labelmesh::meshing::simplify_detail {

StatusOr<SimplifyReport> simplify_in_blocks(SurfaceMesh& mesh, const SimplifyOptions& options,
                                            const ProgressCallback& progress);

}  // namespace labelmesh::meshing::simplify_detail
