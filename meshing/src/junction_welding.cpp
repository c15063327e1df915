// Welding of coincident junction vertices (see junction_welding.h).
//
// 1. Junction vertices (three or more labels in their star) closer than max_distance, not
//    joined by an edge (close_pairs.h) and sharing two labels make the pairs; so do the end
//    points of edges shorter than collapse_edges_shorter (their triangles vanish in step 3).
// 2. Pairs are merged transitively into clusters (each welds to one vertex: its lowest id), and
//    clusters that are mesh neighbours into groups (a whole strip: a patch between two curves
//    only folds shut when all its rim pairs weld at once).
// 3. Each group is welded as a transaction: ids replaced in the triangles around it, coincident
//    triangle pairs of opposite orientation cancelled, then every edge around the welded and the
//    uncovered vertices checked label by label; a group that fails is put back as it was.
#include "labelmesh/meshing/junction_welding.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "close_pairs.h"
#include "labelmesh/meshing/validate.h"
#include "live_stars.h"

namespace labelmesh::meshing {
namespace {

using detail::has_vertex;
using detail::LiveStars;

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the lowest id is the root
  }
};

// +1 when (a, b, c) is an even permutation of its sorted order, -1 when odd.
int parity(const Triangle& t) {
  int inversions = (t[0] > t[1]) + (t[0] > t[2]) + (t[1] > t[2]);
  return inversions % 2 == 0 ? 1 : -1;
}

class Welder {
 public:
  Welder(SurfaceMesh& mesh, const JunctionWeldOptions& o, std::vector<Vec3>* companion)
      : m_(mesh), eps_(o.max_distance), short_edge_(o.collapse_edges_shorter), refuse_pinches_(o.refuse_pinches),
        locked_(o.locked_vertices), companion_(companion), stars_(mesh) {}

  JunctionWeldReport run() {
    find_pairs();
    report_.pairs_found = static_cast<std::int64_t>(pairs_.size());
    if (pairs_.empty()) return report_;
    const std::size_t n = m_.points.size();
    UnionFind clusters(n), groups(n);
    std::vector<std::uint8_t> member(n, 0);
    for (const auto& [a, b] : pairs_) {
      clusters.unite(a, b);
      groups.unite(a, b);
      member[a] = member[b] = 1;
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (!member[v]) continue;
      stars_.gather(m_.triangles, static_cast<std::int32_t>(v), star_);
      for (std::int32_t t : star_)
        for (std::int32_t w : m_.triangles[t])
          if (member[w]) groups.unite(static_cast<std::int32_t>(v), w);
    }
    std::unordered_map<std::int32_t, std::vector<std::int32_t>> by_group;
    for (std::size_t v = 0; v < n; ++v)
      if (member[v]) by_group[groups.find(static_cast<std::int32_t>(v))].push_back(static_cast<std::int32_t>(v));
    std::vector<std::int32_t> roots;
    for (const auto& [root, vs] : by_group) roots.push_back(root);
    std::sort(roots.begin(), roots.end());  // a fixed order: the result never depends on hashing
    auto is_locked = [&](const std::vector<std::int32_t>& vs) {
      return std::any_of(vs.begin(), vs.end(),
                         [&](std::int32_t v) { return std::binary_search(locked_.begin(), locked_.end(), v); });
    };
    for (std::int32_t root : roots) {
      const auto& group = by_group[root];
      if (is_locked(group)) {
        ++report_.groups_locked;
      } else if (weld_group(group, clusters)) {
        ++report_.groups_welded;
        continue;
      } else {
        ++report_.groups_refused;
      }
      // A locked or refused group of several clusters: each cluster on its own, but the locked
      // ones (a noisy segmentation's groups span whole strips, and one pinch or one crossing
      // would keep hundreds of short edges).
      std::map<std::int32_t, std::vector<std::int32_t>> by_cluster;
      for (std::int32_t v : group) by_cluster[clusters.find(v)].push_back(v);
      if (by_cluster.size() < 2) continue;
      for (const auto& [cluster, vs] : by_cluster)
        if (!is_locked(vs) && weld_group(vs, clusters)) ++report_.clusters_welded_alone;
    }
    compact();
    return report_;
  }

