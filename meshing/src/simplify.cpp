// Quadric-error-metric edge-collapse simplification of a labelled non-manifold surface
// (Garland and Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997;
// Reitinger, Bornik and Beichel, WSCG 2005, section 5).
//
// Passes:
// 1. Stars: vertex -> incident triangles in one flat array (CSR); a vertex whose star changes gets
//    a fresh range appended at the end, and the array is rebuilt when it has doubled.
// 2. Classification from the label pairs (not only from node_classes). Around each vertex the
//    incident edges are grouped: an edge is *regular* (two triangles, same label pair, opposite
//    orientation), *junction* (3+ triangles with pairwise distinct label pairs: where 3+ labels
//    meet, or two labels meet the background) or *singular* (anything else, e.g. regions touching
//    only diagonally). A vertex is
//      free  - only regular edges and its star is one fan (a disc inside one interface patch);
//      curve - exactly two junction edges with the same label-pair set, no singular edge, and its
//              star splits into one fan per sector between them;
//      fixed - everything else: junction-curve meeting points, singular neighbourhoods, kFrozen.
//    Collapses keep these classes: free vertices may collapse into any neighbour along a regular
//    edge (to the optimal point when both are free), curve vertices only along their junction edge
//    into the next curve or fixed vertex (to the best point on that edge), fixed vertices never
//    move. So junction curves are simplified only along themselves and keep their end points.
// 3. Quadrics: per vertex the area-weighted planes of its triangles, plus, for junction edges,
//    Garland-Heckbert constraint planes through the edge, perpendicular to each incident triangle
//    (weight feature_weight * length^2), so junction curves keep their shape.
// 4. A binary heap of edges ordered by quadric cost, with lazy invalidation by per-vertex version
//    counters. A popped collapse (remove r, keep k, move k to p) is checked for
//    - topology: the generalised link condition (common neighbours of r and k are exactly the
//      opposite vertices of the triangles on the edge), no duplicate triangle, and for each
//      opposite vertex a the merged edge (k, a) carries the same multiset of label pairs as (k, a)
//      did - which keeps every region closed and oriented, keeps every label pair and patch, and
//      creates no new contact between labels;
//    - geometry: no normal turning more than max_normal_change_deg, no degenerate triangle, the
//      minimum-angle guard, and no intersection of the new triangles with nearby ones (uniform
//      hash grid of triangle boxes, exact CGAL EPICK predicates behind cheap double-precision
//      separating-plane filters; sharing vertices or an edge is allowed). A collapse inside one
//      plane (common on the raw surface) re-triangulates the same region and skips the search.
//    The geometric checks run first because they reject most often. Placement: the quadric
//    optimum (3x3 solve, else the best point on the edge) for free-free collapses, shifted along
//    the volume gradient so the star's enclosed volume is kept (Lindstrom-Turk style); the best
//    point on the edge for curve-curve collapses; the fixed/curve end point otherwise.
// 5. Compaction: dead triangles and unused points are dropped, node_classes remapped.
//
// Performance notes: flat arrays, a 4-ary heap of 16-byte entries, stars appended to one array
// and rebuilt when it doubles, work buffers reused across collapses, the grid bulk-loaded with
// each cell's entries contiguous and updated in place as triangles move (finest cell 4 mean edge
// lengths; rebuilt when half of the triangles are gone; an occupancy bitmap skips empty cells
// and the cells of a query are prefetched together), candidates filtered on the grid's float
// boxes and read from a per-triangle record of ids and positions (one cache miss each), the
// separation filters working on per-triangle planes computed once per query.
#include "labelmesh/meshing/simplify.h"
#include "labelmesh/meshing/wedge_order.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace labelmesh::meshing {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;

constexpr double kPi = 3.14159265358979323846;

enum Kind : std::uint8_t { kFree = 0, kCurve = 1, kFixed = 2 };

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline double norm1(const Vec3& a) { return std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]); }

// Cosine of the smallest angle of triangle (a, b, c) (1 for a degenerate one).
inline double min_angle_cos(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = dot(sub(b, c), sub(b, c)), lb = dot(sub(c, a), sub(c, a)),
               lc = dot(sub(a, b), sub(a, b));
  double opp = la, s1 = lb, s2 = lc;  // smallest angle is opposite the shortest edge
  if (lb < opp) { opp = lb; s1 = la; s2 = lc; }
  if (lc < opp) { opp = lc; s1 = la; s2 = lb; }
  const double den = 2 * std::sqrt(s1 * s2);
  if (den <= 0) return 1;
  return std::clamp((s1 + s2 - opp) / den, -1.0, 1.0);
}

// Symmetric quadric Q(p) = p^T A p + 2 b.p + c.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;
  void add_plane(const Vec3& n, double d, double w) {  // plane n.p + d = 0, |n| = 1
    a00 += w * n[0] * n[0]; a01 += w * n[0] * n[1]; a02 += w * n[0] * n[2];
    a11 += w * n[1] * n[1]; a12 += w * n[1] * n[2]; a22 += w * n[2] * n[2];
    b0 += w * d * n[0]; b1 += w * d * n[1]; b2 += w * d * n[2];
    c += w * d * d;
  }
  Quadric& operator+=(const Quadric& q) {
    a00 += q.a00; a01 += q.a01; a02 += q.a02; a11 += q.a11; a12 += q.a12; a22 += q.a22;
    b0 += q.b0; b1 += q.b1; b2 += q.b2; c += q.c;
    return *this;
  }
  Vec3 apply_a(const Vec3& p) const {
    return {a00 * p[0] + a01 * p[1] + a02 * p[2], a01 * p[0] + a11 * p[1] + a12 * p[2],
            a02 * p[0] + a12 * p[1] + a22 * p[2]};
  }
  double eval(const Vec3& p) const {
    const Vec3 ap = apply_a(p);
    return dot(p, ap) + 2 * (b0 * p[0] + b1 * p[1] + b2 * p[2]) + c;
  }
  // Minimiser of Q; false when A is (nearly) singular.
  bool optimum(Vec3& p) const {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22,
                 c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double tr = a00 + a11 + a22;
    if (!(tr > 0) || std::abs(det) <= 1e-7 * tr * tr * tr) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12,
                 c22 = a00 * a11 - a01 * a01;
    const double inv = -1.0 / det;
    p = {inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
         inv * (c02 * b0 + c12 * b1 + c22 * b2)};
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  // Minimiser of Q on the segment [a, b].
  Vec3 segment_minimum(const Vec3& a, const Vec3& b) const {
    const Vec3 d = sub(b, a);
    const Vec3 g = apply_a(a);
    const double slope = dot(g, d) + b0 * d[0] + b1 * d[1] + b2 * d[2];
    const double curv = dot(d, apply_a(d));
    double t;
    if (curv > 1e-300) {
      t = std::clamp(-slope / curv, 0.0, 1.0);
    } else {
      t = slope > 0 ? 0.0 : (slope < 0 ? 1.0 : 0.5);
    }
    return {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
  }
};

inline std::uint64_t pair_key(const LabelPair& p) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(p[0])) << 32) |
         static_cast<std::uint32_t>(p[1]);
}

struct Box {
  Vec3 lo, hi;
};
inline Box tri_box(const Vec3& a, const Vec3& b, const Vec3& c) {
  Box r;
  for (int i = 0; i < 3; ++i) {
    r.lo[i] = std::min({a[i], b[i], c[i]});
    r.hi[i] = std::max({a[i], b[i], c[i]});
  }
  return r;
}
inline bool overlap(const Box& a, const Box& b) {
  return a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] &&
         a.lo[2] <= b.hi[2] && b.lo[2] <= a.hi[2];
}
inline void merge(Box& a, const Box& b) {
  for (int i = 0; i < 3; ++i) {
    a.lo[i] = std::min(a.lo[i], b.lo[i]);
    a.hi[i] = std::max(a.hi[i], b.hi[i]);
  }
}

