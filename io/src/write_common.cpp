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
#include "labelmesh/core/tet_faces.h"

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

Triangle tet_face(const Tet& t, int f) { return core::outward_tet_face(t, f); }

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
  // The matched faces come in ascending order of their vertex triple, so the faces of a pair
  // come in that order too. Runs of one pair are the rule: the last list is kept at hand.
  std::map<LabelPair, std::vector<Triangle>> by_pair;
  LabelPair last_pair{-1, -1};
  std::vector<Triangle>* last_list = nullptr;
  auto add = [&](const LabelPair& pair, const Triangle& face) {
    if (pair != last_pair) {
      last_pair = pair;
      last_list = &by_pair[pair];
    }
    last_list->push_back(face);
  };
  std::string error;
  core::for_each_tet_face(
      tets.tets, tets.points.size(), nullptr,
      [&](const core::TetFace* first, const core::TetFace* last) {
        if (!error.empty()) return;
        const auto run = last - first;
        if (run > 2) {
          error = "tet mesh: face (" + std::to_string(first->key[0]) + ", " + std::to_string(first->key[1]) + ", " +
                  std::to_string(first->key[2]) + ") is shared by " + std::to_string(run) + " tets";
          return;
        }
        const Label l0 = tets.labels[static_cast<std::size_t>(first->tet)];
        if (run == 1) {
          add({l0, 0}, tet_face(tets.tets[static_cast<std::size_t>(first->tet)], first->face));
          return;
        }
        const Label l1 = tets.labels[static_cast<std::size_t>(first[1].tet)];
        if (l0 < l1) {
          add({l0, l1}, tet_face(tets.tets[static_cast<std::size_t>(first->tet)], first->face));
        } else if (l1 < l0) {
          add({l1, l0}, tet_face(tets.tets[static_cast<std::size_t>(first[1].tet)], first[1].face));
        }
      });
  if (!error.empty()) return InvalidInput(error);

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