 private:
  void find_pairs() {
    const std::size_t n = m_.points.size();
    std::vector<std::int32_t> junction;
    std::vector<Label> labels;
    std::unordered_map<std::int32_t, std::vector<Label>> labels_of;
    for (std::size_t vi = 0; vi < n; ++vi) {
      const auto v = static_cast<std::int32_t>(vi);
      stars_.gather(m_.triangles, v, star_);
      labels.clear();
      for (std::int32_t t : star_) labels.insert(labels.end(), m_.labels[t].begin(), m_.labels[t].end());
      std::sort(labels.begin(), labels.end());
      labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
      if (labels.size() < 3) continue;
      junction.push_back(v);
      labels_of[v] = labels;
    }
    if (short_edge_ > 0) {
      pairs_ = detail::short_edges(m_, short_edge_);
      report_.short_edges_found = static_cast<std::int64_t>(pairs_.size());
    }
    if (!(eps_ > 0)) return;
    std::vector<Label> common;
    for (const auto& [v, w] : detail::close_vertex_pairs(m_, stars_, eps_, junction)) {
      const auto& lv = labels_of[v];
      const auto& lw = labels_of[w];
      common.clear();
      std::set_intersection(lv.begin(), lv.end(), lw.begin(), lw.end(), std::back_inserter(common));
      if (common.size() >= 2) pairs_.emplace_back(v, w);
    }
  }

