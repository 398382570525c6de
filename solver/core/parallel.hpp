#pragma once
// Smallest loops worth an OpenMP team.  A parallel region costs a fork and a barrier, which on a
// machine shared with other jobs (a thread descheduled at the barrier) can take longer than a pass
// over a few hundred markers; below these sizes the loops of the IB and the coupling run on one
// thread.  Every such loop has independent iterations (or, the spreading, disjoint ranges of
// nodes), so the size never changes a result.  Measured on 64 disks of 63 markers in 400 x 400
// (tests/perf/coupled_step_bench.cpp, k = 8: 4032 markers, ~31 000 patch nodes), two threads
// against one: IB + DEM 1.35 times faster with these sizes, 1.0 with four times larger ones.

#include <cstddef>

namespace ibdem {

inline constexpr std::ptrdiff_t parallel_min_markers = 2048;  // markers (~32 disks of 63)
inline constexpr std::ptrdiff_t parallel_min_nodes = 16384;   // lattice nodes or stencil entries
inline constexpr int parallel_min_bodies = 32;                // bodies

}  // namespace ibdem