// Hierarchical grid of triangle boxes in one hash table (open addressing). Level L has cells of
// size cell * 2^L; a triangle is stored once, at the finest level whose cell is at least its box's
// largest extent, in the cell holding its box's low corner. So a query at level L only has to look
// one cell below its box's low corner, and big triangles (flat regions of the raw surface) do not
// flood the fine cells. Each entry keeps its box (floats rounded outwards), so queries filter
// without touching the triangles. Every cell keeps its entries contiguous in one block with spare
// room (a full block moves to the end of the entry array with twice the room); a triangle that
// moves is updated in place when it stays in its cell (the common case) and otherwise moved, and
// a dead one removed, so a query never follows pointers and never sees stale entries. The caller
// rebuilds the grid when abandoned blocks pile up.
class TriangleGrid {
 public:
  struct Entry {
    float lo[3], hi[3];
    std::int32_t tri;
    std::uint32_t slot;
  };

  void reset(double cell, const Vec3& origin, std::size_t expected_cells, std::size_t tris) {
    origin_ = origin;
    for (int l = 0; l < kLevels; ++l) {
      size_[l] = cell * double(1 << l);
      inv_[l] = 1.0 / size_[l];
      count_[l] = 0;
    }
    top_extent_ = size_[kLevels - 1];
    std::size_t cap = 1024;
    bits_ = 10;
    while (cap < 2 * expected_cells) {
      cap <<= 1;
      ++bits_;
    }
    slots_.assign(cap, Slot{});
    bitmap_.assign(std::size_t{1} << (kBitmapBits - 6), 0);
    mask_ = cap - 1;
    used_ = 0;
    entries_.clear();
    live_ = 0;
    where_.assign(tris, -1);
  }
  std::size_t entries() const { return entries_.size(); }
  // b in the entries' frame (relative to the origin, floats rounded outwards).
  void local_box(const Box& b, float lo[3], float hi[3]) const {
    for (int i = 0; i < 3; ++i) {
      lo[i] = round_down(b.lo[i] - origin_[i]);
      hi[i] = round_up(b.hi[i] - origin_[i]);
    }
  }
  std::size_t live() const { return live_; }

  // Bulk load (after reset): boxes(i) gives the box of tris[i]. Each cell gets a block with room
  // for a quarter more entries.
  template <class BoxOf>
  void build(const std::vector<std::int32_t>& tris, BoxOf&& boxes) {
    std::vector<std::uint32_t>& slot_of = scratch_;
    slot_of.resize(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
      Entry e;
      const std::uint32_t slot = find_or_add(make_entry(tris[i], boxes(i), e));
      slot_of[i] = slot;
      ++slots_[slot].count;
    }
    std::size_t acc = 0;
    for (Slot& s : slots_) {
      if (s.key == kEmpty) continue;
      s.begin = static_cast<std::uint32_t>(acc);
      s.cap = s.count + s.count / 4 + 2;
      acc += s.cap;
      s.count = 0;
    }
    entries_.resize(acc);
    for (std::size_t i = 0; i < tris.size(); ++i) {
      Entry e;
      make_entry(tris[i], boxes(i), e);
      Slot& s = slots_[slot_of[i]];
      --count_[level_of(s.key)];  // counted in the first pass
      e.slot = slot_of[i];
      const std::uint32_t at = s.begin + s.count++;
      entries_[at] = e;
      where_[tris[i]] = static_cast<std::int32_t>(at);
    }
    live_ = tris.size();
  }

  // Adds triangle tri (not in the grid) with box b.
  void insert(std::int32_t tri, const Box& b) {
    Entry e;
    const std::uint32_t slot = find_or_add(make_entry(tri, b, e));
    put(slot, e);
  }
  // Removes triangle tri (if present).
  void remove(std::int32_t tri) {
    const std::int32_t at = where_[tri];
    if (at < 0) return;
    const std::uint32_t slot = entries_[at].slot;
    Slot& s = slots_[slot];
    --count_[level_of(s.key)];
    const std::uint32_t last = s.begin + s.count - 1;
    if (static_cast<std::uint32_t>(at) != last) {
      entries_[at] = entries_[last];
      where_[entries_[at].tri] = at;
    }
    --s.count;
    where_[tri] = -1;
    --live_;
  }
  // Triangle tri now has box b.
  void update(std::int32_t tri, const Box& b) {
    const std::int32_t at = where_[tri];
    if (at < 0) {
      insert(tri, b);
      return;
    }
    Entry e;
    const std::uint64_t k = make_entry(tri, b, e);
    --count_[level_of(k)];  // make_entry counted it again
    const std::uint32_t slot = entries_[at].slot;
    if (slots_[slot].key == k) {
      e.slot = slot;
      entries_[at] = e;
      return;
    }
    remove(tri);
    ++count_[level_of(k)];
    put(find_or_add(k), e);
  }

