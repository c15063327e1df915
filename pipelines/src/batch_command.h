// `labelmesh batch INPUT... -o OUTDIR [--jobs N] [mesh options]`: runs the shipped Snakemake
// workflow (pipelines/workflow) on a cohort. Part of the CLI (prints, picks exit codes), not of
// the library.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace labelmesh::pipelines {

// Exit code of `labelmesh batch` when at least one case failed (the others succeeded).
inline constexpr int kExitSomeCasesFailed = 7;

// Checks options meant for `labelmesh mesh` with the mesh parser; returns 0, or prints the
// parser's error and returns the exit code for bad usage.
using MeshOptionsCheck = std::function<int(const std::vector<std::string>& mesh_options)>;

// The folders searched for the workflow (a folder holding `Snakefile`), in order:
// $LABELMESH_WORKFLOW_DIR, the source tree's pipelines/workflow, <prefix>/share/labelmesh/workflow
// next to the executable.
std::vector<std::string> workflow_dirs(const std::string& executable_path);

// Runs `labelmesh batch`; `args` are the arguments after "batch". Returns the exit code.
int run_batch_command(const std::vector<std::string>& args, const std::string& executable_path,
                      const MeshOptionsCheck& check_mesh_options);

}  // namespace labelmesh::pipelines
