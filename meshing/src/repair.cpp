// Repair of self-intersections by local undo of the smoothing.
//
// Smoothing (Reitinger et al. 2005, section 4) moves vertices of a surface whose raw form is
// free of self-intersections; where it folds thin structures into each other, the cure is to
// give back some of the movement locally. Each round:
//  1. the offending triangles are the triangles of all intersecting pairs;
//  2. the vertices to move back are those of the offending triangles plus `ring` rings of
//     neighbours (one more ring per round for triangles that have offended for more than two
//     rounds, so stubborn spots widen the undo);
//  3. each such vertex, unless frozen (and not move_frozen), goes first_step (1/2 by default) of the way back to its reference
//     position the first time it is touched, twice as far each further time, and at last all
//     the way: most folds need only a small step, and a full undo brings back the terraces.
//     In round r a touched vertex goes at least r steps back, so that stubborn spots end at the
//     reference as quickly as with halfway-then-fully steps;
//  4. only triangles around moved vertices are re-checked (find_self_intersections_among); pairs
//     of untouched triangles keep their previous verdict.
// Folds around junction edges (a triangle turned past its neighbour in the fan, which no pairwise
// test sees; meshing/wedge_order.h) are offending too: every pair of triangles of such a fan is
// treated as an intersecting pair, and the fans of edges at moved vertices are re-checked.
// The reference is intersection-free by assumption, so growing rings end at the reference in
// the worst case; max_rounds bounds the work.
#include "labelmesh/meshing/repair.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"

