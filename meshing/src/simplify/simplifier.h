// The simplifier's state and steps (meshing/src/simplify.cpp: the collapse loop; classify.cpp:
// vertex classification, quadrics and the initial heap). Internal to meshing.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "labelmesh/meshing/simplify.h"
#include "labelmesh/meshing/wedge_order.h"
#include "geometry.h"
#include "quad_heap.h"
#include "quadric.h"
#include "tri_tri.h"
#include "triangle_grid.h"

namespace labelmesh::meshing::simplify_detail {

inline std::uint64_t pair_key(const LabelPair& p) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(p[0])) << 32) |
         static_cast<std::uint32_t>(p[1]);
}

struct Placement {
  std::int32_t keep = -1, remove = -1;
  Vec3 p{0, 0, 0};
  double cost = 0;  // quadric value at p
  double error = 0;  // mm, sqrt(cost / area weight)
};

enum class Verdict { kOk, kTopology, kGeometry, kIntersection, kError };

// What the block-wise driver (simplify_blocks.cpp) passes through a run besides the mesh:
// per point, an id that follows the points through compaction, and the quadrics with their area
// weights. quadrics_in, when not empty, replaces the quadrics classify() computes (a second run
// on blocks already simplified keeps measuring against the original planes); a slab, for a block's
// run, keeps every moved vertex in the block's slab; after the run
// point_ids, quadrics_out and weights_out hold one entry per remaining point.
struct Carry {
  // A block's slab, [slab_lo, slab_hi) along `axis` (-1: no slab): no vertex is placed outside.
  int axis = -1;
  double slab_lo = 0, slab_hi = 0;
  std::vector<std::int32_t> point_ids;
  std::vector<Quadric> quadrics_in, quadrics_out;
  std::vector<double> weights_in, weights_out;
  // Deviation guard (SimplifyOptions::max_deviation): where the original points are (the surface
  // before any block ran, unchanged while the runs last; it must be set for a run that carries
  // them out); per point, the original points it stands for, as indices into *original_points
  // (CSR: offsets has one entry per point plus one), and the bound on their distance to its star.
  // Empty _in: every point stands for itself (point_ids[v], or v without ids). Indices, not
  // positions: 4 bytes per original point, not 24 (the atlas phantom's 6.8 M points were 163 MB
  // in the last run, and twice that while the slabs' lists were merged).
  const std::vector<Vec3>* original_points = nullptr;
  std::vector<std::int64_t> originals_offsets_in, originals_offsets_out;
  std::vector<std::int32_t> originals_in, originals_out;
  std::vector<float> deviation_in, deviation_out;
  // With SimplifyOptions::check_self_intersections: when set, the per-collapse search runs only
  // for collapses whose changed triangles' box meets one of these boxes (where an earlier
  // attempt of the same run crossed itself; blocks.cpp checks the result as a whole).
  const std::vector<Box>* search_zones = nullptr;
};

class Simplifier {
 public:
  Simplifier(SurfaceMesh& mesh, const SimplifyOptions& options, Carry* carry = nullptr)
      : m_(mesh), o_(options), P_(mesh.points), T_(mesh.triangles), carry_(carry) {}

  SimplifyReport run(const ProgressCallback& progress);

 private:
  void rebuild_stars();
  void classify();
  void rebuild_grid();
  void gather_star(std::int32_t v, std::vector<std::int32_t>& out) const {
    out.clear();
    const std::int64_t b = star_begin_[v], e = b + star_size_[v];
    for (std::int64_t k = b; k < e; ++k) {
      const std::int32_t t = refs_[k];
      if (alive_[t]) out.push_back(t);
    }
  }
  static bool has(const Triangle& t, std::int32_t v) { return t[0] == v || t[1] == v || t[2] == v; }
  bool placement(std::int32_t a, std::int32_t b, Placement& out) const;
  void push_edge(std::int32_t a, std::int32_t b, bool ordered);
  // Is (a, b) an edge of a junction curve or crease (so curve vertices may collapse along it)?
  bool feature_edge(std::int32_t a, std::int32_t b) const {
    return (kind_[a] == kCurve && (curve_nb_[a][0] == b || curve_nb_[a][1] == b)) ||
           (kind_[b] == kCurve && (curve_nb_[b][0] == a || curve_nb_[b][1] == a));
  }
  Verdict check(Placement& pl);
  void init_small_pieces();
  double side_vol6(std::int32_t side, const Vec3& a, const Vec3& b, const Vec3& c) const;
  bool small_pieces_keep_volume();
  void preserve_volume(Placement& pl) const;
  void apply(const Placement& pl);
  bool intersects_nearby();
  bool wedges_ok(std::int32_t r, std::int32_t k, const Vec3& p);
  bool planar_collapse(const Placement& pl) const;
  bool sizes_ok(const Placement& pl) const;
  // Deviation guard (simplify/deviation.cpp).
  void init_deviation();
  bool deviation_ok(const Placement& pl);
  void apply_deviation(const Placement& pl);
  void carry_deviation_out(const std::vector<std::int32_t>& remap, std::int32_t points);
  void compact(SimplifyReport& report);

  SurfaceMesh& m_;
  const SimplifyOptions& o_;
  std::vector<Vec3>& P_;
  std::vector<Triangle>& T_;
  Carry* carry_ = nullptr;

