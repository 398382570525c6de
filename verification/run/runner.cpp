#include "verification/run/runner.hpp"

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <sstream>
#include <thread>

#include "solver/core/units.hpp"
#include "solver/parallel/communicator.hpp"
#include "verification/run/errors.hpp"

#include "verification/run/obstacle_run.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/two_disk_metrics.hpp"

namespace ibdem {

namespace {

// Lock-free, so that the signal handler may store to it (async-signal-safe).
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
// The last step the time loop stepped (note_step) and the last checkpoint's step (-1:
// none), for the line that reports a lost rank from the signal handler.
std::atomic<long> g_step{0};
std::atomic<long> g_checkpoint_step{-1};
static_assert(std::atomic<long>::is_always_lock_free);

// A fixed buffer filled without allocating (async-signal-safe).
struct SignalLine {
  char text[256] = {};
  std::size_t n = 0;
  void add(const char* s) {
    while (*s != '\0' && n + 1 < sizeof text) text[n++] = *s++;
  }
  void add(long v) {
    char d[24];
    int k = 0;
    if (v < 0) add("-");
    unsigned long u = v < 0 ? 0UL - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do d[k++] = static_cast<char>('0' + u % 10); while ((u /= 10) > 0 && k < 23);
    while (k > 0 && n + 1 < sizeof text) text[n++] = d[--k];
  }
};

// Under a launcher, the signal that ends the ranks left when one has gone (mpirun's SIGTERM):
// the lowest live rank on the lost one's host says so in one line, and every rank that sees the
// loss exits at once instead of waiting in MPI for its peer (or trying a checkpoint it cannot
// gather), so that the last checkpoint stays the one on disk and nothing else is written.
void exit_if_a_rank_is_lost() {
  if (parallel::known_peers() < 2) return;
  const int lost = parallel::lost_rank();
  if (lost < 0) return;
  if (parallel::reports_loss()) {
    SignalLine l;
    l.add("ibdem: rank ");
    l.add(static_cast<long>(lost));
    l.add(" of ");
    l.add(static_cast<long>(parallel::known_peers()));
    l.add(" ended during the run (its process is gone) after step ");
    l.add(g_step.load(std::memory_order_relaxed));
    const long ckpt = g_checkpoint_step.load(std::memory_order_relaxed);
    if (ckpt >= 0) {
      l.add("; the run stops, nothing written since the checkpoint of step ");
      l.add(ckpt);
    } else {
      l.add("; the run stops, nothing written (a checkpoint on disk stays as it was)");
    }
    l.add("\n");
    [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, l.text, l.n);
  }
  // Gone too soon, this rank would be one more lost rank to a peer whose handler runs later:
  // the launcher ends it first (mpirun's SIGKILL follows its SIGTERM), else it leaves after 10 s.
  timespec wait{10, 0};
  while (::nanosleep(&wait, &wait) == -1 && errno == EINTR) {
  }
  ::_exit(exit_code::rank_lost);
}

extern "C" void on_stop_signal(int sig) {
  const int saved_errno = errno;
  exit_if_a_rank_is_lost();
  errno = saved_errno;
  if (g_stop_signal.load(std::memory_order_relaxed) != 0) {
    // Second request: the user insists; die by the signal at once.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal.store(sig, std::memory_order_relaxed);
}

std::string fmt_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

double lattice_bytes_per_node(const CaseSpec& c) {
  const bool two_buffers = c.fluid && c.fluid->collision != "in_place";
  // D3Q19: 19 populations (twice on two lattices) and a force density of three components.
  if (c.domain.dimension == 3) return two_buffers ? 2 * 152.0 + 24.0 + 32.0 : 152.0 + 24.0 + 32.0;
  return two_buffers ? 184.0 : 112.0;
}

double machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 16.0 * 1024 * 1024 * 1024;  // unknown: assume 16 GiB
  return static_cast<double>(pages) * static_cast<double>(page);
}

namespace {

// The lattice a fluid case asks for: nodes across and up, lattice steps to run.end_time and the
// units behind them (before any check of their size).
struct LatticeSize {
  LatticeUnits units;
  double nx, ny, steps;
  double nz = 1.0;
};

LatticeSize lattice_size(const CaseSpec& c) {
  const FluidSpec& f = *c.fluid;
  const LatticeUnits u = LatticeUnits::from_viscosity(
      {c.domain.width, c.domain.cells_across_width, f.kinematic_viscosity, f.tau, f.density});
  return {u, static_cast<double>(c.domain.cells_across_width), std::round(c.domain.height / u.dx()),
          std::round(c.run.end_time / u.dt()), c.domain.dimension == 3 ? std::round(c.domain.depth / u.dx()) : 1.0};
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop_signal.load(std::memory_order_relaxed) != 0; }
int stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }
void request_stop(int signal) { g_stop_signal.store(signal, std::memory_order_relaxed); }
void clear_stop_request() { g_stop_signal.store(0, std::memory_order_relaxed); }

void note_checkpoint(long step) { g_checkpoint_step.store(step, std::memory_order_relaxed); }

void note_step(long step) { g_step.store(step, std::memory_order_relaxed); }

void throw_if_stop_requested(long step, double time) {
  if (const int sig = stop_signal()) throw Interrupted(sig, step, time);
}

void require_analyses(const CaseSpec& c, std::initializer_list<std::string_view> allowed, const std::string& kind) {
  const std::string bad = c.analysis_outside(allowed);
  if (bad.empty()) return;
  std::string names;
  for (std::string_view a : allowed) names += std::string(a) + ", ";
  throw InputError("run.analysis", "\"" + bad + "\" does not apply to " + kind + "; allowed here: " + names + "none");
}

void require_one_of(const CaseSpec& c, std::initializer_list<std::string_view> exclusive) {
  std::vector<std::string_view> chosen;
  for (std::string_view a : exclusive)
    if (c.has_analysis(a)) chosen.push_back(a);
  if (chosen.size() > 1)
    throw InputError("run.analysis", "\"" + std::string(chosen[0]) + "\" and \"" + std::string(chosen[1]) +
                                         "\" write the same metrics; choose one");
}

void check_run_size(const CaseSpec& c) {
  // Limits of what a run may ask for. Steps: the step counters are long, and 2e9 steps of even
  // the smallest lattice take hours. Work: 1e14 node updates is weeks at the ~100 million node
  // updates per second of a two-core machine. Rows: 1e7 rows of a time series are gigabytes of CSV.
  constexpr double max_steps = 2e9;
  constexpr double max_node_updates = 1e14;
  constexpr double max_rows = 1e7;
  if (c.dry()) {
    if (c.run.dt) {
      const double steps = c.run.end_time / *c.run.dt;
      if (!(steps <= max_steps))
        throw InputError("run.dt", "is " + fmt_g(*c.run.dt) + ", giving " + fmt_g(steps) +
                                       " steps to run.end_time; allowed at most " + fmt_g(max_steps) +
                                       " steps (dt >= " + fmt_g(c.run.end_time / max_steps) + ")");
    }
    return;
  }
  const auto [u, nx, ny, steps, nz] = lattice_size(c);
  const double nodes = nx * ny * nz;
  const double per_node = lattice_bytes_per_node(c);
  const double need = per_node * nodes;
  const double have = machine_memory_bytes();
  if (!(ny >= 1) || ny > INT_MAX || !(need <= have)) {
    // An elongated domain is most likely a mistyped height; otherwise the resolution is too fine.
    const std::string key = ny > 100 * nx ? "domain.height" : "domain.cells_across_width";
    throw InputError(key, "the lattice " + fmt_g(nx) + " x " + fmt_g(ny) + (nz > 1 ? " x " + fmt_g(nz) : "") + " (" + fmt_g(nodes) +
                              " nodes) needs about " + fmt_g(need / 1e9) + " GB of memory, more than the " +
                              fmt_g(have / 1e9) + " GB of this machine (allowed: at most " +
                              fmt_g(std::floor(have / per_node)) + " nodes)");
  }
  if (!(steps <= max_steps))
    throw InputError("run.end_time", "is " + fmt_g(c.run.end_time) + ", " + fmt_g(steps) +
                                         " lattice steps of dt = " + fmt_g(u.dt()) + "; allowed at most " +
                                         fmt_g(max_steps) + " steps (end_time <= " + fmt_g(max_steps * u.dt()) +
                                         "; or raise fluid.tau or coarsen the grid for a longer dt)");
  if (!(steps * nodes <= max_node_updates))
    throw InputError("run.end_time", "is " + fmt_g(c.run.end_time) + ", " + fmt_g(steps) + " steps of " +
                                         fmt_g(nodes) + " nodes = " + fmt_g(steps * nodes) +
                                         " node updates; allowed at most " + fmt_g(max_node_updates) +
                                         " (end_time <= " + fmt_g(max_node_updates / nodes * u.dt()) + ")");
  if (c.run.output_interval > 0) {
    const double every = std::max(1.0, std::round(c.run.output_interval / u.dt()));
    const double rows = steps / every;
    if (!(rows <= max_rows))
      throw InputError("run.output_interval", "is " + fmt_g(c.run.output_interval) + ", giving " +
                                                  fmt_g(rows) + " rows of output; allowed at most " +
                                                  fmt_g(max_rows) + " (output_interval >= " +
                                                  fmt_g(c.run.end_time / max_rows) + ", or 0 for the end only)");
  }
}

double estimated_lattice_bytes(const CaseSpec& c) {
  if (c.dry()) return 0.0;
  try {
    const LatticeSize s = lattice_size(c);
    const double bytes = lattice_bytes_per_node(c) * s.nx * s.ny * s.nz;
    return std::isfinite(bytes) ? bytes : 0.0;
  } catch (const std::exception&) {
    return 0.0;
  }
}

double estimated_work(const CaseSpec& c) {
  if (c.dry()) {
    const double steps = c.run.dt && *c.run.dt > 0 ? c.run.end_time / *c.run.dt : 1e3;
    const double work = steps * static_cast<double>(std::max<std::size_t>(1, c.particles.size()));
    return std::isfinite(work) ? work : 0.0;
  }
  try {
    const LatticeSize s = lattice_size(c);
    // A D3Q19 node update costs about 19/9 of a D2Q9 one.
    const double work = s.nx * s.ny * s.nz * std::max(1.0, s.steps) * (c.domain.dimension == 3 ? 19.0 / 9.0 : 1.0);
    return std::isfinite(work) ? work : 0.0;
  } catch (const std::exception&) {
    return 0.0;
  }
}

ThreadFollower::ThreadFollower(const std::atomic<int>* share)
    : share_(share), current_(omp_get_max_threads()), max_(current_) {}

void ThreadFollower::change(int n, long step) {
  omp_set_num_threads(n);
  current_ = n;
  max_ = std::max(max_, n);
  changes_.push_back({{"step", step}, {"threads", n}});
}

std::string TimeSeries::to_csv() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.10g", row[i]);
      out << (i ? "," : "") << buf;
    }
    out << '\n';
  }
  return out.str();
}

