// TetGen .node/.ele/.face writer (TetGen 1.5 file formats, 1-based): .node without attributes or
// markers, .ele with one region attribute (the label), .face with the interface triangles and a
// boundary marker each (the interface tag T_k, see write_tets.h).
#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_tets_tetgen(const std::string& base_path, const TetMesh& tets, const LabelTable&) {
  const std::string node_path = base_path + ".node";
  const std::string ele_path = base_path + ".ele";
  const std::string face_path = base_path + ".face";
  LABELMESH_RETURN_IF_ERROR(detail::check_tets(ele_path, tets));
  auto found = detail::find_tet_interfaces(tets);
  if (!found.ok()) return InvalidInput(face_path + ": " + found.status().message());
  const detail::TetInterfaces& ifs = *found;
  {
    detail::FileWriter w(node_path);
    LABELMESH_RETURN_IF_ERROR(w.open());
    w.put("# labelmesh: <point #> <x> <y> <z>\n");
    w.put_int(static_cast<std::int64_t>(tets.points.size()));
    w.put(" 3 0 0\n");
    for (std::size_t v = 0; v < tets.points.size(); ++v) {
      const Vec3& p = tets.points[v];
      w.put_int(static_cast<std::int64_t>(v) + 1);
      for (double x : p) {
        w.put(' ');
        w.put_double(x);
      }
      w.put('\n');
    }
    LABELMESH_RETURN_IF_ERROR(w.close());
  }
  {
    detail::FileWriter w(ele_path);
    LABELMESH_RETURN_IF_ERROR(w.open());
    w.put("# labelmesh: <tet #> <n1> <n2> <n3> <n4> <region = label>\n");
    w.put_int(static_cast<std::int64_t>(tets.tets.size()));
    w.put(" 4 1\n");
    for (std::size_t t = 0; t < tets.tets.size(); ++t) {
      w.put_int(static_cast<std::int64_t>(t) + 1);
      for (std::int32_t v : tets.tets[t]) {
        w.put(' ');
        w.put_int(v + 1);
      }
      w.put(' ');
      w.put_int(tets.labels[t]);
      w.put('\n');
    }
    LABELMESH_RETURN_IF_ERROR(w.close());
  }
  {
    detail::FileWriter w(face_path);
    LABELMESH_RETURN_IF_ERROR(w.open());
    w.put("# labelmesh: <face #> <n1> <n2> <n3> <marker = interface tag>\n");
    w.put_int(static_cast<std::int64_t>(ifs.faces.size()));
    w.put(" 1\n");
    std::int64_t id = 0;
    for (std::size_t k = 0; k < ifs.size(); ++k) {
      for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
        w.put_int(++id);
        for (std::int32_t v : ifs.faces[static_cast<std::size_t>(j)]) {
          w.put(' ');
          w.put_int(v + 1);
        }
        w.put(' ');
        w.put_int(ifs.tag(k));
        w.put('\n');
      }
    }
    LABELMESH_RETURN_IF_ERROR(w.close());
  }
  return Status::Ok();
}

}  // namespace labelmesh::io
