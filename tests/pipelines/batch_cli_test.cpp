// End-to-end tests of `labelmesh batch` (the Snakemake cohort workflow): four small cases, one a
// truncated file on purpose. Checks exit codes, summary rows (read back independently by
// check_batch_summary.py with csv, VTK and meshio), failure isolation, reruns (successful cases
// untouched, the failed one retried), that nothing is written outside OUTDIR, CSV inputs,
// usage errors, and the Slurm profile's submit command against a fake sbatch.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "run_shell.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using labelmesh::testing::RunResult;

// Runs a shell command line; returns its exit code and output.
RunResult sh(const std::string& cmd) { return labelmesh::testing::run_shell(cmd); }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// `labelmesh batch ARGS` run from `cwd`, with extra environment assignments.
RunResult batch(const fs::path& cwd, const std::string& args, const std::string& env = "") {
  return sh("cd " + q(cwd) + " && " + env + " " + LABELMESH_CLI + " batch " + args);
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("labelmesh_batch_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path data(const std::string& name) { return fs::path(LABELMESH_TEST_DATA_DIR) / name; }
fs::path source_dir() { return fs::path(LABELMESH_TEST_DATA_DIR).parent_path().parent_path(); }

// Every file and folder under d with its modification time (names relative to d).
std::map<std::string, fs::file_time_type> listing(const fs::path& d) {
  std::map<std::string, fs::file_time_type> m;
  if (!fs::exists(d)) return m;
  for (const auto& e : fs::recursive_directory_iterator(d)) m[fs::relative(e.path(), d).string()] = e.last_write_time();
  return m;
}

// An uncompressed NIfTI-1 (.nii) of int16 labels, written without ITK: a 14^3 volume holding a
// ball (label 1) and a box beside it (label 2), 1.5 mm voxels.
void write_phantom_nii(const fs::path& path) {
  const int n = 14;
  std::vector<short> v(n * n * n, 0);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double dx = x - 5, dy = y - 6.5, dz = z - 6.5;
        if (dx * dx + dy * dy + dz * dz <= 12) v[(z * n + y) * n + x] = 1;
        else if (x >= 9 && x <= 11 && y >= 4 && y <= 9 && z >= 4 && z <= 9) v[(z * n + y) * n + x] = 2;
      }
  char h[352] = {};
  auto put = [&](int off, auto value) { std::memcpy(h + off, &value, sizeof value); };
  put(0, int(348));
  short dim[8] = {3, n, n, n, 1, 1, 1, 1};
  std::memcpy(h + 40, dim, sizeof dim);
  put(70, short(4));   // DT_SIGNED_SHORT
  put(72, short(16));  // bitpix
  float pixdim[8] = {1, 1.5f, 1.5f, 1.5f, 1, 1, 1, 1};
  std::memcpy(h + 76, pixdim, sizeof pixdim);
  put(108, float(352));  // vox_offset
  std::memcpy(h + 344, "n+1\0", 4);
  std::ofstream out(path, std::ios::binary);
  out.write(h, sizeof h);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(short)));
}

// The first `bytes` bytes of a real file: a truncated gzip stream.
void write_truncated(const fs::path& from, const fs::path& to, std::size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string s(bytes, '\0');
  in.read(s.data(), static_cast<std::streamsize>(bytes));
  std::ofstream(to, std::ios::binary) << s;
}

// The summary as read by the independent checker (which also verifies the HTML page and the
// counts against the mesh files); {} with a test failure if the checker disagrees.
json checked_summary(const fs::path& out) {
  const fs::path checker = fs::path(LABELMESH_TEST_DATA_DIR).parent_path() / "pipelines" / "check_batch_summary.py";
  RunResult r = sh(std::string(LABELMESH_SYSTEM_PYTHON) + " -B " + q(checker) + " " + q(out));
  EXPECT_EQ(r.code, 0) << r.output;
  if (r.code != 0) return json::object();
  return json::parse(r.output.substr(r.output.find('{')));
}

// The four-case cohort: two tiny real segmentations, a synthetic phantom, a truncated file.
fs::path make_cohort(const fs::path& root) {
  const fs::path in = root / "in";
  fs::create_directories(in);
  fs::copy_file(data("cgal_12323.nii.gz"), in / "cgal_12323.nii.gz");
  fs::copy_file(data("cgal_420.nii.gz"), in / "cgal_420.nii.gz");
  write_phantom_nii(in / "phantom.nii");
  write_truncated(data("totalseg_example_seg_mr.nii.gz"), in / "broken.nii.gz", 3000);
  std::ofstream(in / "notes.txt") << "not a label image: skipped\n";
  return in;
}

