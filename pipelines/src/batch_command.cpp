// `labelmesh batch`: a thin layer over the shipped Snakemake workflow (pipelines/workflow).
//
//   1. split the arguments into inputs, batch options (-o, --jobs, --threads, --mem-mb,
//      --runtime, --profile) and mesh options (everything else after the inputs, passed to every
//      case verbatim), and check the mesh options with the `mesh` parser;
//   2. list the cases with the workflow's own script (scripts/cohort.py cases), so the workflow
//      and this command agree on case names, and a bad input is a usage error (exit 2);
//   3. write OUTDIR/.labelmesh-batch/config.json (inputs, this executable's /proc/self/exe path,
//      mesh options, resources, a run id) and run snakemake with its working directory in
//      OUTDIR (so .snakemake/ is there too), --keep-going and --rerun-incomplete; its output goes
//      to OUTDIR/.labelmesh-batch/snakemake.log;
//   4. read OUTDIR/summary.json (written by the workflow's onsuccess/onerror handlers, checked to
//      be from this run), print the failed cases and a one-line summary, pick the exit code.
// Snakemake's bookkeeping decides what runs: a case whose report.json exists is not run again.
#include "batch_command.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "labelmesh/pipelines/config.h"

namespace labelmesh::pipelines {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitUsage = 2;
constexpr int kExitOutput = 6;

const char* kUsage =
    "labelmesh batch: mesh a cohort of label images through the Snakemake workflow\n"
    "Usage: labelmesh batch INPUT... -o OUTDIR [batch options] [mesh options]\n"
    "\n"
    "INPUT: label image files, folders (every .nii/.nii.gz/.nrrd/.nhdr/.seg.nrrd/.mha/.mhd inside)\n"
    "       or .csv files with the columns case,input (inputs relative to the CSV's folder).\n"
    "Each case goes to OUTDIR/<case>/ (case = file name without its extension, made unique);\n"
    "OUTDIR/summary.csv, summary.json and summary.html list every case. A second run with the same\n"
    "inputs redoes only the cases that failed or are missing.\n"
    "\n"
    "Batch options:\n"
    "  -o,--output OUTDIR  output folder (required); nothing is written outside it\n"
    "  -j,--jobs N         cases run at once (default 1; with --profile: jobs submitted at once)\n"
    "  --threads N         threads per case, declared to Snakemake (default: cores / jobs;\n"
    "                      with --profile: 1)\n"
    "  --mem-mb MB         memory per case, a Snakemake resource (default 4096)\n"
    "  --runtime MIN       time limit per case in minutes, a resource (default 120)\n"
    "  --profile P         Snakemake profile: a folder, or a name shipped in the workflow's\n"
    "                      profiles/ (\"slurm\": one sbatch job per case)\n"
    "Mesh options: any option of `labelmesh mesh` (see labelmesh mesh --help), given to every case.\n"
    "\n"
    "Exit codes: 0 every case succeeded, 7 some case failed (see summary.csv), 2 bad command line\n"
    "or input list, 6 OUTDIR cannot be written, 1 the workflow could not run (see\n"
    "OUTDIR/.labelmesh-batch/snakemake.log).\n";

int fail(const std::string& message, int code) {
  std::fprintf(stderr, "labelmesh: error: batch: %s\n", message.c_str());
  return code;
}

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string output;
  int jobs = 0;     // 0 = not given
  int threads = 0;  // 0 = cores / jobs
  int mem_mb = 4096;
  int runtime = 120;
  std::string profile;
  std::vector<std::string> mesh_options;
  bool help = false;
};

bool parse_positive(const std::string& text, int* value) {
  try {
    std::size_t used = 0;
    const long v = std::stol(text, &used);
    if (used != text.size() || v <= 0 || v > 1000000) return false;
    *value = static_cast<int>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// Inputs are the arguments before the first option; batch options may come anywhere; every
// other option (and the values following it) is a mesh option.
std::string parse_args(const std::vector<std::string>& args, BatchArgs& b) {
  bool in_mesh_options = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      b.help = true;
      return {};
    }
    std::string name = a, value;
    bool has_value = false;
    if (a.rfind("--", 0) == 0 && a.find('=') != std::string::npos) {
      name = a.substr(0, a.find('='));
      value = a.substr(a.find('=') + 1);
      has_value = true;
    }
    const bool batch_option = name == "-o" || name == "--output" || name == "-j" || name == "--jobs" ||
                              name == "--threads" || name == "--mem-mb" || name == "--runtime" ||
                              name == "--profile";
    if (batch_option) {
      if (!has_value) {
        if (i + 1 >= args.size()) return name + " needs a value";
        value = args[++i];
      }
      if (name == "-o" || name == "--output") {
        b.output = value;
      } else if (name == "--profile") {
        b.profile = value;
      } else {
        int* target = (name == "-j" || name == "--jobs") ? &b.jobs
                      : name == "--threads"              ? &b.threads
                      : name == "--mem-mb"               ? &b.mem_mb
                                                         : &b.runtime;
        if (!parse_positive(value, target)) return name + " '" + value + "': expected a positive integer";
      }
      continue;
    }
    if (!in_mesh_options && (a.empty() || a[0] != '-')) {
      b.inputs.push_back(a);
      continue;
    }
    in_mesh_options = true;
    b.mesh_options.push_back(a);
  }
  return {};
}

