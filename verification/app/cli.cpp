#include "verification/app/cli.hpp"
#include "verification/run/ib_calibration.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <string>
#include <vector>

#include "solver/parallel/communicator.hpp"
#include "verification/run/case.hpp"
#include "verification/run/case_schema.hpp"
#include "verification/run/errors.hpp"
#include "verification/suite/plan.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/baseline.hpp"
#include "verification/suite/suite.hpp"
#include "verification/suite/tune.hpp"

namespace ibdem::cli {

namespace fs = std::filesystem;

namespace {

const char* kUsage =
    "usage:\n"
    "  ibdem run CASE.json [--out DIR] [--set KEY=VALUE]... [--threads N] [--quiet] [--resume]\n"
    "  ibdem verify [--label LABEL] [--only ID|NAME]... [--out DIR] [--threads N] [--jobs N] [--quiet]\n"
    "               [--baseline RESULTS.json [--moved X]]\n"
    "  ibdem verify --list [--only ID|NAME]...\n"
    "  ibdem tune CASE.json --param KEY --values V1,V2,... [--metric NAME[:TOL]]... [--out DIR]\n"
    "             [--reference V] [--tolerance TOL] [--prefer largest|smallest] [--jobs N]\n"
    "             [--set KEY=VALUE]... [--threads N] [--quiet]\n"
    "  ibdem verify|tune ... --plan DIR [--partition P] [--account A] [--time-factor F]\n"
    "             [--max-parallel N] [--cpus-per-task N] [--sbatch OPTION]...\n"
    "  ibdem collect DIR [--out REPORTDIR] [--partial] [--baseline RESULTS.json [--moved X]]\n"
    "  ibdem compare BASELINE.json RESULTS.json [--moved X]\n"
    "  ibdem run-plan DIR [--jobs N] [--threads N] [--quiet]\n"
    "  ibdem schema\n"
    "  ibdem --help | --version\n"
    "\n"
    "run     simulate one case; writes DIR/summary.json and DIR/timeseries.csv\n"
    "        (default DIR: results/<case name>)\n"
    "verify  run the benchmark suite (label verification by default, or acceptance), compare every\n"
    "        metric with its reference, write DIR/results.json and DIR/VALIDATION.md (default DIR:\n"
    "        results/verify-LABEL); exit 0 only if every check passed. --only selects benchmarks\n"
    "        by id (B1, d1: any case) or name; --list prints each benchmark's id, name, and per label\n"
    "        its runs and estimated node updates, one line each, and runs nothing\n"
    "tune    run CASE once per value of KEY and report how the metrics move away from the\n"
    "        reference run (default: the first value); writes DIR/TUNE.md, DIR/tune.json and\n"
    "        figures (default DIR: results/tune-<case name>); recommends the largest (or smallest)\n"
    "        value within tolerance; exit 1 if no value other than the reference meets it.\n"
    "        NAME is a dotted path into summary.json (particles.0.terminal_velocity) or\n"
    "        series:COLUMN of timeseries.csv (series:x_1); TOL relative (default --tolerance 0.01)\n"
    "--plan DIR  (verify, tune) run nothing: write one job per run (DIR/runs/K/case.json, the case\n"
    "        after every override), the manifest DIR/plan.json with each job's estimated node\n"
    "        updates and memory, and DIR/submit.sbatch, a Slurm job array of one task per job\n"
    "        (submit: sbatch DIR/submit.sbatch). --time-factor F: --time is F times the longest\n"
    "        job's estimate (default 3); --max-parallel N: at most N tasks at once (the array's\n"
    "        %N); --cpus-per-task N (default 1); --sbatch OPTION: one more #SBATCH line\n"
    "collect read the finished jobs of a plan and write what the local verify or tune writes, into\n"
    "        REPORTDIR (default DIR/report); name every job without a result and write\n"
    "        DIR/resubmit.sbatch for exactly those; exit 1 then, and no report unless --partial\n"
    "        (the report then marks them MISSING); a job whose case.json was edited is refused\n"
    "run-plan  run the jobs of a plan on this machine with the local pool, instead of Slurm\n"
    "compare what changed from BASELINE.json to RESULTS.json (results.json of verify or collect):\n"
    "        the verdicts that changed, worst first; the values that moved (each run's summary\n"
    "        metrics, runs matched by benchmark and label, and each check's value; timings never);\n"
    "        the benchmarks, runs, checks and metrics added or removed. Prints it as Markdown;\n"
    "        exit 1 if a verdict got worse (PASS -> XFAIL, XPASS or FAIL, ...), else 0\n"
    "schema  print the JSON Schema of the case format (verification/cases/case.schema.json)\n"
    "\n"
    "--set KEY=VALUE   override one value of the case; KEY is a dotted path (particles.0.density),\n"
    "                  VALUE is JSON; any key of the case format, in the file or not (ib.retraction=0.3\n"
    "                  on a case without \"ib\" adds the block); particles must exist; a KEY outside\n"
    "                  the format is an error (the closest key is suggested)\n"
    "--threads N       OpenMP threads in all (default: all cores)\n"
    "--jobs N          runs at once (verify: the runs of every selected benchmark from one queue,\n"
    "                  longest first; tune: the values; run-plan: the jobs), at most --threads of\n"
    "                  them, sharing --threads; once the queue is empty the threads of an idle job\n"
    "                  go to the runs still going (default: one per thread)\n"
    "--quiet           no progress bar (verify: nor the line per finished run)\n"
    "--baseline RESULTS.json  (verify, collect) the same comparison as ibdem compare, from\n"
    "                  RESULTS.json to this report, as the section \"Changes since the baseline\" at\n"
    "                  the top of VALIDATION.md, and meta.baseline (path, commit, label, counts) in\n"
    "                  results.json; the exit code is still the checks'\n"
    "--moved X         a value moved if |now - baseline| > X |baseline| (default 1e-9)\n"
    "--resume          (run) continue from DIR/checkpoint.bin, written every run.checkpoint_interval\n"
    "                  of simulated time (case key, 0 or absent: no checkpoints) and when SIGINT or\n"
    "                  SIGTERM stops the run; give the same CASE and --set overrides (another case is\n"
    "                  refused, exit 2); the outputs equal those of a run straight through (cases\n"
    "                  with a fluid only, not dry runs)\n"
    "\n"
    "exit codes: 0 success, 1 a check failed (collect: or a job has no result; compare: a verdict\n"
    "            got worse), 2 bad input,\n"
    "            3 the run diverged, 4 interrupted (SIGINT or SIGTERM; a second signal kills at\n"
    "            once; no summary is written), 5 a rank of a run on several processes ended (killed,\n"
    "            crashed): the rank and step in one line, no summary, the last checkpoint intact\n"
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
  bool partial = false;
  bool list = false;  // verify --list
  std::string baseline;          // --baseline RESULTS.json
  double moved = default_moved_threshold;
  std::string plan;              // --plan DIR
  SlurmOptions slurm;
  std::vector<std::string> plan_flags;  // the options of --plan given, to refuse them elsewhere
  std::vector<std::string> given;       // every option given, in order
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

double parse_factor(const char* flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x > 0.0) || !std::isfinite(x) || x > 1000.0)
    throw InputError(flag, "is \"" + v + "\", allowed a number in (0, 1000]");
  return x;
}

