#pragma once
// Events of the drafting–kissing–tumbling sequence of two settling disks (BENCHMARKS.md D1), or
// of two spheres in a box (S7; gravity along -z, "horizontal" the x-y plane, the vertical z),
// read off a run's time series after the run.  Physical units throughout.
//
// With "upper" the disk that starts higher (the trailing one) and "lower" the other:
//   initial_offset    |x_upper − x_lower| at release (spheres: the distance in the x-y plane):
//                     the symmetry-breaking offset (D6)
//   drafting_time     first time the upper disk settles 5 % faster than the lower one (it has
//                     entered the lower disk's wake and speeds up)
//   kissing_time      first time the surface gap drops below one lattice spacing δx (or the
//                     contact model's first contact between the two, if that is earlier)
//   kissing_end_time  the gap grows above δx again after kissing
//   kissing_duration  the total time with the gap below δx (the kissing test; BENCHMARKS.md D:
//                     "kissing duration, everywhere in D"); kissing_end_time − kissing_time
//                     when the disks kiss once
//   kissing_episodes  how many times the gap falls below δx
//   contact_active_time  the total time the contact model is active between the two disks
//                     (overlap > 0; the contacts log's duration), reported beside the above
//   tumbling_time     after kissing, the line of centres passes horizontal (y_upper = y_lower;
//                     spheres z)
//   overtaking_time   the trailing disk is a full diameter below the leading one
//   min_gap           smallest surface gap (negative while the disks overlap)
//   sequence_ok       1 if drafting < kissing < tumbling < overtaking all happened, else 0
//   drafting_kissing_tumbling_ok  the same without overtaking (spheres between close walls
//                     settle side by side after tumbling)
// Crossing times are interpolated linearly between output times; an event that does not
// happen is null.

#include "verification/run/case.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

// Adds the metrics above to out.summary["metrics"] from out.series (columns t, x_p, y_p, v_p of
// the two disks; t, x_p, y_p, z_p, w_p of the two spheres) and out.summary["contacts"], and the column gap_0_1 (the surface gap)
// to out.series.  dx is the lattice spacing.
void add_two_disk_metrics(const CaseSpec& c, double dx, RunOutput& out);

}  // namespace ibdem