namespace labelmesh::meshing {
namespace {

using Pair = std::array<std::int32_t, 2>;

Vec3 centroid(const SurfaceMesh& mesh, std::int32_t t) {
  const Triangle& tri = mesh.triangles[t];
  Vec3 c{0, 0, 0};
  for (std::int32_t v : tri) {
    for (int d = 0; d < 3; ++d) c[d] += mesh.points[v][d] / 3.0;
  }
  return c;
}

std::vector<std::int32_t> triangles_of(const std::vector<Pair>& pairs) {
  std::vector<std::int32_t> tris;
  tris.reserve(2 * pairs.size());
  for (const Pair& p : pairs) {
    tris.push_back(p[0]);
    tris.push_back(p[1]);
  }
  std::sort(tris.begin(), tris.end());
  tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  return tris;
}

// The triangles around edge a-b (from the incident lists).
std::vector<std::int32_t> edge_fan(const SurfaceMesh& mesh, const core::Csr& incident, std::int32_t a,
                                   std::int32_t b) {
  std::vector<std::int32_t> fan;
  for (std::int64_t e = incident.offsets[a]; e < incident.offsets[a + 1]; ++e) {
    const Triangle& t = mesh.triangles[incident.ids[e]];
    if (t[0] == b || t[1] == b || t[2] == b) fan.push_back(incident.ids[e]);
  }
  return fan;
}

// Every pair of triangles of each folded fan.
void add_fan_pairs(const std::vector<std::int32_t>& fan, std::vector<Pair>& out) {
  for (std::size_t i = 0; i < fan.size(); ++i)
    for (std::size_t j = i + 1; j < fan.size(); ++j)
      out.push_back({std::min(fan[i], fan[j]), std::max(fan[i], fan[j])});
}

using Edge = std::array<std::int32_t, 2>;

// Of the given edges and the non-manifold edges at the given vertices, those whose fan is folded.
std::vector<Edge> folded_edges(const SurfaceMesh& mesh, const core::Csr& neighbors,
                               const core::Csr& incident, std::vector<Edge> candidates,
                               const std::vector<std::int32_t>& vertices) {
  for (std::int32_t v : vertices)
    for (std::int64_t e = neighbors.offsets[v]; e < neighbors.offsets[v + 1]; ++e)
      candidates.push_back({std::min(v, neighbors.ids[e]), std::max(v, neighbors.ids[e])});
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<Edge> out;
  for (const Edge& ed : candidates) {
    const std::vector<std::int32_t> fan = edge_fan(mesh, incident, ed[0], ed[1]);
    if (fan.size() >= 3 && !edge_wedges_consistent(mesh, ed[0], ed[1], fan)) out.push_back(ed);
  }
  return out;
}

// Intersecting pairs plus every pair of each folded fan, sorted and unique.
std::vector<Pair> offending_pairs(const SurfaceMesh& mesh, const core::Csr& incident,
                                  const std::vector<Pair>& intersecting, const std::vector<Edge>& folds) {
  std::vector<Pair> pairs = intersecting;
  for (const Edge& f : folds) add_fan_pairs(edge_fan(mesh, incident, f[0], f[1]), pairs);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace

StatusOr<RepairReport> repair_self_intersections(SurfaceMesh& mesh,
                                                 std::span<const Vec3> reference_points,
                                                 const RepairOptions& options,
                                                 const std::vector<Pair>* known_pairs) {
  if (reference_points.size() != mesh.points.size()) {
    return InvalidArgument("repair_self_intersections: " + std::to_string(reference_points.size()) +
                           " reference points for " + std::to_string(mesh.points.size()) +
                           " mesh points");
  }
  if (options.max_rounds < 0) return InvalidArgument("repair: max_rounds must be >= 0");
  if (!(options.first_step > 0 && options.first_step <= 1)) {
    return InvalidArgument("repair: first_step must be in (0, 1]");
  }
  if (options.ring < 0) return InvalidArgument("repair: ring must be >= 0");
  const std::size_t n_points = mesh.points.size();
  for (const Triangle& t : mesh.triangles) {
    for (std::int32_t v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= n_points) {
        return InvalidInput("repair_self_intersections: triangle vertex id out of range");
      }
    }
  }
  const bool have_classes = mesh.node_classes.size() == n_points;

  RepairReport report;
  std::vector<Pair> intersecting =
      known_pairs ? *known_pairs : find_self_intersections(mesh, options.threads);
  std::vector<Edge> folds = find_wedge_violations(mesh);
  report.initial_pairs = static_cast<std::int64_t>(intersecting.size());
  report.initial_folded_edges = static_cast<std::int64_t>(folds.size());
  const bool work = !intersecting.empty() || !folds.empty();
  const core::Csr neighbors = work ? core::vertex_neighbors(mesh) : core::Csr{};
  const core::Csr incident = work ? core::vertex_triangles(mesh) : core::Csr{};
  std::vector<Pair> pairs = offending_pairs(mesh, incident, intersecting, folds);
  if (!pairs.empty()) {
    // A vertex touched k times has gone first_step * 2^(k-1) of the way back from its smoothed
    // position (all the way after `steps` touches).
    int steps = 1;
    for (double f = options.first_step; f < 1.0 && steps < 30; f *= 2) ++steps;
    std::vector<std::uint8_t> level(n_points, 0);
    std::vector<Vec3> start;  // smoothed positions of touched vertices (indexed via start_of)
    std::vector<std::int32_t> start_of(n_points, -1);
    std::vector<std::uint8_t> moved(n_points, 0);
    std::vector<int> budget(n_points, -1);                // rings left to spread, -1 = not reached
    std::vector<int> offended(mesh.triangles.size(), 0);  // rounds each triangle has offended
    std::vector<std::uint8_t> tri_mark(mesh.triangles.size(), 0);

    for (int round = 0; round < options.max_rounds && !pairs.empty(); ++round) {
      report.rounds = round + 1;
      const std::vector<std::int32_t> offending = triangles_of(pairs);

      // Vertices to move back: a multi-source breadth-first spread where each seed vertex
      // carries its own ring count, processed from the largest count down.
      std::vector<std::vector<std::int32_t>> buckets;
      std::vector<std::int32_t> reached;
      const auto reach = [&](std::int32_t v, int b) {
        if (budget[v] >= b) return;
        if (budget[v] < 0) reached.push_back(v);
        budget[v] = b;
        if (static_cast<std::size_t>(b) >= buckets.size()) buckets.resize(b + 1);
        buckets[b].push_back(v);
      };
      for (std::int32_t t : offending) {
        const int r = options.ring + std::max(0, offended[t] - 1);
        ++offended[t];
        for (std::int32_t v : mesh.triangles[t]) reach(v, r);
      }
      for (int b = static_cast<int>(buckets.size()) - 1; b >= 1; --b) {
        for (std::size_t k = 0; k < buckets[b].size(); ++k) {
          const std::int32_t v = buckets[b][k];
          if (budget[v] != b) continue;  // superseded by a larger budget
          for (std::int64_t e = neighbors.offsets[v]; e < neighbors.offsets[v + 1]; ++e) {
            reach(neighbors.ids[e], b - 1);
          }
        }
      }
      std::sort(reached.begin(), reached.end());

      // Move them back one step further each time they are touched.
      std::vector<std::int32_t> changed;
      for (std::int32_t v : reached) {
        budget[v] = -1;
        if (have_classes && !options.move_frozen && mesh.node_classes[v] == NodeClass::kFrozen) continue;
        if (level[v] >= steps) continue;
        if (start_of[v] < 0) {
          start_of[v] = static_cast<std::int32_t>(start.size());
          start.push_back(mesh.points[v]);
        }
        // Stubborn spots escalate: in round r a touched vertex goes at least r steps back, so
        // from round `steps` on every touched vertex goes all the way at once.
        level[v] = static_cast<std::uint8_t>(std::min(steps, std::max(level[v] + 1, round)));
        Vec3 target = reference_points[v];
        if (level[v] < steps) {
          const double keep = 1.0 - options.first_step * static_cast<double>(1u << (level[v] - 1));
          const Vec3& s0 = start[start_of[v]];
          for (int d = 0; d < 3; ++d) target[d] += keep * (s0[d] - target[d]);
        }
        if (target != mesh.points[v]) {
          mesh.points[v] = target;
          moved[v] = 1;
          changed.push_back(v);
        }
      }
      if (changed.empty()) continue;  // nothing moved: the next round spreads wider

      // Local re-check: pairs between untouched triangles keep their verdict.
      std::vector<std::int32_t> touched;
      for (std::int32_t v : changed) {
        for (std::int64_t e = incident.offsets[v]; e < incident.offsets[v + 1]; ++e) {
          const std::int32_t t = incident.ids[e];
          if (!tri_mark[t]) {
            tri_mark[t] = 1;
            touched.push_back(t);
          }
        }
      }
      std::vector<Pair> next;
      next.reserve(intersecting.size());
      for (const Pair& p : intersecting) {
        if (!tri_mark[p[0]] && !tri_mark[p[1]]) next.push_back(p);
      }
      const std::vector<Pair> local = find_self_intersections_among(mesh, touched, options.threads);
      for (std::int32_t t : touched) tri_mark[t] = 0;
      next.insert(next.end(), local.begin(), local.end());
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      intersecting = std::move(next);
      folds = folded_edges(mesh, neighbors, incident, std::move(folds), changed);
      pairs = offending_pairs(mesh, incident, intersecting, folds);
    }
    for (std::uint8_t m : moved) report.vertices_moved += m;
  }

  report.remaining_pairs = static_cast<std::int64_t>(pairs.size());
  if (pairs.empty()) return report;

  const std::vector<std::int32_t> remaining = triangles_of(pairs);
  constexpr std::size_t kMaxLocations = 1000;
  for (std::size_t k = 0; k < remaining.size() && k < kMaxLocations; ++k) {
    report.remaining_locations.push_back(centroid(mesh, remaining[k]));
  }
  std::string message = std::to_string(pairs.size()) +
                        " self-intersecting triangle pairs remain after " +
                        std::to_string(report.rounds) + " rounds of repair (" +
                        std::to_string(report.initial_pairs) + " before); first at";
  for (std::size_t k = 0; k < pairs.size() && k < 5; ++k) {
    const Vec3 c = centroid(mesh, pairs[k][0]);
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s (%.2f, %.2f, %.2f) mm [triangles %d, %d]",
                  k == 0 ? "" : ";", c[0], c[1], c[2], pairs[k][0], pairs[k][1]);
    message += buf;
  }
  return Status(StatusCode::kValidationFailed, message);
}

}  // namespace labelmesh::meshing
