// Binary little-endian PLY writer for the labelled surface: vertices (x y z as double, plus
// node_class as uchar when classified), faces as a uchar-counted int list followed by the two
// labels of the triangle's label pair (label0 behind, label1 in front).
#include "labelmesh/io/write_surface.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_surface_ply(const std::string& path, const SurfaceMesh& mesh, const LabelTable&) {
  LABELMESH_RETURN_IF_ERROR(detail::check_surface(path, mesh));
  const bool classes = !mesh.node_classes.empty();
  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("ply\nformat binary_little_endian 1.0\n"
        "comment labelmesh labelled surface; label0 = label behind the face, label1 = in front\n"
        "element vertex ");
  w.put_int(static_cast<std::int64_t>(mesh.points.size()));
  w.put("\nproperty double x\nproperty double y\nproperty double z\n");
  if (classes) w.put("property uchar node_class\n");
  w.put("element face ");
  w.put_int(static_cast<std::int64_t>(mesh.triangles.size()));
  w.put("\nproperty list uchar int vertex_indices\nproperty int label0\nproperty int label1\n"
        "end_header\n");
  if (classes) {
    for (std::size_t v = 0; v < mesh.points.size(); ++v) {
      w.put_raw(mesh.points[v].data(), sizeof(Vec3));
      w.put_le(static_cast<std::uint8_t>(mesh.node_classes[v]));
    }
  } else {
    w.put_raw(mesh.points.data(), mesh.points.size() * sizeof(Vec3));
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    char record[1 + 5 * sizeof(std::int32_t)];
    record[0] = 3;
    std::memcpy(record + 1, mesh.triangles[t].data(), 3 * sizeof(std::int32_t));
    std::memcpy(record + 1 + 3 * sizeof(std::int32_t), mesh.labels[t].data(),
                2 * sizeof(std::int32_t));
    w.put_raw(record, sizeof record);
  }
  return w.close();
}

}  // namespace labelmesh::io