  // Calls f(tri, entry) for every triangle whose box overlaps b. Cells are visited in batches:
  // first the occupancy bitmap (small, cached) drops most empty cells, then the table slots and
  // the cells' entry blocks are prefetched before they are read, so the cache misses of a query
  // overlap instead of following one another.
  template <class F>
  void query(const Box& b, F&& f) const {
    float qlo[3], qhi[3];
    for (int i = 0; i < 3; ++i) {
      qlo[i] = round_down(b.lo[i] - origin_[i]);
      qhi[i] = round_up(b.hi[i] - origin_[i]);
    }
    constexpr int kBatch = 64;
    std::uint64_t keys[kBatch];
    std::size_t slots[kBatch];
    int n = 0;
    auto flush = [&]() {
      int m = 0;
      for (int i = 0; i < n; ++i) {
        std::size_t slot = slots[i];
        while (slots_[slot].key != kEmpty && slots_[slot].key != keys[i]) slot = (slot + 1) & mask_;
        const Slot& s = slots_[slot];
        if (s.key == kEmpty || s.count == 0) continue;
        const char* block = reinterpret_cast<const char*>(entries_.data() + s.begin);
        const std::size_t bytes = std::min<std::size_t>(s.count, 16) * sizeof(Entry);
        for (std::size_t off = 0; off < bytes; off += 64) __builtin_prefetch(block + off);
        slots[m++] = slot;
      }
      for (int i = 0; i < m; ++i) {
        const Slot& s = slots_[slots[i]];
        const Entry* e = entries_.data() + s.begin;
        const Entry* end = e + s.count;
        for (; e != end; ++e) {
          if (e->lo[0] > qhi[0] || e->hi[0] < qlo[0] || e->lo[1] > qhi[1] || e->hi[1] < qlo[1] ||
              e->lo[2] > qhi[2] || e->hi[2] < qlo[2]) {
            continue;
          }
          f(e->tri, *e);
        }
      }
      n = 0;
    };
    for (int l = 0; l < kLevels; ++l) {
      if (count_[l] == 0) continue;
      const double reach = l == kLevels - 1 ? top_extent_ : size_[l];
      int lo[3], hi[3];
      for (int i = 0; i < 3; ++i) {
        lo[i] = cell_index(static_cast<double>(qlo[i]) - reach, l);
        hi[i] = cell_index(static_cast<double>(qhi[i]), l);
      }
      for (int z = lo[2]; z <= hi[2]; ++z) {
        for (int y = lo[1]; y <= hi[1]; ++y) {
          for (int x = lo[0]; x <= hi[0]; ++x) {
            const std::uint64_t k = key(l, x, y, z);
            if (!occupied(k)) continue;
            keys[n] = k;
            slots[n] = hash(k);
            __builtin_prefetch(slots_.data() + slots[n]);
            if (++n == kBatch) flush();
          }
        }
      }
    }
    flush();
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static constexpr int kLevels = 16;
  static constexpr int kOffset = 1 << 18;  // cell coordinates in [-kOffset, kOffset)

  struct Slot {
    std::uint64_t key = kEmpty;
    std::uint32_t begin = 0, count = 0, cap = 0, pad = 0;
  };

  static int level_of(std::uint64_t k) { return static_cast<int>(k >> 57); }

  // Occupancy bitmap: bit h(k) is set for every key in the table (keys are never removed before
  // a reset), so a clear bit proves a cell empty without touching the table.
  static constexpr int kBitmapBits = 21;
  static std::size_t bit_of(std::uint64_t k) {
    return static_cast<std::size_t>((k * 0xC2B2AE3D27D4EB4Full) >> (64 - kBitmapBits));
  }
  bool occupied(std::uint64_t k) const {
    const std::size_t b = bit_of(k);
    return (bitmap_[b >> 6] >> (b & 63)) & 1;
  }

  // Appends e to the cell in slot, moving the cell's block to the end when it is full.
  void put(std::uint32_t slot, Entry e) {
    Slot& s = slots_[slot];
    if (s.count == s.cap) {
      const std::uint32_t cap = std::max<std::uint32_t>(4, 2 * s.cap);
      const std::uint32_t begin = static_cast<std::uint32_t>(entries_.size());
      entries_.resize(entries_.size() + cap);
      for (std::uint32_t i = 0; i < s.count; ++i) {
        entries_[begin + i] = entries_[s.begin + i];
        where_[entries_[begin + i].tri] = static_cast<std::int32_t>(begin + i);
      }
      s.begin = begin;
      s.cap = cap;
    }
    e.slot = slot;
    const std::uint32_t at = s.begin + s.count++;
    entries_[at] = e;
    where_[e.tri] = static_cast<std::int32_t>(at);
    ++live_;
  }

  // Fills e (box relative to origin_), counts it in its level and returns the key of its cell.
  std::uint64_t make_entry(std::int32_t tri, const Box& b, Entry& e) {
    e.tri = tri;
    e.slot = 0;
    double extent = 0;
    for (int i = 0; i < 3; ++i) {
      e.lo[i] = round_down(b.lo[i] - origin_[i]);
      e.hi[i] = round_up(b.hi[i] - origin_[i]);
      extent = std::max(extent, static_cast<double>(e.hi[i]) - static_cast<double>(e.lo[i]));
    }
    int l = 0;
    while (l < kLevels - 1 && extent > size_[l]) ++l;
    if (l == kLevels - 1) top_extent_ = std::max(top_extent_, extent);
    ++count_[l];
    return key(l, cell_index(e.lo[0], l), cell_index(e.lo[1], l), cell_index(e.lo[2], l));
  }
  static float round_down(double x) {
    float f = static_cast<float>(x);
    return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
  }
  static float round_up(double x) {
    float f = static_cast<float>(x);
    return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
  }
  int cell_index(double x, int level) const {
    const double c = std::floor(x * inv_[level]);
    return static_cast<int>(std::clamp(c, -double(kOffset), double(kOffset - 1)));
  }
  static std::uint64_t key(int level, int x, int y, int z) {
    return (static_cast<std::uint64_t>(level) << 57) |
           (static_cast<std::uint64_t>(x + kOffset) << 38) |
           (static_cast<std::uint64_t>(y + kOffset) << 19) | static_cast<std::uint64_t>(z + kOffset);
  }
  std::size_t hash(std::uint64_t k) const {
    // Fibonacci hashing: the high bits of the product depend on every bit of the key.
    return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> (64 - bits_));
  }
  std::uint32_t find_or_add(std::uint64_t k) {
    std::size_t slot = hash(k);
    while (slots_[slot].key != kEmpty && slots_[slot].key != k) slot = (slot + 1) & mask_;
    if (slots_[slot].key == k) return static_cast<std::uint32_t>(slot);
    if (2 * (used_ + 1) > slots_.size()) {
      grow();
      return find_or_add(k);
    }
    slots_[slot] = Slot{};
    slots_[slot].key = k;
    ++used_;
    const std::size_t b = bit_of(k);
    bitmap_[b >> 6] |= std::uint64_t{1} << (b & 63);
    return static_cast<std::uint32_t>(slot);
  }
  // Doubles the table; the entries' slot numbers follow.
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    ++bits_;
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.key == kEmpty) continue;
      std::size_t slot = hash(s.key);
      while (slots_[slot].key != kEmpty) slot = (slot + 1) & mask_;
      slots_[slot] = s;
      for (std::uint32_t i = 0; i < s.count; ++i) {
        entries_[s.begin + i].slot = static_cast<std::uint32_t>(slot);
      }
    }
  }

  double size_[kLevels] = {}, inv_[kLevels] = {};
  std::int64_t count_[kLevels] = {};
  double top_extent_ = 0;
  Vec3 origin_{0, 0, 0};
  std::vector<Slot> slots_;
  std::vector<std::uint64_t> bitmap_;
  std::size_t mask_ = 0, used_ = 0, live_ = 0;
  int bits_ = 10;
  std::vector<Entry> entries_;
  std::vector<std::int32_t> where_;  // per triangle: its entry, or -1
  std::vector<std::uint32_t> scratch_;
};

inline Point3 pt(const Vec3& p) { return Point3(p[0], p[1], p[2]); }

// A triangle's positions with what the separation filters need, computed once per query: the
// (unnormalised) normal, and per edge e = (p[e], p[e+1]) the normal m[e] of the plane through the
// edge perpendicular to the triangle, oriented away from the opposite vertex (ow[e] = m[e].(p[e+2]
// - p[e]) <= 0; near 0 for a degenerate triangle). Lengths are L1 norms, which bound the
// Euclidean ones from above: the filters' margins only grow (no square roots needed).
struct TriGeo {
  std::array<Vec3, 3> p;
  Box box;
  Vec3 n;
  double nlen;
  Vec3 m[3];
  double mlen[3], ow[3];
};

void make_geo(const std::array<Vec3, 3>& p, TriGeo& g) {
  g.p = p;
  g.box = tri_box(p[0], p[1], p[2]);
  g.n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
  g.nlen = norm1(g.n);
  for (int e = 0; e < 3; ++e) {
    const Vec3 d = sub(p[(e + 1) % 3], p[e]), w = sub(p[(e + 2) % 3], p[e]);
    Vec3 m = cross(d, g.n);
    double ow = dot(m, w);
    if (ow > 0) {
      m = {-m[0], -m[1], -m[2]};
      ow = -ow;
    }
    g.m[e] = m;
    g.mlen[e] = norm1(m);
    g.ow[e] = ow;
  }
}

// True when the points q (n of them) lie strictly on one side of the plane of triangle g, with a
// margin far above round-off (scale bounds every distance between the points involved): then
// nothing of them can touch that triangle.
inline bool strictly_one_side(const TriGeo& g, const Vec3* q, int n, double scale) {
  if (!(g.nlen > 0)) return false;
  const double margin = 1e-9 * g.nlen * scale;
  int pos = 0, neg = 0;
  for (int i = 0; i < n; ++i) {
    const double d = dot(g.n, sub(q[i], g.p[0]));
    pos += d > margin;
    neg += d < -margin;
  }
  return pos == n || neg == n;
}

// For edge e of triangle g: true when every point q lies strictly on the side of the plane
// through the edge (perpendicular to g) away from g's opposite vertex. s is a point of the edge.
inline bool edge_plane_separates(const TriGeo& g, int e, const Vec3& s, const Vec3* q, int n,
                                 double scale) {
  const double margin = 1e-9 * g.mlen[e] * scale;
  if (!(g.ow[e] < -margin)) return false;  // degenerate triangle
  for (int i = 0; i < n; ++i) {
    if (!(dot(g.m[e], sub(q[i], s)) > margin)) return false;
  }
  return true;
}

