// The pipeline: each stage is a library call of its module; this file only sequences them, times
// them and gathers the report. Stages:
//   extract   core::extract_surface (paper section 3: Algorithms 1 and 2, node classes)
//   smooth    core::smooth_surface (section 4: constrained windowed sinc / Taubin / Laplacian)
//   validate  meshing::validate_surface, then meshing::repair_self_intersections when smoothing
//             made triangles intersect (smoothing is undone locally, towards the raw surface)
//   simplify  meshing::simplify_surface (section 5: QEM), then validated again
//   tets      tetra::tetrahedralize (TetGen), measured by tetra::measure_tets
//   slivers   tetra::remove_slivers (cavity re-tetrahedralisation around bad tets, or CGAL
//             tetrahedral remeshing; the surface kept)
//   quality   tetra::measure_quality: the report's "quality" section; the hard bound
//             require_min_dihedral_deg is checked after it
//   agreement meshing::agreement_with_tets (or _with_surface): the final output against the input
#include "labelmesh/pipelines/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>

#include "agreement_json.h"
#include "free_memory.h"
#include "labelmesh/core/junction_placement.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/volume_correction.h"
#include "labelmesh/meshing/cap_removal.h"
#include "labelmesh/meshing/edge_split.h"
#include "labelmesh/meshing/junction_welding.h"
#include "labelmesh/meshing/patch_flips.h"
#include "labelmesh/meshing/patch_relaxation.h"
#include "labelmesh/meshing/wedge_opening.h"
#include "labelmesh/meshing/vertex_separation.h"
#include "labelmesh/meshing/deviation_restore.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"
#include "labelmesh/tetra/encroached_edges.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::pipelines {

namespace {

using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

std::string label_name(const LabelTable& table, Label l) {
  auto it = table.find(l);
  if (it != table.end() && !it->second.name.empty()) return it->second.name;
  return l == 0 ? "background" : "label_" + std::to_string(l);
}

const char* class_name(int c) {
  static const char* names[] = {"domain", "interface", "junction", "domain_junction", "frozen"};
  return names[c];
}

json node_class_json(const SurfaceMesh& m) {
  json j = json::object();
  const auto counts = core::node_class_counts(m);
  for (int c = 0; c < 5; ++c) j[class_name(c)] = counts[c];
  return j;
}

// report.json "contacts": what the contact resolution found and changed (the first
// kListedChanges changes in full, with their physical positions).
constexpr std::size_t kListedChanges = 200;
json contact_resolution_json(const core::ContactResolutionReport& r, const LabelVolume& v, const LabelTable& table) {
  json per = json::array();
  for (const auto& [l, n] : r.voxel_change) {
    per.push_back({{"label", l}, {"name", label_name(table, l)}, {"voxels", n}, {"mm3", n * v.voxel_volume()}});
  }
  json listed = json::array();
  for (std::size_t i = 0; i < r.changes.size() && i < kListedChanges; ++i) {
    const auto& c = r.changes[i];
    const Vec3 p = v.index_to_physical(static_cast<double>(c.index[0]), static_cast<double>(c.index[1]),
                                       static_cast<double>(c.index[2]));
    listed.push_back({{"voxel", c.index}, {"position_mm", p}, {"from", c.from}, {"to", c.to}});
  }
  return {{"contacts_before", r.contacts_before},
          {"contacts_after", r.contacts_after},
          {"voxels_changed", r.changes.size()},
          {"voxel_change_per_label", per},
          {"changes", listed},
          {"changes_listed", listed.size()}};
}

json open_edges_json(const std::map<Label, std::int64_t>& open) {
  std::int64_t total = 0;
  json per = json::object();
  for (const auto& [l, n] : open) {
    total += n;
    per[std::to_string(l)] = n;
  }
  return json{{"total", total}, {"per_label", per}};
}

// Runs one stage with timing and callbacks.
class StageRunner {
 public:
  StageRunner(const StageCallbacks& cb, json& timing) : cb_(cb), timing_(timing) {}
  template <class F>
  auto run(const std::string& name, F&& f) {
    if (cb_.begin) cb_.begin(name);
    const auto t0 = Clock::now();
    auto result = f([this, name](double fraction) {
      if (cb_.progress) cb_.progress(name, fraction);
    });
    release_free_memory();  // what the stage freed, before the next one allocates
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    timing_[name] = timing_.value(name, 0.0) + s;
    if (cb_.end) cb_.end(name, s);
    return result;
  }

 private:
  const StageCallbacks& cb_;
  json& timing_;
};

// `how`: how self-intersections were ruled out (or checked) for this surface.
json validation_json(const meshing::ValidationReport& r, const std::string& how) {
  constexpr std::size_t kListedPairs = 100;
  json pairs = json::array();
  for (std::size_t i = 0; i < r.intersecting_pairs.size() && i < kListedPairs; ++i) {
    pairs.push_back({r.intersecting_pairs[i][0], r.intersecting_pairs[i][1]});
  }
  return json{{"self_intersections", how},
              {"self_intersecting_pairs", r.self_intersecting_pairs},
              {"first_pairs", pairs},
              {"degenerate_triangles", r.degenerate_triangles},
              {"wedge_violations", r.wedge_violations.size()}};
}

// Attempts of the junction zip; each retry locks the spots where the last one made a crossing.
constexpr int kZipAttempts = 4;

// Welds coincident junction vertices and collapses edges shorter than `collapse` mm (when
// `weld`), and zips caps into their opposite edges (meshing/junction_welding.h,
// meshing/cap_removal.h), then re-checks the triangles they touched for intersections with exact
// predicates. When there is one, it starts again from the input with the vertices around the
// crossings locked (the weld and the cap removal leave them), up to kZipAttempts times, and
// otherwise undoes the whole step. Returns the report.json section.
StatusOr<json> zip_junctions(SurfaceMesh& surface, double distance, double collapse, bool weld, int threads,
                             StageRunner& stages) {
  const SurfaceMesh before = surface;
  json out = {{"max_distance_mm", distance}};
  if (weld) out["collapse_edges_shorter_mm"] = collapse;
  // Vertices (ids of `before`) around the crossings earlier attempts made: the weld and the cap
  // removal leave them as they are.
  std::vector<std::int32_t> locked;
  std::int64_t made_first = -1;
  for (int attempt = 0; attempt < kZipAttempts; ++attempt) {
    if (attempt > 0) surface = before;
    std::vector<std::int32_t> changed_vertices;
    std::vector<std::int32_t> input_ids;  // per vertex of the zipped surface, its id in `before`
    meshing::CapRemovalOptions co{distance, {}};
    if (weld) {
      meshing::JunctionWeldOptions wo{distance};
      wo.collapse_edges_shorter = collapse;
      wo.locked_vertices = locked;
      auto welded = stages.run("weld", [&](auto) { return meshing::weld_junction_curves(surface, wo); });
      if (!welded.ok()) return welded.status();
      out["weld_pairs_found"] = welded->pairs_found;
      out["vertices_welded"] = welded->vertices_welded;
      out["triangles_cancelled"] = welded->triangles_cancelled;
      out["weld_groups"] = welded->groups_welded;
      out["weld_groups_refused"] = welded->groups_refused;
      out["weld_groups_locked"] = welded->groups_locked;
      out["weld_groups_pinching"] = welded->groups_pinching;
      out["weld_clusters_welded_alone"] = welded->clusters_welded_alone;
      out["short_edges_found"] = welded->short_edges_found;
      out["triangles_collapsed"] = welded->triangles_collapsed;
      changed_vertices = std::move(welded->changed_vertices);
      input_ids = std::move(welded->input_ids);
    }
    // The locks in the welded surface's ids (cap removal adds, moves and removes no vertex).
    for (std::int32_t v : locked) {
      if (input_ids.empty()) {
        co.locked_vertices.push_back(v);
      } else if (auto it = std::lower_bound(input_ids.begin(), input_ids.end(), v); it != input_ids.end() && *it == v) {
        co.locked_vertices.push_back(static_cast<std::int32_t>(it - input_ids.begin()));
      }
    }
    auto caps = stages.run("caps", [&](auto) { return meshing::remove_caps(surface, co); });
    if (!caps.ok()) return caps.status();
    out["caps_found"] = caps->caps_found;
    out["caps_removed"] = caps->caps_removed;
    out["caps_kept"] = caps->caps_kept;
    out["triangles_split"] = caps->triangles_split;
    std::vector<std::uint8_t> changed(surface.points.size(), 0);
    for (auto v : changed_vertices) changed[v] = 1;
    for (auto v : caps->changed_vertices) changed[v] = 1;
    std::vector<std::int32_t> subset;
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const Triangle& tr = surface.triangles[t];
      if (changed[tr[0]] || changed[tr[1]] || changed[tr[2]]) subset.push_back(static_cast<std::int32_t>(t));
    }
    const auto crossings = subset.empty() ? std::vector<std::array<std::int32_t, 2>>{}
                                          : meshing::find_self_intersections_among(surface, subset, threads);
    if (made_first < 0) made_first = static_cast<std::int64_t>(crossings.size());
    out["attempts"] = attempt + 1;
    out["locked_vertices"] = locked.size();
    if (crossings.empty()) {
      out["intersecting_pairs_made_first"] = made_first;
      out["undone"] = false;
      out["triangles_after"] = surface.triangles.size();
      return out;
    }
    // Lock the crossing triangles' vertices, and from the second retry on their neighbours too
    // (a weld group's other members, or the caps beside them, may make the crossing again).
    std::vector<std::uint8_t> lock(surface.points.size(), 0);
    for (const auto& pr : crossings)
      for (std::int32_t t : pr)
        for (std::int32_t v : surface.triangles[t]) lock[v] = 1;
    if (attempt > 0) {
      const std::vector<std::uint8_t> core = lock;
      for (const Triangle& tr : surface.triangles)
        if (core[tr[0]] || core[tr[1]] || core[tr[2]])
          for (std::int32_t v : tr) lock[v] = 1;
    }
    for (std::size_t v = 0; v < lock.size(); ++v)
      if (lock[v]) locked.push_back(input_ids.empty() ? static_cast<std::int32_t>(v) : input_ids[v]);
    std::sort(locked.begin(), locked.end());
    locked.erase(std::unique(locked.begin(), locked.end()), locked.end());
  }
  surface = before;
  out["intersecting_pairs_made_first"] = made_first;
  out["undone"] = true;
  out["triangles_after"] = surface.triangles.size();
  return out;
}

