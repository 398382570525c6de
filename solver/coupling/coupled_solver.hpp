#pragma once
// The coupled step of METHOD.md §5 (paper §2.5): lattice Boltzmann fluid, direct-forcing
// immersed boundary on the markers of every disk, soft-contact DEM sub-cycled inside the fluid
// step.  Everything here is in lattice units (dx = dt = 1, rho_f = 1); the caller converts.
//
// One step():
//   1. rho and u^nof = (sum_i e_i f_i + f_body / 2) / rho on the nodes near the bodies only
//      (the interpolation stencils and the cells the disks cover), not on the whole lattice.
//   2. Markers inside another disk (the overlap zone of a contact, paper §2.5 step 1) or
//      beyond a wall are left out; direct forcing (Eqs. 12-14, optionally iterated) gives the
//      marker forces F_b and the Eulerian force density, which is added to the lattice.
//   3. Hydrodynamic load of body p (METHOD.md §3; Uhlmann 2005, Kempe & Fröhlich 2012):
//        F_h = - sum_b F_b ds_b + (P^n - P^{n-1}) / dt,   P = sum_cells alpha rho u,
//        T_h = - sum_b (X_b - X_p) x F_b ds_b + (L^n - L^{n-1}) / dt,
//                                                 L = sum_cells alpha rho (x - X_p) x u,
//      alpha the solid fraction of each cell, u the velocity with the IB force of this step
//      (u^nof + f / (2 rho)).  The internal fluid momentum is taken from the lattice, not from
//      the rigid-body value rho_f V U_p, which is unstable near rho_p / rho_f = 1 (Uhlmann
//      reports trouble below ~1.2; the DKT case has 1.01).  At the first step P^{-1} is the
//      momentum inside the body before any IB force, so an impulsive start is balanced.
//   4. Collide with the split force and stream (lbm::Lattice::step).
//   5. DEM: the load F_h + (rho_p - rho_f) V g, T_h is held fixed over n_sub contact steps of
//      dt / n_sub, n_sub = ceil(dt / (T_c / steps_per_contact)) (METHOD.md §4).
//   6. Markers follow the bodies.
//
// Free, fixed and prescribed-motion bodies go through the same path: a fixed body is a
// prescribed body with zero velocity; the DEM never changes a prescribed body's velocity and
// treats it as an infinite mass in contacts; its hydrodynamic load is computed all the same.
//
// The IB force density of a step stays in the lattice's force field until the next step()
// starts, so lattice().velocity() after a step includes it (the velocity the markers saw).

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/core/archive.hpp"
#include "solver/core/vec2.hpp"
#include "solver/dem/system.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/ib/markers.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/parallel/block_lattice.hpp"
#include "solver/parallel/block_runs.hpp"
#include "solver/parallel/decomposition.hpp"

