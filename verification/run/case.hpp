#pragma once
// A case (INTERFACE.md "Case file"): the validated, typed view of the JSON a user writes.
// Everything here is in the case's own physical units; conversion to lattice units happens in
// the runners through LatticeUnits.

#include <algorithm>
#include <initializer_list>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "solver/core/vec2.hpp"
#include "verification/run/json_io.hpp"

namespace ibdem {

// Kind of each side of the domain (domain.boundaries): "wall", "periodic", "velocity_inlet" or
// "pressure_outlet" (solver/lbm/lattice.hpp).  Periodic sides come in pairs and agree with
// domain.periodic.
struct BoundariesSpec {
  std::string left = "wall";
  std::string right = "wall";
  std::string bottom = "wall";
  std::string top = "wall";
  std::string back = "wall";   // z = 0, three-dimensional cases only
  std::string front = "wall";  // z = depth

  bool open() const {
    for (const auto* s : {&left, &right, &bottom, &top, &back, &front})
      if (*s == "velocity_inlet" || *s == "pressure_outlet") return true;
    return false;
  }
};

struct DomainSpec {
  int dimension = 2;   // domain.dimension: 2 (the plane, D2Q9) or 3 (a box, D3Q19)
  double width = 0.0;
  double height = 0.0;
  double depth = 0.0;  // along z, three-dimensional cases only
  int cells_across_width = 0;
  bool periodic_x = false;
  bool periodic_y = false;
  bool periodic_z = false;
  BoundariesSpec boundaries;
};

// Velocity prescribed on every velocity_inlet side (fluid.inlet), normal to the side, inwards.
struct InletSpec {
  std::string type = "parabolic";  // "parabolic" (zero at both ends of the side) or "uniform"
  double max_velocity = 0.0;       // peak of the profile
  double ramp_time = 0.0;          // the inflow rises as sin^2 over this time (0: at once)
};

struct FluidSpec {
  double density = 1.0;
  double kinematic_viscosity = 0.0;
  double tau = 0.0;
  Vec2 body_force{0.0, 0.0};  // acceleration driving the fluid (not the particles), x and y
  double body_force_z = 0.0;  // its z component (three-dimensional cases)
  std::string initial = "rest";  // "rest" or "taylor_green"
  double initial_amplitude = 0.0;  // velocity scale of the initial field
  std::string collision = "in_place";  // kernel path: "in_place", "fused" or "reference"
  std::string relaxation = "bgk";   // collision operator: "bgk" or "trt" (solver/lbm/lattice.hpp)
  double magic = 3.0 / 16.0;        // TRT magic parameter Lambda = (tau - 1/2)(tau- - 1/2), > 0
  std::optional<InletSpec> inlet;   // required when a side is a velocity_inlet
  std::optional<double> outlet_density;  // on pressure_outlet sides; default: density
};

struct ParticleSpec {
  double diameter = 0.0;
  std::optional<double> density;
  std::optional<double> mass;
  Vec2 position{0.0, 0.0};
  double position_z = 0.0;   // a sphere's third coordinate (domain.dimension 3)
  bool position_has_z = false;  // position was given as [x, y, z]
  Vec2 velocity{0.0, 0.0};
  double velocity_z = 0.0;       // a sphere's third component (domain.dimension 3)
  bool velocity_has_z = false;   // velocity was given as [x, y, z]
  double angular_velocity = 0.0;  // about z
  int markers = 0;  // 0: choose from the diameter
  bool fixed = false;
  bool prescribed = false;  // keeps its given velocity and angular velocity (coupled cases)
};

struct ContactSpec {
  double delta_max_over_radius = 0.003;
  double restitution = 1.0;
  double friction = 0.0;
  std::optional<double> impact_velocity;  // nullopt: "auto"
  double tangential_stiffness_ratio = 1.0;
  double tangential_damping = 0.0;
  bool lubrication = false;  // METHOD.md §7's correction (h_c and h_min fixed for every case)
};

struct RunSpec {
  double end_time = 0.0;
  double output_interval = 0.0;  // 0: every step (dry) or end only
  int steps_per_contact = 100;
  std::optional<double> dt;  // dry cases: explicit DEM step
  double mach_limit = 0.3;   // lattice Mach u/c_s above which a run is refused or stopped
  std::vector<double> field_output;  // times at which fluid fields are written (VTK ImageData)
  // Steady-state detection (cylinder_drag): stop once the relative change of the drag
  // coefficient over one convective time D / U_mean stays below this; nullopt: run to end_time.
  std::optional<double> steady_tolerance;
  // Simulated time between checkpoints (OUT/checkpoint.bin, for ibdem run --resume); 0: none.
  // Cases with a fluid only (supports_checkpoints).
  double checkpoint_interval = 0.0;
  // Blocks along x, y (and z) of a run on several processes (mpirun -n N, solver/parallel), one
  // a rank; all zero: chosen from N and the lattice (the least cut area).
  std::array<int, 3> decomposition{0, 0, 0};
  // Processes a planned job of this case asks for (Slurm --ntasks, launched with srun; the plan's
  // local runner and ibdem verify run it on one, with the same results).
  int ranks = 1;
  // On several processes: step the rows without halo while the last cut axis's halo is in
  // flight (solver/parallel/block_lattice.hpp); false waits for every message first.
  bool halo_overlap = true;
};

// Immersed-boundary options of coupled cases (METHOD.md §2).
struct IbSpec {
  std::string kernel = "peskin4";     // peskin4, roma3, hat2
  int iterations = 1;                 // 1: the paper's single pass; > 1 multi-direct forcing
  std::string walls = "renormalise";  // kernel weights beyond a wall: renormalise or truncate
  // Markers this many lattice spacings inside the surface (METHOD.md §2): "calibrated" (the
  // default, the recommended scheme: the value of reference_data/ib_calibration.json for the
  // kernel and tau) or a number in [0, 1] (0: the paper's scheme, markers on the surface).
  std::string retraction_mode = "calibrated";  // "calibrated" or "given"
  double retraction = 0.0;                     // resolved value
};

struct CaseSpec {
  std::string name;
  std::string description;
  DomainSpec domain;
  std::optional<FluidSpec> fluid;
  Vec2 gravity{0.0, 0.0};
  double gravity_z = 0.0;  // a box's third component (domain.dimension 3)
  std::vector<ParticleSpec> particles;
  ContactSpec contact;
  RunSpec run;
  IbSpec ib;
  // Which case-specific metrics the run extracts (run.analysis: a name or a list; empty: none).
  std::vector<std::string> analysis;
  json raw;  // the case after overrides, as written into results

