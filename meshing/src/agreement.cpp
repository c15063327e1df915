// Agreement of a final mesh with its segmentation, per label (see agreement.h). Passes:
//   1. voxelise the mesh onto the input grid (agreement_voxelise.cpp: exact point-in-tet, or ray
//      parity for surfaces) and count input, mesh and overlapping voxels per label: Dice, volumes;
//   2. the interface surface (the surface itself, or the tet faces between labels) against the
//      voxel boundary of each label (agreement_distance.cpp): mean, HD95, max both ways;
//   3. components: the input's voxel components per label, each checked for a voxel centre inside
//      the mesh region of its label (else it is listed as lost), against the mesh's connected
//      regions (agreement_components.cpp, agreement_tet_faces.cpp).
#include "labelmesh/meshing/agreement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "agreement_internal.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::meshing {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Counts {
  std::int64_t input = 0, mesh = 0, overlap = 0;
};

AgreementReport assemble(const LabelVolume& v, const std::vector<Label>& mesh_labels, const SurfaceMesh& iface,
                         const std::set<Label>& mesh_label_set, const std::map<Label, std::int64_t>& mesh_components,
                         const std::map<Label, double>& mesh_volume, const AgreementOptions& options,
                         AgreementReport report) {
  report.connectivity = options.connectivity == 26 ? 26 : 6;
  auto t = std::chrono::steady_clock::now();
  // 1. Voxel counts.
  std::map<Label, Counts> counts;
  for (Label l : mesh_label_set) counts[l];
  {
    Label li = 0, lm = 0;
    Counts* ci = nullptr;
    Counts* cm = nullptr;
    for (std::size_t i = 0; i < v.labels.size(); ++i) {
      const Label a = v.labels[i], b = mesh_labels[i];
      if (a != 0) {
        if (!ci || a != li) {
          ci = &counts[a];
          li = a;
        }
        ++ci->input;
        if (a == b) ++ci->overlap;
      }
      if (b != 0) {
        if (!cm || b != lm) {
          cm = &counts[b];
          lm = b;
        }
        ++cm->mesh;
      }
    }
  }
  const double voxel_volume = v.voxel_volume();
  std::map<Label, std::vector<std::int32_t>> tris;
  for (std::size_t t = 0; t < iface.triangles.size(); ++t) {
    const LabelPair& lp = iface.labels[t];
    if (lp[0] != 0) tris[lp[0]].push_back(static_cast<std::int32_t>(t));
    if (lp[1] != 0 && lp[1] != lp[0]) tris[lp[1]].push_back(static_cast<std::int32_t>(t));
  }
  report.voxelise_seconds += seconds_since(t);
  // 3. Components.
  t = std::chrono::steady_clock::now();
  const auto components = detail::voxel_components(v, mesh_labels, report.connectivity);
  std::map<Label, std::vector<const detail::VoxelComponent*>> comps;
  for (const auto& c : components) comps[c.label].push_back(&c);
  report.components_seconds += seconds_since(t);
  // 2. Distances.
  t = std::chrono::steady_clock::now();
  const detail::BoundaryFaces faces = detail::voxel_boundary_faces(v);
  const std::vector<detail::VoxelFace> no_faces;
  const std::vector<std::int32_t> no_tris;

  for (const auto& [l, c] : counts) {
    LabelAgreement a;
    a.label = l;
    a.input_voxels = c.input;
    a.mesh_voxels = c.mesh;
    a.overlap_voxels = c.overlap;
    a.dice = c.input + c.mesh > 0 ? 2.0 * static_cast<double>(c.overlap) / static_cast<double>(c.input + c.mesh) : 0.0;
    a.input_volume_mm3 = static_cast<double>(c.input) * voxel_volume;
    a.mesh_volume_mm3 = mesh_volume.count(l) ? mesh_volume.at(l) : 0.0;
    a.volume_difference_percent = c.input > 0 ? 100.0 * (a.mesh_volume_mm3 - a.input_volume_mm3) / a.input_volume_mm3 : 0.0;
    const auto fi = std::lower_bound(faces.labels.begin(), faces.labels.end(), l);
    const bool has_faces = fi != faces.labels.end() && *fi == l;
    const auto& lf = has_faces ? faces.faces[static_cast<std::size_t>(fi - faces.labels.begin())] : no_faces;
    const auto ti = tris.find(l);
    detail::label_distances(v, lf, iface, ti == tris.end() ? no_tris : ti->second, options.threads, a);
    a.mesh_components = mesh_components.count(l) ? mesh_components.at(l) : 0;
    if (auto it = comps.find(l); it != comps.end()) {
      a.input_components = static_cast<std::int64_t>(it->second.size());
      for (const detail::VoxelComponent* vc : it->second) {
        if (vc->hit > 0) continue;
        LostComponent lost;
        lost.voxels = vc->voxels;
        const double n = static_cast<double>(vc->voxels);
        lost.centroid_mm = v.index_to_physical(vc->index_sum[0] / n, vc->index_sum[1] / n, vc->index_sum[2] / n);
        lost.index_min = vc->lo;
        lost.index_max = vc->hi;
        a.lost_components.push_back(lost);
      }
    }
    if (c.input > 0 && !mesh_label_set.count(l)) report.labels_missing.push_back(l);
    if (c.input == 0) report.labels_extra.push_back(l);
    report.per_label.push_back(std::move(a));
  }
  report.distance_seconds += seconds_since(t);
  return report;
}

}  // namespace

