// The sliver pass. Overview:
// 1. The background around the regions (outside and cavities) is filled with tets up to a box
//    (background_fill.cpp), so that region tets + background tets triangulate a convex domain:
//    CGAL's Triangulation_3 needs all cells of the convex hull, and the infinite cells built on
//    the box's boundary are then geometrically valid.
// 2. CGAL::build_triangulation (Mesh_3/tet_soup_to_c3t3.h, what CGAL's own .mesh reader uses)
//    makes a Tetrahedral_remeshing::Remeshing_triangulation_3 from points and cells, with the
//    label as subdomain index and 0 for the background.
// 3. CGAL::tetrahedral_isotropic_remeshing with remesh_boundaries(false): facets between cells
//    of different subdomains (every surface triangle) and their vertices are not modified; only
//    selected cells (near bad tets, decided by position so that cells made by splits inherit it)
//    are split, collapsed, flipped and smoothed.
// 4. The result is read back and checked independently of CGAL (orientation, every surface
//    triangle a face between its two labels, per-label volume); the input is kept otherwise.
#include "labelmesh/tetra/sliver_pass.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_3/tet_soup_to_c3t3.h>
#include <CGAL/Tetrahedral_remeshing/Remeshing_triangulation_3.h>
#include <CGAL/tetrahedral_remeshing.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "background_fill.h"
#include "conformity.h"
#include "sliver_insertion.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::tetra {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Tr = CGAL::Tetrahedral_remeshing::Remeshing_triangulation_3<K>;

// Grid cells (size h) within r of the centroid of a bad tet.
struct Selection {
  double h = 1;
  std::shared_ptr<std::unordered_set<std::uint64_t>> marked;  // empty pointer: all selected
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    auto u = [](std::int64_t x) { return static_cast<std::uint64_t>(x + (1 << 20)) & 0x1FFFFF; };
    return u(i) | (u(j) << 21) | (u(k) << 42);
  }
  bool contains(double x, double y, double z) const {
    if (!marked) return true;
    return marked->count(key(static_cast<std::int64_t>(std::floor(x / h)), static_cast<std::int64_t>(std::floor(y / h)),
                             static_cast<std::int64_t>(std::floor(z / h)))) > 0;
  }
};

// CGAL 5.5 calls the selector as a functor on cells, also on cells made by its own operations.
struct CellSelector {
  typedef Tr::Cell_handle argument_type;
  typedef bool result_type;
  Selection selection;
  bool operator()(const Tr::Cell_handle c) const {
    if (c->subdomain_index() == 0) return false;
    double x = 0, y = 0, z = 0;
    for (int i = 0; i < 4; ++i) {
      const auto& p = c->vertex(i)->point();
      x += p.x();
      y += p.y();
      z += p.z();
    }
    return selection.contains(x / 4, y / 4, z / 4);
  }
};

double score(double min_dihedral, double max_dihedral) { return std::min(min_dihedral, 180.0 - max_dihedral); }

// One pass over a mesh's tets (tet_shape's angles are most of it), in parallel chunks of 32,768
// tets combined in chunk order, so the same for any thread count. `labels`: sorted, distinct.
struct TetScan {
  std::vector<double> volume;                     // per entry of `labels`
  double min_all = 180, max_all = 0;              // over every tet
  double min_positive = 180, max_positive = 0;    // over positive tets, as measure_tets
  std::int64_t bad = 0;                           // outside the options' dihedral bounds
  std::int64_t unknown = -1;                      // the first tet whose label `labels` has not
  std::vector<Vec3> bad_centroids;                // with keep_bad
  std::vector<double> lengths;                    // with keep_lengths: six per tet
};

std::ptrdiff_t index_of(const std::vector<Label>& labels, Label l) {
  auto it = std::lower_bound(labels.begin(), labels.end(), l);
  return it != labels.end() && *it == l ? it - labels.begin() : -1;
}

