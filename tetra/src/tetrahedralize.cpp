// TetGen 1.5 adapter: the only code that includes tetgen.h.
//
// 1. The whole non-manifold surface becomes one PLC (-p): points (only those used by a
//    triangle), one facet per triangle (facet marker = triangle index + 1).
// 2. core::find_region_seeds gives one seed strictly inside every volumetric component. Each
//    non-background component becomes a region (-A, attribute = label, 5th entry = its label's
//    max volume when max_volume_per_label has it, enabled by a bare -a); each background cavity
//    becomes a hole. The outside needs no seed: TetGen removes the exterior of the PLC itself.
// 3. TetGen runs with -Q (silent) and -z (zero-based). Built with TETLIBRARY, it reports failure
//    by throwing an int (1 out of memory, 2 internal error, 3 self-intersection, 4 small
//    feature, 5 close facets, 10 input error); that and every other exception becomes a Status.
// 4. The output keeps the tets with a non-zero attribute (as label), orients them positively,
//    and compacts the points. Each label must be present and its tet volume must match the
//    volume its surface encloses: a misplaced seed would fill a cavity or leave a region empty.
#include "labelmesh/tetra/tetrahedralize.h"

#include <tetgen.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/region_seeds.h"
#include "conformity.h"
#include "tetgen_driver.h"

namespace labelmesh::tetra {

namespace {

Status tetgen_failed(std::string message) {
  return Status(StatusCode::kTetgenFailed, std::move(message));
}

std::string explain_tetgen_code(int code) {
  switch (code) {
    case 1: return "TetGen ran out of memory (code 1)";
    case 2: return "TetGen hit an internal error (code 2)";
    case 3:
      return "TetGen found a self-intersection in the surface (code 3): two triangles cross or "
             "overlap";
    case 4:
      return "TetGen found a very small input feature (code 4): points or edges too close to "
             "each other relative to the model size";
    case 5:
      return "TetGen found two very close (nearly coincident) facets (code 5); a surface that "
             "folds onto itself, or try preserve_surface (-Y)";
    case 10: return "TetGen rejected its input (code 10): invalid or degenerate facets";
    case internal::kTetgenAborted:
      return "TetGen aborted on an internal assertion: a degenerate configuration of surface points it cannot "
             "resolve";
    default: return "TetGen failed with code " + std::to_string(code);
  }
}

// The switches with -Y's Steiner-point rule for segment recovery set to 2 ("Y" becomes
// "Y/2"); empty when there is no bare -Y to change.
std::string with_second_steiner_rule(const std::string& switches) {
  const auto y = switches.find('Y');
  if (y == std::string::npos || (y + 1 < switches.size() && (switches[y + 1] == '/' || switches[y + 1] == ',' ||
                                                             (switches[y + 1] >= '0' && switches[y + 1] <= '9'))))
    return {};
  return switches.substr(0, y + 1) + "/2" + switches.substr(y + 1);
}

// A positive number as text TetGen's switch parser reads (digits and '.', no exponent).
std::string number(double v) {
  int digits = 8;
  if (v > 0) digits = std::max(0, 8 - static_cast<int>(std::floor(std::log10(v))));
  digits = std::min(digits, 40);
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  std::string s = buffer;
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  return s;
}

std::string format(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
  const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
  const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
  return (bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx)) / 6.0;
}

}  // namespace

