// core::for_each_tet_face against a brute-force face count on a Kuhn-subdivided block of cubes.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "labelmesh/core/parallel.h"
#include "labelmesh/core/tet_faces.h"

namespace {

using labelmesh::Label;
using labelmesh::Tet;

// n^3 cubes of (n+1)^3 points, each cube cut into the 6 tets around its main diagonal; labels
// 0..2 by a pattern, so some tets carry label 0.
struct Block {
  std::vector<Tet> tets;
  std::vector<Label> labels;
  std::size_t points = 0;
};
Block kuhn_block(int n) {
  Block b;
  auto id = [&](int x, int y, int z) { return static_cast<std::int32_t>((z * (n + 1) + y) * (n + 1) + x); };
  b.points = static_cast<std::size_t>((n + 1) * (n + 1) * (n + 1));
  static const int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (const auto& p : kPerm) {
          int c[3] = {x, y, z};
          Tet t;
          t[0] = id(c[0], c[1], c[2]);
          for (int k = 0; k < 3; ++k) {
            ++c[p[k]];
            t[k + 1] = id(c[0], c[1], c[2]);
          }
          b.tets.push_back(t);
          b.labels.push_back(static_cast<Label>((x * 7 + y * 3 + z * 5 + p[0]) % 3));
        }
  return b;
}

struct Seen {
  std::vector<std::array<std::int32_t, 3>> keys;
  std::vector<std::vector<std::pair<std::int32_t, int>>> members;
};

Seen run(const Block& b, bool skip_zero, std::int64_t per_pass, int threads) {
  Seen s;
  labelmesh::core::with_threads(threads, [&] {
    labelmesh::core::for_each_tet_face(
        b.tets, b.points, skip_zero ? &b.labels : nullptr,
        [&](const labelmesh::core::TetFace* first, const labelmesh::core::TetFace* last) {
          s.keys.push_back(first->key);
          s.members.emplace_back();
          for (auto* f = first; f != last; ++f) s.members.back().push_back({f->tet, f->face});
        },
        per_pass);
  });
  return s;
}

TEST(TetFaces, MatchesBruteForceInAnyPassSizeAndThreadCount) {
  const Block b = kuhn_block(6);
  for (const bool skip_zero : {false, true}) {
    // Brute force: every face of every (kept) tet by its sorted triple.
    std::map<std::array<std::int32_t, 3>, std::vector<std::pair<std::int32_t, int>>> truth;
    for (std::size_t t = 0; t < b.tets.size(); ++t) {
      if (skip_zero && b.labels[t] == 0) continue;
      for (int f = 0; f < 4; ++f) {
        const labelmesh::Triangle tri = labelmesh::core::outward_tet_face(b.tets[t], f);
        std::array<std::int32_t, 3> k{tri[0], tri[1], tri[2]};
        std::sort(k.begin(), k.end());
        // The outward face holds every vertex but the opposite one.
        for (int v : k) EXPECT_NE(v, b.tets[t][f]);
        truth[k].push_back({static_cast<std::int32_t>(t), f});
      }
    }
    const Seen reference = run(b, skip_zero, 0, 1);
    ASSERT_EQ(reference.keys.size(), truth.size());
    std::size_t i = 0, inner = 0;
    for (const auto& [key, members] : truth) {
      EXPECT_EQ(reference.keys[i], key);
      EXPECT_EQ(reference.members[i], members);  // ascending tets, as the map collected them
      inner += members.size() == 2;
      EXPECT_LE(members.size(), 2u);
      ++i;
    }
    EXPECT_GT(inner, truth.size() / 3);  // inner faces (two tets) and boundary ones both occur
    EXPECT_LT(inner, truth.size());
    // Passes of a few faces, and more threads, change nothing.
    for (const std::int64_t per_pass : {1, 7, 1000}) {
      for (const int threads : {1, 2, 5}) {
        const Seen other = run(b, skip_zero, per_pass, threads);
        EXPECT_EQ(other.keys, reference.keys) << per_pass << " " << threads;
        EXPECT_EQ(other.members, reference.members) << per_pass << " " << threads;
      }
    }
  }
}

}  // namespace
