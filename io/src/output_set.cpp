// OutputSet: stage files under hidden temporary names next to their final names, rename them all
// on commit(), remove them otherwise. Renames within one folder are atomic on POSIX, so a reader
// sees either the old or the new file, never a partial one.
#include "labelmesh/io/output_set.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <system_error>

namespace labelmesh::io {

namespace fs = std::filesystem;

namespace {
// Shared by all sets of the process, so two sets staging the same name never collide.
std::atomic<long> g_temp_counter{0};

// The pid in a temporary name of ours, or -1: ".<name>.labelmesh-tmp-<pid>-<n>[...]" (stage(),
// including TetGen's "<temp>.base.node") or ".labelmesh-write-test-<pid>" (prepare()).
long temp_owner(const std::string& filename) {
  static const std::regex kStaged(R"(\..*\.labelmesh-tmp-(\d{1,9})-\d+.*)");
  static const std::regex kProbe(R"(\.labelmesh-write-test-(\d{1,9}))");
  std::smatch m;
  if (std::regex_match(filename, m, kStaged) || std::regex_match(filename, m, kProbe))
    return std::stol(m[1].str());
  return -1;
}

bool process_alive(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

// Removes the temporaries of runs that were killed (their process is gone) from `folder`.
void remove_stale_temporaries(const fs::path& folder) {
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] != '.') continue;
    const long pid = temp_owner(name);
    if (pid <= 0 || pid == ::getpid() || process_alive(pid)) continue;
    std::error_code rm;
    if (it->is_regular_file(rm)) fs::remove(it->path(), rm);
  }
}
}  // namespace

OutputSet::OutputSet(std::string dir) : dir_(std::move(dir)) {}

OutputSet::~OutputSet() {
  std::error_code ec;
  for (const auto& s : staged_) fs::remove(s.temp_path, ec);
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) {
    fs::remove(*it, ec);  // only removes an empty folder
  }
}

Status OutputSet::prepare() {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) return IoError(dir_ + ": cannot create folder: " + ec.message());
  if (!fs::is_directory(dir_, ec)) return IoError(dir_ + ": cannot create folder: not a folder");
  // A run killed by SIGKILL cannot clean up: its temporaries (named after its pid) are removed
  // here, in the folder and its direct sub-folders (such as labels/), once that pid is gone.
  remove_stale_temporaries(dir_);
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code sub;
    if (it->is_directory(sub) && !it->is_symlink(sub)) remove_stale_temporaries(it->path());
  }
  const std::string probe =
      (fs::path(dir_) / (".labelmesh-write-test-" + std::to_string(::getpid()))).string();
  errno = 0;
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (f == nullptr) return IoError(dir_ + ": cannot write: " + std::strerror(errno ? errno : EIO));
  const bool ok = std::fputc('x', f) != EOF;
  const bool closed = std::fclose(f) == 0;
  fs::remove(probe, ec);
  if (!ok || !closed) return IoError(dir_ + ": cannot write: write failed");
  return Status::Ok();
}

std::string OutputSet::final_path(const std::string& relative_name) const {
  return (fs::path(dir_) / relative_name).lexically_normal().string();
}

std::string OutputSet::stage(const std::string& relative_name) {
  for (const auto& s : staged_) {
    if (s.relative == relative_name) return s.temp_path;
  }
  const fs::path final_p = fs::path(final_path(relative_name));
  const fs::path parent = final_p.parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::exists(parent, ec)) {
    // Remember every folder level we create so the destructor can remove them if unused.
    std::vector<fs::path> missing;
    for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    fs::create_directories(parent, ec);
    if (!ec) {
      for (auto it = missing.rbegin(); it != missing.rend(); ++it) created_dirs_.push_back(it->string());
    }
    // On failure the writer's open() reports "<temp path>: cannot open for writing: ...".
  }
  const std::string temp = (parent / ("." + final_p.filename().string() + ".labelmesh-tmp-" +
                                      std::to_string(::getpid()) + "-" + std::to_string(g_temp_counter++)))
                               .string();
  staged_.push_back({relative_name, final_p.string(), temp});
  return temp;
}

Status OutputSet::commit() {
  std::error_code ec;
  for (const auto& s : staged_) {
    if (!fs::is_regular_file(s.temp_path, ec)) {
      return IoError(s.final_path + ": staged file was not written");
    }
  }
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    const auto& s = staged_[i];
    fs::rename(s.temp_path, s.final_path, ec);
    if (ec) {
      // Files renamed so far stay (they are complete); the rest are removed by the destructor.
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i));
      return IoError(s.final_path + ": cannot rename from " + s.temp_path + ": " + ec.message());
    }
  }
  staged_.clear();
  created_dirs_.clear();
  return Status::Ok();
}

std::vector<std::string> OutputSet::staged_names() const {
  std::vector<std::string> names;
  for (const auto& s : staged_) names.push_back(s.relative);
  return names;
}

}  // namespace labelmesh::io
