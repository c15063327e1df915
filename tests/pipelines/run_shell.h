// Runs a shell command line for the CLI tests: its exit code and its output (stdout + stderr).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace labelmesh::testing {

struct RunResult {
  int code = -1;       // exit code; -1 when the command could not run or was killed
  std::string output;  // stdout + stderr
};

inline RunResult run_shell(const std::string& cmd) {
  RunResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace labelmesh::testing