// The options of --plan; true if `s` was one.
template <class Value>
bool parse_plan_option(Args& a, const std::string& s, Value&& value) {
  if (s == "--partition") a.slurm.partition = value("--partition");
  else if (s == "--account") a.slurm.account = value("--account");
  else if (s == "--time-factor") a.slurm.time_factor = parse_factor("--time-factor", value("--time-factor"));
  else if (s == "--max-parallel") a.slurm.max_parallel = parse_count("--max-parallel", value("--max-parallel"), 100000);
  else if (s == "--cpus-per-task") a.slurm.cpus_per_task = parse_count("--cpus-per-task", value("--cpus-per-task"), 1024);
  else if (s == "--sbatch") {
    a.slurm.extra.push_back(value("--sbatch"));
    check_sbatch_option(a.slurm.extra.back());
  } else return false;
  for (const std::string* v : {&a.slurm.partition, &a.slurm.account})
    if (v->find_first_of(" \t\n\r'\"") != std::string::npos)
      throw InputError(s, "is \"" + *v + "\", allowed: a name without blanks or quotes");
  return true;
}

Args parse_args(int argc, char** argv, int first) {
  Args a;
  for (int i = first; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("--", 0) == 0) a.given.push_back(s);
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
    else if (s == "--plan") a.plan = value("--plan");
    else if (s == "--partial") a.partial = true;
    else if (s == "--list") a.list = true;
    else if (s == "--baseline") a.baseline = value("--baseline");
    else if (s == "--moved") a.moved = parse_moved_threshold(value("--moved"));
    else if (parse_plan_option(a, s, value)) a.plan_flags.push_back(s);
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
  const bool root = parallel::is_root();
  if (root)
    for (const auto& w : warnings) std::cerr << "ibdem: warning: " << w << "\n";
  const fs::path out = a.out.empty() ? fs::path("results") / c.name : fs::path(a.out);
  // A stale summary must not look like the result of this run if it fails.
  std::error_code ec;
  if (root) fs::remove(out / "summary.json", ec);
  // Temporary files of an earlier run that was killed outright (write_file_atomic's
  // ".NAME.tmp-PID") are debris, never results.
  for (fs::directory_iterator it(out, ec), end; root && !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.size() > 1 && f[0] == '.' && f.find(".tmp-") != std::string::npos && it->is_regular_file(ec))
      fs::remove(it->path(), ec);
  }
  ec.clear();
  RunOptions opt{out, a.threads, root && show_progress(a.quiet)};
  opt.resume = a.resume;
  const json s = run_case(c, opt);
  if (!a.quiet && root)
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

