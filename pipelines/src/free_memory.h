// Returning freed heap memory to the system between pipeline stages (see free_memory.cpp).
#pragma once

namespace labelmesh::pipelines {

// Gives the pages of freed heap memory back to the kernel (glibc's malloc_trim); a no-op
// elsewhere. Outputs do not change.
void release_free_memory();

}  // namespace labelmesh::pipelines