TetScan scan_tets(const TetMesh& m, const std::vector<Label>& labels, const SliverPassOptions& options, bool keep_bad,
                  bool keep_lengths) {
  constexpr std::int64_t kChunk = 1 << 15;
  const auto n = static_cast<std::int64_t>(m.tets.size());
  std::vector<TetScan> chunks(static_cast<std::size_t>((n + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t ci) {
    TetScan& out = chunks[static_cast<std::size_t>(ci)];
    out.volume.assign(labels.size(), 0.0);
    for (std::int64_t i = b; i < e; ++i) {
      const Tet& t = m.tets[static_cast<std::size_t>(i)];
      const TetRange sh = tet_range(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]);
      const std::ptrdiff_t l = index_of(labels, m.labels[static_cast<std::size_t>(i)]);
      if (l < 0) {
        out.unknown = i;
        return;
      }
      out.volume[static_cast<std::size_t>(l)] += sh.volume;
      out.min_all = std::min(out.min_all, sh.min_dihedral_deg);
      out.max_all = std::max(out.max_all, sh.max_dihedral_deg);
      if (sh.volume > 0) {
        out.min_positive = std::min(out.min_positive, sh.min_dihedral_deg);
        out.max_positive = std::max(out.max_positive, sh.max_dihedral_deg);
      }
      for (int a = 0; a < 4 && keep_lengths; ++a)
        for (int c = a + 1; c < 4; ++c) {
          const Vec3 &p = m.points[t[a]], &q = m.points[t[c]];
          out.lengths.push_back(std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])));
        }
      if (sh.min_dihedral_deg < options.min_dihedral_deg || sh.max_dihedral_deg > options.max_dihedral_deg) {
        ++out.bad;
        if (keep_bad) {
          Vec3 c{0, 0, 0};
          for (int k = 0; k < 4; ++k)
            for (int a = 0; a < 3; ++a) c[a] += m.points[t[k]][a] / 4;
          out.bad_centroids.push_back(c);
        }
      }
    }
  });
  TetScan all;
  all.volume.assign(labels.size(), 0.0);
  for (TetScan& c : chunks) {
    for (std::size_t l = 0; l < labels.size(); ++l) all.volume[l] += c.volume[l];
    all.min_all = std::min(all.min_all, c.min_all);
    all.max_all = std::max(all.max_all, c.max_all);
    all.min_positive = std::min(all.min_positive, c.min_positive);
    all.max_positive = std::max(all.max_positive, c.max_positive);
    all.bad += c.bad;
    all.lengths.insert(all.lengths.end(), c.lengths.begin(), c.lengths.end());
    all.bad_centroids.insert(all.bad_centroids.end(), c.bad_centroids.begin(), c.bad_centroids.end());
    if (c.unknown >= 0) {
      all.unknown = c.unknown;
      break;
    }
    c = TetScan{};
  }
  return all;
}

}  // namespace

