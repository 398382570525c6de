// Reading finished jobs back (ibdem collect) and running a plan on this machine (ibdem run-plan).

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/suite/plan.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/pool.hpp"
#include "verification/suite/suite.hpp"
#include "verification/suite/tune.hpp"

namespace ibdem {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The run's own message in stderr.txt, as `ibdem run` printed it: the last line that is not a
// warning, without "ibdem: " and the "error: " of a bad input.
std::string run_message(const fs::path& stderr_file) {
  std::istringstream in(read_text(stderr_file));
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("ibdem: ", 0) == 0 && line.rfind("ibdem: warning: ", 0) != 0) last = line.substr(7);
  for (const char* prefix : {"error: ", "internal error: "})
    if (last.rfind(prefix, 0) == 0) return last.substr(std::string(prefix).size());
  return last;
}

// The line `ibdem run` prints for the way a run ended (cli.cpp's main).
std::string message_line(int code, const std::string& what) {
  if (code == exit_code::bad_input) return "ibdem: error: " + what + "\n";
  if (code == exit_code::diverged || code == exit_code::interrupted) return "ibdem: " + what + "\n";
  return "ibdem: internal error: " + what + "\n";
}

double number_or_nan(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

std::string started_text(const fs::path& run) {
  try {
    const json s = read_json_file(run / "started.json");
    char buf[64];
    const std::time_t t = static_cast<std::time_t>(number_or_nan(s, "start"));
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
    return std::string("started ") + buf + " on " + s.value("node", "?") +
           (s.value("job_id", "").empty() ? "" : " (job " + s.value("job_id", "") + ")");
  } catch (const std::exception&) {
    return "started";
  }
}

JobOutcome outcome_of_exit(const fs::path& run, JobOutcome o) {
  if (o.exit_code != 0) {
    o.message = run_message(run / "stderr.txt");
    if (o.exit_code == exit_code::bad_input || o.exit_code == exit_code::diverged) {
      o.state = JobOutcome::State::failed;
      return o;
    }
    o.message = "failed (exit " + std::to_string(o.exit_code) + ")" + (o.message.empty() ? "" : ": " + o.message);
    return o;
  }
  try {
    o.summary = read_json_file(run / "out" / "summary.json");
  } catch (const std::exception& e) {
    o.message = std::string("corrupt: exit 0 but out/summary.json is unreadable (") + e.what() + ")";
    return o;
  }
  std::error_code ec;
  if (!o.summary.is_object() || !o.summary.contains("status"))
    o.message = "corrupt: out/summary.json is no summary";
  else if (!fs::exists(run / "out" / "timeseries.csv", ec))
    o.message = "corrupt: out/timeseries.csv is missing";
  else
    o.state = JobOutcome::State::ok;
  return o;
}

}  // namespace

JobOutcome job_outcome(const fs::path& dir, const json& job) {
  const fs::path run = dir / "runs" / std::to_string(job.at("index").get<std::size_t>());
  JobOutcome o;
  std::error_code ec;
  if (!fs::exists(run / "status.json", ec)) {
    o.message = fs::exists(run / "started.json", ec)
                    ? "unfinished: " + started_text(run) +
                          ", no exit recorded (cancelled, killed, out of time, or still running)"
                    : "not started";
    return o;
  }
  json status;
  try {
    status = read_json_file(run / "status.json");
  } catch (const std::exception& e) {
    o.message = std::string("corrupt: status.json is unreadable (") + e.what() + ")";
    return o;
  }
  if (!status.is_object() || !status.contains("exit_code") || !status["exit_code"].is_number_integer()) {
    o.message = "corrupt: status.json has no exit_code";
    return o;
  }
  o.exit_code = status["exit_code"].get<int>();
  o.start = number_or_nan(status, "start");
  o.end = number_or_nan(status, "end");
  return outcome_of_exit(run, o);
}

namespace {

double epoch_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? buf : "localhost";
}