  // Welds one group, or restores it and returns false.
  bool weld_group(const std::vector<std::int32_t>& vs, UnionFind& clusters) {
    members_ = vs;
    std::sort(members_.begin(), members_.end());
    affected_.clear();
    // With refuse_pinches, the most fans any label has around one member before: a welded
    // vertex may have no more.
    fans_before_.clear();
    for (std::int32_t v : vs) {
      stars_.gather(m_.triangles, v, star_);
      affected_.insert(affected_.end(), star_.begin(), star_.end());
      if (!refuse_pinches_) continue;
      for (const auto& [label, n] : label_fans(v, star_)) {
        auto [it, inserted] = fans_before_.emplace(label, n);
        if (!inserted) it->second = std::max(it->second, n);
      }
    }
    std::sort(affected_.begin(), affected_.end());
    affected_.erase(std::unique(affected_.begin(), affected_.end()), affected_.end());
    saved_.clear();
    for (std::int32_t t : affected_) saved_.push_back(m_.triangles[t]);
    auto restore = [&] {
      for (std::size_t i = 0; i < affected_.size(); ++i) {
        m_.triangles[affected_[i]] = saved_[i];
        stars_.alive[affected_[i]] = 1;
      }
      return false;
    };
    // Replace ids.
    std::vector<std::int32_t> reps;
    std::int64_t collapsed = 0;
    collapsed_corners_.clear();
    for (std::int32_t t : affected_) {
      Triangle& tr = m_.triangles[t];
      bool short_edge = false;  // one of the short edges to collapse: the triangle vanishes
      for (int c = 0; c < 3 && short_edge_ > 0; ++c) {
        const Vec3 &p = m_.points[tr[c]], &q = m_.points[tr[(c + 1) % 3]];
        short_edge = short_edge || std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < short_edge_;
      }
      for (auto& v : tr) {
        const std::int32_t r = clusters.find(v);
        if (r != v && std::binary_search(members_.begin(), members_.end(), v)) v = r;
      }
      if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2]) {
        if (!short_edge) return restore();
        stars_.alive[t] = 0;
        ++collapsed;
        // Its other corner's edges to the welded ends merge: checked below with the rest.
        collapsed_corners_.insert(collapsed_corners_.end(), tr.begin(), tr.end());
      }
    }
    for (std::int32_t v : vs) reps.push_back(clusters.find(v));
    std::sort(reps.begin(), reps.end());
    reps.erase(std::unique(reps.begin(), reps.end()), reps.end());
    for (std::int32_t t : affected_)
      for (std::int32_t r : reps)
        if (has_vertex(m_.triangles[t], r)) stars_.add(r, t);
    // Cancel coincident pairs of opposite orientation.
    struct Key {
      std::array<std::int32_t, 3> sorted;
      std::int32_t tri;
    };
    std::vector<Key> keys;
    for (std::int32_t t : affected_) {
      if (!stars_.alive[t]) continue;  // collapsed
      auto s = m_.triangles[t];
      std::sort(s.begin(), s.end());
      keys.push_back({s, t});
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.sorted < b.sorted || (a.sorted == b.sorted && a.tri < b.tri);
    });
    std::vector<std::int32_t> touched = reps;
    touched.insert(touched.end(), collapsed_corners_.begin(), collapsed_corners_.end());
    std::int64_t cancelled = 0;
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i;
      while (j < keys.size() && keys[j].sorted == keys[i].sorted) ++j;
      if (j - i == 2) {
        const std::int32_t a = keys[i].tri, b = keys[i + 1].tri;
        // Orientation relative to the sorted order, for the lower label as the front side.
        const auto side = [&](std::int32_t t) {
          const LabelPair& l = m_.labels[t];
          return parity(m_.triangles[t]) * (l[0] <= l[1] ? 1 : -1);
        };
        const LabelPair la = m_.labels[a], lb = m_.labels[b];
        const bool same_pair = std::minmax(la[0], la[1]) == std::minmax(lb[0], lb[1]);
        if (!same_pair || side(a) == side(b)) return restore();
        stars_.alive[a] = stars_.alive[b] = 0;
        cancelled += 2;
        for (std::int32_t v : keys[i].sorted) touched.push_back(v);
      } else if (j - i > 2) {
        return restore();
      }
      i = j;
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (std::int32_t v : touched) {
      const bool welded = std::binary_search(reps.begin(), reps.end(), v);
      if (!edges_balanced(v, welded)) return restore();
    }
    // No pinch: around each welded vertex, every label's triangles form as many fans (sets
    // joined through the edges at the vertex) as around one member before, at most. A short
    // edge collapsed next to a thin spike of a region would otherwise cut the spike's tip off
    // as a piece touching the rest at one point (seen on TotalSegmentator's 61 labels, where
    // TetGen's region seeds then found it inside its own label).
    for (std::int32_t r : reps) {
      if (!refuse_pinches_) break;
      stars_.gather(m_.triangles, r, star_);
      for (const auto& [label, n] : label_fans(r, star_)) {
        auto it = fans_before_.find(label);
        if (n > (it == fans_before_.end() ? 1 : std::max(it->second, 1))) {
          ++report_.groups_pinching;
          return restore();
        }
      }
    }
    // Commit: each welded vertex at its cluster's mean position.
    std::unordered_map<std::int32_t, std::pair<Vec3, int>> mean;
    for (std::int32_t v : vs) {
      auto& [sum, count] = mean[clusters.find(v)];
      for (int d = 0; d < 3; ++d) sum[d] += m_.points[v][d];
      ++count;
    }
    for (const auto& [r, sc] : mean)
      for (int d = 0; d < 3; ++d) m_.points[r][d] = sc.first[d] / sc.second;
    report_.vertices_welded += static_cast<std::int64_t>(vs.size() - reps.size());
    changed_.insert(changed_.end(), touched.begin(), touched.end());
    report_.triangles_cancelled += cancelled;
    report_.triangles_collapsed += collapsed;
    return true;
  }

  // Per label of the triangles in `star` (all holding v, alive), the number of fans: sets of
  // them joined through shared edges at v. One for a region whose boundary passes v once.
  std::vector<std::pair<Label, int>> label_fans(std::int32_t v, const std::vector<std::int32_t>& star) {
    fan_ends_.clear();  // (label, other end of an edge at v, index in star)
    for (std::size_t i = 0; i < star.size(); ++i) {
      const Triangle& tr = m_.triangles[star[i]];
      for (Label l : m_.labels[star[i]])
        for (std::int32_t w : tr)
          if (w != v) fan_ends_.push_back({l, w, static_cast<std::int32_t>(i)});
    }
    std::sort(fan_ends_.begin(), fan_ends_.end());
    fan_parent_.resize(star.size());
    std::vector<std::pair<Label, int>> out;
    for (std::size_t i = 0; i < fan_ends_.size();) {
      // One label's entries: union its triangles along shared edges, then count the roots.
      const Label l = std::get<0>(fan_ends_[i]);
      std::size_t j = i;
      while (j < fan_ends_.size() && std::get<0>(fan_ends_[j]) == l) ++j;
      for (std::size_t k = i; k < j; ++k) fan_parent_[std::get<2>(fan_ends_[k])] = std::get<2>(fan_ends_[k]);
      auto find = [&](std::int32_t x) {
        while (fan_parent_[x] != x) x = fan_parent_[x] = fan_parent_[fan_parent_[x]];
        return x;
      };
      for (std::size_t k = i + 1; k < j; ++k)
        if (std::get<1>(fan_ends_[k]) == std::get<1>(fan_ends_[k - 1])) {
          const std::int32_t a = find(std::get<2>(fan_ends_[k])), b = find(std::get<2>(fan_ends_[k - 1]));
          if (a != b) fan_parent_[std::max(a, b)] = std::min(a, b);
        }
      int roots = 0;
      for (std::size_t k = i; k < j; ++k) {
        const std::int32_t t = std::get<2>(fan_ends_[k]);
        if (fan_parent_[t] == t) {  // a root, not yet counted (a triangle has two entries per label)
          ++roots;
          fan_parent_[t] = -1;
        }
      }
      out.push_back({l, roots});
      i = j;
    }
    return out;
  }

  // Around v, every label's triangles on every edge pair up with opposite directions; at a
  // welded vertex, no more than two triangles of one label share an edge.
  bool edges_balanced(std::int32_t v, bool welded) {
    stars_.gather(m_.triangles, v, star_);
    ends_.clear();
    for (std::int32_t t : star_) {
      const Triangle& tr = m_.triangles[t];
      int i = 0;
      while (tr[i] != v) ++i;
      const std::int32_t next = tr[(i + 1) % 3], prev = tr[(i + 2) % 3];
      const LabelPair& l = m_.labels[t];
      ends_.push_back({next, l[0], +1});
      ends_.push_back({next, l[1], -1});
      ends_.push_back({prev, l[0], -1});
      ends_.push_back({prev, l[1], +1});
    }
    std::sort(ends_.begin(), ends_.end());
    for (std::size_t i = 0; i < ends_.size();) {
      std::size_t j = i;
      int sum = 0;
      while (j < ends_.size() && std::get<0>(ends_[j]) == std::get<0>(ends_[i]) &&
             std::get<1>(ends_[j]) == std::get<1>(ends_[i]))
        sum += std::get<2>(ends_[j++]);
      if (sum != 0 || (welded && j - i > 2)) return false;
      i = j;
    }
    return true;
  }

  // Drops cancelled triangles and the vertices no triangle uses any more.
  void compact() {
    const std::size_t n = m_.points.size();
    std::vector<std::int32_t> index(n, -1);
    std::size_t out = 0;
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) {
      if (!stars_.alive[t]) continue;
      m_.triangles[out] = m_.triangles[t];
      m_.labels[out] = m_.labels[t];
      for (std::int32_t v : m_.triangles[out]) index[v] = 0;
      ++out;
    }
    m_.triangles.resize(out);
    m_.labels.resize(out);
    std::int32_t next = 0;
    for (std::size_t v = 0; v < n; ++v) {
      if (index[v] < 0) continue;
      index[v] = next;
      report_.input_ids.push_back(static_cast<std::int32_t>(v));
      m_.points[next] = m_.points[v];
      if (companion_) (*companion_)[next] = (*companion_)[v];
      if (!m_.node_classes.empty()) m_.node_classes[next] = m_.node_classes[v];
      ++next;
    }
    m_.points.resize(next);
    if (companion_) companion_->resize(next);
    if (!m_.node_classes.empty()) m_.node_classes.resize(next);
    for (Triangle& t : m_.triangles)
      for (auto& v : t) v = index[v];
    for (std::int32_t v : changed_)
      if (index[v] >= 0) report_.changed_vertices.push_back(index[v]);
    std::sort(report_.changed_vertices.begin(), report_.changed_vertices.end());
    report_.changed_vertices.erase(
        std::unique(report_.changed_vertices.begin(), report_.changed_vertices.end()),
        report_.changed_vertices.end());
  }

  SurfaceMesh& m_;
  const double eps_, short_edge_;
  const bool refuse_pinches_;
  const std::vector<std::int32_t>& locked_;
  std::vector<Vec3>* companion_;
  LiveStars stars_;
  JunctionWeldReport report_;
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs_;
  std::vector<std::int32_t> star_, affected_, members_, changed_, collapsed_corners_;
  std::vector<Triangle> saved_;
  std::vector<std::tuple<std::int32_t, Label, int>> ends_;
  std::vector<std::tuple<Label, std::int32_t, std::int32_t>> fan_ends_;
  std::vector<std::int32_t> fan_parent_;
  std::map<Label, int> fans_before_;
};

}  // namespace