// True when triangles a and b (vertex ids and geometry) intersect other than in the vertices or
// the edge they share. Both must be non-degenerate.
bool improper_intersection(const Triangle& ia, const TriGeo& ga, const Triangle& ib,
                           const TriGeo& gb) {
  int sa[3], sb[3], shared = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (ia[i] == ib[j]) {
        sa[shared] = i;
        sb[shared] = j;
        ++shared;
      }
    }
  }
  if (shared >= 3) return true;  // duplicate triangle
  const std::array<Vec3, 3>& pa = ga.p;
  const std::array<Vec3, 3>& pb = gb.p;
  // Cheap conservative separations in doubles with a margin far above round-off; the exact
  // predicates below only run when none applies. The scale, the L1 diagonal of both boxes,
  // bounds every distance between their points.
  double scale = 0;
  for (int i = 0; i < 3; ++i) {
    scale += std::max(ga.box.hi[i], gb.box.hi[i]) - std::min(ga.box.lo[i], gb.box.lo[i]);
  }
  if (shared == 0) {
    if (strictly_one_side(ga, pb.data(), 3, scale) || strictly_one_side(gb, pa.data(), 3, scale)) {
      return false;
    }
    for (int i = 0; i < 3; ++i) {  // in-plane separation of (nearly) coplanar triangles
      if (edge_plane_separates(ga, i, pa[i], pb.data(), 3, scale) ||
          edge_plane_separates(gb, i, pb[i], pa.data(), 3, scale)) {
        return false;
      }
    }
  }
  if (shared == 1) {
    // A plane through the shared vertex with one triangle on one side and the other triangle's
    // other vertices strictly on the other: the plane of either triangle, or a plane through an
    // edge at the shared vertex, perpendicular to its triangle (separates coplanar fans).
    const int i = sa[0], j = sb[0];
    const Vec3 qa[2] = {pa[(i + 1) % 3], pa[(i + 2) % 3]};
    const Vec3 qb[2] = {pb[(j + 1) % 3], pb[(j + 2) % 3]};
    if (strictly_one_side(gb, qa, 2, scale) || strictly_one_side(ga, qb, 2, scale)) return false;
    if (edge_plane_separates(ga, i, pa[i], qb, 2, scale) ||
        edge_plane_separates(ga, (i + 2) % 3, pa[i], qb, 2, scale) ||
        edge_plane_separates(gb, j, pb[j], qa, 2, scale) ||
        edge_plane_separates(gb, (j + 2) % 3, pb[j], qa, 2, scale)) {
      return false;
    }
  }
  if (shared == 2) {
    const Vec3 qb[1] = {pb[3 - sb[0] - sb[1]]};
    if (strictly_one_side(ga, qb, 1, scale)) return false;
    const int e = (sa[0] + 1) % 3 == sa[1] ? sa[0] : sa[1];
    if (edge_plane_separates(ga, e, pa[sa[0]], qb, 1, scale)) return false;
  }
  const Point3 A[3] = {pt(pa[0]), pt(pa[1]), pt(pa[2])};
  const Point3 B[3] = {pt(pb[0]), pt(pb[1]), pt(pb[2])};
  if (shared == 0) {
    return CGAL::do_intersect(K::Triangle_3(A[0], A[1], A[2]), K::Triangle_3(B[0], B[1], B[2]));
  }
  if (shared == 1) {
    // The intersection is convex and contains the shared vertex; it is more than that vertex
    // exactly when the edge opposite the shared vertex in one triangle meets the other triangle.
    const int i = sa[0], j = sb[0];
    const K::Segment_3 ea(A[(i + 1) % 3], A[(i + 2) % 3]);
    const K::Segment_3 eb(B[(j + 1) % 3], B[(j + 2) % 3]);
    return CGAL::do_intersect(ea, K::Triangle_3(B[0], B[1], B[2])) ||
           CGAL::do_intersect(eb, K::Triangle_3(A[0], A[1], A[2]));
  }
  // Shared edge (p, q): improper only when both triangles lie in one plane on the same side.
  const int ai = 3 - sa[0] - sa[1], bi = 3 - sb[0] - sb[1];
  const Point3& p = A[sa[0]];
  const Point3& q = A[sa[1]];
  if (CGAL::orientation(p, q, A[ai], B[bi]) != CGAL::COPLANAR) return false;
  return CGAL::coplanar_orientation(p, q, A[ai], B[bi]) == CGAL::POSITIVE;
}

// Versions are truncated to 16 bits: a stale entry taken for current only costs one redundant
// re-evaluation (every pop recomputes the placement and all checks on the current mesh).
inline std::uint32_t pack_versions(std::uint32_t va, std::uint32_t vb) {
  return (va & 0xFFFFu) | (vb << 16);
}

struct HeapEntry {
  float cost;
  std::int32_t a, b;
  std::uint32_t versions;
};

// 4-ary min-heap of 16-byte entries: the four children of a node share a cache line, which halves
// the depth and the cache misses of a binary heap.
class QuadHeap {
 public:
  void clear() { v_.clear(); }
  void reserve(std::size_t n) { v_.reserve(n); }
  bool empty() const { return v_.empty(); }
  std::size_t size() const { return v_.size(); }
  void push_unordered(const HeapEntry& e) { v_.push_back(e); }
  void heapify() {
    if (v_.size() < 2) return;
    for (std::size_t i = (v_.size() - 2) / 4 + 1; i-- > 0;) sift_down(i);
  }
  void push(const HeapEntry& e) {
    v_.push_back(e);
    std::size_t i = v_.size() - 1;
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!(e.cost < v_[parent].cost)) break;
      v_[i] = v_[parent];
      i = parent;
    }
    v_[i] = e;
  }
  HeapEntry pop() {
    const HeapEntry top = v_[0];
    v_[0] = v_.back();
    v_.pop_back();
    if (!v_.empty()) sift_down(0);
    return top;
  }

 private:
  void sift_down(std::size_t i) {
    const HeapEntry e = v_[i];
    const std::size_t n = v_.size();
    for (;;) {
      const std::size_t c0 = 4 * i + 1;
      if (c0 >= n) break;
      std::size_t best = c0;
      const std::size_t c_end = std::min(c0 + 4, n);
      for (std::size_t c = c0 + 1; c < c_end; ++c) {
        if (v_[c].cost < v_[best].cost) best = c;
      }
      if (!(v_[best].cost < e.cost)) break;
      v_[i] = v_[best];
      i = best;
    }
    v_[i] = e;
  }
  std::vector<HeapEntry> v_;
};

struct Placement {
  std::int32_t keep = -1, remove = -1;
  Vec3 p{0, 0, 0};
  double cost = 0;  // quadric value at p
  double error = 0;  // mm, sqrt(cost / area weight)
};

enum class Verdict { kOk, kTopology, kGeometry, kIntersection, kError };

class Simplifier {
 public:
  Simplifier(SurfaceMesh& mesh, const SimplifyOptions& options)
      : m_(mesh), o_(options), P_(mesh.points), T_(mesh.triangles) {}

  SimplifyReport run(const ProgressCallback& progress);

 private:
  void rebuild_stars();
  void classify();
  void rebuild_grid();
  void gather_star(std::int32_t v, std::vector<std::int32_t>& out) const {
    out.clear();
    const std::int64_t b = star_begin_[v], e = b + star_size_[v];
    for (std::int64_t k = b; k < e; ++k) {
      const std::int32_t t = refs_[k];
      if (alive_[t]) out.push_back(t);
    }
  }
  static bool has(const Triangle& t, std::int32_t v) { return t[0] == v || t[1] == v || t[2] == v; }
  bool placement(std::int32_t a, std::int32_t b, Placement& out) const;
  void push_edge(std::int32_t a, std::int32_t b, bool ordered);
  // Is (a, b) an edge of a junction curve or crease (so curve vertices may collapse along it)?
  bool feature_edge(std::int32_t a, std::int32_t b) const {
    return (kind_[a] == kCurve && (curve_nb_[a][0] == b || curve_nb_[a][1] == b)) ||
           (kind_[b] == kCurve && (curve_nb_[b][0] == a || curve_nb_[b][1] == a));
  }
  Verdict check(Placement& pl);
  void preserve_volume(Placement& pl) const;
  void apply(const Placement& pl);
  bool intersects_nearby();
  bool wedges_ok(std::int32_t r, std::int32_t k, const Vec3& p);
  bool planar_collapse(const Placement& pl) const;
  void compact(SimplifyReport& report);

  SurfaceMesh& m_;
  const SimplifyOptions& o_;
  std::vector<Vec3>& P_;
  std::vector<Triangle>& T_;

  std::vector<std::uint8_t> alive_;
  std::int64_t alive_count_ = 0;
  std::vector<std::int64_t> star_begin_;
  std::vector<std::int32_t> star_size_;
  std::vector<std::int32_t> refs_;
  std::size_t refs_rebuild_at_ = 0;