namespace {

// Validates the options (the same for the whole surface and its parts).
Status check_options(const TetrahedralizeOptions& options) {
  if (options.quality) {
    if (!(options.max_radius_edge >= 1.0) || !std::isfinite(options.max_radius_edge))
      return InvalidArgument("tetrahedralize: max_radius_edge must be >= 1.0, got " +
                             std::to_string(options.max_radius_edge));
    if (!(options.min_dihedral_deg >= 0 && options.min_dihedral_deg < 70))
      return InvalidArgument("tetrahedralize: min_dihedral_deg must be in [0, 70), got " +
                             std::to_string(options.min_dihedral_deg));
  }
  if (!(options.max_volume >= 0) || !std::isfinite(options.max_volume))
    return InvalidArgument("tetrahedralize: max_volume must be >= 0");
  if (options.optimize_level < 0 || options.optimize_level > 9)  // TetGen reads one digit
    return InvalidArgument("tetrahedralize: optimize_level must be in 0..9");
  if (options.optimize_max_dihedral_deg != 0 &&
      !(options.optimize_max_dihedral_deg > 90 && options.optimize_max_dihedral_deg < 180))
    return InvalidArgument("tetrahedralize: optimize_max_dihedral_deg must be 0 or in (90, 180)");
  if (options.extra_switches.find_first_of("QzAp") != std::string::npos)
    return InvalidArgument("tetrahedralize: extra_switches may not change p, z, A or Q");
  if (!(options.volume_tolerance >= 0))
    return InvalidArgument("tetrahedralize: volume_tolerance must be >= 0");
  for (const auto& [label, v] : options.max_volume_per_label)
    if (!std::isfinite(v))
      return InvalidArgument("tetrahedralize: max_volume_per_label[" + std::to_string(label) +
                             "] is not finite");
  if (options.part_triangles < 0) return InvalidArgument("tetrahedralize: part_triangles must be >= 0");
  return Status::Ok();
}

// One TetGen run over `surface`. source_point, when given, receives for every point of the
// result the surface point it is (-1 for a Steiner point).
StatusOr<TetMesh> tetrahedralize_whole(const SurfaceMesh& surface, const TetrahedralizeOptions& options,
                                       TetrahedralizeReport* report, const ProgressCallback& progress,
                                       std::vector<std::int32_t>* source_point, bool second_rule) {
  // Surface.
  if (surface.triangles.empty()) return InvalidInput("tetrahedralize: the surface is empty");
  if (surface.labels.size() != surface.triangles.size())
    return InvalidInput("tetrahedralize: labels size does not match triangles");
  const auto np = static_cast<std::int64_t>(surface.points.size());
  std::vector<std::int32_t> new_id(surface.points.size(), -1);
  std::vector<std::int32_t> used_points;
  for (const auto& tri : surface.triangles)
    for (std::int32_t v : tri) {
      if (v < 0 || v >= np) return InvalidInput("tetrahedralize: triangle vertex id out of range");
      if (new_id[v] < 0) {
        new_id[v] = static_cast<std::int32_t>(used_points.size());
        used_points.push_back(v);
      }
    }
  if (progress) progress(0.0);

  LABELMESH_ASSIGN_OR_RETURN(const std::vector<core::RegionSeed> seeds,
                             core::find_region_seeds(surface));
  const std::map<Label, double> enclosed = core::enclosed_volume_per_label(surface);

  std::vector<const core::RegionSeed*> regions, holes;
  for (const auto& s : seeds) {
    if (s.outer) continue;
    (s.label == 0 ? holes : regions).push_back(&s);
  }
  bool regional_volume = false;
  for (const auto* r : regions) {
    auto it = options.max_volume_per_label.find(r->label);
    if (it != options.max_volume_per_label.end() && it->second > 0) regional_volume = true;
  }

  std::string switches = "pzQA";
  if (options.quality)
    switches += "q" + number(options.max_radius_edge) + "/" + number(options.min_dihedral_deg);
  if (options.max_volume > 0) switches += "a" + number(options.max_volume);
  if (regional_volume) switches += "a";
  if (options.preserve_surface) switches += "Y";
  switches += "O" + std::to_string(options.optimize_level) + "/7";
  if (options.optimize_max_dihedral_deg > 0) switches += "o/" + number(options.optimize_max_dihedral_deg);
  switches += options.extra_switches;
  if (second_rule) {
    const std::string changed = with_second_steiner_rule(switches);
    if (changed.empty()) return tetgen_failed("no -Y to change in \"" + switches + "\"");
    switches = changed;
  }

  if (report) {
    report->switches = switches;
    report->input_points = static_cast<std::int64_t>(used_points.size());
    report->input_triangles = static_cast<std::int64_t>(surface.triangles.size());
    report->regions = static_cast<std::int64_t>(regions.size());
    report->holes = static_cast<std::int64_t>(holes.size());
    report->steiner_rule_retries = second_rule ? 1 : 0;
    report->nonconforming_retries = 0;
  }

  TetMesh result;
  try {
    tetgenio in, out;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(used_points.size());
    in.pointlist = new REAL[3 * used_points.size()];
    for (std::size_t i = 0; i < used_points.size(); ++i)
      for (int a = 0; a < 3; ++a) in.pointlist[3 * i + a] = surface.points[used_points[i]][a];
    const int nf = static_cast<int>(surface.triangles.size());
    in.numberoffacets = nf;
    in.facetlist = new tetgenio::facet[nf];
    in.facetmarkerlist = new int[nf];
    for (int f = 0; f < nf; ++f) {  // null first, so that a bad_alloc below frees cleanly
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
      for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = new_id[surface.triangles[f][k]];
      in.facetmarkerlist[f] = f + 1;
    }
    in.numberofregions = static_cast<int>(regions.size());
    in.regionlist = regions.empty() ? nullptr : new REAL[5 * regions.size()];
    for (std::size_t r = 0; r < regions.size(); ++r) {
      for (int a = 0; a < 3; ++a) in.regionlist[5 * r + a] = regions[r]->point[a];
      in.regionlist[5 * r + 3] = static_cast<REAL>(regions[r]->label);
      auto it = options.max_volume_per_label.find(regions[r]->label);
      in.regionlist[5 * r + 4] =
          it != options.max_volume_per_label.end() && it->second > 0 ? it->second : -1.0;
    }
    in.numberofholes = static_cast<int>(holes.size());
    in.holelist = holes.empty() ? nullptr : new REAL[3 * holes.size()];
    for (std::size_t h = 0; h < holes.size(); ++h)
      for (int a = 0; a < 3; ++a) in.holelist[3 * h + a] = holes[h]->point[a];
    if (progress) progress(0.05);

    // TetGen keeps global state (exactinit's predicate constants), but it runs in a forked child
    // (run_tetgen), so the parts of a large surface can run at the same time. False when TetGen's
    // parser rejects the switches.
    const auto run = [&](const std::string& sw) {
      std::vector<char> buffer(sw.begin(), sw.end());
      buffer.push_back('\0');
      tetgenbehavior behavior;
      if (!behavior.parse_commandline(buffer.data())) return false;
      internal::run_tetgen(behavior, in, out);
      return true;
    };
    try {
      if (!run(switches)) return tetgen_failed("TetGen rejected the switches \"" + switches + "\"");
    } catch (int code) {
      // With the surface kept (-Y), TetGen recovers a missing segment by adding a Steiner point
      // inside; its first rule for placing it (-Y/1, the default) can find no place on some
      // nearly degenerate point sets and TetGen 1.5 then aborts (addsteiner4recoversegment:
      // "Assertion `0' failed"). Its second rule (-Y/2) places the point differently: try once
      // more with it. On itk_KmeansT1PrelimSeg one of five parts needed it.
      const std::string retry = with_second_steiner_rule(switches);
      if ((code != internal::kTetgenAborted && code != 2) || retry.empty() || !run(retry)) throw;
      if (report) {
        report->switches = retry;
        report->steiner_rule_retries = 1;
      }
    }
    if (progress) progress(0.9);

    if (out.numberoftetrahedra <= 0 || out.tetrahedronlist == nullptr)
      return tetgen_failed("TetGen produced no tetrahedra");
    if (out.numberoftetrahedronattributes < 1 || out.tetrahedronattributelist == nullptr)
      return tetgen_failed("TetGen produced no region attributes");
    if (out.numberofcorners < 4) return tetgen_failed("TetGen produced malformed tetrahedra");

    std::set<Label> known;
    for (const auto& [label, v] : enclosed) known.insert(label);
    // With -Y the surface triangles are faces of the output with the input point ids, so the
    // label of each face-connected set of tets (connected through faces that are not surface
    // triangles) follows from any surface triangle on its boundary: the side of the triangle
    // the set lies on. That does not depend on where a seed landed. A set whose surface faces
    // disagree (TetGen did not keep some surface triangle as a face) keeps TetGen's attributes.
    std::vector<Label> face_label;
    std::int64_t relabelled = 0;
    if (options.preserve_surface) {
      const std::int64_t nt = out.numberoftetrahedra;
      const int corners = out.numberofcorners;
      struct Face {
        std::array<std::int32_t, 3> key;
        std::int64_t owner;  // tet * 4 + local face, or -(triangle + 1) for a surface triangle
        bool operator<(const Face& o) const { return key < o.key || (key == o.key && owner < o.owner); }
      };
      std::vector<Face> faces;
      faces.reserve(static_cast<std::size_t>(4 * nt + nf));
      auto sorted = [](std::int32_t a, std::int32_t b, std::int32_t c) {
        std::array<std::int32_t, 3> k{a, b, c};
        std::sort(k.begin(), k.end());
        return k;
      };
      static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
      for (std::int64_t t = 0; t < nt; ++t) {
        const int* v = out.tetrahedronlist + t * corners;
        for (int f = 0; f < 4; ++f) faces.push_back({sorted(v[kFace[f][0]], v[kFace[f][1]], v[kFace[f][2]]), 4 * t + f});
      }
      for (int f = 0; f < nf; ++f) {
        const auto& tr = surface.triangles[f];
        faces.push_back({sorted(new_id[tr[0]], new_id[tr[1]], new_id[tr[2]]), -(static_cast<std::int64_t>(f) + 1)});
      }
      std::sort(faces.begin(), faces.end());
      std::vector<std::int64_t> parent(static_cast<std::size_t>(nt));
      for (std::int64_t t = 0; t < nt; ++t) parent[t] = t;
      auto find = [&](std::int64_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      std::vector<Label> comp(static_cast<std::size_t>(nt), -1);
      for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i;
        while (j < faces.size() && faces[j].key == faces[i].key) ++j;
        // Surface triangles sort first (negative owner).
        if (faces[i].owner >= 0) {
          if (j - i == 2) {
            const std::int64_t a = find(faces[i].owner / 4), b = find(faces[i + 1].owner / 4);
            if (a != b) parent[a] = b;
          }
        }
        i = j;
      }
      for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i;
        while (j < faces.size() && faces[j].key == faces[i].key) ++j;
        if (faces[i].owner < 0) {
          const std::int64_t tri = -faces[i].owner - 1;
          const auto& tr = surface.triangles[tri];
          const int pa = new_id[tr[0]], pb = new_id[tr[1]], pc = new_id[tr[2]];
          const double* A = out.pointlist + 3 * pa;
          const double* B = out.pointlist + 3 * pb;
          const double* C = out.pointlist + 3 * pc;
          const double ux = B[0] - A[0], uy = B[1] - A[1], uz = B[2] - A[2];
          const double vx = C[0] - A[0], vy = C[1] - A[1], vz = C[2] - A[2];
          const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
          for (std::size_t q = i + 1; q < j; ++q) {
            if (faces[q].owner < 0) continue;
            const std::int64_t t = faces[q].owner / 4;
            const int* v = out.tetrahedronlist + t * corners;
            const double* D = out.pointlist + 3 * v[faces[q].owner % 4];
            const double side = (D[0] - A[0]) * nx + (D[1] - A[1]) * ny + (D[2] - A[2]) * nz;
            const Label l = surface.labels[tri][side > 0 ? 1 : 0];
            Label& c = comp[find(t)];
            if (c == -1) {
              c = l;
            } else if (c != l) {
              c = -2;  // the set is not closed off by the surface here: keep TetGen's attributes
            }
          }
        }
        i = j;
      }
      face_label.resize(static_cast<std::size_t>(nt));
      for (std::int64_t t = 0; t < nt; ++t) {
        const Label c = comp[find(t)];
        const auto attr = static_cast<Label>(std::llround(out.tetrahedronattributelist[t * out.numberoftetrahedronattributes]));
        face_label[t] = c < 0 ? attr : c;  // -1: no surface face, -2: conflicting faces
        if (face_label[t] != attr) ++relabelled;
      }
    }
    if (report) report->relabelled_tets = relabelled;
    std::vector<std::int32_t> point_id(static_cast<std::size_t>(out.numberofpoints), -1);
    std::map<Vec3, std::int32_t> by_position;  // built only if TetGen renumbered input points
    const int stride = out.numberofcorners;
    const int nattr = out.numberoftetrahedronattributes;
    for (int t = 0; t < out.numberoftetrahedra; ++t) {
      const double attribute = out.tetrahedronattributelist[static_cast<std::size_t>(t) * nattr];
      const auto label = face_label.empty() ? static_cast<Label>(std::llround(attribute)) : face_label[t];
      if (label == 0) continue;
      if (!known.count(label))
        return tetgen_failed("TetGen returned a tet with attribute " + format(attribute) +
                             ", which is not a label of the surface");
      Tet tet;
      for (int k = 0; k < 4; ++k) {
        const int v = out.tetrahedronlist[static_cast<std::size_t>(t) * stride + k];
        if (v < 0 || v >= out.numberofpoints) return tetgen_failed("TetGen returned a bad vertex id");
        if (point_id[v] < 0) {
          point_id[v] = static_cast<std::int32_t>(result.points.size());
          result.points.push_back({out.pointlist[3 * v], out.pointlist[3 * v + 1],
                                   out.pointlist[3 * v + 2]});
          if (source_point) {
            // An input point keeps its coordinates exactly (TetGen copies them; -Y adds no point
            // on the surface), normally under its input index; TetGen renumbers when it drops
            // duplicates, so compare, and look the coordinates up where they differ.
            std::int32_t src = -1;
            const Vec3& here = result.points.back();
            if (v < static_cast<int>(used_points.size()) && surface.points[used_points[v]] == here) {
              src = used_points[v];
            } else {
              if (by_position.empty())
                for (std::int32_t u : used_points) by_position.emplace(surface.points[u], u);
              const auto it = by_position.find(here);
              if (it != by_position.end()) src = it->second;
            }
            source_point->push_back(src);
          }
        }
        tet[k] = point_id[v];
      }
      result.tets.push_back(tet);
      result.labels.push_back(label);
    }
  } catch (int code) {
    return tetgen_failed(explain_tetgen_code(code));
  } catch (const std::bad_alloc&) {
    return tetgen_failed("out of memory while tetrahedralizing");
  } catch (const std::exception& e) {
    return tetgen_failed(std::string("TetGen failed: ") + e.what());
  } catch (...) {
    return tetgen_failed("TetGen failed with an unknown exception");
  }

