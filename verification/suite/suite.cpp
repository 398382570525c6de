// The orchestration of the suite: the benchmarks loaded and expanded into runs, the runs in one
// pool, and each benchmark's results (its checks, checks/*.cpp, and figures, figures.cpp) gathered
// into results.json and VALIDATION.md.

#include "verification/suite/suite.hpp"

#include <omp.h>
#include <sys/utsname.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>

#include "verification/run/case.hpp"
#include "verification/run/case_schema.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/figures.hpp"
#include "verification/suite/pool.hpp"
#include "verification/suite/process.hpp"
#include "verification/suite/references.hpp"

namespace ibdem {

namespace fs = std::filesystem;

std::vector<json> load_benchmarks(const fs::path& source_dir) {
  std::vector<json> out;
  const fs::path dir = source_dir / "verification" / "benchmarks";
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".json") {
      out.push_back(read_json_file(entry.path()));
      validate_benchmark(out.back());
    }
  std::sort(out.begin(), out.end(), [](const json& a, const json& b) {
    return std::make_pair(a.value("order", 999), a.value("name", "")) <
           std::make_pair(b.value("order", 999), b.value("name", ""));
  });
  return out;
}

namespace {

std::string safe_label(const std::string& label) {
  std::string s;
  for (char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return s;
}

using Run = BenchmarkRun;

// Applies {"a.b": v, ...} overrides in document order.
void apply_set(json& doc, const json& set) {
  if (set.is_null()) return;
  for (const auto& [key, value] : set.items()) set_case_value(doc, key, value);
}

// One run of a variant: its label, its overrides and, where it is not the benchmark's own, the
// case file it starts from (a benchmark that compares flows, e.g. B5, names one per run).
struct RunEntry {
  std::string label;
  json set;
  std::string case_file;  // "" for the benchmark's case
};

std::vector<RunEntry> expand_runs(const json& variant) {
  std::vector<RunEntry> runs;
  if (variant.contains("runs")) {
    for (const auto& r : variant["runs"])
      runs.push_back({r.at("label").get<std::string>(), r.value("set", json::object()), r.value("case", "")});
  } else if (variant.contains("sweep")) {
    const auto& sw = variant["sweep"];
    const auto key = sw.at("key").get<std::string>();
    const auto name = sw.value("name", key.substr(key.rfind('.') + 1));
    for (const auto& v : sw.at("values")) {
      json set = json::object();
      set[key] = v;
      if (sw.contains("also"))  // further keys set to the same value (e.g. impact velocity)
        for (const auto& k : sw["also"]) set[k.get<std::string>()] = v;
      runs.push_back({name + "=" + (v.is_string() ? v.get<std::string>() : v.dump()), set, ""});
    }
  } else {
    runs.push_back({"base", json::object(), ""});
  }
  return runs;
}

// A selected benchmark between the expansion of its runs and the evaluation of its checks.
struct Plan {
  const json* bench = nullptr;
  json res;  // the header of its results
  std::vector<Run> runs;
  std::vector<std::optional<CaseSpec>> cases;  // parsed, for the runs whose case is valid
};

// Expands the runs of a benchmark and parses their cases; a run whose overrides or case are
// invalid fails here (bad input) and is not queued.
Plan plan_benchmark(const json& b, const SuiteOptions& opt, bool report_errors = true) {
  Plan p;
  p.bench = &b;
  const std::string name = b.at("name");
  const json& variant = b.at("variants").at(opt.label);
  for (const char* k : {"name", "id", "title", "requirement", "notes", "setup"})
    if (b.contains(k)) p.res[k] = b[k];
  p.res["label"] = opt.label;
  p.res["case"] = b.at("case");

  auto base_case = [&](const std::string& file) {
    json base = read_json_file(opt.source_dir / "verification" / "cases" / file);
    apply_set(base, b.value("set", json::object()));
    apply_set(base, variant.value("set", json::object()));
    return base;
  };
  const json base = base_case(b.at("case").get<std::string>());

  for (const auto& [label, set, case_file] : expand_runs(variant)) {
    Run r;
    r.label = label;
    r.set = set;
    r.case_doc = case_file.empty() ? base : base_case(case_file);
    r.dir = opt.out_dir / "runs" / name / safe_label(label);
    std::optional<CaseSpec> c;
    try {
      apply_set(r.case_doc, r.set);
      c = parse_case(r.case_doc);
    } catch (const InputError& e) {
      r.error = std::string("bad input: ") + e.what();
      if (report_errors) std::cerr << "ibdem: " << name << " [" << r.label << "]: " << r.error << "\n";
    }
    p.runs.push_back(std::move(r));
    p.cases.push_back(std::move(c));
  }
  return p;
}

// Evaluates the checks and figures of a benchmark whose runs are all done.
json finish_benchmark(Plan& p, const SuiteOptions& opt, ReferenceStore& refs) {
  const json& b = *p.bench;
  const std::string name = b.at("name");
  const std::vector<Run>& runs = p.runs;
  json res = p.res;
  json runs_json = json::array();
  double mlups_sum = 0.0, run_seconds = 0.0;
  int mlups_n = 0;
  for (const auto& r : runs) {
    json rj = {{"label", r.label}, {"set", r.set}, {"dir", fs::relative(r.dir, opt.out_dir).string()}};
    if (!r.summary.is_null()) {
      rj["summary"] = r.summary;
      const json& m = r.summary["performance"]["mlups"];
      if (m.is_number()) {
        mlups_sum += m.get<double>();
        ++mlups_n;
      }
      const json& w = r.summary["performance"]["wall_seconds"];
      if (w.is_number()) run_seconds += w.get<double>();
    }
    if (!r.error.empty()) rj["error"] = r.error;
    runs_json.push_back(rj);
  }
  res["runs"] = runs_json;

  bool passed = true;
  const json checks = evaluate_checks(b, runs, opt.label, refs, passed);
  res["checks"] = checks;
  res["counts"] = verdict_counts(checks);

  json figures = json::array();
  int index = 0;
  for (const auto& spec : b.value("figures", json::array()))
    figures.push_back(figure_data(spec, name, index++, runs, checks, refs, opt.out_dir));
  res["figures"] = figures;
  res["passed"] = passed;
  // The runs of all benchmarks share one pool, so a benchmark has no elapsed time of its own:
  // this is the sum of its runs' wall times (meta.wall_seconds is the suite's elapsed time).
  res["run_seconds"] = run_seconds;
  res["mean_mlups"] = mlups_n ? json(mlups_sum / mlups_n) : json(nullptr);
  return res;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

json run_metadata(const SuiteOptions& opt) {
  json m;
  m["schema_version"] = results_schema_version;  // of this layout (baseline.hpp read_results_file)
  m["version"] = IBDEM_VERSION;
  const auto git = run_process({"git", "-C", opt.source_dir.string(), "rev-parse", "--short", "HEAD"}, true);
  m["commit"] = git.exit_code == 0 ? trim(git.output) : "unknown";
  const auto dirty = run_process({"git", "-C", opt.source_dir.string(), "status", "--porcelain", "--untracked-files=no"}, true);
  m["working_tree_clean"] = dirty.exit_code == 0 && trim(dirty.output).empty();
  m["compiler"] = IBDEM_COMPILER;
  m["build_type"] = IBDEM_BUILD_TYPE;
  m["flags"] = IBDEM_FLAGS;
  m["threads"] = omp_get_max_threads();
  struct utsname u {};
  std::string machine = "unknown";
  if (uname(&u) == 0) machine = std::string(u.sysname) + " " + u.release + " " + u.machine;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      machine += ", " + trim(line.substr(line.find(':') + 2));
      break;
    }
  m["machine"] = machine;
  m["cores"] = omp_get_num_procs();
  std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  m["date"] = buf;
  m["label"] = opt.label;
  return m;
}

// The suite's state between the expansion of its runs and the report: the benchmarks, one Plan
// per selected benchmark (whose runs and parsed cases keep their addresses), the references.
struct SuiteRuns::State {
  SuiteOptions opt;
  ReferenceStore refs;
  std::vector<json> all;
  std::vector<Plan> plans;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  json meta;
  explicit State(const SuiteOptions& o) : opt(o), refs(o.source_dir / "reference_data") {}
};

namespace {

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

std::vector<std::string> selected_benchmarks(const std::vector<json>& all, const std::vector<std::string>& only) {
  std::vector<std::string> names;
  for (const auto& want : only) {
    auto it = std::find_if(all.begin(), all.end(), [&](const json& b) {
      return lower(b.value("name", "")) == lower(want) || (b.contains("id") && lower(b.value("id", "")) == lower(want));
    });
    if (it == all.end()) {
      std::string ids, list;
      for (const auto& b : all) {
        if (b.contains("id")) ids += (ids.empty() ? "" : ", ") + b["id"].get<std::string>();
        list += (list.empty() ? "" : ", ") + b["name"].get<std::string>();
      }
      throw InputError("--only", "no benchmark with id or name \"" + want + "\" (ids: " + ids + "; names: " + list + ")");
    }
    const std::string name = it->at("name");
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

std::vector<BenchmarkListing> list_benchmarks(const SuiteOptions& opt) {
  const std::vector<json> all = load_benchmarks(opt.source_dir);
  const std::vector<std::string> only = selected_benchmarks(all, opt.only);
  std::vector<BenchmarkListing> out;
  for (const auto& b : all) {
    BenchmarkListing l;
    l.id = b.value("id", "");
    l.name = b.at("name");
    if (!only.empty() && std::find(only.begin(), only.end(), l.name) == only.end()) continue;
    std::vector<std::string> labels;
    for (const char* known : {"verification", "acceptance"})
      if (b.at("variants").contains(known)) labels.push_back(known);
    for (const auto& [label, v] : b.at("variants").items())
      if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    for (const auto& label : labels) {
      SuiteOptions o = opt;
      o.label = label;
      const Plan p = plan_benchmark(b, o, false);
      BenchmarkListing::Label entry{label, static_cast<int>(p.runs.size()), 0, 0.0};
      for (const auto& c : p.cases) {
        if (c) entry.work += estimated_work(*c);
        else ++entry.refused;
      }
      l.labels.push_back(entry);
    }
    out.push_back(std::move(l));
  }
  return out;
}

SuiteRuns::SuiteRuns(const SuiteOptions& opt) : s_(std::make_unique<State>(opt)) {
  s_->all = load_benchmarks(opt.source_dir);
  const auto& all = s_->all;
  // --only takes ids (D1, any case) and names; the runs are named by the benchmarks' names.
  const std::vector<std::string> only = selected_benchmarks(all, opt.only);
  s_->meta = run_metadata(opt);
  for (const auto& b : all) {
    const std::string name = b.at("name");
    if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
    if (!b.at("variants").contains(opt.label)) continue;
    s_->plans.push_back(plan_benchmark(b, opt));
  }
}

SuiteRuns::~SuiteRuns() = default;

std::vector<SuiteRuns::Entry> SuiteRuns::entries() {
  std::vector<Entry> out;
  for (auto& p : s_->plans)
    for (std::size_t r = 0; r < p.runs.size(); ++r)
      out.push_back({p.bench->at("name").get<std::string>(), &p.runs[r], p.cases[r] ? &*p.cases[r] : nullptr});
  return out;
}

void SuiteRuns::run_local() {
  const SuiteOptions& opt = s_->opt;
  std::vector<Entry> tasks;
  std::vector<double> work;
  for (const Entry& e : entries())
    if (e.spec) {
      tasks.push_back(e);
      work.push_back(estimated_work(*e.spec));
    }
  // Threads in all: --threads, else OpenMP's default (all cores unless OMP_NUM_THREADS says).
  const int total_threads = omp_get_max_threads();
  const int workers = pool_workers(opt.jobs, total_threads, tasks.size());
  // Runs of equal work keep the benchmarks' order.
  const std::vector<std::size_t> order = pool_order(work, workers);

  std::mutex log;
  std::size_t finished = 0;
  run_pool(order, workers, total_threads, [&](std::size_t i, const std::atomic<int>& share) {
    const std::string& name = tasks[i].benchmark;
    Run& r = *tasks[i].run;
    try {
      if (opt.progress && workers == 1) std::cerr << name << " [" << r.label << "]\n";
      RunOptions ro{r.dir, 0, opt.progress && workers == 1};
      ro.thread_share = &share;
      r.summary = run_case(*tasks[i].spec, ro);
    } catch (const InputError& e) {
      r.error = std::string("bad input: ") + e.what();
    } catch (const Divergence& e) {
      r.error = e.what();
    } catch (const Interrupted& e) {
      r.error = e.what();  // a worker thread must not let it escape; rethrown after the join
    }
    std::lock_guard<std::mutex> lock(log);
    ++finished;
    if (!r.error.empty()) {
      std::cerr << "ibdem: " << name << " [" << r.label << "]: " << r.error << "\n";
    } else if (opt.log_runs) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f s, %zu/%zu", r.summary["performance"]["wall_seconds"].get<double>(),
                    finished, tasks.size());
      std::cerr << name << " [" << r.label << "] done (" << buf << ")\n";
    }
  });
  omp_set_num_threads(total_threads);  // the calling thread ran runs too, following its share
  if (const int sig = stop_signal()) throw Interrupted(sig);
}

json SuiteRuns::finish(double wall_seconds) {
  json results;
  results["meta"] = s_->meta;
  results["benchmarks"] = json::array();
  bool passed = true;
  for (auto& p : s_->plans) {
    json res = finish_benchmark(p, s_->opt, s_->refs);
    passed = passed && res["passed"].get<bool>();
    results["benchmarks"].push_back(res);
  }
  results["passed"] = passed;
  results["meta"]["wall_seconds"] =
      wall_seconds >= 0 ? wall_seconds
                        : std::chrono::duration<double>(std::chrono::steady_clock::now() - s_->start).count();
  const std::string changes = apply_baseline(results, s_->opt.baseline);
  write_file_atomic(s_->opt.out_dir / "results.json", results.dump(1) + "\n");
  write_report(results, s_->opt.out_dir, s_->opt.source_dir, changes);
  return results;
}

json run_suite(const SuiteOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  SuiteRuns suite(opt);
  suite.run_local();
  return suite.finish();
}

}  // namespace ibdem
