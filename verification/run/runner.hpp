#pragma once
// verification/run: one run of one case: loading and validating it, the time loop with its
// observers and analyses, the writers of summary.json, timeseries.csv and the VTK fields.
//
// Runs one case and writes DIR/summary.json and DIR/timeseries.csv (INTERFACE.md).

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "verification/run/case.hpp"
#include "verification/run/json_io.hpp"

namespace ibdem {

struct RunOptions {
  std::filesystem::path out_dir;  // where summary.json and timeseries.csv go
  int threads = 0;                // 0: leave OpenMP's default
  bool progress = false;          // draw a progress bar on stderr
  // Continue from out_dir/checkpoint.bin (ibdem run --resume; cases where supports_checkpoints()).
  bool resume = false;
  // The run's share of a ThreadBudget (a pool of runs, ibdem verify/tune --jobs): when set, the
  // run starts with this many threads instead of `threads` and follows it once a step.
  const std::atomic<int>* thread_share = nullptr;
};

// Checkpoints of one run (run.checkpoint_interval): written atomically to `file` every
// `interval` of simulated time (0: never) and when a stop is requested (SIGINT, SIGTERM) before
// the run throws Interrupted; `resume`: continue from `file` instead of starting afresh.
struct Checkpointing {
  std::filesystem::path file;
  double interval = 0.0;
  bool resume = false;
};

struct TimeSeries {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::string to_csv() const;
};

struct RunOutput {
  json summary;
  TimeSeries series;
  // Further outputs (e.g. VTK fields), path relative to the output directory -> contents;
  // written atomically with the others, so a failed run leaves none of them behind either.
  std::vector<std::pair<std::string, std::string>> files;
};

// The simulation kinds; each fills summary (without "performance") and series.
RunOutput run_dry(const CaseSpec& c, class Progress& progress);
RunOutput run_fluid_only(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
// A three-dimensional (domain.dimension 3) fluid without bodies: the D3Q19 lattice, run.analysis
// duct_poiseuille (verification/run/fluid_box_run.cpp).
RunOutput run_fluid_box(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
// Spheres held in a box (verification/run/held_spheres_run.cpp): a fixed sphere in a periodic
// cubic cell (run.analysis sphere_array), two concentric spheres (spherical_couette).
RunOutput run_sphere_array(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
RunOutput run_spherical_couette(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
// A sphere held near a wall, its surface moving towards it (S3, verification/run/held_spheres_run.cpp).
RunOutput run_sphere_wall(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
// A sphere settling through a periodic box (verification/run/settling_sphere_run.cpp).
RunOutput run_settling_sphere(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints = {});
// Particles in a fluid (verification/run/coupled_run.cpp), with checkpoints.
RunOutput run_coupled(const CaseSpec& c, class Progress& progress, const Checkpointing& checkpoints);

// Stopping a run on request (SIGINT, SIGTERM). install_stop_handlers() makes the first such
// signal set a flag (a second one kills the process at once); runners poll stop_requested() in
// their step loops, outside parallel regions, and throw Interrupted (exit code 4, nothing
// written). Progress::update() does the polling for every runner that draws progress.
void install_stop_handlers();
bool stop_requested();
int stop_signal();           // the signal that asked to stop, 0 if none
void request_stop(int signal);  // what the handler does; also for tests
void clear_stop_request();
// Throws Interrupted(step, time) if a stop was requested.
void throw_if_stop_requested(long step, double time);
// Under a launcher, a peer gone when a stop signal comes (mpirun's SIGTERM after a rank died)
// ends this rank with exit 5 instead, and the lowest live rank of the lost one's host says so in
// one line naming the lost rank, the last step the time loop stepped (note_step, every rank) and
// the last checkpoint written (note_checkpoint, the rank that writes it).
void note_step(long step);
void note_checkpoint(long step);

// Refuses (InputError naming run.analysis) an analysis the kind of run cannot do: `kind` says
// which ("a case without bodies"), `allowed` lists what it can.
void require_analyses(const CaseSpec& c, std::initializer_list<std::string_view> allowed, const std::string& kind);

// Refuses (InputError naming run.analysis) more than one of `exclusive` (analyses that write
// the same metrics).
void require_one_of(const CaseSpec& c, std::initializer_list<std::string_view> exclusive);

// Refuses (InputError, exit 2) before anything is allocated a case whose lattice would not fit
// in this machine's memory, whose step count or work is absurd, or whose time series would have
// absurdly many rows. Called by run_case; separate so that the loaders' tests can call it.
void check_run_size(const CaseSpec& c);

// Node updates (lattice cells x lattice steps) of a case with a fluid; DEM steps x particles of a
// dry case (a few node updates each, so dry runs come last). What a pool of runs orders its queue
// by, longest first. Never throws: a case that check_run_size() refuses gets 0.
double estimated_work(const CaseSpec& c);
// Bytes a lattice node takes in a run with particles: the populations (9 doubles, 72, in place;
// two buffers, 144, with the fused and reference kernels), the lattice's force field (16) and a
// share of the IB's patch arrays, markers and the process. Measured: a 4000 x 4000 coupled run
// with 1000 disks peaks at 1.52 GiB resident in place (102 bytes a node) and at 2.59 GiB with two
// buffers (174); 112 and 184 are what is allowed for.
double lattice_bytes_per_node(const CaseSpec& c);
// Physical memory of this machine (16 GiB if the system does not say).
double machine_memory_bytes();
// Bytes the lattice of a fluid case takes (lattice_bytes_per_node() a node, the size check's
// estimate); 0 for a dry case or one that check_run_size() refuses.
double estimated_lattice_bytes(const CaseSpec& c);

// Follows a run's thread share (RunOptions::thread_share) from the step loop: Progress::update()
// calls poll(), which calls omp_set_num_threads() in the run's own thread when the share changes.
class ThreadFollower {
 public:
  explicit ThreadFollower(const std::atomic<int>* share);
  void poll(long step) {
    if (!share_) return;
    const int n = share_->load(std::memory_order_acquire);
    if (n != current_ && n > 0) change(n, step);
  }
  int current() const { return current_; }
  int max_threads() const { return max_; }
  json changes() const { return changes_; }  // [{"step", "threads"}] after the start

 private:
  void change(int n, long step);
  const std::atomic<int>* share_;
  int current_, max_;
  json changes_ = json::array();
};

// Runs the case, adds the performance section, writes both files atomically and returns the
// summary. Throws InputError or Divergence; on either, nothing is written.
json run_case(const CaseSpec& c, const RunOptions& opt);

}  // namespace ibdem
