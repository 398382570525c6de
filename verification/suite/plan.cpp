#include "verification/suite/plan.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/ib_calibration.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/pool.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem {

namespace fs = std::filesystem;

namespace {

// What the time and memory asked of Slurm are made of. The rate is deliberately low: the slowest
// runs of the committed report (the smallest lattices, where the per-step overhead dominates)
// reach about 10 million node updates per second on one thread; a DEM step of one particle
// counts as one update (estimated_work), and dry runs are far quicker than that.
constexpr double kNodeUpdatesPerCpuSecond = 5e6;
constexpr double kStartupSeconds = 10.0;            // process start, case loading, output
constexpr double kProcessBytes = 128.0 * (1 << 20);  // executable, time series, JSON
constexpr double kMemoryFactor = 1.5;
constexpr double kMinimumMinutes = 2.0;
constexpr double kMiB = 1 << 20;

double job_seconds(double node_updates, int cpus) {
  return kStartupSeconds + node_updates / (kNodeUpdatesPerCpuSecond * std::max(1, cpus));
}

std::string utc_now() {
  std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  return buf;
}

// A path as the batch script quotes it for the shell.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// #SBATCH lines are not parsed by a shell and %-patterns are expanded in file names: a plan
// directory must do without blanks, quotes and '%'.
fs::path plan_directory(const fs::path& dir) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  const std::string s = abs.string();
  if (s.find_first_of(" \t\n\r'\"%\\$`") != std::string::npos)
    throw InputError("--plan", "\"" + s + "\" contains a blank, quote, '%', '$', '`' or '\\'; allowed: a path without them");
  std::error_code ec;
  if (fs::exists(abs / "plan.json", ec))
    throw InputError("--plan", s + " already holds a plan (plan.json); write the new plan elsewhere or remove it");
  if (fs::exists(abs, ec) && (!fs::is_directory(abs, ec) || !fs::is_empty(abs, ec)))
    throw InputError("--plan", s + " exists and is not an empty directory; allowed: a new or empty directory");
  return abs;
}

std::string job_name(const json& command) {
  std::string name = "ibdem-" + command.at("command").get<std::string>() + "-" +
                     (command.contains("label") ? command["label"].get<std::string>() : command.value("param", ""));
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return name;
}

json ibdem_identity() {
  SuiteOptions so;
  so.source_dir = source_dir();
  const json meta = run_metadata(so);
  json id;
  for (const char* k : {"version", "commit", "working_tree_clean", "compiler", "build_type", "flags"}) id[k] = meta[k];
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  id["executable"] = ec ? std::string("ibdem") : exe.string();
  id["source_dir"] = fs::absolute(so.source_dir).lexically_normal().string();
  return id;
}

// What sbatch is asked for: the longest job's time with the safety factor, the largest memory.
json slurm_request(const SlurmOptions& slurm, const json& jobs) {
  double seconds = 0.0, memory = 0.0;
  int ranks = 1;
  for (const auto& j : jobs) {
    seconds = std::max(seconds, j["seconds"].get<double>());
    memory = std::max(memory, j["memory_mb"].get<double>());
    ranks = std::max(ranks, j.value("ranks", 1));
  }
  json s = {{"partition", slurm.partition},       {"account", slurm.account},
            {"time_factor", slurm.time_factor},   {"max_parallel", slurm.max_parallel},
            {"cpus_per_task", slurm.cpus_per_task}, {"extra", slurm.extra}};
  s["time_minutes"] = static_cast<long>(std::ceil(std::max(kMinimumMinutes, slurm.time_factor * seconds / 60.0)));
  s["mem_mb"] = static_cast<long>(std::ceil(kMemoryFactor * memory));
  s["array"] = "0-" + std::to_string(jobs.size() - 1);
  // One request for the whole array: the most ranks any job asks for.
  s["ntasks"] = ranks;
  return s;
}

json estimates_note() {
  return {{"node_updates_per_cpu_second", kNodeUpdatesPerCpuSecond},
          {"startup_seconds", kStartupSeconds},
          {"process_mb", kProcessBytes / kMiB},
          {"memory_factor", kMemoryFactor},
          {"minimum_minutes", kMinimumMinutes},
          {"meaning",
           "seconds = startup + node_updates / (rate x cpus_per_task x ranks); --time = time_factor x the longest job's "
           "seconds (at least the minimum); --mem = memory_factor x the largest job's memory_mb (lattice at "
           "240 bytes a node plus the process)"}};
}

}  // namespace

