// Configuration files and presets: flat key/value files whose keys are the CLI's long option
// names without the leading dashes (e.g. `target-ratio = 0.05`). TOML (.toml) or JSON (.json).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "labelmesh/core/status.h"

namespace labelmesh::pipelines {

// One setting: key and value as text. Arrays give one entry per element; booleans "true"/"false".
using Setting = std::pair<std::string, std::string>;

// Reads a TOML or JSON config file (chosen by extension; content sniffed otherwise).
// Errors (kInvalidArgument) name the file and the problem: unreadable, syntax error, nested
// tables, values that are not strings, numbers, booleans or arrays of those.
StatusOr<std::vector<Setting>> read_config_file(const std::string& path);

// The folders searched for presets, in order: $LABELMESH_PRESET_DIR, the source tree's
// pipelines/presets, <prefix>/share/labelmesh/presets next to the executable.
std::vector<std::string> preset_dirs(const std::string& executable_path);

// Finds preset NAME (NAME.toml or NAME.json) in preset_dirs(); error lists the available ones.
StatusOr<std::string> find_preset(const std::string& name, const std::string& executable_path);

// Turns settings into command-line tokens ("--key=value", "--flag" / "--no-flag" for booleans).
std::vector<std::string> settings_to_args(const std::vector<Setting>& settings);

}  // namespace labelmesh::pipelines
