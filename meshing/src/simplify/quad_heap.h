// The collapse queue: a 4-ary min-heap of 16-byte entries with lazy invalidation by per-vertex
// version counters.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace labelmesh::meshing::simplify_detail {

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

}  // namespace labelmesh::meshing::simplify_detail