bool given(const Args& a, const std::string& flag) {
  return std::find(a.given.begin(), a.given.end(), flag) != a.given.end();
}

// Refuses the first of `flags` given, with `reason`.
void refuse(const Args& a, std::initializer_list<const char*> flags, const std::string& reason) {
  for (const char* f : flags)
    if (given(a, f)) throw InputError(f, reason);
}

// collect and run-plan take only their own options; any other is refused by name.
void allow_only(const Args& a, const std::string& cmd, std::initializer_list<const char*> allowed) {
  for (const auto& f : a.given)
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* x) { return f == x; })) {
      std::string list;
      for (const char* x : allowed) list += (list.empty() ? "" : ", ") + std::string(x);
      throw InputError(f, "is no option of ibdem " + cmd + (list.empty() ? " (it takes none)" : " (allowed: " + list + ")"));
    }
}

// The options that only some commands take.
void check_command_options(const Args& a, const std::string& cmd) {
  if (cmd != "verify" && cmd != "collect") refuse(a, {"--baseline"}, "is an option of ibdem verify and ibdem collect");
  if (cmd != "compare" && !given(a, "--baseline"))
    refuse(a, {"--moved"}, "is an option of --baseline (ibdem verify|collect ... --baseline RESULTS.json --moved X) "
                           "and of ibdem compare");
  const bool planning = (cmd == "verify" || cmd == "tune") && given(a, "--plan");
  if (!planning && !a.plan_flags.empty())
    throw InputError(a.plan_flags.front(), "is an option of --plan (ibdem verify|tune ... --plan DIR)");
  if (cmd != "verify" && cmd != "tune") refuse(a, {"--plan"}, "is an option of ibdem verify and ibdem tune");
  if (cmd != "collect") refuse(a, {"--partial"}, "is an option of ibdem collect");
  if (cmd != "run") refuse(a, {"--resume"}, "is an option of ibdem run only");
  if (cmd != "verify") refuse(a, {"--list"}, "is an option of ibdem verify only");
  if (cmd == "verify" && a.list)
    refuse(a, {"--plan", "--out", "--jobs", "--threads", "--label", "--baseline"}, "has no effect with --list (it runs nothing "
                                                                     "and lists every label)");
  if (planning) {
    refuse(a, {"--jobs", "--threads"},
           "has no effect with --plan (each run is one job of the array: --cpus-per-task, --max-parallel)");
    refuse(a, {"--out"}, "has no effect with --plan (the report is written by ibdem collect DIR --out REPORTDIR)");
    refuse(a, {"--baseline"}, "has no effect with --plan (give it to ibdem collect DIR --baseline RESULTS.json)");
  }
  if (cmd == "collect") allow_only(a, cmd, {"--out", "--partial", "--baseline", "--moved"});
  if (cmd == "compare") allow_only(a, cmd, {"--moved"});
  if (cmd == "run-plan") allow_only(a, cmd, {"--jobs", "--threads", "--quiet"});
  if (cmd == "schema") allow_only(a, cmd, {});
}