// report.json quality.surface.narrowest_wedges: wedges narrower than this, at most this many.
constexpr double kWedgeListDeg = 30;
constexpr std::size_t kWedgeListLength = 20;

bool smoothed_surface(const core::SmoothOptions& so) {
  return so.method != core::SmoothMethod::kNone && so.iterations > 0;
}

// The reasons a global self-intersection check is skipped (stated in report.json).
constexpr const char* kCheckedGlobally = "checked globally (exact predicates)";
constexpr const char* kRawByConstruction =
    "not checked: smoothing is off and the raw surface lies on the voxel lattice, intersection-free by construction";
constexpr const char* kUnchangedSinceRepair =
    "not checked again: unchanged since the global check after smoothing but for repair, the junction zip, the edge flips and the relaxation, whose changes were re-checked locally";
constexpr const char* kGuardedBySimplifier =
    "not checked globally: every collapse (in the simplification's blocks and its last run, outside the zones where a run's first result crossed itself: each run's result, as a whole), edge flip and "
    "relaxation move was tested against its neighbourhood with exact predicates "
    "(simplify_options.check_self_intersections); --full-validation checks globally";

// The tets follow the sizing: a label's largest tet volume is that of the regular tetrahedron of
// its target edge length, where the options set none of their own.
tetra::TetrahedralizeOptions sized_tetra_options(const tetra::TetrahedralizeOptions& options,
                                                 const meshing::EdgeSizing& s) {
  tetra::TetrahedralizeOptions t = options;
  if (!s.enabled()) return t;
  auto regular = [](double l) { return l * l * l / (6.0 * std::sqrt(2.0)); };
  if (t.max_volume <= 0 && s.edge_length > 0) t.max_volume = regular(s.edge_length);
  for (const auto& [l, len] : s.per_label)
    if (!t.max_volume_per_label.count(l)) t.max_volume_per_label[l] = regular(len);
  return t;
}

json sizing_json(const meshing::EdgeSizing& asked, const meshing::EdgeSizing& s, const std::map<Label, double>& thickness,
                 double elements_across, const tetra::TetrahedralizeOptions& t, const json& split) {
  json per = json::array();
  for (const auto& [l, len] : s.per_label) {
    per.push_back({{"label", l}, {"edge_length_mm", len},
                   {"from", asked.per_label.count(l) ? "option" : "thickness"},
                   {"thickness_mm", thickness.count(l) ? thickness.at(l) : 0.0},
                   {"max_tet_volume_mm3", t.max_volume_per_label.count(l) ? t.max_volume_per_label.at(l) : 0.0}});
  }
  return {{"edge_length_mm", s.edge_length},
          {"elements_across", elements_across},
          {"max_tet_volume_mm3", t.max_volume},
          {"per_label", per},
          {"bounds", {meshing::kSizingShortFactor, meshing::kSizingLongFactor}},
          {"split", split}};
}

}  // namespace

