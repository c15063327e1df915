// Block-wise simplification: the surface is cut into slabs along its longest axis, each slab is
// simplified on its own (in parallel); a second pass of blocks, cut in the middle of the first
// pass' slabs, simplifies the merged surface further where the first pass' seams now lie inside
// a block; and one last run over the whole surface finishes. See blocks.h for why the slabs
// cannot interfere.
#include "blocks.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <utility>

#include <tbb/enumerable_thread_specific.h>

#include "labelmesh/core/parallel.h"
#include "labelmesh/meshing/validate.h"
#include "../slabs.h"
#include "simplifier.h"

namespace labelmesh::meshing::simplify_detail {

namespace {

// Each block keeps twice its share of the target, so that the last run, which orders every
// collapse left by its error over the whole surface, makes the final choices. With exact shares
// (1.0) slabs of fine detail had to give up as many triangles as flat ones: on the half-size
// atlas phantom the Hausdorff distance doubled (0.071 -> 0.131 mm) and volume errors tripled.
// Measured (Hausdorff to the input; simplification wall time on 2 threads):
//   slack                         1.0      1.5      2.0      2.5      one piece
//   liver phantom 64, 9 slabs     -        1.51 mm  0.59 mm  0.47 mm  0.48 mm
//   liver 320 (2.07 M), 9 slabs   10.5 s   11.8 s   12.3 s   15.3 s   24.4 s
constexpr double kBlockSlack = 2.0;
// The second pass keeps this share of the target (of the first pass' 2.0), and the last run
// orders the rest over the whole surface. See blocks.h for the figures.
constexpr double kSecondSlack = 1.25;
// A run whose check finds crossings runs again searching only around them (its zones), at most
// this many times, and then with the search everywhere; and with the search everywhere at once
// when its zones would be more than kMaxZones boxes.
constexpr int kZoneRounds = 2;
constexpr std::size_t kMaxZones = 512;

// Adds a zone around each crossing pair: the box of both triangles, grown on every side by twice
// their longest edge (the collapses that made the crossing changed triangles there).
void add_zones(const SurfaceMesh& mesh, const std::vector<std::array<std::int32_t, 2>>& pairs,
               std::vector<Box>& zones) {
  for (const auto& pair : pairs) {
    Box z{};
    double edge2 = 0;
    for (int i = 0; i < 2; ++i) {
      const Triangle& t = mesh.triangles[static_cast<std::size_t>(pair[i])];
      const Vec3 &a = mesh.points[t[0]], &b = mesh.points[t[1]], &c = mesh.points[t[2]];
      const Box tb = tri_box(a, b, c);
      if (i == 0) z = tb; else merge(z, tb);
      edge2 = std::max({edge2, dot(sub(a, b), sub(a, b)), dot(sub(b, c), sub(b, c)), dot(sub(c, a), sub(c, a))});
    }
    const double grow = 2 * std::sqrt(edge2);
    for (int k = 0; k < 3; ++k) {
      z.lo[k] -= grow;
      z.hi[k] += grow;
    }
    zones.push_back(z);
  }
}

struct CheckedRun {
  SimplifyReport report;
  bool ran_again = false;    // the first attempt's result crossed itself
  bool full_search = false;  // the last attempt searched everywhere
};

// One run of the simplifier on (mesh, carry) with options.check_self_intersections set: first
// with the per-collapse search only in `zones` (none at all when empty), then one exact check of
// the result as a whole; when that finds crossings, the run starts again from its input with
// zones around them added, up to kZoneRounds times, and then with the search everywhere (whose
// result needs no check: each collapse was searched). `zones` holds the zones of the last attempt
// on return. full: the search everywhere from the start.
CheckedRun run_checked(SurfaceMesh& mesh, Carry& carry, const SimplifyOptions& options, bool full,
                       std::vector<Box>& zones, int check_threads, const ProgressCallback& progress) {
  CheckedRun out;
  const SurfaceMesh mesh_in = full ? SurfaceMesh{} : mesh;
  const Carry carry_in = full ? Carry{} : carry;
  std::int64_t added = 0;
  for (int attempt = 0;; ++attempt) {
    full = full || attempt > kZoneRounds || zones.size() > kMaxZones;
    SimplifyOptions o = options;
    o.check_self_intersections = full || !zones.empty();
    carry.search_zones = full ? nullptr : &zones;
    {
      Simplifier s(mesh, o, &carry);
      out.report = s.run(progress);
    }
    carry.search_zones = nullptr;
    out.full_search = full;
    out.report.search_zones = added;
    if (full) return out;
    const auto pairs = find_self_intersections(mesh, check_threads);
    if (pairs.empty()) return out;
    out.ran_again = true;
    add_zones(mesh, pairs, zones);
    added += static_cast<std::int64_t>(pairs.size());
    mesh = mesh_in;
    carry = carry_in;
  }
}

struct BlockResult {
  SurfaceMesh mesh;  // simplified sub-mesh (local ids)
  Carry carry;       // point_ids: global id per local point; quadrics of the remaining points
  SimplifyReport report;
  std::vector<Box> zones;  // where the block's checks found crossings (see run_checked)
  bool full_search = false;
  std::string error;
};

// One pass of blocks over `mesh`.
struct PassInput {
  const SurfaceMesh* mesh = nullptr;
  // Per point of *mesh: quadrics, weights, the original points it stands for and their bound
  // (the _in fields, as a run takes them); null for the first pass (fresh quadrics, every point
  // its own original).
  const Carry* carry = nullptr;
  const std::vector<Vec3>* originals = nullptr;  // the surface before any block ran
  int axis = 0;
  std::vector<double> cuts;  // slab j = [cuts[j-1], cuts[j]), with -inf and +inf at the ends
  double ratio = 1;          // the share of a block's own triangles it keeps
  bool optimistic = false;   // blocks may first run without the per-collapse search
  bool probe = false;        // two probe blocks decide that first
  const std::vector<Box>* zones = nullptr;  // where earlier runs crossed: searched from the start
  double progress_from = 0, progress_to = 1;
};

// The merged surface of a pass, compacted, with what the next run takes in `carry`.
struct PassOutput {
  SurfaceMesh merged;
  Carry carry;
  SimplifyReport report;  // collapses, rejections, blocks_searched_again; blocks = slabs
  bool optimistic = false;  // the blocks went without the search everywhere (not both probes crossed)
  std::vector<Box> zones;   // the blocks' zones, in block order
};

StatusOr<PassOutput> run_pass(const PassInput& in, const SimplifyOptions& options,
                              const ProgressCallback& progress) {
  const SurfaceMesh& mesh = *in.mesh;
  const Carry* cin = in.carry;
  const std::vector<double>& cuts = in.cuts;
  const int axis = in.axis;
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  const bool deviation = options.max_deviation > 0;
  if (cin && (cin->quadrics_in.size() != static_cast<std::size_t>(np) ||
              (deviation && cin->originals_offsets_in.size() != static_cast<std::size_t>(np) + 1)))
    return InternalError("simplify_surface: a second pass of blocks without its carried quadrics");
  // The original points a point stands for on input: its carried list, or itself.
  const auto carried_originals = [&](std::int32_t g) -> std::int64_t {
    return cin ? cin->originals_offsets_in[g + 1] - cin->originals_offsets_in[g] : 1;
  };

  const detail::Slabs sl = detail::make_slabs(mesh, axis, cuts);
  const std::int64_t slabs = sl.count();
  const std::vector<std::int32_t>& slab = sl.slab;
  auto slab_of = [&](double x) { return sl.slab_of(x); };
  // Global -> block point ids, one array per worker, reset after each block (not allocated per
  // block: 55 slabs of a 6.8 M-point atlas surface would zero-fill 1.5 GB).
  tbb::enumerable_thread_specific<std::vector<std::int32_t>> local_ids;

  std::vector<BlockResult> results(static_cast<std::size_t>(slabs));
  std::mutex progress_mutex;
  std::int64_t done = 0;
  // Whether a block first runs without the per-collapse intersection search (see below). Two
  // probe blocks, a third and two thirds along the axis, go first; when either of them has to be
  // run again, the surface has close sheets that collapses cross (organs a voxel or two apart,
  // specks), and the other blocks go straight to the search. Decided by the blocks' results
  // only, so the same for any thread count.
  std::vector<std::int64_t> probes;
  if (in.probe) probes = {slabs / 3, (2 * slabs) / 3};
  probes.erase(std::unique(probes.begin(), probes.end()), probes.end());
  std::vector<std::uint8_t> is_probe(static_cast<std::size_t>(slabs), 0);
  for (std::int64_t j : probes) is_probe[static_cast<std::size_t>(j)] = 1;
  bool optimistic = options.check_self_intersections && in.optimistic;
  auto run_block = [&](std::int64_t j) {
    BlockResult& out = results[static_cast<std::size_t>(j)];
    const double x0 = j == 0 ? -HUGE_VAL : cuts[j - 1];
    const double x1 = j + 1 == slabs ? HUGE_VAL : cuts[j];
    // Every triangle that reaches into the slab (closed): all a new triangle could meet, and the
    // whole star of every vertex in the slab.
    std::vector<std::int32_t>& local = local_ids.local();
    if (local.size() != static_cast<std::size_t>(np)) local.assign(static_cast<std::size_t>(np), -1);
    SurfaceMesh& sub = out.mesh;
    Carry& carry = out.carry;
    detail::extract_block(mesh, sl, j, local, sub, carry.point_ids);
    if (sub.triangles.empty()) return;
    // A second pass' block takes each point's carried quadric and original points.
    if (cin) {
      const std::size_t n = carry.point_ids.size();
      carry.quadrics_in.resize(n);
      carry.weights_in.resize(n);
      for (std::size_t v = 0; v < n; ++v) {
        carry.quadrics_in[v] = cin->quadrics_in[carry.point_ids[v]];
        carry.weights_in[v] = cin->weights_in[carry.point_ids[v]];
      }
      if (deviation) {
        auto& off = carry.originals_offsets_in;
        off.assign(n + 1, 0);
        carry.deviation_in.resize(n);
        for (std::size_t v = 0; v < n; ++v) {
          const std::int32_t g = carry.point_ids[v];
          off[v + 1] = off[v] + carried_originals(g);
          carry.deviation_in[v] = cin->deviation_in[g];
        }
        carry.originals_in.reserve(static_cast<std::size_t>(off.back()));
        for (const std::int32_t g : carry.point_ids)
          carry.originals_in.insert(carry.originals_in.end(), cin->originals_in.begin() + cin->originals_offsets_in[g],
                                    cin->originals_in.begin() + cin->originals_offsets_in[g + 1]);
      }
    }
    // Pinned (frozen for this run): outside the slab, or next to a vertex outside it.
    sub.node_classes.resize(sub.points.size());
    for (std::size_t v = 0; v < sub.points.size(); ++v) {
      const std::int32_t g = carry.point_ids[v];
      const bool pinned = !sl.free_in(g, j);
      sub.node_classes[v] = pinned ? NodeClass::kFrozen
                                   : (mesh.node_classes.empty() ? NodeClass::kInterface : mesh.node_classes[g]);
    }
    // Triangles whose centroid lies in another slab have a corner there, so all their corners are
    // pinned: the block keeps them, and they count towards that slab's share. Of its own, the
    // block keeps its share of the target, and leaves the triangles it cannot touch (all corners
    // pinned, along the cuts) for the last run to simplify at the same ratio.
    std::int64_t elsewhere = 0, own = 0, own_frozen = 0;
    for (const Triangle& lt : sub.triangles) {
      const double x = (sub.points[lt[0]][axis] + sub.points[lt[1]][axis] + sub.points[lt[2]][axis]) / 3.0;
      if (slab_of(x) != j) {
        ++elsewhere;
        continue;
      }
      ++own;
      if (sub.node_classes[lt[0]] == NodeClass::kFrozen && sub.node_classes[lt[1]] == NodeClass::kFrozen &&
          sub.node_classes[lt[2]] == NodeClass::kFrozen) {
        ++own_frozen;
      }
    }
    const double ratio = in.ratio;
    SimplifyOptions o = options;
    o.block_triangles = 0;
    o.target_ratio = 0;
    o.target_triangles = std::max<std::int64_t>(
        1, elsewhere + static_cast<std::int64_t>(std::floor(ratio * double(own) + (1 - ratio) * double(own_frozen))));
    carry.axis = axis;
    carry.original_points = in.originals;
    carry.slab_lo = x0;
    carry.slab_hi = x1;
    try {
      if (o.check_self_intersections && optimistic) {
        // First without the per-collapse intersection search (a third of a block's time; in the
        // blocks it rejects about one collapse in 100,000), except in the zones where earlier
        // runs crossed, then one exact check of the block's result (the validator's): when that
        // finds a crossing, the block runs again from its input searching around it (run_checked).
        // The block holds every triangle that reaches into its slab and keeps its moved vertices
        // inside the slab, so any crossing it makes is between two of its own triangles, where
        // the check sees it.
        if (in.zones)
          for (const Box& z : *in.zones)
            if (z.hi[axis] >= x0 && z.lo[axis] <= x1) out.zones.push_back(z);
        const CheckedRun run = run_checked(sub, carry, o, false, out.zones, 1, {});
        out.report = run.report;
        out.report.blocks_searched_again = run.ran_again ? 1 : 0;
        out.full_search = run.full_search;
      } else {
        Simplifier s(sub, o, &carry);
        out.report = s.run({});
        out.full_search = o.check_self_intersections;
      }
    } catch (const std::exception& e) {
      out.error = e.what();
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(in.progress_from + (in.progress_to - in.progress_from) * double(++done) / double(slabs));
    }
  };
  core::parallel_for_chunks(0, static_cast<std::int64_t>(probes.size()), 1, options.threads,
                            [&](std::int64_t i, std::int64_t, std::int64_t) { run_block(probes[static_cast<std::size_t>(i)]); });
  // Both probes crossed: close sheets all along, the others search everywhere from the start.
  if (!probes.empty() && std::all_of(probes.begin(), probes.end(), [&](std::int64_t j) {
        return results[static_cast<std::size_t>(j)].report.blocks_searched_again != 0;
      }))
    optimistic = false;
  std::vector<std::int64_t> rest;
  for (std::int64_t j = 0; j < slabs; ++j)
    if (!is_probe[static_cast<std::size_t>(j)]) rest.push_back(j);
  core::parallel_for_chunks(0, static_cast<std::int64_t>(rest.size()), 1, options.threads,
                            [&](std::int64_t i, std::int64_t, std::int64_t) { run_block(rest[static_cast<std::size_t>(i)]); });
  for (const BlockResult& r : results) {
    if (!r.error.empty()) return InternalError("simplify_surface: " + r.error);
  }

  // Merge. A slab's own points (and quadrics) come from its block; every other point is pinned
  // there and unchanged. A triangle is taken from the block whose slab holds its centroid: new
  // triangles have every corner in their slab, unchanged ones are in each block they reach into.
  PassOutput result;
  SurfaceMesh& merged = result.merged;
  merged.points = mesh.points;
  for (std::int64_t j = 0; j < slabs; ++j) {
    const BlockResult& r = results[static_cast<std::size_t>(j)];
    for (std::size_t v = 0; v < r.mesh.points.size(); ++v) {
      const std::int32_t g = r.carry.point_ids[v];
      if (slab[g] == j) merged.points[g] = r.mesh.points[v];
    }
  }
  SimplifyReport& report = result.report;
  report.blocks = slabs;
  result.optimistic = optimistic;
  for (const BlockResult& r : results) {
    result.zones.insert(result.zones.end(), r.zones.begin(), r.zones.end());
    report.full_search_runs += r.full_search ? 1 : 0;
  }
  for (std::int64_t j = 0; j < slabs; ++j) {
    const BlockResult& r = results[static_cast<std::size_t>(j)];
    for (std::size_t t = 0; t < r.mesh.triangles.size(); ++t) {
      Triangle g;
      for (int c = 0; c < 3; ++c) g[c] = r.carry.point_ids[r.mesh.triangles[t][c]];
      const double x = (merged.points[g[0]][axis] + merged.points[g[1]][axis] + merged.points[g[2]][axis]) / 3.0;
      if (slab_of(x) != j) continue;
      merged.triangles.push_back(g);
      merged.labels.push_back(r.mesh.labels[t]);
    }
    report.collapses += r.report.collapses;
    report.rejected_topology += r.report.rejected_topology;
    report.rejected_geometry += r.report.rejected_geometry;
    report.rejected_intersection += r.report.rejected_intersection;
    report.rejected_deviation += r.report.rejected_deviation;
    report.blocks_searched_again += r.report.blocks_searched_again;
    report.search_zones += r.report.search_zones;
    report.max_collapse_error = std::max(report.max_collapse_error, r.report.max_collapse_error);
  }
  // The next run gets only the points the merged triangles use (about twice the target's share,
  // so a fifth of them at the default ratio), numbered in the same order, with their carried
  // quadrics. Its per-point arrays, the 80-byte quadrics above all, were sized for every original
  // point, and that run was the peak of the whole pipeline's memory. With this compaction (and
  // each slab's result freed once merged) the peak went 887 -> 573 MB on the half-size atlas
  // phantom (1 thread) and 4.15 -> 3.12 GB on the atlas phantom.
  Carry& carry = result.carry;
  carry.original_points = in.originals;  // unchanged until the end: the runs work on copies
  {
    std::vector<std::int32_t> remap(static_cast<std::size_t>(np), -1);
    for (const Triangle& t : merged.triangles)
      for (std::int32_t v : t) remap[v] = 0;
    std::int32_t kept = 0;
    for (std::int64_t v = 0; v < np; ++v)
      if (remap[v] == 0) remap[v] = kept++;
    std::vector<Vec3> points(static_cast<std::size_t>(kept));
    std::vector<NodeClass> classes(mesh.node_classes.empty() ? 0 : static_cast<std::size_t>(kept));
    for (std::int64_t v = 0; v < np; ++v) {
      const std::int32_t to = remap[v];
      if (to < 0) continue;
      points[to] = merged.points[v];
      if (!classes.empty()) classes[to] = mesh.node_classes[v];
    }
    carry.quadrics_in.resize(static_cast<std::size_t>(kept));
    carry.weights_in.resize(static_cast<std::size_t>(kept), 0.0);
    std::vector<std::uint8_t> have_quadric(static_cast<std::size_t>(kept), 0);
    // The deviation guard's original points: a slab's own points bring their lists; a point a
    // block had pinned (another slab's) starts its list there with the originals it came in
    // with (itself, in the first pass), and brings what that block attached to it behind them.
    std::vector<std::int64_t> fill;
    if (deviation) {
      auto& off = carry.originals_offsets_in;
      off.assign(static_cast<std::size_t>(kept) + 1, 0);
      carry.deviation_in.assign(static_cast<std::size_t>(kept), 0.0f);
      for (std::int64_t j = 0; j < slabs; ++j) {
        const Carry& c = results[static_cast<std::size_t>(j)].carry;
        for (std::size_t v = 0; v + 1 < c.originals_offsets_out.size(); ++v) {
          const std::int32_t g = c.point_ids[v];
          const std::int32_t to = remap[g];
          if (to < 0) continue;
          const std::int64_t n = c.originals_offsets_out[v + 1] - c.originals_offsets_out[v];
          off[static_cast<std::size_t>(to) + 1] += slab[g] == j ? n : std::max<std::int64_t>(0, n - carried_originals(g));
          carry.deviation_in[static_cast<std::size_t>(to)] =
              std::max(carry.deviation_in[static_cast<std::size_t>(to)], c.deviation_out[v]);
        }
      }
      for (std::size_t i = 0; i + 1 < off.size(); ++i) off[i + 1] += off[i];
      carry.originals_in.resize(static_cast<std::size_t>(off.back()));
      fill.assign(off.begin(), off.end() - 1);
    }
    for (std::int64_t j = 0; j < slabs; ++j) {
      BlockResult& r = results[static_cast<std::size_t>(j)];
      if (deviation) {
        const Carry& c = r.carry;
        for (std::size_t v = 0; v + 1 < c.originals_offsets_out.size(); ++v) {
          const std::int32_t g = c.point_ids[v];
          const std::int32_t to = remap[g];
          if (to < 0) continue;
          const std::int64_t b = c.originals_offsets_out[v] + (slab[g] == j ? 0 : carried_originals(g));
          for (std::int64_t i = b; i < c.originals_offsets_out[v + 1]; ++i)
            carry.originals_in[static_cast<std::size_t>(fill[static_cast<std::size_t>(to)]++)] =
                c.originals_out[static_cast<std::size_t>(i)];
        }
      }
      for (std::size_t v = 0; v < r.mesh.points.size(); ++v) {
        const std::int32_t g = r.carry.point_ids[v];
        const std::int32_t to = remap[g];
        if (slab[g] != j || to < 0) continue;
        carry.quadrics_in[to] = r.carry.quadrics_out[v];
        carry.weights_in[to] = r.carry.weights_out[v];
        have_quadric[to] = 1;
      }
      r = BlockResult{};  // each slab's result is freed once merged
    }
    // Every point a merged triangle uses lies in some slab and got its block's quadric; a point
    // no block kept (removed) is used by no triangle and was dropped above.
    if (std::find(have_quadric.begin(), have_quadric.end(), 0) != have_quadric.end()) {
      return InternalError("simplify_surface: block merge lost a vertex's quadric");
    }
    for (Triangle& t : merged.triangles)
      for (std::int32_t& v : t) v = remap[v];
    merged.points = std::move(points);
    merged.node_classes = std::move(classes);
  }
  return result;
}

void add_counts(SimplifyReport& to, const SimplifyReport& from) {
  to.collapses += from.collapses;
  to.rejected_topology += from.rejected_topology;
  to.rejected_geometry += from.rejected_geometry;
  to.rejected_intersection += from.rejected_intersection;
  to.rejected_deviation += from.rejected_deviation;
  to.blocks_searched_again += from.blocks_searched_again;
  to.full_search_runs += from.full_search_runs;
  to.search_zones += from.search_zones;
  to.max_collapse_error = std::max(to.max_collapse_error, from.max_collapse_error);
}

}  // namespace

StatusOr<SimplifyReport> simplify_in_blocks(SurfaceMesh& mesh, const SimplifyOptions& options,
                                            const ProgressCallback& progress) {
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  const std::int64_t blocks = (nt + options.block_triangles - 1) / options.block_triangles;

  // The final target, as Simplifier::run computes it.
  std::int64_t target = 0;
  if (options.target_triangles > 0) target = options.target_triangles;
  if (options.target_ratio > 0) {
    const auto by_ratio = static_cast<std::int64_t>(std::floor(options.target_ratio * double(nt)));
    target = options.target_triangles > 0 ? std::min(target, by_ratio) : by_ratio;
  }

  // Slabs along the longest axis, cut at quantiles of the triangle centroids.
  const int axis = detail::longest_axis(mesh);

  PassInput first;
  first.mesh = &mesh;
  first.originals = &mesh.points;  // unchanged until the end: the runs work on copies
  first.axis = axis;
  first.cuts = detail::quantile_cuts(mesh, axis, blocks);
  first.ratio = std::min(1.0, kBlockSlack * double(target) / double(std::max<std::int64_t>(1, nt)));
  first.optimistic = options.check_self_intersections;
  first.probe = true;
  first.progress_from = 0;
  first.progress_to = 0.65;
  auto pass = run_pass(first, options, progress);
  if (!pass.ok()) return pass.status();
  SimplifyReport report;
  report.triangles_before = nt;
  report.points_before = np;
  report.blocks = pass->report.blocks;
  add_counts(report, pass->report);
  // Unless both probes crossed, the later runs too go without the search, except where the
  // blocks crossed (checked whole).
  const bool optimistic = options.check_self_intersections && pass->optimistic;
  std::vector<Box> zones = std::move(pass->zones);

  // The second pass, where the merged surface still makes two blocks or more: its cuts lie in
  // the middle of the first pass' slabs, so the first pass' seams (pinned there) are inside its
  // blocks. Each block keeps kSecondSlack of its share; the last run orders the rest.
  const auto merged_nt = static_cast<std::int64_t>(pass->merged.triangles.size());
  const std::int64_t blocks2 = (merged_nt + options.block_triangles - 1) / options.block_triangles;
  if (options.second_pass && blocks2 >= 2 && kSecondSlack * double(target) < double(merged_nt)) {
    std::vector<double> cuts = detail::quantile_cuts(pass->merged, axis, blocks2);
    const std::vector<double>& c1 = first.cuts;
    for (double& x : cuts) {
      const auto k = std::upper_bound(c1.begin(), c1.end(), x) - c1.begin();
      if (k > 0 && k < static_cast<std::ptrdiff_t>(c1.size())) x = (c1[k - 1] + c1[k]) / 2;
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    PassInput second;
    second.mesh = &pass->merged;
    second.carry = &pass->carry;
    second.originals = &mesh.points;
    second.axis = axis;
    second.cuts = std::move(cuts);
    second.ratio = std::min(1.0, kSecondSlack * double(target) / double(merged_nt));
    second.optimistic = optimistic;
    second.zones = &zones;
    second.progress_from = 0.65;
    second.progress_to = 0.8;
    auto pass2 = run_pass(second, options, progress);
    if (!pass2.ok()) return pass2.status();
    add_counts(report, pass2->report);
    report.blocks_second_pass = pass2->report.blocks;
    report.second_pass_searched_again = pass2->report.blocks_searched_again;
    pass = std::move(pass2);
  }
  SurfaceMesh merged = std::move(pass->merged);
  Carry carry = std::move(pass->carry);

  // The seams: one run over the merged surface, measuring against the original planes.
  SimplifyOptions o = options;
  o.block_triangles = 0;
  o.target_ratio = 0;
  o.target_triangles = std::max<std::int64_t>(1, target);
  SimplifyReport last;
  const ProgressCallback last_progress =
      progress ? ProgressCallback([&](double f) { progress(0.8 + 0.2 * f); }) : ProgressCallback{};
  try {
    if (o.check_self_intersections && optimistic && report.blocks_searched_again == 0) {
      // No block crossed itself: the last run too goes without the per-collapse search, and its
      // result is checked as a whole (the merged surface is free of crossings: each block's
      // was, and blocks' new triangles cannot meet); one that crosses itself runs again
      // searching around its crossings, as a block's would (run_checked). Where blocks crossed,
      // the last run searches everywhere: searching only in the blocks' zones, it crossed
      // elsewhere and ran twice on three of four real files whose blocks had crossed
      // (cgal_liver, niivue_torsoLabel, ndi_bigbrain_subcortical: simplify 14.6 -> 15.6,
      // 15.7 -> 17.8, 7.3 -> 8.8 s; the half-size atlas phantom 27.8 -> 23.4 s).
      std::vector<Box> none;
      const CheckedRun run = run_checked(merged, carry, o, false, none, options.threads, last_progress);
      last = run.report;
      report.last_run_searched_again = run.ran_again ? 1 : 0;
      report.full_search_runs += run.full_search ? 1 : 0;
    } else {
      Simplifier s(merged, o, &carry);
      last = s.run(last_progress);
      report.full_search_runs += o.check_self_intersections ? 1 : 0;
    }
  } catch (const std::exception& e) {
    return InternalError(std::string("simplify_surface: ") + e.what());
  }
  add_counts(report, last);
  report.triangles_after = last.triangles_after;
  report.points_after = last.points_after;
  report.min_angle_deg_after = last.min_angle_deg_after;
  mesh = std::move(merged);
  return report;
}

}  // namespace labelmesh::meshing::simplify_detail
