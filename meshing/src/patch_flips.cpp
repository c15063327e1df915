// Edge flips inside interface patches (see patch_flips.h).
#include "labelmesh/meshing/patch_flips.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "labelmesh/meshing/validate.h"
#include "patch_geometry.h"
#include "slabs.h"

namespace labelmesh::meshing {
namespace {

using simplify_detail::cross;
using simplify_detail::dot;
using simplify_detail::kPi;
using simplify_detail::sub;

using detail::min_angle;
using detail::normal_area;
using detail::runs;
using detail::third;

struct Flip {
  std::int32_t t1, t2;
  Triangle old1, old2;
  std::pair<std::int32_t, std::int32_t> key;  // the new edge (c, d), ascending
  double volume;
};

class Flipper {
 public:
  // `seeds`: when given, round 0 considers only these triangles (not every one).
  Flipper(SurfaceMesh& mesh, const PatchFlipOptions& o, std::vector<std::uint8_t> seeds = {})
      : m_(mesh), o_(o), seeds_(std::move(seeds)), stars_(mesh), guard_(mesh, stars_, o.min_wedge_deg * kPi / 180),
        cos_fold_(std::cos(o.max_fold_deg * kPi / 180)), gain_(o.min_gain_deg * kPi / 180) {}

  PatchFlipReport run() {
    PatchFlipReport report;
    report.min_angle_deg_before = detail::surface_min_angle_deg(m_);
    const auto n = static_cast<std::int32_t>(m_.triangles.size());
    std::vector<std::uint8_t> touched(m_.triangles.size(), 0);
    std::vector<std::uint8_t> active = seeds_;  // round 0: every triangle, or the seeds
    if (active.size() != m_.triangles.size()) active.assign(m_.triangles.size(), 1);
    for (int round = 0; round < o_.max_rounds; ++round) {
      // Worst triangles first; a triangle is in at most one flip per round (so each flip can be
      // undone on its own). After the first round only triangles next to a flip can change.
      std::vector<std::pair<double, std::int32_t>> order;
      for (std::int32_t t = 0; t < n; ++t) {
        if (!active[t]) continue;
        const double a = min_angle(m_, m_.triangles[t]);
        if (a < kConsider) order.emplace_back(a, t);
      }
      std::sort(order.begin(), order.end());
      std::fill(touched.begin(), touched.end(), 0);
      std::vector<Flip> flips;
      for (const auto& [angle, t] : order) {
        if (touched[t]) continue;
        if (auto f = try_flip(t, touched)) flips.push_back(*f);
      }
      if (flips.empty()) break;
      report.rounds = round + 1;
      report.flips_undone += undo_crossing(flips);
      for (const Flip& f : flips) report.volume_moved_mm3 += f.volume;
      report.flips += static_cast<std::int64_t>(flips.size());
      if (flips.empty()) break;
      std::fill(active.begin(), active.end(), 0);
      for (const Flip& f : flips)
        for (std::int32_t v : m_.triangles[f.t1]) {
          stars_.gather(m_.triangles, v, scratch_);
          for (std::int32_t t : scratch_) active[t] = 1;
        }
      for (const Flip& f : flips)
        for (std::int32_t v : m_.triangles[f.t2]) {
          stars_.gather(m_.triangles, v, scratch_);
          for (std::int32_t t : scratch_) active[t] = 1;
        }
    }
    report.min_angle_deg_after = detail::surface_min_angle_deg(m_);
    return report;
  }

 private:
  static constexpr double kConsider = 40.0 * kPi / 180;  // triangles with a smaller angle

  bool frozen(std::int32_t v) const {
    return !m_.node_classes.empty() && m_.node_classes[v] == NodeClass::kFrozen;
  }


  void edge_fan(std::int32_t a, std::int32_t b, std::vector<std::int32_t>& out) { guard_.edge_triangles(a, b, out); }
  int wedge_state(std::int32_t a, std::int32_t b) { return guard_.state(a, b); }

