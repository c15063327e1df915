// The background fill for the sliver pass: one TetGen run on the surface plus a box, with every
// labelled component's seed (core::find_region_seeds) as a hole, so that only background tets
// remain. -Y keeps every surface triangle; TetGen may add interior Steiner points.
#include "background_fill.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "labelmesh/core/region_seeds.h"
#include "tetgen_driver.h"

namespace labelmesh::tetra::internal {

StatusOr<TetMesh> fill_background(const SurfaceMesh& surface) {
  if (surface.triangles.empty()) return InvalidInput("fill_background: the surface is empty");
  LABELMESH_ASSIGN_OR_RETURN(const std::vector<core::RegionSeed> seeds,
                             core::find_region_seeds(surface));
  std::vector<std::int32_t> new_id(surface.points.size(), -1);
  std::vector<Vec3> pts;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& tri : surface.triangles)
    for (std::int32_t v : tri)
      if (new_id[v] < 0) {
        new_id[v] = static_cast<std::int32_t>(pts.size());
        pts.push_back(surface.points[v]);
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], surface.points[v][a]);
          hi[a] = std::max(hi[a], surface.points[v][a]);
        }
      }
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  const double margin = std::max(0.1 * diag, 1e-3);
  const std::int32_t box0 = static_cast<std::int32_t>(pts.size());
  for (int c = 0; c < 8; ++c)
    pts.push_back({c & 1 ? hi[0] + margin : lo[0] - margin, c & 2 ? hi[1] + margin : lo[1] - margin,
                   c & 4 ? hi[2] + margin : lo[2] - margin});
  // The box's 6 quads as 12 triangles (corner c has bit 0 = x, bit 1 = y, bit 2 = z).
  static const int kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                   {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<std::array<std::int32_t, 3>> facets;
  facets.reserve(surface.triangles.size() + 12);
  for (const auto& tri : surface.triangles) facets.push_back({new_id[tri[0]], new_id[tri[1]], new_id[tri[2]]});
  for (const auto& q : kQuads) {
    facets.push_back({box0 + q[0], box0 + q[1], box0 + q[2]});
    facets.push_back({box0 + q[0], box0 + q[2], box0 + q[3]});
  }
  std::vector<const core::RegionSeed*> holes;
  for (const auto& s : seeds)
    if (!s.outer && s.label != 0) holes.push_back(&s);

  TetMesh result;
  try {
    tetgenio in, out;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(pts.size());
    in.pointlist = new REAL[3 * pts.size()];
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int a = 0; a < 3; ++a) in.pointlist[3 * i + a] = pts[i][a];
    const int nf = static_cast<int>(facets.size());
    in.numberoffacets = nf;
    in.facetlist = new tetgenio::facet[nf];
    for (int f = 0; f < nf; ++f) {
      in.facetlist[f].polygonlist = nullptr;
      in.facetlist[f].numberofpolygons = 0;
      in.facetlist[f].holelist = nullptr;
      in.facetlist[f].numberofholes = 0;
    }
    for (int f = 0; f < nf; ++f) {
      tetgenio::facet& facet = in.facetlist[f];
      facet.polygonlist = new tetgenio::polygon[1];
      facet.numberofpolygons = 1;
      facet.polygonlist[0].numberofvertices = 3;
      facet.polygonlist[0].vertexlist = new int[3];
      for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = facets[f][k];
    }
    in.numberofholes = static_cast<int>(holes.size());
    in.holelist = holes.empty() ? nullptr : new REAL[3 * holes.size()];
    for (std::size_t h = 0; h < holes.size(); ++h)
      for (int a = 0; a < 3; ++a) in.holelist[3 * h + a] = holes[h]->point[a];
    char switches[] = "pzQYO0";
    std::lock_guard<std::mutex> lock(tetgen_mutex());
    tetgenbehavior behavior;
    if (!behavior.parse_commandline(switches))
      return Status(StatusCode::kTetgenFailed, "TetGen rejected the background switches");
    run_tetgen(behavior, in, out);
    if (out.numberoftetrahedra <= 0 || out.numberofcorners < 4)
      return Status(StatusCode::kTetgenFailed, "the background fill produced no tetrahedra");
    result.points.resize(static_cast<std::size_t>(out.numberofpoints));
    for (int i = 0; i < out.numberofpoints; ++i)
      result.points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
    result.tets.resize(static_cast<std::size_t>(out.numberoftetrahedra));
    for (int t = 0; t < out.numberoftetrahedra; ++t)
      for (int k = 0; k < 4; ++k) result.tets[t][k] = out.tetrahedronlist[t * out.numberofcorners + k];
    result.labels.assign(result.tets.size(), 0);
  } catch (int code) {
    return Status(StatusCode::kTetgenFailed, code == kTetgenAborted
                                                 ? std::string("TetGen aborted on the background fill (an internal assertion)")
                                                 : "TetGen failed on the background fill (code " + std::to_string(code) + ")");
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::kTetgenFailed, "out of memory in the background fill");
  } catch (const std::exception& e) {
    return Status(StatusCode::kTetgenFailed, std::string("background fill: ") + e.what());
  }
  for (Tet& t : result.tets) {
    const Vec3 &a = result.points[t[0]], &b = result.points[t[1]], &c = result.points[t[2]], &d = result.points[t[3]];
    const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
    const double det = bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
    if (det < 0) std::swap(t[2], t[3]);
  }
  return result;
}

}  // namespace labelmesh::tetra::internal