TEST(BatchCli, FailedCaseIsIsolatedAndRetriedOkCasesAreNotRedone) {
  const fs::path root = temp_dir("cohort");
  const fs::path in = make_cohort(root);
  const fs::path cwd = root / "cwd";
  fs::create_directories(cwd);
  const fs::path out = root / "out";
  const fs::path workflow = source_dir() / "pipelines" / "workflow";
  const auto in_before = listing(in);
  const auto workflow_before = listing(workflow);
  const std::string args = q(in) + " -o " + q(out) + " --jobs 2 --threads 1 --target-ratio 0.3";

  RunResult r = batch(cwd, args);
  EXPECT_EQ(r.code, 7) << r.output;
  EXPECT_NE(r.output.find("3 of 4 cases ok, 1 failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("failed: broken (exit 3)"), std::string::npos) << r.output;
  json s = checked_summary(out);
  ASSERT_EQ(s.size(), 4u) << s.dump();
  for (const char* c : {"cgal_12323", "cgal_420", "phantom"}) {
    EXPECT_EQ(s[c]["status"], "ok") << c;
    // The mesh option reached the case: its report's effective configuration has it.
    std::ifstream rep(out / c / "report.json");
    EXPECT_EQ(json::parse(rep)["config"]["target-ratio"], "0.3") << c;
  }
  EXPECT_EQ(s["broken"]["status"], "failed");
  EXPECT_EQ(s["broken"]["exit_code"], 3);  // labelmesh's "bad input"
  EXPECT_NE(s["broken"]["message"].get<std::string>().find("broken.nii.gz"), std::string::npos);
  EXPECT_EQ(s["phantom"]["input"], (in / "phantom.nii").string());

  // Nothing outside OUTDIR: the cwd stays empty, the input folder and the workflow unchanged.
  EXPECT_TRUE(listing(cwd).empty());
  EXPECT_EQ(listing(in), in_before);
  EXPECT_EQ(listing(workflow), workflow_before);
  EXPECT_TRUE(fs::is_directory(out / ".snakemake"));

  // Rerun: the ok cases are not touched, the failed one is tried again (and fails again).
  std::map<std::string, fs::file_time_type> ok_files;
  for (const char* c : {"cgal_12323", "cgal_420", "phantom"}) {
    for (const auto& [name, t] : listing(out / c)) ok_files[std::string(c) + "/" + name] = t;
  }
  ASSERT_GE(ok_files.size(), 12u);
  const auto broken_status_time = fs::last_write_time(out / "broken" / "batch_status.json");
  r = batch(cwd, args);
  EXPECT_EQ(r.code, 7) << r.output;
  for (const auto& [name, t] : ok_files) EXPECT_EQ(fs::last_write_time(out / name), t) << name << " was redone";
  EXPECT_GT(fs::last_write_time(out / "broken" / "batch_status.json"), broken_status_time) << "failed case not retried";

  // Fix the broken input: the next run meshes it and nothing else.
  fs::copy_file(data("cgal_420.nii.gz"), in / "broken.nii.gz", fs::copy_options::overwrite_existing);
  r = batch(cwd, args);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("4 of 4 cases ok, 0 failed"), std::string::npos) << r.output;
  for (const auto& [name, t] : ok_files) EXPECT_EQ(fs::last_write_time(out / name), t) << name << " was redone";
  s = checked_summary(out);
  EXPECT_EQ(s["broken"]["status"], "ok");
  EXPECT_TRUE(listing(cwd).empty());
  EXPECT_EQ(listing(workflow), workflow_before);
  fs::remove_all(root);
}

TEST(BatchCli, CsvInputsUniqueNamesAndUsageErrors) {
  const fs::path root = temp_dir("csv");
  const fs::path list_dir = root / "lists";
  fs::create_directories(list_dir / "sub");
  fs::copy_file(data("cgal_420.nii.gz"), list_dir / "sub" / "cgal_420.nii.gz");
  std::ofstream(list_dir / "cohort.csv") << "case,input\nliver_a,sub/cgal_420.nii.gz\n";
  const fs::path out = root / "out";
  // A CSV row (input relative to the CSV) plus a file whose name another folder shares.
  RunResult r = batch(root, "lists/cohort.csv " + q(data("cgal_420.nii.gz")) + " " + q(list_dir / "sub") +
                                " -o out --no-tets");
  ASSERT_EQ(r.code, 0) << r.output;
  json s = checked_summary(out);
  ASSERT_EQ(s.size(), 3u) << s.dump();
  EXPECT_EQ(s["liver_a"]["input"], (list_dir / "sub" / "cgal_420.nii.gz").string());
  EXPECT_EQ(s["cgal_420"]["input"], data("cgal_420.nii.gz").lexically_normal().string());
  EXPECT_EQ(s["cgal_420_2"]["input"], (list_dir / "sub" / "cgal_420.nii.gz").string());
  EXPECT_FALSE(fs::exists(out / "liver_a" / "tets.vtu"));  // --no-tets reached every case
  EXPECT_TRUE(fs::exists(out / "liver_a" / "surface.vtp"));

  // Bad usage: exit 2, one clear line, and no OUTDIR made.
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"-o bad_out", "no INPUT"},
           {"lists/cohort.csv", "-o OUTDIR is required"},
           {"nowhere.nii.gz -o bad_out", "nowhere.nii.gz: no such file or folder"},
           {"lists -o bad_out", "lists: the folder holds no label image"},
           {"lists/cohort.csv -o bad_out --smooth sometimes", "--smooth"},
           {"lists/cohort.csv -o bad_out --preset no-such-preset", "unknown preset 'no-such-preset'"},
           {"lists/cohort.csv -o bad_out --jobs 0", "--jobs '0'"},
       }) {
    r = batch(root, c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(root / "bad_out")) << c.args;
  }
  r = batch(root, "--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("--profile"), std::string::npos);
  fs::remove_all(root);
}

