// The sliver pass's own method: Steiner point insertion into small cavities, written by hand
// because no library available here does it with the boundary fixed (TetGen's -O does vertex
// insertion, but leaves the flat tets that span neighbouring surface triangles under -Y; CGAL's
// tetrahedral remeshing, measured in sliver_pass.cpp, did not remove them either).
//
// Why a star works: a cavity is a union of tets, so its boundary is a closed surface. If a point
// p sees every boundary face from the inside (each tet face+p positively oriented), the tets
// face+p cover each point of the cavity exactly winding-number (= 1) times: a valid
// tetrahedralization of the same polyhedron, with the same boundary faces.
// Position of p: a compass (pattern) search from a few start points (cavity centroid, the bad
// tet's centroid, the mean of the boundary vertices), maximizing min(smallest dihedral,
// 180 - largest dihedral) over the new tets.
#include "sliver_insertion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include <tbb/parallel_sort.h>

#include "labelmesh/core/parallel.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::tetra::internal {

namespace {

using FaceKey = std::array<std::int32_t, 3>;
struct KeyHash {
  std::size_t operator()(const FaceKey& k) const {
    std::size_t h = static_cast<std::uint32_t>(k[0]);
    h = h * 1000003u ^ static_cast<std::uint32_t>(k[1]);
    return h * 1000003u ^ static_cast<std::uint32_t>(k[2]);
  }
};
FaceKey sorted(std::int32_t a, std::int32_t b, std::int32_t c) {
  FaceKey k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}
// Faces opposite vertex f, ordered so that their normal points out of a positive tet.
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Smallest and largest dihedral angle (degrees) of tet abcd, and 6 x its signed volume: the
// only measures the search needs, without the rest of tet_shape (called millions of times).
struct Range {
  double min_deg = 0, max_deg = 180, det = 0;
};
// 6 x the signed volume of tet abcd and, when it is positive, the smallest and largest cosine of
// its dihedral angles.
struct Cosines {
  double det = 0, cmin = 1, cmax = -1;
};
Cosines dihedral_cosines(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  auto sub = [](const Vec3& x, const Vec3& y) { return Vec3{x[0] - y[0], x[1] - y[1], x[2] - y[2]}; };
  auto cross = [](const Vec3& x, const Vec3& y) {
    return Vec3{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
  };
  auto dot = [](const Vec3& x, const Vec3& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  Cosines r;
  const Vec3 ab = sub(b, a), ac = sub(c, a), ad = sub(d, a);
  r.det = dot(ab, cross(ac, ad));
  if (!(r.det > 0)) return r;
  // Outward normals of the faces opposite a, b, c, d.
  const Vec3 n[4] = {cross(sub(c, b), sub(d, b)), cross(ad, ac), cross(ab, ad), cross(ac, ab)};
  double len[4];
  for (int f = 0; f < 4; ++f) len[f] = std::sqrt(dot(n[f], n[f]));
  for (int f = 0; f < 4; ++f)
    for (int g = f + 1; g < 4; ++g) {
      const double cosine = -dot(n[f], n[g]) / (len[f] * len[g]);
      r.cmin = std::min(r.cmin, cosine);
      r.cmax = std::max(r.cmax, cosine);
    }
  return r;
}
constexpr double kDeg = 57.29577951308232;
Range to_range(const Cosines& c) {
  Range r;
  r.det = c.det;
  if (!(c.det > 0)) return r;
  r.min_deg = std::acos(std::clamp(c.cmax, -1.0, 1.0)) * kDeg;
  r.max_deg = std::acos(std::clamp(c.cmin, -1.0, 1.0)) * kDeg;
  return r;
}
Range dihedral_range(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return to_range(dihedral_cosines(a, b, c, d));
}

double score(const Range& r) {
  if (!(r.det > 0)) return -1;
  return std::min(r.min_deg, 180.0 - r.max_deg);
}

}  // namespace

InsertionReport insert_steiner_points(TetMesh& mesh, const std::vector<std::array<std::int32_t, 3>>& surface_faces,
                                      const InsertionOptions& options) {
  InsertionReport report;
  auto shape = [&](const Tet& v) {
    return dihedral_range(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]);
  };
  auto is_very_bad = [](const Range& s) { return !(s.det > 0) || s.min_deg < 5.0; };
  auto is_bad = [&](const Range& s) {
    return !(s.det > 0) || s.min_deg < options.min_dihedral_deg || s.max_deg > options.max_dihedral_deg;
  };
  const auto n_tets = static_cast<std::int64_t>(mesh.tets.size());
  const std::size_t n_points = mesh.points.size();
  // Tet ids are int32 in the face adjacency: a larger mesh is left as it is, and no cavity is
  // replaced once its new tets would not fit (see apply's caller).
  constexpr std::int64_t kMaxTets = std::numeric_limits<std::int32_t>::max();
  if (n_tets >= kMaxTets) return report;

  // The work happens near the bad tets: only the tets within two vertex rings of them (the
  // `region`) get face adjacency (`nb` below; on the atlas phantom 5.0 M of 6.9 M tets, as its
  // 24,000 bad tets lie all over the surface). A cavity is a ring of face neighbours of a bad tet
  // (inside the region: ring 1 shares a vertex with the tet, ring 2 with ring 1) or the star of
  // one of its vertices, which is moved; a vertex is only moved when all of its tets are in the
  // region (`complete`), so the re-placed star, found through the faces around the vertex, is
  // the vertex's whole star. New tets, made in a cavity, are in the region too.
  std::vector<char> alive(mesh.tets.size(), 1);
  std::vector<char> mark(n_points, 0);  // 1: vertex of a bad tet, 2: vertex of a ring-1 tet
  {
    // The shapes of all tets in parallel (their angles are most of this pass over the mesh).
    std::vector<char> bad_tet(static_cast<std::size_t>(n_tets), 0);
    core::parallel_for_chunks(0, n_tets, 1 << 15, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t t = b; t < e; ++t) bad_tet[static_cast<std::size_t>(t)] = is_bad(shape(mesh.tets[t]));
    });
    for (std::int64_t t = 0; t < n_tets; ++t) {
      if (!bad_tet[static_cast<std::size_t>(t)]) continue;
      for (std::int32_t x : mesh.tets[t]) mark[x] = 1;
    }
  }
  for (std::int64_t t = 0; t < n_tets; ++t) {
    const Tet& v = mesh.tets[t];
    if (mark[v[0]] != 1 && mark[v[1]] != 1 && mark[v[2]] != 1 && mark[v[3]] != 1) continue;
    for (std::int32_t x : v) mark[x] = mark[x] == 1 ? 1 : 2;
  }
  std::vector<std::int64_t> region;
  for (std::int64_t t = 0; t < n_tets; ++t) {
    const Tet& v = mesh.tets[t];
    if (mark[v[0]] || mark[v[1]] || mark[v[2]] || mark[v[3]]) region.push_back(t);
  }
  // complete[x]: every tet of x is in the region (x is a vertex of a bad or a ring-1 tet).
  std::vector<char> complete(n_points, 0);
  for (std::size_t x = 0; x < n_points; ++x) complete[x] = mark[x] != 0;
  mark.clear();
  mark.shrink_to_fit();

  // Surface faces and edges as sorted keys (binary search): two hash sets of the atlas
  // phantom's 1.4 M triangles and 2 M edges took 2 s to build.
  auto edge_key = [](std::int32_t a, std::int32_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  };
  std::vector<char> surface_point(n_points, 0);
  std::vector<FaceKey> surface_face_keys;
  std::vector<std::uint64_t> surface_edges;
  surface_face_keys.reserve(surface_faces.size());
  surface_edges.reserve(3 * surface_faces.size());
  for (const auto& f : surface_faces) {
    surface_face_keys.push_back(sorted(f[0], f[1], f[2]));
    for (int c = 0; c < 3; ++c) surface_edges.push_back(edge_key(f[c], f[(c + 1) % 3]));
    for (std::int32_t v : f) surface_point[v] = 1;
  }
  tbb::parallel_sort(surface_face_keys.begin(), surface_face_keys.end());
  tbb::parallel_sort(surface_edges.begin(), surface_edges.end());
  surface_edges.erase(std::unique(surface_edges.begin(), surface_edges.end()), surface_edges.end());
  auto is_surface_face = [&](const FaceKey& k) {
    return std::binary_search(surface_face_keys.begin(), surface_face_keys.end(), k);
  };
  auto is_surface_edge = [&](std::int32_t a, std::int32_t b) {
    return std::binary_search(surface_edges.begin(), surface_edges.end(), edge_key(a, b));
  };

  // Face neighbours of the region's tets: nb[t][f] is the tet across the face opposite vertex f
  // of t (kFace[f]), or -1 when no region tet is there (a face on the boundary of all tets, or
  // one shared with a tet outside the region). Found through the region tets of each face's
  // corner with the fewest of them (a vertex-to-tets table, freed after), in parallel; a hash
  // map of the region's faces (20 M of them on the atlas phantom) took 9.5 s to build and most
  // of the pass's memory. A replaced cavity's new tets are linked to the tets outside it and to
  // each other in `apply`, so nb of a live tet never points to a removed one.
  std::vector<std::array<std::int32_t, 4>> nb(mesh.tets.size(), {-1, -1, -1, -1});
  {
    std::vector<std::int64_t> start(n_points + 1, 0);
    for (std::int64_t t : region)
      for (std::int32_t x : mesh.tets[t]) ++start[static_cast<std::size_t>(x) + 1];
    for (std::size_t x = 0; x < n_points; ++x) start[x + 1] += start[x];
    std::vector<std::int32_t> star(static_cast<std::size_t>(start[n_points]));
    {
      std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
      for (std::int64_t t : region)
        for (std::int32_t x : mesh.tets[t]) star[static_cast<std::size_t>(fill[x]++)] = static_cast<std::int32_t>(t);
    }
    const auto n_region = static_cast<std::int64_t>(region.size());
    core::parallel_for_chunks(0, n_region, 1 << 14, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t i = b; i < e; ++i) {
        const std::int64_t t = region[static_cast<std::size_t>(i)];
        const Tet& v = mesh.tets[t];
        for (int f = 0; f < 4; ++f) {
          const std::int32_t a = v[kFace[f][0]], c1 = v[kFace[f][1]], c2 = v[kFace[f][2]];
          std::int32_t pivot = a, o1 = c1, o2 = c2;
          auto size_of = [&](std::int32_t x) { return start[x + 1] - start[x]; };
          if (size_of(c1) < size_of(pivot)) pivot = c1, o1 = a, o2 = c2;
          if (size_of(c2) < size_of(pivot)) pivot = c2, o1 = a, o2 = c1;
          for (std::int64_t s = start[pivot]; s < start[pivot + 1]; ++s) {
            const std::int32_t u = star[static_cast<std::size_t>(s)];
            if (u == t) continue;
            const Tet& w = mesh.tets[u];
            const bool has1 = w[0] == o1 || w[1] == o1 || w[2] == o1 || w[3] == o1;
            const bool has2 = w[0] == o2 || w[1] == o2 || w[2] == o2 || w[3] == o2;
            if (has1 && has2) {
              nb[t][f] = u;
              break;
            }
          }
        }
      }
    });
  }
  // The tets around edge (a, b) of tet t, walking through the faces that hold the edge; empty
  // when the walk leaves the indexed region or meets a face with no tet beyond it.
  auto edge_ring = [&](std::int64_t t, std::int32_t a, std::int32_t b, std::vector<std::int64_t>& ring) {
    ring.clear();
    std::int64_t cur = t;
    std::int32_t from = -1;  // the third vertex of the face we entered cur through
    for (int guard = 0; guard < 64; ++guard) {
      ring.push_back(cur);
      const Tet& v = mesh.tets[cur];
      std::int32_t others[2], n_others = 0;
      for (std::int32_t x : v)
        if (x != a && x != b) others[n_others++] = x;
      if (n_others != 2) return false;
      const std::int32_t exit_vertex = others[0] == from ? others[1] : others[0];
      const std::int32_t opposite = others[0] == exit_vertex ? others[1] : others[0];
      int slot = 0;
      while (v[slot] != opposite) ++slot;
      const std::int64_t next = nb[cur][slot];
      if (next < 0 || !alive[next] || mesh.labels[next] != mesh.labels[t]) return false;
      if (next == t) return true;
      from = exit_vertex;
      cur = next;
    }
    return false;
  };

  // One bad tet's step, as a function of the mesh it reads: the cavities tried in turn (the star
  // of each interior vertex of the tet, re-placing the vertex; the tets around each of its edges
  // that are not surface edges, from a new vertex starting at the edge's mid-point, which sees
  // every face of that ring: the flat tets spanning two nearly coplanar surface triangles go this
  // way; then the tet with 1 and 2 rings of neighbours, from a new vertex) and the first that
  // wins. `read` gets every tet it looked at: the outcome stays valid as long as none of them is
  // removed (a face or a vertex star can only change through a removed tet that held it).
  struct Outcome {
    bool replace = false;
    std::vector<std::int64_t> cavity;
    std::vector<std::array<std::int32_t, 3>> bfaces;
    std::vector<std::pair<std::int32_t, int>> bowner;  // per boundary face: its cavity tet and slot
    Vec3 p{0, 0, 0};
    std::vector<std::int64_t> read;
  };
  auto evaluate = [&](std::int64_t t, Outcome& out) {
    out.replace = false;
    out.cavity.clear();
    out.bfaces.clear();
    out.bowner.clear();
    out.read.clear();
    out.read.push_back(t);
    std::vector<std::int32_t> interior;
    for (std::int32_t x : mesh.tets[t])
      if (!surface_point[x] && complete[x]) interior.push_back(x);
    std::vector<std::array<std::int32_t, 2>> inner_edges;
    {
      const Tet& v = mesh.tets[t];
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
          if (!is_surface_edge(v[i], v[j])) inner_edges.push_back({v[i], v[j]});
    }
    const int n_vertex = static_cast<int>(interior.size()), n_edge = static_cast<int>(inner_edges.size());
    const int attempts = n_vertex + n_edge + 2;
    std::vector<std::int64_t> ring;
    std::vector<std::int64_t> cavity;
    std::unordered_set<std::int64_t> in_cavity;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      cavity.clear();
      in_cavity.clear();
      const bool vertex_star = attempt < n_vertex;
      const bool around_edge = !vertex_star && attempt < n_vertex + n_edge;
      const int rings = vertex_star || around_edge ? 0 : attempt - n_vertex - n_edge + 1;
      if (around_edge) {
        const auto& e = inner_edges[attempt - n_vertex];
        const bool closed = edge_ring(t, e[0], e[1], ring);
        out.read.insert(out.read.end(), ring.begin(), ring.end());
        if (!closed) continue;
        for (std::int64_t c : ring)
          if (in_cavity.insert(c).second) cavity.push_back(c);
      } else if (vertex_star) {
        // The vertex's star, through the faces that hold it (all in the region: it is complete),
        // in ascending tet order.
        const std::int32_t x = interior[attempt];
        cavity.push_back(t);
        in_cavity.insert(t);
        for (std::size_t i = 0; i < cavity.size(); ++i) {
          const Tet& v = mesh.tets[cavity[i]];
          for (int f = 0; f < 4; ++f) {
            if (v[f] == x) continue;  // the face opposite x does not hold it
            const std::int64_t n = nb[cavity[i]][f];
            if (n >= 0 && alive[n] && in_cavity.insert(n).second) cavity.push_back(n);
          }
        }
        std::sort(cavity.begin(), cavity.end());
        out.read.insert(out.read.end(), cavity.begin(), cavity.end());
      } else {
        cavity.push_back(t);
        in_cavity.insert(t);
      }
      std::size_t layer_begin = 0;
      for (int r = 0; r < rings; ++r) {
        const std::size_t layer_end = cavity.size();
        for (std::size_t i = layer_begin; i < layer_end; ++i) {
          const Tet& v = mesh.tets[cavity[i]];
          for (int f = 0; f < 4; ++f) {
            const std::int64_t n = nb[cavity[i]][f];
            if (n < 0) continue;
            // A face between two labels is a surface face (the input conforms); one between tets of
            // one label is not, unless the surface has a triangle with one label on both sides.
            if (mesh.labels[n] != mesh.labels[t]) continue;
            if (is_surface_face(sorted(v[kFace[f][0]], v[kFace[f][1]], v[kFace[f][2]]))) continue;
            out.read.push_back(n);
            if (in_cavity.insert(n).second) cavity.push_back(n);
          }
        }
        layer_begin = layer_end;
      }
      // Its boundary faces, oriented outward.
      struct Side {
        std::array<std::int32_t, 3> face;
        std::int32_t tet;  // the cavity tet that has it, and its slot (face opposite tet's vertex slot)
        int slot;
      };
      std::unordered_map<FaceKey, Side, KeyHash> boundary;
      double worst_old = 1e300;
      int bad_old = 0, very_bad_old = 0;
      Vec3 centroid{0, 0, 0};
      double volume = 0;
      for (std::int64_t c : cavity) {
        const Tet& v = mesh.tets[c];
        const Range s = shape(v);
        worst_old = std::min(worst_old, score(s));
        bad_old += is_bad(s) ? 1 : 0;
        very_bad_old += is_very_bad(s) ? 1 : 0;
        const double tet_volume = s.det / 6;
        for (int a = 0; a < 3; ++a)
          centroid[a] += tet_volume * (mesh.points[v[0]][a] + mesh.points[v[1]][a] + mesh.points[v[2]][a] + mesh.points[v[3]][a]) / 4;
        volume += tet_volume;
        for (int slot = 0; slot < 4; ++slot) {
          const auto& f = kFace[slot];
          const FaceKey k = sorted(v[f[0]], v[f[1]], v[f[2]]);
          auto it = boundary.find(k);
          if (it != boundary.end()) {
            boundary.erase(it);
          } else {
            boundary.emplace(k, Side{{v[f[0]], v[f[1]], v[f[2]]}, static_cast<std::int32_t>(c), slot});
          }
        }
      }
      if (!(volume > 0)) continue;
      for (double& x : centroid) x /= volume;
      std::vector<std::array<std::int32_t, 3>> bfaces;
      std::vector<std::pair<std::int32_t, int>> bowner;
      bfaces.reserve(boundary.size());
      bowner.reserve(boundary.size());
      Vec3 vertex_mean{0, 0, 0};
      double edge = 0;
      for (const auto& [k, side] : boundary) {
        const auto& f = side.face;
        bfaces.push_back(f);
        bowner.push_back({side.tet, side.slot});
        for (int a = 0; a < 3; ++a) vertex_mean[a] += (mesh.points[f[0]][a] + mesh.points[f[1]][a] + mesh.points[f[2]][a]) / 3;
        const Vec3 &p = mesh.points[f[0]], &q = mesh.points[f[1]];
        edge += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      }
      for (double& x : vertex_mean) x /= static_cast<double>(bfaces.size());
      edge /= static_cast<double>(bfaces.size());
      // The worst score of the star from p, or any value <= `floor` once it is known to be there.
      // A tet whose score cannot be below the running minimum q needs no acos: its score is at
      // least q exactly when its largest dihedral cosine is at most cos(q) and its smallest at
      // least -cos(q) (a score is at most 70.5 degrees, so q is below 90 after the first tet).
      // The skip leaves a margin far above round-off, so q comes out bit for bit the same.
      auto quality_at = [&](const Vec3& p, double floor) {
        double q = 1e300, cos_q = -2;  // cos_q: cos(q), or -2 while q is not in (0, 90)
        for (const auto& f : bfaces) {
          // f is outward: (f0, f2, f1, p) is positive when p is inside.
          const Cosines c = dihedral_cosines(mesh.points[f[0]], mesh.points[f[2]], mesh.points[f[1]], p);
          if (c.det > 0 && c.cmax < cos_q - 1e-12 && c.cmin > 1e-12 - cos_q) continue;
          const double s_f = score(to_range(c));
          if (s_f < q) {
            q = s_f;
            cos_q = q > 0 && q < 90 ? std::cos(q / kDeg) : -2;
          }
          if (q <= floor) return q;  // cannot win any more
        }
        return q;
      };
      Vec3 tet_centroid{0, 0, 0};
      for (int k = 0; k < 4; ++k)
        for (int a = 0; a < 3; ++a) tet_centroid[a] += mesh.points[mesh.tets[t][k]][a] / 4;
      Vec3 best_p = centroid;
      double best = -1e300;
      std::vector<Vec3> starts{centroid, vertex_mean, tet_centroid};
      if (vertex_star) starts.push_back(mesh.points[interior[attempt]]);
      if (around_edge) {
        const auto& e = inner_edges[attempt - n_vertex];
        const Vec3 &p = mesh.points[e[0]], &q = mesh.points[e[1]];
        starts.push_back({(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2});
      }
      for (const Vec3& start : starts) {
        Vec3 p = start;
        double q = quality_at(p, std::max(worst_old, best));
        double step = 0.25 * edge;
        for (int it = 0; it < 40 && step > 1e-3 * edge; ++it) {
          bool moved = false;
          for (int a = 0; a < 3 && !moved; ++a)
            for (double sgn : {1.0, -1.0}) {
              Vec3 c = p;
              c[a] += sgn * step;
              const double qc = quality_at(c, q);
              if (qc > q) {
                p = c;
                q = qc;
                moved = true;
                break;
              }
            }
          if (!moved) step *= 0.5;
        }
        if (q > best) {
          best = q;
          best_p = p;
        }
      }
      if (!(best > worst_old + 1e-9)) continue;
      // Not more bad tets than before either (a better worst angle could spread badness) ...
      int bad_new = 0, very_bad_new = 0;
      for (const auto& f : bfaces) {
        const Range r = dihedral_range(mesh.points[f[0]], mesh.points[f[2]], mesh.points[f[1]], best_p);
        bad_new += is_bad(r) ? 1 : 0;
        very_bad_new += is_very_bad(r) ? 1 : 0;
      }
      // ... except for a tet under 5 degrees, the worst kind for a solver: removing it wins, as
      // long as no more tets under 5 degrees come in its place.
      if (bad_new > bad_old && worst_old >= 5) continue;
      if (very_bad_new > very_bad_old) continue;
      out.replace = true;
      out.cavity = cavity;
      out.bfaces = std::move(bfaces);
      out.bowner = std::move(bowner);
      out.p = best_p;
      return;
    }
  };
  // Replaces the cavity by the star; `killed_in` marks its tets with the batch number.
  std::vector<std::int32_t> killed_in(mesh.tets.size(), -1);
  struct EdgeSide {
    std::uint64_t key;
    std::int32_t tet;
    int slot;
    bool operator<(const EdgeSide& o) const { return key != o.key ? key < o.key : tet < o.tet; }
  };
  std::vector<EdgeSide> edge_sides;
  auto apply = [&](std::int64_t t, const Outcome& o, std::int32_t batch_no) {
    const auto pid = static_cast<std::int32_t>(mesh.points.size());
    mesh.points.push_back(o.p);
    surface_point.push_back(0);
    complete.push_back(1);
    const Label label = mesh.labels[t];
    for (std::int64_t c : o.cavity) {
      alive[c] = 0;
      killed_in[static_cast<std::size_t>(c)] = batch_no;
    }
    // New tet j = (f0, f2, f1, p) of boundary face j: slot 3 (the face without p) is face j, whose
    // tet beyond (outside the cavity) now faces the new tet; slots 0, 1, 2 hold p and the face's
    // edges (f1, f2), (f0, f1), (f0, f2), each shared with the new tet of the boundary face on
    // the edge's other side.
    const auto first = static_cast<std::int32_t>(mesh.tets.size());
    for (std::size_t j = 0; j < o.bfaces.size(); ++j) {
      const auto& f = o.bfaces[j];
      const auto id = static_cast<std::int32_t>(mesh.tets.size());
      mesh.tets.push_back({f[0], f[2], f[1], pid});
      mesh.labels.push_back(label);
      alive.push_back(1);
      killed_in.push_back(-1);
      region.push_back(id);
      const auto [c, slot] = o.bowner[j];
      const std::int32_t beyond = nb[c][slot];
      nb.push_back({-1, -1, -1, beyond});
      if (beyond >= 0)
        for (auto& n : nb[beyond])
          if (n == c) n = id;
    }
    edge_sides.clear();
    for (std::size_t j = 0; j < o.bfaces.size(); ++j) {
      const auto& f = o.bfaces[j];
      const auto id = first + static_cast<std::int32_t>(j);
      edge_sides.push_back({edge_key(f[1], f[2]), id, 0});
      edge_sides.push_back({edge_key(f[0], f[1]), id, 1});
      edge_sides.push_back({edge_key(f[0], f[2]), id, 2});
    }
    std::sort(edge_sides.begin(), edge_sides.end());
    for (std::size_t i = 0; i + 1 < edge_sides.size(); i += 2) {
      const EdgeSide &x = edge_sides[i], &y = edge_sides[i + 1];
      if (x.key != y.key) {  // not a closed boundary: cannot happen for a star every face sees
        --i;
        continue;
      }
      nb[x.tet][x.slot] = y.tet;
      nb[y.tet][y.slot] = x.tet;
    }
  };

  // Bad tets are taken worst first in batches of a fixed size. A batch's steps are evaluated in
  // parallel on the mesh as the batch found it, then applied in order; a step that read a tet an
  // earlier step of the batch removed is evaluated again before it is applied. So every step sees
  // what it would see one after the other: the result is the serial one, for any thread count
  // and batch size. (Most of the pass's time is the pattern search inside evaluate.)
  const std::int64_t batch = std::max<std::int64_t>(1, options.batch);
  std::vector<Outcome> outcomes(static_cast<std::size_t>(batch));
  Outcome again;
  std::int32_t batch_no = 0;
  for (int round = 0; round < options.rounds; ++round) {
    std::vector<std::pair<double, std::int64_t>> bad;
    {
      const auto n_region = static_cast<std::int64_t>(region.size());
      std::vector<double> region_score(region.size(), 0.0);
      std::vector<char> region_bad(region.size(), 0);
      core::parallel_for_chunks(0, n_region, 1 << 14, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
        for (std::int64_t i = b; i < e; ++i) {
          const std::int64_t t = region[static_cast<std::size_t>(i)];
          if (!alive[t]) continue;
          const Range s = shape(mesh.tets[t]);
          region_bad[static_cast<std::size_t>(i)] = is_bad(s);
          region_score[static_cast<std::size_t>(i)] = score(s);
        }
      });
      for (std::size_t i = 0; i < region.size(); ++i)
        if (region_bad[i]) bad.push_back({region_score[i], region[i]});
    }
    if (bad.empty()) break;
    std::sort(bad.begin(), bad.end());
    std::int64_t replaced_this_round = 0;
    const auto n_bad = static_cast<std::int64_t>(bad.size());
    for (std::int64_t b0 = 0; b0 < n_bad; b0 += batch, ++batch_no) {
      const std::int64_t b1 = std::min(n_bad, b0 + batch);
      core::parallel_for_chunks(b0, b1, 1, 0, [&](std::int64_t i0, std::int64_t i1, std::int64_t) {
        for (std::int64_t i = i0; i < i1; ++i) {
          const std::int64_t t = bad[static_cast<std::size_t>(i)].second;
          Outcome& o = outcomes[static_cast<std::size_t>(i - b0)];
          if (alive[t]) {
            evaluate(t, o);
          } else {
            o.replace = false;
            o.read.clear();
          }
        }
      });
      for (std::int64_t i = b0; i < b1; ++i) {
        const std::int64_t t = bad[static_cast<std::size_t>(i)].second;
        if (!alive[t]) continue;
        ++report.attempts;
        const Outcome* o = &outcomes[static_cast<std::size_t>(i - b0)];
        const bool stale = std::any_of(o->read.begin(), o->read.end(), [&](std::int64_t x) {
          return killed_in[static_cast<std::size_t>(x)] == batch_no;
        });
        if (stale) {
          ++report.reevaluated;
          evaluate(t, again);
          o = &again;
        }
        if (!o->replace) continue;
        if (static_cast<std::int64_t>(mesh.tets.size() + o->bfaces.size()) >= kMaxTets) continue;
        apply(t, *o, batch_no);
        ++report.replaced;
        ++replaced_this_round;
      }
    }
    if (replaced_this_round == 0) break;
  }

  // Compact: drop removed tets and unused points.
  TetMesh out;
  std::vector<std::int32_t> id(mesh.points.size(), -1);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    if (!alive[t]) continue;
    Tet v = mesh.tets[t];
    for (auto& x : v) {
      if (id[x] < 0) {
        id[x] = static_cast<std::int32_t>(out.points.size());
        out.points.push_back(mesh.points[x]);
      }
      x = id[x];
    }
    out.tets.push_back(v);
    out.labels.push_back(mesh.labels[t]);
  }
  mesh = std::move(out);
  return report;
}

}  // namespace labelmesh::tetra::internal
