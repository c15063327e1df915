// Buffered writing, label naming and tet-mesh interface extraction shared by the writers.
//
// Interfaces of a tet mesh are found without hashing: every tet face is bucketed by its smallest
// vertex id (counting sort, CSR; in parallel), each bucket is sorted by the two other ids, and equal runs are
// the tets sharing that face. A run of one is a boundary face (label vs background), a run of two
// with different labels an interface face; the face keeps the orientation of the tet whose label
// comes first in the label pair, so it points outward of pairs[k][0].
#include "write_common.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <limits>
#include <map>
#include <set>

#include "labelmesh/core/parallel.h"

namespace labelmesh::io::detail {

FileWriter::FileWriter(std::string path) : path_(std::move(path)), buffer_(1 << 20) {}

FileWriter::~FileWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Status FileWriter::open() {
  errno = 0;
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    return IoError(path_ + ": cannot open for writing: " + std::strerror(errno ? errno : EIO));
  }
  std::setvbuf(file_, nullptr, _IONBF, 0);  // we buffer ourselves
  used_ = 0;
  error_ = 0;
  return Status::Ok();
}

void FileWriter::write_direct(const char* data, std::size_t n) {
  if (file_ == nullptr || error_ != 0 || n == 0) return;
  errno = 0;
  if (std::fwrite(data, 1, n, file_) != n) error_ = errno ? errno : EIO;
}

void FileWriter::flush_buffer() {
  write_direct(buffer_.data(), used_);
  used_ = 0;
}

