// Checkpoint of CoupledSolver (save/load through solver/core/archive.hpp): a coupled run saved
// part-way, loaded into a freshly built solver (same lattice, box, model, options and bodies) and
// continued is bit-identical to the run that went straight on: populations, DEM state with the
// contact history, loads.  Saved before the first step (P^{-1} not yet taken) and during a
// frictional contact.  A solver built otherwise refuses the checkpoint.

#include <gtest/gtest.h>

#include <string>

#include "solver/coupling/coupled_solver.hpp"

namespace ibdem::coupling {
namespace {

struct Config {
  Vec2 gravity = Vec2(0.0, -2e-5);
  int bodies = 2;
  double density = 1.05;
};

// Two disks of radius 8 in a closed 48 x 96 channel, the upper one 0.02 spacings above the lower
// one, 0.6 off its axis and moving towards it: an oblique frictional contact over steps 1-5.
CoupledSolver make_solver(const Config& s = {}) {
  const Grid g{48, 96, false, false};
  lbm::Lattice lat(g, 0.7, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  dem::ContactParameters p;
  p.delta_max_over_radius = 0.003;
  p.restitution = 0.9;
  p.friction = 0.3;
  p.impact_velocity = 0.02;
  dem::Box box;
  box.width = g.nx;
  box.height = g.ny;
  CouplingOptions opt;
  opt.gravity = s.gravity;
  opt.steps_per_contact = 25;
  CoupledSolver solver(std::move(lat), dem::System(dem::ContactModel(p), box), opt);
  BodySpec b;
  b.radius = 8.0;
  b.density = s.density;
  b.position = Vec2(24.0, 40.0);
  b.velocity = Vec2(0.0, 0.01);
  solver.add_body(b);
  if (s.bodies > 1) {
    b.position = Vec2(24.6, 56.01);
    b.velocity = Vec2(0.0, -0.02);
    solver.add_body(b);
  }
  return solver;
}

// Everything of the state that is not wall time: lattice and DEM checkpoints, loads, markers.
std::string physical_state(const CoupledSolver& s) {
  Archive a;
  s.lattice().save(a);
  s.dem().save(a);
  for (const HydroLoad& h : s.loads())
    for (double v : {h.force.x(), h.force.y(), h.torque, h.internal_rate.x(), h.internal_rate.y()}) a.put(v);
  a.put(s.markers().x);
  a.put(s.markers().y);
  a.put(s.markers().active);
  a.put(s.diagnostics().max_slip);
  return a.payload();
}

std::string checkpoint_of(const CoupledSolver& s) {
  Archive a;
  s.save(a);
  return a.finish();
}

TEST(CoupledSolverCheckpoint, ResumedRunIsBitIdenticalBeforeTheFirstStepAndDuringAContact) {
  constexpr int kAfter = 12;
  for (int before : {0, 3}) {
    SCOPED_TRACE("saved after step " + std::to_string(before));
    CoupledSolver straight = make_solver();
    for (int k = 0; k < before; ++k) straight.step();
    if (before > 0) {
      ASSERT_GT(straight.dem().active_contacts(), 0) << "the save must fall inside the contact";
    }
    const std::string bytes = checkpoint_of(straight);
    for (int k = 0; k < kAfter; ++k) straight.step();
    ASSERT_FALSE(straight.dem().contact_log().empty()) << "the disks never touched: the test proves little";

    CoupledSolver resumed = make_solver();
    Reader in(bytes);
    resumed.load(in);
    in.expect_end();
    EXPECT_EQ(resumed.steps(), before);
    for (int k = 0; k < kAfter; ++k) resumed.step();
    EXPECT_EQ(physical_state(resumed), physical_state(straight));
  }
}

void expect_refused(const std::string& bytes, const Config& s, const std::string& fragment) {
  CoupledSolver other = make_solver(s);
  Reader in(bytes);
  try {
    other.load(in);
    ADD_FAILURE() << "load did not throw; expected \"" << fragment << "\"";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CoupledSolverCheckpoint, ASolverBuiltOtherwiseRefusesTheCheckpoint) {
  CoupledSolver s = make_solver();
  for (int k = 0; k < 3; ++k) s.step();
  const std::string bytes = checkpoint_of(s);
  Config g;
  g.gravity = Vec2(0.0, -3e-5);
  expect_refused(bytes, g, "gravity y");
  Config n;
  n.bodies = 1;
  expect_refused(bytes, n, "body count 2 in the checkpoint, 1 here");
  Config d;
  d.density = 1.1;
  expect_refused(bytes, d, "density of body 0");
}

}  // namespace
}  // namespace ibdem::coupling