  // Orientation and the volume check.
  std::map<Label, double> tet_volume;
  for (std::size_t t = 0; t < result.tets.size(); ++t) {
    Tet& tet = result.tets[t];
    double v = signed_volume(result.points[tet[0]], result.points[tet[1]], result.points[tet[2]],
                             result.points[tet[3]]);
    if (v < 0) {
      std::swap(tet[2], tet[3]);
      v = -v;
    }
    tet_volume[result.labels[t]] += v;
  }
  for (const auto& [label, expected] : enclosed) {
    auto it = tet_volume.find(label);
    if (it == tet_volume.end())
      return tetgen_failed("label " + std::to_string(label) +
                           " has no tetrahedra (a region seed was misplaced or TetGen dropped it)");
    const double got = it->second;
    if (std::abs(got - expected) > options.volume_tolerance * std::max(std::abs(expected), 1e-300))
      return tetgen_failed("label " + std::to_string(label) + ": tet volume " + format(got) +
                           " mm^3 differs from the enclosed surface volume " +
                           format(expected) +
                           " mm^3 (a region seed was misplaced or a cavity was filled)");
  }
  if (progress) progress(1.0);
  return result;
}

// One TetGen run whose output is checked against the surface. With -Y every surface triangle
// should come back as a face between its two labels, but TetGen 1.5 does not always keep one and
// says nothing (itk_KmeansT1PrelimSeg with --relax-curves: a triangle of one part with a tet on
// one side only). Such a result is run once more with -Y/2; when that does not conform either,
// it is a failure, so that the caller tries its fallback surface and no mesh with a gap or an
// overlap at an interface is passed on.
// The test hook LABELMESH_TEST_TETGEN_DROPS_FACE (tetgen_driver.h): removes a tet that has the
// corners of surface triangle 0 (the one behind it, or in front).
void drop_a_tet_of_triangle_zero(const SurfaceMesh& surface, TetMesh& mesh) {
  const Triangle& tr = surface.triangles[0];
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    int corners = 0;
    for (std::int32_t v : mesh.tets[t])
      for (std::int32_t s : tr) corners += mesh.points[v] == surface.points[s] ? 1 : 0;
    if (corners == 3) {
      mesh.tets.erase(mesh.tets.begin() + static_cast<std::ptrdiff_t>(t));
      mesh.labels.erase(mesh.labels.begin() + static_cast<std::ptrdiff_t>(t));
      return;
    }
  }
}

