// FEBio 3.0 .feb writer (FEBio User's Manual 3.0, "Mesh Section" / "MeshDomains Section").
// Nodes, one Elements block of tet4 per label (ids 1..n in label order; FEBio wants them
// sequential), one Surface of tri3 per interface, and one SolidDomain per label bound to a
// placeholder neo-Hookean material of the same name so the file loads; the user replaces the
// material parameters.
#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_tets_febio(const std::string& path, const TetMesh& tets, const LabelTable& table) {
  auto prepared = detail::prepare_tet_export(path, tets, table);
  if (!prepared.ok()) return prepared.status();
  const detail::TetInterfaces& ifs = prepared->interfaces;
  const detail::TetsByLabel& groups = prepared->groups;
  const auto& names = prepared->names;

  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<febio_spec version=\"3.0\">\n"
        "  <Module type=\"solid\"/>\n  <Material>\n"
        "    <!-- placeholder materials, one per label: replace the parameters -->\n");
  for (std::size_t i = 0; i < groups.labels.size(); ++i) {
    const Label l = groups.labels[i];
    w.put("    <material id=\"");
    w.put_int(static_cast<std::int64_t>(i + 1));
    w.put("\" name=\"");
    w.put(names.at(l));
    w.put("\" type=\"neo-Hookean\">\n      <!-- label ");
    w.put_int(l);
    w.put(": ");
    std::string shown = detail::display_name(table, l);
    for (auto pos = shown.find("--"); pos != std::string::npos; pos = shown.find("--")) shown[pos] = '_';
    detail::put_xml_escaped(w, shown);
    w.put(" -->\n      <density>1</density>\n      <E>1</E>\n      <v>0.3</v>\n    </material>\n");
  }
  w.put("  </Material>\n  <Mesh>\n    <Nodes name=\"nodes\">\n");
  for (std::size_t v = 0; v < tets.points.size(); ++v) {
    const Vec3& p = tets.points[v];
    w.put("      <node id=\"");
    w.put_int(static_cast<std::int64_t>(v) + 1);
    w.put("\">");
    w.put_double(p[0]);
    w.put(',');
    w.put_double(p[1]);
    w.put(',');
    w.put_double(p[2]);
    w.put("</node>\n");
  }
  w.put("    </Nodes>\n");
  std::int64_t id = 0;
  for (std::size_t i = 0; i < groups.labels.size(); ++i) {
    w.put("    <Elements type=\"tet4\" name=\"");
    w.put(names.at(groups.labels[i]));
    w.put("\">\n");
    for (auto j = groups.offsets[i]; j < groups.offsets[i + 1]; ++j) {
      const Tet& t = tets.tets[static_cast<std::size_t>(groups.order[static_cast<std::size_t>(j)])];
      w.put("      <elem id=\"");
      w.put_int(++id);
      w.put("\">");
      w.put_int(t[0] + 1);
      w.put(',');
      w.put_int(t[1] + 1);
      w.put(',');
      w.put_int(t[2] + 1);
      w.put(',');
      w.put_int(t[3] + 1);
      w.put("</elem>\n");
    }
    w.put("    </Elements>\n");
  }
  for (std::size_t k = 0; k < ifs.size(); ++k) {
    w.put("    <Surface name=\"");
    w.put(names.at(ifs.pairs[k][0]));
    w.put("__");
    w.put(names.at(ifs.pairs[k][1]));
    w.put("\">\n");
    std::int64_t fid = 0;
    for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
      const Triangle& f = ifs.faces[static_cast<std::size_t>(j)];
      w.put("      <tri3 id=\"");
      w.put_int(++fid);
      w.put("\">");
      w.put_int(f[0] + 1);
      w.put(',');
      w.put_int(f[1] + 1);
      w.put(',');
      w.put_int(f[2] + 1);
      w.put("</tri3>\n");
    }
    w.put("    </Surface>\n");
  }
  w.put("  </Mesh>\n  <MeshDomains>\n");
  for (Label l : groups.labels) {
    w.put("    <SolidDomain name=\"");
    w.put(names.at(l));
    w.put("\" mat=\"");
    w.put(names.at(l));
    w.put("\"/>\n");
  }
  w.put("  </MeshDomains>\n</febio_spec>\n");
  return w.close();
}

}  // namespace labelmesh::io
