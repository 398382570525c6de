#include "verification/cli.hpp"
#include "verification/ib_calibration.hpp"

#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "verification/case.hpp"
#include "verification/errors.hpp"
#include "verification/runner.hpp"
#include "verification/suite.hpp"
#include "verification/tune.hpp"

namespace ibdem::cli {

namespace fs = std::filesystem;

namespace {

const char* kUsage =
    "usage:\n"
    "  ibdem run CASE.json [--out DIR] [--set KEY=VALUE]... [--threads N] [--quiet] [--resume]\n"
    "  ibdem verify [--label LABEL] [--only NAME]... [--out DIR] [--threads N] [--jobs N] [--quiet]\n"
    "  ibdem tune CASE.json --param KEY --values V1,V2,... [--metric NAME[:TOL]]... [--out DIR]\n"
    "             [--reference V] [--tolerance TOL] [--prefer largest|smallest] [--jobs N]\n"
    "             [--set KEY=VALUE]... [--threads N] [--quiet]\n"
    "  ibdem --help | --version\n"
    "\n"
    "run     simulate one case; writes DIR/summary.json and DIR/timeseries.csv\n"
    "        (default DIR: results/<case name>)\n"
    "verify  run the benchmark suite (label verification by default, or acceptance), compare every\n"
    "        metric with its reference, write DIR/results.json and DIR/VALIDATION.md (default DIR:\n"
    "        results/verify-LABEL); exit 0 only if every check passed\n"
    "tune    run CASE once per value of KEY and report how the metrics move away from the\n"
    "        reference run (default: the first value); writes DIR/TUNE.md, DIR/tune.json and\n"
    "        figures (default DIR: results/tune-<case name>); recommends the largest (or smallest)\n"
    "        value within tolerance; exit 1 if no value other than the reference meets it.\n"
    "        NAME is a dotted path into summary.json (particles.0.terminal_velocity) or\n"
    "        series:COLUMN of timeseries.csv (series:x_1); TOL relative (default --tolerance 0.01)\n"
    "\n"
    "--set KEY=VALUE   override one value of the case; KEY is a dotted path (particles.0.density),\n"
    "                  VALUE is JSON; an unknown KEY is an error\n"
    "--threads N       OpenMP threads in all (default: all cores)\n"
    "--jobs N          runs at once (verify: the runs of every selected benchmark from one queue,\n"
    "                  longest first; tune: the values), at most --threads of them, sharing\n"
    "                  --threads; once the queue is empty the threads of an idle job go to the\n"
    "                  runs still going (default: one per thread)\n"
    "--quiet           no progress bar (verify: nor the line per finished run)\n"
    "--resume          (run) continue from DIR/checkpoint.bin, written every run.checkpoint_interval\n"
    "                  of simulated time (case key, 0 or absent: no checkpoints) and when SIGINT or\n"
    "                  SIGTERM stops the run; give the same CASE and --set overrides (another case is\n"
    "                  refused, exit 2); the outputs equal those of a run straight through (cases\n"
    "                  with particles in a fluid only)\n"
    "\n"
    "exit codes: 0 success, 1 a check failed, 2 bad input, 3 the run diverged, 4 interrupted\n"
    "            (SIGINT or SIGTERM; a second signal kills at once; no summary is written)\n"
    "environment: IBDEM_SOURCE_DIR (cases, benchmarks, reference data; default: the source tree of\n"
    "             this build), IBDEM_PYTHON (interpreter with matplotlib for report figures)\n";

struct Args {
  std::vector<std::string> positional;
  std::vector<std::string> sets;
  std::vector<std::string> only;
  std::vector<std::string> metrics;
  std::string out, label = "verification", param, values, reference, prefer = "largest";
  double tolerance = 0.01;
  int threads = 0;
  int jobs = 0;  // 0: one per thread
  bool quiet = false;
  bool resume = false;
};

int parse_threads(const std::string& v) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < 1 || n > 1024)
    throw InputError("--threads", "is \"" + v + "\", allowed an integer in [1, 1024]");
  return static_cast<int>(n);
}

