// VTK XML reader for .vtu (tets) and .vtp (labelled triangle surfaces) (format: "VTK File
// Formats", XML section, vtk.org). Written by hand: ITK bundles expat but not VTK's XML readers,
// and a VTK dependency in io/ would be far heavier than these few tags. The XML part (everything
// before <AppendedData>) is scanned for the tags we need: VTKFile (type, byte_order,
// header_type, compressor), Piece (counts), the sections Points / Cells / Polys / CellData, and
// their DataArray elements (type, Name, NumberOfComponents, format, offset). Array data may be:
//   ascii             numbers in the element text;
//   binary            base64 in the element text: a header (one UInt32/UInt64 byte count, or for
//                     vtkZLibDataCompressor [blocks, block size, last block size, compressed
//                     sizes...]) then the data; VTK encodes header and data as separate base64
//                     streams, which decoding group by group (4 characters at a time, padding
//                     honoured per group) handles as well as one stream;
//   appended          at `offset` in <AppendedData>, raw or base64, with the same header.
// Big-endian files are byte-swapped. LZ4 and LZMA compression are refused with a clear error.
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "labelmesh/io/read_mesh.h"
#include "read_mesh_common.h"

namespace labelmesh::io {

namespace {

struct Attributes {
  std::map<std::string, std::string> values;
  std::string get(const std::string& k, const std::string& fallback = "") const {
    auto it = values.find(k);
    return it == values.end() ? fallback : it->second;
  }
};

// Parses name="value" pairs of a tag's text (between the name and '>').
Attributes parse_attributes(std::string_view s) {
  Attributes a;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == '/')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != '=' && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::string key(s.substr(b, i - b));
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size() || s[i] != '=') break;
    ++i;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) break;
    const char q = s[i++];
    const std::size_t vb = i;
    while (i < s.size() && s[i] != q) ++i;
    a.values[key] = std::string(s.substr(vb, i - vb));
    ++i;
  }
  return a;
}

struct DataArray {
  std::string section;  // Points, Cells, Polys, Verts, Lines, Strips, CellData, PointData, ...
  Attributes attr;
  std::string_view text;  // element content (inline formats), child elements removed
  std::shared_ptr<std::string> storage;  // holds `text` when child elements had to be cut out
};

// The element's own text: VTK puts <InformationKey> children (with <Value> numbers of their
// own) inside a DataArray, which are not array data.
void set_text(DataArray& a, std::string_view content) {
  if (content.find('<') == std::string_view::npos) {
    a.text = content;
    return;
  }
  auto own = std::make_shared<std::string>();
  int depth = 0;
  for (std::size_t i = 0; i < content.size();) {
    if (content[i] == '<') {
      const std::size_t close = content.find('>', i);
      if (close == std::string_view::npos) break;
      const std::string_view tag = content.substr(i + 1, close - i - 1);
      if (!tag.empty() && tag[0] == '/') {
        --depth;
      } else if (tag.empty() || tag.back() != '/') {
        ++depth;
      }
      own->push_back(' ');
      i = close + 1;
      continue;
    }
    if (depth == 0) own->push_back(content[i]);
    ++i;
  }
  a.storage = own;
  a.text = *own;
}

int type_size(const std::string& t) {
  if (t == "Int8" || t == "UInt8" || t == "Char" || t == "UChar") return 1;
  if (t == "Int16" || t == "UInt16") return 2;
  if (t == "Int32" || t == "UInt32" || t == "Float32") return 4;
  if (t == "Int64" || t == "UInt64" || t == "Float64") return 8;
  return 0;
}

bool is_integer_type(const std::string& t) { return t.find("Int") != std::string::npos || t == "Char" || t == "UChar"; }

int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Decodes base64 group by group until a character that is neither base64 nor white space.
std::vector<unsigned char> base64_decode(std::string_view s) {
  std::vector<unsigned char> out;
  out.reserve(s.size() / 4 * 3);
  int group[4];
  int n = 0, pads = 0;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    int v;
    if (c == '=') {
      v = 0;
      ++pads;
    } else {
      v = base64_value(c);
      if (v < 0) break;
    }
    group[n++] = v;
    if (n == 4) {
      const unsigned bits = (static_cast<unsigned>(group[0]) << 18) | (static_cast<unsigned>(group[1]) << 12) |
                            (static_cast<unsigned>(group[2]) << 6) | static_cast<unsigned>(group[3]);
      out.push_back(static_cast<unsigned char>(bits >> 16));
      if (pads < 2) out.push_back(static_cast<unsigned char>(bits >> 8));
      if (pads < 1) out.push_back(static_cast<unsigned char>(bits));
      n = 0;
      pads = 0;
    }
  }
  return out;
}

