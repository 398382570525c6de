#pragma once
// Flows past bodies that do not move freely (BENCHMARKS.md B3, B4):
//   cylinder_drag     one fixed disk in a channel with a velocity inlet and a pressure outlet
//                     (Schäfer & Turek 1996, 2D-1), through coupling::CoupledSolver; runs until
//                     the drag coefficient is steady or run.end_time is reached.
//   circular_couette  two concentric immersed circles, the inner one turning; the immersed
//                     boundary is driven directly (ib::DirectForcing), see obstacle_run.cpp.
// Chosen by run_simulation (runner.cpp) on run.analysis.

#include "verification/run/case.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

RunOutput run_obstacle(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});

}  // namespace ibdem
