#pragma once
// A fluid run without bodies on several processes (mpirun -n N ibdem run CASE): the lattice cut
// into blocks (solver/parallel), one a rank, stepped on the shared time loop.  Every rank builds
// the case's whole lattice at step 0 and keeps its block of it; the observers of the serial run
// (series, fields, health, progress) run on rank 0 alone, on the whole lattice into which the
// blocks are gathered at the steps they read it.  So the outputs are the serial run's, byte for
// byte, whatever the number of ranks and threads.
//
// After each step rank 0 broadcasts its verdict: go on, stop (an observer asked to), or end with
// an exit code (divergence, a stop request, any other failure), on which every other rank ends
// with RankStopped and the same code.  No rank writes anything but rank 0.

#include <array>
#include <exception>
#include <stdexcept>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/core/units.hpp"
#include "solver/parallel/block_lattice.hpp"
#include "solver/parallel/communicator.hpp"
#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"

namespace ibdem {

// The forcing of bodies before a lattice step (verification/run/lattice_loop.hpp): it reads the
// fluid from the blocks if given (several processes), else from the lattice itself.
template <class L>
using BeforeStep = std::function<void(long, const parallel::BlockLattice<L>*)>;

// The blocks stepped on the time loop; with `before_step`, bodies force the fluid: it leaves
// their force in `whole`'s force density (every rank holds the same), which goes to the block,
// halo included, before the block's step.
template <class L>
class BlockSimulation : public Simulation {
 public:
  BlockSimulation(parallel::BlockLattice<L>& blocks, const LatticeUnits& u, L& whole, BeforeStep<L> before_step = {})
      : blocks_(blocks), u_(u), whole_(whole), before_step_(std::move(before_step)) {}
  void advance(long step) override {
    if (before_step_) {
      before_step_(step, &blocks_);
      blocks_.copy_force_field(whole_);
    }
    blocks_.step();
  }
  double time(long step) const override { return u_.time_to_phys(static_cast<double>(step)); }

 private:
  parallel::BlockLattice<L>& blocks_;
  const LatticeUnits& u_;
  L& whole_;
  BeforeStep<L> before_step_;
};

// The steps at which every run's serial observers read the whole lattice: the last, each output
// step (every `every`-th) and each health check; a run gathers the blocks at least there.
inline bool observers_read_lattice(long step, long last, long every) {
  return step == last || step % every == 0 || step % LatticeHealth::every == 0;
}

// The serial run's observers `inner`, on rank 0, after `gather()` (collective: the blocks into
// the whole lattice on rank 0) at the steps where `gather_at(step, last)`; then the broadcast of
// rank 0's verdict (see above).  A stop request gathers too, for the observers that save the
// state when a run is interrupted (checkpoints).
class RootObservers : public Observer {
 public:
  // gather_all, if given, gathers the whole lattice where gather may take a part of it: at an
  // interruption, for the checkpoint, whatever gather_at said.
  RootObservers(std::function<void()> gather, std::function<bool(long, long)> gather_at, std::vector<Observer*> inner,
                std::function<void()> gather_all = {})
      : gather_(std::move(gather)), gather_at_(std::move(gather_at)), inner_(std::move(inner)),
        gather_all_(std::move(gather_all)) {}

  void after_step(long step, long last) override {
    const bool gathered = gather_at_(step, last);
    if (gathered) gather_();
    int verdict = go_on;
    std::exception_ptr failure;
    if (parallel::is_root()) {
      try {
        for (Observer* o : inner_) o->after_step(step, last);
        for (const Observer* o : inner_)
          if (o->wants_stop()) verdict = stop;
      } catch (const Interrupted&) {
        verdict = exit_code::interrupted;
        failure = std::current_exception();
      } catch (const Divergence&) {
        verdict = exit_code::diverged;
        failure = std::current_exception();
      } catch (const InputError&) {
        verdict = exit_code::bad_input;
        failure = std::current_exception();
      } catch (...) {
        verdict = internal_error;
        failure = std::current_exception();
      }
    }
    verdict = parallel::broadcast_from_root(verdict);
    if (verdict == exit_code::interrupted && gather_all_) gather_all_();
    else if (verdict == exit_code::interrupted && !gathered) gather_();
    if (failure) std::rethrow_exception(failure);
    if (verdict != go_on && verdict != stop) throw RankStopped(verdict);
    stop_ = verdict == stop;
  }
  bool wants_stop() const override { return stop_; }
  void interrupted(long step) override {
    if (parallel::is_root())
      for (Observer* o : inner_) o->interrupted(step);
  }

 private:
  static constexpr int go_on = 0, stop = -1, internal_error = 70;
  std::function<void()> gather_;
  std::function<bool(long, long)> gather_at_;
  std::vector<Observer*> inner_;
  std::function<void()> gather_all_;
  bool stop_ = false;
};

// The decomposition of a run on parallel::size() ranks: the case's run.decomposition or the
// chosen one; a lattice that cannot be cut into this many blocks is an InputError naming why.
inline parallel::Decomposition case_decomposition(const Grid& g, const std::array<int, 3>& blocks) {
  try {
    return parallel::decompose(g, parallel::size(), blocks);
  } catch (const std::invalid_argument& e) {
    throw InputError("run.decomposition", std::string("cannot run on ") + std::to_string(parallel::size()) +
                                              " ranks: " + e.what());
  }
}

// What summary.json's performance says of a run on blocks, for rank 0: the cut, its halo traffic
// (one exchange every second step) and where its time went.
template <class L>
void add_block_performance(const parallel::BlockLattice<L>& b, json& perf) {
  perf["decomposition"] = b.decomposition().blocks;
  perf["halo_bytes_per_step"] = 0.5 * static_cast<double>(b.halo_values() * sizeof(double));
  perf["halo_messages_per_step"] = 0.5 * b.halo_messages();
  const auto& t = b.timings();
  perf["block_seconds"] = {{"step", t.step},         {"halo_exchange", t.exchange}, {"halo_wait", t.halo_wait},
                           {"gather", t.gather},     {"exchanges", t.exchanges},    {"gathers", t.gathers}};
}

// The blocks of `whole` for this rank (see case_decomposition).
template <class L>
parallel::BlockLattice<L> make_blocks(const L& whole, const RunSpec& run) {
  parallel::BlockLattice<L> b(whole, case_decomposition(whole.grid(), run.decomposition), parallel::rank());
  b.set_overlap(run.halo_overlap);
  return b;
}

}  // namespace ibdem