StatusOr<ShortEdgeCollapseReport> collapse_short_edges(SurfaceMesh& mesh, double max_length, int threads) {
  if (!(max_length > 0)) return InvalidArgument("collapse_short_edges: max_length must be > 0");
  ShortEdgeCollapseReport report;
  if (detail::short_edges(mesh, max_length).empty()) return report;  // no copy of the surface needed
  const SurfaceMesh before = mesh;
  JunctionWeldOptions o;
  o.collapse_edges_shorter = max_length;
  o.refuse_pinches = false;
  auto welded = weld_junction_curves(mesh, o);
  if (!welded.ok()) return welded.status();
  report.edges_found = welded->short_edges_found;
  report.groups_refused = welded->groups_refused;
  std::vector<std::uint8_t> changed(mesh.points.size(), 0);
  for (std::int32_t v : welded->changed_vertices) changed[v] = 1;
  std::vector<std::int32_t> subset;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tr = mesh.triangles[t];
    if (changed[tr[0]] || changed[tr[1]] || changed[tr[2]]) subset.push_back(static_cast<std::int32_t>(t));
  }
  if (!subset.empty() && !find_self_intersections_among(mesh, subset, threads).empty()) {
    mesh = before;
    report.undone_for_a_crossing = true;
    return report;
  }
  report.vertices_welded = welded->vertices_welded;
  report.triangles_removed = welded->triangles_collapsed + welded->triangles_cancelled;
  return report;
}

StatusOr<JunctionWeldReport> weld_junction_curves(SurfaceMesh& mesh, const JunctionWeldOptions& options,
                                                  std::vector<Vec3>* companion) {
  if (!(options.max_distance >= 0) || !(options.collapse_edges_shorter >= 0) ||
      !(options.max_distance > 0 || options.collapse_edges_shorter > 0))
    return InvalidArgument("weld_junction_curves: max_distance or collapse_edges_shorter must be > 0, neither negative");
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidArgument("weld_junction_curves: one label pair per triangle expected");
  if (!mesh.node_classes.empty() && mesh.node_classes.size() != mesh.points.size())
    return InvalidArgument("weld_junction_curves: one node class per point expected");
  if (companion && companion->size() != mesh.points.size())
    return InvalidArgument("weld_junction_curves: the companion array must have one entry per point");
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("weld_junction_curves: a triangle references a missing vertex");
  if (!std::is_sorted(options.locked_vertices.begin(), options.locked_vertices.end()))
    return InvalidArgument("weld_junction_curves: locked_vertices must be ascending");
  Welder welder(mesh, options, companion);
  return welder.run();
}

}  // namespace labelmesh::meshing