class Reader {
 public:
  Reader(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  StatusOr<MeshFile> read() {
    const std::size_t appended = text_.find("<AppendedData");
    const std::string_view xml = std::string_view(text_).substr(0, appended);
    LABELMESH_RETURN_IF_ERROR(scan(xml));
    if (appended != std::string::npos) {
      const std::size_t close = text_.find('>', appended);
      const std::size_t underscore = close == std::string::npos ? close : text_.find('_', close);
      if (underscore == std::string::npos) return bad("<AppendedData> without its '_' marker");
      appended_encoding_ = parse_attributes(std::string_view(text_).substr(appended + 13, close - appended - 13)).get("encoding", "raw");
      appended_start_ = underscore + 1;
    }
    if (type_ == "UnstructuredGrid") return read_tets();
    if (type_ == "PolyData") return read_surface();
    return bad("VTK file type '" + type_ + "' is not a tet mesh (UnstructuredGrid) or surface (PolyData)");
  }

 private:
  Status bad(const std::string& what) const { return InvalidInput(path_ + ": " + what + " (VTK XML)"); }

  Status scan(std::string_view xml) {
    std::vector<std::string> stack;
    int pieces = 0;
    std::size_t i = 0;
    while ((i = xml.find('<', i)) != std::string_view::npos) {
      if (xml.compare(i, 4, "<!--") == 0) {
        const auto e = xml.find("-->", i);
        if (e == std::string_view::npos) return bad("unterminated comment");
        i = e + 3;
        continue;
      }
      if (i + 1 < xml.size() && (xml[i + 1] == '?' || xml[i + 1] == '!')) {
        i = xml.find('>', i);
        if (i == std::string_view::npos) break;
        continue;
      }
      const std::size_t close = xml.find('>', i);
      if (close == std::string_view::npos) return bad("unterminated tag");
      std::string_view tag = xml.substr(i + 1, close - i - 1);
      i = close + 1;
      if (!tag.empty() && tag[0] == '/') {
        if (!stack.empty()) stack.pop_back();
        continue;
      }
      const bool self_closing = !tag.empty() && tag.back() == '/';
      std::size_t name_end = 0;
      while (name_end < tag.size() && !std::isspace(static_cast<unsigned char>(tag[name_end])) && tag[name_end] != '/') ++name_end;
      const std::string name(tag.substr(0, name_end));
      const Attributes attr = parse_attributes(tag.substr(name_end));
      if (name == "VTKFile") {
        type_ = attr.get("type");
        big_endian_ = attr.get("byte_order", "LittleEndian") == "BigEndian";
        const std::string ht = attr.get("header_type", "UInt32");
        if (ht != "UInt32" && ht != "UInt64") return bad("unknown header_type '" + ht + "'");
        header_size_ = ht == "UInt64" ? 8 : 4;
        const std::string c = attr.get("compressor");
        if (!c.empty() && c != "vtkZLibDataCompressor") {
          return bad("compressor '" + c + "' is not supported (only vtkZLibDataCompressor; save with zlib or none)");
        }
        zlib_ = !c.empty();
        seen_file_ = true;
      } else if (name == "Piece") {
        if (++pieces > 1) return bad("files with several pieces are not supported");
        piece_ = attr;
      } else if (name == "DataArray") {
        DataArray a;
        a.section = stack.empty() ? "" : stack.back();
        a.attr = attr;
        if (!self_closing) {
          const std::size_t end = xml.find("</DataArray>", i);
          if (end == std::string_view::npos) return bad("DataArray '" + attr.get("Name") + "' is not closed");
          set_text(a, xml.substr(i, end - i));
          i = end + 12;
        }
        arrays_.push_back(a);
        continue;
      }
      if (!self_closing) stack.push_back(name);
    }
    if (!seen_file_) return bad("not a VTK XML file (no <VTKFile> element)");
    return Status::Ok();
  }

  std::uint64_t read_uint(const unsigned char* p, int size) const {
    std::uint64_t v = 0;
    for (int b = 0; b < size; ++b) {
      const int idx = big_endian_ ? b : size - 1 - b;
      v = (v << 8) | p[idx];
    }
    return v;
  }

  // The raw (uncompressed) bytes of a binary array, from its header onwards in `b`.
  Status unpack(const unsigned char* b, std::size_t size, const std::string& name, std::vector<unsigned char>& out) const {
    const int h = header_size_;
    if (!zlib_) {
      if (size < static_cast<std::size_t>(h)) return bad("array '" + name + "': truncated header");
      const std::uint64_t n = read_uint(b, h);
      if (n > size - h) return bad("array '" + name + "': " + std::to_string(n) + " bytes announced, " + std::to_string(size - h) + " present");
      out.assign(b + h, b + h + n);
      return Status::Ok();
    }
    if (size < static_cast<std::size_t>(3 * h)) return bad("array '" + name + "': truncated compression header");
    const std::uint64_t blocks = read_uint(b, h), block = read_uint(b + h, h), last = read_uint(b + 2 * h, h);
    if (blocks > (size / h) || block > (1u << 30) || last > block) return bad("array '" + name + "': bad compression header");
    std::size_t pos = static_cast<std::size_t>((3 + blocks) * h);
    if (pos > size) return bad("array '" + name + "': truncated compression header");
    out.clear();
    for (std::uint64_t k = 0; k < blocks; ++k) {
      const std::uint64_t csize = read_uint(b + (3 + k) * h, h);
      const std::uint64_t usize = (k + 1 == blocks && last != 0) ? last : block;
      if (csize > size - pos) return bad("array '" + name + "': compressed block " + std::to_string(k) + " is truncated");
      const std::size_t at = out.size();
      out.resize(at + usize);
      uLongf dest = static_cast<uLongf>(usize);
      if (uncompress(out.data() + at, &dest, b + pos, static_cast<uLong>(csize)) != Z_OK || dest != usize) {
        return bad("array '" + name + "': zlib data is corrupt");
      }
      pos += csize;
    }
    return Status::Ok();
  }

  // Values of an array as doubles (exact for integers below 2^53).
  Status values(const DataArray& a, std::vector<double>& out) const {
    const std::string name = a.attr.get("Name", a.section);
    const std::string type = a.attr.get("type");
    const int ts = type_size(type);
    if (ts == 0) return bad("array '" + name + "': unknown type '" + type + "'");
    const std::string format = a.attr.get("format", "ascii");
    out.clear();
    if (format == "ascii") {
      detail::Tokens tok(a.text);
      for (auto t = tok.next(); !t.empty(); t = tok.next()) {
        double v = 0;
        if (!detail::Tokens::to_double(t, v)) return bad("array '" + name + "': bad number '" + std::string(t) + "'");
        out.push_back(v);
      }
      return Status::Ok();
    }
    std::vector<unsigned char> raw;
    if (format == "binary") {
      const auto bytes = base64_decode(a.text);
      LABELMESH_RETURN_IF_ERROR(unpack(bytes.data(), bytes.size(), name, raw));
    } else if (format == "appended") {
      if (appended_start_ == std::string::npos) return bad("array '" + name + "' is appended but there is no <AppendedData>");
      std::int64_t offset = -1;
      if (!detail::Tokens::to_int(a.attr.get("offset"), offset) || offset < 0) return bad("array '" + name + "': bad offset");
      const std::size_t at = appended_start_ + static_cast<std::size_t>(offset);
      if (at > text_.size()) return bad("array '" + name + "': offset beyond the end of the file");
      const auto* base = reinterpret_cast<const unsigned char*>(text_.data());
      if (appended_encoding_ == "base64") {
        const auto bytes = base64_decode(std::string_view(text_).substr(at));
        LABELMESH_RETURN_IF_ERROR(unpack(bytes.data(), bytes.size(), name, raw));
      } else if (appended_encoding_ == "raw") {
        LABELMESH_RETURN_IF_ERROR(unpack(base + at, text_.size() - at, name, raw));
      } else {
        return bad("unknown AppendedData encoding '" + appended_encoding_ + "'");
      }
    } else {
      return bad("array '" + name + "': unknown format '" + format + "'");
    }
    if (raw.size() % static_cast<std::size_t>(ts) != 0) return bad("array '" + name + "': size is not a multiple of its type");
    const std::size_t n = raw.size() / static_cast<std::size_t>(ts);
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      unsigned char v[8];
      std::memcpy(v, raw.data() + i * ts, static_cast<std::size_t>(ts));
      if (big_endian_) std::reverse(v, v + ts);
      auto get = [&](auto x) {
        std::memcpy(&x, v, sizeof x);
        return static_cast<double>(x);
      };
      if (type == "Float32") out[i] = get(float{});
      else if (type == "Float64") out[i] = get(double{});
      else if (type == "Int8" || type == "Char") out[i] = get(std::int8_t{});
      else if (type == "UInt8" || type == "UChar") out[i] = get(std::uint8_t{});
      else if (type == "Int16") out[i] = get(std::int16_t{});
      else if (type == "UInt16") out[i] = get(std::uint16_t{});
      else if (type == "Int32") out[i] = get(std::int32_t{});
      else if (type == "UInt32") out[i] = get(std::uint32_t{});
      else if (type == "Int64") out[i] = get(std::int64_t{});
      else out[i] = get(std::uint64_t{});
    }
    return Status::Ok();
  }

