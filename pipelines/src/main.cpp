// labelmesh: multi-label segmentation -> conforming non-manifold surface -> labelled tetrahedra.
//
//   labelmesh mesh INPUT -o OUTDIR [options]
//   labelmesh demo -o OUTDIR [--size N] [options]
//   labelmesh validate MESH --reference SEG [-o OUTDIR]   (pipelines/src/validate_command.cpp)
//   labelmesh batch INPUT... -o OUTDIR [--jobs N] [options]   (batch_command.cpp)
//
// This file only parses options, reads the input, calls pipelines::run_pipeline and writes the
// outputs through io::OutputSet (all or nothing). Exit codes are listed in kExitCodes.
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "huge_pages.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/io/label_table.h"
#include "labelmesh/io/output_set.h"
#include "labelmesh/io/read_label_image.h"
#include "labelmesh/io/relabel.h"
#include "labelmesh/io/write_surface.h"
#include "labelmesh/io/write_tets.h"
#include "labelmesh/pipelines/config.h"
#include "labelmesh/pipelines/pipeline.h"
#include "labelmesh/pipelines/report_html.h"
#include "labelmesh/pipelines/validate.h"
#include "batch_command.h"

namespace {

using namespace labelmesh;
using json = nlohmann::ordered_json;

enum ExitCode {
  kExitOk = 0,
  kExitInternal = 1,
  kExitUsage = 2,
  kExitBadInput = 3,
  kExitValidation = 4,
  kExitTetgen = 5,
  kExitOutput = 6,
};

const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  internal error\n"
    "  2  bad command line, config file or preset\n"
    "  3  bad input (unreadable, corrupt, 2D/4D, non-integral or negative labels, no labelled voxel)\n"
    "  4  surface validation failed (self-intersections that could not be repaired)\n"
    "  5  TetGen failed, or the tets miss --require-min-dihedral\n"
    "  6  the output folder cannot be written\n";

int exit_code_for(const Status& s) {
  switch (s.code()) {
    case StatusCode::kOk: return kExitOk;
    case StatusCode::kInvalidInput: return kExitBadInput;
    case StatusCode::kIoError: return kExitBadInput;
    case StatusCode::kValidationFailed: return kExitValidation;
    case StatusCode::kTetgenFailed: return kExitTetgen;
    case StatusCode::kInvalidArgument: return kExitUsage;
    case StatusCode::kInternal: return kExitInternal;
  }
  return kExitInternal;
}

struct CliSettings {
  std::string input;
  std::string output;
  int size = 96;
  bool quiet = false;
  std::string smooth_method = "sinc";
  std::string place_domain_junctions = "auto", contacts_follow_curves = "off";
  bool no_tets = false;
  std::string formats = "vtp,vtu,msh";
  std::string space = "LPS";
  std::string labels_file;
  std::string labels_only;
  std::vector<std::string> merges;
  bool flatten_layers = false;
  std::string nifti_transform = "auto";
  std::vector<std::string> max_volume_label;
  std::vector<std::string> edge_length_label;
  std::string preset;
  std::string config;
  bool no_html = false;
  bool report_label_slices = false;
  std::string sliver_method = "insert";
};

const std::set<std::string> kFormats = {"vtp", "vtk", "stl", "obj", "ply", "vtu", "msh", "mesh", "inp", "feb", "tetgen"};

void add_pipeline_options(CLI::App* app, CliSettings& s, pipelines::PipelineOptions& o) {
  app->add_option("-o,--output", s.output, "Output folder (created if needed)")->required();
  app->add_option("--preset", s.preset, "Named preset from pipelines/presets (e.g. liver-fe); options given here override it");
  app->add_option("--config", s.config, "Config file (TOML or JSON) of option = value; command-line options override it");
  app->add_option("--threads", o.threads, "Worker threads, 0 = all cores")->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_flag("-q,--quiet", s.quiet, "No progress on stderr");
  // Smoothing (paper section 4).
  app->add_option("--smooth", s.smooth_method, "Smoothing: sinc (windowed-sinc low pass), taubin, laplacian or none")
      ->capture_default_str()->check(CLI::IsMember({"sinc", "taubin", "laplacian", "none"}));
  app->add_option("--smooth-iterations", o.smooth.iterations, "Smoothing iterations (sinc: filter degree; Taubin: lambda/mu pairs)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--smooth-pass-band", o.smooth.pass_band, "Windowed sinc: pass band of the graph Laplacian, 0 < k < 2 (smaller = smoother)")
      ->capture_default_str();
  app->add_flag("--smooth-guard,!--no-smooth-guard", o.smooth.feature_guard, "Windowed sinc: keep structures as small as the terraces (thin tubes, lone voxels) by blending to a gentler filter where the strong one moves a vertex over 0.6-1 voxel (default: on)")
      ->capture_default_str();
  app->add_option("--place-domain-junctions", s.place_domain_junctions,
                  "Start the smoothing of the curves where two materials meet the background from sub-voxel positions (the material indicator's half crossing) rather than the voxel lattice, which lies inside the true boundary there: on, off, or auto (on for --no-tets)")
      ->capture_default_str()->check(CLI::IsMember({"auto", "on", "off"}));
  app->add_option("--contacts-follow-curves", s.contacts_follow_curves,
                  "Where regions touch only along a voxel edge or at a corner, let those nodes move along the junction curves through them rather than stay on the voxel lattice (the paper): removes the dimples there, but squeezes triangles on the contacts: on, off, or auto (on for --no-tets)")
      ->capture_default_str()->check(CLI::IsMember({"auto", "on", "off"}));
  app->add_option("--smooth-lambda", o.smooth.lambda, "Smoothing factor lambda, 0 < lambda < 1")->capture_default_str();
  app->add_option("--smooth-mu", o.smooth.mu, "Taubin factor mu, mu < -lambda")->capture_default_str();
  app->add_flag("--resolve-contacts,!--no-resolve-contacts", o.resolve_contacts,
                "Before extraction, change single voxels where regions touch only along a voxel edge or at a corner (each such contact is a 0-degree wedge that fills with slivers); report.json lists the changes")
      ->capture_default_str();
  app->add_flag("--contacts-keep-lone-voxels,!--contacts-remove-lone-voxels", o.contacts_keep_lone_voxels,
                "With --resolve-contacts: never change a voxel that has no face neighbour of its own label (a one-voxel structure); with --contacts-remove-lone-voxels more contacts go, but such specks may vanish")
      ->capture_default_str();
  app->add_option("--split-encroached-rounds", o.split_encroached_rounds,
                  "After the sliver pass: rounds of splitting, at their mid-points, the surface edges that a bad tet's vertex sees at over 90 degrees, then TetGen and the sliver pass again; a round is kept only when it improves the tets (0 = off)")
      ->capture_default_str()->check(CLI::Range(0, 10));
  app->add_flag("--move-surface-vertices,!--no-move-surface-vertices", o.move_surface_vertices,
                "After the sliver pass: move the free vertices of tets outside the quality targets along the surface (towards points of their own triangles, curve vertices along their curves), when that raises the worst angle of their tets; a vertex on the background only when its triangles then cross no other (exact test); surface.vtp moves with the tets")
      ->capture_default_str();
  app->add_flag("--surface-moves-interior-only", o.surface_moves_interior_only,
                "With --move-surface-vertices: move only vertices with tets all around them (none on the background)")
      ->capture_default_str();
  app->add_option("--zip-voxels", o.zip_voxels,
                  "After smoothing, where four labels meet along a line: weld junction vertices closer than this many voxels and zip triangles whose apex lies that close to the opposite edge; 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--zip-collapse-voxels", o.zip_collapse_voxels,
                  "With the junction zip: also collapse edges shorter than this many voxels (a cap's apex next to an end of its edge); 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--min-vertex-gap-voxels", o.min_vertex_gap_voxels,
                  "Before TetGen, move apart vertices closer than this many voxels that share no edge (TetGen would merge them); 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_flag("--flip-edges,!--no-flip-edges", o.patch_flips,
                "After simplification, flip edges inside each interface patch where the other diagonal makes better triangles (nearly flat pairs only; junction curves kept) (default: on)")
      ->capture_default_str();
  app->add_flag("--relax-vertices,!--no-relax-vertices", o.patch_relaxation,
                "After simplification, move each vertex inside an interface patch toward its neighbours' centre along the surface where that rounds its triangles (junction curves kept) (default: on)")
      ->capture_default_str();
  app->add_flag("--relax-curves,!--no-relax-curves", o.relax_curves,
                "The relaxation also slides vertices inside junction curves along them where that rounds their triangles (default: off; it helps on some inputs and not on others, README \"Defaults\")")
      ->capture_default_str();
  app->add_option("--open-wedges-deg", o.open_wedge_deg,
                  "After the relaxation, open wedges of a region narrower than this (degrees) where patches meet, by turning the patch vertices beside them: every tet in a wedge has a dihedral angle no larger; 0 = off")
      ->capture_default_str()->check(CLI::Range(0.0, 60.0));
  app->add_option("--open-wedges-max-move-voxels", o.open_wedge_max_move_voxels,
                  "Wedge opening: the farthest a vertex may move, voxels")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app->add_option("--flip-max-fold", o.patch_flip_fold_deg,
                  "Edge flips: largest angle between the two triangles' normals, degrees")
      ->capture_default_str()->check(CLI::Range(0.0, 90.0));
  app->add_option("--flip-max-deviation-voxels", o.patch_flip_deviation_voxels,
                  "Edge flips: largest distance a flip may move the surface, voxels (0 = bound by the fold only)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_flag("--repair,!--no-repair", o.repair, "Undo smoothing locally where it made triangles intersect (default: on)")->capture_default_str();
  app->add_flag("--full-validation", o.full_validation, "Global self-intersection check after every stage, also where it is redundant (raw surface, after the locally guarded simplification) (default: off)");
  app->add_option("--repair-rounds", o.repair_options.max_rounds, "Rounds of local repair")->capture_default_str();
  app->add_option("--repair-first-step", o.repair_first_step,
                  "Repair: fraction of the way back to the raw surface a vertex goes when first touched, doubling each further time (0 = 1/2 with tets, 1/16 surface-only)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  // Simplification (paper section 5).
  app->add_flag("--simplify,!--no-simplify", o.simplify, "QEM simplification before tetrahedralisation (default: on)")->capture_default_str();
  app->add_option("--target-triangles", o.simplify_options.target_triangles, "Simplify to at most N triangles (0 = unused)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--target-ratio", o.simplify_options.target_ratio, "Simplify to at most RATIO x the raw triangles (0 = unused)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app->add_option("--max-error", o.simplify_options.max_error, "Largest simplification error, mm (0 = unbounded)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--max-error-voxels", o.max_error_voxels,
                  "Also bound the simplification error by this many voxels (smallest spacing); 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--max-deviation-voxels", o.max_deviation_voxels,
                  "The simplification moves the surface no farther than this many voxels (smallest spacing) from any vertex of the smoothed surface; 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--restore-far-voxels", o.restore_far_voxels,
                  "After the relaxation and the wedge opening, undo their moves where the surface is farther than this many voxels from the smoothed one (either way); 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--edge-length", o.sizing.edge_length,
                  "Target edge length of the surface and the tets, mm: replaces --target-ratio/--target-triangles "
                  "(edges over 4/3 of it split, under 4/5 of it collapsed; tets up to the regular tet's volume) (0 = off)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--sizing-max-error-voxels", o.sizing_max_error_voxels,
                  "With --edge-length: the simplification error bound in voxels (smallest spacing), in place of --max-error-voxels; 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--elements-across", o.sizing_elements_across,
                  "With --edge-length: a label thinner than this many target lengths (thickness 4 V / A) gets a finer length of its own; 0 = off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--edge-length-label", s.edge_length_label,
                  "Target edge length for one label, LABEL:MM (repeatable); where labels meet the smaller one holds");
  app->add_option("--min-angle", o.simplify_options.min_angle_deg, "Smallest triangle angle a collapse may create, degrees")
      ->capture_default_str()->check(CLI::Range(0.0, 60.0));
  // Tetrahedralisation (TetGen).
  app->add_flag("--no-tets", s.no_tets, "Surface only: no tetrahedra (default: tets are made)");
  app->add_flag("--agreement,!--no-agreement", o.agreement,
                "Measure the outputs against the input: Dice, distances, components (default: on)")->capture_default_str();
  app->add_flag("--quality,!--no-quality", o.tetra_options.quality, "TetGen quality refinement -q (default: on)")->capture_default_str();
  app->add_option("--max-radius-edge", o.tetra_options.max_radius_edge, "TetGen -q radius-edge bound")->capture_default_str();
  app->add_option("--min-dihedral", o.tetra_options.min_dihedral_deg, "TetGen -q minimum dihedral angle, degrees")->capture_default_str();
  app->add_option("--max-volume", o.tetra_options.max_volume, "Largest tet volume, mm^3 (0 = unbounded)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--max-volume-label", s.max_volume_label, "Largest tet volume for one label, LABEL:MM3 (repeatable)");
  app->add_flag("--preserve-surface,!--no-preserve-surface", o.tetra_options.preserve_surface,
                "Keep the surface unchanged: no Steiner points on it, TetGen -Y (default: on)")->capture_default_str();
  app->add_option("--optimize-level", o.tetra_options.optimize_level, "TetGen mesh optimisation level -O, 0..9")
      ->capture_default_str()->check(CLI::Range(0, 9));
  app->add_option("--optimize-max-dihedral", o.tetra_options.optimize_max_dihedral_deg,
                  "TetGen optimiser target -o/DEG: largest dihedral angle it works towards, degrees (0 = TetGen's 165)")
      ->capture_default_str();
  app->add_flag("--sliver-pass,!--no-sliver-pass", o.sliver_pass,
                "After TetGen, remesh the cells near bad tets with CGAL, the surface kept (default: on)")->capture_default_str();
  app->add_option("--sliver-method", s.sliver_method,
                  "Sliver pass: insert (a new interior point per cavity around a bad tet) or cgal (CGAL tetrahedral remeshing)")
      ->capture_default_str()->check(CLI::IsMember({"insert", "cgal"}));
  app->add_option("--sliver-rounds", o.sliver_options.rounds, "Sliver pass (insert): passes over the bad tets")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app->add_option("--sliver-iterations", o.sliver_options.iterations, "Sliver pass (cgal): CGAL remeshing iterations")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app->add_option("--sliver-radius", o.sliver_options.radius_edges,
                  "Sliver pass (cgal): remesh cells within this many edge lengths of a bad tet (0 = all cells)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--quality-min-dihedral", o.quality_options.min_dihedral_deg,
                  "Report: tets with a dihedral angle below this are listed as bad, degrees")->capture_default_str();
  app->add_option("--quality-max-dihedral", o.quality_options.max_dihedral_deg,
                  "Report: tets with a dihedral angle above this are listed as bad, degrees")->capture_default_str();
  app->add_option("--require-min-dihedral", o.require_min_dihedral_deg,
                  "Fail (exit 5) when the smallest dihedral angle is below DEG; 0 = off (the report lists bad tets)")
      ->capture_default_str()->check(CLI::Range(0.0, 70.0));
  app->add_option("--tetgen-part-triangles", o.tetra_options.part_triangles,
                  "Surfaces of more triangles than this are tetrahedralised in parts of whole labels, in parallel, then merged (0 = one TetGen run)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--tetgen-switches", o.tetra_options.extra_switches, "Expert: extra TetGen switches appended (e.g. o/150)");
  // Labels and formats.
  app->add_option("--labels", s.labels_file, "Label names/colours: ITK-SNAP, 3D Slicer or FreeSurfer table");
  app->add_option("--labels-only", s.labels_only, "Mesh only these labels, e.g. 3,5,7 (the rest becomes background)");
  app->add_option("--merge", s.merges, "Merge label A into label B, A:B (repeatable)");
  app->add_flag("--flatten-layers", s.flatten_layers, "Flatten an overlapping multi-layer .seg.nrrd (highest layer wins)");
  app->add_option("--nifti-transform", s.nifti_transform,
                  "NIfTI frame: auto (sform if sform_code > 0, else qform, else pixdim: nibabel's and FSL's rule), qform or sform")
      ->capture_default_str()->check(CLI::IsMember({"auto", "qform", "sform"}));
  app->add_option("--formats", s.formats, "Comma-separated outputs: vtp,vtk,stl,obj,ply (surface); vtu,msh,mesh,inp,feb,tetgen (tets)")
      ->capture_default_str();
  app->add_flag("--no-html", s.no_html, "Do not write report.html (default: written beside report.json)");
  app->add_flag("--report-label-slices", s.report_label_slices,
                "report.html: also three slices through each label's centroid (default: off)");
  app->add_option("--space", s.space, "Coordinate frame of the outputs: LPS (ITK, default) or RAS (3D Slicer models)")
      ->capture_default_str()->check(CLI::IsMember({"LPS", "RAS"}));
}

// Progress on stderr: a percentage on a terminal, one line per stage otherwise.
pipelines::StageCallbacks progress_printer(bool quiet) {
  pipelines::StageCallbacks cb;
  if (quiet) return cb;
  const bool tty = isatty(STDERR_FILENO);
  cb.begin = [tty](const std::string& stage) {
    if (tty) std::fprintf(stderr, "%-9s ...", stage.c_str());
  };
  cb.progress = [tty](const std::string& stage, double f) {
    if (tty) std::fprintf(stderr, "\r%-9s %3d%%", stage.c_str(), static_cast<int>(std::lround(100 * f)));
  };
  cb.end = [tty](const std::string& stage, double s) {
    std::fprintf(stderr, "%s%-9s done in %.2f s\n", tty ? "\r" : "", stage.c_str(), s);
  };
  return cb;
}

void to_ras(std::vector<Vec3>& points) {
  for (auto& p : points) {
    p[0] = -p[0];
    p[1] = -p[1];
  }
}

json input_json(const std::string& path, const io::LabelImage& image, const LabelTable& table) {
  const LabelVolume& v = image.volume;
  std::map<Label, std::int64_t> counts;
  for (Label l : v.labels) ++counts[l];
  json labels = json::array();
  for (const auto& [l, n] : counts) {
    json e{{"label", l}, {"voxels", n}, {"volume_mm3", n * v.voxel_volume()}};
    auto it = table.find(l);
    if (it != table.end()) {
      if (!it->second.name.empty()) e["name"] = it->second.name;
      if (it->second.color[0] >= 0) e["color"] = it->second.color;
    }
    labels.push_back(e);
  }
  json j{{"path", path},
         {"pixel_type", image.pixel_type},
         {"dimensions", v.dims},
         {"spacing", v.spacing},
         {"origin", v.origin},
         {"direction", v.direction},
         {"voxel_volume_mm3", v.voxel_volume()},
         {"labels", labels}};
  if (image.nifti.present) {
    auto rows = [](const std::array<double, 16>& m) {
      json r = json::array();
      for (int i = 0; i < 4; ++i) r.push_back({m[i * 4], m[i * 4 + 1], m[i * 4 + 2], m[i * 4 + 3]});
      return r;
    };
    j["nifti"] = {{"transform_used", image.nifti.used},
                  {"qform_code", image.nifti.qform_code},
                  {"sform_code", image.nifti.sform_code},
                  {"qform_ras", rows(image.nifti.qform)},
                  {"sform_ras", rows(image.nifti.sform)},
                  {"qform_sform_disagree", image.nifti.disagree},
                  {"qform_sform_distance_mm", image.nifti.disagreement_mm}};
  }
  j["warnings"] = image.warnings;
  return j;
}

json effective_config(const CLI::App* app) {
  json j = json::object();
  for (const CLI::Option* opt : app->get_options()) {
    if (opt->get_lnames().empty()) continue;
    const std::string key = opt->get_lnames()[0];
    if (key == "help" || key == "config" || key == "preset") continue;
    if (opt->count() > 0) {
      if (opt->get_multi_option_policy() == CLI::MultiOptionPolicy::TakeAll) {
        j[key] = opt->results();
      } else {
        j[key] = opt->as<std::string>();  // the value that won (the last one)
      }
    } else {
      j[key] = opt->get_default_str();
    }
  }
  return j;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  struct rusage c {};
  getrusage(RUSAGE_CHILDREN, &c);  // TetGen runs in a child process (tetra/src/tetgen_driver.cpp)
  return std::max(u.ru_maxrss, c.ru_maxrss) / 1024.0;
}

struct Run {
  CliSettings s;
  pipelines::PipelineOptions o;
};

int fail(const std::string& message, int code) {
  std::fprintf(stderr, "labelmesh: error: %s\n", message.c_str());
  return code;
}

int execute(const std::string& command, CLI::App* sub, Run& run, const std::string& argv0) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  CliSettings& s = run.s;
  pipelines::PipelineOptions& o = run.o;
  o.tets = !s.no_tets;
  o.sliver_options.method = s.sliver_method == "cgal" ? tetra::SliverMethod::kCgalRemeshing : tetra::SliverMethod::kInsertion;
  o.smooth.method = s.smooth_method == "none"        ? core::SmoothMethod::kNone
                    : s.smooth_method == "laplacian" ? core::SmoothMethod::kLaplacian
                    : s.smooth_method == "taubin"    ? core::SmoothMethod::kTaubin
                                                     : core::SmoothMethod::kWindowedSinc;
  const auto refinement = [](const std::string& v) {
    using R = pipelines::PipelineOptions::Refinement;
    return v == "on" ? R::kOn : v == "off" ? R::kOff : R::kAuto;
  };
  o.place_domain_junctions = refinement(s.place_domain_junctions);
  o.contacts_follow_curves = refinement(s.contacts_follow_curves);
  for (const auto& spec : s.max_volume_label) {
    const auto colon = spec.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument(spec);
      const long label = std::stol(spec.substr(0, colon));
      const double vol = std::stod(spec.substr(colon + 1));
      if (label <= 0 || label > 2147483647L || !(vol > 0)) throw std::invalid_argument(spec);
      o.tetra_options.max_volume_per_label[static_cast<Label>(label)] = vol;
    } catch (const std::exception&) {
      return fail("--max-volume-label '" + spec + "': expected LABEL:MM3 with LABEL > 0 and MM3 > 0", kExitUsage);
    }
  }
  for (const auto& spec : s.edge_length_label) {
    const auto colon = spec.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument(spec);
      std::size_t used = 0;
      const long label = std::stol(spec.substr(0, colon), &used);
      if (used != colon) throw std::invalid_argument(spec);
      const std::string len_text = spec.substr(colon + 1);
      const double len = std::stod(len_text, &used);
      if (used != len_text.size() || label <= 0 || label > 2147483647L || !(len > 0) || !std::isfinite(len)) {
        throw std::invalid_argument(spec);
      }
      o.sizing.per_label[static_cast<Label>(label)] = len;
    } catch (const std::exception&) {
      return fail("--edge-length-label '" + spec + "': expected LABEL:MM with LABEL > 0 and MM > 0", kExitUsage);
    }
  }
  if (o.sizing.enabled() && !o.simplify) {
    return fail("--edge-length/--edge-length-label need the simplification stage (it collapses the short edges): drop --no-simplify",
                kExitUsage);
  }
  std::vector<std::string> formats;
  {
    std::stringstream ss(s.formats);
    std::string f;
    while (std::getline(ss, f, ',')) {
      f.erase(0, f.find_first_not_of(" "));
      f.erase(f.find_last_not_of(" ") + 1);
      if (f.empty()) continue;
      if (!kFormats.count(f)) return fail("--formats: unknown format '" + f + "'", kExitUsage);
      formats.push_back(f);
    }
  }
  auto wants = [&](const std::string& f) { return std::find(formats.begin(), formats.end(), f) != formats.end(); };
  auto relabel_or = io::parse_relabel_options(s.labels_only, s.merges);
  if (!relabel_or.ok()) return fail(relabel_or.status().message(), kExitUsage);

