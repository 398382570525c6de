#pragma once
// What every fluid run derives from its case before it starts: units, grid, step counts, and the
// checks of the lattice's health shared by the fluid-only and the coupled runners.

#include <functional>
#include <utility>

#include "solver/core/grid.hpp"
#include "solver/core/units.hpp"
#include "solver/dem/contact_model.hpp"
#include "solver/dem/lubrication.hpp"
#include "solver/dem/system.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/run/case.hpp"
#include "verification/run/json_io.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/runner.hpp"
#include "verification/run/vtk.hpp"

namespace ibdem {

struct FluidSetup {
  LatticeUnits units;
  Grid grid;
  long steps = 0;
  long output_every = 1;
  lbm::Collision collision;  // fluid.relaxation and fluid.magic
  lbm::StepKernel kernel = lbm::StepKernel::in_place;  // fluid.collision
};

FluidSetup make_fluid_setup(const CaseSpec& c);

// Anything with step() on the shared time loop: the lattice alone (fluid runs without bodies, plane
// or box, held spheres through before_step) or the coupled solver with held bodies.
template <class L>
class LatticeSimulation : public Simulation {
 public:
  // before_step(step), if set, runs before each step (the forcing of fixed bodies).
  LatticeSimulation(L& lat, const LatticeUnits& u, std::function<void(long)> before_step = {})
      : lat_(lat), u_(u), before_step_(std::move(before_step)) {}
  void advance(long step) override {
    if (before_step_) before_step_(step);
    lat_.step();
  }
  double time(long step) const override { return u_.time_to_phys(static_cast<double>(step)); }

 private:
  L& lat_;
  const LatticeUnits& u_;
  std::function<void(long)> before_step_;
};
// The case's lattice at rest (density 1): grid, tau, collision operator and kernel path of the
// set-up, with the given sides.
template <class L = lbm::Lattice>
L make_lattice(const FluidSetup& s, const lbm::BoundarySpec& sides);
// Refuses (exit 2) a case whose expected velocity scale exceeds the lattice Mach limit.
void check_mach(const CaseSpec& c, const LatticeUnits& u, double velocity_scale, const char* what);
// The relaxation times accepted with immersed bodies, [0.51, 2]: below, BGK is at the edge of
// stability for the particle Reynolds numbers of these cases; above, the tau-dependent wall slip
// of halfway bounce-back and of the diffuse direct forcing dominate. `what` ends the message.
void check_immersed_body_tau(const FluidSpec& f, const char* what);
// Throws Divergence (exit 3) on NaN, density outside (0.5, 1.5) or Mach above the limit.
template <class L>
void check_lattice_health(const L& lat, const LatticeUnits& u, long step, double mach_limit);
json lattice_summary(const FluidSetup& s, long steps);
// Relative change of column `col` of a time series (column 0 is t) between its last row and the
// last row at or before 0.9 of the end time: what is left of the start-up transient.
double change_over_last_tenth(const std::vector<std::vector<double>>& rows, std::size_t col);
// The immersed-boundary options of the case for summary.json's lattice section.
json ib_summary(const CaseSpec& c);

// The contact model of a fluid case in lattice units, with U_0 in the case's units; a parameter
// outside its range is an InputError naming its key.
dem::ContactModel lattice_contact_model(const ContactSpec& contact, const LatticeUnits& u, double impact_velocity);
// The lubrication correction of a fluid case in lattice units: on if contact.lubrication, h_c and
// h_min as every case has them (solver/dem/lubrication.hpp), mu = rho_f nu with rho_f = 1.
dem::LubricationParameters lattice_lubrication(const ContactSpec& contact, const LatticeUnits& u);

// summary.json's "contacts" of a run with a fluid: the DEM's log of every pair that touched, in
// physical units (bodies by index, walls by name; INTERFACE.md).
json contacts_summary(const LatticeUnits& u, const std::vector<dem::ContactRecord>& log);
// The direct forcing of the case's ib section (kernel, wall treatment, iterations); an unknown
// kernel is an InputError naming ib.kernel.
ib::ForcingOptions forcing_options(const CaseSpec& c);

// The lattice's density, velocity and vorticity in physical units as a VTK image at `time`;
// callers append fields of their own (solid fraction, pressure).  rho_lu receives the lattice
// densities for such further fields.
vtk::Image fluid_image(const lbm::Lattice& lat, const LatticeUnits& u, double time, std::vector<double>* rho_lu = nullptr);
// The same for a box: density and velocity (no vorticity yet).
vtk::Image fluid_image(const lbm::Lattice3& lat, const LatticeUnits& u, double time);

RunOutput run_coupled(const CaseSpec& c, class Progress& progress);

}  // namespace ibdem
