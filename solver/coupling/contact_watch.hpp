#pragma once
// Whether a contact can start within the coming fluid step, which decides if the DEM sub-cycles
// (METHOD.md §4).  Without a contact the held load makes the motion over a step uniformly
// accelerated, which one velocity-Verlet step integrates exactly; sub-steps are needed only if
// two surfaces (or a surface and a wall) can meet within the step.  Reach of body b in one step:
// 2 (|U| + |a|) + 1e-3 (>= |U| dt + |a| dt^2 / 2 with dt = 1, a generous factor and a floor for
// the rotation-free contact arithmetic); 2 |U| + 1e-3 for a prescribed body.  A margin widens the
// watch to gaps that may fall below it (the lubrication correction's h_c): the DEM then sub-cycles
// while the correction acts.

#include "solver/dem/particles.hpp"

namespace ibdem::coupling {

double step_reach(const dem::Particles& p, int b);

// True if some body is closer to a wall, or some pair closer to each other, than their reaches.
// Pairs are found on a cell list (solver/core/point_bins.hpp), O(bodies).
bool surfaces_may_meet(const dem::Particles& p, const dem::Box& box, double margin = 0.0);
// Plain twin: every pair, O(bodies^2).
bool surfaces_may_meet_reference(const dem::Particles& p, const dem::Box& box, double margin = 0.0);

// Spheres: the same reach with vectors of three, against the six walls and every pair (O(bodies^2):
// the sphere runs have a few bodies so far).
double step_reach(const dem::Particles3& p, int b);
bool surfaces_may_meet(const dem::Particles3& p, const dem::Box3& box, double margin = 0.0);

}  // namespace ibdem::coupling