  // The output folder must be writable before any work is done.
  io::OutputSet outputs(s.output);
  if (Status st = outputs.prepare(); !st.ok()) return fail(st.message(), kExitOutput);

  // Input.
  io::LabelImage image;
  std::string input_name;
  if (command == "demo") {
    image.volume = core::make_liver_phantom(s.size);
    image.pixel_type = "int32";
    for (Label l = 1; l <= 8; ++l) image.table[l].name = "segment_" + std::to_string(l);
    image.table[9].name = "vessel";
    input_name = "builtin:liver-phantom:" + std::to_string(s.size);
  } else {
    io::ReadOptions ro;
    ro.flatten_layers = s.flatten_layers;
    ro.nifti_transform = s.nifti_transform == "qform"   ? io::NiftiTransform::kQform
                         : s.nifti_transform == "sform" ? io::NiftiTransform::kSform
                                                        : io::NiftiTransform::kAuto;
    auto read = io::read_label_image(s.input, ro);
    if (!read.ok()) return fail(read.status().message(), kExitBadInput);
    image = std::move(read).value();
    // Warnings go to stderr even with --quiet: they say the file is not what it seems.
    for (const auto& w : image.warnings) std::fprintf(stderr, "labelmesh: warning: %s\n", w.c_str());
    input_name = s.input;
  }
  const double read_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  LabelTable table = image.table;
  if (!s.labels_file.empty()) {
    auto t = io::read_label_table(s.labels_file);
    if (!t.ok()) return fail(t.status().message(), kExitBadInput);
    for (const auto& [l, info] : *t) table[l] = info;
  }
  if (!relabel_or->only.empty() || !relabel_or->merges.empty()) {
    if (Status st = io::relabel(image.volume, *relabel_or); !st.ok()) {
      return fail((command == "demo" ? input_name : s.input) + ": " + st.message(), kExitUsage);
    }
    if (std::none_of(image.volume.labels.begin(), image.volume.labels.end(), [](Label l) { return l != 0; })) {
      return fail(input_name + ": no labelled voxel left after --labels-only/--merge", kExitBadInput);
    }
  }
  if (!s.quiet) {
    std::fprintf(stderr, "read      %s: %lldx%lldx%lld voxels, done in %.2f s\n", input_name.c_str(),
                 static_cast<long long>(image.volume.dims[0]), static_cast<long long>(image.volume.dims[1]),
                 static_cast<long long>(image.volume.dims[2]), read_seconds);
  }