  bool dry() const { return !fluid.has_value(); }
  bool has_analysis(std::string_view name) const {
    return std::find(analysis.begin(), analysis.end(), name) != analysis.end();
  }
  // The first selected analysis that is not in `allowed` ("" if there is none).
  std::string analysis_outside(std::initializer_list<std::string_view> allowed) const {
    for (const std::string& a : analysis)
      if (std::find(allowed.begin(), allowed.end(), a) == allowed.end()) return a;
    return "";
  }
};

// True if the case's runner writes checkpoints and resumes from them (run.checkpoint_interval,
// ibdem run --resume): every case with a fluid, particles in it or not; not dry runs.
bool supports_checkpoints(const CaseSpec& c);
// Whether the case runs on the obstacle runner (bodies held in a flow of the plane:
// cylinder_drag, circular_couette, periodic_array, disk_wall).
bool runs_as_obstacle(const CaseSpec& c);

// Validates a case document (after any --set overrides). Throws InputError naming the first bad
// key and its allowed range; collects non-fatal remarks in `warnings`.
CaseSpec parse_case(const json& doc, std::vector<std::string>* warnings = nullptr);

// Reads CASE.json, applies overrides "KEY=VALUE" in order (apply_case_override: any key of the
// format, absent blocks created), validates.
CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides,
                   std::vector<std::string>* warnings = nullptr);

}  // namespace ibdem