  std::vector<std::uint8_t> alive_;
  std::int64_t alive_count_ = 0;
  std::vector<std::int64_t> star_begin_;
  std::vector<std::int32_t> star_size_;
  std::vector<std::int32_t> refs_;
  std::size_t refs_rebuild_at_ = 0;

  std::vector<std::uint8_t> kind_, removed_;
  std::vector<std::array<std::int32_t, 2>> curve_nb_;  // curve vertices: their two curve neighbours
  std::vector<std::uint32_t> version_;
  std::vector<Quadric> quadric_;
  std::vector<double> weight_;  // area (mm^2) behind each vertex's face quadrics
  std::vector<double> size_;    // sizing mode: each vertex's target edge length (0 = none)
  bool sizing_ = false;

  QuadHeap heap_;

  // Deviation guard: every original point (the input's vertices, or what a carried run was
  // given) belongs to one vertex, at first its own; a removed vertex's go to the vertex it
  // collapses into. A collapse is made only when every original point stays within
  // max_deviation of the star of its vertex. dv_[v].bound bounds its distance from above; it
  // grows by how far the changed triangles of its star moved, and is measured exactly (and
  // reset) only when that bound would pass the limit.
  bool deviation_ = false;
  // Per original point of this run: its position, the next point in the same vertex's list (-1 at
  // the end) and its index in the carry's original_points (or its own point id). Side by side, so
  // that walking a list costs one cache miss per point, not three (index, position, link): the
  // guard was a third of cgal_liver's simplification, and its walks mostly waited on those loads.
  // 32 bytes per point where the ids and links took 8; a run without a carry no longer copies its
  // points apart (24 bytes).
  struct Original {
    Vec3 p;
    std::int32_t next = -1;
    std::int32_t id = -1;
  };
  std::vector<Original> orig_;
  const Vec3& orig_pos(std::int32_t o) const { return orig_[static_cast<std::size_t>(o)].p; }
  // Per vertex: its list's first and last point, the first one's position (a contiguous copy,
  // for the new position's check) and the bound (mm): one cache miss where four arrays took up
  // to four.
  struct DevVertex {
    Vec3 head_pos{0, 0, 0};
    float bound = 0;
    std::int32_t head = -1, tail = -1;
  };
  std::vector<DevVertex> dv_;
  std::vector<double> shift_;                         // per new_tris_: how far its old triangle was from it
  std::vector<std::pair<std::int32_t, float>> dev_new_;  // check() -> apply(): new bounds
  std::vector<std::int32_t> dev_star_, dev_tris_;
  std::vector<std::array<Vec3, 3>> dev_q_;
  std::vector<Triangle> renamed_;  // wedges_ok: new_tris_ with the removed vertex renamed
  std::vector<std::pair<Vec3, double>> balls_;  // measure(): per star triangle, a ball holding it
  std::vector<double> dev_shift_, vanished_;

  TriangleGrid grid_;
  // Per triangle, its vertex ids and positions side by side (kept current for live triangles):
  // a candidate of an intersection query costs one cache miss, not four.
  struct TriRecord {
    std::array<Vec3, 3> p;
    Triangle v;
  };
  std::vector<TriRecord> rec_;
  std::size_t grid_rebuild_at_ = 0;
  std::int64_t grid_rebuild_alive_ = 0;
  std::vector<std::int32_t> excluded_;  // triangles of the stars of the collapsing edge

  // Work buffers reused across collapses.
  std::vector<std::int32_t> star_r_, star_k_, on_edge_, opposite_, nb_r_, nb_k_, common_;
  std::vector<std::uint64_t> keys_old_, keys_new_;
  std::vector<std::int32_t> new_tris_;            // triangles of the new star of k
  // Small closed pieces (simplify.cpp, small_pieces_keep_volume): per triangle side its piece
  // (-1: not a small piece), per piece six times its volume about its origin; the volume
  // changes the collapse being checked would make.
  std::vector<std::int32_t> piece_of_side_;
  std::vector<double> piece_vol6_;
  std::vector<Vec3> piece_origin_;
  std::vector<std::pair<std::int32_t, double>> piece_delta_;
  std::int32_t pl_remove_ = -1;
  std::vector<EdgeFanEntry> fan_;                 // wedges_ok: one edge's fan
  std::vector<std::int32_t> fan_star_, fan_nb_;   // wedges_ok: a star and the new star's vertices
  std::vector<std::uint8_t> new_changed_;         // per new_tris_: geometry changed
  std::vector<std::array<Vec3, 3>> new_pos_;      // per new_tris_: positions after the collapse
  std::vector<Box> new_box_;
  std::vector<std::int32_t> candidates_;
  std::vector<TriGeo> candidate_geo_, new_geo_;  // grown, never shrunk (no fresh memory)
  std::vector<Triangle> new_ids_;
  std::vector<std::uint8_t> candidate_state_, overlap_;
  std::vector<float> cand_box_[6];  // candidates' grid boxes: lo x, y, z, hi x, y, z
  std::int32_t removed_id_ = -1, keep_id_ = -1;

  double cos_max_normal_ = 0, cos_min_angle_ = 1;
  SimplifyReport report_;
};
}  // namespace labelmesh::meshing::simplify_detail
