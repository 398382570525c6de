#pragma once
// The time loop of a fluid run without bodies, plane or box (fluid_run.cpp, fluid_box_run.cpp):
// the series row and the fields at step 0, then the steps with the lattice's health check, the
// series every output interval, the fields at run.field_output and the progress bar; at the end
// the fields' collection and the summary's lattice, particles and contacts sections.

#include <chrono>
#include <set>
#include <type_traits>

#include "solver/parallel/communicator.hpp"
#include "verification/run/block_loop.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

// The steps of a simulation, timed (summary.json's performance.step_seconds: a step alone,
// without the observers, the gathers of a run on blocks or the set-up).
class TimedSteps : public Simulation {
 public:
  explicit TimedSteps(Simulation& inner) : inner_(inner) {}
  void advance(long step) override {
    const auto t0 = std::chrono::steady_clock::now();
    inner_.advance(step);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++steps_;
  }
  double time(long step) const override { return inner_.time(step); }
  double seconds_per_step() const { return steps_ > 0 ? seconds_ / static_cast<double>(steps_) : 0.0; }

 private:
  Simulation& inner_;
  double seconds_ = 0.0;
  long steps_ = 0;
};

// record(step) appends the series row of a step to out.series.
// before_step(step, blocks), if set, runs before each lattice step (the forcing of bodies): it
// reads the fluid from `blocks` if not null, else from `lat`, and leaves its force in `lat`'s
// force density.  On several processes (verification/run/block_loop.hpp) the lattice is stepped
// in blocks, `lat` on rank 0 receives them where the observers read it, and every rank's
// before_step hands its force (the same on every rank) to its block, halo included.
template <class L, class Record>
void run_lattice_loop(const CaseSpec& c, const FluidSetup& s, L& lat, Progress& progress, Record&& record,
                      RunOutput& out, std::type_identity_t<BeforeStep<L>> before_step = {}) {
  const LatticeUnits& u = s.units;
  FieldSnapshots fields;
  auto snapshot = [&](long step) { fields.add(fluid_image(lat, u, u.time_to_phys(static_cast<double>(step))), out.files); };
  const std::set<long> field_steps = field_output_steps(c, u, s.steps);
  const bool root = parallel::is_root();
  if (root) {
    record(0);
    if (field_steps.count(0)) snapshot(0);
  }

  BasicLatticeHealth<L> health(lat, u, c.run.mach_limit);
  Every series(s.output_every, record);
  AtSteps snapshots(field_steps, snapshot);
  if (parallel::size() == 1) {
    std::function<void(long)> forcing;
    if (before_step) forcing = [&before_step](long step) { before_step(step, nullptr); };
    LatticeSimulation<L> steps(lat, u, std::move(forcing));
    TimedSteps sim(steps);
    ProgressObserver shown(progress, sim);
    run_time_loop(sim, 1, s.steps, {&health, &series, &snapshots, &shown});
    out.summary["performance"]["step_seconds"] = sim.seconds_per_step();
  } else {
    auto blocks = make_blocks(lat, c.run);
    BlockSimulation<L> steps(blocks, u, lat, std::move(before_step));
    TimedSteps sim(steps);
    ProgressObserver shown(progress, sim);
    const long every = s.output_every;
    const auto gather_at = [&](long step, long last) {
      return observers_read_lattice(step, last, every) || field_steps.count(step);
    };
    RootObservers on_root([&] { blocks.gather(lat); }, gather_at, {&health, &series, &snapshots, &shown});
    run_time_loop(sim, 1, s.steps, {&on_root});
    add_block_performance(blocks, out.summary["performance"]);
    out.summary["performance"]["step_seconds"] = sim.seconds_per_step();
  }
  fields.finish(out.files);

  out.summary["lattice"] = lattice_summary(s, s.steps);
  out.summary["particles"] = json::array();
  out.summary["contacts"] = json::array();
}

}  // namespace ibdem