// The shipped Slurm profile, submitting to a fake sbatch that checks the options and runs each
// job locally: proves the submit command is well-formed and the resources reach sbatch.
TEST(BatchCli, SlurmProfileSubmitsOneWellFormedJobPerCase) {
  const fs::path root = temp_dir("slurm");
  const fs::path in = root / "in";
  fs::create_directories(in);
  fs::copy_file(data("cgal_12323.nii.gz"), in / "cgal_12323.nii.gz");
  write_truncated(data("totalseg_example_seg_mr.nii.gz"), in / "broken.nii.gz", 3000);
  const fs::path bin = root / "bin";
  fs::create_directories(bin);
  fs::copy_file(fs::path(LABELMESH_TEST_DATA_DIR).parent_path() / "pipelines" / "fake_sbatch.sh", bin / "sbatch");
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const fs::path sbatch_log = root / "sbatch.log";
  // CI=true makes snakemake poll cluster jobs every second instead of every ten.
  const std::string env = "PATH=" + q(bin) + ":\"$PATH\" FAKE_SBATCH_LOG=" + q(sbatch_log) + " CI=true";
  RunResult r = batch(root, "in -o out --profile slurm --threads 1 --mem-mb 2000 --runtime 30", env);
  EXPECT_EQ(r.code, 7) << r.output;
  json s = checked_summary(root / "out");
  EXPECT_EQ(s["cgal_12323"]["status"], "ok");
  EXPECT_EQ(s["broken"]["status"], "failed");
  EXPECT_EQ(s["broken"]["exit_code"], 3);
  std::ifstream log(sbatch_log);
  std::vector<std::string> jobs;
  for (std::string l; std::getline(log, l);) jobs.push_back(l);
  ASSERT_EQ(jobs.size(), 2u) << r.output;
  for (const auto& j : jobs) {
    for (const char* opt : {"--cpus-per-task=1 ", "--mem=2000 ", "--time=30 ", "--job-name=labelmesh-"}) {
      EXPECT_NE(j.find(opt), std::string::npos) << opt << " not in: " << j;
    }
  }
  // Slurm's own job log went into the case folder.
  bool slurm_log = false;
  for (const auto& e : fs::directory_iterator(root / "out" / "cgal_12323")) {
    slurm_log |= e.path().filename().string().rfind("slurm-", 0) == 0;
  }
  EXPECT_TRUE(slurm_log);
  fs::remove_all(root);
}

}  // namespace
