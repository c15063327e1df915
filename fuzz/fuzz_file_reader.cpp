// libFuzzer harness: one of our real file readers on arbitrary bytes.
//
// The input is written to a temporary file with the extension the reader dispatches on
// (LABELMESH_FUZZ_EXT) and read back through the public entry point (LABELMESH_FUZZ_KIND):
//   image        io::read_label_image  (NIfTI .nii, NRRD .nrrd, .seg.nrrd, MetaImage .mha)
//   label_table  io::read_label_table  (ITK-SNAP, Slicer, FreeSurfer tables)
//   config       pipelines::read_config_file (.toml; inputs starting with '{' or '[' as .json)
// Any outcome is fine except a crash, a sanitizer report, a hang or a runaway allocation; a
// failure must come back as a Status with a message naming the file.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "labelmesh/io/label_table.h"
#include "labelmesh/io/read_label_image.h"
#include "labelmesh/pipelines/config.h"

#ifndef LABELMESH_FUZZ_EXT
#error "LABELMESH_FUZZ_EXT must be defined"
#endif

namespace {

// Temporary files this process wrote, removed when libFuzzer exits (a crash leaves them; the
// fuzz script also runs each harness in a scratch TMPDIR it removes).
std::vector<std::string>& written() {
  static std::vector<std::string> paths;  // built before the atexit handler is registered
  return paths;
}

std::string temp_path(const char* ext) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = tmp && *tmp ? tmp : "/tmp";
  std::string path = dir + "/labelmesh-fuzz-" + std::to_string(::getpid()) + ext;
  if (written().empty()) std::atexit([] {
    for (const std::string& p : written()) std::remove(p.c_str());
  });
  written().push_back(path);
  return path;
}

void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

void check_message(const labelmesh::Status& s, const std::string& path) {
  // Errors name the file (the project's rule); a violation is a bug worth stopping for.
  if (!s.ok() && s.message().find(path) == std::string::npos) {
    std::fprintf(stderr, "error message does not name the file: %s\n", s.message().c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace labelmesh;
#if defined(LABELMESH_FUZZ_CONFIG)
  const bool json = size > 0 && (data[0] == '{' || data[0] == '[');
  static const std::string toml_path = temp_path(".toml"), json_path = temp_path(".json");
  const std::string& path = json ? json_path : toml_path;
  write_file(path, data, size);
  auto r = pipelines::read_config_file(path);
  check_message(r.status(), path);
#elif defined(LABELMESH_FUZZ_LABEL_TABLE)
  static const std::string path = temp_path(LABELMESH_FUZZ_EXT);
  write_file(path, data, size);
  auto r = io::read_label_table(path);
  check_message(r.status(), path);
#else
  static const std::string path = temp_path(LABELMESH_FUZZ_EXT);
  write_file(path, data, size);
  auto r = io::read_label_image(path);
  check_message(r.status(), path);
  if (r.ok() && r->volume.labels.size() != r->volume.voxel_count()) std::abort();
#endif
  return 0;
}
