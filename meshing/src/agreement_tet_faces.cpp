// Face matching of a tet mesh: the interface surface (faces between tets of different labels,
// and boundary faces) and the connected tet regions per label. Every tet contributes its four
// faces as sorted vertex triples; one sort brings equal faces together (two for an inner face,
// one for a boundary face). Tets of one label sharing a face are joined in a union-find. The
// gathering of each pass' faces and the sort run on the calling task arena's threads.
#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

#include <tbb/parallel_sort.h>

#include "labelmesh/core/parallel.h"
#include "labelmesh/meshing/agreement.h"

namespace labelmesh::meshing {

namespace {

struct FaceRef {
  std::array<std::int32_t, 3> key;  // sorted vertex ids
  std::int32_t tet;
  std::int8_t face;  // index of the opposite vertex
  bool operator<(const FaceRef& o) const {
    if (key[0] != o.key[0]) return key[0] < o.key[0];
    if (key[1] != o.key[1]) return key[1] < o.key[1];
    if (key[2] != o.key[2]) return key[2] < o.key[2];
    return tet < o.tet;
  }
  bool same_face(const FaceRef& o) const { return key[0] == o.key[0] && key[1] == o.key[1] && key[2] == o.key[2]; }
};

std::int32_t find(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Face f of tet t, oriented outwards for a positively oriented tet.
Triangle outward_face(const Tet& t, int f) {
  static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  return {t[kFaces[f][0]], t[kFaces[f][1]], t[kFaces[f][2]]};
}

// Where a tet's smallest vertex id sits (0-3), and its second smallest id.
struct Smallest {
  int first;
  std::int32_t second;
};
Smallest smallest_two(const Tet& t) {
  int a = 0;
  for (int i = 1; i < 4; ++i)
    if (t[i] < t[a]) a = i;
  std::int32_t b = std::numeric_limits<std::int32_t>::max();
  for (int i = 0; i < 4; ++i)
    if (i != a) b = std::min(b, t[i]);
  return {a, b};
}

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

}  // namespace

SurfaceMesh tet_interface_surface(const TetMesh& tets, std::vector<std::pair<Label, std::int64_t>>* components,
                                  std::int64_t faces_per_pass) {
  const auto nt = static_cast<std::int32_t>(tets.tets.size());
  const std::size_t np = tets.points.size();
  auto face_key = [&](const Tet& tet, int f) {
    std::array<std::int32_t, 3> k{};
    for (int i = 0, j = 0; i < 4; ++i) {
      if (i != f) k[j++] = tet[i];
    }
    std::sort(k.begin(), k.end());
    return k;
  };
  // The faces are sorted by their smallest vertex first, so passes over ranges of that vertex
  // visit them in the order of one sort of all of them, and hold only their range: the 28 M
  // faces of the atlas phantom's 7 M tets were 560 MB in one array, the peak of the whole run.
  if (faces_per_pass <= 0) faces_per_pass = std::int64_t{1} << 22;  // 80 MB
  // A face's smallest vertex is the tet's smallest (the three faces holding it) or, for the face
  // opposite it, the tet's second smallest: two minima per tet say which passes see its faces.
  std::vector<std::int64_t> per_vertex(np + 1, 0);
  for (std::int32_t t = 0; t < nt; ++t) {
    if (tets.labels[t] == 0) continue;
    const Smallest s = smallest_two(tets.tets[t]);
    per_vertex[static_cast<std::size_t>(tets.tets[t][s.first])] += 3;
    ++per_vertex[static_cast<std::size_t>(s.second)];
  }
  std::vector<std::int32_t> pass_end;  // passes: smallest vertex in [pass_end[i-1], pass_end[i])
  {
    std::int64_t in_pass = 0;
    for (std::size_t v = 0; v < np; ++v) {
      if (in_pass > 0 && in_pass + per_vertex[v] > faces_per_pass) {
        pass_end.push_back(static_cast<std::int32_t>(v));
        in_pass = 0;
      }
      in_pass += per_vertex[v];
    }
    pass_end.push_back(static_cast<std::int32_t>(np));
  }
  std::int64_t largest = 0;
  {
    std::size_t v = 0;
    for (std::int32_t e : pass_end) {
      std::int64_t n = 0;
      for (; v < static_cast<std::size_t>(e); ++v) n += per_vertex[v];
      largest = std::max(largest, n);
    }
  }
  per_vertex = {};
  std::vector<FaceRef> faces;
  faces.reserve(static_cast<std::size_t>(largest));
  std::vector<std::int32_t> parent(static_cast<std::size_t>(nt));
  std::iota(parent.begin(), parent.end(), 0);
  SurfaceMesh out;
  out.points = tets.points;
  auto emit = [&](const FaceRef& r, Label other) {
    const Tet& tet = tets.tets[r.tet];
    Triangle tri = outward_face(tet, r.face);
    // Other tools may write negatively oriented tets.
    if (orient(tets.points[tet[0]], tets.points[tet[1]], tets.points[tet[2]], tets.points[tet[3]]) < 0) {
      std::swap(tri[1], tri[2]);
    }
    const Label mine = tets.labels[r.tet];
    // Convention: background is [1]; between materials the smaller is [0] (outward for [0]).
    if (other != 0 && other < mine) {
      std::swap(tri[1], tri[2]);
      out.labels.push_back({other, mine});
    } else {
      out.labels.push_back({mine, other});
    }
    out.triangles.push_back(tri);
  };
  // Each pass gathers its faces in fixed chunks of tets, on the arena's threads: counted per
  // chunk, then written at the chunk's offset. The sort below orders them totally.
  constexpr std::int64_t kTetChunk = 1 << 16;
  const std::int64_t chunks = (static_cast<std::int64_t>(nt) + kTetChunk - 1) / kTetChunk;
  std::vector<std::int64_t> offset(static_cast<std::size_t>(chunks) + 1);
  std::int32_t pass_begin = 0;
  for (const std::int32_t pass_stop : pass_end) {
    // Calls add(tet, face) for each face of tets [b, e) whose smallest vertex is in this pass.
    auto visit = [&](std::int64_t b, std::int64_t e, auto&& add) {
      auto in_pass = [&](std::int32_t v) { return v >= pass_begin && v < pass_stop; };
      for (auto t = static_cast<std::int32_t>(b); t < e; ++t) {
        if (tets.labels[t] == 0) continue;
        const Smallest s = smallest_two(tets.tets[t]);
        const bool first = in_pass(tets.tets[t][s.first]), second = in_pass(s.second);
        if (!first && !second) continue;
        for (int f = 0; f < 4; ++f)
          if (f == s.first ? second : first) add(t, f);
      }
    };
    core::parallel_for_chunks(0, nt, kTetChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
      std::int64_t n = 0;
      visit(b, e, [&](std::int32_t, int) { ++n; });
      offset[static_cast<std::size_t>(c) + 1] = n;
    });
    for (std::size_t c = 0; c + 1 < offset.size(); ++c) offset[c + 1] += offset[c];
    faces.resize(static_cast<std::size_t>(offset.back()));
    core::parallel_for_chunks(0, nt, kTetChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
      FaceRef* out = faces.data() + offset[static_cast<std::size_t>(c)];
      visit(b, e, [&](std::int32_t t, int f) { *out++ = {face_key(tets.tets[t], f), t, static_cast<std::int8_t>(f)}; });
    });
    pass_begin = pass_stop;
    // (key, tet) is unique, so the order is total and the same for any thread count.
    tbb::parallel_sort(faces.begin(), faces.end());
    for (std::size_t i = 0; i < faces.size();) {
      std::size_t j = i + 1;
      while (j < faces.size() && faces[j].same_face(faces[i])) ++j;
      if (j - i == 1) {
        emit(faces[i], 0);
      } else {
        // Two tets share the face (more is a non-conforming mesh: pair them in order).
        for (std::size_t a = i; a + 1 < j; a += 2) {
          const FaceRef &x = faces[a], &y = faces[a + 1];
          const Label lx = tets.labels[x.tet], ly = tets.labels[y.tet];
          if (lx == ly) {
            const auto rx = find(parent, x.tet), ry = find(parent, y.tet);
            if (rx != ry) parent[std::max(rx, ry)] = std::min(rx, ry);
          } else {
            emit(lx < ly ? x : y, lx < ly ? ly : lx);
          }
        }
        if ((j - i) % 2 == 1) emit(faces[j - 1], 0);
      }
      i = j;
    }
  }
  if (components) {
    std::map<Label, std::int64_t> count;
    for (std::int32_t t = 0; t < nt; ++t) {
      if (tets.labels[t] != 0 && find(parent, t) == t) ++count[tets.labels[t]];
    }
    components->assign(count.begin(), count.end());
  }
  return out;
}

}  // namespace labelmesh::meshing