  std::vector<std::uint8_t> kind_, removed_;
  std::vector<std::array<std::int32_t, 2>> curve_nb_;  // curve vertices: their two curve neighbours
  std::vector<std::uint32_t> version_;
  std::vector<Quadric> quadric_;
  std::vector<double> weight_;  // area (mm^2) behind each vertex's face quadrics

  QuadHeap heap_;

  TriangleGrid grid_;
  // Per triangle, its vertex ids and positions side by side (kept current for live triangles):
  // a candidate of an intersection query costs one cache miss, not four.
  struct TriRecord {
    std::array<Vec3, 3> p;
    Triangle v;
  };
  std::vector<TriRecord> rec_;
  std::size_t grid_rebuild_at_ = 0;
  std::int64_t grid_rebuild_alive_ = 0;
  std::vector<std::int32_t> excluded_;  // triangles of the stars of the collapsing edge

  // Work buffers reused across collapses.
  std::vector<std::int32_t> star_r_, star_k_, on_edge_, opposite_, nb_r_, nb_k_, common_;
  std::vector<std::uint64_t> keys_old_, keys_new_;
  std::vector<std::int32_t> new_tris_;            // triangles of the new star of k
  std::vector<EdgeFanEntry> fan_;                 // wedges_ok: one edge's fan
  std::vector<std::int32_t> fan_star_, fan_nb_;   // wedges_ok: a star and the new star's vertices
  std::vector<std::uint8_t> new_changed_;         // per new_tris_: geometry changed
  std::vector<std::array<Vec3, 3>> new_pos_;      // per new_tris_: positions after the collapse
  std::vector<Box> new_box_;
  std::vector<std::int32_t> candidates_;
  std::vector<TriGeo> candidate_geo_, new_geo_;  // grown, never shrunk (no fresh memory)
  std::vector<Triangle> new_ids_;
  std::vector<std::uint8_t> candidate_state_, overlap_;
  std::vector<float> cand_box_[6];  // candidates' grid boxes: lo x, y, z, hi x, y, z
  std::int32_t removed_id_ = -1, keep_id_ = -1;

  double cos_max_normal_ = 0, cos_min_angle_ = 1;
  SimplifyReport report_;
};

void Simplifier::rebuild_stars() {
  const std::size_t n = P_.size();
  star_begin_.assign(n, 0);
  star_size_.assign(n, 0);
  std::int64_t total = 0;
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    for (int c = 0; c < 3; ++c) ++star_size_[T_[t][c]];
    total += 3;
  }
  std::int64_t acc = 0;
  for (std::size_t v = 0; v < n; ++v) {
    star_begin_[v] = acc;
    acc += star_size_[v];
    star_size_[v] = 0;
  }
  refs_.resize(total);
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::int32_t v = T_[t][c];
      refs_[star_begin_[v] + star_size_[v]++] = static_cast<std::int32_t>(t);
    }
  }
  refs_rebuild_at_ = std::max<std::size_t>(2 * refs_.size(), 1024);
  if (refs_.capacity() < refs_rebuild_at_) refs_.reserve(refs_rebuild_at_ + 64);
}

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
  heap_.clear();
  heap_.reserve(edges.size() + edges.size() / 2 + 64);
  for (const auto& e : edges) push_edge(e.a, e.b, false);
  heap_.heapify();
}

bool Simplifier::placement(std::int32_t a, std::int32_t b, Placement& out) const {
  const std::uint8_t ka = kind_[a], kb = kind_[b];
  Quadric q = quadric_[a];
  q += quadric_[b];
  if (ka == kFree && kb == kFree) {
    out.keep = b;
    out.remove = a;
    Vec3 best = q.segment_minimum(P_[a], P_[b]);
    double best_cost = q.eval(best);
    Vec3 opt;
    if (q.optimum(opt)) {
      const Vec3 mid{(P_[a][0] + P_[b][0]) / 2, (P_[a][1] + P_[b][1]) / 2, (P_[a][2] + P_[b][2]) / 2};
      const Vec3 d = sub(opt, mid), e = sub(P_[a], P_[b]);
      if (dot(d, d) <= dot(e, e)) {
        const double c = q.eval(opt);
        if (c < best_cost) {
          best = opt;
          best_cost = c;
        }
      }
    }
    out.p = best;
    out.cost = best_cost;
  } else {
    if (ka == kFree) {
      out.keep = b;
      out.remove = a;
      out.p = P_[b];
    } else if (kb == kFree) {
      out.keep = a;
      out.remove = b;
      out.p = P_[a];
    } else if (!feature_edge(a, b)) {
      return false;  // an edge across a patch between two curve/fixed vertices
    } else if (ka == kCurve && kb == kCurve) {
      out.keep = b;
      out.remove = a;
      out.p = q.segment_minimum(P_[a], P_[b]);
    } else if (ka == kCurve) {
      out.keep = b;
      out.remove = a;
      out.p = P_[b];
    } else if (kb == kCurve) {
      out.keep = a;
      out.remove = b;
      out.p = P_[a];
    } else {
      return false;
    }
    out.cost = q.eval(out.p);
  }
  out.cost = std::max(out.cost, 0.0);
  const double w = weight_[a] + weight_[b];
  out.error = w > 0 ? std::sqrt(out.cost / w) : 0.0;
  return true;
}

void Simplifier::push_edge(std::int32_t a, std::int32_t b, bool ordered) {
  Placement pl;
  if (!placement(a, b, pl)) return;
  if (o_.max_error > 0 && pl.error > o_.max_error) return;
  const HeapEntry e{static_cast<float>(pl.cost), a, b, pack_versions(version_[a], version_[b])};
  if (ordered) {
    heap_.push(e);
  } else {
    heap_.push_unordered(e);
  }
}

void Simplifier::rebuild_grid() {
  double len_sum = 0;
  std::int64_t count = 0;
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    const Triangle& tr = T_[t];
    for (int c = 0; c < 3; ++c) {
      len_sum += norm(sub(P_[tr[c]], P_[tr[(c + 1) % 3]]));
      for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], P_[tr[c]][i]);
    }
    count += 3;
  }
  const double mean = count ? len_sum / count : 1.0;
  grid_.reset(mean > 0 ? 4 * mean : 1.0, lo, static_cast<std::size_t>(alive_count_) / 8 + 64,
              T_.size());
  candidates_.clear();
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (alive_[t]) candidates_.push_back(static_cast<std::int32_t>(t));
  }
  grid_.build(candidates_, [&](std::size_t i) {
    const Triangle& tr = T_[candidates_[i]];
    return tri_box(P_[tr[0]], P_[tr[1]], P_[tr[2]]);
  });
  candidates_.clear();
  // Rebuilt when abandoned blocks make up half of the entry array, or when half of the
  // triangles are gone (so the cell size follows the growing edges).
  grid_rebuild_at_ = 2 * grid_.entries() + 4096;
  grid_rebuild_alive_ = alive_count_ / 2;
}