  const DataArray* find(const std::string& section, const std::string& name) const {
    for (const auto& a : arrays_) {
      if (a.section == section && (name.empty() || a.attr.get("Name") == name)) return &a;
    }
    return nullptr;
  }

  std::int64_t piece_count(const char* key) const {
    std::int64_t n = 0;
    detail::Tokens::to_int(piece_.get(key, "0"), n);
    return n;
  }

  Status read_points(std::vector<Vec3>& points) const {
    const DataArray* a = find("Points", "");
    if (!a) return bad("no Points array");
    std::vector<double> v;
    LABELMESH_RETURN_IF_ERROR(values(*a, v));
    const std::string nc = a->attr.get("NumberOfComponents", "1");
    if (nc != "3") return bad("Points must have 3 components");
    const std::int64_t np = piece_count("NumberOfPoints");
    if (static_cast<std::int64_t>(v.size()) != 3 * np) {
      return bad("Points holds " + std::to_string(v.size() / 3) + " points, the piece announces " + std::to_string(np));
    }
    points.resize(static_cast<std::size_t>(np));
    for (std::int64_t i = 0; i < np; ++i) points[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return Status::Ok();
  }

  // Cell connectivity as [begin, end) ranges into conn.
  Status read_cells(const std::string& section, std::int64_t cells, std::vector<double>& conn,
                    std::vector<std::int64_t>& begin) const {
    const DataArray* c = find(section, "connectivity");
    const DataArray* o = find(section, "offsets");
    if (!c || !o) return bad(section + " without connectivity and offsets arrays");
    std::vector<double> off;
    LABELMESH_RETURN_IF_ERROR(values(*c, conn));
    LABELMESH_RETURN_IF_ERROR(values(*o, off));
    begin.assign(1, 0);
    // Offsets are the end of each cell (VTK XML); accept a leading 0 as well.
    std::size_t first = (off.size() == static_cast<std::size_t>(cells) + 1 && !off.empty() && off[0] == 0) ? 1 : 0;
    if (off.size() - first != static_cast<std::size_t>(cells)) {
      return bad(section + ": " + std::to_string(off.size()) + " offsets for " + std::to_string(cells) + " cells");
    }
    for (std::size_t i = first; i < off.size(); ++i) {
      const auto e = static_cast<std::int64_t>(off[i]);
      if (e < begin.back() || e > static_cast<std::int64_t>(conn.size())) return bad(section + ": offsets out of order or beyond the connectivity");
      begin.push_back(e);
    }
    return Status::Ok();
  }

  StatusOr<MeshFile> read_tets() const {
    MeshFile m;
    m.format = "vtu";
    m.has_tets = true;
    LABELMESH_RETURN_IF_ERROR(read_points(m.tets.points));
    const std::int64_t nc = piece_count("NumberOfCells");
    std::vector<double> conn, types;
    std::vector<std::int64_t> begin;
    LABELMESH_RETURN_IF_ERROR(read_cells("Cells", nc, conn, begin));
    const DataArray* t = find("Cells", "types");
    if (!t) return bad("Cells without a types array");
    LABELMESH_RETURN_IF_ERROR(values(*t, types));
    if (static_cast<std::int64_t>(types.size()) != nc) return bad("types holds " + std::to_string(types.size()) + " entries for " + std::to_string(nc) + " cells");
    const DataArray* label = find("CellData", "material");
    if (!label) {
      for (const auto& a : arrays_) {
        if (a.section == "CellData" && is_integer_type(a.attr.get("type")) && a.attr.get("NumberOfComponents", "1") == "1") {
          label = &a;
          break;
        }
      }
    }
    if (!label) return bad("no label array: expected cell data 'material' or a one-component integer cell array");
    m.label_source = "cell data '" + label->attr.get("Name") + "'";
    std::vector<double> labels;
    LABELMESH_RETURN_IF_ERROR(values(*label, labels));
    if (static_cast<std::int64_t>(labels.size()) != nc) return bad("cell data '" + label->attr.get("Name") + "' has " + std::to_string(labels.size()) + " values for " + std::to_string(nc) + " cells");
    for (std::int64_t c = 0; c < nc; ++c) {
      const int type = static_cast<int>(types[c]);
      const std::int64_t n = begin[c + 1] - begin[c];
      if ((type == 10 && n == 4) || (type == 24 && n == 10)) {
        Tet tet{};
        for (int k = 0; k < 4; ++k) tet[k] = static_cast<std::int32_t>(conn[static_cast<std::size_t>(begin[c] + k)]);
        m.tets.tets.push_back(tet);
        m.tets.labels.push_back(static_cast<Label>(labels[c]));
      } else {
        ++m.ignored_cells;
      }
    }
    LABELMESH_RETURN_IF_ERROR(detail::check_mesh(path_, m));
    return m;
  }

  StatusOr<MeshFile> read_surface() const {
    MeshFile m;
    m.format = "vtp";
    m.has_tets = false;
    LABELMESH_RETURN_IF_ERROR(read_points(m.surface.points));
    const std::int64_t np = piece_count("NumberOfPolys");
    const std::int64_t before = piece_count("NumberOfVerts") + piece_count("NumberOfLines");
    const std::int64_t total = before + np + piece_count("NumberOfStrips");
    std::vector<double> conn;
    std::vector<std::int64_t> begin;
    LABELMESH_RETURN_IF_ERROR(read_cells("Polys", np, conn, begin));
    const DataArray* label = find("CellData", "labels");
    if (!label || label->attr.get("NumberOfComponents", "1") != "2") {
      return bad("no 2-component cell data 'labels' (the label pair of each triangle, as labelmesh writes it)");
    }
    m.label_source = "cell data 'labels' (label pairs)";
    std::vector<double> labels;
    LABELMESH_RETURN_IF_ERROR(values(*label, labels));
    if (static_cast<std::int64_t>(labels.size()) != 2 * total) return bad("cell data 'labels' does not match the number of cells");
    m.ignored_cells = total - np;
    for (std::int64_t c = 0; c < np; ++c) {
      const std::int64_t n = begin[c + 1] - begin[c];
      const LabelPair lp{static_cast<Label>(labels[2 * (before + c)]), static_cast<Label>(labels[2 * (before + c) + 1])};
      if (n < 3) {
        ++m.ignored_cells;
        continue;
      }
      auto id = [&](std::int64_t k) { return static_cast<std::int32_t>(conn[static_cast<std::size_t>(begin[c] + k)]); };
      for (std::int64_t k = 1; k + 1 < n; ++k) {  // fan
        m.surface.triangles.push_back({id(0), id(k), id(k + 1)});
        m.surface.labels.push_back(lp);
      }
    }
    LABELMESH_RETURN_IF_ERROR(detail::check_mesh(path_, m));
    return m;
  }

  std::string path_;
  std::string text_;
  std::string type_;
  bool seen_file_ = false, big_endian_ = false, zlib_ = false;
  int header_size_ = 4;
  Attributes piece_;
  std::vector<DataArray> arrays_;
  std::size_t appended_start_ = std::string::npos;
  std::string appended_encoding_ = "raw";
};

}  // namespace

StatusOr<MeshFile> read_mesh_vtk_xml(const std::string& path) {
  LABELMESH_ASSIGN_OR_RETURN(std::string text, detail::read_whole_file(path));
  Reader r(path, std::move(text));
  return r.read();
}

}  // namespace labelmesh::io