namespace ibdem::coupling {

enum class Motion { free, fixed, prescribed };

// One disk, lattice units.
struct BodySpec {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double angular_velocity = 0.0;
  double angle = 0.0;
  double radius = 0.0;
  double density = 1.0;  // rho_p / rho_f (lattice density of the fluid is 1)
  int markers = 0;       // N_L; 0: the nearest integer to the perimeter in lattice spacings
  Motion motion = Motion::free;
};

struct CouplingOptions {
  ib::ForcingOptions forcing;
  Vec2 gravity = Vec2::Zero();  // acceleration acting on the bodies (lattice units)
  int steps_per_contact = 25;   // DEM steps per contact duration T_c (METHOD.md §4: >= 25)
  // Markers on a circle r_d inside each body's surface (lattice spacings; Breugem 2012's
  // retraction), 0: on the surface as METHOD.md §2.  The body itself (its radius, solid fraction
  // and contacts) is unchanged; only where the no-slip condition is imposed moves.
  double marker_retraction = 0.0;
};

// Hydrodynamic load on one body over the last step (lattice units).
struct HydroLoad {
  Vec2 marker_force = Vec2::Zero();   // - sum_b F_b ds_b
  double marker_torque = 0.0;         // - sum_b (X_b - X_p) x F_b ds_b
  Vec2 internal_rate = Vec2::Zero();  // (P^n - P^{n-1}) / dt
  double internal_torque_rate = 0.0;  // (L^n - L^{n-1}) / dt
  Vec2 force = Vec2::Zero();          // F_h = marker_force + internal_rate
  double torque = 0.0;                // T_h
};

struct StepDiagnostics {
  double max_slip = 0.0;            // max |U_b - u_b| over the active markers after forcing
  double rms_slip = 0.0;
  std::size_t active_markers = 0;
  Vec2 marker_force_total = Vec2::Zero();  // sum over bodies and markers of F_b ds_b
  Vec2 spread_force_total = Vec2::Zero();  // sum over the lattice of the IB force density added
};

// Wall time spent in each part of the step, accumulated over all steps [s].
struct Timings {
  double lattice = 0.0;  // collide and stream
  double ib = 0.0;       // moments near the bodies, masking, forcing, internal momentum
  double dem = 0.0;      // contact sub-steps and marker motion
  long steps = 0;
  // The parts of ib, since this solver was built (not in checkpoints: after a resume they cover
  // the steps of this process only, `ib_steps` of them).
  struct IbParts {
    double patch = 0.0;      // the patch's rows and slots
    double moments = 0.0;    // rho and u^nof on the patch
    double forcing = 0.0;    // masking and direct forcing
    double loads = 0.0;      // the internal fluid momentum and the hydrodynamic loads
    double hand_over = 0.0;  // the force density into the lattice
    long steps = 0;
  } ib_parts;
};

class CoupledSolver {
 public:
  // Takes the lattice (already initialised) and the DEM system (box and contact model, in
  // lattice units, without particles: bodies are added with add_body so that the DEM and the
  // markers agree on the index of every body).
  CoupledSolver(lbm::Lattice lattice, dem::System dem, const CouplingOptions& options);

  // Returns the body index (the same in the DEM, the markers and loads()).  Throws
  // std::invalid_argument for a non-positive radius or density or fewer than 3 markers.
  int add_body(const BodySpec& spec);
  int bodies() const { return static_cast<int>(density_.size()); }

  void step();

  // From now on the fluid steps in the blocks of `d` (solver/parallel), this process holding
  // block `rank`: the moments near the bodies come from the blocks' own nodes, gathered on every
  // rank, and the immersed boundary's force goes into every block; the bodies, markers and DEM
  // are the same on every rank, stepped alike.  lattice() holds the whole lattice as of the
  // last gather_lattice() (on rank 0; stale elsewhere) and the force field of the last step.
  // Call it once the lattice is what the run starts from (after load()).
  void distribute(const parallel::Decomposition& d, int rank, bool overlap = true);
  bool distributed() const { return blocks_ != nullptr; }
  // The blocks' populations into lattice() on rank 0 (collective; nothing without blocks).
  void gather_lattice();
  // The same for the nodes of the box [lo, hi) of the lattice only (x, y; z = 0).
  void gather_lattice(const std::array<int, 2>& lo, const std::array<int, 2>& hi);
  // After lattice()'s inlet profiles or outlet densities changed (an inflow ramp): the blocks'
  // from them (nothing without blocks).
  void boundary_values_changed();
  const parallel::BlockLattice<lbm::Lattice>* blocks() const { return blocks_.get(); }

  // Velocity of a prescribed-motion body from now on (a fixed body may be set moving too).
  void set_prescribed_motion(int body, const Vec2& velocity, double angular_velocity);

  // First problem with the bodies' state: NaN, or a centre outside the domain along a walled
  // axis (the particle left the domain).  nullopt when all is well.
  std::optional<std::string> check_bodies() const;

  lbm::Lattice& lattice() { return lattice_; }
  const lbm::Lattice& lattice() const { return lattice_; }
  dem::System& dem() { return dem_; }
  const dem::System& dem() const { return dem_; }
  const ib::Markers& markers() const { return markers_; }
  const CouplingOptions& options() const { return options_; }
  const std::vector<HydroLoad>& loads() const { return loads_; }
  const StepDiagnostics& diagnostics() const { return diag_; }
  const Timings& timings() const { return timings_; }
  // DEM sub-steps per fluid step (recomputed when a body is added).
  int substeps() const { return substeps_; }
  // Sub-steps taken in the last step: substeps(), or 1 when no contact could start in it.
  int last_substeps() const { return last_substeps_; }
  long steps() const { return timings_.steps; }
  // Buoyant weight (rho_p - rho_f) V g of a body.
  Vec2 buoyant_weight(int body) const;
  // Fluid momentum P^n inside a body as the last step's load used it (the lattice's fluid under
  // the body, which the coupling counts as the body's; zero before the first step).  With it the
  // momentum of the whole system is lattice().total_unforced_momentum() - sum_p P^n_p +
  // sum_p m_p U_p, and a step changes it by the walls' reactions and the buoyant weights only.
  Vec2 fluid_momentum_inside(int body) const { return first_step_ ? Vec2::Zero() : momentum_prev_[body]; }
  double body_density(int body) const { return density_[body]; }
  Motion motion(int body) const { return motion_[body]; }
  ib::RigidMotion rigid_motion(int body) const;