// Runs argv (PATH searched) in `cwd`, its stdout and stderr going to `log_path` (or, when
// `captured` is given, into that string). Returns the exit code, 127 if it could not be started,
// 128+N for signal N.
int run_process(const std::vector<std::string>& argv, const std::string& log_path, std::string* captured) {
  int pipe_fds[2] = {-1, -1};
  if (captured && pipe(pipe_fds) != 0) return 127;
  const pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    int fd = captured ? pipe_fds[1] : open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(127);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    if (captured) close(pipe_fds[0]);
    std::vector<char*> cargv;
    for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    execvp(cargv[0], cargv.data());
    std::fprintf(stderr, "cannot run %s\n", argv[0].c_str());
    _exit(127);
  }
  if (captured) {
    close(pipe_fds[1]);
    char buf[4096];
    ssize_t n;
    while ((n = read(pipe_fds[0], buf, sizeof buf)) > 0) captured->append(buf, static_cast<std::size_t>(n));
    close(pipe_fds[0]);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

// The last lines of a log that say what went wrong.
std::string log_tail(const std::string& path, std::size_t max_lines) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!trim(l).empty()) lines.push_back(l);
  }
  std::string out;
  for (std::size_t i = lines.size() > max_lines ? lines.size() - max_lines : 0; i < lines.size(); ++i) {
    out += "  " + lines[i] + "\n";
  }
  return out;
}

}  // namespace

std::vector<std::string> workflow_dirs(const std::string& executable_path) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("LABELMESH_WORKFLOW_DIR")) dirs.emplace_back(env);
#ifdef LABELMESH_WORKFLOW_DIR
  dirs.emplace_back(LABELMESH_WORKFLOW_DIR);
#endif
  std::error_code ec;
  const fs::path exe = fs::weakly_canonical(fs::path(executable_path), ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share" / "labelmesh" / "workflow").string());
  return dirs;
}