Verdict Simplifier::check(Placement& pl) {
  const std::int32_t r = pl.remove, k = pl.keep;
  gather_star(r, star_r_);
  gather_star(k, star_k_);
  // Triangles on the edge and their opposite vertices.
  on_edge_.clear();
  opposite_.clear();
  for (std::int32_t t : star_r_) {
    const Triangle& tr = T_[t];
    if (!has(tr, k)) continue;
    on_edge_.push_back(t);
    for (int c = 0; c < 3; ++c) {
      if (tr[c] != r && tr[c] != k) opposite_.push_back(tr[c]);
    }
  }
  if (on_edge_.empty()) return Verdict::kTopology;  // edge no longer exists
  std::sort(opposite_.begin(), opposite_.end());
  opposite_.erase(std::unique(opposite_.begin(), opposite_.end()), opposite_.end());
  if (o_.preserve_volume && kind_[r] == kFree && kind_[k] == kFree) {
    preserve_volume(pl);
    if (o_.max_error > 0 && pl.error > o_.max_error) return Verdict::kError;
  }

  // Geometry of the new star of k.
  const bool moved = pl.p != P_[k];
  new_tris_.clear();
  new_changed_.clear();
  new_pos_.clear();
  new_box_.clear();
  double worst_old = -1, worst_new = -1;  // cosines of the smallest angles
  for (std::int32_t t : on_edge_) {
    const Triangle& tr = T_[t];
    worst_old = std::max(worst_old, min_angle_cos(P_[tr[0]], P_[tr[1]], P_[tr[2]]));
  }
  auto add_new = [&](std::int32_t t, bool changed) -> bool {
    const Triangle& tr = T_[t];
    std::array<Vec3, 3> np;
    for (int c = 0; c < 3; ++c) np[c] = (tr[c] == r || tr[c] == k) ? pl.p : P_[tr[c]];
    new_tris_.push_back(t);
    new_changed_.push_back(changed);
    new_pos_.push_back(np);
    new_box_.push_back(tri_box(np[0], np[1], np[2]));
    if (!changed) return true;
    const Vec3 o0 = P_[tr[0]], o1 = P_[tr[1]], o2 = P_[tr[2]];
    const Vec3 n0 = cross(sub(o1, o0), sub(o2, o0));
    const Vec3 e1 = sub(np[1], np[0]), e2 = sub(np[2], np[0]);
    const Vec3 n1 = cross(e1, e2);
    const double l1 = norm(n1), l0 = norm(n0);
    const double scale = dot(e1, e1) + dot(e2, e2);
    if (!(l1 > 1e-10 * scale)) return false;
    if (dot(n0, n1) < cos_max_normal_ * l0 * l1) return false;
    worst_old = std::max(worst_old, min_angle_cos(o0, o1, o2));
    worst_new = std::max(worst_new, min_angle_cos(np[0], np[1], np[2]));
    return true;
  };
  for (std::int32_t t : star_r_) {
    if (!has(T_[t], k) && !add_new(t, true)) return Verdict::kGeometry;
  }
  for (std::int32_t t : star_k_) {
    if (!has(T_[t], r) && !add_new(t, moved)) return Verdict::kGeometry;
  }
  if (worst_new > cos_min_angle_ && worst_new > worst_old) return Verdict::kGeometry;

  // Topology (after the cheaper geometric checks, which reject more often).
  // Link condition: common neighbours == opposite vertices.
  auto neighbours = [&](const std::vector<std::int32_t>& star, std::int32_t self,
                        std::vector<std::int32_t>& out) {
    out.clear();
    for (std::int32_t t : star) {
      for (int c = 0; c < 3; ++c) {
        if (T_[t][c] != self) out.push_back(T_[t][c]);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  neighbours(star_r_, r, nb_r_);
  neighbours(star_k_, k, nb_k_);
  common_.clear();
  std::set_intersection(nb_r_.begin(), nb_r_.end(), nb_k_.begin(), nb_k_.end(),
                        std::back_inserter(common_));
  common_.erase(std::remove_if(common_.begin(), common_.end(),
                               [&](std::int32_t x) { return x == r || x == k; }),
                common_.end());
  if (common_ != opposite_) return Verdict::kTopology;
  // Merged edges (k, a) keep their label-pair multiset.
  for (std::int32_t a : opposite_) {
    keys_old_.clear();
    keys_new_.clear();
    for (std::int32_t t : star_k_) {
      if (!has(T_[t], a)) continue;
      keys_old_.push_back(pair_key(m_.labels[t]));
      if (!has(T_[t], r)) keys_new_.push_back(pair_key(m_.labels[t]));
    }
    for (std::int32_t t : star_r_) {
      if (has(T_[t], a) && !has(T_[t], k)) keys_new_.push_back(pair_key(m_.labels[t]));
    }
    if (keys_old_.size() != keys_new_.size()) return Verdict::kTopology;
    std::sort(keys_old_.begin(), keys_old_.end());
    std::sort(keys_new_.begin(), keys_new_.end());
    if (keys_old_ != keys_new_) return Verdict::kTopology;
  }
  // No duplicate triangles: (r, a, b) must not become an existing (k, a, b).
  for (std::int32_t t : star_r_) {
    const Triangle& tr = T_[t];
    if (has(tr, k)) continue;
    std::int32_t x = -1, y = -1;
    for (int c = 0; c < 3; ++c) {
      if (tr[c] == r) continue;
      (x < 0 ? x : y) = tr[c];
    }
    if (!std::binary_search(opposite_.begin(), opposite_.end(), x) ||
        !std::binary_search(opposite_.begin(), opposite_.end(), y)) {
      continue;
    }
    for (std::int32_t s : star_k_) {
      if (has(T_[s], x) && has(T_[s], y)) return Verdict::kTopology;
    }
  }

  // Wedge order around the edges of the new star: a fold of one triangle past another around a
  // junction edge is invisible to the intersection test (they share the edge); near folds too.
  if (!wedges_ok(r, k, pl.p)) return Verdict::kGeometry;

  removed_id_ = r;
  keep_id_ = k;
  if (o_.check_self_intersections && !planar_collapse(pl) && intersects_nearby()) {
    return Verdict::kIntersection;
  }
  return Verdict::kOk;
}

// Moves the placement of a free-free collapse along the gradient of the star's enclosed volume
// until that volume is the same as before (the volume is linear in the new position), so both
// labels of the patch keep their volume. Skipped when the shift would exceed the edge length.
void Simplifier::preserve_volume(Placement& pl) const {
  const std::int32_t r = pl.remove, k = pl.keep;
  const Vec3 o = P_[k];
  auto rel = [&](std::int32_t v) { return sub(P_[v], o); };
  double v_old = 0;
  Vec3 g{0, 0, 0};
  auto visit = [&](std::int32_t t, bool old_only) {
    const Triangle& tr = T_[t];
    v_old += dot(rel(tr[0]), cross(rel(tr[1]), rel(tr[2])));
    if (old_only) return;
    for (int c = 0; c < 3; ++c) {
      if (tr[c] == r || tr[c] == k) {
        const Vec3 gc = cross(rel(tr[(c + 1) % 3]), rel(tr[(c + 2) % 3]));
        g = {g[0] + gc[0], g[1] + gc[1], g[2] + gc[2]};
      }
    }
  };
  for (std::int32_t t : star_r_) visit(t, has(T_[t], k));
  for (std::int32_t t : star_k_) {
    if (!has(T_[t], r)) visit(t, false);
  }
  const double gg = dot(g, g);
  if (!(gg > 0)) return;
  const double s = (v_old - dot(sub(pl.p, o), g)) / gg;
  const Vec3 shift{s * g[0], s * g[1], s * g[2]};
  const Vec3 e = sub(P_[r], P_[k]);
  if (dot(shift, shift) > dot(e, e)) return;
  pl.p = {pl.p[0] + shift[0], pl.p[1] + shift[1], pl.p[2] + shift[2]};
  Quadric q = quadric_[r];
  q += quadric_[k];
  pl.cost = std::max(0.0, q.eval(pl.p));
  const double w = weight_[r] + weight_[k];
  pl.error = w > 0 ? std::sqrt(pl.cost / w) : 0.0;
}

// True when every triangle the collapse removes or changes, and the new position, lie in one plane
// (to 1e-12 of the star's size; the raw extracted surface is exactly planar over large areas).
// The orientation and normal checks have passed, so the new triangles then re-triangulate the same
// planar region and cannot meet anything the old ones did not: no intersection search is needed.
// After collapsing r into k at p: is every edge of the new star still in label order
// (wedge_order.h), with no wedge narrower than kMinWedgeRad (a near fold: it flattens small
// components until no point inside them is clear of their surface, and makes slivers)? Edges
// (k, a) have their whole fan in the new star; edges (a, b) opposite k take theirs from a's star.
constexpr double kMinWedgeRad = 2.0 * 3.14159265358979323846 / 180.0;
bool Simplifier::wedges_ok(std::int32_t r, std::int32_t k, const Vec3& p) {
  auto pos = [&](std::int32_t v) -> const Vec3& { return (v == r || v == k) ? p : P_[v]; };
  auto renamed = [&](const Triangle& t) {
    Triangle u = t;
    for (auto& v : u)
      if (v == r) v = k;
    return u;
  };
  auto entry = [&](const Triangle& u, std::int32_t a, std::int32_t b, std::int32_t t) {
    std::int32_t c = u[0];
    bool forward = false;
    for (int i = 0; i < 3; ++i) {
      if (u[i] != a && u[i] != b) c = u[i];
      if (u[i] == a && u[(i + 1) % 3] == b) forward = true;
    }
    fan_.push_back({pos(c), forward, m_.labels[t]});
  };
  fan_nb_.clear();
  for (std::int32_t t : new_tris_)
    for (std::int32_t v : T_[t])
      if (v != r && v != k) fan_nb_.push_back(v);
  std::sort(fan_nb_.begin(), fan_nb_.end());
  fan_nb_.erase(std::unique(fan_nb_.begin(), fan_nb_.end()), fan_nb_.end());
  for (std::int32_t a : fan_nb_) {
    fan_.clear();
    for (std::int32_t t : new_tris_) {
      const Triangle u = renamed(T_[t]);
      if (has(u, a)) entry(u, k, a, t);
    }
    if (fan_.size() >= 2 && !wedges_consistent(p, P_[a], fan_, kMinWedgeRad)) return false;
  }
  for (std::int32_t t0 : new_tris_) {
    const Triangle u0 = renamed(T_[t0]);
    std::int32_t a = -1, b = -1;
    for (std::int32_t v : u0) {
      if (v == k) continue;
      (a < 0 ? a : b) = v;
    }
    if (a < 0 || b < 0) continue;
    gather_star(a, fan_star_);
    fan_.clear();
    for (std::int32_t t : fan_star_) {
      if (!has(T_[t], b)) continue;
      if (has(T_[t], r) && has(T_[t], k)) continue;  // removed by the collapse
      entry(renamed(T_[t]), a, b, t);
    }
    if (fan_.size() >= 2 && !wedges_consistent(P_[a], P_[b], fan_, kMinWedgeRad)) return false;
  }
  return true;
}

bool Simplifier::planar_collapse(const Placement& pl) const {
  const std::int32_t r = pl.remove;
  const Triangle& t0 = T_[star_r_[0]];
  const Vec3 o = P_[t0[0]];
  const Vec3 n = cross(sub(P_[t0[1]], o), sub(P_[t0[2]], o));
  const double nl = norm(n);
  if (!(nl > 0)) return false;
  const Vec3 u{n[0] / nl, n[1] / nl, n[2] / nl};
  double size2 = 0;
  auto far = [&](const Vec3& x) {
    const Vec3 d = sub(x, o);
    size2 = std::max(size2, dot(d, d));
    return std::abs(dot(u, d));
  };
  double worst = far(pl.p);
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    for (std::int32_t v : T_[new_tris_[i]]) worst = std::max(worst, far(P_[v]));
  }
  for (std::int32_t t : on_edge_) {
    for (std::int32_t v : T_[t]) worst = std::max(worst, far(P_[v]));
  }
  (void)r;
  return worst <= 1e-12 * std::sqrt(size2);
}

// Do the new triangles (new_tris_ with new_pos_) intersect each other or nearby triangles?
bool Simplifier::intersects_nearby() {
  if (new_tris_.empty()) return false;
  excluded_.assign(star_r_.begin(), star_r_.end());
  excluded_.insert(excluded_.end(), star_k_.begin(), star_k_.end());
  Box all{};
  bool first = true;
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    if (first) {
      all = new_box_[i];
      first = false;
    } else {
      merge(all, new_box_[i]);
    }
  }
  if (first) return false;
  // Candidates with the grid's float boxes (no access to the triangles yet); the rest of their
  // geometry when a new triangle's box overlaps it (state: 0 box only, 1 geometry ready,
  // 2 degenerate: skipped, as validation reports those; the exact test only for near-flat ones).
  candidates_.clear();
  for (auto& v : cand_box_) v.clear();
  grid_.query(all, [&](std::int32_t t, const TriangleGrid::Entry& e) {
    if (std::find(excluded_.begin(), excluded_.end(), t) != excluded_.end()) return;
    candidates_.push_back(t);
    const char* rec = reinterpret_cast<const char*>(&rec_[t]);
    __builtin_prefetch(rec);
    __builtin_prefetch(rec + sizeof(TriRecord) - 1);
    for (int i = 0; i < 3; ++i) {
      cand_box_[i].push_back(e.lo[i]);
      cand_box_[3 + i].push_back(e.hi[i]);
    }
  });
  if (candidate_geo_.size() < candidates_.size()) candidate_geo_.resize(candidates_.size());
  candidate_state_.assign(candidates_.size(), 0);
  auto ready = [&](std::size_t ci) {
    if (candidate_state_[ci] == 0) {
      TriGeo& g = candidate_geo_[ci];
      make_geo(rec_[candidates_[ci]].p, g);
      const Vec3 e1 = sub(g.p[1], g.p[0]), e2 = sub(g.p[2], g.p[0]);
      const double sc = std::max(dot(e1, e1), dot(e2, e2));
      const bool degenerate = !(dot(g.n, g.n) > 1e-20 * sc * sc) &&
                              CGAL::collinear(pt(g.p[0]), pt(g.p[1]), pt(g.p[2]));
      candidate_state_[ci] = degenerate ? 2 : 1;
    }
    return candidate_state_[ci] == 1;
  };
  // The new triangles, with ids after the collapse: removed_id_ renamed to keep_id_.
  if (new_geo_.size() < new_tris_.size()) new_geo_.resize(new_tris_.size());
  new_ids_.resize(new_tris_.size());
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    make_geo(new_pos_[i], new_geo_[i]);
    Triangle& ni = new_ids_[i];
    ni = T_[new_tris_[i]];
    for (auto& x : ni) x = (x == removed_id_) ? keep_id_ : x;
  }
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    const TriGeo& gi = new_geo_[i];
    float lo[3], hi[3];
    grid_.local_box(gi.box, lo, hi);
    // Float box test over all candidates first (a loop the compiler vectorises).
    const std::size_t nc = candidates_.size();
    overlap_.resize(nc);
    const float* blo[3] = {cand_box_[0].data(), cand_box_[1].data(), cand_box_[2].data()};
    const float* bhi[3] = {cand_box_[3].data(), cand_box_[4].data(), cand_box_[5].data()};
    for (std::size_t ci = 0; ci < nc; ++ci) {
      overlap_[ci] = (blo[0][ci] <= hi[0]) & (bhi[0][ci] >= lo[0]) & (blo[1][ci] <= hi[1]) &
                     (bhi[1][ci] >= lo[1]) & (blo[2][ci] <= hi[2]) & (bhi[2][ci] >= lo[2]);
    }
    for (std::size_t ci = 0; ci < nc; ++ci) {
      if (!overlap_[ci] || !ready(ci) || !overlap(gi.box, candidate_geo_[ci].box)) continue;
      if (improper_intersection(new_ids_[i], gi, rec_[candidates_[ci]].v, candidate_geo_[ci])) {
        return true;
      }
    }
    for (std::size_t j = 0; j < new_tris_.size(); ++j) {
      if (j == i || (new_changed_[j] && j < i)) continue;  // each pair once
      if (!overlap(gi.box, new_geo_[j].box)) continue;
      if (improper_intersection(new_ids_[i], gi, new_ids_[j], new_geo_[j])) return true;
    }
  }
  return false;
}

