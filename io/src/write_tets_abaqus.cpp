// Abaqus .inp writer: *NODE, then one *ELEMENT block of C3D4 per label whose ELSET is the
// label's sanitised name (element id = tet index + 1), then one *NSET per interface named
// "<a>__<b>" listing its nodes (16 per line, the Abaqus maximum).
#include <algorithm>

#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_tets_abaqus(const std::string& path, const TetMesh& tets, const LabelTable& table) {
  auto prepared = detail::prepare_tet_export(path, tets, table);
  if (!prepared.ok()) return prepared.status();
  const detail::TetInterfaces& ifs = prepared->interfaces;
  const detail::TetsByLabel& groups = prepared->groups;
  const auto& names = prepared->names;

  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("*HEADING\nlabelmesh tetrahedral mesh\n** one ELSET per label, one NSET per interface\n"
        "*NODE\n");
  for (std::size_t v = 0; v < tets.points.size(); ++v) {
    const Vec3& p = tets.points[v];
    w.put_int(static_cast<std::int64_t>(v) + 1);
    w.put(", ");
    w.put_double(p[0]);
    w.put(", ");
    w.put_double(p[1]);
    w.put(", ");
    w.put_double(p[2]);
    w.put('\n');
  }
  for (std::size_t i = 0; i < groups.labels.size(); ++i) {
    w.put("*ELEMENT, TYPE=C3D4, ELSET=");
    w.put(names.at(groups.labels[i]));
    w.put('\n');
    for (auto j = groups.offsets[i]; j < groups.offsets[i + 1]; ++j) {
      const auto t = static_cast<std::size_t>(groups.order[static_cast<std::size_t>(j)]);
      w.put_int(static_cast<std::int64_t>(t) + 1);
      for (std::int32_t v : tets.tets[t]) {
        w.put(", ");
        w.put_int(v + 1);
      }
      w.put('\n');
    }
  }
  std::vector<std::int32_t> nodes;
  for (std::size_t k = 0; k < ifs.size(); ++k) {
    nodes.clear();
    for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
      const Triangle& f = ifs.faces[static_cast<std::size_t>(j)];
      nodes.insert(nodes.end(), f.begin(), f.end());
    }
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    w.put("*NSET, NSET=");
    w.put(names.at(ifs.pairs[k][0]));
    w.put("__");
    w.put(names.at(ifs.pairs[k][1]));
    w.put('\n');
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      w.put_int(nodes[i] + 1);
      w.put((i % 16 == 15 || i + 1 == nodes.size()) ? "\n" : ", ");
    }
  }
  return w.close();
}

}  // namespace labelmesh::io
