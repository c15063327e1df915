// CGAL Mesh_3 on a labelled image, as an anchor for bench/compare.sh: the same volume labelmesh
// meshes, read with labelmesh's reader, meshed by CGAL::make_mesh_3 on a labelled-image domain
// (refinement, then CGAL's default perturbation and exudation), in parallel (TBB) on the given
// threads. Prints one JSON line: wall seconds (meshing only, not reading), tets in the complex,
// and their smallest and largest dihedral angles (labelmesh's tet_shape on the output).
//   labelmesh_mesh3_anchor IMAGE SIZE_VOXELS [THREADS]
// SIZE_VOXELS sets facet_size and cell_size (in voxels of the smallest spacing); facet_distance is
// half a voxel (the anchor), facet_angle 30 degrees and cell_radius_edge_ratio 3, as in
// CGAL's image examples.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/ImageIO.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/make_mesh_3.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "labelmesh/io/read_label_image.h"
#include "labelmesh/tetra/tet_quality.h"

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<K>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Parallel_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s IMAGE SIZE_VOXELS [THREADS]\n", argv[0]);
    return 2;
  }
  const double size_voxels = std::atof(argv[2]);
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  auto read = labelmesh::io::read_label_image(argv[1]);
  if (!read.ok()) {
    std::fprintf(stderr, "%s\n", read.status().message().c_str());
    return 1;
  }
  const labelmesh::LabelVolume& v = read->volume;
  const bool wide = *std::max_element(v.labels.begin(), v.labels.end()) > 255;
  if (*std::max_element(v.labels.begin(), v.labels.end()) > 65535) {
    std::fprintf(stderr, "%s: labels over 65535\n", argv[1]);
    return 1;
  }
  _image* im = _createImage(static_cast<std::size_t>(v.dims[0]), static_cast<std::size_t>(v.dims[1]),
                            static_cast<std::size_t>(v.dims[2]), 1, v.spacing[0], v.spacing[1], v.spacing[2],
                            wide ? 2 : 1, WK_FIXED, SGN_UNSIGNED);
  for (std::size_t i = 0; i < v.labels.size(); ++i) {
    if (wide) {
      static_cast<std::uint16_t*>(im->data)[i] = static_cast<std::uint16_t>(v.labels[i]);
    } else {
      static_cast<std::uint8_t*>(im->data)[i] = static_cast<std::uint8_t>(v.labels[i]);
    }
  }
  CGAL::Image_3 image(im);
  const double voxel = std::min({v.spacing[0], v.spacing[1], v.spacing[2]});
  const double size = size_voxels * voxel;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const auto t0 = std::chrono::steady_clock::now();
  Domain domain = Domain::create_labeled_image_mesh_domain(image);
  namespace params = CGAL::parameters;
  Criteria criteria(params::facet_angle = 30, params::facet_size = size, params::facet_distance = 0.5 * voxel,
                    params::cell_radius_edge_ratio = 3, params::cell_size = size);
  C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double lo = 180, hi = 0;
  std::int64_t tets = 0;
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    labelmesh::Vec3 p[4];
    for (int i = 0; i < 4; ++i) {
      const auto& q = c->vertex(i)->point().point();
      p[i] = {q.x(), q.y(), q.z()};
    }
    labelmesh::tetra::TetShape s = labelmesh::tetra::tet_shape(p[0], p[1], p[2], p[3]);
    if (s.volume < 0) s = labelmesh::tetra::tet_shape(p[1], p[0], p[2], p[3]);  // either orientation
    lo = std::min(lo, s.min_dihedral_deg);
    hi = std::max(hi, s.max_dihedral_deg);
    ++tets;
  }
  std::printf("{\"seconds\": %.3f, \"tets\": %lld, \"min_dihedral_deg\": %.3f, \"max_dihedral_deg\": %.3f}\n", seconds,
              static_cast<long long>(tets), lo, hi);
  return 0;
}