namespace {

// The tets' quality as the encroached-edge rounds compare it: the number of tets outside the
// report's bounds, and the worst angle (the smaller of the minimum and 180 - the maximum).
struct TetScore {
  std::int64_t bad = 0;
  double worst = 0, min_deg = 0, max_deg = 0;
};
TetScore score_tets(const TetMesh& tets, double min_deg, double max_deg) {
  TetScore s;
  s.min_deg = 180;
  for (const Tet& v : tets.tets) {
    const tetra::TetRange t = tetra::tet_range(tets.points[v[0]], tets.points[v[1]], tets.points[v[2]], tets.points[v[3]]);
    s.bad += t.min_dihedral_deg < min_deg || t.max_dihedral_deg > max_deg;
    s.min_deg = std::min(s.min_deg, t.min_dihedral_deg);
    s.max_deg = std::max(s.max_deg, t.max_dihedral_deg);
  }
  s.worst = std::min(s.min_deg, 180 - s.max_deg);
  return s;
}

// PipelineOptions::split_encroached_rounds: rounds of mid-point splits of the surface edges that
// bad tets' vertices encroach on, each followed by TetGen and the sliver pass on the split
// surface. Each round starts from the previous one. Among the rounds no worse than the input in
// either the worst angle or the number of bad tets, the best (the worst angle first: FE users
// judge a mesh by its worst element) replaces surface and tets. The rounds stop early once one
// has more than twice the input's bad tets. Returns what each round did.
json split_encroached_edges(SurfaceMesh& surface, TetMesh& tets, const PipelineOptions& options,
                            const tetra::TetrahedralizeOptions& tetra_options) {
  const double lo = options.quality_options.min_dihedral_deg, hi = options.quality_options.max_dihedral_deg;
  const TetScore input = score_tets(tets, lo, hi);
  TetScore best = input, current = input;
  int best_round = 0;
  std::optional<SurfaceMesh> best_surface;
  std::optional<TetMesh> best_tets;
  SurfaceMesh work = surface;
  const TetMesh* work_tets = &tets;
  TetMesh last;
  json rounds = json::array();
  // Only a round no worse than the input in either respect can be kept; among those the worst
  // angle decides, then the number of bad tets.
  auto beats = [&](const TetScore& a, const TetScore& b) {
    if (a.bad > input.bad || a.worst < input.worst - 1e-9) return false;
    return a.worst > b.worst + 1e-9 || (a.worst > b.worst - 1e-9 && a.bad < b.bad);
  };
  for (int round = 1; round <= options.split_encroached_rounds; ++round) {
    const auto edges = tetra::encroached_edges_of_bad_tets(work, *work_tets, lo, hi);
    json r = {{"round", round}, {"encroached_edges", edges.size()}, {"bad_tets_before", current.bad}};
    if (edges.empty()) {
      r["note"] = "no bad tet has an encroached surface edge";
      rounds.push_back(r);
      break;
    }
    auto split = meshing::split_edges(work, edges);
    if (!split.ok()) {
      r["note"] = split.status().message();
      rounds.push_back(r);
      break;
    }
    tetra::TetrahedralizeReport tr;
    auto t2 = tetra::tetrahedralize(work, tetra_options, &tr);
    if (!t2.ok()) {
      r["note"] = "TetGen failed on the split surface: " + t2.status().message();
      rounds.push_back(r);
      break;
    }
    tetra::SliverPassReport sr;
    auto t3 = options.sliver_pass ? tetra::remove_slivers(work, *t2, options.sliver_options, &sr) : std::move(t2);
    if (!t3.ok()) {
      r["note"] = "sliver pass failed on the split surface: " + t3.status().message();
      rounds.push_back(r);
      break;
    }
    last = std::move(t3).value();
    work_tets = &last;
    current = score_tets(last, lo, hi);
    r["edges_split"] = *split;
    r["surface_triangles"] = work.triangles.size();
    r["tets"] = last.tets.size();
    r["bad_tets_after"] = current.bad;
    r["min_dihedral_deg"] = current.min_deg;
    r["max_dihedral_deg"] = current.max_deg;
    rounds.push_back(r);
    if (beats(current, best)) {
      best = current;
      best_round = round;
      best_surface = work;
      best_tets = last;
    } else if (current.bad > 2 * input.bad) {
      // Diverging (seen on real segmentations, where every round doubled the bad tets): further
      // rounds would only cost TetGen runs.
      rounds.back()["note"] = "more than twice the bad tets of the input: no further round";
      break;
    }
  }
  const bool keep = best_round > 0;
  if (keep) {
    surface = std::move(*best_surface);
    tets = std::move(*best_tets);
  }
  return {{"rounds", rounds},
          {"kept_round", keep ? best_round : 0},
          {"bad_tets_before", input.bad},
          {"bad_tets_after", keep ? best.bad : input.bad},
          {"note", keep ? "the tets and surface.vtp are those of the kept round (the splits add points, the surface's shape is unchanged)"
                        : "no round improved the tets without making the worst angle or the number of bad tets worse; the tets without splits are kept"}};
}

StatusOr<PipelineResult> run_stages(const LabelVolume& volume, const LabelTable& table,
                                    const PipelineOptions& options, const StageCallbacks& callbacks,
                                    std::string* failure_report_json) {
  json report;
  json timing = json::object();
  StageRunner stages(callbacks, timing);
  auto fail = [&](Status s) -> StatusOr<PipelineResult> {
    if (failure_report_json) {
      report["timing_seconds"] = timing;
      report["error"] = s.message();
      *failure_report_json = report.dump(2);
    }
    return s;
  };

  if (options.sizing.enabled() && !options.simplify) {
    return fail(InvalidArgument("a target edge length needs the simplification stage (it collapses the short edges): drop --no-simplify"));
  }
  if (!(options.sizing.edge_length >= 0)) return fail(InvalidArgument("the target edge length must be >= 0 mm"));
  for (const auto& [l, v] : options.sizing.per_label) {
    if (l <= 0 || !(v > 0)) {
      return fail(InvalidArgument("target edge length of label " + std::to_string(l) + ": the label must be > 0 and the length > 0 mm"));
    }
  }
  tetra::TetrahedralizeOptions tetra_options = options.tetra_options;
  tetra_options.threads = options.threads;

  // Voxel counts per label, of the input as given.
  std::map<Label, std::int64_t> voxels;
  for (Label l : volume.labels) ++voxels[l];
  const double voxel_volume = volume.voxel_volume();
  const double min_spacing = std::min({volume.spacing[0], volume.spacing[1], volume.spacing[2]});

  // 0. Diagonal-only contacts resolved in a copy of the volume, made only when there are any.
  // Every later stage meshes `labels` (the copy, or the input); the agreement measures the
  // outputs against the input.
  LabelVolume resolved;
  const LabelVolume* labels_ptr = &volume;
  if (options.resolve_contacts) {
    json contacts_json;
    Status cst = stages.run("contacts", [&](auto) -> Status {
      const std::int64_t found = core::count_contacts(volume, options.threads);
      core::ContactResolutionReport cr;
      cr.contacts_before = found;
      if (found > 0) {
        resolved = volume;
        core::ContactResolutionOptions co;
        co.threads = options.threads;
        co.keep_lone_voxels = options.contacts_keep_lone_voxels;
        auto r = core::resolve_contacts(resolved, co);
        if (!r.ok()) return r.status();
        cr = std::move(r).value();
        labels_ptr = &resolved;
      }
      contacts_json = contact_resolution_json(cr, volume, table);
      contacts_json["keep_lone_voxels"] = options.contacts_keep_lone_voxels;
      return Status::Ok();
    });
    if (!cst.ok()) return fail(cst);
    report["contacts"] = contacts_json;
  }
  const LabelVolume& labels = *labels_ptr;

  // 1. Extraction with node classes.
  core::ExtractOptions eo;
  eo.threads = options.threads;
  auto raw_or = stages.run("extract", [&](auto progress) { return core::extract_surface(labels, eo, progress); });
  if (!raw_or.ok()) return fail(raw_or.status());
  SurfaceMesh surface = std::move(raw_or).value();
  const auto raw_volume = core::enclosed_volume_per_label(surface);
  const auto raw_open = core::open_edges_per_label(surface);
  json surface_json;
  surface_json["raw"] = {{"vertices", surface.points.size()},
                         {"triangles", surface.triangles.size()},
                         {"node_classes", node_class_json(surface)},
                         {"open_edges", open_edges_json(raw_open)}};
  report["surface"] = surface_json;

  // 2. Smoothing.
  std::vector<Vec3> raw_points = surface.points;
  core::SmoothOptions so = options.smooth;
  so.threads = options.threads;
  // The feature guard measures in voxels of this volume; vertices stay inside the image.
  so.set_voxel_frame(labels);
  const auto applies = [&](PipelineOptions::Refinement r) {
    return r == PipelineOptions::Refinement::kOn || (r == PipelineOptions::Refinement::kAuto && !options.tets);
  };
  so.contacts_follow_curves = applies(options.contacts_follow_curves);
  report["surface"]["contacts_follow_curves"] = so.contacts_follow_curves;
  const bool place = applies(options.place_domain_junctions) && smoothed_surface(so);
  Status st = stages.run("smooth", [&](auto progress) {
    if (place) so.start_offsets = core::domain_junction_offsets(surface, labels, options.threads);
    return core::smooth_surface(surface, so, progress);
  });
  if (!st.ok()) return fail(st);
  if (place) {
    double sum = 0;
    for (const auto& o : so.start_offsets)
      sum += std::sqrt(o.offset[0] * o.offset[0] + o.offset[1] * o.offset[1] + o.offset[2] * o.offset[2]);
    const double mean = so.start_offsets.empty() ? 0.0 : sum / static_cast<double>(so.start_offsets.size());
    report["surface"]["domain_junction_placement"] = {{"nodes_moved", so.start_offsets.size()},
                                                      {"mean_offset_mm", mean},
                                                      {"mean_offset_voxels", mean / min_spacing}};
  }
  const auto smoothed_volume = core::enclosed_volume_per_label(surface);

  // 3. Validation and repair. The raw surface needs no self-intersection check (it lies on the
  // voxel lattice), so without smoothing this whole step is skipped; the final validation below
  // still checks degenerate triangles, wedge order and open edges.
  const bool smoothed = smoothed_surface(so);
  meshing::ValidateOptions vo;
  vo.threads = options.threads;
  json validation;
  meshing::ValidationReport check;
  if (smoothed || options.full_validation) {
    meshing::ValidateOptions all_pairs = vo;  // repair takes them all: no second global check
    all_pairs.max_reported_pairs = std::numeric_limits<std::size_t>::max();
    check = stages.run("validate", [&](auto) { return meshing::validate_surface(surface, all_pairs); });
    validation["after_smoothing"] = validation_json(check, kCheckedGlobally);
  } else {
    validation["after_smoothing"] = {{"self_intersections", kRawByConstruction}};
  }
  if (check.self_intersecting_pairs > 0 || !check.wedge_violations.empty()) {
    if (!options.repair) {
      report["surface"]["validation"] = validation;
      return fail(Status(StatusCode::kValidationFailed,
                         "smoothing created " + std::to_string(check.self_intersecting_pairs) +
                             " self-intersecting triangle pairs and " +
                             std::to_string(check.wedge_violations.size()) +
                             " folded junction edges, and repair is off"));
    }
    meshing::RepairOptions ro = options.repair_options;
    ro.first_step = options.repair_first_step > 0 ? options.repair_first_step : options.tets ? 0.5 : 1.0 / 16;
    ro.threads = options.threads;
    ro.move_frozen = so.contacts_follow_curves;
    auto repaired = stages.run("repair", [&](auto) {
      return meshing::repair_self_intersections(surface, raw_points, ro, &check.intersecting_pairs);
    });
    if (!repaired.ok()) {
      report["surface"]["validation"] = validation;
      return fail(repaired.status());
    }
    validation["repair"] = {{"first_step", ro.first_step},
                            {"rounds", repaired->rounds},
                            {"initial_pairs", repaired->initial_pairs},
                            {"initial_folded_edges", repaired->initial_folded_edges},
                            {"vertices_moved", repaired->vertices_moved},
                            {"remaining_pairs", repaired->remaining_pairs}};
  }
  raw_points.clear();
  raw_points.shrink_to_fit();
  // 3b. Where four labels meet along a line, smoothing lays two junction curves onto each other:
  // weld their coincident vertices, then zip the caps left where their vertices interleave. Both
  // change the topology, so they come after repair (whose reference is the raw surface's).
  json zip_json;
  const double zip_distance = options.zip_voxels * min_spacing;
  if (smoothed && options.zip_voxels > 0) {
    auto z = zip_junctions(surface, zip_distance, options.zip_collapse_voxels * min_spacing, /*weld=*/true,
                           options.threads, stages);
    if (!z.ok()) return fail(z.status());
    zip_json = *z;
  }

  const auto repaired_volume = core::enclosed_volume_per_label(surface);

  // 4. Simplification (to a sizing, when one is given: long edges split first).
  meshing::EdgeSizing sizing = options.sizing;
  std::map<Label, double> thickness;
  // The smoothed surface, kept until the final surface is measured against it (Hausdorff),
  // when a later pass moves the surface. Its points and triangles only: the distances and the
  // restore read nothing else (the labels were 110 MB of the atlas phantom's 13.7 M triangles).
  std::optional<SurfaceMesh> smoothed_surface_copy;
  // Its distance index, built by the first stage that measures against it (the restore) and
  // reused by the Hausdorff figure, then freed (on the atlas phantom it indexes 25 M triangles).
  std::optional<meshing::DistanceIndex> smoothed_index;
  if (options.simplify || options.patch_flips || options.patch_relaxation || options.open_wedge_deg > 0) {
    smoothed_surface_copy.emplace();
    smoothed_surface_copy->points = surface.points;
    smoothed_surface_copy->triangles = surface.triangles;
  }
  if (options.simplify) {
    json split_json;
    if (options.sizing.enabled()) {
      // Thin labels get a finer size (cap_by_thickness), measured on the smoothed surface.
      sizing = meshing::cap_by_thickness(surface, options.sizing, options.sizing_elements_across, 0.5 * min_spacing, &thickness);
      // The tets' volume bound follows the lengths asked for, not the thickness caps: a cap comes
      // from a label's mean thickness, and a thick label with many small pieces (a noisy
      // segmentation) would otherwise fill its whole interior with tets of its thinnest parts
      // (itk_KmeansT1PrelimSeg at 3 mm: 14.5 M tets). Near a thin label the surface's small
      // triangles grade the tets anyway.
      tetra_options = sized_tetra_options(tetra_options, options.sizing);
      meshing::EdgeSplitOptions eso;
      eso.sizing = sizing;
      auto split = stages.run("split", [&](auto) { return meshing::split_long_edges(surface, eso); });
      if (!split.ok()) return fail(split.status());
      split_json = {{"splits", split->splits}, {"rounds", split->rounds}, {"long_edges_left", split->long_edges_left}};
    }
    meshing::SimplifyOptions so_simplify = options.simplify_options;
    so_simplify.sizing = sizing;
    const double error_voxels = options.sizing.enabled() ? options.sizing_max_error_voxels : options.max_error_voxels;
    if (error_voxels > 0) {
      const double bound = error_voxels * min_spacing;
      so_simplify.max_error = so_simplify.max_error > 0 ? std::min(so_simplify.max_error, bound) : bound;
    }
    if (options.max_deviation_voxels > 0) {
      const double bound = options.max_deviation_voxels * min_spacing;
      so_simplify.max_deviation = so_simplify.max_deviation > 0 ? std::min(so_simplify.max_deviation, bound) : bound;
    }
    auto simplified = stages.run("simplify", [&](auto progress) {
      return meshing::simplify_surface(surface, so_simplify, progress);
    });
    if (!simplified.ok()) return fail(simplified.status());
    const auto after_volume = core::enclosed_volume_per_label(surface);
    json change = json::array();
    double worst = 0;
    for (const auto& [l, v] : repaired_volume) {
      const double a = after_volume.count(l) ? after_volume.at(l) : 0.0;
      const double pct = v != 0 ? 100.0 * (a - v) / v : 0.0;
      worst = std::max(worst, std::abs(pct));
      change.push_back({{"label", l}, {"before_mm3", v}, {"after_mm3", a}, {"change_percent", pct}});
    }
    report["simplification"] = {
        {"triangles_before", simplified->triangles_before},
        {"triangles_after", simplified->triangles_after},
        {"vertices_before", simplified->points_before},
        {"vertices_after", simplified->points_after},
        {"collapses", simplified->collapses},
        {"max_error_mm", so_simplify.max_error},
        {"max_deviation_mm", so_simplify.max_deviation},
        {"rejected_by_deviation", simplified->rejected_deviation},
        {"blocks", simplified->blocks},
        {"blocks_searched_again", simplified->blocks_searched_again},
        {"blocks_second_pass", simplified->blocks_second_pass},
        {"second_pass_searched_again", simplified->second_pass_searched_again},
        {"last_run_searched_again", simplified->last_run_searched_again},
        {"full_search_runs", simplified->full_search_runs},
        {"search_zones", simplified->search_zones},
        {"min_angle_deg", simplified->min_angle_deg_after},
        {"worst_volume_change_percent", worst},
        {"volume_per_label", change}};
    if (options.sizing.enabled()) {
      report["simplification"]["sizing"] =
          sizing_json(options.sizing, sizing, thickness, options.sizing_elements_across, tetra_options, split_json);
    }
    // The simplifier's angle guard is relative (a collapse may keep a small angle it found), so
    // caps can survive it or come out of it: zip those too.
    if (smoothed && options.zip_voxels > 0) {
      auto z = zip_junctions(surface, zip_distance, 0, /*weld=*/false, options.threads, stages);
      if (!z.ok()) return fail(z.status());
      report["simplification"]["caps"] = *z;
    }
  }

  // Edge flips inside the interface patches, then tangential relaxation of the patches'
  // interior vertices, then flips again (what the relaxed triangles now favour). Junction
  // curves, label pairs and closed regions stay; each change is re-checked locally.
  json flip_json, relax_json, wedge_json, restore_json;
  const bool open_wedges = options.open_wedge_deg > 0;
  const bool may_remesh = options.patch_flips || options.patch_relaxation || open_wedges;
  const bool moves_points = options.patch_relaxation || open_wedges;
  const SurfaceMesh pre_remesh = may_remesh && options.tets ? surface : SurfaceMesh{};
  if (may_remesh) {
    const auto volume_before = core::enclosed_volume_per_label(surface);
    // The closed pieces and their volumes before: flips and moves keep every triangle's labels
    // and the pieces' connectivity, so the same pieces hold afterwards.
    const core::SideComponents relax_pieces = moves_points ? core::side_components(surface) : core::SideComponents{};
    std::vector<double> relax_target = moves_points ? core::piece_volumes(surface, relax_pieces) : std::vector<double>{};
    // The simplifier keeps volumes where it can place a vertex freely, not along junction
    // curves, and its angle guard refuses many of those placements: a thin label loses volume
    // (the demo's vessel at 40^3: 7.7%). The correction below also gives back what it lost: each
    // closed piece's target is scaled by its label's volume before simplification over after.
    bool restores_simplification = false;
    if (options.simplify && !relax_target.empty()) {
      const auto now = core::enclosed_volume_per_label(surface);
      for (std::size_t p = 0; p < relax_target.size(); ++p) {
        const Label l = relax_pieces.piece_label[p];
        const auto before = repaired_volume.find(l), after = now.find(l);
        if (l == 0 || before == repaired_volume.end() || after == now.end() || !(after->second > 0)) continue;
        const double scale = before->second / after->second;
        if (scale != 1.0) {
          relax_target[p] *= scale;
          restores_simplification = true;
        }
      }
    }
    meshing::PatchFlipOptions fo;
    fo.max_fold_deg = options.patch_flip_fold_deg;
    fo.max_deviation = options.patch_flip_deviation_voxels * min_spacing;
    fo.threads = options.threads;
    meshing::PatchFlipReport flips;
    auto flip = [&]() -> Status {
      auto f = stages.run("flip", [&](auto) { return meshing::flip_patch_edges(surface, fo); });
      if (!f.ok()) return f.status();
      if (flips.rounds == 0 && flips.flips == 0) flips.min_angle_deg_before = f->min_angle_deg_before;
      flips.flips += f->flips;
      flips.flips_undone += f->flips_undone;
      flips.rounds += f->rounds;
      flips.volume_moved_mm3 += f->volume_moved_mm3;
      flips.min_angle_deg_after = f->min_angle_deg_after;
      return Status::Ok();
    };
    const std::vector<Vec3> simplified_points = moves_points ? surface.points : std::vector<Vec3>{};
    if (options.patch_flips)
      if (Status st = flip(); !st.ok()) return fail(st);
    if (options.patch_relaxation) {
      meshing::PatchRelaxOptions ro;
      ro.threads = options.threads;
      ro.relax_curves = options.relax_curves;
      auto relaxed = stages.run("relax", [&](auto) { return meshing::relax_patch_vertices(surface, ro); });
      if (!relaxed.ok()) return fail(relaxed.status());
      relax_json = {{"moves", relaxed->moves},
                    {"moves_undone", relaxed->moves_undone},
                    {"rounds", relaxed->rounds},
                    {"max_move_mm", relaxed->max_move_mm},
                    {"min_angle_deg_before", relaxed->min_angle_deg_before},
                    {"min_angle_deg_after", relaxed->min_angle_deg_after}};
      if (options.patch_flips)
        if (Status st = flip(); !st.ok()) return fail(st);
    }
    // Narrow wedges at junction curves and creases bound the tets' dihedral angles there, and
    // the tets spanning them are slivers: open them by turning the patch vertices beside them.
    if (open_wedges) {
      meshing::WedgeOpenOptions wo;
      wo.target_deg = options.open_wedge_deg;
      wo.max_move = options.open_wedge_max_move_voxels * min_spacing;
      wo.threads = options.threads;
      auto opened = stages.run("wedges", [&](auto) { return meshing::open_narrow_wedges(surface, wo); });
      if (!opened.ok()) return fail(opened.status());
      wedge_json = {{"target_deg", wo.target_deg},
                    {"max_move_mm", wo.max_move},
                    {"narrow_before", opened->narrow_before},
                    {"narrow_after", opened->narrow_after},
                    {"min_wedge_deg_before", opened->min_wedge_deg_before},
                    {"min_wedge_deg_after", opened->min_wedge_deg_after},
                    {"moves", opened->moves},
                    {"moves_undone", opened->moves_undone},
                    {"rounds", opened->rounds},
                    {"largest_move_mm", opened->max_move_mm}};
    }
    // The relaxation slides vertices along the simplified surface and the wedge opening turns
    // some: where a vertex sat on a tip or a ridge of the smoothed surface, that cuts it off
    // (cgal_liver: 0.39 mm, 0.64 voxel, against 0.21 mm before). Undo those moves locally where
    // either surface is farther than the tolerance from the other.
    const bool any_moves = (!relax_json.is_null() && relax_json["moves"].get<std::int64_t>() > 0) ||
                           (!wedge_json.is_null() && wedge_json["moves"].get<std::int64_t>() > 0);
    if (any_moves && smoothed_surface_copy && options.restore_far_voxels > 0) {
      meshing::DeviationRestoreOptions dro;
      dro.tolerance = options.restore_far_voxels * min_spacing;
      dro.threads = options.threads;
      auto restored = stages.run("restore", [&](auto) {
        if (!smoothed_index) smoothed_index.emplace(*smoothed_surface_copy, options.threads);
        return meshing::restore_far_moves(surface, *smoothed_index, simplified_points, dro);
      });
      if (!restored.ok()) return fail(restored.status());
      restore_json = {{"tolerance_mm", dro.tolerance},
                      {"far_samples_before", restored->far_samples_before},
                      {"far_samples_after", restored->far_samples_after},
                      {"farthest_before_mm", restored->before_mm},
                      {"farthest_after_mm", restored->after_mm},
                      {"vertices_restored", restored->vertices_restored},
                      {"restores_refused", restored->restores_refused},
                      {"rounds", restored->rounds}};
    }
    // Relaxation keeps vertices on the surface, but on its flat triangles, so a curved region
    // loses a little volume (the demo's vessel: 0.3%); the wedge opening moves some too, and the
    // simplification's loss is given back here as well (above). Restore every closed piece's
    // volume as smoothing does (core::correct_piece_volumes, offsets along the normals), with the
    // moved stars re-checked for crossings. The fallback surface for TetGen (pre_remesh) is from
    // before all this and keeps the simplification's loss.
    if (any_moves || restores_simplification) {
      const std::vector<Vec3> before_correction = surface.points;
      core::VolumeCorrectionOptions vc;
      vc.threads = options.threads;
      // Where an offset makes two triangles cross (surfaces already touching), the vertices of
      // the crossing triangles are held where they were (as frozen, for the correction only) and
      // the correction runs again, so that the other vertices of those pieces make up the
      // volume; after a few rounds the whole correction is undone if crossings remain.
      const std::vector<NodeClass> classes = surface.node_classes;
      if (surface.node_classes.empty()) surface.node_classes.assign(surface.points.size(), NodeClass::kDomain);
      std::int64_t held = 0;
      double left = 0;
      bool crossed = true;
      for (int round = 0; round < 4 && crossed; ++round) {
        surface.points = before_correction;
        left = stages.run("relax_volume", [&](auto) {
          return core::correct_piece_volumes(surface, relax_pieces, relax_target, vc);
        });
        std::vector<std::uint8_t> moved(surface.points.size(), 0);
        for (std::size_t v = 0; v < surface.points.size(); ++v) moved[v] = surface.points[v] != before_correction[v];
        std::vector<std::int32_t> subset;
        for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
          const Triangle& tr = surface.triangles[t];
          if (moved[tr[0]] || moved[tr[1]] || moved[tr[2]]) subset.push_back(static_cast<std::int32_t>(t));
        }
        const auto crossings = subset.empty() ? std::vector<std::array<std::int32_t, 2>>{}
                                              : meshing::find_self_intersections_among(surface, subset, options.threads);
        crossed = !crossings.empty();
        for (const auto& pr : crossings)
          for (std::int32_t t : pr)
            for (std::int32_t v : surface.triangles[t])
              if (moved[v] && surface.node_classes[v] != NodeClass::kFrozen) {
                surface.node_classes[v] = NodeClass::kFrozen;
                ++held;
              }
      }
      surface.node_classes = classes;
      if (crossed) surface.points = before_correction;
      const json correction = {{"applied", !crossed},
                               {"restores_simplification_volume", restores_simplification},
                               {"vertices_held", crossed ? -1 : held},
                               {"largest_relative_error", crossed ? -1.0 : left}};
      (relax_json.is_null() ? wedge_json : relax_json)["volume_correction"] = correction;
    }
    // What the passes left of a change to a label's volume: against its volume before them, or,
    // when the correction gave back the simplifier's change, before simplification.
    const auto volume_after = core::enclosed_volume_per_label(surface);
    const auto& reference = restores_simplification ? repaired_volume : volume_before;
    double worst = 0;
    for (const auto& [l, v] : reference)
      if (l != 0 && v != 0 && volume_after.count(l)) worst = std::max(worst, std::abs(100.0 * (volume_after.at(l) - v) / v));
    if (options.patch_flips)
      flip_json = {{"flips", flips.flips},
                   {"flips_undone", flips.flips_undone},
                   {"rounds", flips.rounds},
                   {"max_fold_deg", fo.max_fold_deg},
                   {"max_deviation_mm", fo.max_deviation},
                   {"min_angle_deg_before", flips.min_angle_deg_before},
                   {"min_angle_deg_after", flips.min_angle_deg_after},
                   {"worst_volume_change_percent", worst}};
    if (!relax_json.is_null()) relax_json["worst_volume_change_percent"] = worst;
    if (!wedge_json.is_null()) wedge_json["worst_volume_change_percent"] = worst;
  }