  json report;
  report["program"] = {{"name", "labelmesh"}, {"version", LABELMESH_VERSION}, {"command", command},
                       {"malloc_huge_pages", pipelines::malloc_huge_pages()}};
  report["config"] = effective_config(sub);
  if (!s.preset.empty()) report["config"]["preset"] = s.preset;
  if (!s.config.empty()) report["config"]["config_file"] = s.config;
  report["input"] = input_json(input_name, image, table);

  std::string failure;
  auto result = pipelines::run_pipeline(image.volume, table, o, progress_printer(s.quiet), &failure);
  if (!result.ok()) {
    // Keep what is known for the user under a name that never replaces a good report.
    if (!failure.empty()) {
      const json f = json::parse(failure);
      for (auto& [k, v] : f.items()) report[k] = v;
      io::OutputSet fail_out(s.output);
      const std::string path = fail_out.stage("report.failed.json");
      std::ofstream(path) << report.dump(2) << "\n";
      if (fail_out.commit().ok()) {
        std::fprintf(stderr, "labelmesh: details in %s\n", fail_out.final_path("report.failed.json").c_str());
      }
    }
    return fail(input_name + ": " + result.status().message(), exit_code_for(result.status()));
  }
  pipelines::PipelineResult& r = result.value();
  const json stages_report = json::parse(r.report_json);
  for (auto& [k, v] : stages_report.items()) report[k] = v;
  report["timing_seconds"]["read"] = read_seconds;