  // Flips the best edge of triangle t, if any may be flipped; marks both triangles touched.
  std::optional<Flip> try_flip(std::int32_t t1, std::vector<std::uint8_t>& touched) {
    const Triangle tri = m_.triangles[t1];
    // Longest edge first: the flip that helps a thin triangle is across its longest edge.
    std::array<int, 3> corner{0, 1, 2};
    const auto len = [&](int c) {
      const Vec3 d = sub(m_.points[tri[c]], m_.points[tri[(c + 1) % 3]]);
      return dot(d, d);
    };
    std::sort(corner.begin(), corner.end(), [&](int x, int y) { return len(x) > len(y); });
    for (int c : corner) {
      const std::int32_t a = tri[c], b = tri[(c + 1) % 3], cv = tri[(c + 2) % 3];
      edge_fan(a, b, fan_ids_);
      if (fan_ids_.size() != 2) continue;
      const std::int32_t t2 = fan_ids_[0] == t1 ? fan_ids_[1] : fan_ids_[0];
      if (touched[t2] || m_.labels[t2] != m_.labels[t1] || !runs(m_.triangles[t2], b, a)) continue;
      const std::int32_t d = third(m_.triangles[t2], a, b);
      if (d < 0 || d == cv || frozen(a) || frozen(b) || frozen(cv) || frozen(d)) continue;
      if (refused_.count({std::min(cv, d), std::max(cv, d)})) continue;
      stars_.gather(m_.triangles, a, scratch_);
      if (scratch_.size() < 4) continue;
      stars_.gather(m_.triangles, b, scratch_);
      if (scratch_.size() < 4) continue;
      edge_fan(cv, d, scratch2_);
      if (!scratch2_.empty()) continue;  // c-d is an edge already
      const Vec3 &pa = m_.points[a], &pb = m_.points[b], &pc = m_.points[cv], &pd = m_.points[d];
      const auto [n1, area1] = normal_area(pa, pb, pc);
      const auto [n2, area2] = normal_area(pb, pa, pd);
      const auto [m1, area3] = normal_area(pa, pd, pc);
      const auto [m2, area4] = normal_area(pd, pb, pc);
      if (dot(n1, n2) < cos_fold_ || dot(m1, n1) < cos_fold_ || dot(m1, n2) < cos_fold_ ||
          dot(m2, n1) < cos_fold_ || dot(m2, n2) < cos_fold_)
        continue;
      const Triangle new1{a, d, cv}, new2{d, b, cv};
      const double before = std::min(min_angle(m_, tri), min_angle(m_, m_.triangles[t2]));
      const double after = std::min(min_angle(m_, new1), min_angle(m_, new2));
      if (!(after > before + gain_)) continue;
      const double volume = std::abs(dot(sub(pb, pa), cross(sub(pc, pa), sub(pd, pa)))) / 6;
      const double largest = std::max({area1, area2, area3, area4});
      if (o_.max_deviation > 0 && 3 * volume > o_.max_deviation * largest) continue;
      // Junction edges whose fans the flip turns: b-c, c-a, a-d, d-b.
      const std::array<std::array<std::int32_t, 2>, 4> sides{{{b, cv}, {cv, a}, {a, d}, {d, b}}};
      std::array<int, 4> state_before{};
      for (int s = 0; s < 4; ++s) state_before[s] = wedge_state(sides[s][0], sides[s][1]);
      const Triangle old2 = m_.triangles[t2];
      m_.triangles[t1] = new1;
      m_.triangles[t2] = new2;
      stars_.add(d, t1);
      stars_.add(cv, t2);
      bool ok = true;
      for (int s = 0; s < 4 && ok; ++s)
        if (state_before[s] != 0)
          ok = detail::WedgeGuard::allowed(state_before[s], wedge_state(sides[s][0], sides[s][1]));
      if (!ok) {
        m_.triangles[t1] = tri;
        m_.triangles[t2] = old2;
        continue;
      }
      touched[t1] = touched[t2] = 1;
      return Flip{t1, t2, tri, old2, {std::min(cv, d), std::max(cv, d)}, volume};
    }
    return std::nullopt;
  }

  // Undoes the flips whose new triangles intersect another triangle (exact predicates), until
  // none does. Returns how many were undone; `flips` keeps the rest.
  std::int64_t undo_crossing(std::vector<Flip>& flips) {
    std::int64_t undone = 0;
    for (int pass = 0; pass < 8 && !flips.empty(); ++pass) {
      std::vector<std::int32_t> subset;
      for (const Flip& f : flips) {
        subset.push_back(f.t1);
        subset.push_back(f.t2);
      }
      const auto crossings = find_self_intersections_among(m_, subset, o_.threads);
      if (crossings.empty()) break;
      std::set<std::int32_t> bad;
      for (const auto& pr : crossings) bad.insert(pr.begin(), pr.end());
      std::vector<Flip> kept;
      for (const Flip& f : flips) {
        if (bad.count(f.t1) || bad.count(f.t2)) {
          m_.triangles[f.t1] = f.old1;
          m_.triangles[f.t2] = f.old2;
          refused_.insert(f.key);
          ++undone;
        } else {
          kept.push_back(f);
        }
      }
      if (kept.size() == flips.size()) break;  // crossings that no flip made
      flips.swap(kept);
    }
    return undone;
  }

