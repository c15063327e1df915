// Quality measures of a tet mesh. Per tet: signed volume (det / 6), the six dihedral angles from
// the outward normals of the four faces (dihedral at the edge shared by faces a and b is
// pi - angle(n_a, n_b)), and the radius-edge ratio, circumradius / shortest edge, with the
// circumradius |l_a^2 (b x c) + l_b^2 (c x a) + l_c^2 (a x b)| / (12 V) for the edge vectors
// a, b, c from vertex 0 (Shewchuk, "What is a good linear finite element?", 2002). Aspect ratio
// and scaled Jacobian follow Verdict (Stimpson et al., "The Verdict geometric quality library",
// 2007): l_max / (2 sqrt(6) r_in) and 6 V sqrt(2) / max over corners of the edge-length product.
// measure_quality gathers them per label for the report, with histograms and the bad tets.
#include "labelmesh/tetra/tet_quality.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>
#include <utility>
#include <vector>

#include "labelmesh/core/parallel.h"
#include "labelmesh/core/vec3.h"
#include "point_hash.h"

namespace labelmesh::tetra {

namespace {

using core::cross;
using core::dot;
using core::sub;

constexpr double kPi = 3.14159265358979323846;

// Face f of a tet is the one opposite vertex f, in this order (outward for a positive tet).
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// The unit outward normal of face f; `length` gets the cross product's length (twice the area).
Vec3 unit_face_normal(const Vec3 (&p)[4], int f, double* length = nullptr) {
  Vec3 n = cross(sub(p[kFace[f][1]], p[kFace[f][0]]), sub(p[kFace[f][2]], p[kFace[f][0]]));
  const double len = std::sqrt(dot(n, n));
  if (length) *length = len;
  for (double& x : n) x /= len;
  return n;
}

// The dihedral angle (degrees) at an edge whose faces' unit normals have cosine x, clamped to
// [-1, 1]; non-decreasing in x.
double dihedral_of_cosine(double x) { return 180.0 - std::acos(x) * 180.0 / kPi; }

// The dihedral angle at the edge between faces with unit normals n and m (degrees).
double dihedral_deg(const Vec3& n, const Vec3& m) { return dihedral_of_cosine(std::clamp(dot(n, m), -1.0, 1.0)); }

// Circumradius of the tet on edge vectors a, b, c from one vertex, with det = a . (b x c) > 0.
double circumradius(const Vec3& a, const Vec3& b, const Vec3& c, double det) {
  const double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
  const Vec3 bc = cross(b, c), ca = cross(c, a), ab = cross(a, b);
  const Vec3 r{la * bc[0] + lb * ca[0] + lc * ab[0], la * bc[1] + lb * ca[1] + lc * ab[1],
               la * bc[2] + lb * ca[2] + lc * ab[2]};
  return std::sqrt(dot(r, r)) / (2.0 * det);
}

}  // namespace

TetMeasures measure_tets(const TetMesh& mesh) {
  // In parallel chunks of fixed size, combined in chunk order: the same figures for any thread
  // count. Within a chunk, runs of one label share one map entry.
  struct Part {
    std::map<Label, std::int64_t> count;
    std::map<Label, double> volume;
    double min_dihedral = std::numeric_limits<double>::infinity();
    double max_dihedral = -std::numeric_limits<double>::infinity();
    double max_ratio = 0;
    std::int64_t inverted = 0;
    bool any = false;
  };
  constexpr std::int64_t kChunk = 1 << 15;
  const auto nt = static_cast<std::int64_t>(mesh.tets.size());
  std::vector<Part> parts(static_cast<std::size_t>((nt + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, nt, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    Part& part = parts[static_cast<std::size_t>(c)];
    Label run_label = 0;
    std::int64_t* count = nullptr;
    double* volume = nullptr;
    for (std::int64_t t = b; t < e; ++t) {
      const Tet& tet = mesh.tets[static_cast<std::size_t>(t)];
      const Label label = static_cast<std::size_t>(t) < mesh.labels.size() ? mesh.labels[static_cast<std::size_t>(t)] : 0;
      const TetRange s = tet_range(mesh.points[tet[0]], mesh.points[tet[1]], mesh.points[tet[2]], mesh.points[tet[3]]);
      if (!count || label != run_label) {
        run_label = label;
        count = &part.count[label];
        volume = &part.volume[label];
      }
      ++*count;
      *volume += s.volume;
      if (!(s.volume > 0)) {
        ++part.inverted;
        continue;
      }
      part.any = true;
      part.min_dihedral = std::min(part.min_dihedral, s.min_dihedral_deg);
      part.max_dihedral = std::max(part.max_dihedral, s.max_dihedral_deg);
      part.max_ratio = std::max(part.max_ratio, s.radius_edge);
    }
  });
  TetMeasures m;
  m.tets = nt;
  Part all;
  for (const Part& part : parts) {
    for (const auto& [l, n] : part.count) all.count[l] += n;
    for (const auto& [l, v] : part.volume) all.volume[l] += v;
    all.min_dihedral = std::min(all.min_dihedral, part.min_dihedral);
    all.max_dihedral = std::max(all.max_dihedral, part.max_dihedral);
    all.max_ratio = std::max(all.max_ratio, part.max_ratio);
    all.inverted += part.inverted;
    all.any = all.any || part.any;
  }
  m.count_per_label = std::move(all.count);
  m.volume_per_label = std::move(all.volume);
  m.inverted = all.inverted;
  if (all.any) {
    m.min_dihedral_deg = all.min_dihedral;
    m.max_dihedral_deg = all.max_dihedral;
    m.max_radius_edge = all.max_ratio;
  }
  return m;
}

TetShape tet_shape(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  TetShape s;
  const Vec3 p[4] = {p0, p1, p2, p3};
  const Vec3 a = sub(p1, p0), b = sub(p2, p0), c = sub(p3, p0);
  const double det = dot(a, cross(b, c));
  s.volume = det / 6.0;
  double l[4][4] = {};
  double lmin = std::numeric_limits<double>::infinity(), lmax = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Vec3 e = sub(p[i], p[j]);
      l[i][j] = l[j][i] = std::sqrt(dot(e, e));
      lmin = std::min(lmin, l[i][j]);
      lmax = std::max(lmax, l[i][j]);
    }
  s.min_edge = lmin;
  s.max_edge = lmax;
  double corner = 0;
  for (int i = 0; i < 4; ++i) {
    double prod = 1;
    for (int j = 0; j < 4; ++j)
      if (j != i) prod *= l[i][j];
    corner = std::max(corner, prod);
  }
  s.scaled_jacobian = corner > 0 ? std::clamp(det * std::sqrt(2.0) / corner, -1.0, 1.0) : 0.0;
  if (!(det > 0)) {
    s.min_dihedral_deg = 0;
    s.max_dihedral_deg = 180;
    s.radius_edge = s.aspect_ratio = std::numeric_limits<double>::infinity();
    return s;
  }
  Vec3 n[4];
  double area_sum = 0;
  for (int f = 0; f < 4; ++f) {
    double len = 0;
    n[f] = unit_face_normal(p, f, &len);
    area_sum += 0.5 * len;
  }
  s.min_dihedral_deg = 180;
  s.max_dihedral_deg = 0;
  int e = 0;
  for (int f = 0; f < 4; ++f)
    for (int g = f + 1; g < 4; ++g) {
      const double d = dihedral_deg(n[f], n[g]);
      s.dihedral_deg[e++] = d;
      s.min_dihedral_deg = std::min(s.min_dihedral_deg, d);
      s.max_dihedral_deg = std::max(s.max_dihedral_deg, d);
    }
  s.radius_edge = circumradius(a, b, c, det) / lmin;
  const double inradius = 3.0 * s.volume / area_sum;
  s.aspect_ratio = lmax / (2.0 * std::sqrt(6.0) * inradius);
  return s;
}

TetRange tet_range(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  TetRange s;
  const Vec3 p[4] = {p0, p1, p2, p3};
  const Vec3 a = sub(p1, p0), b = sub(p2, p0), c = sub(p3, p0);
  const double det = dot(a, cross(b, c));
  s.volume = det / 6.0;
  if (!(det > 0)) {
    s.min_dihedral_deg = 0;
    s.max_dihedral_deg = 180;
    s.radius_edge = std::numeric_limits<double>::infinity();
    return s;
  }
  Vec3 n[4];
  for (int f = 0; f < 4; ++f) n[f] = unit_face_normal(p, f);
  // dihedral_deg is non-decreasing in the clamped cosine: its extremes are those of the cosines.
  double lo = 1, hi = -1;
  for (int f = 0; f < 4; ++f)
    for (int g = f + 1; g < 4; ++g) {
      const double x = std::clamp(dot(n[f], n[g]), -1.0, 1.0);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  s.min_dihedral_deg = dihedral_of_cosine(lo);
  s.max_dihedral_deg = dihedral_of_cosine(hi);
  double l2min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Vec3 e = sub(p[i], p[j]);
      l2min = std::min(l2min, dot(e, e));
    }
  s.radius_edge = circumradius(a, b, c, det) / std::sqrt(l2min);
  return s;
}

std::vector<double> dihedral_bins_deg() {
  return {0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 165, 170, 175, 180};
}

namespace {

std::size_t bin_of(const std::vector<double>& edges, double v) {
  auto it = std::upper_bound(edges.begin(), edges.end(), v);
  std::size_t i = it == edges.begin() ? 0 : static_cast<std::size_t>(it - edges.begin()) - 1;
  return std::min(i, edges.size() - 2);  // 180 goes to the last bin
}

using detail::PointHash;

struct KeyHash {
  std::size_t operator()(const std::array<std::int32_t, 3>& k) const {
    std::size_t h = static_cast<std::uint32_t>(k[0]);
    h = h * 1000003u ^ static_cast<std::uint32_t>(k[1]);
    return h * 1000003u ^ static_cast<std::uint32_t>(k[2]);
  }
};

// One chunk's share of the per-label figures and bad tets (merged in chunk order).
struct Partial {
  std::map<Label, LabelQuality> per;
  std::vector<BadTet> bad;
};

// Lengths of the edges of each label's tets, each edge once per label: vertex by vertex, the
// edges (a, b) with a < b from a's tets (no global sort of 6 entries per tet).
std::map<Label, std::vector<double>> edge_lengths(const TetMesh& mesh) {
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  std::vector<std::int64_t> begin(static_cast<std::size_t>(np) + 1, 0);
  for (const Tet& t : mesh.tets)
    for (std::int32_t v : t) ++begin[v + 1];
  for (std::int64_t v = 0; v < np; ++v) begin[v + 1] += begin[v];
  std::vector<std::int32_t> refs(static_cast<std::size_t>(begin[np]));
  {
    std::vector<std::int64_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t t = 0; t < mesh.tets.size(); ++t)
      for (std::int32_t v : mesh.tets[t]) refs[fill[v]++] = static_cast<std::int32_t>(t);
  }
  constexpr std::int64_t kChunk = 1 << 14;
  std::vector<std::map<Label, std::vector<double>>> found(static_cast<std::size_t>((np + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, np, kChunk, 0, [&](std::int64_t v0, std::int64_t v1, std::int64_t c) {
    std::vector<std::pair<Label, std::int32_t>> ends;
    auto& out = found[static_cast<std::size_t>(c)];
    for (std::int64_t a = v0; a < v1; ++a) {
      ends.clear();
      for (std::int64_t k = begin[a]; k < begin[a + 1]; ++k) {
        const std::int32_t t = refs[k];
        const Label label = static_cast<std::size_t>(t) < mesh.labels.size() ? mesh.labels[t] : 0;
        for (std::int32_t b : mesh.tets[t])
          if (b > a) ends.push_back({label, b});
      }
      std::sort(ends.begin(), ends.end());
      ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
      for (const auto& [label, b] : ends) {
        const Vec3 d = sub(mesh.points[a], mesh.points[b]);
        out[label].push_back(std::sqrt(dot(d, d)));
      }
    }
  });
  std::map<Label, std::vector<double>> lengths;
  for (auto& f : found)
    for (auto& [label, len] : f) lengths[label].insert(lengths[label].end(), len.begin(), len.end());
  return lengths;
}

}  // namespace

QualityReport measure_quality(const SurfaceMesh& surface, const TetMesh& mesh, const QualityOptions& options) {
  QualityReport q;
  q.dihedral_bins_deg = dihedral_bins_deg();
  for (int e = 0; e <= 180; e += 5) q.triangle_angle_bins_deg.push_back(e);
  q.triangle_angle_histogram.assign(q.triangle_angle_bins_deg.size() - 1, 0);
  // Surface triangle angles.
  q.min_triangle_angle_deg = surface.triangles.empty() ? 0 : 180;
  for (const auto& t : surface.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = sub(surface.points[t[(k + 1) % 3]], surface.points[t[k]]);
      const Vec3 v = sub(surface.points[t[(k + 2) % 3]], surface.points[t[k]]);
      const double nu = std::sqrt(dot(u, u)), nv = std::sqrt(dot(v, v));
      const double angle = nu > 0 && nv > 0 ? std::acos(std::clamp(dot(u, v) / (nu * nv), -1.0, 1.0)) * 180.0 / kPi : 0.0;
      q.min_triangle_angle_deg = std::min(q.min_triangle_angle_deg, angle);
      ++q.triangle_angle_histogram[bin_of(q.triangle_angle_bins_deg, angle)];
    }
  }
  // Per label, chunk by chunk in parallel; merged in chunk order, so the bad tets stay in tet
  // order and every figure is as from one pass.
  const std::size_t nbins = q.dihedral_bins_deg.size() - 1;
  const auto nt = static_cast<std::int64_t>(mesh.tets.size());
  constexpr std::int64_t kChunk = 1 << 14;
  std::vector<Partial> parts(static_cast<std::size_t>((nt + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, nt, kChunk, 0, [&](std::int64_t t0, std::int64_t t1, std::int64_t c) {
    Partial& part = parts[static_cast<std::size_t>(c)];
    for (std::int64_t t = t0; t < t1; ++t) {
      const Tet& v = mesh.tets[t];
      const Label label = static_cast<std::size_t>(t) < mesh.labels.size() ? mesh.labels[t] : 0;
      const Vec3 p[4] = {mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]};
      const TetShape s = tet_shape(p[0], p[1], p[2], p[3]);
      auto [it, fresh] = part.per.try_emplace(label);
      LabelQuality& lq = it->second;
      if (fresh) {
        lq.label = label;
        lq.dihedral_histogram.assign(nbins, 0);
        lq.min_dihedral_deg = 180;
        lq.min_scaled_jacobian = 1;
      }
      ++lq.tets;
      lq.min_dihedral_deg = std::min(lq.min_dihedral_deg, s.min_dihedral_deg);
      lq.max_dihedral_deg = std::max(lq.max_dihedral_deg, s.max_dihedral_deg);
      lq.max_radius_edge = std::max(lq.max_radius_edge, s.radius_edge);
      lq.max_aspect_ratio = std::max(lq.max_aspect_ratio, s.aspect_ratio);
      lq.min_scaled_jacobian = std::min(lq.min_scaled_jacobian, s.scaled_jacobian);
      // All six dihedral angles into the histogram.
      if (s.volume > 0) {
        for (const double d : s.dihedral_deg) ++lq.dihedral_histogram[bin_of(q.dihedral_bins_deg, d)];
      } else {
        lq.dihedral_histogram[0] += 6;
      }
      if (s.min_dihedral_deg < options.min_dihedral_deg || s.max_dihedral_deg > options.max_dihedral_deg) {
        BadTet b;
        b.tet = t;
        b.label = label;
        b.min_dihedral_deg = s.min_dihedral_deg;
        b.max_dihedral_deg = s.max_dihedral_deg;
        part.bad.push_back(std::move(b));
      }
    }
  });
  std::map<Label, LabelQuality> per;
  std::vector<BadTet> bad;
  for (Partial& part : parts) {
    for (auto& [label, lq] : part.per) {
      auto [it, fresh] = per.try_emplace(label, lq);
      if (fresh) continue;
      LabelQuality& to = it->second;
      to.tets += lq.tets;
      to.min_dihedral_deg = std::min(to.min_dihedral_deg, lq.min_dihedral_deg);
      to.max_dihedral_deg = std::max(to.max_dihedral_deg, lq.max_dihedral_deg);
      to.max_radius_edge = std::max(to.max_radius_edge, lq.max_radius_edge);
      to.max_aspect_ratio = std::max(to.max_aspect_ratio, lq.max_aspect_ratio);
      to.min_scaled_jacobian = std::min(to.min_scaled_jacobian, lq.min_scaled_jacobian);
      for (std::size_t i = 0; i < nbins; ++i) to.dihedral_histogram[i] += lq.dihedral_histogram[i];
    }
    bad.insert(bad.end(), std::make_move_iterator(part.bad.begin()), std::make_move_iterator(part.bad.end()));
  }
  parts.clear();

  // Why each bad tet is bad: its vertices and faces on the surface (points matched by position).
  if (!bad.empty()) {
    std::unordered_map<Vec3, std::int32_t, PointHash> surface_point;
    surface_point.reserve(surface.points.size());
    for (const auto& t : surface.triangles)
      for (std::int32_t v : t) surface_point.emplace(surface.points[v], v);
    std::vector<std::int32_t> tet_id_of(surface.points.size(), -1);
    std::vector<char> on_surface(mesh.points.size(), 0), frozen(mesh.points.size(), 0);
    const bool classes = surface.node_classes.size() == surface.points.size();
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
      auto it = surface_point.find(mesh.points[i]);
      if (it != surface_point.end()) {
        on_surface[i] = 1;
        frozen[i] = classes && surface.node_classes[it->second] == NodeClass::kFrozen;
        tet_id_of[it->second] = static_cast<std::int32_t>(i);
      }
    }
    // The bad tets' faces, then one pass over the surface triangles marks those that are on it.
    std::unordered_map<std::array<std::int32_t, 3>, char, KeyHash> faces;
    auto face_key = [&](const Tet& v, int f) {
      std::array<std::int32_t, 3> k{v[kFace[f][0]], v[kFace[f][1]], v[kFace[f][2]]};
      std::sort(k.begin(), k.end());
      return k;
    };
    for (const BadTet& b : bad)
      for (int f = 0; f < 4; ++f) faces.emplace(face_key(mesh.tets[b.tet], f), 0);
    for (const auto& t : surface.triangles) {
      std::array<std::int32_t, 3> k{tet_id_of[t[0]], tet_id_of[t[1]], tet_id_of[t[2]]};
      if (k[0] < 0 || k[1] < 0 || k[2] < 0) continue;
      std::sort(k.begin(), k.end());
      auto it = faces.find(k);
      if (it != faces.end()) it->second = 1;
    }
    auto fmt = [](double x) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f", x);
      return std::string(buf);
    };
    const std::string none = "no better local re-tetrahedralization was found (sliver pass)";
    for (BadTet& b : bad) {
      const Tet& v = mesh.tets[b.tet];
      const Vec3 p[4] = {mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]};
      for (int k = 0; k < 4; ++k) {
        b.surface_vertices += on_surface[v[k]];
        b.frozen_vertices += frozen[v[k]];
      }
      int on[4] = {};
      for (int f = 0; f < 4; ++f) {
        on[f] = faces.at(face_key(v, f));
        b.surface_faces += on[f];
      }
      if (b.surface_faces >= 3) {
        b.reason = "3 faces on the surface: its shape is fixed by the surface triangles (needs surface remeshing)";
      } else if (b.surface_faces == 2) {
        // The dihedral angle at the edge of its two surface faces is the surface's angle there.
        int f = -1, g = -1;
        for (int i = 0; i < 4; ++i)
          if (on[i]) (f < 0 ? f : g) = i;
        const double wedge = dihedral_deg(unit_face_normal(p, f), unit_face_normal(p, g));
        // A narrow wedge bounds every tet in it; a wide one only this tet, which an interior point
        // on the wedge would split (the sliver pass tries that, around the tet's inner edges).
        if (wedge < options.min_dihedral_deg)
          b.reason = "2 faces on the surface meeting at " + fmt(wedge) +
                     " deg: that angle is fixed by the surface (needs surface remeshing)";
        else if (wedge > options.max_dihedral_deg)
          b.reason = "2 faces on the surface meeting at " + fmt(wedge) +
                     " deg: one tet fills that wide wedge, which an interior point would split; " + none;
        else
          b.reason = "2 faces on the surface (meeting at " + fmt(wedge) + " deg); " + none;
      } else if (b.surface_vertices == 4) {
        b.reason = "all 4 vertices on the surface (" + std::to_string(b.surface_faces) + " face on it); " + none;
      } else if (b.surface_vertices > 0) {
        b.reason = std::to_string(b.surface_vertices) + " vertices on the surface (" + std::to_string(b.surface_faces) +
                   " faces on it); " + none;
      } else {
        b.reason = "interior tet; " + none;
      }
      if (b.frozen_vertices > 0) {
        b.reason = std::to_string(b.frozen_vertices) +
                   (b.frozen_vertices == 1 ? " vertex is" : " vertices are") +
                   " frozen, where regions touch only along a voxel edge or at a corner: a pinch that no tet "
                   "there can open (--resolve-contacts removes such contacts); " + b.reason;
      }
    }
  }

  for (auto& [label, len] : edge_lengths(mesh)) {
    auto it = per.find(label);
    if (it == per.end() || len.empty()) continue;
    LabelQuality& lq = it->second;
    std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
    lq.edge_median_mm = len[len.size() / 2];
    lq.edge_min_mm = *std::min_element(len.begin(), len.end());
    lq.edge_max_mm = *std::max_element(len.begin(), len.end());
  }
  for (auto& [label, lq] : per) q.per_label.push_back(std::move(lq));
  q.bad_tets_total = static_cast<std::int64_t>(bad.size());
  auto worst = [](const BadTet& b) { return std::min(b.min_dihedral_deg, 180.0 - b.max_dihedral_deg); };
  std::stable_sort(bad.begin(), bad.end(), [&](const BadTet& x, const BadTet& y) { return worst(x) < worst(y); });
  if (bad.size() > options.max_listed) bad.resize(options.max_listed);
  q.bad_tets = std::move(bad);
  return q;
}

}  // namespace labelmesh::tetra