StatusOr<TetMesh> tetrahedralize_checked(const SurfaceMesh& surface, const TetrahedralizeOptions& options,
                                         TetrahedralizeReport* report, const ProgressCallback& progress,
                                         std::vector<std::int32_t>* source_point) {
  TetrahedralizeReport local;
  TetrahedralizeReport& r = report ? *report : local;
  StatusOr<TetMesh> result = tetrahedralize_whole(surface, options, &r, progress, source_point, false);
  if (!result.ok() || !options.preserve_surface) return result;
  if (internal::test_hook("LABELMESH_TEST_TETGEN_DROPS_FACE")) drop_a_tet_of_triangle_zero(surface, *result);
  const std::string bad = internal::check_conformity(surface, *result);
  if (bad.empty()) return result;
  if (r.steiner_rule_retries > 0) return tetgen_failed("TetGen did not keep the surface (" + bad + "), with -Y/2");
  if (source_point) source_point->clear();
  result = tetrahedralize_whole(surface, options, &r, progress, source_point, true);
  if (result.ok() && internal::test_hook("LABELMESH_TEST_TETGEN_DROPS_FACE")) drop_a_tet_of_triangle_zero(surface, *result);
  if (!result.ok())
    return tetgen_failed("TetGen did not keep the surface (" + bad + "), and with -Y/2: " + result.status().message());
  if (std::string again = internal::check_conformity(surface, *result); !again.empty())
    return tetgen_failed("TetGen did not keep the surface (" + bad + "; with -Y/2: " + again + ")");
  r.nonconforming_retries = 1;
  return result;
}