void Simplifier::apply(const Placement& pl) {
  const std::int32_t r = pl.remove, k = pl.keep;
  if (kind_[r] == kCurve) {  // collapsing along the curve: splice r out of it
    const std::int32_t w = curve_nb_[r][0] == k ? curve_nb_[r][1] : curve_nb_[r][0];
    if (kind_[k] == kCurve) {
      for (auto& x : curve_nb_[k]) x = (x == r) ? w : x;
    }
    if (w >= 0 && kind_[w] == kCurve) {
      for (auto& x : curve_nb_[w]) x = (x == r) ? k : x;
    }
  }
  quadric_[k] += quadric_[r];
  weight_[k] += weight_[r];
  P_[k] = pl.p;
  for (std::int32_t t : on_edge_) {
    alive_[t] = 0;
    --alive_count_;
    if (o_.check_self_intersections) grid_.remove(t);
  }
  // New star of k, appended at the end of refs_.
  if (refs_.size() + new_tris_.size() > refs_rebuild_at_) rebuild_stars();
  for (std::int32_t t : star_r_) {
    if (!alive_[t]) continue;
    for (auto& x : T_[t]) x = (x == r) ? k : x;
  }
  star_begin_[k] = static_cast<std::int64_t>(refs_.size());
  star_size_[k] = static_cast<std::int32_t>(new_tris_.size());
  refs_.insert(refs_.end(), new_tris_.begin(), new_tris_.end());
  star_size_[r] = 0;
  removed_[r] = 1;
  ++version_[r];
  ++version_[k];
  // Re-register moved triangles in the grid.
  if (o_.check_self_intersections) {
    for (std::size_t i = 0; i < new_tris_.size(); ++i) {
      if (!new_changed_[i]) continue;
      grid_.update(new_tris_[i], new_box_[i]);
      rec_[new_tris_[i]] = {new_pos_[i], T_[new_tris_[i]]};
    }
    if (grid_.entries() > grid_rebuild_at_ || alive_count_ < grid_rebuild_alive_) rebuild_grid();
  }
  // Re-queue the edges of k.
  nb_k_.clear();
  for (std::int32_t t : new_tris_) {
    for (int c = 0; c < 3; ++c) {
      if (T_[t][c] != k) nb_k_.push_back(T_[t][c]);
    }
  }
  std::sort(nb_k_.begin(), nb_k_.end());
  nb_k_.erase(std::unique(nb_k_.begin(), nb_k_.end()), nb_k_.end());
  for (std::int32_t x : nb_k_) push_edge(k, x, true);
}

