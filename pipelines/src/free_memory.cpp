// Each stage frees most of what it allocated, but glibc keeps freed chunks below its mmap
// threshold (CGAL's and TetGen's nodes, std::map nodes, vectors under 32 MiB) in its arenas,
// mapped and counted in the resident set, and the next stage allocates on top of them.
// malloc_trim(0) hands every whole free page back (MADV_DONTNEED inside the arenas, not only at
// the top of the heap). Measured on the atlas phantom, outputs byte-identical: the resident set
// after the simplification 1,050 -> 690 MiB, during the sliver pass 2,200 -> 1,890 MiB, the
// run's peak (ru_maxrss, in the simplification's last run) 2,625 -> 2,541 MiB.
#include "free_memory.h"

#include <cstdlib>  // defines __GLIBC__ with glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace labelmesh::pipelines {

void release_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace labelmesh::pipelines