void FileWriter::put_int(std::int64_t v) {
  if (buffer_.size() - used_ < 24) flush_buffer();
  auto r = std::to_chars(buffer_.data() + used_, buffer_.data() + buffer_.size(), v);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

void FileWriter::put_double(double v) {
  if (buffer_.size() - used_ < 32) flush_buffer();
  auto r = std::to_chars(buffer_.data() + used_, buffer_.data() + buffer_.size(), v);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

void FileWriter::put_double_digits(double v, int digits) {
  if (buffer_.size() - used_ < 40) flush_buffer();
  auto r = std::to_chars(buffer_.data() + used_, buffer_.data() + buffer_.size(), v, std::chars_format::general,
                         digits);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

Status FileWriter::close() {
  if (file_ == nullptr) return IoError(path_ + ": not open");
  flush_buffer();
  errno = 0;
  if (std::fflush(file_) != 0 && error_ == 0) error_ = errno ? errno : EIO;
  if (std::ferror(file_) && error_ == 0) error_ = EIO;
  errno = 0;
  if (std::fclose(file_) != 0 && error_ == 0) error_ = errno ? errno : EIO;
  file_ = nullptr;
  if (error_ != 0) return IoError(path_ + ": write failed: " + std::strerror(error_));
  return Status::Ok();
}

std::string display_name(const LabelTable& table, Label label) {
  auto it = table.find(label);
  if (it != table.end() && !it->second.name.empty()) return it->second.name;
  if (label == 0) return "background";
  return "label_" + std::to_string(label);
}

std::string sanitized_name(const LabelTable& table, Label label) {
  std::string raw = display_name(table, label);
  std::string out;
  out.reserve(raw.size());
  for (unsigned char c : raw) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (ok) {
      out += static_cast<char>(c);
    } else if (!out.empty() && out.back() != '_') {
      out += '_';  // runs of other characters become one '_'
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.empty()) return label == 0 ? "background" : "label_" + std::to_string(label);
  if (!std::isalpha(static_cast<unsigned char>(out[0]))) out = "L_" + out;
  return out;
}

std::map<Label, std::string> unique_sanitized_names(const std::vector<Label>& labels,
                                                    const LabelTable& table) {
  std::map<Label, std::string> names;
  std::set<std::string> used;  // lower case
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (Label l : labels) {
    std::string name = sanitized_name(table, l);
    if (used.count(lower(name)) != 0) name += "_" + std::to_string(l);
    for (int extra = 2; used.count(lower(name)) != 0; ++extra) {
      name = sanitized_name(table, l) + "_" + std::to_string(l) + "_" + std::to_string(extra);
    }
    used.insert(lower(name));
    names[l] = name;
  }
  return names;
}

std::vector<Label> labels_of_pairs(const std::vector<LabelPair>& pairs) {
  std::set<Label> s;
  for (const auto& p : pairs) {
    s.insert(p[0]);
    s.insert(p[1]);
  }
  return {s.begin(), s.end()};
}

Triangle tet_face(const Tet& t, int f) {
  // For a positive tet, (a, b, c) faces d; the outward faces are these.
  switch (f) {
    case 0: return {t[1], t[2], t[3]};
    case 1: return {t[0], t[3], t[2]};
    case 2: return {t[0], t[1], t[3]};
    default: return {t[0], t[2], t[1]};
  }
}

Status check_surface(const std::string& path, const SurfaceMesh& mesh) {
  if (mesh.labels.size() != mesh.triangles.size()) {
    return InvalidInput(path + ": surface has " + std::to_string(mesh.triangles.size()) +
                        " triangles but " + std::to_string(mesh.labels.size()) + " label pairs");
  }
  if (!mesh.node_classes.empty() && mesh.node_classes.size() != mesh.points.size()) {
    return InvalidInput(path + ": surface has " + std::to_string(mesh.points.size()) +
                        " points but " + std::to_string(mesh.node_classes.size()) +
                        " node classes");
  }
  if (mesh.points.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return InvalidInput(path + ": too many points");
  }
  const auto n = static_cast<std::int32_t>(mesh.points.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (std::int32_t v : mesh.triangles[t]) {
      if (v < 0 || v >= n) {
        return InvalidInput(path + ": triangle " + std::to_string(t) + " has vertex id " +
                            std::to_string(v) + " out of range");
      }
    }
  }
  return Status::Ok();
}

Status check_tets(const std::string& path, const TetMesh& tets) {
  if (tets.labels.size() != tets.tets.size()) {
    return InvalidInput(path + ": tet mesh has " + std::to_string(tets.tets.size()) +
                        " tets but " + std::to_string(tets.labels.size()) + " labels");
  }
  if (tets.points.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() - 1) ||
      tets.tets.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 4)) {
    return InvalidInput(path + ": tet mesh too large");
  }
  const auto n = static_cast<std::int32_t>(tets.points.size());
  for (std::size_t t = 0; t < tets.tets.size(); ++t) {
    for (std::int32_t v : tets.tets[t]) {
      if (v < 0 || v >= n) {
        return InvalidInput(path + ": tet " + std::to_string(t) + " has vertex id " +
                            std::to_string(v) + " out of range");
      }
    }
    if (tets.labels[t] <= 0) {
      return InvalidInput(path + ": tet " + std::to_string(t) + " has label " +
                          std::to_string(tets.labels[t]) + " (must be > 0)");
    }
  }
  return Status::Ok();
}

TetsByLabel group_tets_by_label(const TetMesh& tets) {
  TetsByLabel g;
  std::set<Label> distinct(tets.labels.begin(), tets.labels.end());
  g.labels.assign(distinct.begin(), distinct.end());
  std::map<Label, std::size_t> rank;
  for (std::size_t i = 0; i < g.labels.size(); ++i) rank[g.labels[i]] = i;
  std::vector<std::size_t> tet_rank(tets.labels.size());
  g.offsets.assign(g.labels.size() + 1, 0);
  // Labels are usually few and repeated in runs; cache the last lookup.
  Label last = 0;
  std::size_t last_rank = 0;
  for (std::size_t t = 0; t < tets.labels.size(); ++t) {
    if (t == 0 || tets.labels[t] != last) {
      last = tets.labels[t];
      last_rank = rank[last];
    }
    tet_rank[t] = last_rank;
    ++g.offsets[last_rank + 1];
  }
  for (std::size_t i = 0; i < g.labels.size(); ++i) g.offsets[i + 1] += g.offsets[i];
  g.order.resize(tets.labels.size());
  std::vector<std::int64_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (std::size_t t = 0; t < tets.labels.size(); ++t) {
    g.order[static_cast<std::size_t>(fill[tet_rank[t]]++)] = static_cast<std::int32_t>(t);
  }
  return g;
}

StatusOr<TetInterfaces> find_tet_interfaces(const TetMesh& tets) {
  LABELMESH_RETURN_IF_ERROR(check_tets("tet mesh", tets));
  TetInterfaces out;
  {
    std::set<Label> distinct;  // runs of one label are the rule: one insertion per run
    for (std::size_t t = 0; t < tets.labels.size(); ++t)
      if (t == 0 || tets.labels[t] != tets.labels[t - 1]) distinct.insert(tets.labels[t]);
    out.labels.assign(distinct.begin(), distinct.end());
  }
  const std::size_t n_points = tets.points.size();
  const std::size_t n_faces = tets.tets.size() * 4;

  // Bucket faces by their smallest vertex, in parallel (the order inside a bucket is then
  // arbitrary, and the sort below, on a total order, makes it the same for any thread count).
  struct Entry {
    std::int32_t b, c;  // the two larger vertex ids, b < c
    std::int32_t id;    // tet * 4 + face
  };
  auto sorted_key = [&](std::size_t t, int f) {
    Triangle tri = tet_face(tets.tets[t], f);
    std::sort(tri.begin(), tri.end());
    return tri;
  };
  constexpr std::int64_t kChunk = 1 << 15;
  const auto nt = static_cast<std::int64_t>(tets.tets.size());
  std::vector<std::int64_t> start(n_points + 1, 0);
  std::vector<Entry> entries(n_faces);
  {
    std::vector<std::atomic<std::int64_t>> count(n_points);
    core::parallel_for_chunks(0, nt, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t t = b; t < e; ++t)
        for (int f = 0; f < 4; ++f)
          count[static_cast<std::size_t>(sorted_key(static_cast<std::size_t>(t), f)[0])].fetch_add(1, std::memory_order_relaxed);
    });
    for (std::size_t v = 0; v < n_points; ++v) start[v + 1] = start[v] + count[v].load(std::memory_order_relaxed);
    for (std::size_t v = 0; v < n_points; ++v) count[v].store(start[v], std::memory_order_relaxed);
    core::parallel_for_chunks(0, nt, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t t = b; t < e; ++t)
        for (int f = 0; f < 4; ++f) {
          const Triangle k = sorted_key(static_cast<std::size_t>(t), f);
          const std::int64_t at = count[static_cast<std::size_t>(k[0])].fetch_add(1, std::memory_order_relaxed);
          entries[static_cast<std::size_t>(at)] = {k[1], k[2], static_cast<std::int32_t>(t * 4 + f)};
        }
    });
  }

  // Vertex by vertex in parallel chunks, each with its own lists per label pair, appended in
  // chunk order: the faces of a pair come in vertex order, as from one serial pass.
  constexpr std::int64_t kVertexChunk = 1 << 14;
  const auto np = static_cast<std::int64_t>(n_points);
  struct Found {
    std::map<LabelPair, std::vector<Triangle>> by_pair;
    std::string error;
  };
  std::vector<Found> found(static_cast<std::size_t>((np + kVertexChunk - 1) / kVertexChunk));
  core::parallel_for_chunks(0, np, kVertexChunk, 0, [&](std::int64_t v0, std::int64_t v1, std::int64_t chunk) {
    Found& mine = found[static_cast<std::size_t>(chunk)];
    auto& by_pair = mine.by_pair;
    for (std::int64_t v = v0; v < v1; ++v) {
      auto first = entries.begin() + start[static_cast<std::size_t>(v)], last = entries.begin() + start[static_cast<std::size_t>(v) + 1];
      std::sort(first, last, [](const Entry& x, const Entry& y) {
        return x.b != y.b ? x.b < y.b : (x.c != y.c ? x.c < y.c : x.id < y.id);
      });
      for (auto it = first; it != last;) {
        auto run_end = it + 1;
        while (run_end != last && run_end->b == it->b && run_end->c == it->c) ++run_end;
        const auto run = run_end - it;
        if (run > 2) {
          mine.error = "tet mesh: face (" + std::to_string(v) + ", " + std::to_string(it->b) + ", " +
                       std::to_string(it->c) + ") is shared by " + std::to_string(run) + " tets";
          return;
        }
        const std::size_t t0 = static_cast<std::size_t>(it->id / 4);
        const int f0 = it->id % 4;
        const Label l0 = tets.labels[t0];
        if (run == 1) {
          by_pair[{l0, 0}].push_back(tet_face(tets.tets[t0], f0));
        } else {
          const std::size_t t1 = static_cast<std::size_t>((it + 1)->id / 4);
          const int f1 = (it + 1)->id % 4;
          const Label l1 = tets.labels[t1];
          if (l0 < l1) {
            by_pair[{l0, l1}].push_back(tet_face(tets.tets[t0], f0));
          } else if (l1 < l0) {
            by_pair[{l1, l0}].push_back(tet_face(tets.tets[t1], f1));
          }
        }
        it = run_end;
      }
    }
  });
  std::map<LabelPair, std::vector<Triangle>> by_pair;
  for (Found& f : found) {
    if (!f.error.empty()) return InvalidInput(f.error);
    for (auto& [pair, faces] : f.by_pair) {
      auto& all = by_pair[pair];
      all.insert(all.end(), faces.begin(), faces.end());
    }
    f = Found{};
  }

  out.offsets.push_back(0);
  std::size_t total = 0;
  for (const auto& [pair, faces] : by_pair) total += faces.size();
  out.faces.reserve(total);
  for (auto& [pair, faces] : by_pair) {
    out.pairs.push_back(pair);
    out.faces.insert(out.faces.end(), faces.begin(), faces.end());
    out.offsets.push_back(static_cast<std::int64_t>(out.faces.size()));
  }
  const std::int64_t max_label = out.labels.empty() ? 0 : out.labels.back();
  const std::int64_t top = max_label + 1 + static_cast<std::int64_t>(out.pairs.size());
  out.tag_base = top <= std::numeric_limits<std::int32_t>::max()
                     ? static_cast<std::int32_t>(max_label + 1)
                     : 1;
  return out;
}

void put_xml_escaped(FileWriter& w, std::string_view s) {
  for (char c : s) {
    switch (c) {
      case '&': w.put("&amp;"); break;
      case '<': w.put("&lt;"); break;
      case '>': w.put("&gt;"); break;
      case '"': w.put("&quot;"); break;
      case '\'': w.put("&apos;"); break;
      default: w.put(c);
    }
  }
}

StatusOr<TetExport> prepare_tet_export(const std::string& path, const TetMesh& tets,
                                       const LabelTable& table) {
  LABELMESH_RETURN_IF_ERROR(check_tets(path, tets));
  auto found = find_tet_interfaces(tets);
  if (!found.ok()) return InvalidInput(path + ": " + found.status().message());
  TetExport e;
  e.interfaces = std::move(found).value();
  e.groups = group_tets_by_label(tets);
  std::vector<Label> all_labels = e.groups.labels;
  all_labels.insert(all_labels.begin(), 0);
  e.names = unique_sanitized_names(all_labels, table);
  return e;
}

}  // namespace labelmesh::io::detail
