// TetGen 1.5's stages, run like its own tetrahedralize(tetgenbehavior*, ...) driver but safe
// after a failure (see run_tetgen). Shared by tetrahedralize.cpp and background_fill.cpp.
#include "tetgen_driver.h"

#include <ctime>

namespace labelmesh::tetra::internal {

std::mutex& tetgen_mutex() {
  static std::mutex m;
  return m;
}

// Runs TetGen's stages for the switches this adapter uses (-p, -q, -a, -A, -Y, -Q, -z), like
// the library's own tetrahedralize(tetgenbehavior*, ...). Its own driver cannot be used: when a
// stage fails, terminatetetgen() frees the mesh's pools without resetting the pointers and throws,
// and the driver's local tetgenmesh then frees them again while unwinding (a crash in TetGen
// 1.5.0). Here the mesh lives on the heap and is deliberately not destroyed after a failure;
// what leaks is the tetgenmesh object itself (its pools were freed), or, after an out-of-memory
// failure raised without a mesh, its pools.
void run_tetgen(tetgenbehavior& b, tetgenio& in, tetgenio& out) {
  auto* m = new tetgenmesh();
  m->b = &b;
  m->in = &in;
  m->addin = nullptr;
  // A throw from here on leaves m allocated on purpose (see above).
  m->initializepools();
  m->transfernodes();
  exactinit(b.verbose, b.noexact, b.nostaticfilter, m->xmax - m->xmin, m->ymax - m->ymin,
            m->zmax - m->zmin);
  clock_t stage_time;
  m->incrementaldelaunay(stage_time);
  m->meshsurface();
  if (b.nobisect)
    m->recoverboundary(stage_time);
  else
    m->constraineddelaunay(stage_time);
  m->carveholes();
  if (b.nobisect && m->subvertstack->objects > 0l) m->suppresssteinerpoints();
  if (b.nobisect) m->recoverdelaunay();
  if (b.quality) m->delaunayrefinement();
  if (b.optlevel > 0) m->optimizemesh();
  if (!b.nojettison && (m->dupverts > 0 || m->unuverts > 0)) m->jettisonnodes();
  out.firstnumber = in.firstnumber;
  out.mesh_dim = in.mesh_dim;
  m->outnodes(&out);
  if (m->tetrahedrons->items > 0l) m->outelements(&out);
  delete m;
}

}  // namespace labelmesh::tetra::internal