PlanJob plan_job(std::string benchmark, std::string run, const json& doc, const CaseSpec& c) {
  PlanJob j;
  j.benchmark = std::move(benchmark);
  j.run = std::move(run);
  j.case_doc = doc;
  j.node_updates = estimated_work(c);
  j.ranks = c.run.ranks;
  // Every rank holds the whole lattice at present (solver/parallel/block_lattice.hpp's blocks are
  // made from it and gathered into it on rank 0), all on one node at worst.
  j.memory_bytes = j.ranks * (estimated_lattice_bytes(c) + kProcessBytes);
  return j;
}

void check_sbatch_option(const std::string& option) {
  if (option.empty() || option[0] != '-' || option.find_first_of("\n\r") != std::string::npos)
    throw InputError("--sbatch", "is \"" + option + "\", allowed: one sbatch option such as --qos=normal");
  const std::string name = option.substr(0, option.find('='));
  for (const char* own : {"--array", "-a", "--output", "-o", "--error", "-e", "--cpus-per-task", "-c", "--ntasks", "-n"})
    if (name == own || (std::string(own).size() == 2 && option.rfind(own, 0) == 0))
      throw InputError("--sbatch", "\"" + option + "\": " + own +
                                       " is written by the plan itself (use --cpus-per-task for the CPUs, run.ranks for the "
                                       "tasks); allowed: "
                                       "any other sbatch option");
}

std::string case_hash(const json& case_doc) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : case_doc.dump()) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json write_plan(const fs::path& dir, const json& command, std::vector<PlanJob> jobs, const SlurmOptions& slurm,
                const json& not_run) {
  if (jobs.empty()) throw InputError("--plan", "no run to plan (every selected run was refused as bad input)");
  const fs::path abs = plan_directory(dir);
  std::vector<double> work;
  for (const auto& j : jobs) work.push_back(j.node_updates);
  const std::vector<std::size_t> order = pool_order(work, 2);  // longest first
  json list = json::array();
  fs::create_directories(abs / "logs");
  for (std::size_t k = 0; k < order.size(); ++k) {
    const PlanJob& j = jobs[order[k]];
    const std::string rel = "runs/" + std::to_string(k) + "/case.json";
    write_file_atomic(abs / rel, j.case_doc.dump(2) + "\n");
    json entry = {{"index", k},
                  {"benchmark", j.benchmark},
                  {"run", j.run},
                  {"case", rel},
                  {"case_hash", case_hash(j.case_doc)},
                  {"node_updates", j.node_updates},
                  {"memory_mb", std::ceil(j.memory_bytes / kMiB)},
                  {"seconds", std::ceil(job_seconds(j.node_updates, slurm.cpus_per_task * j.ranks))},
                  {"ranks", j.ranks}};
    entry.update(j.extra);
    list.push_back(entry);
  }
  json plan = {{"plan", 1},          {"command", command},     {"ibdem", ibdem_identity()},
               {"created", utc_now()}, {"directory", abs.string()}, {"estimates", estimates_note()},
               {"jobs", list},       {"not_run", not_run}};
  plan["slurm"] = slurm_request(slurm, list);
  plan["slurm"]["job_name"] = job_name(command);
  write_file_atomic(abs / "submit.sbatch", sbatch_script(plan, plan["slurm"]["array"]));
  write_file_atomic(abs / "plan.json", plan.dump(1) + "\n");
  return plan;
}

namespace {

// A plan whose jobs ask for several ranks (run.ranks): each task's count, and srun to start
// that many processes of the run (one rank each, $cpus threads a rank); a task of one rank
// runs as in any other plan.  srun's MPI plugin is the cluster's (MpiDefault, or SLURM_MPI_TYPE).
std::string ranks_lines(const json& plan, int ntasks) {
  if (ntasks <= 1) return "";
  std::string list;
  for (const auto& j : plan.at("jobs")) list += (list.empty() ? "" : " ") + std::to_string(j.value("ranks", 1));
  return "ranks_of=(" + list + ")\n"
         "ranks=${ranks_of[$task]}\n"
         "launch=()\n"
         "[ \"$ranks\" -gt 1 ] && launch=(srun --ntasks=\"$ranks\" --cpus-per-task=\"$cpus\" --kill-on-bad-exit=1)\n";
}

}  // namespace