// The kind of run the case asks for: dry DEM, the lattice alone, bodies held in a flow (the
// analyses cylinder_drag, periodic_array, circular_couette), or particles in a fluid.
// Cases that run on several processes (verification/run/block_loop.hpp): every run with a
// lattice (fluids alone, bodies held or moving, plane or box); not dry runs.
static bool runs_on_blocks(const CaseSpec& c) { return !c.dry(); }

RunOutput run_simulation(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  if (parallel::size() > 1 && !runs_on_blocks(c))
    throw InputError("run", "a dry run (no fluid) runs on one process only, not on " +
                                std::to_string(parallel::size()) + "; launch this case without mpirun");
  if (c.dry()) return run_dry(c, progress);
  if (c.domain.dimension == 3) {
    if (c.has_analysis("sphere_array")) return run_sphere_array(c, progress, checkpoints);
    if (c.has_analysis("spherical_couette")) return run_spherical_couette(c, progress, checkpoints);
    if (c.has_analysis("sphere_wall")) return run_sphere_wall(c, progress, checkpoints);
    if (c.has_analysis("settling_sphere")) return run_settling_sphere(c, progress, checkpoints);
    return run_fluid_box(c, progress, checkpoints);
  }
  if (c.particles.empty()) return run_fluid_only(c, progress, checkpoints);
  if (runs_as_obstacle(c)) return run_obstacle(c, progress, checkpoints);
  return run_coupled(c, progress, checkpoints);
}

