// Abaqus .inp writer: *NODE, then one *ELEMENT block of C3D4 per label whose ELSET is the
// label's sanitised name (element id = tet index + 1), then one *NSET per interface named
// "<a>__<b>" listing its nodes.
// Field limits of the readers (Abaqus and CalculiX, which reads its numbers in fields of at
// most 20 characters and rejects longer ones): coordinates with 12 significant digits (at most
// 19 characters, e.g. -1.23456789012e-100; relative error 5e-13, far below any mesh tolerance);
// set names at most 80 characters (longer ones are cut and made unique with the label values);
// 8 node ids per NSET line, so that lines stay under CalculiX's 132 characters (Abaqus allows 16
// per line and 256 characters).
#include <algorithm>
#include <string>

#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

namespace {

constexpr int kDigits = 12;
constexpr std::size_t kMaxName = 80;
constexpr std::size_t kIdsPerLine = 8;

// `name` cut to kMaxName characters, with "_<suffix>" kept at the end when cut.
std::string limit_name(const std::string& name, const std::string& suffix) {
  if (name.size() <= kMaxName) return name;
  const std::string tail = "_" + suffix;
  return name.substr(0, kMaxName - tail.size()) + tail;
}

}  // namespace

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
    w.put_double_digits(p[0], kDigits);
    w.put(", ");
    w.put_double_digits(p[1], kDigits);
    w.put(", ");
    w.put_double_digits(p[2], kDigits);
    w.put('\n');
  }
  for (std::size_t i = 0; i < groups.labels.size(); ++i) {
    w.put("*ELEMENT, TYPE=C3D4, ELSET=");
    w.put(limit_name(names.at(groups.labels[i]), std::to_string(groups.labels[i])));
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
    w.put(limit_name(names.at(ifs.pairs[k][0]) + "__" + names.at(ifs.pairs[k][1]),
                     std::to_string(ifs.pairs[k][0]) + "_" + std::to_string(ifs.pairs[k][1])));
    w.put('\n');
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      w.put_int(nodes[i] + 1);
      w.put((i % kIdsPerLine == kIdsPerLine - 1 || i + 1 == nodes.size()) ? "\n" : ", ");
    }
  }
  return w.close();
}

}  // namespace labelmesh::io
