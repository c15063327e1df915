#include "conformity.h"

#include <algorithm>
#include <unordered_map>

#include <tbb/parallel_sort.h>

#include "labelmesh/core/parallel.h"

namespace labelmesh::tetra::internal {

namespace {

struct KeyHash {
  std::size_t operator()(const std::array<std::int32_t, 3>& k) const {
    std::size_t h = static_cast<std::uint32_t>(k[0]);
    h = h * 1000003u ^ static_cast<std::uint32_t>(k[1]);
    h = h * 1000003u ^ static_cast<std::uint32_t>(k[2]);
    return h;
  }
};
using FaceKey = std::array<std::int32_t, 3>;
FaceKey sorted(std::int32_t a, std::int32_t b, std::int32_t c) {
  FaceKey k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

double det(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
  const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
  const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
  return bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
}

// Tet point ids of the surface triangles' corners, found by position (-Y keeps surface points
// bit-exact): one sorted array of the tet points and a binary search per corner, instead of a
// std::map of every point. Empty when a corner is not a tet point (`missing` is then its triangle).
std::vector<std::array<std::int32_t, 3>> surface_face_ids(const SurfaceMesh& surface, const TetMesh& mesh,
                                                          std::int64_t& missing) {
  std::vector<std::int32_t> order(mesh.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::int32_t>(i);
  // (position, id) is a total order: the same result for any thread count.
  tbb::parallel_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return mesh.points[a] < mesh.points[b] || (mesh.points[a] == mesh.points[b] && a < b);
  });
  std::vector<std::array<std::int32_t, 3>> out;
  out.reserve(surface.triangles.size());
  missing = -1;
  // One search per surface point, not per corner (six corners per point on a closed surface).
  constexpr std::int32_t kNotSearched = -2, kAbsent = -1;
  std::vector<std::int32_t> point_id(surface.points.size(), kNotSearched);
  for (std::size_t s = 0; s < surface.triangles.size(); ++s) {
    std::array<std::int32_t, 3> id{};
    for (int k = 0; k < 3; ++k) {
      std::int32_t& found = point_id[static_cast<std::size_t>(surface.triangles[s][k])];
      if (found == kNotSearched) {
        const Vec3& p = surface.points[surface.triangles[s][k]];
        auto it = std::lower_bound(order.begin(), order.end(), p,
                                   [&](std::int32_t a, const Vec3& q) { return mesh.points[a] < q; });
        found = it == order.end() || mesh.points[*it] != p ? kAbsent : *it;  // the first of equal points
      }
      if (found == kAbsent) {
        missing = static_cast<std::int64_t>(s);
        return {};
      }
      id[k] = found;
    }
    out.push_back(id);
  }
  return out;
}

// Checks that every surface triangle is a face of `mesh` with labels[0] behind and labels[1] in
// front (background = no tet), that tets are positive, and returns "" or what is wrong. Only the
// surface's faces are indexed (a hash map of ~1/20 of the tet faces), and each tet face is looked
// up in it. `ids`: the surface triangles as tet point ids, for the insertion.
}  // namespace

std::string check_conformity(const SurfaceMesh& surface, const TetMesh& mesh,
                             std::vector<std::array<std::int32_t, 3>>* ids) {
  std::int64_t missing = -1;
  std::vector<std::array<std::int32_t, 3>> face_ids = surface_face_ids(surface, mesh, missing);
  if (missing >= 0) return "surface point of triangle " + std::to_string(missing) + " is not a tet vertex";
  std::unordered_map<FaceKey, std::int32_t, KeyHash> index;
  index.reserve(face_ids.size());
  for (std::size_t s = 0; s < face_ids.size(); ++s) {
    const auto& f = face_ids[s];
    index.emplace(sorted(f[0], f[1], f[2]), static_cast<std::int32_t>(s));
  }
  // Only a face whose three corners are surface points can be a surface face: the other faces
  // (most of them; all four of an inner tet's) skip the hash lookup. On the atlas phantom's 7 M
  // tets the 28 M lookups, each a cache miss, were 11 s of CPU over the run's checks.
  std::vector<std::uint8_t> on_surface(mesh.points.size(), 0);
  for (const auto& f : face_ids)
    for (std::int32_t v : f) on_surface[static_cast<std::size_t>(v)] = 1;
  // Per surface triangle, the (tet, face) pairs that have it: at most 2 are stored, `count` counts.
  // The tets are scanned in parallel chunks; each chunk lists its hits, and the lists are taken
  // in chunk order, so owners and the first bad tet are those of one serial scan.
  std::vector<std::array<std::pair<std::int64_t, int>, 2>> owners(face_ids.size(), {{{-1, 0}, {-1, 0}}});
  std::vector<std::int32_t> count(face_ids.size(), 0);
  static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  constexpr std::int64_t kChunk = 1 << 15;
  const auto n_tets = static_cast<std::int64_t>(mesh.tets.size());
  const std::int64_t chunks = (n_tets + kChunk - 1) / kChunk;
  struct Hit {
    std::int32_t s;
    std::int64_t t;
    int f;
  };
  std::vector<std::vector<Hit>> hits(static_cast<std::size_t>(chunks));
  std::vector<std::int64_t> not_positive(static_cast<std::size_t>(chunks), -1);
  core::parallel_for_chunks(0, n_tets, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    auto& out = hits[static_cast<std::size_t>(c)];
    for (std::int64_t t = b; t < e; ++t) {
      const Tet& v = mesh.tets[static_cast<std::size_t>(t)];
      if (!(det(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]) > 0)) {
        not_positive[static_cast<std::size_t>(c)] = t;
        return;
      }
      const int surface_corners = on_surface[v[0]] + on_surface[v[1]] + on_surface[v[2]] + on_surface[v[3]];
      if (surface_corners < 3) continue;
      for (int f = 0; f < 4; ++f) {
        if (surface_corners == 3 && on_surface[v[f]]) continue;  // the face without v[f] has an inner corner
        auto it = index.find(sorted(v[kFace[f][0]], v[kFace[f][1]], v[kFace[f][2]]));
        if (it != index.end()) out.push_back({it->second, t, f});
      }
    }
  });
  for (std::size_t c = 0; c < hits.size(); ++c) {
    if (not_positive[c] >= 0) return "tet " + std::to_string(not_positive[c]) + " is not positively oriented";
    for (const Hit& h : hits[c]) {
      if (count[h.s] < 2) owners[h.s][count[h.s]] = {h.t, h.f};
      ++count[h.s];
    }
  }
  for (std::size_t s = 0; s < face_ids.size(); ++s) {
    const auto& id = face_ids[s];
    if (count[s] == 0) return "surface triangle " + std::to_string(s) + " is not a tet face";
    const LabelPair lp = surface.labels[s];
    const std::int32_t expected = lp[1] == 0 ? 1 : 2;
    if (count[s] != expected)
      return "surface triangle " + std::to_string(s) + " has " + std::to_string(count[s]) + " tets, expected " +
             std::to_string(expected);
    const Vec3 &A = mesh.points[id[0]], &B = mesh.points[id[1]], &C = mesh.points[id[2]];
    for (std::int32_t o = 0; o < count[s]; ++o) {
      const auto [t, f] = owners[s][o];
      const Vec3& D = mesh.points[mesh.tets[t][f]];
      const Label want = det(A, B, C, D) > 0 ? lp[1] : lp[0];
      if (mesh.labels[t] != want)
        return "the tet behind/in front of surface triangle " + std::to_string(s) + " has label " +
               std::to_string(mesh.labels[t]) + ", expected " + std::to_string(want);
    }
  }
  if (ids) *ids = std::move(face_ids);
  return "";
}

}  // namespace labelmesh::tetra::internal
