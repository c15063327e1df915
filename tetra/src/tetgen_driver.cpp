// TetGen 1.5's stages, run like its own tetrahedralize(tetgenbehavior*, ...) driver but safe
// after a failure (see run_tetgen). Shared by tetrahedralize.cpp and background_fill.cpp.
#include "tetgen_driver.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <new>
#include <vector>

namespace labelmesh::tetra::internal {

std::mutex& tetgen_mutex() {
  static std::mutex m;
  return m;
}

namespace {

// Runs TetGen's stages for the switches this adapter uses (-p, -q, -a, -A, -Y, -Q, -z), like
// the library's own tetrahedralize(tetgenbehavior*, ...). Its own driver cannot be used: when a
// stage fails, terminatetetgen() frees the mesh's pools without resetting the pointers and throws,
// and the driver's local tetgenmesh then frees them again while unwinding (a crash in TetGen
// 1.5.0). Here the mesh lives on the heap and is deliberately not destroyed after a failure;
// what leaks is the tetgenmesh object itself (its pools were freed), or, after an out-of-memory
// failure raised without a mesh, its pools. (In the child process below, the leak ends with it.)
void run_stages(tetgenbehavior& b, tetgenio& in, tetgenio& out) {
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

// What the child sends back: the header, then the arrays it announces.
struct Header {
  int code;  // 0, or TetGen's thrown code (1 = out of memory)
  int firstnumber, mesh_dim, points, corners, tets, attributes;
};

bool write_all(int fd, const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

bool test_hook(const char* name) {
  // Parts of one surface call this from several threads; the environment is not thread-safe.
  // (Not tetgen_mutex(): background_fill.cpp holds that one around run_tetgen.)
  static std::mutex env_mutex;
  std::lock_guard<std::mutex> lock(env_mutex);
  const char* e = std::getenv(name);
  if (!e) return false;
  const bool on = std::strcmp(e, "1") == 0 || std::strcmp(e, "once") == 0 || std::strcmp(e, "twice") == 0;
  if (std::strcmp(e, "once") == 0) ::unsetenv(name);
  if (std::strcmp(e, "twice") == 0) ::setenv(name, "once", 1);
  return on;
}

// Whether TetGen runs in this process instead of a forked child (sanitizer builds; see
// run_tetgen).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kTetgenInProcess = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kTetgenInProcess = true;
#else
constexpr bool kTetgenInProcess = false;
#endif
#else
constexpr bool kTetgenInProcess = false;
#endif

// TetGen 1.5 (Debian's build keeps its asserts) aborts the whole process on some degenerate
// inputs (e.g. "insphere_s: Assertion `oriB != 0.0' failed", seen on a real label image), which
// would end a run without an error message or report. So the stages run in a forked child that
// sends the mesh back through a pipe; a child killed by a signal becomes TetGen code
// kTetgenAborted, which the callers report as a failed tetrahedralisation (exit 5).
void run_tetgen(tetgenbehavior& b, tetgenio& in, tetgenio& out) {
  // Test hook (tests/tetra/tetrahedralize_test.cpp, tests/pipelines/fe_test.cpp): every child
  // dies as TetGen's failed asserts make it die (see test_hook).
  const bool test_abort = test_hook("LABELMESH_TEST_TETGEN_ABORTS");
  if (kTetgenInProcess) {
    // AddressSanitizer's allocator (GCC 12) takes no locks around fork: a child forked while
    // another thread (a TBB worker finishing a task) held one of them waits for it for good.
    // Seen in CI, in the sanitizer stage: TetrahedralizeVoxels.HollowShellCavityNotMeshed's
    // child hung in tetgenmesh's destructor, in the allocator's size-class lock, until the
    // test's timeout. So sanitizer builds run TetGen in this process (one run at a time: the
    // parts are serial there, see tetrahedralize.cpp). A failed TetGen assert then ends the
    // process; the test hook's abort is reported as a child killed by a signal would be.
    if (test_abort) throw kTetgenAborted;
    try {
      run_stages(b, in, out);
    } catch (int code) {
      throw code == 0 ? 2 : code;
    } catch (const std::bad_alloc&) {
      throw 1;
    }
    return;
  }
  int fds[2];
  if (::pipe(fds) != 0) throw 2;
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw 2;
  }
  if (pid == 0) {  // the child: TetGen, then the result down the pipe, then _exit
    ::close(fds[0]);
    // Other threads' children run at the same time (tetrahedralize's parts): drop every inherited
    // descriptor but our pipe, so that no sibling's pipe stays open here and delays its EOF.
    ::close_range(3, static_cast<unsigned>(fds[1]) - 1, 0);
    ::close_range(static_cast<unsigned>(fds[1]) + 1, ~0u, 0);
    if (test_abort) std::abort();
    Header h{};
    try {
      run_stages(b, in, out);
    } catch (int code) {
      h.code = code == 0 ? 2 : code;
    } catch (const std::bad_alloc&) {
      h.code = 1;
    } catch (...) {
      h.code = 2;
    }
    if (h.code == 0) {
      h.firstnumber = out.firstnumber;
      h.mesh_dim = out.mesh_dim;
      h.points = out.numberofpoints;
      h.corners = out.numberofcorners;
      h.tets = out.tetrahedronlist ? out.numberoftetrahedra : 0;
      h.attributes = out.tetrahedronattributelist ? out.numberoftetrahedronattributes : 0;
    }
    bool ok = write_all(fds[1], &h, sizeof h);
    if (ok && h.code == 0) {
      ok = write_all(fds[1], out.pointlist, sizeof(REAL) * 3 * static_cast<std::size_t>(h.points)) &&
           write_all(fds[1], out.tetrahedronlist, sizeof(int) * static_cast<std::size_t>(h.corners) * h.tets) &&
           write_all(fds[1], out.tetrahedronattributelist,
                     sizeof(REAL) * static_cast<std::size_t>(h.attributes) * h.tets);
    }
    ::close(fds[1]);
    ::_exit(ok ? 0 : 3);
  }
  ::close(fds[1]);
  std::vector<char> bytes;
  {
    std::vector<char> chunk(1 << 20);
    for (;;) {
      const ssize_t n = ::read(fds[0], chunk.data(), chunk.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + n);
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) throw kTetgenAborted;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.size() < sizeof(Header)) throw 2;
  Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  if (h.code != 0) throw h.code;
  const std::size_t np = 3 * static_cast<std::size_t>(h.points), nt = static_cast<std::size_t>(h.corners) * h.tets,
                    na = static_cast<std::size_t>(h.attributes) * h.tets;
  if (h.points < 0 || h.tets < 0 || h.corners < 0 || h.attributes < 0 ||
      bytes.size() != sizeof h + sizeof(REAL) * np + sizeof(int) * nt + sizeof(REAL) * na)
    throw 2;
  const char* p = bytes.data() + sizeof h;
  out.firstnumber = h.firstnumber;
  out.mesh_dim = h.mesh_dim;
  out.numberofpoints = h.points;
  out.pointlist = new REAL[np];
  std::memcpy(out.pointlist, p, sizeof(REAL) * np);
  p += sizeof(REAL) * np;
  out.numberofcorners = h.corners;
  out.numberoftetrahedra = h.tets;
  out.tetrahedronlist = nt > 0 ? new int[nt] : nullptr;
  if (nt > 0) std::memcpy(out.tetrahedronlist, p, sizeof(int) * nt);
  p += sizeof(int) * nt;
  out.numberoftetrahedronattributes = h.attributes;
  out.tetrahedronattributelist = na > 0 ? new REAL[na] : nullptr;
  if (na > 0) std::memcpy(out.tetrahedronattributelist, p, sizeof(REAL) * na);
}

}  // namespace labelmesh::tetra::internal
