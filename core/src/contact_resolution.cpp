// Diagonal-only contacts and their resolution (see contact_resolution.h).
//
// A contact is one of two voxel configurations, both entirely inside the image:
// - a square: the 2x2 voxels of one axis plane, lower corner c, whose diagonal voxels share a
//   label the other two do not have (an edge contact; the extraction freezes the edge);
// - a block: the 2x2x2 voxels at lower corner c in which some label's voxels are not
//   face-connected (a corner contact, or an edge contact seen from the block), or whose surface
//   falls apart into fans meeting at the centre (regions touching at a corner).
// They are keyed by 4 * (voxel index of c) + type (0, 1, 2: a square normal to x, y, z; 3: a
// block), so scan order is key order. A voxel lies in 12 squares and 8 blocks; a change of one
// voxel changes only those 20, so its effect on the count is measured there.
#include "labelmesh/core/contact_resolution.h"

#include <algorithm>
#include <iterator>
#include <string>
#include <tuple>
#include <unordered_map>

#include "labelmesh/core/parallel.h"
#include "face_connectivity.h"

namespace labelmesh::core {

namespace {

inline bool square_is_contact(Label r0, Label r1, Label r2, Label r3) {
  return (r0 == r2 && r1 != r0 && r3 != r0) || (r1 == r3 && r0 != r1 && r2 != r1);
}

// b[bit], bit = dx + 2 dy + 4 dz.
inline bool block_is_contact(const Label b[8]) {
  bool uniform = true;
  for (int i = 1; i < 8; ++i) uniform = uniform && b[i] == b[0];
  if (uniform) return false;
  int done = 0;
  for (int i = 0; i < 8; ++i) {
    if (done & (1 << i)) continue;
    int mask = 0;
    for (int j = i; j < 8; ++j) mask |= (b[j] == b[i]) << j;
    if (!detail::face_connectivity().connected[mask]) return true;
    done |= mask;
  }
  // Regions of different labels touching only at the block's centre: the surface there falls
  // apart into fans that meet in one point (the extraction freezes it; smoothing rounds both
  // sides into a cusp). The 12 inner faces between different labels are joined when they lie in
  // the same half-square (one of the 6 axis half-lines from the centre); more than one group of
  // them is such a pinch.
  int parent[12];
  for (int f = 0; f < 12; ++f) parent[f] = f;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  int present = 0, groups = 0;
  int first_in_half[6];
  for (int& h : first_in_half) h = -1;
  for (int a = 0; a < 3; ++a) {
    for (int q = 0; q < 4; ++q) {  // the 4 faces normal to axis a: voxel pairs differing in bit a
      const int u = (a + 1) % 3, w = (a + 2) % 3;
      const int lo = ((q & 1) << u) | (((q >> 1) & 1) << w), hi = lo | (1 << a);
      if (b[lo] == b[hi]) continue;
      const int f = 4 * a + q;
      present |= 1 << f;
      ++groups;
      for (const int half : {2 * u + (q & 1), 2 * w + ((q >> 1) & 1)}) {
        if (first_in_half[half] < 0) {
          first_in_half[half] = f;
        } else if (find(first_in_half[half]) != find(f)) {
          parent[find(f)] = find(first_in_half[half]);
          --groups;
        }
      }
    }
  }
  return present != 0 && groups > 1;
}

class Contacts {
 public:
  explicit Contacts(const LabelVolume& v) : v_(v), nx_(v.dims[0]), ny_(v.dims[1]), nz_(v.dims[2]) {
    stride_ = {1, nx_, nx_ * ny_};
  }

  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + nx_ * (j + ny_ * k); }
  std::array<std::int64_t, 3> coords(std::int64_t idx) const {
    return {idx % nx_, (idx / nx_) % ny_, idx / (nx_ * ny_)};
  }
  bool inside(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx_ && j < ny_ && k < nz_;
  }
  Label at(std::int64_t idx) const { return v_.labels[static_cast<std::size_t>(idx)]; }

  // Is the configuration of `type` at lower corner c a contact? False when it reaches outside.
  bool is_contact(const std::array<std::int64_t, 3>& c, int type) const {
    const std::int64_t dims[3] = {nx_, ny_, nz_};
    if (type < 3) {
      const int u = (type + 1) % 3, w = (type + 2) % 3;
      if (c[type] < 0 || c[type] >= dims[type] || c[u] < 0 || c[w] < 0 || c[u] + 1 >= dims[u] ||
          c[w] + 1 >= dims[w]) {
        return false;
      }
      const std::int64_t base = index(c[0], c[1], c[2]);
      return square_is_contact(at(base), at(base + stride_[u]), at(base + stride_[u] + stride_[w]),
                               at(base + stride_[w]));
    }
    for (int a = 0; a < 3; ++a) {
      if (c[a] < 0 || c[a] + 1 >= dims[a]) return false;
    }
    const std::int64_t base = index(c[0], c[1], c[2]);
    Label b[8];
    for (int bit = 0; bit < 8; ++bit) {
      b[bit] = at(base + (bit & 1) * stride_[0] + ((bit >> 1) & 1) * stride_[1] + ((bit >> 2) & 1) * stride_[2]);
    }
    return block_is_contact(b);
  }

