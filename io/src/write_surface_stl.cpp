// Per-label binary STL files: for each non-zero label, its boundary triangles (those where it is
// labels[0], as they are, and those where it is labels[1], flipped), so every file is the closed,
// outward-oriented boundary of one region. Each file is staged in the caller's OutputSet under
// "labels/<name>.stl"; the set commits or discards them with the rest of the run.
#include <cmath>
#include <map>

#include "labelmesh/io/write_surface.h"
#include "write_common.h"

namespace labelmesh::io {

namespace {

Status write_one_stl(const std::string& path, const SurfaceMesh& mesh,
                     const std::vector<std::int32_t>& tris, Label label, const std::string& name) {
  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  // 80-byte header; must not start with "solid" (readers would take it for ASCII STL).
  std::string header = "labelmesh binary STL, label " + std::to_string(label) + " " + name;
  header.resize(80, ' ');
  w.put(header);
  w.put_le(static_cast<std::uint32_t>(tris.size()));
  for (std::int32_t st : tris) {
    const bool flip = st < 0;
    const Triangle& tri = mesh.triangles[static_cast<std::size_t>(flip ? -st - 1 : st)];
    const Vec3& a = mesh.points[static_cast<std::size_t>(tri[0])];
    const Vec3& b = mesh.points[static_cast<std::size_t>(flip ? tri[2] : tri[1])];
    const Vec3& c = mesh.points[static_cast<std::size_t>(flip ? tri[1] : tri[2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) {
      for (double& x : n) x /= len;
    }
    float record[12] = {static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2]),
                        static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2]),
                        static_cast<float>(b[0]), static_cast<float>(b[1]), static_cast<float>(b[2]),
                        static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
    w.put_raw(record, sizeof record);
    w.put_le<std::uint16_t>(0);
  }
  return w.close();
}

}  // namespace

StatusOr<std::vector<std::string>> write_label_stls(OutputSet& outputs, const SurfaceMesh& mesh,
                                                    const LabelTable& table) {
  LABELMESH_RETURN_IF_ERROR(detail::check_surface(outputs.dir(), mesh));
  // Per label, its triangles: t as is, or -t-1 when flipped.
  std::map<Label, std::vector<std::int32_t>> per_label;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const LabelPair& p = mesh.labels[t];
    if (p[0] == p[1]) continue;  // not an interface; belongs to no region boundary
    const auto ti = static_cast<std::int32_t>(t);
    if (p[0] != 0) per_label[p[0]].push_back(ti);
    if (p[1] != 0) per_label[p[1]].push_back(-ti - 1);
  }
  std::vector<Label> labels;
  for (const auto& [l, tris] : per_label) labels.push_back(l);
  const auto names = detail::unique_sanitized_names(labels, table);
  std::vector<std::string> written;
  for (const auto& [label, tris] : per_label) {
    const std::string rel = "labels/" + names.at(label) + ".stl";
    LABELMESH_RETURN_IF_ERROR(write_one_stl(outputs.stage(rel), mesh, tris, label, names.at(label)));
    written.push_back(rel);
  }
  return written;
}

}  // namespace labelmesh::io
