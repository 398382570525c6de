// Throughput of the fused collide-and-stream step, on two lattices (BM_FusedStep) and in place
// (BM_InPlaceStep, one buffer, the AA pattern), in million lattice updates per second.
// Set-up of the paper's sedimentation runs: walls on all four sides, no body force, and one
// disk-sized patch (~25 x 25 nodes, D = 25 dx) carrying an immersed-boundary force density.
// Each size and thread count runs with BGK and with TRT (magic parameter 3/16) one after the
// other, so that their ratio is measured side by side; the in-place step runs pairs of steps
// (both layouts) and counts each:
//   build/tests/ibdem_perf --benchmark_filter='FusedStep|InPlaceStep|StreamBound'
//     --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>

#include "solver/lbm/lattice.hpp"

namespace {

using ibdem::Grid;
using ibdem::lbm::BoundarySpec;
using ibdem::lbm::Collision;
using ibdem::lbm::Lattice;
using ibdem::lbm::Relaxation;

void fill_patch(Lattice& lat) {
  const int cx = lat.grid().nx / 2, cy = lat.grid().ny / 2;
  for (int y = cy - 12; y <= cy + 12; ++y)
    for (int x = cx - 12; x <= cx + 12; ++x) lat.add_force_density(x, y, 1e-6, -2e-6);
}

void step_benchmark(benchmark::State& state, ibdem::lbm::StepKernel kernel) {
  const int nx = static_cast<int>(state.range(0));
  const int ny = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  const Relaxation relaxation = state.range(3) == 0 ? Relaxation::bgk : Relaxation::trt;
  omp_set_num_threads(threads);
  Grid g{nx, ny, false, false};
  Lattice lat(g, 0.65, BoundarySpec::from_grid(g), Collision{relaxation, 3.0 / 16.0});
  lat.initialise_uniform(1.0, 0.0, 0.0);
  lat.set_kernel(kernel);
  fill_patch(lat);
  for (int i = 0; i < 4; ++i) lat.step();
  const int per_iteration = kernel == ibdem::lbm::StepKernel::in_place ? 2 : 1;
  for (auto _ : state) {
    for (int i = 0; i < per_iteration; ++i) lat.step();
    benchmark::ClobberMemory();
  }
  state.counters["MLUPS"] = benchmark::Counter(static_cast<double>(g.cells()) * per_iteration * 1e-6,
                                               benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
  state.SetLabel(relaxation == Relaxation::bgk ? "bgk" : "trt");
}

void BM_FusedStep(benchmark::State& state) { step_benchmark(state, ibdem::lbm::StepKernel::fused); }
void BM_InPlaceStep(benchmark::State& state) { step_benchmark(state, ibdem::lbm::StepKernel::in_place); }

void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"nx", "ny", "threads", "trt"})
      ->ArgsProduct({{201}, {801}, {1, 2}, {0, 1}})
      ->ArgsProduct({{1000}, {1000}, {1, 2}, {0, 1}})
      ->ArgsProduct({{2000}, {2000}, {1, 2}, {0, 1}})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace

BENCHMARK(BM_FusedStep)->Apply(sizes);
BENCHMARK(BM_InPlaceStep)->Apply(sizes);

BENCHMARK_MAIN();