// The labels of `surface` in parts of about part_triangles boundary triangles each (a triangle
// counts for both its materials), cut along the longest axis by label centroid so that the parts'
// shared interfaces stay small. Depends on the surface only. Fewer than 2 parts: empty.
std::vector<std::vector<Label>> label_parts(const SurfaceMesh& surface, std::int64_t part_triangles) {
  std::map<Label, std::pair<std::int64_t, Vec3>> per;  // triangles, centroid sum
  Vec3 lo = surface.points[surface.triangles[0][0]], hi = lo;
  std::int64_t total = 0;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const Triangle& tr = surface.triangles[t];
    Vec3 c{0, 0, 0};
    for (std::int32_t v : tr)
      for (int a = 0; a < 3; ++a) {
        c[a] += surface.points[v][a] / 3;
        lo[a] = std::min(lo[a], surface.points[v][a]);
        hi[a] = std::max(hi[a], surface.points[v][a]);
      }
    for (Label l : surface.labels[t]) {
      if (l == 0) continue;
      auto& e = per[l];
      ++e.first;
      for (int a = 0; a < 3; ++a) e.second[a] += c[a];
      ++total;
    }
  }
  const std::int64_t k = (total + part_triangles - 1) / std::max<std::int64_t>(part_triangles, 1);
  if (k < 2 || per.size() < 2) return {};
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  std::vector<std::pair<double, Label>> order;
  for (const auto& [l, e] : per) order.push_back({e.second[axis] / static_cast<double>(e.first), l});
  std::sort(order.begin(), order.end());
  std::vector<std::vector<Label>> parts(1);
  std::int64_t seen = 0;
  for (const auto& [x, l] : order) {
    const std::int64_t n = per.at(l).first;
    if (!parts.back().empty() && static_cast<double>(seen) >= static_cast<double>(total) * parts.size() / k) parts.emplace_back();
    parts.back().push_back(l);
    seen += n;
  }
  if (parts.size() < 2) return {};
  for (auto& p : parts) std::sort(p.begin(), p.end());
  return parts;
}

