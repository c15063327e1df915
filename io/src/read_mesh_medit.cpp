// Medit .mesh ASCII reader (format: ISC-Inria "MEDIT: an interactive mesh visualization
// software", appendix, and libMeshb's keyword table). Sections are a keyword, a count and that
// many fixed-size records; the sections we need are Vertices (x y z ref) and Tetrahedra
// (a b c d ref, 1-based); Triangles are counted as ignored cells; other known sections are
// skipped by their record size. Binary .meshb is not read.
#include <map>
#include <string>

#include "labelmesh/io/read_mesh.h"
#include "read_mesh_common.h"

namespace labelmesh::io {

namespace {

// Tokens per record of the sections we skip (3D meshes).
const std::map<std::string, int>& record_sizes() {
  static const std::map<std::string, int> sizes = {
      {"Edges", 3}, {"Triangles", 4}, {"Quadrilaterals", 5}, {"Hexahedra", 9}, {"Prisms", 7}, {"Pyramids", 6},
      {"Corners", 1}, {"RequiredVertices", 1}, {"Ridges", 1}, {"RequiredEdges", 1}, {"RequiredTriangles", 1},
      {"RequiredQuadrilaterals", 1}, {"Normals", 3}, {"Tangents", 3}, {"NormalAtVertices", 2},
      {"TangentAtVertices", 2}, {"NormalAtTriangleVertices", 3}, {"TangentAtEdges", 3},
      {"Tetrahedra", 5}, {"Vertices", 4}, {"TetrahedraP2", 11}, {"TrianglesP2", 7}, {"EdgesP2", 4},
      {"RequiredTetrahedra", 1}, {"Crack", 2}};
  return sizes;
}

}  // namespace

StatusOr<MeshFile> read_mesh_medit(const std::string& path) {
  LABELMESH_ASSIGN_OR_RETURN(const std::string text, detail::read_whole_file(path));
  detail::Tokens tok(text);
  MeshFile m;
  m.format = "medit";
  m.has_tets = true;
  m.label_source = "tetrahedron reference numbers";
  auto bad = [&](const std::string& what) {
    return InvalidInput(path + ": line " + std::to_string(tok.line()) + ": " + what + " (Medit .mesh)");
  };
  int dimension = 3;
  bool seen_version = false, seen_vertices = false;
  for (;;) {
    const std::string key(tok.next('#'));
    if (key.empty()) break;
    if (key == "End") break;
    if (key == "MeshVersionFormatted") {
      std::int64_t v = 0;
      if (!detail::Tokens::to_int(tok.next('#'), v)) return bad("MeshVersionFormatted without a number");
      seen_version = true;
      continue;
    }
    if (!seen_version) return bad("not a Medit mesh: it must start with MeshVersionFormatted");
    if (key == "Dimension") {
      std::int64_t d = 0;
      if (!detail::Tokens::to_int(tok.next('#'), d) || (d != 2 && d != 3)) return bad("Dimension must be 2 or 3");
      dimension = static_cast<int>(d);
      if (dimension != 3) return bad("a 2D mesh cannot be compared with a 3D segmentation");
      continue;
    }
    auto it = record_sizes().find(key);
    if (it == record_sizes().end()) return bad("unknown section '" + key + "'");
    std::int64_t n = 0;
    if (!detail::Tokens::to_int(tok.next('#'), n) || n < 0) return bad(key + " without a count");
    if (key == "Vertices") {
      seen_vertices = true;
      m.tets.points.resize(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) {
        Vec3& p = m.tets.points[static_cast<std::size_t>(i)];
        for (int c = 0; c < 3; ++c) {
          if (!detail::Tokens::to_double(tok.next('#'), p[c])) return bad("vertex " + std::to_string(i + 1) + ": bad coordinate");
        }
        tok.next('#');  // reference
      }
    } else if (key == "Tetrahedra") {
      m.tets.tets.reserve(static_cast<std::size_t>(n));
      m.tets.labels.reserve(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) {
        Tet t{};
        for (int c = 0; c < 4; ++c) {
          std::int64_t v = 0;
          if (!detail::Tokens::to_int(tok.next('#'), v)) return bad("tetrahedron " + std::to_string(i + 1) + ": bad vertex id");
          t[c] = static_cast<std::int32_t>(v - 1);
        }
        std::int64_t ref = 0;
        if (!detail::Tokens::to_int(tok.next('#'), ref)) return bad("tetrahedron " + std::to_string(i + 1) + ": bad reference");
        m.tets.tets.push_back(t);
        m.tets.labels.push_back(static_cast<Label>(ref));
      }
    } else {
      if (key != "Corners" && key.rfind("Required", 0) != 0 && key != "Ridges" && key.find("Normal") == std::string::npos && key.find("Tangent") == std::string::npos) {
        m.ignored_cells += n;
      }
      for (std::int64_t i = 0; i < n * it->second; ++i) {
        if (tok.next('#').empty()) return bad(key + ": file ends inside the section");
      }
    }
  }
  if (!seen_version) return InvalidInput(path + ": not a Medit mesh (no MeshVersionFormatted)");
  if (!seen_vertices) return InvalidInput(path + ": no Vertices section (Medit .mesh)");
  LABELMESH_RETURN_IF_ERROR(detail::check_mesh(path, m));
  return m;
}

}  // namespace labelmesh::io
