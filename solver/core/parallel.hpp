#pragma once
// Smallest loops worth an OpenMP team.  A parallel region costs a fork and a barrier, which on a
// machine shared with other jobs (a thread descheduled at the barrier) can take longer than a pass
// over a few hundred markers; below these sizes the loops of the IB and the coupling run on one
// thread.  Every such loop has independent iterations (or, the spreading, disjoint ranges of
// nodes), so the size never changes a result.  Measured on 64 disks of 63 markers in 400 x 400
// (tests/perf/coupled_step_bench.cpp, k = 8: 4032 markers, ~31 000 patch nodes), two threads
// against one: IB + DEM 1.35 times faster with these sizes, 1.0 with four times larger ones.

#include <cstddef>
#include <utility>

#include <omp.h>

namespace ibdem {

inline constexpr std::ptrdiff_t parallel_min_markers = 2048;  // markers (~32 disks of 63)
inline constexpr std::ptrdiff_t parallel_min_nodes = 16384;   // lattice nodes or stencil entries
inline constexpr int parallel_min_bodies = 32;                // bodies

// The calling thread's share [begin, end) of `count` items inside an OpenMP team: contiguous,
// in order, the shares of the team covering the items once (all of them outside a team).
inline std::pair<std::ptrdiff_t, std::ptrdiff_t> thread_share(std::ptrdiff_t count) {
  const std::ptrdiff_t threads = omp_get_num_threads(), t = omp_get_thread_num();
  return {count * t / threads, count * (t + 1) / threads};
}

// The same with both ends moved forward to the start of a group of items (same(k) is true when
// item k belongs to the group of item k - 1), so that no group is split between two threads.
template <class Same>
std::pair<std::ptrdiff_t, std::ptrdiff_t> thread_share_of_groups(std::ptrdiff_t count, Same&& same) {
  const auto start = [&](std::ptrdiff_t k) {
    while (k > 0 && k < count && same(k)) ++k;
    return k;
  };
  const auto [b, e] = thread_share(count);
  return {start(b), start(e)};
}

}  // namespace ibdem
