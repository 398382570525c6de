#pragma once
// Observers every kind of run shares (verification/run/loop.hpp): progress with the stop-signal
// check, the lattice health check, and the VTK field snapshots.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "solver/lbm/lattice.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

// Draws progress and polls for a stop request (throws Interrupted) and the thread share.
class ProgressObserver : public Observer {
 public:
  ProgressObserver(Progress& progress, const Simulation& sim) : progress_(progress), sim_(sim) {}
  void after_step(long step, long) override { progress_.update(sim_.time(step), step); }

 private:
  Progress& progress_;
  const Simulation& sim_;
};

// Every 200 steps and at the last: Divergence on NaN, a density outside (0.5, 1.5) or a Mach
// number above run.mach_limit; `on_check` (if set) runs after each check that passed.
template <class L>
class BasicLatticeHealth : public Observer {
 public:
  static constexpr long every = 200;
  BasicLatticeHealth(const L& lat, const LatticeUnits& u, double mach_limit, std::function<void()> on_check = {})
      : lat_(lat), u_(u), mach_limit_(mach_limit), on_check_(std::move(on_check)) {}
  void after_step(long step, long last) override {
    if (step % every != 0 && step != last) return;
    check_lattice_health(lat_, u_, step, mach_limit_);
    if (on_check_) on_check_();
  }

 private:
  const L& lat_;
  const LatticeUnits& u_;
  double mach_limit_;
  std::function<void()> on_check_;
};
using LatticeHealth = BasicLatticeHealth<lbm::Lattice>;

// Largest lattice Mach number |u| / c_s over the nodes.
double lattice_mach(const lbm::Lattice& lat);

// The lattice steps nearest to the times of run.field_output (at most `steps`).
std::set<long> field_output_steps(const CaseSpec& c, const LatticeUnits& u, long steps);

// VTK snapshots of the fluid (fields/field_NNNN.vti and the collection fields/fields.pvd):
// `image(step)` makes the image of the state after `step`.
class FieldSnapshots {
 public:
  void add(const vtk::Image& im, std::vector<std::pair<std::string, std::string>>& files);
  // The collection file, once at the end (nothing if there were no snapshots).
  void finish(std::vector<std::pair<std::string, std::string>>& files) const;
  std::vector<std::pair<double, std::string>>& written() { return written_; }
  const std::vector<std::pair<double, std::string>>& written() const { return written_; }

 private:
  std::vector<std::pair<double, std::string>> written_;  // (time, file name)
};

}  // namespace ibdem