int parse_count(const char* flag, const std::string& v, long max) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < 1 || n > max)
    throw InputError(flag, "is \"" + v + "\", allowed an integer in [1, " + std::to_string(max) + "]");
  return static_cast<int>(n);
}

Args parse_args(int argc, char** argv, int first) {
  Args a;
  for (int i = first; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) throw InputError(flag, "needs a value");
      return argv[++i];
    };
    if (s == "--out") a.out = value("--out");
    else if (s == "--set") a.sets.push_back(value("--set"));
    else if (s == "--threads") a.threads = parse_threads(value("--threads"));
    else if (s == "--quiet") a.quiet = true;
    else if (s == "--resume") a.resume = true;
    else if (s == "--label") a.label = value("--label");
    else if (s == "--only") a.only.push_back(value("--only"));
    else if (s == "--param") a.param = value("--param");
    else if (s == "--values") a.values = value("--values");
    else if (s == "--metric") a.metrics.push_back(value("--metric"));
    else if (s == "--reference") a.reference = value("--reference");
    else if (s == "--prefer") a.prefer = value("--prefer");
    else if (s == "--jobs") a.jobs = parse_count("--jobs", value("--jobs"), 64);
    else if (s == "--tolerance") {
      const std::string v = value("--tolerance");
      char* end = nullptr;
      a.tolerance = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(a.tolerance > 0.0) || !std::isfinite(a.tolerance))
        throw InputError("--tolerance", "is \"" + v + "\", allowed a number > 0");
    }
    else if (s.rfind("--", 0) == 0) throw InputError(s, "unknown option (see ibdem --help)");
    else a.positional.push_back(s);
  }
  return a;
}

bool show_progress(bool quiet) { return !quiet && isatty(STDERR_FILENO); }

int cmd_run(const Args& a) {
  if (a.positional.size() != 1) throw InputError("run", "needs exactly one CASE.json");
  std::vector<std::string> warnings;
  const CaseSpec c = load_case(a.positional[0], a.sets, &warnings);
  for (const auto& w : warnings) std::cerr << "ibdem: warning: " << w << "\n";
  const fs::path out = a.out.empty() ? fs::path("results") / c.name : fs::path(a.out);
  // A stale summary must not look like the result of this run if it fails.
  std::error_code ec;
  fs::remove(out / "summary.json", ec);
  // Temporary files of an earlier run that was killed outright (write_file_atomic's
  // ".NAME.tmp-PID") are debris, never results.
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.size() > 1 && f[0] == '.' && f.find(".tmp-") != std::string::npos && it->is_regular_file(ec))
      fs::remove(it->path(), ec);
  }
  ec.clear();
  RunOptions opt{out, a.threads, show_progress(a.quiet)};
  opt.resume = a.resume;
  const json s = run_case(c, opt);
  if (!a.quiet)
    std::cerr << "ibdem: " << c.name << " done in " << s["performance"]["wall_seconds"].get<double>()
              << " s; wrote " << (out / "summary.json").string() << "\n";
  return exit_code::ok;
}

// --jobs, or one run per thread: the pool never runs more runs than threads, so this fills the
// machine without oversubscribing it.
int jobs_or_default(const Args& a) {
  if (a.jobs > 0) return a.jobs;
  return a.threads > 0 ? a.threads : omp_get_num_procs();
}