StatusOr<TetMesh> remove_slivers(const SurfaceMesh& surface, const TetMesh& tets, const SliverPassOptions& options,
                                 SliverPassReport* report) {
  if (options.rounds < 1) return InvalidArgument("remove_slivers: rounds must be >= 1");
  if (options.iterations < 1) return InvalidArgument("remove_slivers: iterations must be >= 1");
  if (!(options.target_edge_length >= 0)) return InvalidArgument("remove_slivers: target_edge_length must be >= 0");
  if (tets.tets.empty()) return InvalidInput("remove_slivers: no tets");
  SliverPassReport local;
  SliverPassReport& r = report ? *report : local;
  r = SliverPassReport{};
  r.tets_before = static_cast<std::int64_t>(tets.tets.size());
  std::vector<std::array<std::int32_t, 3>> surface_faces;
  if (std::string bad = internal::check_conformity(surface, tets, &surface_faces); !bad.empty()) {
    // TetGen does not always keep every surface triangle as a face (itk_KmeansT1PrelimSeg, 10k
    // pieces): the pass then has no surface to keep, and leaves the tets as they are.
    r.kept_input = true;
    r.note = "skipped: the input tets do not conform to the surface (" + bad + ")";
    r.tets_after = r.tets_before;
    return tets;
  }

  // Bad tets and the target edge length.
  // The edge lengths only set CGAL's target (their median); the insertion does not need them.
  const bool cgal = options.method != SliverMethod::kInsertion;
  // Volume per label, over the input's distinct labels (any int32 value; a label indexes nothing).
  std::vector<Label> labels;
  {
    std::set<Label> distinct;  // runs of one label are the rule: one set lookup per run
    for (std::size_t i = 0; i < tets.labels.size(); ++i)
      if (i == 0 || tets.labels[i] != tets.labels[i - 1]) distinct.insert(tets.labels[i]);
    labels.assign(distinct.begin(), distinct.end());
  }
  TetScan input = scan_tets(tets, labels, options, /*keep_bad=*/true, /*keep_lengths=*/cgal);
  const std::vector<double> volume_before = std::move(input.volume);
  const double min_before = input.min_all, max_before = input.max_all;
  const std::vector<Vec3> bad_centroids = std::move(input.bad_centroids);
  std::vector<double> lengths = std::move(input.lengths);
  r.min_dihedral_before = r.min_dihedral_after = min_before;
  r.max_dihedral_before = r.max_dihedral_after = max_before;
  r.bad_before = static_cast<std::int64_t>(bad_centroids.size());
  r.tets_after = r.tets_before;
  r.bad_after = r.bad_before;
  if (bad_centroids.empty()) {
    r.kept_input = true;
    r.note = "no bad tets";
    r.surface_faces = std::move(surface_faces);
    return tets;
  }
  double target = options.target_edge_length;
  if (cgal && !(target > 0)) {
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    target = lengths[lengths.size() / 2];
  }
  lengths.clear();
  lengths.shrink_to_fit();

  TetMesh result;
  if (!cgal) {
    result = tets;
    internal::InsertionOptions io;
    io.min_dihedral_deg = options.min_dihedral_deg;
    io.max_dihedral_deg = options.max_dihedral_deg;
    io.rounds = options.rounds;
    const internal::InsertionReport ir = internal::insert_steiner_points(result, surface_faces, io);
    r.points_added = ir.replaced;
  } else {
  Selection selection;
  selection.h = target;
  if (options.radius_edges > 0) {
    selection.marked = std::make_shared<std::unordered_set<std::uint64_t>>();
    const int reach = static_cast<int>(std::ceil(options.radius_edges));
    for (const Vec3& c : bad_centroids) {
      const std::int64_t i0 = static_cast<std::int64_t>(std::floor(c[0] / target)),
                         j0 = static_cast<std::int64_t>(std::floor(c[1] / target)),
                         k0 = static_cast<std::int64_t>(std::floor(c[2] / target));
      for (int di = -reach; di <= reach; ++di)
        for (int dj = -reach; dj <= reach; ++dj)
          for (int dk = -reach; dk <= reach; ++dk)
            if (di * di + dj * dj + dk * dk <= reach * reach) selection.marked->insert(Selection::key(i0 + di, j0 + dj, k0 + dk));
    }
  }

  // Background fill, merged with the region tets by position (-Y keeps surface points bit-exact).
  LABELMESH_ASSIGN_OR_RETURN(TetMesh fill, internal::fill_background(surface));
  r.background_tets = static_cast<std::int64_t>(fill.tets.size());
  std::vector<Vec3> points = tets.points;
  std::map<Vec3, std::int32_t> by_position;
  for (std::size_t i = 0; i < points.size(); ++i) by_position.emplace(points[i], static_cast<std::int32_t>(i));
  std::vector<std::int32_t> fill_id(fill.points.size());
  for (std::size_t i = 0; i < fill.points.size(); ++i) {
    auto [it, inserted] = by_position.emplace(fill.points[i], static_cast<std::int32_t>(points.size()));
    if (inserted) points.push_back(fill.points[i]);
    fill_id[i] = it->second;
  }

  try {
    std::vector<Tr::Point> cgal_points;
    cgal_points.reserve(points.size());
    for (const Vec3& p : points) cgal_points.emplace_back(p[0], p[1], p[2]);
    std::vector<std::array<int, 5>> cells;
    cells.reserve(tets.tets.size() + fill.tets.size());
    for (std::size_t t = 0; t < tets.tets.size(); ++t) {
      const Tet& v = tets.tets[t];
      if (tets.labels[t] <= 0) return InvalidInput("remove_slivers: tets must have labels > 0");
      cells.push_back({v[0], v[1], v[2], v[3], tets.labels[t]});
    }
    for (const Tet& v : fill.tets) cells.push_back({fill_id[v[0]], fill_id[v[1]], fill_id[v[2]], fill_id[v[3]], 0});
    Tr tr;
    std::vector<Tr::Vertex_handle> handles;
    const std::map<std::array<int, 3>, Tr::Cell::Surface_patch_index> no_patches;
    if (!CGAL::build_triangulation<Tr, false>(tr, cgal_points, cells, no_patches, handles, false, false))
      return InternalError("remove_slivers: the region and background tets do not form a valid triangulation");
    cgal_points.clear();
    cells.clear();

    CellSelector selector{selection};
    CGAL::tetrahedral_isotropic_remeshing(tr, target,
                                          CGAL::parameters::remesh_boundaries(false)
                                              .number_of_iterations(static_cast<unsigned>(options.iterations))
                                              .cell_is_selected_map(selector));

    std::map<Tr::Vertex_handle, std::int32_t> ids;
    for (auto c : tr.finite_cell_handles()) {
      if (c->subdomain_index() == 0) continue;
      Tet tet;
      for (int k = 0; k < 4; ++k) {
        auto [it, inserted] = ids.emplace(c->vertex(k), static_cast<std::int32_t>(result.points.size()));
        if (inserted) {
          const auto& p = c->vertex(k)->point();
          result.points.push_back({p.x(), p.y(), p.z()});
        }
        tet[k] = it->second;
      }
      result.tets.push_back(tet);
      result.labels.push_back(c->subdomain_index());
    }
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::kTetgenFailed, "out of memory in the sliver pass");
  } catch (const std::exception& e) {
    return InternalError(std::string("remove_slivers: CGAL failed: ") + e.what());
  }
  }  // CGAL

  // Independent checks, and keep the result only when its worst angle is better.
  auto keep_input = [&](std::string why) -> StatusOr<TetMesh> {
    r.kept_input = true;
    r.note = std::move(why);
    r.surface_faces = std::move(surface_faces);  // the input's, checked above
    r.tets_after = r.tets_before;
    r.bad_after = r.bad_before;
    r.min_dihedral_after = min_before;
    r.max_dihedral_after = max_before;
    return tets;
  };
  std::vector<std::array<std::int32_t, 3>> result_faces;
  if (std::string bad = internal::check_conformity(surface, result, &result_faces); !bad.empty())
    return keep_input("remeshed tets rejected: " + bad);
  // One pass over the result: volume per label, worst angles (over positive tets, as
  // measure_tets), and the bad count.
  const TetScan after = scan_tets(result, labels, options, /*keep_bad=*/false, /*keep_lengths=*/false);
  if (after.unknown >= 0)
    return keep_input("remeshed tets rejected: a tet has label " +
                      std::to_string(result.labels[static_cast<std::size_t>(after.unknown)]) + ", which the input has not");
  const std::vector<double>& volume_after = after.volume;
  const double min_after = after.min_positive, max_after = after.max_positive;
  const std::int64_t bad_after = after.bad;
  for (std::size_t l = 0; l < volume_before.size(); ++l) {
    const double v = volume_before[l], w = volume_after[l];
    if (std::abs(w - v) > 1e-9 * std::abs(v))
      return keep_input("remeshed tets rejected: label " + std::to_string(labels[l]) + " volume changed from " +
                        std::to_string(v) + " to " + std::to_string(w) + " mm^3");
  }
  if (score(min_after, max_after) < score(min_before, max_before))
    return keep_input("remeshed tets rejected: the worst dihedral angles got worse (" + std::to_string(min_after) +
                      "/" + std::to_string(max_after) + " deg, " + std::to_string(result.tets.size()) + " tets)");
  r.tets_after = static_cast<std::int64_t>(result.tets.size());
  r.bad_after = bad_after;
  r.min_dihedral_after = min_after;
  r.max_dihedral_after = max_after;
  r.surface_faces = std::move(result_faces);
  return result;
}

}  // namespace labelmesh::tetra