// The closed surface of the labels in `keep` alone: their triangles, with every other label
// made background (such a triangle is turned to face away from its kept label).
SurfaceMesh part_surface(const SurfaceMesh& surface, const std::vector<Label>& keep) {
  SurfaceMesh part;
  part.points = surface.points;
  auto kept = [&](Label l) { return l != 0 && std::binary_search(keep.begin(), keep.end(), l); };
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const LabelPair& lp = surface.labels[t];
    const bool k0 = kept(lp[0]), k1 = kept(lp[1]);
    if (!k0 && !k1) continue;
    Triangle tr = surface.triangles[t];
    LabelPair out = lp;
    if (k0 && !k1) {
      out = {lp[0], 0};
    } else if (!k0 && k1) {
      out = {lp[1], 0};
      std::swap(tr[1], tr[2]);
    }
    part.triangles.push_back(tr);
    part.labels.push_back(out);
  }
  return part;
}

}  // namespace

StatusOr<TetMesh> tetrahedralize(const SurfaceMesh& surface, const TetrahedralizeOptions& options,
                                 TetrahedralizeReport* report, const ProgressCallback& progress) {
  LABELMESH_RETURN_IF_ERROR(check_options(options));
  const bool split = options.preserve_surface && options.part_triangles > 0 && !surface.triangles.empty() &&
                     surface.labels.size() == surface.triangles.size() &&
                     static_cast<std::int64_t>(surface.triangles.size()) > options.part_triangles;
  if (!split) return tetrahedralize_checked(surface, options, report, progress, nullptr);
  for (const Triangle& tr : surface.triangles)
    for (std::int32_t v : tr)
      if (v < 0 || v >= static_cast<std::int64_t>(surface.points.size()))
        return InvalidInput("tetrahedralize: triangle vertex id out of range");
  const std::vector<std::vector<Label>> parts = label_parts(surface, options.part_triangles);
  if (parts.empty()) return tetrahedralize_checked(surface, options, report, progress, nullptr);

  // Each part on its own, at the same time (TetGen runs in a child process per part). Under
  // AddressSanitizer one after another: its allocator is not fork-safe while other threads
  // allocate (a child forked then hangs in its first malloc; glibc's malloc locks its arenas
  // around fork), so TetGen runs in this process there (tetgen_driver.cpp), and its global
  // state allows one run at a time. The parts and the result do not depend on this.
  int threads = options.threads;
#if defined(__SANITIZE_ADDRESS__)
  threads = 1;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  threads = 1;
#endif
#endif
  if (progress) progress(0.0);
  const auto n = static_cast<std::int64_t>(parts.size());
  std::vector<StatusOr<TetMesh>> results(static_cast<std::size_t>(n), StatusOr<TetMesh>(TetMesh{}));
  std::vector<TetrahedralizeReport> reports(static_cast<std::size_t>(n));
  std::vector<std::vector<std::int32_t>> sources(static_cast<std::size_t>(n));
  core::parallel_for_chunks(0, n, 1, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t i = b; i < e; ++i) {
      const SurfaceMesh part = part_surface(surface, parts[i]);
      results[i] = tetrahedralize_checked(part, options, &reports[i], {}, &sources[i]);
    }
  });
  for (std::int64_t i = 0; i < n; ++i) {
    if (!results[i].ok()) {
      return Status(results[i].status().code(), "part " + std::to_string(i + 1) + " of " + std::to_string(n) +
                                                    " (labels " + std::to_string(parts[i].front()) + ".." +
                                                    std::to_string(parts[i].back()) + "): " +
                                                    results[i].status().message());
    }
  }
  // Merged: the surface points first (ascending surface id), then each part's Steiner points.
  TetMesh merged;
  std::vector<std::int32_t> global(surface.points.size(), -1);
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int32_t src : sources[i])
      if (src >= 0) global[src] = 0;
  for (std::size_t v = 0; v < global.size(); ++v) {
    if (global[v] < 0) continue;
    global[v] = static_cast<std::int32_t>(merged.points.size());
    merged.points.push_back(surface.points[v]);
  }
  for (std::int64_t i = 0; i < n; ++i) {
    const TetMesh& m = *results[i];
    std::vector<std::int32_t> id(m.points.size());
    for (std::size_t v = 0; v < m.points.size(); ++v) {
      if (sources[i][v] >= 0) {
        id[v] = global[sources[i][v]];
      } else {
        id[v] = static_cast<std::int32_t>(merged.points.size());
        merged.points.push_back(m.points[v]);
      }
    }
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
      Tet tet = m.tets[t];
      for (auto& x : tet) x = id[x];
      merged.tets.push_back(tet);
      merged.labels.push_back(m.labels[t]);
    }
  }
  if (report) {
    *report = reports[0];
    std::int64_t used = 0;
    for (std::int32_t g : global) used += g >= 0 ? 1 : 0;
    report->input_points = used;  // the surface's, each once (a shared interface is in two parts)
    report->input_triangles = static_cast<std::int64_t>(surface.triangles.size());
    report->regions = report->holes = report->relabelled_tets = report->steiner_rule_retries = 0;
    report->nonconforming_retries = 0;
    for (const auto& r : reports) {
      report->regions += r.regions;
      report->holes += r.holes;
      report->relabelled_tets += r.relabelled_tets;
      report->steiner_rule_retries += r.steiner_rule_retries;
      report->nonconforming_retries += r.nonconforming_retries;
    }
    report->parts = n;
  }
  if (progress) progress(1.0);
  return merged;
}

}  // namespace labelmesh::tetra