  // Outputs, all staged, renamed into place together.
  const auto tw = Clock::now();
  if (s.space == "RAS") {
    to_ras(r.surface.points);
    to_ras(r.tets.points);
  }
  auto write = [&](const std::string& name, auto&& writer) -> Status {
    return writer(outputs.stage(name));
  };
  Status st;
  auto check = [&](Status w) {
    if (st.ok() && !w.ok()) st = w;
  };
  if (wants("vtp")) check(write("surface.vtp", [&](const std::string& p) { return io::write_surface_vtp(p, r.surface, table); }));
  if (wants("vtk")) check(write("surface.vtk", [&](const std::string& p) { return io::write_surface_vtk(p, r.surface, table); }));
  if (wants("obj")) check(write("surface.obj", [&](const std::string& p) { return io::write_surface_obj(p, r.surface, table); }));
  if (wants("ply")) check(write("surface.ply", [&](const std::string& p) { return io::write_surface_ply(p, r.surface, table); }));
  json written = json::array();
  if (wants("stl") && st.ok()) {
    auto stls = io::write_label_stls(outputs, r.surface, table);
    if (!stls.ok()) check(stls.status());
  }
  if (o.tets) {
    if (wants("vtu")) check(write("tets.vtu", [&](const std::string& p) { return io::write_tets_vtu(p, r.tets, table); }));
    if (wants("msh")) check(write("tets.msh", [&](const std::string& p) { return io::write_tets_msh(p, r.tets, table); }));
    if (wants("mesh")) check(write("tets.mesh", [&](const std::string& p) { return io::write_tets_medit(p, r.tets, table); }));
    if (wants("inp")) check(write("tets.inp", [&](const std::string& p) { return io::write_tets_abaqus(p, r.tets, table); }));
    if (wants("feb")) check(write("tets.feb", [&](const std::string& p) { return io::write_tets_febio(p, r.tets, table); }));
    if (wants("tetgen")) {
      // TetGen's three files share a base name: write them under a temporary base, then move
      // each onto its staged name.
      const std::string node = outputs.stage("tets.node");
      const std::string ele = outputs.stage("tets.ele");
      const std::string face = outputs.stage("tets.face");
      const std::string base = node + ".base";
      Status w = io::write_tets_tetgen(base, r.tets, table);
      std::error_code ec;
      for (const auto& [from, to] : {std::pair{base + ".node", node}, {base + ".ele", ele}, {base + ".face", face}}) {
        if (w.ok()) {
          std::filesystem::rename(from, to, ec);
          if (ec) w = IoError(to + ": " + ec.message());
        } else {
          std::filesystem::remove(from, ec);
        }
      }
      check(w);
    }
  }
  for (const auto& n : outputs.staged_names()) written.push_back(n);
  if (!s.no_html) written.push_back("report.html");
  written.push_back("report.json");
  report["outputs"] = {{"folder", s.output}, {"space", s.space}, {"files", written}};
  report["timing_seconds"]["write"] = std::chrono::duration<double>(Clock::now() - tw).count();
  if (st.ok() && !s.no_html) {
    // report.html shows the meshes in the input's frame (LPS), whatever --space the files use.
    const auto th = Clock::now();
    if (s.space == "RAS") {
      to_ras(r.surface.points);
      to_ras(r.tets.points);
    }
    report["timing_seconds"]["total"] = std::chrono::duration<double>(Clock::now() - t0).count();
    pipelines::ReportHtmlOptions ho;
    ho.label_slices = s.report_label_slices;
    check(pipelines::write_report_html(report.dump(), image.volume, r.surface, r.tets, table, ho,
                                       outputs.stage("report.html")));
    report["timing_seconds"]["report_html"] = std::chrono::duration<double>(Clock::now() - th).count();
  }
  report["timing_seconds"]["total"] = std::chrono::duration<double>(Clock::now() - t0).count();
  report["peak_memory_mb"] = peak_rss_mb();
  if (st.ok()) {
    const std::string rp = outputs.stage("report.json");
    std::ofstream out(rp);
    out << report.dump(2) << "\n";
    out.close();
    if (!out) st = IoError(rp + ": cannot write");
  }
  if (st.ok()) st = outputs.commit();
  if (!st.ok()) return fail(st.message(), kExitOutput);
  if (!s.quiet) {
    std::fprintf(stderr, "wrote     %zu files to %s (surface: %zu triangles; tets: %zu) in %.2f s total\n",
                 written.size(), s.output.c_str(), r.surface.triangles.size(), r.tets.tets.size(),
                 report["timing_seconds"]["total"].get<double>());
  }
  return kExitOk;
}

