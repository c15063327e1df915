// Transparent huge pages for the CLI's large buffers (see huge_pages.cpp).
#pragma once

namespace labelmesh::pipelines {

// Re-executes the running program once with glibc's malloc tunable glibc.malloc.hugetlb=1 added
// to GLIBC_TUNABLES, unless it is already there, LABELMESH_HUGE_PAGES=0 is set, the kernel's
// transparent huge pages are off, or this is a sanitizer build. Returns only when it does not
// re-execute (or the exec fails, in which case the run simply goes on without).
void reexec_with_huge_pages(char** argv);

// Whether this process runs with glibc.malloc.hugetlb set (report.json program.malloc_huge_pages).
bool malloc_huge_pages();

}  // namespace labelmesh::pipelines
