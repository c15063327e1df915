// Face matching of a tet mesh: every tet contributes its four faces as sorted vertex triples, and
// one sort brings equal faces together (two for an inner face of a conforming mesh, one for a
// boundary face). The interfaces the tet writers export (io), the agreement's interface surface
// and tet regions (meshing) are all read from it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::core {

// One face of one tet.
struct TetFace {
  std::array<std::int32_t, 3> key;  // the face's vertex ids, ascending
  std::int32_t tet;
  std::int8_t face;  // the face opposite vertex `face` of the tet
  bool operator<(const TetFace& o) const {
    if (key[0] != o.key[0]) return key[0] < o.key[0];
    if (key[1] != o.key[1]) return key[1] < o.key[1];
    if (key[2] != o.key[2]) return key[2] < o.key[2];
    return tet < o.tet;
  }
  bool same_face(const TetFace& o) const { return key == o.key; }
};

// Face f of tet t (the one opposite vertex f), oriented outwards for a positively oriented tet.
inline Triangle outward_tet_face(const Tet& t, int f) {
  static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  return {t[kFaces[f][0]], t[kFaces[f][1]], t[kFaces[f][2]]};
}

// Calls group(first, last) for each distinct face (vertex triple) of the tets, in ascending order
// of the triple, with its faces [first, last) in ascending tet order. With skip_label_zero, the
// tets whose label there is 0 are left out. Vertex ids must be in [0, n_points). The faces are
// gathered and sorted in passes over ranges of their smallest vertex, of at most about
// `faces_per_pass` faces each (0: 4 M, 80 MB), so that only one range is held at a time: the
// 28 M faces of the atlas phantom's 7 M tets were 560 MB in one array, the peak of the whole
// run. Gathering and sorting run on the calling task arena's threads; the calls come in the same
// order for any thread count and pass size.
void for_each_tet_face(const std::vector<Tet>& tets, std::size_t n_points, const std::vector<Label>* skip_label_zero,
                       const std::function<void(const TetFace* first, const TetFace* last)>& group,
                       std::int64_t faces_per_pass = 0);

}  // namespace labelmesh::core