json run_case(const CaseSpec& c, const RunOptions& opt) {
  check_run_size(c);
  if (opt.thread_share) omp_set_num_threads(std::max(1, opt.thread_share->load(std::memory_order_acquire)));
  else if (opt.threads > 0) omp_set_num_threads(opt.threads);
  ThreadFollower threads(opt.thread_share);
  Progress progress(opt.progress, c.run.end_time, c.name);
  progress.follow_threads(&threads);
  const auto start = std::chrono::steady_clock::now();
  if (opt.resume && !supports_checkpoints(c))
    throw InputError("--resume", "checkpoints are supported for every case with a fluid (particles in it or not); "
                                 "not for dry runs");
  RunOutput out = run_simulation(c, progress, {opt.out_dir / "checkpoint.bin", c.run.checkpoint_interval, opt.resume});
  // Analyses that read the whole time series once the run is over.
  if (c.has_analysis("dkt")) add_two_disk_metrics(c, out.summary.at("lattice").at("dx").get<double>(), out);
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  json& s = out.summary;
  s["case"] = c.name;
  if (!s.contains("status")) s["status"] = "ok";
  json perf = s.value("performance", json::object());
  perf["wall_seconds"] = wall;
  // The most threads the run had; a run of a pool that was handed more threads on its way says
  // at which lattice (or DEM) step it changed to how many.
  perf["threads"] = threads.max_threads();
  perf["ranks"] = parallel::size();
  if (!threads.changes().empty()) perf["thread_changes"] = threads.changes();
  // Peak resident set size of the process so far (getrusage; Linux reports kilobytes).  A
  // verify process that runs several cases reports the peak over all its runs up to this one.
  struct rusage usage {};
  if (getrusage(RUSAGE_SELF, &usage) == 0) perf["peak_rss_bytes"] = static_cast<std::int64_t>(usage.ru_maxrss) * 1024;
  if (s.contains("lattice") && s["lattice"].contains("nx")) {
    const double cells = s["lattice"]["nx"].get<double>() * s["lattice"]["ny"].get<double>() *
                         s["lattice"].value("nz", 1.0);
    perf["mlups"] = wall > 0 ? cells * s["lattice"]["steps"].get<double>() / wall / 1e6 : 0.0;
  } else {
    perf["mlups"] = nullptr;
  }
  // Wall-clock measurements of a runner (the time split of a coupled step) belong with the
  // other timings, so that everything outside "performance" repeats bit for bit.
  if (s.contains("timing")) {
    perf["timing"] = s["timing"];
    s.erase("timing");
  }
  s["performance"] = perf;

  // On several processes rank 0 alone writes (verification/run/block_loop.hpp).
  if (!parallel::is_root()) return s;
  for (const auto& [name, content] : out.files) {
    std::filesystem::create_directories((opt.out_dir / name).parent_path());
    write_file_atomic(opt.out_dir / name, content);
  }
  write_file_atomic(opt.out_dir / "timeseries.csv", out.series.to_csv());
  write_file_atomic(opt.out_dir / "summary.json", s.dump(2) + "\n");
  return s;
}

}  // namespace ibdem