// One job of run-plan, recording what the batch script records.
int run_job_here(const fs::path& run, const std::atomic<int>& share, bool progress) {
  std::error_code ec;
  fs::remove(run / "status.json", ec);
  fs::remove(run / "out" / "summary.json", ec);
  const double start = epoch_seconds();
  write_file_atomic(run / "started.json", json({{"start", start}, {"node", host_name()}}).dump() + "\n");
  int code = exit_code::ok;
  std::string line;
  try {
    std::vector<std::string> warnings;
    const CaseSpec c = load_case((run / "case.json").string(), {}, &warnings);
    for (const auto& w : warnings) line += "ibdem: warning: " + w + "\n";
    RunOptions ro{run / "out", 0, progress};
    ro.thread_share = &share;
    run_case(c, ro);
  } catch (const InputError& e) {
    code = exit_code::bad_input, line += message_line(code, e.what());
  } catch (const Divergence& e) {
    code = exit_code::diverged, line += message_line(code, e.what());
  } catch (const Interrupted& e) {
    code = exit_code::interrupted, line += message_line(code, e.what());
  } catch (const std::exception& e) {
    code = 70, line += message_line(code, e.what());
  }
  write_file_atomic(run / "stderr.txt", line);
  const json status = {{"exit_code", code}, {"start", start}, {"end", epoch_seconds()}, {"node", host_name()},
                       {"runner", "run-plan"}};
  write_file_atomic(run / "status.json", status.dump() + "\n");
  return code;
}

}  // namespace

int run_plan_locally(const fs::path& dir, int jobs, int threads, bool progress) {
  const json plan = read_plan(dir);
  for (const auto& job : plan["jobs"]) check_job_case(dir, job);
  const std::size_t n = plan["jobs"].size();
  std::vector<double> work;
  for (const auto& job : plan["jobs"]) work.push_back(job.value("node_updates", 0.0));
  const int total = threads > 0 ? threads : omp_get_num_procs();
  const int workers = pool_workers(jobs, total, n);
  std::mutex log;
  int failed = 0;
  run_pool(pool_order(work, workers), workers, total, [&](std::size_t k, const std::atomic<int>& share) {
    const json& job = plan["jobs"][k];
    const int code = run_job_here(dir / "runs" / std::to_string(k), share, progress && workers == 1);
    std::lock_guard<std::mutex> lock(log);
    failed += code != 0;
    std::cerr << "ibdem run-plan: task " << k << " (" << job["benchmark"].get<std::string>() << " ["
              << job["run"].get<std::string>() << "]) " << (code == 0 ? "done" : "exit " + std::to_string(code))
              << "\n";
  });
  if (const int sig = stop_signal()) throw Interrupted(sig);
  std::cerr << "ibdem run-plan: " << n - failed << " of " << n << " job(s) succeeded; collect with: ibdem collect "
            << dir.string() << "\n";
  return failed ? exit_code::check_failed : exit_code::ok;
}