void report_plan(const char* cmd, const json& plan) {
  const std::string dir = plan["directory"];
  const json& s = plan["slurm"];
  std::cerr << "ibdem " << cmd << ": planned " << plan["jobs"].size() << " job(s) in " << dir << " (sbatch --array="
            << s["array"].get<std::string>() << " --time=" << s["time_minutes"] << " --mem=" << s["mem_mb"] << "M"
            << "); submit with: sbatch " << dir << "/submit.sbatch; then: ibdem collect " << dir << "\n";
}

int plan_verify(const Args& a, const SuiteOptions& opt) {
  SuiteRuns suite(opt);
  std::vector<PlanJob> jobs;
  json not_run = json::array();
  for (const SuiteRuns::Entry& e : suite.entries()) {
    if (e.spec) jobs.push_back(plan_job(e.benchmark, e.run->label, e.run->case_doc, *e.spec));
    else not_run.push_back({{"benchmark", e.benchmark}, {"run", e.run->label}, {"error", e.run->error}});
  }
  const json command = {{"command", "verify"}, {"label", opt.label}, {"only", opt.only}};
  report_plan("verify", write_plan(a.plan, command, std::move(jobs), a.slurm, not_run));
  return exit_code::ok;
}

std::string work_text(double work) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", work);
  return buf;
}

// verify --list: one line a benchmark, the columns padded to their widest entry.
int list_verify(const SuiteOptions& opt) {
  std::vector<std::vector<std::string>> rows = {{"ID", "NAME", "LABEL: RUNS, ESTIMATED NODE UPDATES"}};
  for (const auto& b : list_benchmarks(opt)) {
    std::vector<std::string> row = {b.id.empty() ? "-" : b.id, b.name};
    for (const auto& l : b.labels)
      row.push_back(l.label + ": " + std::to_string(l.runs) + (l.runs == 1 ? " run, " : " runs, ") + work_text(l.work) +
                    (l.refused ? " (" + std::to_string(l.refused) + " refused)" : ""));
    rows.push_back(row);
  }
  std::vector<std::size_t> width;
  for (const auto& r : rows)
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (width.size() <= i) width.push_back(0);
      if (&r != &rows.front() || i + 1 < r.size()) width[i] = std::max(width[i], r[i].size());
    }
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t i = 0; i < r.size(); ++i)
      line += i + 1 < r.size() ? r[i] + std::string(width[i] - r[i].size() + 2, ' ') : r[i];
    std::cout << line << "\n";
  }
  return exit_code::ok;
}

// --baseline and --moved, the baseline read (InputError naming the file if it is refused).
BaselineOptions baseline_options(const Args& a) {
  BaselineOptions b;
  if (a.baseline.empty()) return b;
  b.path = a.baseline;
  b.doc = read_results_file(b.path);
  b.moved = a.moved;
  return b;
}

int cmd_verify(const Args& a) {
  if (!a.positional.empty()) throw InputError(a.positional[0], "verify takes no positional argument");
  if (a.list) {
    SuiteOptions opt;
    opt.source_dir = source_dir();
    opt.only = a.only;
    return list_verify(opt);
  }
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
  if (!a.plan.empty()) return plan_verify(a, opt);
  opt.baseline = baseline_options(a);  // before anything runs: a bad baseline is refused at once
  const json results = run_suite(opt);
  std::cerr << "ibdem verify: " << results["benchmarks"].size() << " benchmark(s), checks: "
            << verdict_counts_text(total_verdict_counts(results)) << "; report "
            << (opt.out_dir / "VALIDATION.md").string() << "\n";
  return results["passed"].get<bool>() ? exit_code::ok : exit_code::check_failed;
}

TuneOptions tune_options(const Args& a) {
  if (a.positional.size() != 1) throw InputError("tune", "needs exactly one CASE.json");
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
  opt.source_dir = source_dir();
  opt.threads = a.threads;
  opt.jobs = jobs_or_default(a);
  opt.progress = show_progress(a.quiet);
  return opt;
}

int plan_tune(const Args& a, const TuneOptions& opt) {
  const std::vector<CaseSpec> cases = tune_cases(opt);
  std::vector<PlanJob> jobs;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    jobs.push_back(plan_job(cases[i].name, tune_run_label(opt, i), cases[i].raw, cases[i]));
    jobs.back().extra = {{"value", opt.values[i]}, {"value_index", i}};
  }
  json metrics = json::array();
  for (const auto& m : opt.metrics) metrics.push_back({{"name", m.name}, {"tolerance", m.tolerance}});
  const json command = {{"command", "tune"},        {"case_file", opt.case_file.string()},
                        {"overrides", opt.overrides}, {"param", opt.param},
                        {"values", opt.values},     {"reference", opt.reference_value},
                        {"prefer", opt.prefer_largest ? "largest" : "smallest"}, {"metrics", metrics}};
  report_plan("tune", write_plan(a.plan, command, std::move(jobs), a.slurm, json::array()));
  return exit_code::ok;
}