  const bool remeshed = options.tets && ((!flip_json.is_null() && flip_json["flips"].get<std::int64_t>() > 0) ||
                                          (!relax_json.is_null() && relax_json["moves"].get<std::int64_t>() > 0) ||
                                          (!wedge_json.is_null() && wedge_json["moves"].get<std::int64_t>() > 0));

  // The rest of the surface stages and the final validation, as a step of its own: when TetGen
  // fails on the surface the flips and the relaxation made, it runs again on the surface as it
  // was before them (see the fallback below).
  std::map<Label, double> final_volume;
  auto finish_surface = [&]() -> Status {
    // Vertices smoothing laid on top of each other without an edge between them, and edges far
    // too short (TetGen would merge their points and refuse the surface): moved apart, with a
    // local intersection re-check.
    json gap_json;
    if (smoothed && options.min_vertex_gap_voxels > 0) {
      // Edges under a tenth of the gap are collapsed first where that keeps every check of the
      // weld (meshing/junction_welding.h) and makes no crossing; the separation below
      // lengthens the rest. Still thousands of times TetGen's merge distance (1e-8 of the box),
      // and far below any edge the simplifier's guards leave on purpose.
      const double short_edge = options.min_vertex_gap_voxels * min_spacing / 10;
      auto collapsed = stages.run("collapse", [&](auto) { return meshing::collapse_short_edges(surface, short_edge, options.threads); });
      if (!collapsed.ok()) return collapsed.status();
      json collapse_json;
      if (collapsed->edges_found > 0) {
        collapse_json = {{"max_length_mm", short_edge},
                         {"edges_found", collapsed->edges_found},
                         {"vertices_welded", collapsed->vertices_welded},
                         {"triangles_removed", collapsed->triangles_removed},
                         {"groups_refused", collapsed->groups_refused},
                         {"undone_for_a_crossing", collapsed->undone_for_a_crossing}};
      }
      meshing::VertexSeparationOptions vs;
      vs.min_distance = options.min_vertex_gap_voxels * min_spacing;
      vs.min_edge_length = short_edge;
      vs.threads = options.threads;
      auto sep = stages.run("separate", [&](auto) { return meshing::separate_close_vertices(surface, vs); });
      if (!sep.ok()) return (sep.status());
      gap_json = {{"min_distance_mm", vs.min_distance},
                  {"pairs_found", sep->pairs_found},
                  {"pairs_separated", sep->pairs_separated},
                  {"pairs_left", sep->pairs_left},
                  {"closest_before_mm", sep->closest_before_mm},
                  {"min_edge_length_mm", vs.min_edge_length},
                  {"short_edges_found", sep->short_edges_found},
                  {"short_edges_lengthened", sep->short_edges_lengthened},
                  {"shortest_edge_before_mm", sep->shortest_edge_before_mm},
                  {"short_edge_collapse", collapse_json}};
    }

    // Final validation of the surface the tets are built on. Degenerate triangles, wedge order and
    // open edges are checked globally (cheap); self-intersections only where no earlier check
    // covers the surface as it is now, or with options.full_validation.
    const char* how = kCheckedGlobally;
    if (!options.full_validation) {
      if (options.simplify && options.simplify_options.check_self_intersections) {
        how = kGuardedBySimplifier;
      } else if (!options.simplify) {
        how = smoothed ? kUnchangedSinceRepair : kRawByConstruction;
      }
    }
    meshing::ValidateOptions final_vo = vo;
    final_vo.check_self_intersections = how == kCheckedGlobally;
    auto final_check = stages.run("validate", [&](auto) { return meshing::validate_surface(surface, final_vo); });
    validation["final"] = validation_json(final_check, how);
    report["surface"]["validation"] = validation;
    final_volume = core::enclosed_volume_per_label(surface);
    const auto final_open = core::open_edges_per_label(surface);
    // How far the surface the tets are built on lies from the smoothed one, after every pass
    // that moved it (simplification, flips, relaxation, wedge opening, volume restore, vertex
    // separation).
    json hausdorff_json;
    if (smoothed_surface_copy) {
      const auto h = stages.run("hausdorff", [&](auto) {
        meshing::HausdorffOptions ho;
        ho.threads = options.threads;
        // The final surface to the smoothed one with the index the restore built, freed before
        // the other direction builds an index of the final surface (one index alive at a time).
        meshing::HausdorffResult r;
        if (!smoothed_index) smoothed_index.emplace(*smoothed_surface_copy, options.threads);
        r.b_to_a = meshing::directed_hausdorff(surface, *smoothed_index, ho, &r.b_to_a_at);
        smoothed_index.reset();
        r.a_to_b = meshing::directed_hausdorff(*smoothed_surface_copy, meshing::DistanceIndex(surface, options.threads),
                                               ho, &r.a_to_b_at);
        r.symmetric = std::max(r.a_to_b, r.b_to_a);
        return r;
      });
      hausdorff_json = {{"mm", h.symmetric},
                        {"voxels", h.symmetric / min_spacing},
                        {"smoothed_to_final_mm", h.a_to_b},
                        {"final_to_smoothed_mm", h.b_to_a},
                        {"smoothed_to_final_at_lps_mm", {h.a_to_b_at[0], h.a_to_b_at[1], h.a_to_b_at[2]}},
                        {"final_to_smoothed_at_lps_mm", {h.b_to_a_at[0], h.b_to_a_at[1], h.b_to_a_at[2]}},
                        {"sampling", "vertices, triangle centroids and edge mid-points of both surfaces, each to the nearest point of the other"}};
    }
    {
      json& s = report["surface"];
      if (!hausdorff_json.is_null()) s["hausdorff_to_smoothed"] = hausdorff_json;
      s["vertices"] = surface.points.size();
      s["triangles"] = surface.triangles.size();
      s["node_classes"] = node_class_json(surface);
      s["open_edges"] = open_edges_json(final_open);
      s["self_intersecting_pairs"] = final_check.self_intersecting_pairs;
      s["self_intersections"] = how;
      s["degenerate_triangles"] = final_check.degenerate_triangles;
      s["wedge_violations"] = final_check.wedge_violations.size();
      if (!zip_json.is_null()) s["junction_zip"] = zip_json;
      if (!gap_json.is_null()) s["vertex_separation"] = gap_json;
      if (!flip_json.is_null()) s["edge_flips"] = flip_json;
      if (!relax_json.is_null()) s["vertex_relaxation"] = relax_json;
      if (!wedge_json.is_null()) s["wedge_opening"] = wedge_json;
      if (!restore_json.is_null()) s["deviation_restore"] = restore_json;
      json per_pair = json::array();
      for (const auto& [lp, n] : core::triangles_per_label_pair(surface)) {
        per_pair.push_back({{"labels", {lp[0], lp[1]}},
                            {"names", {label_name(table, lp[0]), label_name(table, lp[1])}},
                            {"triangles", n}});
      }
      s["triangles_per_interface"] = per_pair;
      json vols = json::array();
      for (const auto& [l, n] : voxels) {
        if (l == 0) continue;
        const Label label = l;  // a structured binding cannot be captured before C++20 (clang 14)
        auto get = [&](const std::map<Label, double>& m) { return m.count(label) ? m.at(label) : 0.0; };
        const double vv = n * voxel_volume;
        vols.push_back({{"label", l},
                        {"name", label_name(table, l)},
                        {"voxel_mm3", vv},
                        {"raw_mm3", get(raw_volume)},
                        {"smoothed_mm3", get(smoothed_volume)},
                        {"repaired_mm3", get(repaired_volume)},
                        {"final_mm3", get(final_volume)},
                        {"smoothing_change_percent", vv > 0 ? 100.0 * (get(repaired_volume) - vv) / vv : 0.0},
                        {"final_change_percent", vv > 0 ? 100.0 * (get(final_volume) - vv) / vv : 0.0}});
      }
      s["volume_per_label"] = vols;
    }
    if (!final_check.wedge_violations.empty()) {
      const Vec3& p = surface.points[final_check.wedge_violations[0][0]];
      return (Status(StatusCode::kValidationFailed,
                         "the surface folds over itself around " + std::to_string(final_check.wedge_violations.size()) +
                             " junction edges (first near " + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                             ", " + std::to_string(p[2]) + " mm)"));
    }
    if (final_check.self_intersecting_pairs > 0 || final_check.degenerate_triangles > 0) {
      std::string where;
      if (!final_check.intersecting_pairs.empty()) {
        const auto& t = surface.triangles[final_check.intersecting_pairs[0][0]];
        const Vec3& p = surface.points[t[0]];
        where = " (first near " + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " +
                std::to_string(p[2]) + " mm)";
      }
      return (Status(StatusCode::kValidationFailed,
                         "the surface has " + std::to_string(final_check.self_intersecting_pairs) +
                             " self-intersecting triangle pairs and " +
                             std::to_string(final_check.degenerate_triangles) + " degenerate triangles" + where));
    }
    for (const auto& [l, n] : final_open) {
      if (n > 0) {
        return (Status(StatusCode::kValidationFailed,
                           "the boundary of label " + std::to_string(l) + " has " + std::to_string(n) + " open edges"));
      }
    }
    return Status::Ok();
  };
  if (Status st = finish_surface(); !st.ok()) return fail(st);
  if (!options.tets) {
    smoothed_index.reset();
    smoothed_surface_copy.reset();
  }

