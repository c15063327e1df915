// Undoing vertex moves that made an intersection (see move_undo.h).
#include "move_undo.h"

#include <set>

#include "labelmesh/meshing/validate.h"

namespace labelmesh::meshing::detail {

std::int64_t undo_crossing_moves(SurfaceMesh& mesh, const LiveStars& stars,
                                 std::vector<std::pair<std::int32_t, Vec3>>& moved,
                                 std::vector<std::uint8_t>& locked, int threads) {
  std::int64_t undone = 0;
  std::vector<std::int32_t> star;
  for (int pass = 0; pass < 8 && !moved.empty(); ++pass) {
    std::vector<std::int32_t> subset;
    for (const auto& [v, p] : moved) {
      stars.gather(mesh.triangles, v, star);
      subset.insert(subset.end(), star.begin(), star.end());
    }
    const auto crossings = find_self_intersections_among(mesh, subset, threads);
    if (crossings.empty()) break;
    std::set<std::int32_t> bad;
    for (const auto& pr : crossings)
      for (std::int32_t t : pr)
        for (std::int32_t w : mesh.triangles[t]) bad.insert(w);
    std::vector<std::pair<std::int32_t, Vec3>> kept;
    for (const auto& [v, p] : moved) {
      if (bad.count(v)) {
        mesh.points[v] = p;
        locked[v] = 1;
        ++undone;
      } else {
        kept.emplace_back(v, p);
      }
    }
    if (kept.size() == moved.size()) break;  // crossings that no move made
    moved.swap(kept);
  }
  return undone;
}

}  // namespace labelmesh::meshing::detail