std::string sbatch_script(const json& plan, const std::string& array) {
  const json& s = plan.at("slurm");
  const std::string dir = plan.at("directory");
  std::ostringstream o;
  o << "#!/bin/bash\n";
  o << "#SBATCH --job-name=" << s.at("job_name").get<std::string>() << "\n";
  o << "#SBATCH --array=" << array;
  if (s.at("max_parallel").get<int>() > 0) o << "%" << s["max_parallel"].get<int>();
  o << "\n#SBATCH --cpus-per-task=" << s.at("cpus_per_task").get<int>() << "\n";
  const int ntasks = s.value("ntasks", 1);
  if (ntasks > 1) o << "#SBATCH --ntasks=" << ntasks << "\n";
  o << "#SBATCH --mem=" << s.at("mem_mb").get<long>() << "M\n";
  o << "#SBATCH --time=" << s.at("time_minutes").get<long>() << "\n";
  o << "#SBATCH --output=" << dir << "/logs/task-%a.job-%A.out\n";
  o << "#SBATCH --error=" << dir << "/logs/task-%a.job-%A.err\n";
  if (!s.at("partition").get<std::string>().empty()) o << "#SBATCH --partition=" << s["partition"].get<std::string>() << "\n";
  if (!s.at("account").get<std::string>().empty()) o << "#SBATCH --account=" << s["account"].get<std::string>() << "\n";
  for (const auto& e : s.at("extra")) o << "#SBATCH " << e.get<std::string>() << "\n";
  const json& id = plan.at("ibdem");
  o << "#\n# " << plan.at("jobs").size() << " job(s) of `ibdem " << plan.at("command").at("command").get<std::string>()
    << "` planned " << plan.at("created").get<std::string>() << " by ibdem " << id.at("version").get<std::string>()
    << " (commit " << id.at("commit").get<std::string>() << "); task k runs the case "
    << "runs/k/case.json of plan.json.\n# --time and --mem are plan.json's estimates with their safety factors.\n"
    << "# Collect the results with: ibdem collect " << dir << "\n";
  o << "set -u\n"
    << "plan=" << shell_quote(dir) << "\n"
    << "task=${SLURM_ARRAY_TASK_ID:?submit this script with sbatch: it is a job array}\n"
    << "run=\"$plan/runs/$task\"\n"
    << "cpus=${SLURM_CPUS_PER_TASK:-1}\n"
    << "export IBDEM_SOURCE_DIR=" << shell_quote(id.at("source_dir")) << "\n"
    << "export OMP_NUM_THREADS=\"$cpus\"\n"
    << ranks_lines(plan, ntasks)
    << "start=$(date +%s.%N)\n"
    << "rm -f \"$run/status.json\"\n"
    << "printf '{\"start\": %s, \"node\": \"%s\", \"job_id\": \"%s\"}\\n' \"$start\" \"${SLURMD_NODENAME:-$(hostname)}\" \"${SLURM_JOB_ID:-}\" "
       "> \"$run/.started.json.tmp\" && mv -f \"$run/.started.json.tmp\" \"$run/started.json\"\n"
    << (ntasks > 1 ? "\"${launch[@]}\" " : "") << shell_quote(id.at("executable"))
    << " run \"$run/case.json\" --out \"$run/out\" --threads \"$cpus\" --quiet 2> \"$run/stderr.txt\"\n"
    << "rc=$?\n"
    << "cat \"$run/stderr.txt\" >&2\n"
    << "printf '{\"exit_code\": %d, \"start\": %s, \"end\": %s, \"node\": \"%s\", \"job_id\": \"%s\", \"runner\": "
       "\"slurm\"}\\n' \"$rc\" \"$start\" \"$(date +%s.%N)\" \"${SLURMD_NODENAME:-$(hostname)}\" \"${SLURM_JOB_ID:-}\" "
       "> \"$run/.status.json.tmp\" && mv -f \"$run/.status.json.tmp\" \"$run/status.json\"\n"
    << "exit \"$rc\"\n";
  return o.str();
}

json read_plan(const fs::path& dir) {
  const fs::path file = dir / "plan.json";
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw InputError(file.string(), "no such file (not a plan directory: ibdem verify|tune ... --plan DIR writes one)");
  json plan = read_json_file(file);
  if (!plan.is_object() || plan.value("plan", 0) != 1 || !plan.contains("jobs") || !plan.contains("command"))
    throw InputError(file.string(), "is not a plan of this ibdem (allowed: plan.json written by --plan, format 1)");
  return plan;
}

void check_job_case(const fs::path& dir, const json& job) {
  const fs::path file = dir / job.at("case").get<std::string>();
  const std::string who = file.string() + " (benchmark " + job.at("benchmark").get<std::string>() + ", run " +
                          job.at("run").get<std::string>() + ")";
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(who, "missing; the plan's cases must stay as they were written");
  json doc;
  try {
    doc = read_json_file(file);
  } catch (const InputError& e) {
    throw InputError(who, std::string("unreadable (") + e.what() + "); the plan's cases must stay as they were written");
  }
  if (case_hash(doc) != job.at("case_hash").get<std::string>())
    throw InputError(who, "differs from the case plan.json recorded (" + job["case_hash"].get<std::string>() +
                              "): edited after the plan was written; refused (write a new plan to run another case)");
}

}  // namespace ibdem
