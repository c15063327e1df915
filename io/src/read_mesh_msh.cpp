// Gmsh MSH reader, ASCII 4.1 and 2.2 (format: gmsh.info/doc/texinfo, "MSH file format", and its
// "Legacy formats" appendix for 2.2). Read: $MeshFormat, $PhysicalNames (label names),
// $Entities (4.1: physical tags of each volume entity), $Nodes, $Elements; other sections are
// skipped. Tetrahedra (type 4, and type 11 by its corners) become the mesh; their label is the
// first physical tag (4.1: of their entity; 2.2: the element's first tag), or the elementary
// (entity) tag when there is none. Other elements are counted as ignored. Binary MSH is refused.
#include <string>
#include <unordered_map>
#include <vector>

#include "labelmesh/io/read_mesh.h"
#include "read_mesh_common.h"

namespace labelmesh::io {

namespace {

// Nodes per element type (gmsh's numbering), 0 for unknown.
int nodes_of_type(std::int64_t type) {
  switch (type) {
    case 1: return 2;
    case 2: return 3;
    case 3: return 4;
    case 4: return 4;
    case 5: return 8;
    case 6: return 6;
    case 7: return 5;
    case 8: return 3;
    case 9: return 6;
    case 10: return 9;
    case 11: return 10;
    case 12: return 27;
    case 13: return 18;
    case 14: return 14;
    case 15: return 1;
    case 16: return 8;
    case 17: return 20;
    case 18: return 15;
    case 19: return 13;
    case 29: return 20;
    default: return 0;
  }
}

}  // namespace

StatusOr<MeshFile> read_mesh_msh(const std::string& path) {
  LABELMESH_ASSIGN_OR_RETURN(const std::string text, detail::read_whole_file(path));
  detail::Tokens tok(text);
  MeshFile m;
  m.has_tets = true;
  auto bad = [&](const std::string& what) {
    return InvalidInput(path + ": line " + std::to_string(tok.line()) + ": " + what + " (Gmsh MSH)");
  };
  auto read_int = [&](std::int64_t& v) { return detail::Tokens::to_int(tok.next(), v); };
  double version = 0;
  std::unordered_map<std::int64_t, std::int32_t> node_index;
  std::unordered_map<std::int64_t, std::int64_t> volume_physical;  // 4.1: volume entity -> first physical tag
  bool any_physical = false, any_elementary = false;
  bool seen_nodes = false;
  for (;;) {
    const std::string section(tok.next());
    if (section.empty()) break;
    if (section.size() < 2 || section[0] != '$') return bad("expected a $Section, found '" + section + "'");
    const std::string name = section.substr(1);
    const std::string end = "$End" + name;
    if (name == "MeshFormat") {
      if (!detail::Tokens::to_double(tok.next(), version)) return bad("bad version in $MeshFormat");
      std::int64_t file_type = 0, data_size = 0;
      if (!read_int(file_type) || !read_int(data_size)) return bad("bad $MeshFormat");
      if (file_type != 0) return InvalidInput(path + ": binary MSH is not supported; save it as ASCII (gmsh -save -format msh41 or msh22)");
      if (!(version >= 4.1 && version < 4.2) && !(version >= 2.0 && version < 3.0)) {
        return bad("MSH version " + std::to_string(version) + " is not supported (4.1 or 2.2)");
      }
      m.format = version >= 4 ? "msh 4.1" : "msh 2.2";
    } else if (version == 0) {
      return bad("not a Gmsh mesh: it must start with $MeshFormat");
    } else if (name == "PhysicalNames") {
      std::int64_t n = 0;
      if (!read_int(n)) return bad("bad $PhysicalNames count");
      for (std::int64_t i = 0; i < n; ++i) {
        std::int64_t dim = 0, tag = 0;
        if (!read_int(dim) || !read_int(tag)) return bad("bad physical name");
        std::string label_name(tok.rest_of_line());
        if (label_name.size() >= 2 && label_name.front() == '"' && label_name.back() == '"') {
          label_name = label_name.substr(1, label_name.size() - 2);
        }
        if (dim == 3 && tag > 0 && tag <= 2147483647) m.names[static_cast<Label>(tag)].name = label_name;
      }
    } else if (name == "Entities" && version >= 4) {
      std::int64_t counts[4];
      for (auto& c : counts) {
        if (!read_int(c)) return bad("bad $Entities counts");
      }
      for (int dim = 0; dim < 4; ++dim) {
        for (std::int64_t e = 0; e < counts[dim]; ++e) {
          std::int64_t tag = 0, nphys = 0;
          if (!read_int(tag)) return bad("bad entity tag");
          for (int c = 0; c < (dim == 0 ? 3 : 6); ++c) tok.next();
          if (!read_int(nphys)) return bad("bad physical tag count of entity " + std::to_string(tag));
          for (std::int64_t p = 0; p < nphys; ++p) {
            std::int64_t ph = 0;
            if (!read_int(ph)) return bad("bad physical tag of entity " + std::to_string(tag));
            if (p == 0 && dim == 3) volume_physical[tag] = ph;
          }
          if (dim > 0) {
            std::int64_t nb = 0;
            if (!read_int(nb)) return bad("bad bounding entity count of entity " + std::to_string(tag));
            for (std::int64_t b = 0; b < nb; ++b) tok.next();
          }
        }
      }
    } else if (name == "Nodes") {
      seen_nodes = true;
      if (version >= 4) {
        std::int64_t blocks = 0, total = 0, lo = 0, hi = 0;
        if (!read_int(blocks) || !read_int(total) || !read_int(lo) || !read_int(hi)) return bad("bad $Nodes header");
        m.tets.points.reserve(static_cast<std::size_t>(total));
        node_index.reserve(static_cast<std::size_t>(total));
        for (std::int64_t b = 0; b < blocks; ++b) {
          std::int64_t dim = 0, entity = 0, parametric = 0, n = 0;
          if (!read_int(dim) || !read_int(entity) || !read_int(parametric) || !read_int(n)) return bad("bad node block header");
          std::vector<std::int64_t> tags(static_cast<std::size_t>(n));
          for (auto& t : tags) {
            if (!read_int(t)) return bad("bad node tag");
          }
          const int extra = parametric ? static_cast<int>(dim) : 0;
          for (std::int64_t i = 0; i < n; ++i) {
            Vec3 p;
            for (int c = 0; c < 3; ++c) {
              if (!detail::Tokens::to_double(tok.next(), p[c])) return bad("bad node coordinate");
            }
            for (int c = 0; c < extra; ++c) tok.next();
            node_index[tags[static_cast<std::size_t>(i)]] = static_cast<std::int32_t>(m.tets.points.size());
            m.tets.points.push_back(p);
          }
        }
      } else {
        std::int64_t n = 0;
        if (!read_int(n)) return bad("bad $Nodes count");
        for (std::int64_t i = 0; i < n; ++i) {
          std::int64_t tag = 0;
          Vec3 p;
          if (!read_int(tag)) return bad("bad node tag");
          for (int c = 0; c < 3; ++c) {
            if (!detail::Tokens::to_double(tok.next(), p[c])) return bad("bad node coordinate");
          }
          node_index[tag] = static_cast<std::int32_t>(m.tets.points.size());
          m.tets.points.push_back(p);
        }
      }
    } else if (name == "Elements") {
      if (!seen_nodes) return bad("$Elements before $Nodes");
      auto node = [&](std::int64_t tag, std::int32_t& out) {
        auto it = node_index.find(tag);
        if (it == node_index.end()) return false;
        out = it->second;
        return true;
      };
      auto add_tet = [&](const std::int64_t* nodes, std::int64_t label) -> Status {
        Tet t{};
        for (int c = 0; c < 4; ++c) {
          if (!node(nodes[c], t[c])) return bad("element refers to unknown node " + std::to_string(nodes[c]));
        }
        m.tets.tets.push_back(t);
        m.tets.labels.push_back(static_cast<Label>(label));
        return Status::Ok();
      };
      std::int64_t nodes[32];
      if (version >= 4) {
        std::int64_t blocks = 0, total = 0, lo = 0, hi = 0;
        if (!read_int(blocks) || !read_int(total) || !read_int(lo) || !read_int(hi)) return bad("bad $Elements header");
        for (std::int64_t b = 0; b < blocks; ++b) {
          std::int64_t dim = 0, entity = 0, type = 0, n = 0;
          if (!read_int(dim) || !read_int(entity) || !read_int(type) || !read_int(n)) return bad("bad element block header");
          const int nn = nodes_of_type(type);
          if (nn == 0) return bad("unknown element type " + std::to_string(type));
          const bool tet = type == 4 || type == 11;
          std::int64_t label = entity;
          if (auto it = volume_physical.find(entity); it != volume_physical.end()) {
            label = it->second;
            if (tet) any_physical = true;
          } else if (tet) {
            any_elementary = true;
          }
          for (std::int64_t i = 0; i < n; ++i) {
            std::int64_t tag = 0;
            if (!read_int(tag)) return bad("bad element tag");
            for (int c = 0; c < nn; ++c) {
              if (!read_int(nodes[c])) return bad("bad node of element " + std::to_string(tag));
            }
            if (tet) {
              LABELMESH_RETURN_IF_ERROR(add_tet(nodes, label));
            } else {
              ++m.ignored_cells;
            }
          }
        }
      } else {
        std::int64_t n = 0;
        if (!read_int(n)) return bad("bad $Elements count");
        for (std::int64_t i = 0; i < n; ++i) {
          std::int64_t tag = 0, type = 0, ntags = 0;
          if (!read_int(tag) || !read_int(type) || !read_int(ntags)) return bad("bad element");
          const int nn = nodes_of_type(type);
          if (nn == 0) return bad("unknown element type " + std::to_string(type));
          std::int64_t physical = 0, elementary = 0;
          for (std::int64_t t = 0; t < ntags; ++t) {
            std::int64_t v = 0;
            if (!read_int(v)) return bad("bad tag of element " + std::to_string(tag));
            if (t == 0) physical = v;
            if (t == 1) elementary = v;
          }
          for (int c = 0; c < nn; ++c) {
            if (!read_int(nodes[c])) return bad("bad node of element " + std::to_string(tag));
          }
          if (type == 4 || type == 11) {
            if (physical != 0) {
              any_physical = true;
            } else {
              any_elementary = true;
            }
            LABELMESH_RETURN_IF_ERROR(add_tet(nodes, physical != 0 ? physical : elementary));
          } else {
            ++m.ignored_cells;
          }
        }
      }
    } else {
      // A section we do not need: skip to its end marker.
      for (;;) {
        const auto t = tok.next();
        if (t.empty()) return bad("file ends inside $" + name);
        if (t == end) break;
      }
      continue;
    }
    const auto t = tok.next();
    if (t != end) return bad("expected " + end + ", found '" + std::string(t) + "'");
  }
  if (version == 0) return InvalidInput(path + ": not a Gmsh mesh (no $MeshFormat)");
  m.label_source = any_physical && !any_elementary ? "physical tags"
                   : any_physical                  ? "physical tags (elementary tags where none)"
                                                   : "elementary tags (no physical tags)";
  LABELMESH_RETURN_IF_ERROR(detail::check_mesh(path, m));
  return m;
}

}  // namespace labelmesh::io
