// read_mesh: dispatch by extension, and the helpers shared by the readers.
#include "labelmesh/io/read_mesh.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "read_mesh_common.h"

namespace labelmesh::io {

namespace detail {

StatusOr<std::string> read_whole_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return IoError(path + ": cannot read: is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(path + ": cannot read");
  return ss.str();
}

void Tokens::skip(char comment) {
  for (;;) {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (comment != 0 && pos_ < text_.size() && text_[pos_] == comment) {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      continue;
    }
    return;
  }
}

std::string_view Tokens::next(char comment) {
  skip(comment);
  const std::size_t b = pos_;
  while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  return text_.substr(b, pos_ - b);
}

std::string_view Tokens::peek(char comment) {
  const std::size_t p = pos_;
  const std::int64_t l = line_;
  const auto t = next(comment);
  pos_ = p;
  line_ = l;
  return t;
}

std::string_view Tokens::rest_of_line() {
  while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  const std::size_t b = pos_;
  while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
  return text_.substr(b, pos_ - b);
}

bool Tokens::to_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return true;
  // Fortran-style exponents (1.0D+00) appear in some Medit files.
  std::string t(s);
  std::replace(t.begin(), t.end(), 'D', 'e');
  std::replace(t.begin(), t.end(), 'd', 'e');
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

Status check_mesh(const std::string& path, const MeshFile& m) {
  if (m.has_tets) {
    const auto np = static_cast<std::int64_t>(m.tets.points.size());
    if (m.tets.tets.empty()) return InvalidInput(path + ": no tetrahedra in the file");
    for (std::size_t t = 0; t < m.tets.tets.size(); ++t) {
      for (auto v : m.tets.tets[t]) {
        if (v < 0 || v >= np) {
          return InvalidInput(path + ": tetrahedron " + std::to_string(t + 1) + " refers to point " +
                              std::to_string(v + 1) + " of " + std::to_string(np));
        }
      }
      if (m.tets.labels[t] < 0) {
        return InvalidInput(path + ": tetrahedron " + std::to_string(t + 1) + " has negative label " +
                            std::to_string(m.tets.labels[t]));
      }
    }
  } else {
    const auto np = static_cast<std::int64_t>(m.surface.points.size());
    if (m.surface.triangles.empty()) return InvalidInput(path + ": no triangles in the file");
    for (std::size_t t = 0; t < m.surface.triangles.size(); ++t) {
      for (auto v : m.surface.triangles[t]) {
        if (v < 0 || v >= np) {
          return InvalidInput(path + ": triangle " + std::to_string(t + 1) + " refers to point " +
                              std::to_string(v + 1) + " of " + std::to_string(np));
        }
      }
      if (m.surface.labels[t][0] < 0 || m.surface.labels[t][1] < 0) {
        return InvalidInput(path + ": triangle " + std::to_string(t + 1) + " has a negative label");
      }
    }
  }
  return Status::Ok();
}

}  // namespace detail

StatusOr<MeshFile> read_mesh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".mesh") return read_mesh_medit(path);
  if (ext == ".msh") return read_mesh_msh(path);
  if (ext == ".vtu" || ext == ".vtp") return read_mesh_vtk_xml(path);
  return InvalidInput(path + ": unknown mesh format '" + ext + "' (expected .vtu, .vtp, .msh or .mesh)");
}

}  // namespace labelmesh::io
