// Face matching of a tet mesh (declared in tet_faces.h).
#include "labelmesh/core/tet_faces.h"

#include <algorithm>
#include <limits>

#include <tbb/parallel_sort.h>

#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

void for_each_tet_face(const std::vector<Tet>& tets, std::size_t n_points, const std::vector<Label>* skip_label_zero,
                       const std::function<void(const TetFace* first, const TetFace* last)>& group,
                       std::int64_t faces_per_pass) {
  auto skip = [&](std::int32_t t) { return skip_label_zero && (*skip_label_zero)[static_cast<std::size_t>(t)] == 0; };
  const auto nt = static_cast<std::int32_t>(tets.size());
  if (faces_per_pass <= 0) faces_per_pass = std::int64_t{1} << 22;
  // A face's smallest vertex is the tet's smallest (the three faces holding it) or, for the face
  // opposite it, the tet's second smallest: two minima per tet say which passes see its faces.
  struct Smallest {
    int first;            // where the tet's smallest vertex id sits (0-3)
    std::int32_t second;  // its second smallest id
  };
  auto smallest_two = [](const Tet& t) {
    int a = 0;
    for (int i = 1; i < 4; ++i)
      if (t[i] < t[a]) a = i;
    std::int32_t b = std::numeric_limits<std::int32_t>::max();
    for (int i = 0; i < 4; ++i)
      if (i != a) b = std::min(b, t[i]);
    return Smallest{a, b};
  };
  std::vector<std::int64_t> per_vertex(n_points + 1, 0);
  for (std::int32_t t = 0; t < nt; ++t) {
    if (skip(t)) continue;
    const Smallest s = smallest_two(tets[t]);
    per_vertex[static_cast<std::size_t>(tets[t][s.first])] += 3;
    ++per_vertex[static_cast<std::size_t>(s.second)];
  }
  std::vector<std::int32_t> pass_end;  // passes: smallest vertex in [pass_end[i-1], pass_end[i])
  std::int64_t largest = 0;
  {
    std::int64_t in_pass = 0;
    for (std::size_t v = 0; v < n_points; ++v) {
      if (in_pass > 0 && in_pass + per_vertex[v] > faces_per_pass) {
        pass_end.push_back(static_cast<std::int32_t>(v));
        largest = std::max(largest, in_pass);
        in_pass = 0;
      }
      in_pass += per_vertex[v];
    }
    pass_end.push_back(static_cast<std::int32_t>(n_points));
    largest = std::max(largest, in_pass);
  }
  per_vertex = {};
  std::vector<TetFace> faces;
  faces.reserve(static_cast<std::size_t>(largest));
  auto face_key = [](const Tet& tet, int f) {
    std::array<std::int32_t, 3> k{};
    for (int i = 0, j = 0; i < 4; ++i) {
      if (i != f) k[j++] = tet[i];
    }
    std::sort(k.begin(), k.end());
    return k;
  };
  // Each pass gathers its faces in fixed chunks of tets: counted per chunk, then written at the
  // chunk's offset. The sort orders them totally.
  constexpr std::int64_t kTetChunk = 1 << 16;
  const std::int64_t chunks = (static_cast<std::int64_t>(nt) + kTetChunk - 1) / kTetChunk;
  std::vector<std::int64_t> offset(static_cast<std::size_t>(chunks) + 1);
  std::int32_t pass_begin = 0;
  for (const std::int32_t pass_stop : pass_end) {
    // Calls add(tet, face) for each face of tets [b, e) whose smallest vertex is in this pass.
    auto visit = [&](std::int64_t b, std::int64_t e, auto&& add) {
      auto in_pass = [&](std::int32_t v) { return v >= pass_begin && v < pass_stop; };
      for (auto t = static_cast<std::int32_t>(b); t < e; ++t) {
        if (skip(t)) continue;
        const Smallest s = smallest_two(tets[t]);
        const bool first = in_pass(tets[t][s.first]), second = in_pass(s.second);
        if (!first && !second) continue;
        for (int f = 0; f < 4; ++f)
          if (f == s.first ? second : first) add(t, f);
      }
    };
    parallel_for_chunks(0, nt, kTetChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
      std::int64_t n = 0;
      visit(b, e, [&](std::int32_t, int) { ++n; });
      offset[static_cast<std::size_t>(c) + 1] = n;
    });
    for (std::size_t c = 0; c + 1 < offset.size(); ++c) offset[c + 1] += offset[c];
    faces.resize(static_cast<std::size_t>(offset.back()));
    parallel_for_chunks(0, nt, kTetChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
      TetFace* out = faces.data() + offset[static_cast<std::size_t>(c)];
      visit(b, e, [&](std::int32_t t, int f) { *out++ = {face_key(tets[t], f), t, static_cast<std::int8_t>(f)}; });
    });
    pass_begin = pass_stop;
    // (key, tet) is unique, so the order is total and the same for any thread count.
    tbb::parallel_sort(faces.begin(), faces.end());
    for (std::size_t i = 0; i < faces.size();) {
      std::size_t j = i + 1;
      while (j < faces.size() && faces[j].same_face(faces[i])) ++j;
      group(faces.data() + i, faces.data() + j);
      i = j;
    }
  }
}

}  // namespace labelmesh::core