namespace {

// Every job's outcome, and the jobs without a result named on stderr and in resubmit.sbatch.
struct Collected {
  json plan;
  std::vector<JobOutcome> outcomes;  // by job index
  std::vector<std::size_t> problems;  // jobs that are not ok
  std::size_t missing = 0;            // of those, the ones with no result at all
  double span = 0.0;                  // the first start to the last end of the finished jobs
};

std::string job_text(const json& job) {
  return "task " + std::to_string(job["index"].get<std::size_t>()) + " (" + job["benchmark"].get<std::string>() +
         " [" + job["run"].get<std::string>() + "])";
}

Collected read_outcomes(const fs::path& dir) {
  Collected c;
  c.plan = read_plan(dir);
  for (const auto& job : c.plan["jobs"]) check_job_case(dir, job);
  double first = INFINITY, last = -INFINITY;
  std::string array;
  for (const auto& job : c.plan["jobs"]) {
    JobOutcome o = job_outcome(dir, job);
    if (o.state != JobOutcome::State::ok) {
      const std::string why = o.state == JobOutcome::State::failed
                                  ? "failed (exit " + std::to_string(o.exit_code) + "): " + o.message
                                  : o.message;
      std::cerr << "ibdem collect: " << job_text(job) << ": " << why << "\n";
      c.problems.push_back(job["index"].get<std::size_t>());
      c.missing += o.state == JobOutcome::State::missing;
      array += (array.empty() ? "" : ",") + std::to_string(c.problems.back());
    }
    if (o.state != JobOutcome::State::missing && std::isfinite(o.start) && std::isfinite(o.end))
      first = std::min(first, o.start), last = std::max(last, o.end);
    c.outcomes.push_back(std::move(o));
  }
  c.span = last > first ? last - first : 0.0;
  std::error_code ec;
  if (c.problems.empty()) fs::remove(dir / "resubmit.sbatch", ec);
  else write_file_atomic(dir / "resubmit.sbatch", sbatch_script(c.plan, array));
  return c;
}

// A finished job's outputs where the local command would have written them (through a
// temporary directory, so that a reader sees the old outputs or the new ones).
void place_outputs(const fs::path& from, const fs::path& to) {
  const fs::path tmp = to.parent_path() / ("." + to.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(to.parent_path());
  fs::copy(from, tmp, fs::copy_options::recursive);
  fs::remove_all(to);
  fs::rename(tmp, to);
}

fs::path job_dir(const fs::path& dir, std::size_t k) { return dir / "runs" / std::to_string(k); }

// The job of a benchmark's run, checked against the run as the benchmarks expand it today.
std::size_t job_of(const Collected& c, const SuiteRuns::Entry& e) {
  for (const auto& job : c.plan["jobs"])
    if (job["benchmark"] == e.benchmark && job["run"] == e.run->label) {
      if (job["case_hash"] != case_hash(e.run->case_doc))
        throw InputError("plan.json", "benchmark " + e.benchmark + ", run " + e.run->label +
                                          ": the benchmarks now expand it to another case than the one planned "
                                          "(benchmark, case or reference files changed since); write a new plan");
      return job["index"].get<std::size_t>();
    }
  throw InputError("plan.json", "benchmark " + e.benchmark + ", run " + e.run->label +
                                    " is not in the plan (the benchmarks changed since it was written); write a new plan");
}

int collect_verify(const CollectOptions& opt, const Collected& c, const fs::path& out) {
  const json& cmd = c.plan["command"];
  SuiteOptions so;
  so.source_dir = opt.source_dir;
  so.out_dir = out;
  so.label = cmd.at("label");
  so.only = cmd.value("only", std::vector<std::string>{});
  so.baseline = opt.baseline;
  SuiteRuns suite(so);
  std::size_t matched = 0;
  for (const SuiteRuns::Entry& e : suite.entries()) {
    if (!e.spec) continue;  // refused while expanding: its error is already set, as in verify
    const std::size_t k = job_of(c, e);
    const JobOutcome& o = c.outcomes[k];
    ++matched;
    if (o.state == JobOutcome::State::ok) {
      place_outputs(job_dir(opt.plan_dir, k) / "out", e.run->dir);
      e.run->summary = o.summary;
    } else if (o.state == JobOutcome::State::failed) {
      e.run->error = o.exit_code == exit_code::bad_input ? "bad input: " + o.message : o.message;
    } else {
      e.run->error = "MISSING: " + o.message;
    }
  }
  if (matched != c.plan["jobs"].size())
    throw InputError("plan.json", "lists runs the benchmarks no longer have (they changed since); write a new plan");
  const json results = suite.finish(c.span);
  if (results["meta"]["commit"] != c.plan["ibdem"]["commit"])
    std::cerr << "ibdem collect: warning: the plan was written at commit " << c.plan["ibdem"]["commit"].get<std::string>()
              << ", this ibdem is at " << results["meta"]["commit"].get<std::string>() << "\n";
  std::cerr << "ibdem collect: " << results["benchmarks"].size() << " benchmark(s), checks: "
            << verdict_counts_text(total_verdict_counts(results)) << "; report " << (out / "VALIDATION.md").string()
            << "\n";
  return results["passed"].get<bool>() && c.problems.empty() ? exit_code::ok : exit_code::check_failed;
}

int collect_tune(const CollectOptions& opt, const Collected& c, const fs::path& out) {
  const json& cmd = c.plan["command"];
  TuneOptions t;
  t.case_file = cmd.at("case_file").get<std::string>();
  t.overrides = cmd.value("overrides", std::vector<std::string>{});
  t.param = cmd.at("param");
  t.values = cmd.at("values").get<std::vector<double>>();
  t.reference_value = cmd.at("reference").get<double>();
  t.prefer_largest = cmd.at("prefer") == "largest";
  for (const auto& m : cmd.at("metrics")) t.metrics.push_back(parse_tune_metric(m.at("name"), m.at("tolerance")));
  t.out_dir = out;
  t.source_dir = opt.source_dir;
  const std::size_t n = t.values.size();
  TuneRuns runs{std::vector<json>(n), std::vector<std::string>(n), std::vector<std::string>(n)};
  for (const auto& job : c.plan["jobs"]) {
    const std::size_t k = job["index"], i = job.at("value_index");
    const JobOutcome& o = c.outcomes[k];
    if (o.state == JobOutcome::State::ok) {
      const fs::path dest = out / "runs" / tune_run_label(t, i);
      place_outputs(job_dir(opt.plan_dir, k) / "out", dest);
      runs.summaries[i] = o.summary;
      runs.series[i] = read_series(dest);
    } else {
      runs.errors[i] = (o.state == JobOutcome::State::failed ? "" : "MISSING: ") + o.message;
    }
  }
  const int cpus = c.plan["slurm"]["cpus_per_task"];
  const json perf = {{"tasks", n}, {"cpus_per_task", cpus}, {"span_seconds", c.span}, {"plan", opt.plan_dir.string()}};
  const int code = write_tune(t, runs, perf,
                              std::to_string(n) + " run(s) as the tasks of the plan " + opt.plan_dir.string() + ", " +
                                  std::to_string(cpus) + " CPU(s) each; " + std::to_string(c.span) +
                                  " s from the first task's start to the last one's end.");
  return c.problems.empty() ? code : exit_code::check_failed;
}

}  // namespace

int collect_plan(const CollectOptions& opt) {
  // Refused before anything is read or written: a tune has no results.json to compare.
  if (!opt.baseline.doc.is_null() && read_plan(opt.plan_dir)["command"].value("command", "") == "tune")
    throw InputError("--baseline", "applies to a verify plan; " + opt.plan_dir.string() + " is a tune plan");
  const Collected c = read_outcomes(opt.plan_dir);
  const fs::path out = opt.out_dir.empty() ? opt.plan_dir / "report" : opt.out_dir;
  if (c.missing > 0 && !opt.partial) {
    std::cerr << "ibdem collect: no report: " << c.missing << " of " << c.plan["jobs"].size()
              << " job(s) have no result; run them again with: sbatch " << (opt.plan_dir / "resubmit.sbatch").string()
              << " (or write a report without them: --partial)\n";
    return exit_code::check_failed;
  }
  if (!c.problems.empty())
    std::cerr << "ibdem collect: " << c.problems.size() << " job(s) to run again: sbatch "
              << (opt.plan_dir / "resubmit.sbatch").string() << "\n";
  const std::string command = c.plan["command"].at("command");
  return command == "tune" ? collect_tune(opt, c, out) : collect_verify(opt, c, out);
}

}  // namespace ibdem