  // Checkpoint (solver/core/archive.hpp): the lattice, the DEM system and the coupling's own
  // state that later steps or outputs read: the markers (positions, targets, active flags), the
  // internal fluid momenta P^{n-1}, L^{n-1} of every body and the first-step flag, the loads and
  // diagnostics of the last step, the motion kinds, the sub-step counts and the accumulated
  // timings.  Work arrays are not state (every step rewrites the entries it reads).  load() is
  // for a solver built like the saved one (same lattice, box, contact model, options and
  // bodies); it throws ArchiveError on any mismatch, after which the solver must be discarded.
  void save(Archive& out) const;
  void load(Reader& in);

 private:
  // Throws ArchiveError unless the configuration in the checkpoint is this solver's (load()).
  void check_configuration(Reader& in) const;
  // Fills rho_, ux_, uy_ (u^nof with half the body force) on the patch.
  void unforced_moments();
  // The same from the blocks: each rank's own patch nodes, gathered on every rank.
  void block_moments();
  // spans_, patch_size_ and slot_ for the bodies where they are now; the patch arrays sized.
  void build_patch();
  // True if a contact is active or two surfaces (or a surface and a wall) could meet within
  // the coming step.
  bool contact_possible() const;
  void mask_markers();
  // The stages of step() between the forcing and the lattice step.
  void hand_force_to_lattice();
  void update_loads(const ib::ForcingResult& r);
  // P and L of every body on the patch, from u^nof, or (forced) from u^nof + f / (2 rho), the
  // velocity the split forcing will give with this step's IB force.
  void internal_momentum(bool forced, std::vector<Vec2>& p, std::vector<double>& l) const;

  lbm::Lattice lattice_;
  std::unique_ptr<parallel::BlockLattice<lbm::Lattice>> blocks_;  // distribute(); null on one process
  parallel::RunBuffers block_buffers_;  // block_moments()
  dem::System dem_;
  CouplingOptions options_;
  ib::DirectForcing forcing_;
  ib::Markers markers_;
  std::vector<double> density_;
  std::vector<Motion> motion_;

  // The patch: the nodes near the bodies, each once, in lattice order, as row spans.  The work
  // arrays hold one entry per patch node (entry `first` + x - x0 for node x of a span), a few
  // hundred kilobytes where grid-sized arrays would spread the same passes over megabytes;
  // slot_[grid index] is the entry of a patch node (other nodes' slots are stale and never read).
  struct Span {
    int y, x0, x1;         // nodes x0 .. x1 of row y
    std::uint32_t first;   // patch entry of node x0
  };
  // Appends the rows of nodes near body b to `spans`.
  void add_patch_rows(int b, std::vector<Span>& spans) const;
  std::vector<Span> spans_, sorted_spans_;
  std::vector<std::vector<Span>> thread_spans_;  // build_patch on several threads: each thread's bodies' spans
  std::vector<int> row_start_;  // counting sort of the spans by row
  std::size_t patch_size_ = 0;
  std::vector<std::uint32_t> slot_;
  std::vector<double> rho_, ux_, uy_, fx_, fy_;  // fx_, fy_: zero between steps
  std::vector<Vec2> span_totals_;                 // hand_force_to_lattice(): the force of each span

  std::vector<Vec2> momentum_prev_, momentum_;
  std::vector<double> angular_prev_, angular_;
  bool first_step_ = true;

  std::vector<HydroLoad> loads_;
  StepDiagnostics diag_;
  Timings timings_;
  int substeps_ = 1;
  int last_substeps_ = 1;
};

}  // namespace ibdem::coupling