  SurfaceMesh& m_;
  const PatchFlipOptions& o_;
  std::vector<std::uint8_t> seeds_;
  detail::LiveStars stars_;
  detail::WedgeGuard guard_;
  double cos_fold_, gain_;
  std::set<std::pair<std::int32_t, std::int32_t>> refused_;
  std::vector<std::int32_t> scratch_, scratch2_, fan_ids_;
};

// In slabs (slabs.h), in parallel: each block flips the edges whose four vertices are free in
// its slab (a flip touching a frozen vertex is refused), so every triangle it changes has all its
// corners in the slab, cannot meet another block's, and is no other block's to change; every
// fan the wedge guard reads and every triangle a new one could cross lie in the block. Then one
// run over the whole surface starts from the triangles with a pinned corner. The cut depends on
// the surface only, so the result does not depend on the thread count.
PatchFlipReport flip_in_blocks(SurfaceMesh& mesh, const PatchFlipOptions& options) {
  const detail::Slabs sl = detail::slabs_of(mesh, options.block_triangles);
  PatchFlipReport report;
  std::vector<PatchFlipReport> reports(static_cast<std::size_t>(sl.count()));
  PatchFlipOptions o = options;
  o.block_triangles = 0;
  o.threads = 1;
  std::vector<Triangle> flipped = mesh.triangles;  // apart from the mesh, which blocks still read
  detail::for_each_block(mesh, sl, options.threads, [&](std::int64_t j, SurfaceMesh& sub, const std::vector<std::int32_t>& ids) {
    reports[static_cast<std::size_t>(j)] = Flipper(sub, o).run();
    // The block's triangles are its bucket's, in order; the ones with every corner free here are
    // this block's alone.
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(sub.triangles.size()); ++k) {
      const std::int32_t t = sl.bucket[static_cast<std::size_t>(sl.bucket_begin[j] + k)];
      const Triangle& before = mesh.triangles[t];
      if (!(sl.free_in(before[0], j) && sl.free_in(before[1], j) && sl.free_in(before[2], j))) continue;
      for (int c = 0; c < 3; ++c) flipped[t][c] = ids[sub.triangles[k][c]];
    }
  });
  mesh.triangles = std::move(flipped);
  for (const PatchFlipReport& r : reports) {
    report.flips += r.flips;
    report.flips_undone += r.flips_undone;
    report.rounds = std::max(report.rounds, r.rounds);
    report.volume_moved_mm3 += r.volume_moved_mm3;
  }
  // The seams: the triangles with a pinned corner, and from them whatever their flips change.
  std::vector<std::uint8_t> seeds(mesh.triangles.size(), 0);
  for (std::size_t t = 0; t < seeds.size(); ++t)
    for (std::int32_t v : mesh.triangles[t]) seeds[t] |= sl.crossing[v];
  const PatchFlipReport seams = Flipper(mesh, options, std::move(seeds)).run();
  report.flips += seams.flips;
  report.flips_undone += seams.flips_undone;
  report.rounds = std::max(report.rounds, seams.rounds);
  report.volume_moved_mm3 += seams.volume_moved_mm3;
  report.min_angle_deg_after = seams.min_angle_deg_after;
  return report;
}

}  // namespace

StatusOr<PatchFlipReport> flip_patch_edges(SurfaceMesh& mesh, const PatchFlipOptions& options) {
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidArgument("flip_patch_edges: one label pair per triangle is needed");
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("flip_patch_edges: a triangle references a missing vertex");
  if (options.block_triangles > 0 && static_cast<std::int64_t>(mesh.triangles.size()) > options.block_triangles) {
    const double before = detail::surface_min_angle_deg(mesh);
    PatchFlipReport report = flip_in_blocks(mesh, options);
    report.min_angle_deg_before = before;
    return report;
  }
  return Flipper(mesh, options).run();
}

}  // namespace labelmesh::meshing
