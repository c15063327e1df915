// The simplifier's spatial index of triangle boxes (see the class comment). Header-only: its
// queries sit in the collapse loop's innermost path.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "geometry.h"

namespace labelmesh::meshing::simplify_detail {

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

}  // namespace labelmesh::meshing::simplify_detail
