// Internal to tetra/: the TetGen driver and the lock around TetGen's global state.
#pragma once

#include <tetgen.h>

#include <mutex>

namespace labelmesh::tetra::internal {

// TetGen keeps global state (exactinit's predicate constants), but run_tetgen runs it in a
// child process, so calls from several threads do not share it (tetrahedralize's parts run at the
// same time). background_fill.cpp still serialises its own calls with this lock.
std::mutex& tetgen_mutex();

// Thrown by run_tetgen when TetGen aborted (an assertion, a crash) instead of throwing a code.
constexpr int kTetgenAborted = 101;

// Runs TetGen's stages for the switches in `b` (-p, -q, -a, -A, -Y, -O, -Q, -z) on `in`, in a
// child process, filling `out`'s points, tets and tet attributes. Throws TetGen's int codes, or
// kTetgenAborted; see tetgen_driver.cpp for why TetGen's own driver is not used.
void run_tetgen(tetgenbehavior& b, tetgenio& in, tetgenio& out);

// Test hooks, read from the environment variable `name`: "1" is on for every call, "once" for
// the next call only, "twice" for the next two (a run and its retry with -Y/2). Thread-safe.
//   LABELMESH_TEST_TETGEN_ABORTS: the TetGen child dies as TetGen's failed asserts make it die.
//   LABELMESH_TEST_TETGEN_DROPS_FACE: a run's output loses the tet behind surface triangle 0, as
//   if TetGen had not kept that triangle (tetrahedralize.cpp).
bool test_hook(const char* name);

}  // namespace labelmesh::tetra::internal
