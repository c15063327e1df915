// meshoptimizer's simplifier (meshopt_simplify: edge collapses ordered by a quadric error, no
// guard against crossings, label pairs or junctions) on a surface labelmesh wrote, as an anchor
// for bench/compare.sh's simplification figures. Prints one JSON line: wall seconds of the
// simplification only, triangles in and out, and meshoptimizer's own relative error.
//   labelmesh_meshopt_anchor SURFACE.vtp RATIO
#include <meshoptimizer.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "labelmesh/io/read_mesh.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SURFACE.vtp RATIO\n", argv[0]);
    return 2;
  }
  auto read = labelmesh::io::read_mesh(argv[1]);
  if (!read.ok()) {
    std::fprintf(stderr, "%s\n", read.status().message().c_str());
    return 1;
  }
  const labelmesh::SurfaceMesh& s = read->surface;
  if (s.triangles.empty()) {
    std::fprintf(stderr, "%s: no triangles\n", argv[1]);
    return 1;
  }
  std::vector<float> xyz;
  xyz.reserve(3 * s.points.size());
  for (const auto& p : s.points)
    for (double x : p) xyz.push_back(static_cast<float>(x));
  std::vector<unsigned int> in;
  in.reserve(3 * s.triangles.size());
  for (const auto& t : s.triangles)
    for (std::int32_t v : t) in.push_back(static_cast<unsigned int>(v));
  const double ratio = std::atof(argv[2]);
  const auto target = static_cast<std::size_t>(ratio * double(s.triangles.size())) * 3;
  std::vector<unsigned int> out(in.size());
  float error = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = meshopt_simplify(out.data(), in.data(), in.size(), xyz.data(), s.points.size(),
                                         3 * sizeof(float), target, 1.0f, 0, &error);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"seconds\": %.3f, \"triangles_in\": %zu, \"triangles_out\": %zu, \"relative_error\": %.6f}\n", seconds,
              s.triangles.size(), n / 3, static_cast<double>(error));
  return 0;
}
