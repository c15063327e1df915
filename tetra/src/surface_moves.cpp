// Moves of surface vertices along the surface (see surface_moves.h).
#include "labelmesh/tetra/surface_moves.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "conformity.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::tetra {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
constexpr double kPi = 3.14159265358979323846;

K::Point_3 point(const Vec3& p) { return {p[0], p[1], p[2]}; }

// The worst of (smallest dihedral angle, 180 - largest), degrees; what a move must raise.
double worst(const TetRange& s) { return std::min(s.min_dihedral_deg, 180.0 - s.max_dihedral_deg); }

double smallest_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3* p[3] = {&a, &b, &c};
  double best = 180.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3 &o = *p[i], &u = *p[(i + 1) % 3], &w = *p[(i + 2) % 3];
    const double ux = u[0] - o[0], uy = u[1] - o[1], uz = u[2] - o[2];
    const double wx = w[0] - o[0], wy = w[1] - o[1], wz = w[2] - o[2];
    const double lu = std::sqrt(ux * ux + uy * uy + uz * uz), lw = std::sqrt(wx * wx + wy * wy + wz * wz);
    if (!(lu > 0 && lw > 0)) return 0.0;
    const double c = std::clamp((ux * wx + uy * wy + uz * wz) / (lu * lw), -1.0, 1.0);
    best = std::min(best, std::acos(c) * 180.0 / kPi);
  }
  return best;
}

bool is_bad(const TetRange& s, const SurfaceMoveOptions& o) {
  return s.min_dihedral_deg < o.min_dihedral_deg || s.max_dihedral_deg > o.max_dihedral_deg;
}

}  // namespace

