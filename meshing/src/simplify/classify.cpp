// Simplifier::classify: edge classes around each vertex, vertex kinds (free, curve, fixed), the
// quadrics with their junction-edge constraint planes, and the initial heap (see simplify.cpp).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "simplifier.h"

namespace labelmesh::meshing::simplify_detail {

// Edge classification around each vertex, vertex kinds, quadrics and the initial heap.
void Simplifier::classify() {
  const std::size_t n = P_.size();
  kind_.assign(n, kFixed);
  curve_nb_.assign(n, {-1, -1});
  const double cos_crease = std::cos(o_.crease_angle_deg * kPi / 180.0);
  quadric_.assign(n, Quadric{});
  weight_.assign(n, 0.0);
  for (std::size_t t = 0; t < T_.size(); ++t) {
    const Vec3& a = P_[T_[t][0]];
    const Vec3 nrm = cross(sub(P_[T_[t][1]], a), sub(P_[T_[t][2]], a));
    const double len = norm(nrm);
    if (!(len > 0)) continue;
    const Vec3 u{nrm[0] / len, nrm[1] / len, nrm[2] / len};
    const double area = 0.5 * len;
    for (int c = 0; c < 3; ++c) {
      quadric_[T_[t][c]].add_plane(u, -dot(u, a), area);
      weight_[T_[t][c]] += area;
    }
  }

  struct Ent {
    std::int32_t w, local;
  };
  std::vector<Ent> ent;
  std::vector<std::int32_t> star, parent;
  std::vector<std::uint64_t> keys, sig[2];
  std::vector<std::int32_t> feature_tris[2], roots0, roots1;
  struct EdgeRec {
    std::int32_t a, b;
  };
  std::vector<EdgeRec> edges;
  edges.reserve(T_.size() * 3 / 2 + 16);
  auto find = [&](std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto directed = [&](std::int32_t t, std::int32_t from, std::int32_t to) {
    const Triangle& tr = T_[t];
    for (int c = 0; c < 3; ++c) {
      if (tr[c] == from && tr[(c + 1) % 3] == to) return true;
    }
    return false;
  };
  for (std::size_t vi = 0; vi < n; ++vi) {
    const std::int32_t v = static_cast<std::int32_t>(vi);
    gather_star(v, star);
    if (star.empty()) continue;
    ent.clear();
    for (std::size_t l = 0; l < star.size(); ++l) {
      for (int c = 0; c < 3; ++c) {
        const std::int32_t w = T_[star[l]][c];
        if (w != v) ent.push_back({w, static_cast<std::int32_t>(l)});
      }
    }
    std::sort(ent.begin(), ent.end(),
              [](const Ent& x, const Ent& y) { return x.w < y.w || (x.w == y.w && x.local < y.local); });
    parent.resize(star.size());
    std::iota(parent.begin(), parent.end(), 0);
    int features = 0, creases = 0;
    std::int32_t feature_nb[2] = {-1, -1};
    bool singular = false;
    for (std::size_t g0 = 0; g0 < ent.size();) {
      std::size_t g1 = g0;
      while (g1 < ent.size() && ent[g1].w == ent[g0].w) ++g1;
      const std::int32_t w = ent[g0].w;
      const std::size_t cnt = g1 - g0;
      keys.clear();
      for (std::size_t g = g0; g < g1; ++g) keys.push_back(pair_key(m_.labels[star[ent[g].local]]));
      std::sort(keys.begin(), keys.end());
      bool regular = false, junction = false;
      if (cnt == 2) {
        const std::int32_t t1 = star[ent[g0].local], t2 = star[ent[g0 + 1].local];
        regular = keys[0] == keys[1] && directed(t1, v, w) != directed(t2, v, w);
      } else if (cnt >= 3) {
        junction = std::adjacent_find(keys.begin(), keys.end()) == keys.end();
      }
      bool crease = false;
      if (regular && o_.crease_angle_deg > 0) {
        const Triangle& t1 = T_[star[ent[g0].local]];
        const Triangle& t2 = T_[star[ent[g0 + 1].local]];
        const Vec3 n1 = cross(sub(P_[t1[1]], P_[t1[0]]), sub(P_[t1[2]], P_[t1[0]]));
        const Vec3 n2 = cross(sub(P_[t2[1]], P_[t2[0]]), sub(P_[t2[2]], P_[t2[0]]));
        crease = dot(n1, n2) < cos_crease * norm(n1) * norm(n2);
      }
      if (regular) {
        const std::int32_t x = find(ent[g0].local), y = find(ent[g0 + 1].local);
        if (x != y) parent[x] = y;
      }
      if (junction || crease) {
        if (features < 2) {
          feature_nb[features] = w;
          if (junction) {
            sig[features] = keys;
            feature_tris[features].clear();
            for (std::size_t g = g0; g < g1; ++g) feature_tris[features].push_back(ent[g].local);
          }
        }
        ++features;
        creases += crease;
        // Constraint planes through the feature edge, perpendicular to each of its triangles.
        const Vec3 e = sub(P_[w], P_[v]);
        const double el2 = dot(e, e);
        for (std::size_t g = g0; g < g1; ++g) {
          const Triangle& tr = T_[star[ent[g].local]];
          const Vec3 nt = cross(sub(P_[tr[1]], P_[tr[0]]), sub(P_[tr[2]], P_[tr[0]]));
          Vec3 mplane = cross(e, nt);
          const double ml = norm(mplane);
          if (!(ml > 0)) continue;
          mplane = {mplane[0] / ml, mplane[1] / ml, mplane[2] / ml};
          quadric_[v].add_plane(mplane, -dot(mplane, P_[v]), o_.feature_weight * el2);
        }
      } else if (!regular) {
        singular = true;
      }
      if (w > v) edges.push_back({v, w});
      g0 = g1;
    }
    const bool frozen = !m_.node_classes.empty() && m_.node_classes[v] == NodeClass::kFrozen;
    if (frozen || singular) continue;
    // Components of the star connected through regular edges (the fans / sectors).
    int components = 0;
    for (std::size_t l = 0; l < star.size(); ++l) components += find(static_cast<std::int32_t>(l)) == static_cast<std::int32_t>(l);
    if (features == 0) {
      if (components == 1) kind_[v] = kFree;
    } else if (features == 2 && creases == 2) {
      if (components == 1) {
        kind_[v] = kCurve;
        curve_nb_[v] = {feature_nb[0], feature_nb[1]};
      }
    } else if (features == 2 && creases == 0 && sig[0] == sig[1] &&
               components == static_cast<int>(feature_tris[0].size()) &&
               feature_tris[0].size() == feature_tris[1].size()) {
      // Each sector must hold exactly one triangle of each junction edge.
      roots0.clear();
      roots1.clear();
      for (auto l : feature_tris[0]) roots0.push_back(find(l));
      for (auto l : feature_tris[1]) roots1.push_back(find(l));
      std::sort(roots0.begin(), roots0.end());
      std::sort(roots1.begin(), roots1.end());
      if (std::adjacent_find(roots0.begin(), roots0.end()) == roots0.end() && roots0 == roots1) {
        kind_[v] = kCurve;
        curve_nb_[v] = {feature_nb[0], feature_nb[1]};
      }
    }
  }
  if (carry_ && !carry_->quadrics_in.empty()) {  // taken: the carry does not need them again
    quadric_ = std::move(carry_->quadrics_in);
    weight_ = std::move(carry_->weights_in);
  }
  heap_.clear();
  heap_.reserve(edges.size() + edges.size() / 2 + 64);
  for (const auto& e : edges) push_edge(e.a, e.b, false);
  heap_.heapify();
}

}  // namespace labelmesh::meshing::simplify_detail
