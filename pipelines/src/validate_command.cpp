// `labelmesh validate`: reads a labelled mesh (io::read_mesh) and a segmentation, runs
// meshing::agreement_with_tets / _with_surface and tetra::measure_tets, and writes report.json
// with the sections program, input, mesh, agreement, quality and timing_seconds. The json is
// built by validate_mesh() so that other writers (e.g. an HTML report) can use the same result.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "agreement_json.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/io/label_table.h"
#include "labelmesh/io/output_set.h"
#include "labelmesh/meshing/agreement.h"
#include "labelmesh/pipelines/report_html.h"
#include "labelmesh/pipelines/validate.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::pipelines {

namespace {

using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

bool parse_size(const std::string& s, std::int64_t& out) {
  try {
    std::size_t used = 0;
    out = std::stoll(s, &used);
    return used == s.size() && out >= 8 && out <= 1024;
  } catch (const std::exception&) {
    return false;
  }
}

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string name_of(const LabelTable& table, Label l) {
  auto it = table.find(l);
  if (it != table.end() && !it->second.name.empty()) return it->second.name;
  return "label_" + std::to_string(l);
}

json reference_json(const std::string& path, const io::LabelImage& image, const LabelTable& table) {
  const LabelVolume& v = image.volume;
  std::map<Label, std::int64_t> counts;
  for (Label l : v.labels) ++counts[l];
  json labels = json::array();
  for (const auto& [l, n] : counts) {
    json e{{"label", l}, {"voxels", n}, {"volume_mm3", static_cast<double>(n) * v.voxel_volume()}};
    if (l != 0) e["name"] = name_of(table, l);
    labels.push_back(e);
  }
  return json{{"path", path},
              {"pixel_type", image.pixel_type},
              {"dimensions", v.dims},
              {"spacing", v.spacing},
              {"origin", v.origin},
              {"direction", v.direction},
              {"voxel_volume_mm3", v.voxel_volume()},
              {"labels", labels}};
}

// Physical bounding boxes of the image (voxel corners) and the mesh, to warn about a mesh in
// another frame (RAS vs LPS) or another image.
bool boxes_overlap(const LabelVolume& v, const std::vector<Vec3>& points) {
  if (points.empty()) return false;
  Vec3 ilo{1e300, 1e300, 1e300}, ihi{-1e300, -1e300, -1e300}, mlo = ilo, mhi = ihi;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p = v.index_to_physical(c & 1 ? v.dims[0] - 0.5 : -0.5, c & 2 ? v.dims[1] - 0.5 : -0.5,
                                       c & 4 ? v.dims[2] - 0.5 : -0.5);
    for (int a = 0; a < 3; ++a) {
      ilo[a] = std::min(ilo[a], p[a]);
      ihi[a] = std::max(ihi[a], p[a]);
    }
  }
  for (const Vec3& p : points) {
    for (int a = 0; a < 3; ++a) {
      mlo[a] = std::min(mlo[a], p[a]);
      mhi[a] = std::max(mhi[a], p[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (mhi[a] < ilo[a] || mlo[a] > ihi[a]) return false;
  }
  return true;
}

}  // namespace

StatusOr<ValidateResult> validate_mesh(const ValidateRequest& request) {
  const auto t0 = Clock::now();
  json timing = json::object();
  ValidateResult r;
  auto t = Clock::now();
  LABELMESH_ASSIGN_OR_RETURN(r.mesh, io::read_mesh(request.mesh_path));
  timing["read_mesh"] = since(t);
  t = Clock::now();
  io::ReadOptions ro;
  ro.flatten_layers = request.flatten_layers;
  // "builtin:liver-phantom:N" (as `labelmesh demo` names its input in report.json) is the phantom.
  const std::string kPhantom = "builtin:liver-phantom:";
  if (request.reference_path.rfind(kPhantom, 0) == 0) {
    std::int64_t size = 0;
    const std::string n = request.reference_path.substr(kPhantom.size());
    if (!parse_size(n, size)) return InvalidInput(request.reference_path + ": expected builtin:liver-phantom:SIZE, SIZE 8..1024");
    r.reference.volume = core::make_liver_phantom(static_cast<int>(size));
    r.reference.pixel_type = "int32";
    for (Label l = 1; l <= 8; ++l) r.reference.table[l].name = "segment_" + std::to_string(l);
    r.reference.table[9].name = "vessel";
  } else {
    LABELMESH_ASSIGN_OR_RETURN(r.reference, io::read_label_image(request.reference_path, ro));
  }
  timing["read_reference"] = since(t);
  // Names: the label table given, else the segmentation's own, else the mesh file's.
  r.table = r.mesh.names;
  for (const auto& [l, info] : r.reference.table) r.table[l] = info;
  if (!request.labels_file.empty()) {
    LABELMESH_ASSIGN_OR_RETURN(const LabelTable given, io::read_label_table(request.labels_file));
    for (const auto& [l, info] : given) r.table[l] = info;
  }
  const LabelVolume& volume = r.reference.volume;
  meshing::AgreementOptions ao;
  ao.threads = request.threads;
  ao.connectivity = request.connectivity;
  t = Clock::now();
  const std::clock_t cpu0 = std::clock();
  const auto agreement = r.mesh.has_tets ? meshing::agreement_with_tets(volume, r.mesh.tets, ao)
                                         : meshing::agreement_with_surface(volume, r.mesh.surface, ao);
  timing["agreement"] = since(t);
  // Process CPU time (all threads): on a loaded machine a steadier figure than wall time.
  timing["agreement_cpu"] = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;

  json mesh{{"path", request.mesh_path},
            {"format", r.mesh.format},
            {"kind", r.mesh.has_tets ? "tets" : "surface"},
            {"label_source", r.mesh.label_source}};
  json quality;
  json warnings = json::array();
  t = Clock::now();
  if (r.mesh.has_tets) {
    const auto m = tetra::measure_tets(r.mesh.tets);
    mesh["points"] = r.mesh.tets.points.size();
    mesh["tets"] = r.mesh.tets.tets.size();
    json per = json::array();
    for (const auto& [l, n] : m.count_per_label) {
      per.push_back({{"label", l},
                     {"name", name_of(r.table, l)},
                     {"tets", n},
                     {"volume_mm3", m.volume_per_label.count(l) ? m.volume_per_label.at(l) : 0.0}});
    }
    quality = {{"tets", m.tets},
               {"per_label", per},
               {"min_dihedral_deg", m.min_dihedral_deg},
               {"max_dihedral_deg", m.max_dihedral_deg},
               {"max_radius_edge_ratio", m.max_radius_edge},
               {"inverted", m.inverted}};
    if (m.inverted > 0) warnings.push_back(std::to_string(m.inverted) + " tets have non-positive volume");
    if (!boxes_overlap(volume, r.mesh.tets.points)) {
      warnings.push_back("the mesh lies outside the image (another coordinate frame, e.g. RAS instead of LPS?)");
    }
  } else {
    mesh["points"] = r.mesh.surface.points.size();
    mesh["triangles"] = r.mesh.surface.triangles.size();
    json per = json::array();
    const auto open = core::open_edges_per_label(r.mesh.surface);
    const auto enclosed = core::enclosed_volume_per_label(r.mesh.surface);
    std::int64_t open_total = 0;
    for (const auto& [l, n] : open) {
      open_total += n;
      per.push_back({{"label", l},
                     {"name", name_of(r.table, l)},
                     {"open_edges", n},
                     {"enclosed_volume_mm3", enclosed.count(l) ? enclosed.at(l) : 0.0}});
    }
    quality = {{"triangles", r.mesh.surface.triangles.size()}, {"open_edges", open_total}, {"per_label", per}};
    if (open_total > 0) warnings.push_back(std::to_string(open_total) + " open edges: some labels' surfaces are not closed");
    if (!boxes_overlap(volume, r.mesh.surface.points)) {
      warnings.push_back("the mesh lies outside the image (another coordinate frame, e.g. RAS instead of LPS?)");
    }
  }
  timing["quality"] = since(t);
  mesh["ignored_cells"] = r.mesh.ignored_cells;
  if (agreement.overlapping_voxels > 0) {
    warnings.push_back(std::to_string(agreement.overlapping_voxels) + " voxel centres lie in more than one element");
  }
  timing["total"] = since(t0);
  json report;
  report["program"] = {{"name", "labelmesh"}, {"version", LABELMESH_VERSION}, {"command", "validate"}};
  report["input"] = reference_json(request.reference_path, r.reference, r.table);
  report["mesh"] = mesh;
  report["agreement"] = agreement_json(agreement, volume, r.table);
  report["quality"] = quality;
  report["warnings"] = warnings;
  report["timing_seconds"] = timing;
  r.report_json = report.dump(2);
  return r;
}

int run_validate_command(const ValidateRequest& request, bool quiet) {
  auto fail = [](const std::string& m, int code) {
    std::fprintf(stderr, "labelmesh: error: %s\n", m.c_str());
    return code;
  };
  io::OutputSet outputs(request.output_dir);
  if (Status st = outputs.prepare(); !st.ok()) return fail(st.message(), 6);
  auto result = validate_mesh(request);
  if (!result.ok()) {
    const StatusCode c = result.status().code();
    return fail(result.status().message(), c == StatusCode::kInvalidInput || c == StatusCode::kIoError ? 3 : 1);
  }
  const std::string path = outputs.stage("report.json");
  std::ofstream out(path);
  out << result->report_json << "\n";
  out.close();
  if (!out) return fail(path + ": cannot write", 6);
  if (request.html) {
    // The same page as `labelmesh mesh` writes; a tet mesh is drawn by its interface surface.
    const SurfaceMesh surface = result->mesh.has_tets ? meshing::tet_interface_surface(result->mesh.tets)
                                                      : result->mesh.surface;
    const Status st = write_report_html(result->report_json, result->reference.volume, surface,
                                        result->mesh.has_tets ? result->mesh.tets : TetMesh{},
                                        result->table, ReportHtmlOptions{}, outputs.stage("report.html"));
    if (!st.ok()) return fail(st.message(), 1);
  }
  if (Status st = outputs.commit(); !st.ok()) return fail(st.message(), 6);
  if (!quiet) {
    const auto j = json::parse(result->report_json);
    const auto& s = j["agreement"]["summary"];
    std::fprintf(stderr, "validate  %s against %s: min Dice %s (label %s), max HD95 %s mm, %s lost components; wrote %s\n",
                 request.mesh_path.c_str(), request.reference_path.c_str(), s["min_dice"].dump().c_str(),
                 s["min_dice_label"].dump().c_str(), s["max_hd95_mm"].dump().c_str(), s["lost_components"].dump().c_str(),
                 outputs.final_path("report.json").c_str());
  }
  return 0;
}

}  // namespace labelmesh::pipelines
