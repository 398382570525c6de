#pragma once
// The time loop of a fluid run without bodies, plane or box (fluid_run.cpp, fluid_box_run.cpp):
// the series row and the fields at step 0, then the steps with the lattice's health check, the
// series every output interval, the fields at run.field_output and the progress bar; at the end
// the fields' collection and the summary's lattice, particles and contacts sections.

#include <chrono>
#include <set>
#include <type_traits>

#include "solver/core/archive.hpp"
#include "solver/parallel/communicator.hpp"
#include "verification/run/block_loop.hpp"
#include "verification/run/checkpoint.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/json_io.hpp"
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

// A runner's state beyond the lattice and the loop's records, for checkpoints (its bodies): with
// `ckpt`, the loop checkpoints every run.checkpoint_interval and at a stop request, and resumes
// from one with ckpt->resume (whatever number of ranks wrote it).
struct LoopState {
  const Checkpointing* ckpt = nullptr;
  std::function<void(Archive&)> save;
  std::function<void(Reader&)> load;
};

// Checkpoint file of a lattice loop: section "ibdem::run_lattice", the case, the last completed
// step, the lattice (its own section), the series rows, the field snapshots written and their
// files, and the runner's state (LoopState).
inline constexpr const char* lattice_run_section = "ibdem::run_lattice";
inline constexpr int lattice_run_version = 1;

template <class L>
void save_lattice_loop(const CaseSpec& c, const L& lat, const RunOutput& out, const FieldSnapshots& fields,
                       const LoopState& state, long step) {
  Archive ar = checkpoint_start(c, lattice_run_section, lattice_run_version, step);
  lat.save(ar);
  put_rows(ar, out.series);
  ar.put(static_cast<std::uint64_t>(fields.written().size()));
  for (const auto& [t, name] : fields.written()) ar.put(t), ar.put(name);
  ar.put(static_cast<std::uint64_t>(out.files.size()));
  for (const auto& [path, content] : out.files) ar.put(path), ar.put(content);
  if (state.save) state.save(ar);
  write_file_atomic(state.ckpt->file, ar.finish());
}

// The loop's state from the checkpoint of state.ckpt; returns its step.
template <class L>
long resume_lattice_loop(const CaseSpec& c, long steps, L& lat, RunOutput& out, FieldSnapshots& fields,
                         const LoopState& state) {
  ResumePoint r;
  open_checkpoint(c, *state.ckpt, steps, lattice_run_section, lattice_run_version, r);
  try {
    Reader& in = *r.in;
    lat.load(in);
    get_rows(in, steps, out.series);
    fields.written().resize(static_cast<std::size_t>(in.get_uint64()));
    for (auto& [t, name] : fields.written()) t = in.get_double(), name = in.get_string();
    const std::uint64_t files = in.get_uint64();
    if (files > 2 * fields.written().size() + 16) in.fail(std::to_string(files) + " output files");
    out.files.resize(static_cast<std::size_t>(files));
    for (auto& [path, content] : out.files) path = in.get_string(), content = in.get_string();
    if (state.load) state.load(in);
    in.expect_end();
  } catch (const ArchiveError& e) {
    throw archive_failure(*state.ckpt, e);
  }
  return r.step;
}

// record(step) appends the series row of a step to out.series.
// before_step(step, blocks), if set, runs before each lattice step (the forcing of bodies): it
// reads the fluid from `blocks` if not null, else from `lat`, and leaves its force in `lat`'s
// force density.  On several processes (verification/run/block_loop.hpp) the lattice is stepped
// in blocks, `lat` on rank 0 receives them where the observers read it, and every rank's
// before_step hands its force (the same on every rank) to its block, halo included.
template <class L, class Record>
void run_lattice_loop(const CaseSpec& c, const FluidSetup& s, L& lat, Progress& progress, Record&& record,
                      RunOutput& out, std::type_identity_t<BeforeStep<L>> before_step = {},
                      const LoopState& state = {}) {
  const LatticeUnits& u = s.units;
  FieldSnapshots fields;
  auto snapshot = [&](long step) { fields.add(fluid_image(lat, u, u.time_to_phys(static_cast<double>(step))), out.files); };
  const std::set<long> field_steps = field_output_steps(c, u, s.steps);
  const bool root = parallel::is_root();
  long first = 1;
  if (state.ckpt && state.ckpt->resume) first = resume_lattice_loop(c, s.steps, lat, out, fields, state) + 1;
  else if (root) {
    record(0);
    if (field_steps.count(0)) snapshot(0);
  }

  BasicLatticeHealth<L> health(lat, u, c.run.mach_limit);
  Every series(s.output_every, record);
  AtSteps snapshots(field_steps, snapshot);
  StopAtStep stop_hook;
  const long every_checkpoint = state.ckpt ? checkpoint_every(*state.ckpt, u) : 0;
  Checkpointer checkpoints([&](long step) { save_lattice_loop(c, lat, out, fields, state, step); },
                           state.ckpt ? state.ckpt->file : std::filesystem::path(), every_checkpoint, u);
  if (parallel::size() == 1) {
    std::function<void(long)> forcing;
    if (before_step) forcing = [&before_step](long step) { before_step(step, nullptr); };
    LatticeSimulation<L> steps(lat, u, std::move(forcing));
    TimedSteps sim(steps);
    ProgressObserver shown(progress, sim);
    run_time_loop(sim, first, s.steps, {&health, &series, &snapshots, &stop_hook, &checkpoints, &shown});
    out.summary["performance"]["step_seconds"] = sim.seconds_per_step();
  } else {
    auto blocks = make_blocks(lat, c.run);
    BlockSimulation<L> steps(blocks, u, lat, std::move(before_step));
    TimedSteps sim(steps);
    ProgressObserver shown(progress, sim);
    const long every = s.output_every;
    const auto gather_at = [&](long step, long last) {
      return observers_read_lattice(step, last, every) || field_steps.count(step) ||
             (every_checkpoint > 0 && step % every_checkpoint == 0);
    };
    RootObservers on_root([&] { blocks.gather(lat); }, gather_at,
                          {&health, &series, &snapshots, &stop_hook, &checkpoints, &shown});
    run_time_loop(sim, first, s.steps, {&on_root});
    add_block_performance(blocks, out.summary["performance"]);
    out.summary["performance"]["step_seconds"] = sim.seconds_per_step();
  }
  fields.finish(out.files);

  out.summary["lattice"] = lattice_summary(s, s.steps);
  out.summary["particles"] = json::array();
  out.summary["contacts"] = json::array();
}

}  // namespace ibdem
