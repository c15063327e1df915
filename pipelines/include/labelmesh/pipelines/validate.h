// `labelmesh validate MESH --reference SEG [-o OUTDIR]`: the agreement report (Dice, distances,
// components) and quality figures of any labelled tet mesh or surface against a segmentation,
// including meshes made by other tools.
#pragma once

#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/io/read_label_image.h"
#include "labelmesh/io/read_mesh.h"

namespace labelmesh::pipelines {

struct ValidateRequest {
  std::string mesh_path;       // .vtu, .msh, .mesh (tets) or .vtp (labelled surface)
  std::string reference_path;  // the segmentation (any format read_label_image reads), or
                               // "builtin:liver-phantom:N", the input of `labelmesh demo --size N`
  std::string output_dir = "validation";  // receives report.json
  std::string labels_file;     // optional label table (names); else the names in the files
  int threads = 0;             // 0 = all cores
  int connectivity = 6;        // of the input's components: 6 or 26
  bool flatten_layers = false; // as ReadOptions::flatten_layers for a .seg.nrrd reference
  bool html = true;            // also write report.html (pipelines/report_html.h)
};

struct ValidateResult {
  io::LabelImage reference;
  io::MeshFile mesh;
  LabelTable table;          // the names used in the report
  std::string report_json;   // sections program, input, mesh, agreement, quality, timing_seconds
};

// Reads the mesh and the reference and measures them; writes nothing. Errors name the file:
// kInvalidInput / kIoError for an unreadable or malformed mesh, reference or label table.
StatusOr<ValidateResult> validate_mesh(const ValidateRequest& request);

// The command: validate_mesh, then OUTDIR/report.json written through io::OutputSet (all or
// nothing). Prints progress and errors on stderr (unless quiet) and returns the exit code:
// 0 success, 3 bad input, 6 the output folder cannot be written.
int run_validate_command(const ValidateRequest& request, bool quiet);

}  // namespace labelmesh::pipelines