int cmd_verify(const Args& a) {
  if (!a.positional.empty()) throw InputError(a.positional[0], "verify takes no positional argument");
  if (a.resume) throw InputError("--resume", "is an option of ibdem run only");
  if (a.label != "verification" && a.label != "acceptance")
    throw InputError("--label", "is \"" + a.label + "\", allowed: verification, acceptance");
  SuiteOptions opt;
  opt.source_dir = source_dir();
  opt.out_dir = a.out.empty() ? fs::path("results") / ("verify-" + a.label) : fs::path(a.out);
  opt.label = a.label;
  opt.only = a.only;
  opt.threads = a.threads;
  opt.jobs = jobs_or_default(a);
  opt.progress = show_progress(a.quiet);
  opt.log_runs = !a.quiet;
  const json results = run_suite(opt);
  int pass = 0, fail = 0;
  for (const auto& b : results["benchmarks"])
    for (const auto& c : b["checks"])
      if (c["gating"].get<bool>()) (c["verdict"] == "PASS" ? pass : fail)++;
  std::cerr << "ibdem verify: " << results["benchmarks"].size() << " benchmark(s), " << pass << " check(s) passed, "
            << fail << " failed; report " << (opt.out_dir / "VALIDATION.md").string() << "\n";
  return results["passed"].get<bool>() ? exit_code::ok : exit_code::check_failed;
}

int cmd_tune(const Args& a) {
  if (a.positional.size() != 1) throw InputError("tune", "needs exactly one CASE.json");
  if (a.resume) throw InputError("--resume", "is an option of ibdem run only");
  if (a.param.empty()) throw InputError("--param", "is required: the dotted key to sweep");
  if (a.values.empty()) throw InputError("--values", "is required: a comma-separated list of numbers");
  if (a.prefer != "largest" && a.prefer != "smallest")
    throw InputError("--prefer", "is \"" + a.prefer + "\", allowed: largest, smallest");
  TuneOptions opt;
  opt.case_file = a.positional[0];
  opt.overrides = a.sets;
  opt.param = a.param;
  opt.values = parse_value_list(a.values, "--values");
  opt.reference_value = opt.values.front();
  if (!a.reference.empty()) {
    char* end = nullptr;
    opt.reference_value = std::strtod(a.reference.c_str(), &end);
    if (*end != '\0' || !std::isfinite(opt.reference_value))
      throw InputError("--reference", "is \"" + a.reference + "\", allowed one of the --values");
  }
  opt.prefer_largest = a.prefer == "largest";
  for (const auto& m : a.metrics) opt.metrics.push_back(parse_tune_metric(m, a.tolerance));
  if (opt.metrics.empty()) throw InputError("--metric", "is required: at least one summary path or series:COLUMN");
  const CaseSpec probe = load_case(opt.case_file.string(), a.sets);
  opt.out_dir = a.out.empty() ? fs::path("results") / ("tune-" + probe.name) : fs::path(a.out);
  opt.source_dir = source_dir();
  opt.threads = a.threads;
  opt.jobs = jobs_or_default(a);
  opt.progress = show_progress(a.quiet);
  return run_tune(opt);
}

// Every message is one line on stderr (a key or value from the command line may hold a newline).
std::string one_line(std::string s) {
  for (auto& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  install_stop_handlers();
  try {
    if (argc < 2) {
      std::cerr << kUsage;
      return exit_code::bad_input;
    }
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kUsage;
      return exit_code::ok;
    }
    if (cmd == "--version") {
      std::cout << "ibdem " << IBDEM_VERSION << "\n";
      return exit_code::ok;
    }
    if (cmd == "run") return cmd_run(parse_args(argc, argv, 2));
    if (cmd == "verify") return cmd_verify(parse_args(argc, argv, 2));
    if (cmd == "tune") return cmd_tune(parse_args(argc, argv, 2));
    throw InputError(cmd, "unknown command (allowed: run, verify, tune, --help, --version)");
  } catch (const InputError& e) {
    std::cerr << "ibdem: error: " << one_line(e.what()) << "\n";
    return exit_code::bad_input;
  } catch (const Divergence& e) {
    std::cerr << "ibdem: " << one_line(e.what()) << "\n";
    return exit_code::diverged;
  } catch (const Interrupted& e) {
    std::cerr << "ibdem: " << one_line(e.what()) << "\n";
    return exit_code::interrupted;
  } catch (const std::exception& e) {
    std::cerr << "ibdem: internal error: " << one_line(e.what()) << "\n";
    return 70;
  }
}

}  // namespace ibdem::cli
