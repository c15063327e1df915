// The labelmesh pipeline as a library: label volume -> raw surface -> node classes -> smoothing
// -> validation and repair -> simplification -> tetrahedra. The CLI (pipelines/src/main.cpp) is
// a thin layer over run_pipeline; other C++ programs can call it the same way.
#pragma once

#include <functional>
#include <string>

#include "labelmesh/core/contact_resolution.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/meshing/simplify.h"
#include "labelmesh/tetra/sliver_pass.h"
#include "labelmesh/tetra/surface_moves.h"
#include "labelmesh/tetra/tet_quality.h"
#include "labelmesh/tetra/tetrahedralize.h"

namespace labelmesh::pipelines {

struct PipelineOptions {
  int threads = 0;                   // worker threads for every stage; 0 = all cores
  // Before extraction, change single voxels where regions touch only along a voxel edge or at a
  // corner (core::resolve_contacts): the paper keeps such contacts frozen, and each is a
  // 0-degree wedge that fills with slivers. The changed voxels are listed in report.json
  // "contacts"; the agreement section still measures against the input as given.
  bool resolve_contacts = false;
  // With resolve_contacts: never change a voxel that is a face-connected component of its own
  // (core::ContactResolutionOptions::keep_lone_voxels), so no structure is deleted. Off, more
  // contacts go, but one-voxel specks may vanish.
  bool contacts_keep_lone_voxels = true;
  core::SmoothOptions smooth;        // constrained windowed sinc by default
  // Two refinements of the smoothing that take the surface closer to the true boundary (README,
  // "Smoothing"); kAuto applies one without tets only.
  // - place_domain_junctions (kAuto): the curves where two materials meet the background start
  //   from the sub-voxel positions of core::domain_junction_offsets instead of the voxel lattice,
  //   which lies 0.14 voxel inside the true boundary there on average. With tets it narrows the
  //   wedges TetGen must fill: it left the demo at 40^3 a 7.6-degree wedge that no later stage
  //   can open (28 degrees without it).
  // - contacts_follow_curves (kOff): frozen nodes (regions that touch only along a voxel edge or
  //   at a corner) move along the junction curves through them (core::SmoothOptions::
  //   contacts_follow_curves; the repair may then move them back) instead of staying on the
  //   lattice (the paper). A contact edge then shrinks like a spur of its curve, which removes
  //   the dimple around it (cut ball, final surface: 3.38 -> 2.36 deg mean normal error) but
  //   squeezes the triangles on it (demo triangles under 10 degrees 23 -> 272, itk_KmeansT1-
  //   PrelimSeg 1,089 -> 37,589); with tets it failed TetGen on three of the eight files in
  //   tests/data.
  enum class Refinement { kAuto, kOn, kOff };
  Refinement place_domain_junctions = Refinement::kAuto;
  Refinement contacts_follow_curves = Refinement::kOff;
  // After smoothing, where four labels meet along a line, smoothing lays two junction curves onto
  // each other: weld their coincident vertices (meshing::weld_junction_curves), then remove caps
  // (meshing::remove_caps) whose apex lies on the opposite edge, both within this many voxels
  // (times the smallest spacing). 0 = off.
  double zip_voxels = 0.05;
  // The zip also collapses edges shorter than this many voxels (times the smallest spacing),
  // whatever their vertices' classes, under the weld's checks: where the two curves' vertices
  // nearly coincide but are joined by an edge, a cap's apex lies next to an end of its edge and
  // neither the weld nor the cap removal applies. On the 128^3 cut ball, 0 / 0.05 / 0.1 gave
  // surface triangles under 5 degrees 30 / 1 / 0 and tets outside 10-165 degrees 117 / 17 / 8
  // (README "Four-label lines"). 0 = off; used only with zip_voxels > 0.
  double zip_collapse_voxels = 0.1;
  // Before tetrahedralisation, vertices closer than this many voxels (times the smallest
  // spacing) that share no edge are moved apart (meshing::separate_close_vertices): TetGen
  // merges such points and then refuses the surface. 0 = off.
  double min_vertex_gap_voxels = 0.02;
  // After simplification, flip interior edges of each interface patch to the diagonal that
  // raises the smaller angle, on nearly flat pairs (meshing::flip_patch_edges): the pairs
  // TetGen would otherwise fill with a flat tet. Bounded by patch_flip_fold_deg and
  // patch_flip_deviation_voxels (times the smallest spacing).
  bool patch_flips = true;
  // Between two flip passes, move each patch-interior vertex toward its star's centroid in the
  // tangent plane, projected back onto the surface (meshing::relax_patch_vertices).
  bool patch_relaxation = true;
  // The relaxation also slides the vertices inside junction curves along them
  // (meshing::PatchRelaxOptions::relax_curves). Off by default: it halves the demo's tets under
  // 10 degrees and takes cgal_liver's from 76 to 57, but adds some on itk_KmeansT1PrelimSeg and
  // the TotalSegmentator maps (README, "Defaults"). TetGen 1.5 used to abort with it on one part
  // of Kmeans (addsteiner4recoversegment); since the short-edge collapse before TetGen it does not.
  bool relax_curves = false;
  // Then open the material wedges narrower than this (degrees) at junction curves and creases
  // by turning the patch vertices next to them about the edge (meshing::open_narrow_wedges),
  // each vertex by at most open_wedge_max_move_voxels (times the smallest spacing). 0 = off.
  // 45 rather than 30 since the angle-based relaxation (README "Relaxation targets").
  double open_wedge_deg = 45;
  double open_wedge_max_move_voxels = 0.25;
  double patch_flip_fold_deg = 30;
  double patch_flip_deviation_voxels = 0.1;
  bool repair = true;                // undo smoothing locally where it made self-intersections
  // Run the global self-intersection check after every stage, even where it is redundant: on the
  // raw surface (intersection-free by construction), and after simplification (whose collapses
  // are each checked locally with exact predicates). Off by default; report.json says per stage
  // how self-intersections were ruled out (surface.validation.*.self_intersections).
  bool full_validation = false;
  meshing::RepairOptions repair_options;  // its first_step is set from repair_first_step
  // Repair's first step back toward the raw surface (meshing::RepairOptions::first_step). Smaller
  // steps keep the junctions closer to the truth, but thinner junction wedges give TetGen more
  // slivers. 0 = by the job: 1/2 when tets follow, 1/16 for a surface-only run.
  double repair_first_step = 0;
  bool simplify = true;              // QEM simplification before tetrahedralisation
  // The pipeline's simplifier: the library's defaults but a 20 degree angle guard (the library
  // keeps 10): on the demo tets under 10 degrees 48 -> 24 and none under 5, on cgal_liver under
  // 10 degrees 271 -> 95 (README, "Defaults").
  meshing::SimplifyOptions simplify_options = [] {
    meshing::SimplifyOptions o;
    o.min_angle_deg = 20;
    return o;
  }();
  // Element size (meshing/sizing.h): a target edge length in mm, for everything and per label.
  // When set, it replaces the simplification's triangle targets: edges longer than 4/3 of the
  // target are split (meshing::split_long_edges), those shorter than 4/5 of it collapsed (the
  // simplifier's sizing mode, with all its guards); then the flips and the relaxation as
  // always. The tets follow: a label's largest tet volume (TetGen's regional -a) is that of the
  // regular tet of its edge length, unless tetra_options sets its own. Needs simplify.
  meshing::EdgeSizing sizing;
  // With a sizing, the error bound of max_error_voxels is replaced by this one (voxels, times
  // the smallest spacing): there the target length, not a triangle count, says how far to go,
  // and the tighter bound keeps the Hausdorff distance to the smoothed surface under half a
  // voxel. Demo at 3 mm: 0.74 voxel with 0.5, 0.49 with 0.25, for 0.7% more triangles.
  double sizing_max_error_voxels = 0.25;
  // With a sizing, labels without a length of their own keep at least this many elements across
  // their thickness (meshing::cap_by_thickness: 4 V / A, the diameter of a tube) on the surface;
  // their tets' volume bound stays that of the global length. 0 = off.
  double sizing_elements_across = 3;
  // Also bound the simplification error by this many voxels (times the smallest spacing); the
  // stricter of this and simplify_options.max_error wins. Keeps small or detailed inputs from
  // being simplified beyond their shape when the ratio target alone would. 0 = off.
  double max_error_voxels = 0.5;
  // The simplification takes the surface no farther than this many voxels (times the smallest
  // spacing) from any vertex of the smoothed surface (meshing::SimplifyOptions::max_deviation):
  // the quadric bound above is an RMS and let narrow bumps go (itk_KmeansT1PrelimSeg: 1.7 voxels
  // from the smoothed surface). Below the report's 0.5-voxel Hausdorff grade, leaving room for
  // the passes after it. 0 = off.
  double max_deviation_voxels = 0.35;
  // After the relaxation and the wedge opening: where the surface and the smoothed one are
  // farther apart than this many voxels (smallest spacing), the moves of the vertices there are
  // undone (meshing::restore_far_moves). 0 = off.
  double restore_far_voxels = 0.45;
  bool tets = true;                  // tetrahedralise (false: surface only)
  // TetGen options. The pipeline keeps the surface (-Y) by default: the tets then conform
  // exactly to surface.vtp, and on smoothed surfaces TetGen otherwise splits the boundary into
  // ~10x more tets (measured on the phantom: 258k vs 25k tets, 2.2 s vs 0.1 s) and more slivers
  // by count (under 5 degrees: 390 vs 68; as a share 0.15% vs 0.27%).
  tetra::TetrahedralizeOptions tetra_options = default_tetra_options();
  // Sliver pass after TetGen (tetra::remove_slivers): bad tets' cavities re-tetrahedralised from
  // one new point (or, as an option, CGAL tetrahedral remeshing), the surface kept. Only with
  // tetra_options.preserve_surface.
  bool sliver_pass = true;
  tetra::SliverPassOptions sliver_options;
  // After the sliver pass, up to this many rounds of: split at their mid-points the surface
  // edges that a bad tet's vertex sees at more than 90 degrees (tetra::encroached_edges_of_bad_tets,
  // meshing::split_edges; the surface keeps its shape), then TetGen and the sliver pass again.
  // A round is kept only when it leaves fewer bad tets and no worse an angle. 0 = off.
  int split_encroached_rounds = 0;
  // After the sliver pass (and the rounds above): move the free vertices of bad tets along the
  // surface (tetra::move_surface_vertices; surface.vtp and the tets move together and still
  // conform). Vertices on the background too unless surface_moves_interior_only, each such move
  // checked for crossings with meshing's exact self-intersection test.
  bool move_surface_vertices = true;
  bool surface_moves_interior_only = false;
  tetra::SurfaceMoveOptions surface_move_options;
  // Quality targets for the report's "quality" section (bad_tets lists what misses them).
  tetra::QualityOptions quality_options;
  // Hard bound: when > 0 and the smallest dihedral angle of the final tets is below it, the run
  // fails (kTetgenFailed, CLI exit 5) after the report is made. Degrees; 0 = off.
  double require_min_dihedral_deg = 0;
  // Measure the final tets (or surface) against the input: report.json "agreement".
  bool agreement = true;