void Simplifier::compact(SimplifyReport& report) {
  std::vector<std::int32_t> remap(P_.size(), -1);
  std::size_t nt = 0;
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    T_[nt] = T_[t];
    m_.labels[nt] = m_.labels[t];
    for (int c = 0; c < 3; ++c) remap[T_[nt][c]] = 0;
    ++nt;
  }
  T_.resize(nt);
  m_.labels.resize(nt);
  std::int32_t np = 0;
  for (std::size_t v = 0; v < P_.size(); ++v) {
    if (remap[v] < 0) continue;
    remap[v] = np;
    P_[np] = P_[v];
    if (!m_.node_classes.empty()) m_.node_classes[np] = m_.node_classes[v];
    ++np;
  }
  P_.resize(np);
  if (!m_.node_classes.empty()) m_.node_classes.resize(np);
  for (auto& tr : T_) {
    for (auto& x : tr) x = remap[x];
  }
  double worst = -1;
  for (const auto& tr : T_) worst = std::max(worst, min_angle_cos(P_[tr[0]], P_[tr[1]], P_[tr[2]]));
  report.min_angle_deg_after = T_.empty() ? 0.0 : std::acos(worst) * 180.0 / kPi;
  report.triangles_after = static_cast<std::int64_t>(nt);
  report.points_after = np;
}

SimplifyReport Simplifier::run(const ProgressCallback& progress) {
  SimplifyReport& rep = report_;
  rep.triangles_before = static_cast<std::int64_t>(T_.size());
  rep.points_before = static_cast<std::int64_t>(P_.size());
  cos_max_normal_ = std::cos(o_.max_normal_change_deg * kPi / 180.0);
  cos_min_angle_ = std::cos(o_.min_angle_deg * kPi / 180.0);
  alive_.assign(T_.size(), 1);
  alive_count_ = static_cast<std::int64_t>(T_.size());
  removed_.assign(P_.size(), 0);
  version_.assign(P_.size(), 0);

  std::int64_t target = 0;
  if (o_.target_triangles > 0) target = o_.target_triangles;
  if (o_.target_ratio > 0) {
    const auto by_ratio = static_cast<std::int64_t>(std::floor(o_.target_ratio * double(T_.size())));
    target = o_.target_triangles > 0 ? std::min(target, by_ratio) : by_ratio;
  }

  rebuild_stars();
  classify();
  if (o_.check_self_intersections) {
    rec_.resize(T_.size());
    for (std::size_t t = 0; t < T_.size(); ++t) {
      const Triangle& tr = T_[t];
      rec_[t] = {{P_[tr[0]], P_[tr[1]], P_[tr[2]]}, tr};
    }
    rebuild_grid();
  }
  const std::int64_t to_remove = std::max<std::int64_t>(1, alive_count_ - target);
  std::int64_t pops = 0;
  while (!heap_.empty() && alive_count_ > target) {
    const HeapEntry e = heap_.pop();
    if (progress && (++pops & 0xFFFF) == 0) {
      progress(std::clamp(double(rep.triangles_before - alive_count_) / double(to_remove), 0.0, 1.0));
    }
    if (removed_[e.a] || removed_[e.b] || pack_versions(version_[e.a], version_[e.b]) != e.versions) {
      continue;
    }
    Placement pl;
    if (!placement(e.a, e.b, pl)) continue;
    const Verdict verdict = check(pl);
    if (verdict == Verdict::kTopology) {
      ++rep.rejected_topology;
      continue;
    }
    if (verdict == Verdict::kGeometry) {
      ++rep.rejected_geometry;
      continue;
    }
    if (verdict == Verdict::kIntersection) {
      ++rep.rejected_geometry;
      ++rep.rejected_intersection;
      continue;
    }
    if (verdict == Verdict::kError) continue;
    apply(pl);
    ++rep.collapses;
    rep.max_collapse_error = std::max(rep.max_collapse_error, pl.error);
  }
  compact(rep);
  if (progress) progress(1.0);
  return rep;
}

}  // namespace

StatusOr<SimplifyReport> simplify_surface(SurfaceMesh& mesh, const SimplifyOptions& options,
                                          const ProgressCallback& progress) {
  if (mesh.labels.size() != mesh.triangles.size()) {
    return InvalidInput("simplify_surface: " + std::to_string(mesh.labels.size()) +
                        " label pairs for " + std::to_string(mesh.triangles.size()) + " triangles");
  }
  if (!mesh.node_classes.empty() && mesh.node_classes.size() != mesh.points.size()) {
    return InvalidInput("simplify_surface: " + std::to_string(mesh.node_classes.size()) +
                        " node classes for " + std::to_string(mesh.points.size()) + " points");
  }
  if (mesh.points.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      mesh.triangles.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return InvalidInput("simplify_surface: mesh too large for 32-bit ids");
  }
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  for (const auto& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      if (t[c] < 0 || t[c] >= np) return InvalidInput("simplify_surface: vertex id out of range");
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return InvalidInput("simplify_surface: triangle with a repeated vertex");
    }
  }
  if (options.target_triangles < 0) return InvalidArgument("target_triangles must be >= 0");
  if (!(options.target_ratio >= 0 && options.target_ratio <= 1)) {
    return InvalidArgument("target_ratio must be in [0, 1]");
  }
  if (!(options.max_error >= 0)) return InvalidArgument("max_error must be >= 0");
  if (!(options.min_angle_deg >= 0 && options.min_angle_deg < 60)) {
    return InvalidArgument("min_angle_deg must be in [0, 60)");
  }
  if (!(options.max_normal_change_deg > 0 && options.max_normal_change_deg <= 180)) {
    return InvalidArgument("max_normal_change_deg must be in (0, 180]");
  }
  if (!(options.feature_weight >= 0)) return InvalidArgument("feature_weight must be >= 0");
  if (!(options.crease_angle_deg >= 0 && options.crease_angle_deg < 180)) {
    return InvalidArgument("crease_angle_deg must be in [0, 180)");
  }
  try {
    Simplifier s(mesh, options);
    return s.run(progress);
  } catch (const std::exception& e) {
    return InternalError(std::string("simplify_surface: ") + e.what());
  }
}

}  // namespace labelmesh::meshing