AgreementReport agreement_with_tets(const LabelVolume& volume, const TetMesh& tets, const AgreementOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AgreementReport r;
  r.source = "tets";
  r.voxelisation =
      "exact point-in-tet on voxel centres (CGAL exact orientation predicates on each face plane); a centre exactly "
      "on a face goes to the side it would be on after an infinitesimal shift by (d, d^2, d^3) (simulation of "
      "simplicity), so it belongs to exactly one tet of a conforming mesh";
  r.distance_sampling =
      "mesh samples are every vertex (once) and every triangle centroid of the tet faces between labels, measured "
      "to the nearest voxel boundary face (a rectangle) of that label; voxel samples are the centres of the label's "
      "boundary faces, measured to the nearest of its mesh triangles; HD95 is the larger of the two directed 95th "
      "percentiles (nearest rank), mean is over both sample sets";
  std::vector<std::pair<Label, std::int64_t>> comp;
  auto t = std::chrono::steady_clock::now();
  SurfaceMesh iface;
  core::with_threads(options.threads, [&] { iface = tet_interface_surface(tets, &comp); });
  r.components_seconds = seconds_since(t);
  t = std::chrono::steady_clock::now();
  std::vector<Label> mesh_labels = voxelise_tets(volume, tets, options.threads, &r.overlapping_voxels, &r.degenerate_tets);
  r.voxelise_seconds = seconds_since(t);
  std::set<Label> present;
  std::map<Label, double> vol;
  for (std::size_t t = 0; t < tets.tets.size(); ++t) {
    const Label l = tets.labels[t];
    if (l == 0) continue;
    present.insert(l);
    const Tet& q = tets.tets[t];
    const Vec3 &a = tets.points[q[0]], &b = tets.points[q[1]], &c = tets.points[q[2]], &d = tets.points[q[3]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double x[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const double det = u[0] * (w[1] * x[2] - w[2] * x[1]) - u[1] * (w[0] * x[2] - w[2] * x[0]) + u[2] * (w[0] * x[1] - w[1] * x[0]);
    vol[l] += std::abs(det) / 6.0;
  }
  r = assemble(volume, mesh_labels, iface, present, std::map<Label, std::int64_t>(comp.begin(), comp.end()), vol,
               options, std::move(r));
  r.seconds = seconds_since(t0);
  return r;
}

AgreementReport agreement_with_surface(const LabelVolume& volume, const SurfaceMesh& surface,
                                       const AgreementOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AgreementReport r;
  r.source = "surface";
  r.voxelisation =
      "ray parity on voxel centres along the image's first axis, per label over the triangles that bound it; a ray "
      "through a triangle edge or vertex is counted once (exact 2D orientation with a symbolic perturbation), a "
      "centre exactly on a triangle counts as inside, a centre inside several labels goes to the smallest";
  r.distance_sampling =
      "mesh samples are every vertex (once) and every triangle centroid of the label's surface triangles, measured "
      "to the nearest voxel boundary face (a rectangle) of that label; voxel samples are the centres of the label's "
      "boundary faces, measured to the nearest of its surface triangles; HD95 is the larger of the two directed "
      "95th percentiles (nearest rank), mean is over both sample sets";
  auto t = std::chrono::steady_clock::now();
  std::vector<Label> mesh_labels =
      voxelise_surface(volume, surface, options.threads, &r.overlapping_voxels, &r.odd_crossing_lines);
  r.voxelise_seconds = seconds_since(t);
  std::set<Label> present;
  for (const auto& lp : surface.labels) {
    for (Label l : lp) {
      if (l != 0) present.insert(l);
    }
  }
  r = assemble(volume, mesh_labels, surface, present, detail::surface_components(surface),
               core::enclosed_volume_per_label(surface), options, std::move(r));
  r.seconds = seconds_since(t0);
  return r;
}

}  // namespace labelmesh::meshing
