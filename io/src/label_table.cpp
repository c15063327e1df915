// Label description tables (ITK-SNAP, 3D Slicer, FreeSurfer), parsed line by line.
//
// Detection: comment ('#') and blank lines are skipped; a first data line starting with
// "LabelValue," is a Slicer CSV table; otherwise the format is decided per line: a line holding a
// double quote is an ITK-SNAP entry (IDX R G B A VIS MSH "NAME"), anything else is
// `index name R G B [A]` (Slicer .ctbl/.txt and FreeSurfer LUT share this layout).
#include "labelmesh/io/label_table.h"

#include <charconv>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace labelmesh::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool to_int(const std::string& s, long long& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

bool to_double(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream is(s);
  std::vector<std::string> out;
  for (std::string t; is >> t;) out.push_back(t);
  return out;
}

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : s) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

// Parses one entry; returns an empty string on success, else the problem.
using Entry = std::pair<Label, LabelInfo>;

std::string parse_index(const std::string& tok, Label& out) {
  long long v = 0;
  if (!to_int(tok, v)) return "label index '" + tok + "' is not an integer";
  if (v < 0 || v > std::numeric_limits<Label>::max())
    return "label index " + tok + " is outside 0..2^31-1";
  out = static_cast<Label>(v);
  return "";
}

std::string parse_rgb255(const std::string* toks, std::array<double, 3>& color) {
  for (int c = 0; c < 3; ++c) {
    long long v = 0;
    if (!to_int(toks[c], v)) return "colour component '" + toks[c] + "' is not an integer";
    if (v < 0 || v > 255) return "colour component " + toks[c] + " is outside 0..255";
    color[c] = static_cast<double>(v) / 255.0;
  }
  return "";
}

std::string parse_itksnap(const std::string& line, Entry& e) {
  const auto q1 = line.find('"');
  const auto q2 = line.find('"', q1 + 1);
  if (q2 == std::string::npos) return "unterminated quoted label name";
  if (!trim(line.substr(q2 + 1)).empty()) return "text after the quoted label name";
  const auto t = split_ws(line.substr(0, q1));
  if (t.size() != 7)
    return "expected IDX R G B A VIS MSH \"LABEL\" (7 numbers before the name), found " +
           std::to_string(t.size());
  if (auto err = parse_index(t[0], e.first); !err.empty()) return err;
  if (auto err = parse_rgb255(&t[1], e.second.color); !err.empty()) return err;
  double alpha = 0;
  if (!to_double(t[4], alpha) || alpha < 0 || alpha > 1)
    return "opacity '" + t[4] + "' is not a number in 0..1";
  for (int k = 5; k < 7; ++k)
    if (t[k] != "0" && t[k] != "1") return "visibility flag '" + t[k] + "' is not 0 or 1";
  e.second.name = line.substr(q1 + 1, q2 - q1 - 1);
  return "";
}

std::string parse_index_name_rgba(const std::string& line, Entry& e) {
  const auto t = split_ws(line);
  if (t.size() < 5) return "expected 'index name R G B [A]'";
  if (auto err = parse_index(t[0], e.first); !err.empty()) return err;
  // The last four tokens are R G B A when they are all integers and a name remains; else R G B.
  auto all_int = [&](std::size_t from, std::size_t n) {
    long long v;
    for (std::size_t k = from; k < from + n; ++k)
      if (!to_int(t[k], v)) return false;
    return true;
  };
  std::size_t ncolor = (t.size() >= 6 && all_int(t.size() - 4, 4)) ? 4 : 3;
  const std::size_t first_color = t.size() - ncolor;
  if (auto err = parse_rgb255(&t[first_color], e.second.color); !err.empty()) return err;
  if (ncolor == 4) {
    long long a = 0;
    to_int(t.back(), a);
    if (a < 0 || a > 255) return "alpha " + t.back() + " is outside 0..255";
  }
  std::string name;
  for (std::size_t k = 1; k < first_color; ++k) name += (k > 1 ? " " : "") + t[k];
  e.second.name = name;
  return "";
}

std::string parse_csv_row(const std::vector<std::string>& header, const std::string& line,
                          Entry& e) {
  const auto f = split_csv(line);
  if (f.size() != header.size())
    return "expected " + std::to_string(header.size()) + " comma-separated fields, found " +
           std::to_string(f.size());
  std::string rgb[3];
  bool have_value = false;
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == "LabelValue") {
      if (auto err = parse_index(f[k], e.first); !err.empty()) return err;
      have_value = true;
    } else if (header[k] == "Name") {
      e.second.name = f[k];
    } else if (header[k] == "Color_R") {
      rgb[0] = f[k];
    } else if (header[k] == "Color_G") {
      rgb[1] = f[k];
    } else if (header[k] == "Color_B") {
      rgb[2] = f[k];
    }
  }
  if (!have_value) return "no LabelValue";
  if (!rgb[0].empty() && !rgb[1].empty() && !rgb[2].empty())
    if (auto err = parse_rgb255(rgb, e.second.color); !err.empty()) return err;
  return "";
}

}  // namespace

StatusOr<LabelTable> read_label_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) return IoError(path + ": cannot open label table for reading");
  LabelTable table;
  std::vector<std::string> csv_header;
  bool first_data = true;
  std::string raw;
  for (int line_no = 1; std::getline(in, raw); ++line_no) {
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (first_data) {
      first_data = false;
      if (line.rfind("LabelValue,", 0) == 0) {
        csv_header = split_csv(line);
        continue;
      }
    }
    Entry e;
    std::string err;
    if (!csv_header.empty()) {
      err = parse_csv_row(csv_header, line, e);
    } else if (line.find('"') != std::string::npos) {
      err = parse_itksnap(line, e);
    } else {
      err = parse_index_name_rgba(line, e);
    }
    if (!err.empty()) return InvalidInput(where + err);
    if (table.count(e.first))
      return InvalidInput(where + "label " + std::to_string(e.first) + " listed twice");
    table.emplace(e.first, std::move(e.second));
  }
  if (in.bad()) return IoError(path + ": read error");
  if (table.empty()) return InvalidInput(path + ": no label entries found");
  return table;
}

}  // namespace labelmesh::io