  static tetra::TetrahedralizeOptions default_tetra_options() {
    tetra::TetrahedralizeOptions t;
    t.preserve_surface = true;
    // A label's tet volume may differ from its surface's by 1e-4 (relative) before the run
    // fails. Tets are labelled from the surface (tetra::TetrahedralizeReport::relabelled_tets),
    // but where TetGen does not keep a surface triangle as a face the seeds' attributes decide;
    // on itk_KmeansT1PrelimSeg (10k pieces) that leaves 11 mm^3 of 8.76e6 (1.2e-6) with a
    // neighbouring label. Both volumes are in report.json per label.
    t.volume_tolerance = 1e-4;
    // Full optimisation (flips, smoothing, insertion/deletion at level 9) towards a 150 degree
    // largest dihedral angle. Measured on the phantom (96): slivers under 5 degrees 125 -> 62,
    // min dihedral 0.41 -> 1.53 degrees, at no extra time (2.6 s vs 3.8 s, noisy machine).
    t.optimize_level = 9;
    t.optimize_max_dihedral_deg = 150;
    return t;
  }
};

// Progress of the stages, for a CLI or GUI. Any member may be empty.
struct StageCallbacks {
  std::function<void(const std::string& stage)> begin;
  std::function<void(const std::string& stage, double fraction)> progress;
  std::function<void(const std::string& stage, double seconds)> end;
};

struct PipelineResult {
  SurfaceMesh surface;       // final surface (smoothed, repaired, simplified): the tets conform to it
  TetMesh tets;              // empty when options.tets is false
  std::string report_json;   // the "surface", "simplification", "tets", "agreement" and "timing" sections
};

// Runs the pipeline on `volume`. `table` only feeds names into the report. On failure the status
// says why; when `failure_report_json` is given it receives what is known (e.g. where
// self-intersections remain).
StatusOr<PipelineResult> run_pipeline(const LabelVolume& volume, const LabelTable& table,
                                      const PipelineOptions& options,
                                      const StageCallbacks& callbacks = {},
                                      std::string* failure_report_json = nullptr);

}  // namespace labelmesh::pipelines
