// The surface stages write hundreds of megabytes of freshly allocated memory: vertex and triangle
// arrays, adjacency tables, filter buffers. On the 2-core machines this project runs on, the first
// write to a fresh 4 KiB page costs a page fault, about 0.4 GB/s, and that bounds extraction,
// smoothing and reading more than the arithmetic does. With transparent huge pages one fault maps
// 2 MiB. Debian 12's kernel has them in "madvise" mode, so memory must ask for them. glibc 2.35+
// does this for its large allocations when the tunable glibc.malloc.hugetlb=1 is set, but it reads
// tunables only at process start. So the CLI re-executes itself once with the tunable set. The
// outputs do not change; only the time does. Measured (2 threads, best of 3, same hash of the
// output): extraction of the 256 liver phantom 0.25 -> 0.11 s, its smoothing 1.39 -> 1.20 s.
// LABELMESH_HUGE_PAGES=0 turns it off.
#include "huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace labelmesh::pipelines {

#if defined(__SANITIZE_ADDRESS__)
#define LABELMESH_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LABELMESH_ASAN 1
#endif
#endif

void reexec_with_huge_pages(char** argv) {
#if defined(LABELMESH_ASAN)
  (void)argv;
  return;  // the sanitizer's allocator does not read glibc's tunables
#else
  const char* opt = std::getenv("LABELMESH_HUGE_PAGES");
  if (opt && std::string(opt) == "0") return;
  if (std::getenv("LABELMESH_REEXECUTED")) return;  // once only, whatever glibc did with the tunable
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  if (current.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user chose
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  if (!std::getline(thp, mode) || mode.find("[never]") != std::string::npos) return;
  const std::string value = current.empty() ? "glibc.malloc.hugetlb=1" : current + ":glibc.malloc.hugetlb=1";
  if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0 || ::setenv("LABELMESH_REEXECUTED", "1", 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // The exec failed (no /proc, say): go on as we are, without the tunable.
  if (tunables) {
    ::setenv("GLIBC_TUNABLES", tunables, 1);
  } else {
    ::unsetenv("GLIBC_TUNABLES");
  }
#endif
}

bool malloc_huge_pages() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (!tunables) return false;
  const std::string t = tunables;
  const auto at = t.find("glibc.malloc.hugetlb=");
  return at != std::string::npos && t.compare(at + 21, 1, "0") != 0;
}

}  // namespace labelmesh::pipelines