// Finds "--preset X"/"--config X" (or "=X") in the raw arguments.
std::string find_arg(const std::vector<std::string>& args, const std::string& name) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == name && i + 1 < args.size()) return args[i + 1];
    if (args[i].rfind(name + "=", 0) == 0) return args[i].substr(name.size() + 1);
  }
  return {};
}

// `labelmesh batch` gives its mesh options to every case: check them once with the mesh parser.
int check_mesh_options(const std::vector<std::string>& options) {
  CLI::App app{"labelmesh batch"};
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  Run run;
  app.add_option("input", run.s.input)->required();
  add_pipeline_options(&app, run.s, run.o);
  std::vector<std::string> args{"INPUT", "-o", "OUTDIR"};
  args.insert(args.end(), options.begin(), options.end());
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return fail(std::string("batch: mesh options: ") + e.what(), kExitUsage);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  pipelines::reexec_with_huge_pages(argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "batch") {
    return pipelines::run_batch_command({args.begin() + 1, args.end()}, argv[0], check_mesh_options);
  }
  // Settings from --preset and --config go before the command-line arguments (the last value
  // of an option wins), right after the subcommand.
  if (!args.empty() && (args[0] == "mesh" || args[0] == "demo")) {
    std::vector<std::string> injected;
    for (const char* key : {"--preset", "--config"}) {
      const std::string value = find_arg(args, key);
      if (value.empty()) continue;
      std::string path = value;
      if (std::string(key) == "--preset") {
        auto p = pipelines::find_preset(value, argv[0]);
        if (!p.ok()) return fail(p.status().message(), kExitUsage);
        path = *p;
      }
      auto settings = pipelines::read_config_file(path);
      if (!settings.ok()) return fail(settings.status().message(), kExitUsage);
      for (const auto& [k, v] : *settings) {
        if (k == "preset" || k == "config" || k == "output" || k == "input") {
          return fail(path + ": option '" + k + "' cannot be set in a config file", kExitUsage);
        }
      }
      for (auto& a : pipelines::settings_to_args(*settings)) injected.push_back(a);
    }
    args.insert(args.begin() + 1, injected.begin(), injected.end());
  }

  CLI::App app{"labelmesh: multi-label segmentation to a conforming non-manifold surface and labelled tetrahedra"};
  app.footer(kExitCodes);
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("labelmesh ") + LABELMESH_VERSION);
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  Run mesh_run, demo_run;
  CLI::App* mesh = app.add_subcommand("mesh", "Mesh a label image (NIfTI, NRRD, MetaImage, .seg.nrrd, DICOM folder)");
  mesh->add_option("input", mesh_run.s.input, "Label image file or DICOM folder")->required();
  add_pipeline_options(mesh, mesh_run.s, mesh_run.o);
  mesh->footer(kExitCodes);
  CLI::App* demo = app.add_subcommand("demo", "Mesh the built-in liver phantom (8 segments and a vessel)");
  demo->add_option("--size", demo_run.s.size, "Phantom size in voxels per axis")->capture_default_str()->check(CLI::Range(8, 1024));
  add_pipeline_options(demo, demo_run.s, demo_run.o);
  demo->footer(kExitCodes);
  pipelines::ValidateRequest validate_request;
  bool validate_quiet = false;
  CLI::App* validate = app.add_subcommand(
      "validate", "Measure a labelled tet mesh (.vtu, .msh, .mesh) or surface (.vtp) from any tool against a segmentation");
  validate->add_option("mesh", validate_request.mesh_path, "Mesh file: .vtu, .msh, .mesh (tets) or .vtp (labelled surface)")->required();
  validate->add_option("--reference", validate_request.reference_path, "The segmentation (label image) to compare with, or builtin:liver-phantom:N (the demo input)")->required();
  validate->add_option("-o,--output", validate_request.output_dir, "Output folder for report.json")->capture_default_str();
  validate->add_option("--labels", validate_request.labels_file, "Label names: ITK-SNAP, 3D Slicer or FreeSurfer table");
  validate->add_option("--connectivity", validate_request.connectivity, "Connectivity of the input's components: 6 or 26")
      ->capture_default_str()->check(CLI::IsMember({6, 26}));
  validate->add_option("--threads", validate_request.threads, "Worker threads, 0 = all cores")->capture_default_str()->check(CLI::NonNegativeNumber);
  validate->add_flag("-q,--quiet", validate_quiet, "No summary on stderr");
  bool validate_no_html = false;
  validate->add_flag("--no-html", validate_no_html, "Write report.json only (default: report.html too)");
  validate->footer(kExitCodes);
  app.add_subcommand("batch", "Mesh a cohort through the Snakemake workflow (see labelmesh batch --help)");
  for (CLI::App* sub : {mesh, demo}) {
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_lnames().size() && (opt->get_lnames()[0] == "merge" || opt->get_lnames()[0] == "max-volume-label")) {
        opt->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      }
    }
  }
  try {
    std::reverse(args.begin(), args.end());
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  try {
    if (validate->parsed()) {
      validate_request.html = !validate_no_html;
      return pipelines::run_validate_command(validate_request, validate_quiet);
    }
    if (mesh->parsed()) return execute("mesh", mesh, mesh_run, argv[0]);
    return execute("demo", demo, demo_run, argv[0]);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(), kExitInternal);
  }
}
