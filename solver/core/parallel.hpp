#pragma once
// Smallest loops worth an OpenMP team.  A parallel region costs a fork and a barrier, which on a
// machine shared with other jobs (a thread descheduled at the barrier) can take longer than a pass
// over a few thousand markers; below these sizes the loops of the IB and the coupling run on one
// thread.  Every such loop has independent iterations, so the size never changes a result.

#include <cstddef>

namespace ibdem {

inline constexpr std::ptrdiff_t parallel_min_markers = 16384;   // markers (~260 disks of 63)
inline constexpr std::ptrdiff_t parallel_min_nodes = 65536;     // lattice nodes or stencil entries
inline constexpr int parallel_min_bodies = 256;                 // bodies

}  // namespace ibdem
