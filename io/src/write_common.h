// Internal helpers shared by the mesh writers: a buffered file writer that formats numbers with
// std::to_chars, label naming rules, and the interfaces of a tet mesh. Not installed.
#pragma once

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io::detail {

static_assert(std::endian::native == std::endian::little,
              "the binary writers assume a little-endian host");
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(Triangle) == 3 * sizeof(std::int32_t), "Triangle must be packed");
static_assert(sizeof(Tet) == 4 * sizeof(std::int32_t), "Tet must be packed");

// Writes a file through a 1 MiB buffer. Errors are sticky and reported by close() as
// IoError("<path>: <reason>"); the put functions never fail loudly.
class FileWriter {
 public:
  explicit FileWriter(std::string path);
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  // Opens (truncates) the file in binary mode.
  Status open();

  void put(std::string_view s) {
    if (s.empty()) return;  // an empty array's data() may be null, which memcpy must not get
    if (s.size() > buffer_.size() - used_) flush_buffer();
    if (s.size() > buffer_.size()) {
      write_direct(s.data(), s.size());
      return;
    }
    std::memcpy(buffer_.data() + used_, s.data(), s.size());
    used_ += s.size();
  }
  void put(char c) {
    if (used_ == buffer_.size()) flush_buffer();
    buffer_[used_++] = c;
  }
  // Decimal integer.
  void put_int(std::int64_t v);
  // Shortest decimal that reads back to the same double.
  void put_double(double v);
  // At most `digits` significant digits (general format, e.g. 1.42108547152e-14): for readers
  // with fixed field widths (CalculiX: 20 characters per number).
  void put_double_digits(double v, int digits);
  // Raw bytes (host = little-endian order).
  void put_raw(const void* data, std::size_t n) {
    put(std::string_view(static_cast<const char*>(data), n));
  }
  template <class T>
  void put_le(T v) {
    put_raw(&v, sizeof v);
  }
  template <class T>
  void put_be(T v) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof v);
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    put_raw(bytes, sizeof bytes);
  }

  // Flushes and closes; reports any error that happened since open().
  Status close();
  const std::string& path() const { return path_; }

 private:
  void flush_buffer();
  void write_direct(const char* data, std::size_t n);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  int error_ = 0;  // first errno seen, 0 if none
};

// The name shown for a label: the table's name, "background" for an unnamed 0, else "label_<v>".
std::string display_name(const LabelTable& table, Label label);

// A name usable as file name, XML attribute, Abaqus set name: only [A-Za-z0-9_], starting with a
// letter ("L_" is prefixed otherwise), "label_<v>" when nothing is left.
std::string sanitized_name(const LabelTable& table, Label label);

// sanitized_name for each label, made unique (case-insensitively) by appending "_<value>".
std::map<Label, std::string> unique_sanitized_names(const std::vector<Label>& labels,
                                                    const LabelTable& table);

// Distinct labels of a surface's label pairs (including 0 if present), ascending.
std::vector<Label> labels_of_pairs(const std::vector<LabelPair>& pairs);

// Outward-facing triangle of face `f` (0..3, opposite vertex f) of a positively oriented tet.
Triangle tet_face(const Tet& t, int f);

// The interfaces of a tet mesh: faces shared by tets of two different labels, and boundary faces
// (label vs 0). Interface k has label pair pairs[k] (convention of types.h: smaller non-zero label
// first, background second) and its faces faces[offsets[k] .. offsets[k+1]), each oriented outward
// of pairs[k][0]. Interfaces are in ascending order of label pair; their tag (Gmsh physical
// surface tag, Medit triangle ref, TetGen face marker) is tag_base + k, where tag_base is the
// largest tet label + 1 (or 1 if that would overflow an int32).
struct TetInterfaces {
  std::vector<Label> labels;  // distinct tet labels, ascending
  std::vector<LabelPair> pairs;
  std::vector<std::int64_t> offsets;
  std::vector<Triangle> faces;
  std::int32_t tag_base = 1;
  std::size_t size() const { return pairs.size(); }
  std::int32_t tag(std::size_t k) const { return tag_base + static_cast<std::int32_t>(k); }
};

// Fails with InvalidInput when the mesh is inconsistent (sizes, vertex ids out of range, a label
// <= 0, a face shared by more than two tets).
StatusOr<TetInterfaces> find_tet_interfaces(const TetMesh& tets);

// Checks array sizes and vertex ids of a surface / tet mesh; InvalidInput "<path>: ..." if bad.
Status check_surface(const std::string& path, const SurfaceMesh& mesh);
Status check_tets(const std::string& path, const TetMesh& tets);

// Tet indices grouped by label: order[offsets[i] .. offsets[i+1]) are the tets of labels[i],
// ascending, where labels are the distinct tet labels ascending.
struct TetsByLabel {
  std::vector<Label> labels;
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> order;
};
TetsByLabel group_tets_by_label(const TetMesh& tets);

// What the set-based volume formats (Abaqus, FEBio) start from: the checked mesh's interfaces,
// its tets grouped by label, and unique sanitised names for its labels and the background (0).
struct TetExport {
  TetInterfaces interfaces;
  TetsByLabel groups;
  std::map<Label, std::string> names;
};
StatusOr<TetExport> prepare_tet_export(const std::string& path, const TetMesh& tets,
                                       const LabelTable& table);

// Layout of VTK XML raw appended data: each block is a UInt64 byte count followed by the bytes.
// add() returns the block's offset attribute (from the '_' marker).
class AppendedLayout {
 public:
  std::uint64_t add(std::uint64_t bytes) {
    const std::uint64_t offset = end_;
    end_ += sizeof(std::uint64_t) + bytes;
    return offset;
  }

 private:
  std::uint64_t end_ = 0;
};

// Writes the XML-escaped form of s (&, <, >, ", ').
void put_xml_escaped(FileWriter& w, std::string_view s);

}  // namespace labelmesh::io::detail