  // Calls f(corner, type) for the 20 configurations holding voxel p.
  template <class F>
  void around(const std::array<std::int64_t, 3>& p, F&& f) const {
    for (int type = 0; type < 3; ++type) {
      const int u = (type + 1) % 3, w = (type + 2) % 3;
      for (int du = 0; du < 2; ++du)
        for (int dw = 0; dw < 2; ++dw) {
          std::array<std::int64_t, 3> c = p;
          c[u] -= du;
          c[w] -= dw;
          f(c, type);
        }
    }
    for (int bit = 0; bit < 8; ++bit) {
      const std::array<std::int64_t, 3> c{p[0] - (bit & 1), p[1] - ((bit >> 1) & 1), p[2] - ((bit >> 2) & 1)};
      f(c, 3);
    }
  }

  int contacts_around(const std::array<std::int64_t, 3>& p) const {
    int n = 0;
    around(p, [&](const std::array<std::int64_t, 3>& c, int type) { n += is_contact(c, type); });
    return n;
  }

  // Labels of the six face neighbours of p (background outside the image).
  void neighbour_labels(const std::array<std::int64_t, 3>& p, Label out[6]) const {
    int n = 0;
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; s += 2) {
        std::array<std::int64_t, 3> q = p;
        q[a] += s;
        out[n++] = inside(q[0], q[1], q[2]) ? at(index(q[0], q[1], q[2])) : 0;
      }
    }
  }

  // Keys (4 * index + type) of every contact, in key order.
  std::vector<std::int64_t> scan(int threads) const {
    const std::int64_t slices = nz_;
    std::vector<std::vector<std::int64_t>> per(static_cast<std::size_t>(slices));
    parallel_for_chunks(0, slices, 1, threads, [&](std::int64_t k0, std::int64_t k1, std::int64_t) {
      for (std::int64_t k = k0; k < k1; ++k) {
        auto& out = per[static_cast<std::size_t>(k)];
        for (std::int64_t j = 0; j < ny_; ++j) {
          for (std::int64_t i = 0; i < nx_; ++i) {
            const std::int64_t idx = index(i, j, k);
            // A square or block whose voxels all equal the corner's is no contact; most are.
            const Label l = at(idx);
            const bool xi = i + 1 < nx_, yj = j + 1 < ny_, zk = k + 1 < nz_;
            bool uniform = (!xi || at(idx + 1) == l) && (!yj || at(idx + nx_) == l) &&
                           (!zk || at(idx + stride_[2]) == l);
            if (uniform && xi && yj) uniform = at(idx + 1 + nx_) == l;
            if (uniform && xi && zk) uniform = at(idx + 1 + stride_[2]) == l;
            if (uniform && yj && zk) uniform = at(idx + nx_ + stride_[2]) == l;
            if (uniform && xi && yj && zk) uniform = at(idx + 1 + nx_ + stride_[2]) == l;
            if (uniform) continue;
            for (int type = 0; type < 4; ++type) {
              if (is_contact({i, j, k}, type)) out.push_back(4 * idx + type);
            }
          }
        }
      }
    });
    std::vector<std::int64_t> keys;
    std::size_t total = 0;
    for (const auto& p : per) total += p.size();
    keys.reserve(total);
    for (const auto& p : per) keys.insert(keys.end(), p.begin(), p.end());
    return keys;
  }

  std::int64_t key(const std::array<std::int64_t, 3>& c, int type) const { return 4 * index(c[0], c[1], c[2]) + type; }

  // The voxels of the configuration with `key` (4 or 8).
  int voxels(std::int64_t key, std::array<std::int64_t, 3> out[8]) const {
    const std::array<std::int64_t, 3> c = coords(key / 4);
    const int type = static_cast<int>(key % 4);
    if (type < 3) {
      const int u = (type + 1) % 3, w = (type + 2) % 3;
      const int d[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int q = 0; q < 4; ++q) {
        out[q] = c;
        out[q][u] += d[q][0];
        out[q][w] += d[q][1];
      }
      return 4;
    }
    for (int bit = 0; bit < 8; ++bit) out[bit] = {c[0] + (bit & 1), c[1] + ((bit >> 1) & 1), c[2] + ((bit >> 2) & 1)};
    return 8;
  }

  const LabelVolume& v_;  // read only; resolve_contacts writes the same volume
  std::int64_t nx_, ny_, nz_;
  std::array<std::int64_t, 3> stride_;
};

}  // namespace

