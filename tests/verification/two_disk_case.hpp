#pragma once
// The short coupled two-disk case shared by the resume and thread-independence tests.

#include <nlohmann/json.hpp>

namespace ibdem::test {

// Two disks of radius 8 spacings (60 x 240 lattice, dx = 0.01 cm, dt = 5e-4 s) in a closed
// channel, the upper one 0.3 spacings above the lower one and moving towards it: they collide
// (obliquely, centres 0.1 spacings apart across, friction 0.3) over lattice steps 3-4, then
// settle together, drafting.  Runs to end_time (s).
inline nlohmann::json two_disk_collision_case(double end_time) {
  nlohmann::json c = nlohmann::json::parse(R"json({
    "name": "two_disks",
    "description": "two disks colliding, then settling",
    "domain": { "width": 0.6, "height": 2.4, "cells_across_width": 60 },
    "fluid": { "density": 1.0, "kinematic_viscosity": 0.01, "tau": 0.65 },
    "gravity": [0.0, -981.0],
    "particles": [
      { "diameter": 0.16, "density": 1.01, "position": [0.3, 1.6], "velocity": [0.0, 1.0] },
      { "diameter": 0.16, "density": 1.01, "position": [0.299, 1.763], "velocity": [0.0, -2.0] }
    ],
    "contact": { "delta_max_over_radius": 0.002, "restitution": 1.0, "friction": 0.3,
                 "impact_velocity": 1.0, "tangential_stiffness_ratio": 1.0, "tangential_damping": 0.0 },
    "run": { "output_interval": 0.005, "steps_per_contact": 25, "analysis": "dkt" }
  })json");
  c["run"]["end_time"] = end_time;
  return c;
}

}  // namespace ibdem::test
