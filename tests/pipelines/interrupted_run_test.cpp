// Interrupted runs: `labelmesh demo -o DIR` killed with SIGKILL at several points (early, while
// meshing, while the outputs are being written) never damages DIR's earlier good output, and the
// next successful run leaves no temporary file behind (OutputSet::prepare() removes those of dead
// runs).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Files = std::map<std::string, std::string>;  // relative path -> bytes

Files snapshot(const fs::path& dir) {
  Files f;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    f[fs::relative(e.path(), dir).string()] =
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return f;
}

bool is_temporary(const std::string& relative) {
  return relative.find("labelmesh-tmp-") != std::string::npos ||
         relative.find("labelmesh-write-test-") != std::string::npos;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int run_to_end(const std::vector<std::string>& args) {
  const pid_t pid = spawn(args);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> demo(const fs::path& out, const std::vector<std::string>& extra) {
  std::vector<std::string> a = {LABELMESH_CLI, "demo", "-o", out.string(), "-q", "--size", "40",
                                "--formats", "vtp,stl,vtu,msh"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(InterruptedRun, SigkillAtAnyPointKeepsTheEarlierOutputAndLeavesNoTemporaries) {
  const fs::path root = fs::temp_directory_path() / ("labelmesh_kill_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path dir = root / "out", fresh = root / "fresh";
  // The earlier good output, and what a complete run of the killed command would write.
  ASSERT_EQ(run_to_end(demo(dir, {})), 0);
  const std::vector<std::string> other = {"--smooth-iterations", "3"};
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_to_end(demo(fresh, other)), 0);
  const double full_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Files old_files = snapshot(dir), new_files = snapshot(fresh);
  ASSERT_TRUE(old_files.count("labels/label_1.stl") || old_files.size() > 4) << "STL outputs missing";
  ASSERT_NE(old_files.at("surface.vtp"), new_files.at("surface.vtp")) << "the two runs must differ";

  bool saw_stale = false;
  // Delays in seconds; a negative delay means "as soon as a staged temporary file appears".
  for (double delay : {0.05, 0.2, 0.5, 1.0, -1.0, -1.0}) {
    SCOPED_TRACE("kill after " + (delay < 0 ? std::string("first temporary") : std::to_string(delay) + " s"));
    const pid_t pid = spawn(demo(dir, other));
    const auto start = std::chrono::steady_clock::now();
    if (delay >= 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    } else {
      bool seen = false;
      while (!seen && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
        std::error_code ec;
        for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
          const std::string name = e.path().filename().string();
          if (name.find("labelmesh-tmp-") != std::string::npos) seen = true;
        }
        if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    const double killed_at = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    const bool was_killed = WIFSIGNALED(status);
    const Files now = snapshot(dir);
    for (const auto& [name, bytes] : now) {
      if (is_temporary(name)) {
        saw_stale = true;
        continue;
      }
      ASSERT_TRUE(old_files.count(name)) << "unexpected file " << name;
      const bool is_old = bytes == old_files.at(name);
      // report.json and report.html hold the run's timings: any complete one is a new one.
      const bool complete_html = name == "report.html" && bytes.size() > 8 &&
                                 bytes.compare(bytes.size() - 8, 8, "</html>\n") == 0;
      const bool is_new = new_files.count(name) && (name == "report.json" || complete_html || bytes == new_files.at(name));
      if (name == "report.json" && !is_old)
        EXPECT_NO_THROW((void)nlohmann::json::parse(bytes)) << "half-written report.json";
      EXPECT_TRUE(is_old || is_new) << name << " is neither the earlier output nor a complete new one";
      // Killed well before its end (the full run takes full_seconds), nothing may have changed.
      if (was_killed && delay >= 0 && killed_at < 0.4 * full_seconds)
        EXPECT_TRUE(is_old) << name << " changed by a run killed after " << killed_at << " s of "
                            << full_seconds << " s";
    }
    for (const auto& [name, bytes] : old_files)
      EXPECT_TRUE(now.count(name)) << "earlier output " << name << " lost";
  }
  EXPECT_TRUE(saw_stale) << "no kill landed while outputs were staged: the cleanup is untested";

  // The next successful run: complete outputs, no temporaries left in the folder or labels/.
  ASSERT_EQ(run_to_end(demo(dir, {})), 0);
  const Files after = snapshot(dir);
  for (const auto& [name, bytes] : after) EXPECT_FALSE(is_temporary(name)) << "stray temporary " << name;
  for (const auto& [name, bytes] : old_files) {
    ASSERT_TRUE(after.count(name)) << name;
    // report.json and report.html hold the run's timings.
    if (name != "report.json" && name != "report.html")
      EXPECT_EQ(after.at(name), bytes) << name << " differs from the same run before";
  }
  fs::remove_all(root);
}

}  // namespace