int cmd_tune(const Args& a) {
  TuneOptions opt = tune_options(a);
  if (!a.plan.empty()) return plan_tune(a, opt);
  const CaseSpec probe = load_case(opt.case_file.string(), a.sets);
  opt.out_dir = a.out.empty() ? fs::path("results") / ("tune-" + probe.name) : fs::path(a.out);
  return run_tune(opt);
}

int cmd_collect(const Args& a) {
  if (a.positional.size() != 1) throw InputError("collect", "needs exactly one plan directory");
  CollectOptions opt;
  opt.plan_dir = a.positional[0];
  opt.out_dir = a.out;
  opt.source_dir = source_dir();
  opt.partial = a.partial;
  opt.baseline = baseline_options(a);
  return collect_plan(opt);
}

int cmd_compare(const Args& a) {
  if (a.positional.size() != 2)
    throw InputError("compare", "needs exactly two results files (BASELINE.json RESULTS.json)");
  const json baseline = read_results_file(a.positional[0]);
  const json current = read_results_file(a.positional[1]);
  const BaselineComparison c = compare_results(baseline, current, a.moved);
  std::cout << comparison_markdown(c, baseline_origin(a.positional[0], baseline));
  return c.worsened() ? exit_code::check_failed : exit_code::ok;
}

int cmd_schema(const Args& a) {
  if (!a.positional.empty()) throw InputError(a.positional[0], "schema takes no argument");
  std::cout << case_schema_text();
  return exit_code::ok;
}

int cmd_run_plan(const Args& a) {
  if (a.positional.size() != 1) throw InputError("run-plan", "needs exactly one plan directory");
  if (a.threads > 0) omp_set_num_threads(a.threads);
  return run_plan_locally(a.positional[0], jobs_or_default(a), a.threads, show_progress(a.quiet));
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
  // Under mpirun or srun every rank runs main(); MPI runs for the life of the session.
  parallel::Session mpi(argc, argv);
  // Every rank's process and host, so that the ranks left can name one that is lost (runner.cpp).
  if (parallel::size() > 1) parallel::learn_peers();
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
    const std::vector<std::pair<std::string, int (*)(const Args&)>> commands = {
        {"run", cmd_run}, {"verify", cmd_verify}, {"tune", cmd_tune}, {"collect", cmd_collect}, {"run-plan", cmd_run_plan},
        {"schema", cmd_schema}, {"compare", cmd_compare}};
    if (parallel::size() > 1 && cmd != "run")
      throw InputError(cmd, "runs on one process (only ibdem run runs on several; launch this without mpirun)");
    for (const auto& [name, fn] : commands)
      if (cmd == name) {
        const Args a = parse_args(argc, argv, 2);
        check_command_options(a, cmd);
        return fn(a);
      }
    throw InputError(cmd, "unknown command (allowed: run, verify, tune, collect, run-plan, compare, schema, --help, --version)");
  } catch (const RankStopped& e) {
    return e.code();
  } catch (const InputError& e) {
    if (!parallel::is_root()) return exit_code::bad_input;  // every rank finds it; rank 0 says it
    std::cerr << "ibdem: error: " << one_line(e.what()) << "\n";
    return exit_code::bad_input;
  } catch (const Divergence& e) {
    // The bodies are the same on every rank: each finds it, rank 0 says it.
    if (parallel::is_root()) std::cerr << "ibdem: " << one_line(e.what()) << "\n";
    return exit_code::diverged;
  } catch (const Interrupted& e) {
    std::cerr << "ibdem: " << one_line(e.what()) << "\n";
    return exit_code::interrupted;
  } catch (const std::exception& e) {
    // On several processes any rank may fail alone: it says which.
    const std::string who = parallel::size() > 1 ? "rank " + std::to_string(parallel::rank()) + ": " : "";
    std::cerr << "ibdem: " << who << "internal error: " << one_line(e.what()) << "\n";
    return 70;
  }
}

}  // namespace ibdem::cli