Status move_surface_vertices(SurfaceMesh& surface, TetMesh& tets, const SurfaceMoveOptions& options,
                             SurfaceMoveReport* report) {
  SurfaceMoveReport local;
  SurfaceMoveReport& r = report ? *report : local;
  r = {};
  if (!(options.min_dihedral_deg >= 0 && options.max_dihedral_deg <= 180 &&
        options.min_dihedral_deg < options.max_dihedral_deg)) {
    return InvalidArgument("move_surface_vertices: need 0 <= min_dihedral_deg < max_dihedral_deg <= 180");
  }
  if (options.rounds < 0) return InvalidArgument("move_surface_vertices: rounds must be >= 0");
  if (surface.node_classes.size() != surface.points.size()) {
    return InvalidArgument("move_surface_vertices: the surface has no node class per point");
  }
  const auto nt = static_cast<std::int64_t>(tets.tets.size());
  auto shape = [&](std::int64_t t) {
    const Tet& q = tets.tets[static_cast<std::size_t>(t)];
    return tet_range(tets.points[q[0]], tets.points[q[1]], tets.points[q[2]], tets.points[q[3]]);
  };
  // Each tet's smallest and largest dihedral angle and volume, computed once and updated around
  // each move: the rounds' scans for bad tets and the figures read these, not new shapes.
  std::vector<double> lo_deg(static_cast<std::size_t>(nt)), hi_deg(static_cast<std::size_t>(nt)),
      volume(static_cast<std::size_t>(nt));
  auto store = [&](std::int64_t t) {
    const TetRange sh = shape(t);
    lo_deg[static_cast<std::size_t>(t)] = sh.min_dihedral_deg;
    hi_deg[static_cast<std::size_t>(t)] = sh.max_dihedral_deg;
    volume[static_cast<std::size_t>(t)] = sh.volume;
  };
  core::parallel_for_chunks(0, nt, 1 << 15, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t t = b; t < e; ++t) store(t);
  });
  auto bad_tet = [&](std::int64_t t) {
    return lo_deg[static_cast<std::size_t>(t)] < options.min_dihedral_deg ||
           hi_deg[static_cast<std::size_t>(t)] > options.max_dihedral_deg;
  };
  auto measure = [&](std::int64_t& bad, double& lo, double& hi) {
    bad = 0;
    lo = 180.0;
    hi = 0.0;
    for (std::int64_t t = 0; t < nt; ++t) {
      bad += bad_tet(t) ? 1 : 0;
      lo = std::min(lo, lo_deg[static_cast<std::size_t>(t)]);
      hi = std::max(hi, hi_deg[static_cast<std::size_t>(t)]);
    }
  };
  measure(r.bad_before, r.min_dihedral_before, r.max_dihedral_before);
  r.bad_after = r.bad_before;
  r.min_dihedral_after = r.min_dihedral_before;
  r.max_dihedral_after = r.max_dihedral_before;
  if (nt == 0 || surface.triangles.empty() || options.rounds == 0 || r.bad_before == 0) return Status::Ok();

  std::vector<std::array<std::int32_t, 3>> ids;
  if (options.surface_faces) {
    // The caller's check of these tets: only that it covers this surface is checked here.
    if (options.surface_faces->size() != surface.triangles.size())
      return InvalidArgument("move_surface_vertices: surface_faces has " + std::to_string(options.surface_faces->size()) +
                             " triangles, the surface " + std::to_string(surface.triangles.size()));
    for (std::size_t s = 0; s < surface.triangles.size(); ++s)
      for (int k = 0; k < 3; ++k) {
        const std::int32_t id = (*options.surface_faces)[s][k];
        if (id < 0 || static_cast<std::size_t>(id) >= tets.points.size() ||
            tets.points[static_cast<std::size_t>(id)] != surface.points[static_cast<std::size_t>(surface.triangles[s][k])])
          return InvalidArgument("move_surface_vertices: surface_faces do not match the tets at surface triangle " +
                                 std::to_string(s));
      }
    ids = *options.surface_faces;
  } else {
    const std::string problem = internal::check_conformity(surface, tets, &ids);
    if (!problem.empty()) return InvalidArgument("move_surface_vertices: the tets do not conform to the surface: " + problem);
  }
  const auto ns = surface.points.size();
  std::vector<std::int32_t> tet_point(ns, -1);    // surface point -> tet point
  std::vector<std::int32_t> surface_point(tets.points.size(), -1);
  for (std::size_t s = 0; s < surface.triangles.size(); ++s)
    for (int k = 0; k < 3; ++k) {
      tet_point[static_cast<std::size_t>(surface.triangles[s][k])] = ids[s][k];
      surface_point[static_cast<std::size_t>(ids[s][k])] = surface.triangles[s][k];
    }
  const core::Csr tris = core::vertex_triangles(surface);
  // Which surface points may move: tets all around (no triangle on the background), or any when
  // crossing_free is given; frozen ones never (by their class, below).
  auto on_background = [&](std::size_t t) { return surface.labels[t][0] == 0 || surface.labels[t][1] == 0; };
  std::vector<char> background(ns, 0);
  for (std::size_t s = 0; s < surface.triangles.size(); ++s) {
    if (on_background(s))
      for (std::int32_t v : surface.triangles[s]) background[static_cast<std::size_t>(v)] = 1;
  }
  std::vector<char> movable(ns, 1);
  if (!options.crossing_free)
    for (std::size_t i = 0; i < ns; ++i) movable[i] = static_cast<char>(!background[i]);
  // Curve neighbours: the other ends of a point's edges with three or more triangles.
  auto curve_neighbours = [&](std::int32_t v, std::vector<std::int32_t>& out) {
    out.clear();
    std::vector<std::int32_t> ends;
  std::vector<Vec3> normals;
    for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k)
      for (std::int32_t w : surface.triangles[static_cast<std::size_t>(tris.ids[k])])
        if (w != v) ends.push_back(w);
    std::sort(ends.begin(), ends.end());
    for (std::size_t i = 0; i < ends.size();) {
      std::size_t j = i;
      while (j < ends.size() && ends[j] == ends[i]) ++j;
      if (j - i >= 3) out.push_back(ends[i]);
      i = j;
    }
  };
  // Tet point -> tets.
  std::vector<std::int64_t> star_begin(tets.points.size() + 1, 0);
  for (const Tet& q : tets.tets)
    for (std::int32_t v : q) ++star_begin[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 1; i < star_begin.size(); ++i) star_begin[i] += star_begin[i - 1];
  std::vector<std::int64_t> star(static_cast<std::size_t>(star_begin.back()));
  {
    std::vector<std::int64_t> at(star_begin.begin(), star_begin.end() - 1);
    for (std::int64_t t = 0; t < nt; ++t)
      for (std::int32_t v : tets.tets[static_cast<std::size_t>(t)]) star[static_cast<std::size_t>(at[v]++)] = t;
  }

  const std::vector<Vec3> home = surface.points;
  std::vector<char> moved(ns, 0);
  // Visited without finding a move, and nothing around has moved since: the same candidates
  // would be tried on the same tets.
  std::vector<char> settled(ns, 0);
  std::vector<std::int32_t> neighbours;
  std::vector<Vec3> targets;
  std::vector<CGAL::Orientation> sign;
  std::vector<double> old_volume;
  std::vector<std::pair<Label, double>> change;
  std::map<Label, double> label_volume, volume_change;
  for (std::int64_t t = 0; t < nt; ++t) label_volume[tets.labels[static_cast<std::size_t>(t)]] += volume[static_cast<std::size_t>(t)];
  struct Candidate {
    double score;
    Vec3 p;
    std::vector<std::pair<Label, double>> change;
  };
  std::vector<Candidate> accepted;
  for (int round = 0; round < options.rounds; ++round) {
    ++r.rounds_run;
    std::vector<std::int32_t> candidates;  // surface points of bad tets
    for (std::int64_t t = 0; t < nt; ++t) {
      if (!bad_tet(t)) continue;
      for (std::int32_t v : tets.tets[static_cast<std::size_t>(t)]) {
        const std::int32_t s = surface_point[static_cast<std::size_t>(v)];
        if (s >= 0 && movable[static_cast<std::size_t>(s)] && !settled[static_cast<std::size_t>(s)]) candidates.push_back(s);
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    std::int64_t moves_this_round = 0;
    for (const std::int32_t s : candidates) {
      const NodeClass c = surface.node_classes[static_cast<std::size_t>(s)];
      const Vec3 p0 = surface.points[static_cast<std::size_t>(s)];
      // Candidates from the positions before the first round, so that a vertex moved in an
      // earlier round (or next to one) still lands on a triangle, or a curve edge, of the surface
      // as it was: the segment from a corner to a point of its triangle lies in the triangle.
      const Vec3 h = home[static_cast<std::size_t>(s)];
      targets.clear();
      if (c == NodeClass::kDomain || c == NodeClass::kInterface) {
        for (std::int64_t k = tris.offsets[s]; k < tris.offsets[s + 1]; ++k) {
          const Triangle& tr = surface.triangles[static_cast<std::size_t>(tris.ids[k])];
          std::int32_t a = -1, b = -1;
          for (std::int32_t w : tr)
            if (w != s) (a < 0 ? a : b) = w;
          const Vec3 &pa = home[static_cast<std::size_t>(a)], &pb = home[static_cast<std::size_t>(b)];
          targets.push_back(pa);
          targets.push_back(pb);
          targets.push_back({(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, (pa[2] + pb[2]) / 2});
          targets.push_back({(h[0] + pa[0] + pb[0]) / 3, (h[1] + pa[1] + pb[1]) / 3, (h[2] + pa[2] + pb[2]) / 3});
        }
      } else if (options.curve_vertices && (c == NodeClass::kJunction || c == NodeClass::kDomainJunction)) {
        curve_neighbours(s, neighbours);
        if (neighbours.size() != 2) continue;  // curve ends and branch points stay
        for (std::int32_t w : neighbours) targets.push_back(home[static_cast<std::size_t>(w)]);
      } else {
        continue;
      }
      const std::int32_t v = tet_point[static_cast<std::size_t>(s)];
      const auto b0 = star_begin[v], b1 = star_begin[v + 1];
      const bool outer = background[static_cast<std::size_t>(s)] != 0;
      double current = 180.0;
      std::int64_t bad_here = 0;
      sign.clear();
      old_volume.clear();
      for (auto k = b0; k < b1; ++k) {
        const auto t = static_cast<std::size_t>(star[k]);
        current = std::min(current, std::min(lo_deg[t], 180.0 - hi_deg[t]));
        bad_here += bad_tet(star[k]) ? 1 : 0;
        old_volume.push_back(volume[t]);
        const Tet& q = tets.tets[static_cast<std::size_t>(star[k])];
        sign.push_back(CGAL::orientation(point(tets.points[q[0]]), point(tets.points[q[1]]), point(tets.points[q[2]]),
                                         point(tets.points[q[3]])));
      }
      double floor = options.min_triangle_angle_deg;
      for (std::int64_t k = tris.offsets[s]; k < tris.offsets[s + 1]; ++k) {
        const Triangle& tr = surface.triangles[static_cast<std::size_t>(tris.ids[k])];
        floor = std::min(floor, smallest_angle_deg(surface.points[tr[0]], surface.points[tr[1]], surface.points[tr[2]]));
      }
      // Every admissible candidate that raises the worst angle around the vertex, best first.
      accepted.clear();
      for (const Vec3& target : targets) {
        for (const double step : {0.05, 0.1, 0.2, 0.3, 0.45}) {
          const Vec3 p{h[0] + step * (target[0] - h[0]), h[1] + step * (target[1] - h[1]),
                       h[2] + step * (target[2] - h[2])};
          tets.points[static_cast<std::size_t>(v)] = p;
          surface.points[static_cast<std::size_t>(s)] = p;
          bool ok = true;
          double score = 180.0;
          std::int64_t bad_new = 0;
          change.clear();
          for (auto k = b0; k < b1 && ok; ++k) {
            const Tet& q = tets.tets[static_cast<std::size_t>(star[k])];
            ok = CGAL::orientation(point(tets.points[q[0]]), point(tets.points[q[1]]), point(tets.points[q[2]]),
                                   point(tets.points[q[3]])) == sign[static_cast<std::size_t>(k - b0)];
            if (!ok) break;
            const TetRange sh = shape(star[k]);
            score = std::min(score, worst(sh));
            bad_new += is_bad(sh, options) ? 1 : 0;
            const Label l = tets.labels[static_cast<std::size_t>(star[k])];
            const double dv = sh.volume - old_volume[static_cast<std::size_t>(k - b0)];
            auto it = std::find_if(change.begin(), change.end(), [&](const auto& e) { return e.first == l; });
            if (it == change.end()) {
              change.push_back({l, dv});
            } else {
              it->second += dv;
            }
          }
          // No more bad tets around the vertex than before, and every label within its volume
          // budget (the changes of all moves so far added up).
          ok = ok && bad_new <= bad_here && score > current;
          for (const auto& [l, dv] : change) {
            if (!ok) break;
            ok = std::abs(volume_change[l] + dv) <= options.max_volume_change * std::abs(label_volume[l]);
          }
          for (std::int64_t k = tris.offsets[s]; k < tris.offsets[s + 1] && ok; ++k) {
            const Triangle& tr = surface.triangles[static_cast<std::size_t>(tris.ids[k])];
            ok = smallest_angle_deg(surface.points[tr[0]], surface.points[tr[1]], surface.points[tr[2]]) >= floor;
          }
          if (ok) accepted.push_back({score, p, change});
        }
      }
      std::stable_sort(accepted.begin(), accepted.end(),
                       [](const Candidate& x, const Candidate& y) { return x.score > y.score; });
      // On the background, the best candidate whose triangles cross nothing (a few tried).
      const Candidate* chosen = !outer && !accepted.empty() ? &accepted.front() : nullptr;
      constexpr std::size_t kCrossingTries = 4;
      for (std::size_t i = 0; outer && i < std::min(accepted.size(), kCrossingTries) && !chosen; ++i) {
        tets.points[static_cast<std::size_t>(v)] = accepted[i].p;
        surface.points[static_cast<std::size_t>(s)] = accepted[i].p;
        const std::span<const std::int32_t> own(tris.ids.data() + tris.offsets[s],
                                                static_cast<std::size_t>(tris.offsets[s + 1] - tris.offsets[s]));
        if (options.crossing_free(surface, own)) {
          chosen = &accepted[i];
        } else {
          ++r.crossing_vetoes;
        }
      }
      const Vec3 best_p = chosen ? chosen->p : p0;
      tets.points[static_cast<std::size_t>(v)] = best_p;
      surface.points[static_cast<std::size_t>(s)] = best_p;
      if (!chosen) settled[static_cast<std::size_t>(s)] = 1;
      if (chosen) {
        for (auto k = b0; k < b1; ++k) {
          store(star[k]);
          for (std::int32_t w : tets.tets[static_cast<std::size_t>(star[k])]) {
            const std::int32_t ws = surface_point[static_cast<std::size_t>(w)];
            if (ws >= 0) settled[static_cast<std::size_t>(ws)] = 0;
          }
        }
        for (const auto& [l, dv] : chosen->change) volume_change[l] += dv;
        ++r.moves;
        ++moves_this_round;
        moved[static_cast<std::size_t>(s)] = 1;
        r.largest_move_mm = std::max(r.largest_move_mm, std::sqrt((best_p[0] - h[0]) * (best_p[0] - h[0]) +
                                                                  (best_p[1] - h[1]) * (best_p[1] - h[1]) +
                                                                  (best_p[2] - h[2]) * (best_p[2] - h[2])));
      }
    }
    if (moves_this_round == 0) break;
  }
  r.vertices_moved = std::count(moved.begin(), moved.end(), 1);
  for (std::size_t i = 0; i < ns; ++i) r.background_vertices_moved += moved[i] && background[i] ? 1 : 0;
  measure(r.bad_after, r.min_dihedral_after, r.max_dihedral_after);
  return Status::Ok();
}

}  // namespace labelmesh::tetra
