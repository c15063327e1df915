// Benchmarks of the passes over every face of a tet mesh after the sliver pass's input
// (phantom_tets.h): meshing::tet_interface_surface (report.json "agreement": the interface
// surface and the tet regions), tetra::measure_tets (report.json "tets") and the .msh writer.
// Argument: phantom size. Counter: tets per second.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "labelmesh/io/write_tets.h"
#include "labelmesh/meshing/agreement.h"
#include "labelmesh/tetra/tet_quality.h"
#include "phantom_tets.h"

namespace {

void BM_TetInterfaceSurfaceLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(state);
  if (!input) return;
  for (auto _ : state) {
    std::vector<std::pair<labelmesh::Label, std::int64_t>> components;
    const labelmesh::SurfaceMesh s = labelmesh::meshing::tet_interface_surface(input->tets, &components);
    benchmark::DoNotOptimize(s.triangles.data());
  }
  labelmesh::bench::count_tets_per_second(state, input->tets.tets.size());
}
BENCHMARK(BM_TetInterfaceSurfaceLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeasureTetsLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(state);
  if (!input) return;
  for (auto _ : state) {
    const auto m = labelmesh::tetra::measure_tets(input->tets);
    benchmark::DoNotOptimize(m.min_dihedral_deg);
  }
  labelmesh::bench::count_tets_per_second(state, input->tets.tets.size());
}
BENCHMARK(BM_MeasureTetsLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

// The .msh writer (io::write_tets_msh: the faces matched into interfaces, then the file) into the
// system's temporary folder.
void BM_WriteTetsMshLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(state);
  if (!input) return;
  const std::string path = (std::filesystem::temp_directory_path() / "labelmesh_bench_tets.msh").string();
  for (auto _ : state) {
    const labelmesh::Status st = labelmesh::io::write_tets_msh(path, input->tets, {});
    if (!st.ok()) {
      state.SkipWithError(st.message().c_str());
      return;
    }
  }
  std::filesystem::remove(path);
  labelmesh::bench::count_tets_per_second(state, input->tets.tets.size());
}
BENCHMARK(BM_WriteTetsMshLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