  PipelineResult result;
  // 5. Tetrahedralisation.
  if (options.tets) {
    tetra::TetrahedralizeReport tr;
    auto tets = stages.run("tets", [&](auto progress) {
      return tetra::tetrahedralize(surface, tetra_options, &tr, progress);
    });
    if (!tets.ok() && remeshed) {
      // TetGen 1.5 can fail (or abort) on exactly degenerate point sets that the relaxation
      // can make in flat regions; the surface from before the flips and the relaxation is a
      // valid surface too: use it rather than give up.
      report["surface"]["remesh_fallback"] = {
          {"reason", tets.status().message()},
          {"note", "TetGen failed on the surface after the edge flips and the relaxation; the tets are built on the surface from before them"}};
      surface = pre_remesh;
      report["surface"].erase("edge_flips");
      report["surface"].erase("vertex_relaxation");
      report["surface"].erase("wedge_opening");
      report["surface"].erase("deviation_restore");
      restore_json = json();
      flip_json = json();
      relax_json = json();
      wedge_json = json();
      if (Status st = finish_surface(); !st.ok()) return fail(st);
      tets = stages.run("tets", [&](auto progress) {
        return tetra::tetrahedralize(surface, tetra_options, &tr, progress);
      });
    }
    if (!tets.ok()) return fail(tets.status());
    smoothed_index.reset();
    smoothed_surface_copy.reset();  // no fallback surface to measure any more
    result.tets = std::move(tets).value();
    json slivers = json::object();
    json refine_json;
    json moves_json;
    if (options.sliver_pass && options.tetra_options.preserve_surface) {
      tetra::SliverPassReport sr;
      auto improved = stages.run("slivers", [&](auto) {
        return tetra::remove_slivers(surface, result.tets, options.sliver_options, &sr);
      });
      if (!improved.ok()) return fail(improved.status());
      result.tets = std::move(improved).value();
      if (options.split_encroached_rounds > 0) {
        stages.run("split_encroached", [&](auto) {
          refine_json = split_encroached_edges(surface, result.tets, options, tetra_options);
          return Status::Ok();
        });
      }
      if (options.move_surface_vertices) {
        tetra::SurfaceMoveReport mr;
        tetra::SurfaceMoveOptions mo = options.surface_move_options;
        // The sliver pass checked these tets' conformity; the split of encroached edges, when it
        // ran, changed them.
        if (options.split_encroached_rounds == 0 && !sr.surface_faces.empty()) mo.surface_faces = &sr.surface_faces;
        mo.min_dihedral_deg = options.quality_options.min_dihedral_deg;
        mo.max_dihedral_deg = options.quality_options.max_dihedral_deg;
        if (!options.surface_moves_interior_only) {
          mo.crossing_free = [](const SurfaceMesh& s, std::span<const std::int32_t> triangles) {
            return meshing::find_self_intersections_among(s, triangles, 1).empty();
          };
        }
        std::int64_t crossings_after = 0;
        const Status moved = stages.run("surface_moves", [&](auto) {
          const std::vector<Vec3> before = surface.points;
          const Status st = tetra::move_surface_vertices(surface, result.tets, mo, &mr);
          if (!st.ok() || mr.vertices_moved == 0) return st;
          // Once more, all at once: the triangles of every moved vertex against the whole surface.
          std::vector<std::int32_t> moved_triangles;
          for (std::size_t t = 0; t < surface.triangles.size(); ++t)
            for (std::int32_t v : surface.triangles[t])
              if (surface.points[v] != before[v]) {
                moved_triangles.push_back(static_cast<std::int32_t>(t));
                break;
              }
          crossings_after = static_cast<std::int64_t>(
              meshing::find_self_intersections_among(surface, moved_triangles, options.threads).size());
          return st;
        });
        if (!moved.ok()) return fail(moved);
        // The surface crossed nothing before the moves (else the run failed), so what the
        // re-check found is what it has now; report.html grades it.
        if (crossings_after > 0 && report.contains("surface") && report["surface"].contains("self_intersecting_pairs"))
          report["surface"]["self_intersecting_pairs"] = report["surface"]["self_intersecting_pairs"].get<std::int64_t>() + crossings_after;
        if (mr.vertices_moved > 0 && report.contains("surface") && report["surface"].contains("volume_per_label")) {
          // surface.vtp is the moved surface: its volumes are the final ones.
          final_volume = core::enclosed_volume_per_label(surface);
          for (json& l : report["surface"]["volume_per_label"]) {
            const Label label = l["label"].get<Label>();
            const double fv = final_volume.count(label) ? final_volume.at(label) : 0.0, vv = l["voxel_mm3"].get<double>();
            l["final_mm3"] = fv;
            l["final_change_percent"] = vv > 0 ? 100.0 * (fv - vv) / vv : 0.0;
          }
        }
        moves_json = {{"vertices_moved", mr.vertices_moved},
                      {"background_vertices_moved", mr.background_vertices_moved},
                      {"crossing_vetoes", mr.crossing_vetoes},
                      {"crossing_pairs_after", crossings_after},
                      {"moves", mr.moves},
                      {"rounds", mr.rounds_run},
                      {"largest_move_mm", mr.largest_move_mm},
                      {"bad_tets_before", mr.bad_before},
                      {"bad_tets_after", mr.bad_after},
                      {"bad_tets_bounds_deg", {mo.min_dihedral_deg, mo.max_dihedral_deg}},
                      {"min_dihedral_before_deg", mr.min_dihedral_before},
                      {"min_dihedral_after_deg", mr.min_dihedral_after},
                      {"max_dihedral_before_deg", mr.max_dihedral_before},
                      {"max_dihedral_after_deg", mr.max_dihedral_after},
                      {"note", "vertices moved along the surface after the sliver pass; the surface's volumes "
                               "per label are those after these moves, its Hausdorff distance and validation "
                               "those before them (every vertex stays on the surface as it was, and each move "
                               "was checked for crossings)"}};
      }
      slivers = {{"tets_before", sr.tets_before},
                 {"tets_after", sr.tets_after},
                 {"bad_tets_before", sr.bad_before},
                 {"bad_tets_after", sr.bad_after},
                 {"bad_tets_bounds_deg", {options.sliver_options.min_dihedral_deg, options.sliver_options.max_dihedral_deg}},
                 {"background_tets", sr.background_tets},
                 {"min_dihedral_before_deg", sr.min_dihedral_before},
                 {"max_dihedral_before_deg", sr.max_dihedral_before},
                 {"min_dihedral_after_deg", sr.min_dihedral_after},
                 {"max_dihedral_after_deg", sr.max_dihedral_after},
                 {"kept_input", sr.kept_input},
                 {"note", sr.note}};
    }
    const auto m = tetra::measure_tets(result.tets);
    json per = json::array();
    for (const auto& [l, n] : m.count_per_label) {
      const double v = m.volume_per_label.count(l) ? m.volume_per_label.at(l) : 0.0;
      const double sv = final_volume.count(l) ? final_volume.at(l) : 0.0;
      per.push_back({{"label", l},
                     {"name", label_name(table, l)},
                     {"tets", n},
                     {"volume_mm3", v},
                     {"surface_volume_mm3", sv},
                     {"voxel_mm3", voxels.count(l) ? voxels.at(l) * voxel_volume : 0.0}});
    }
    report["tets"] = {{"count", m.tets},
                      {"points", result.tets.points.size()},
                      {"per_label", per},
                      {"min_dihedral_deg", m.min_dihedral_deg},
                      {"max_dihedral_deg", m.max_dihedral_deg},
                      {"max_radius_edge_ratio", m.max_radius_edge},
                      {"inverted", m.inverted},
                      {"tetgen_switches", tr.switches},
                      {"regions", tr.regions},
                      {"holes", tr.holes},
                      {"relabelled_tets", tr.relabelled_tets},
                      {"tetgen_parts", tr.parts},
                      {"tetgen_steiner_rule_retries", tr.steiner_rule_retries},
                      {"tetgen_nonconforming_retries", tr.nonconforming_retries}};
    if (!slivers.empty()) report["tets"]["sliver_pass"] = slivers;
    if (!moves_json.is_null()) report["tets"]["surface_vertex_moves"] = moves_json;
    if (!refine_json.is_null()) {
      report["tets"]["split_encroached"] = refine_json;
      // The splits add points and triangles but do not move the surface: its counts follow.
      report["surface"]["vertices"] = surface.points.size();
      report["surface"]["triangles"] = surface.triangles.size();
    }

    // A hard bound above the report's target widens the list of bad tets to every tet under the
    // bound, so that report.failed.json lists what the user asked about.
    tetra::QualityOptions quality_options = options.quality_options;
    quality_options.min_dihedral_deg = std::max(quality_options.min_dihedral_deg, options.require_min_dihedral_deg);
    const auto q = stages.run("quality", [&](auto) {
      return tetra::measure_quality(surface, result.tets, quality_options);
    });
    json per_label = json::array();
    for (const auto& lq : q.per_label)
      per_label.push_back({{"label", lq.label},
                           {"tets", lq.tets},
                           {"min_dihedral_deg", lq.min_dihedral_deg},
                           {"max_dihedral_deg", lq.max_dihedral_deg},
                           {"dihedral_histogram", lq.dihedral_histogram},
                           {"max_radius_edge", lq.max_radius_edge},
                           {"max_aspect_ratio", lq.max_aspect_ratio},
                           {"min_scaled_jacobian", lq.min_scaled_jacobian},
                           {"edge_length_mm", {{"median", lq.edge_median_mm}, {"min", lq.edge_min_mm}, {"max", lq.edge_max_mm}}}});
    json bad = json::array();
    for (const auto& b : q.bad_tets)
      bad.push_back({{"tet", b.tet},
                     {"label", b.label},
                     {"min_dihedral_deg", b.min_dihedral_deg},
                     {"max_dihedral_deg", b.max_dihedral_deg},
                     {"surface_vertices", b.surface_vertices},
                     {"frozen_vertices", b.frozen_vertices},
                     {"reason", b.reason}});
    // Narrow wedges of the surface: where a region is thinner than an angle around an edge, every
    // tet of that region on the edge is at most that angle; listed so that a user sees where the
    // worst tets come from (issue: the report lists the narrowest wedges).
    const auto wedges = meshing::narrow_wedges(surface, kWedgeListDeg);
    json wedge_list = json::array();
    std::int64_t under5 = 0, under10 = 0;
    for (const auto& w : wedges) {
      under5 += w.angle_deg < 5;
      under10 += w.angle_deg < 10;
      if (wedge_list.size() >= kWedgeListLength) continue;
      const Vec3 &pa = surface.points[w.a], &pb = surface.points[w.b];
      wedge_list.push_back({{"label", w.label},
                            {"angle_deg", w.angle_deg},
                            {"surface_vertices", {w.a, w.b}},
                            {"midpoint_lps_mm", {(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, (pa[2] + pb[2]) / 2}}});
    }
    report["quality"] = {{"dihedral_bins_deg", q.dihedral_bins_deg},
                         {"per_label", per_label},
                         {"surface", {{"triangle_angle_bins_deg", q.triangle_angle_bins_deg},
                                      {"triangle_angle_histogram", q.triangle_angle_histogram},
                                      {"min_triangle_angle_deg", q.min_triangle_angle_deg},
                                      {"wedges_under_5_deg", under5},
                                      {"wedges_under_10_deg", under10},
                                      {"narrowest_wedges", wedge_list}}},
                         {"bad_tets", bad},
                         {"bad_tets_total", q.bad_tets_total},
                         {"targets", {{"min_dihedral_deg", quality_options.min_dihedral_deg},
                                      {"max_dihedral_deg", quality_options.max_dihedral_deg}}}};
    double min_dihedral = 180;
    for (const auto& lq : q.per_label) min_dihedral = std::min(min_dihedral, lq.min_dihedral_deg);
    if (options.require_min_dihedral_deg > 0 && min_dihedral < options.require_min_dihedral_deg) {
      return fail(Status(StatusCode::kTetgenFailed,
                         "the smallest dihedral angle of the tets is " + std::to_string(min_dihedral) +
                             " degrees, below the required " + std::to_string(options.require_min_dihedral_deg) +
                             " (report.failed.json lists the bad tets under quality.bad_tets)"));
    }
  }
  // 6. Agreement of the final outputs with the input (Dice, distances, components).
  if (options.agreement) {
    meshing::AgreementOptions ao;
    ao.threads = options.threads;
    const auto agreement = stages.run("agreement", [&](auto) {
      return options.tets ? meshing::agreement_with_tets(volume, result.tets, ao)
                          : meshing::agreement_with_surface(volume, surface, ao);
    });
    report["agreement"] = agreement_json(agreement, volume, table);
  }
  report["timing_seconds"] = timing;
  result.surface = std::move(surface);
  result.report_json = report.dump(2);
  return result;
}

}  // namespace

StatusOr<PipelineResult> run_pipeline(const LabelVolume& volume, const LabelTable& table,
                                      const PipelineOptions& options, const StageCallbacks& callbacks,
                                      std::string* failure_report_json) {
  // One TBB arena of options.threads threads for the whole run: every stage's parallel loops
  // (core::parallel_for_chunks with threads = options.threads) run in it.
  std::optional<StatusOr<PipelineResult>> result;
  core::with_threads(options.threads, [&] {
    result.emplace(run_stages(volume, table, options, callbacks, failure_report_json));
  });
  return std::move(*result);
}

}  // namespace labelmesh::pipelines
