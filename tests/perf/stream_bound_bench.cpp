// The machine's memory bound for a lattice step, measured beside it (issue: in-place streaming):
// a STREAM-like copy of one population array into another with non-temporal stores, so that the
// stores do not first read their cache lines (no write-allocate). A fused collide-and-stream
// update of a D2Q9 node reads 9 doubles and writes 9 (144 bytes without write-allocate, 216 with
// it for the two-lattice pattern's ordinary stores), so the copy's bandwidth over 144 bytes is
// the most node updates per second any step can reach ("bound_MLUPS"):
//   build/tests/ibdem_perf --benchmark_filter='FusedStep|StreamBound' --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <immintrin.h>
#include <omp.h>

#include <cstddef>
#include <cstdlib>
#include <memory>

namespace {

constexpr double kBytesPerNodeUpdate = 144.0;  // 9 reads + 9 writes of 8 bytes, no write-allocate

struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<double[], FreeDeleter>;

Buffer aligned_buffer(std::size_t n) {
  const std::size_t bytes = (n * sizeof(double) + 63) / 64 * 64;
  return Buffer(static_cast<double*>(std::aligned_alloc(64, bytes)));
}

// dst[i] = src[i] for i in [begin, end), stored around the caches; begin and end multiples of 8.
void stream_copy(const double* src, double* dst, std::size_t begin, std::size_t end) {
#if defined(__AVX512F__)
  for (std::size_t i = begin; i < end; i += 8) _mm512_stream_pd(dst + i, _mm512_load_pd(src + i));
#elif defined(__AVX__)
  for (std::size_t i = begin; i < end; i += 4) _mm256_stream_pd(dst + i, _mm256_load_pd(src + i));
#else
  for (std::size_t i = begin; i < end; i += 2) _mm_stream_pd(dst + i, _mm_load_pd(src + i));
#endif
}

void BM_StreamBound(benchmark::State& state) {
  const std::size_t nodes = static_cast<std::size_t>(state.range(0)) * static_cast<std::size_t>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  omp_set_num_threads(threads);
  const std::size_t n = (9 * nodes + 7) / 8 * 8;  // one population array, padded to whole vectors
  Buffer a = aligned_buffer(n), b = aligned_buffer(n);
  // First touch by the threads that copy, as the lattice's own arrays are.
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) a[i] = b[i] = 1.0;
  const std::size_t blocks = n / 8;
  for (auto _ : state) {
#pragma omp parallel
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
      stream_copy(a.get(), b.get(), blocks * t / nt * 8, blocks * (t + 1) / nt * 8);
      _mm_sfence();
    }
    benchmark::ClobberMemory();
  }
  const double bytes = 2.0 * static_cast<double>(n) * sizeof(double);
  state.counters["GBps"] = benchmark::Counter(bytes * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  // One copy moves kBytesPerNodeUpdate bytes for every node: the bound is a node update per node.
  static_assert(kBytesPerNodeUpdate == 2 * 9 * sizeof(double));
  state.counters["bound_MLUPS"] =
      benchmark::Counter(static_cast<double>(nodes) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

}  // namespace

BENCHMARK(BM_StreamBound)
    ->ArgNames({"nx", "ny", "threads"})
    ->ArgsProduct({{201}, {801}, {1, 2}})
    ->ArgsProduct({{1000}, {1000}, {1, 2}})
    ->ArgsProduct({{2000}, {2000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