std::int64_t count_contacts(const LabelVolume& volume, int threads) {
  if (volume.labels.size() != volume.voxel_count()) return -1;
  const Contacts c(volume);
  return static_cast<std::int64_t>(c.scan(threads).size());
}

StatusOr<ContactResolutionReport> resolve_contacts(LabelVolume& volume, const ContactResolutionOptions& options) {
  if (volume.labels.size() != volume.voxel_count()) {
    return InvalidInput("resolve_contacts: label buffer size does not match the dimensions");
  }
  if (options.max_changes < 0) return InvalidArgument("resolve_contacts: max_changes must be >= 0");
  ContactResolutionReport report;
  Contacts c(volume);
  std::vector<std::int64_t> queue = c.scan(options.threads);
  report.contacts_before = static_cast<std::int64_t>(queue.size());
  if (queue.empty()) return report;
  std::unordered_map<Label, std::int64_t> count;
  for (Label l : volume.labels) ++count[l];
  std::int64_t contacts = report.contacts_before;

  for (std::size_t head = 0; head < queue.size(); ++head) {
    if (options.max_changes > 0 && static_cast<std::int64_t>(report.changes.size()) >= options.max_changes) break;
    const std::int64_t key = queue[head];
    const std::array<std::int64_t, 3> corner = c.coords(key / 4);
    if (!c.is_contact(corner, static_cast<int>(key % 4))) continue;  // resolved by an earlier change
    std::array<std::int64_t, 3> vox[8];
    const int n = c.voxels(key, vox);
    // Best change: (contacts delta, balance, faces delta, voxel index, label), lexicographically
    // smallest. balance is how much further the two labels' net voxel changes move from zero.
    struct Best {
      int delta = 0, faces = 0;
      std::int64_t balance = 0, idx = -1;
      Label to = 0;
    } best;
    auto net = [&](Label l) {
      const auto it = report.voxel_change.find(l);
      return it == report.voxel_change.end() ? std::int64_t{0} : it->second;
    };
    for (int q = 0; q < n; ++q) {
      const std::array<std::int64_t, 3>& p = vox[q];
      const std::int64_t idx = c.index(p[0], p[1], p[2]);
      const Label from = c.at(idx);
      if (count[from] <= 1) continue;  // a label keeps its last voxel
      Label nb[6];
      c.neighbour_labels(p, nb);
      int faces_from = 0;
      for (Label l : nb) faces_from += l != from;
      // A voxel with no face neighbour of its own label is a whole face-connected component:
      // changing it would delete that structure (the agreement would count it lost).
      if (options.keep_lone_voxels && faces_from == 6) continue;
      const int before = c.contacts_around(p);
      for (int s = 0; s < 6; ++s) {
        const Label to = nb[s];
        if (to == from) continue;
        bool seen = false;
        for (int t = 0; t < s; ++t) seen = seen || nb[t] == to;
        if (seen) continue;
        volume.labels[static_cast<std::size_t>(idx)] = to;
        const int delta = c.contacts_around(p) - before;
        volume.labels[static_cast<std::size_t>(idx)] = from;
        if (delta >= 0) continue;
        int faces = -faces_from;
        for (Label l : nb) faces += l != to;
        const std::int64_t nf = net(from), nt = net(to);
        const std::int64_t balance = std::abs(nf - 1) - std::abs(nf) + std::abs(nt + 1) - std::abs(nt);
        const auto key = std::make_tuple(delta, balance, faces, idx, to);
        if (best.idx < 0 || key < std::make_tuple(best.delta, best.balance, best.faces, best.idx, best.to)) {
          best = {delta, faces, balance, idx, to};
        }
      }
    }
    if (best.idx < 0) continue;  // no single voxel removes this contact without adding as many
    const std::array<std::int64_t, 3> p = c.coords(best.idx);
    const Label from = c.at(best.idx);
    volume.labels[static_cast<std::size_t>(best.idx)] = best.to;
    --count[from];
    ++count[best.to];
    contacts += best.delta;
    report.changes.push_back({p, from, best.to});
    --report.voxel_change[from];
    ++report.voxel_change[best.to];
    // Contacts the change made (the removed ones are skipped when reached).
    c.around(p, [&](const std::array<std::int64_t, 3>& corner2, int type) {
      if (c.is_contact(corner2, type)) queue.push_back(c.key(corner2, type));
    });
  }
  for (auto it = report.voxel_change.begin(); it != report.voxel_change.end();) {
    it = it->second == 0 ? report.voxel_change.erase(it) : std::next(it);
  }
  report.contacts_after = contacts;
  return report;
}

}  // namespace labelmesh::core