int run_batch_command(const std::vector<std::string>& args, const std::string& executable_path,
                      const MeshOptionsCheck& check_mesh_options) {
  BatchArgs b;
  if (std::string err = parse_args(args, b); !err.empty()) return fail(err, kExitUsage);
  if (b.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  if (b.inputs.empty()) return fail("no INPUT given (usage: labelmesh batch INPUT... -o OUTDIR)", kExitUsage);
  if (b.output.empty()) return fail("-o OUTDIR is required", kExitUsage);
  if (int code = check_mesh_options(b.mesh_options); code != 0) return code;
  for (std::size_t i = 0; i < b.mesh_options.size(); ++i) {
    // A bad preset name would fail every case: say so once, now.
    const std::string& a = b.mesh_options[i];
    std::string preset;
    if (a == "--preset" && i + 1 < b.mesh_options.size()) preset = b.mesh_options[i + 1];
    if (a.rfind("--preset=", 0) == 0) preset = a.substr(9);
    if (!preset.empty()) {
      auto p = find_preset(preset, executable_path);
      if (!p.ok()) return fail(p.status().message(), kExitUsage);
    }
  }

  // The workflow and the executable every case runs (this one).
  std::string workflow;
  for (const auto& d : workflow_dirs(executable_path)) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(d) / "Snakefile", ec)) {
      workflow = fs::absolute(d).string();
      break;
    }
  }
  if (workflow.empty()) return fail("cannot find the workflow (a folder holding Snakefile); set LABELMESH_WORKFLOW_DIR", kExitInternal);
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) self = fs::absolute(executable_path);
  std::string profile;
  if (!b.profile.empty()) {
    for (const fs::path& p : {fs::path(b.profile), fs::path(workflow) / "profiles" / b.profile}) {
      if (fs::is_regular_file(p / "config.yaml", ec)) {
        profile = fs::absolute(p).string();
        break;
      }
    }
    if (profile.empty()) {
      return fail("--profile " + b.profile + ": no such profile (a folder with config.yaml, or one of " + workflow +
                      "/profiles)",
                  kExitUsage);
    }
  }
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = b.jobs > 0 ? b.jobs : 1;
  // Locally the cores are shared among the jobs; on a cluster a case asks for 1 unless told.
  const int threads = b.threads > 0      ? b.threads
                      : profile.empty() ? std::max(1, static_cast<int>(cores) / jobs)
                                        : 1;
  // No __pycache__ next to the workflow's scripts: nothing is written outside OUTDIR.
  setenv("PYTHONDONTWRITEBYTECODE", "1", 1);
  const char* python_env = std::getenv("LABELMESH_PYTHON");
  const std::string python = python_env ? python_env : "python3";
  const char* snakemake_env = std::getenv("LABELMESH_SNAKEMAKE");
  const std::string snakemake = snakemake_env ? snakemake_env : "snakemake";

  // The cases, as the workflow will see them; a bad input is a usage error, before OUTDIR exists.
  const std::string base_dir = fs::current_path().string();
  const std::vector<std::string>& inputs = b.inputs;  // as typed: the workflow resolves them in base_dir
  std::size_t n_cases = 0;
  {
    std::vector<std::string> argv{python, "-B", workflow + "/scripts/cohort.py", "cases", base_dir};
    argv.insert(argv.end(), inputs.begin(), inputs.end());
    std::string out;
    const int code = run_process(argv, "", &out);
    if (code == 127) return fail("cannot run " + python + " (needed by the workflow)", kExitInternal);
    if (code != 0) return fail(trim(out), kExitUsage);
    std::istringstream lines(out);
    for (std::string l; std::getline(lines, l);) n_cases += !trim(l).empty();
  }

  // OUTDIR, the run's config, snakemake.
  const fs::path outdir = fs::absolute(b.output).lexically_normal();
  const fs::path meta = outdir / ".labelmesh-batch";
  fs::create_directories(meta, ec);
  if (ec) return fail(outdir.string() + ": cannot create folder: " + ec.message(), kExitOutput);
  const std::string run_id = std::to_string(getpid()) + "-" +
                             std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  const json config{{"inputs", inputs},           {"base_dir", base_dir},  {"labelmesh", self.string()},
                    {"mesh_options", b.mesh_options}, {"threads", threads}, {"mem_mb", b.mem_mb},
                    {"runtime", b.runtime},       {"run_id", run_id}};
  const fs::path config_path = meta / "config.json";
  {
    const fs::path tmp = meta / "config.json.tmp";
    std::ofstream out(tmp);
    out << config.dump(2) << "\n";
    out.close();
    if (!out) return fail(tmp.string() + ": cannot write", kExitOutput);
    fs::rename(tmp, config_path, ec);
    if (ec) return fail(config_path.string() + ": cannot write: " + ec.message(), kExitOutput);
  }
  std::vector<std::string> argv{snakemake, "--snakefile", workflow + "/Snakefile", "--directory", outdir.string(),
                                "--configfile", config_path.string(), "--keep-going", "--rerun-incomplete",
                                "--nocolor"};
  if (profile.empty()) {
    argv.insert(argv.end(), {"--cores", std::to_string(jobs * threads)});
  } else {
    argv.insert(argv.end(), {"--profile", profile});
    if (b.jobs > 0) argv.insert(argv.end(), {"--jobs", std::to_string(b.jobs)});
  }
  const std::string log = (meta / "snakemake.log").string();
  std::fprintf(stderr, "labelmesh batch: %zu cases into %s, %s; snakemake log: %s\n", n_cases, outdir.c_str(),
               profile.empty() ? (std::to_string(jobs) + " at once, " + std::to_string(threads) + (threads == 1 ? " thread" : " threads") + " each").c_str()
                               : ("profile " + profile).c_str(),
               log.c_str());
  const int sm_code = run_process(argv, log, nullptr);
  if (sm_code == 127) return fail("cannot run " + snakemake + " (Debian: apt install snakemake)", kExitInternal);

  // The summary the workflow wrote for this run.
  json summary;
  {
    std::ifstream in(outdir / "summary.json");
    try {
      if (in) summary = json::parse(in);
    } catch (const std::exception&) {
      summary = json();
    }
  }
  if (!summary.is_object() || summary.value("run_id", "") != run_id) {
    return fail("snakemake failed (exit " + std::to_string(sm_code) + ") before writing the summary; the end of " +
                    log + ":\n" + log_tail(log, 8),
                kExitInternal);
  }
  int failed = 0, ok = 0;
  for (const auto& row : summary["rows"]) {
    if (row.value("status", "") == "ok") {
      ++ok;
      continue;
    }
    ++failed;
    const auto& code = row["exit_code"];
    std::fprintf(stderr, "labelmesh batch: failed: %s (exit %s): %s\n", row.value("case", "").c_str(),
                 code.is_number() ? std::to_string(code.get<int>()).c_str() : "?", row.value("message", "").c_str());
  }
  std::fprintf(stderr, "labelmesh batch: %d of %d cases ok, %d failed; summary in %s and %s\n", ok, ok + failed,
               failed, (outdir / "summary.csv").c_str(), (outdir / "summary.html").c_str());
  if (failed > 0) return kExitSomeCasesFailed;
  if (sm_code != 0) {
    return fail("snakemake exited " + std::to_string(sm_code) + "; the end of " + log + ":\n" + log_tail(log, 8),
                kExitInternal);
  }
  return kExitOk;
}

}  // namespace labelmesh::pipelines
