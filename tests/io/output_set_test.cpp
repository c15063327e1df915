// OutputSet: staged files appear only on commit(), a set destroyed without commit leaves no
// temporary and keeps an earlier output intact, and a folder that cannot be created is a clear
// error (provoked with a path under a regular file, since CI runs as root).
#include "labelmesh/io/output_set.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "io/write_test_util.h"
#include "labelmesh/io/write_surface.h"

namespace labelmesh::io {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// All files below `dir`, relative, sorted.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    names.push_back(fs::relative(e.path(), dir).string() + (e.is_directory() ? "/" : ""));
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputSet, PrepareCreatesNestedFolder) {
  ScratchDir dir;
  OutputSet out(dir.file("a/b/c"));
  ASSERT_TRUE(out.prepare().ok());
  EXPECT_TRUE(fs::is_directory(dir.file("a/b/c")));
  EXPECT_TRUE(fs::is_empty(dir.file("a/b/c")));  // the write probe is removed
}

TEST(OutputSet, CommitRenamesStagedFiles) {
  ScratchDir dir;
  OutputSet out(dir.file("run"));
  ASSERT_TRUE(out.prepare().ok());
  const std::string a = out.stage("surface.vtp");
  const std::string b = out.stage("labels/liver.stl");
  EXPECT_EQ(out.stage("surface.vtp"), a);  // same name, same temp
  EXPECT_NE(a, out.final_path("surface.vtp"));
  EXPECT_EQ(fs::path(a).parent_path(), fs::path(dir.file("run")));  // same folder: atomic rename
  EXPECT_EQ(fs::path(b).parent_path(), fs::path(dir.file("run/labels")));
  spit(a, "surface");
  spit(b, "liver");
  EXPECT_FALSE(fs::exists(dir.file("run/surface.vtp")));
  ASSERT_TRUE(out.commit().ok());
  EXPECT_EQ(listing(dir.file("run")),
            (std::vector<std::string>{"labels/", "labels/liver.stl", "surface.vtp"}));
  EXPECT_EQ(slurp(dir.file("run/surface.vtp")), "surface");
  EXPECT_EQ(slurp(dir.file("run/labels/liver.stl")), "liver");
  EXPECT_TRUE(out.staged_names().empty());
}

TEST(OutputSet, CommitReplacesAnOlderOutput) {
  ScratchDir dir;
  spit(dir.file("surface.vtp"), "old");
  OutputSet out(dir.path().string());
  ASSERT_TRUE(out.prepare().ok());
  spit(out.stage("surface.vtp"), "new");
  EXPECT_EQ(slurp(dir.file("surface.vtp")), "old");
  ASSERT_TRUE(out.commit().ok());
  EXPECT_EQ(slurp(dir.file("surface.vtp")), "new");
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"surface.vtp"}));
}

TEST(OutputSet, DestructionWithoutCommitRemovesTemporariesAndKeepsOldFiles) {
  ScratchDir dir;
  spit(dir.file("surface.vtp"), "good earlier output");
  {
    OutputSet out(dir.path().string());
    ASSERT_TRUE(out.prepare().ok());
    // A real writer into the staged name, then a failure elsewhere: no commit.
    ASSERT_TRUE(write_surface_vtp(out.stage("surface.vtp"), testing::two_boxes(), {}).ok());
    spit(out.stage("labels/liver.stl"), "half a file");
    EXPECT_EQ(listing(dir.path()).size(), 4u);  // old file, temp, labels/, temp
  }
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"surface.vtp"}));
  EXPECT_EQ(slurp(dir.file("surface.vtp")), "good earlier output");
}

TEST(OutputSet, CommitFailsWithoutRenamingWhenAStagedFileIsMissing) {
  ScratchDir dir;
  spit(dir.file("a.txt"), "old a");
  {
    OutputSet out(dir.path().string());
    ASSERT_TRUE(out.prepare().ok());
    spit(out.stage("a.txt"), "new a");
    out.stage("b.txt");  // never written (its writer failed)
    const Status s = out.commit();
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_NE(s.message().find("b.txt: staged file was not written"), std::string::npos)
        << s.message();
    EXPECT_EQ(slurp(dir.file("a.txt")), "old a");
  }
  EXPECT_EQ(listing(dir.path()), (std::vector<std::string>{"a.txt"}));
  EXPECT_EQ(slurp(dir.file("a.txt")), "old a");
}

TEST(OutputSet, UncreatableFolderIsAClearError) {
  ScratchDir dir;
  spit(dir.file("file.txt"), "I am a file");
  const std::string bad = dir.file("file.txt/sub");
  OutputSet out(bad);
  const Status s = out.prepare();
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_EQ(s.message().rfind(bad + ": cannot create", 0), 0u) << s.message();
  // A writer given a staged path there fails with the path in the message, and nothing appears.
  const std::string staged = out.stage("surface.vtp");
  const Status w = write_surface_vtp(staged, testing::two_boxes(), {});
  EXPECT_EQ(w.code(), StatusCode::kIoError);
  EXPECT_EQ(w.message().rfind(staged + ": ", 0), 0u) << w.message();
  EXPECT_EQ(out.commit().code(), StatusCode::kIoError);
  EXPECT_EQ(slurp(dir.file("file.txt")), "I am a file");
}

TEST(OutputSet, PrepareOnAnExistingFileIsAnError) {
  ScratchDir dir;
  spit(dir.file("file.txt"), "x");
  OutputSet out(dir.file("file.txt"));
  const Status s = out.prepare();
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_EQ(s.message().rfind(dir.file("file.txt") + ": cannot create", 0), 0u) << s.message();
}

TEST(OutputSet, PrepareRemovesTemporariesOfDeadRunsOnly) {
  ScratchDir dir;
  // A pid that is certainly gone: a child that exited and was reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child);
  const std::string alive = std::to_string(::getppid());  // our parent runs
  fs::create_directories(dir.file("labels"));
  const std::vector<std::string> stale = {
      "." "surface.vtp.labelmesh-tmp-" + dead + "-0",
      "labels/.liver.stl.labelmesh-tmp-" + dead + "-7",
      ".tets.node.labelmesh-tmp-" + dead + "-3.base.ele",
      ".labelmesh-write-test-" + dead,
  };
  const std::vector<std::string> kept = {
      ".surface.vtp.labelmesh-tmp-" + alive + "-0",  // a run still going
      ".hidden-user-file",
      "surface.vtp",
      "labels/liver.stl",
      ".notes.labelmesh-tmp-x-1",  // not a pid
  };
  for (const auto& n : stale) spit(dir.file(n), "partial");
  for (const auto& n : kept) spit(dir.file(n), "keep");
  OutputSet out(dir.path().string());
  ASSERT_TRUE(out.prepare().ok());
  for (const auto& n : stale) EXPECT_FALSE(fs::exists(dir.file(n))) << n << " left behind";
  for (const auto& n : kept) EXPECT_EQ(slurp(dir.file(n)), "keep") << n << " touched";
}

}  // namespace
}  // namespace labelmesh::io
