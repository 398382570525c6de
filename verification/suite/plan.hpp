#pragma once
// Plans: the runs of `ibdem verify` or `ibdem tune` written out as self-contained jobs for a
// batch scheduler, and the finished jobs brought back into the report the local command writes.
//
//   DIR/plan.json               the manifest: the command, each job's benchmark, run label, case
//                               hash and estimates, the ibdem version, commit and executable
//   DIR/runs/<k>/case.json      job k's case after every override: all that the job reads
//   DIR/submit.sbatch           a Slurm job array, one task per job, each `ibdem run` of its
//                               case.json into DIR/runs/<k>/out; output and error under DIR/logs
//   DIR/runs/<k>/started.json   written by a task as it starts; status.json as it ends (exit
//                               code, start and end times, node); stderr.txt, the run's messages
//
// `ibdem collect DIR` writes from these what the local command writes (verify: results.json,
// VALIDATION.md, figures; tune: tune.json, TUNE.md, figures) and names every job without a
// result; `ibdem run-plan DIR` runs the jobs on this machine with the local pool instead.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"
#include "verification/suite/baseline.hpp"

namespace ibdem {

struct CaseSpec;

struct PlanJob {
  std::string benchmark;  // tune: the case's name
  std::string run;        // the run's label
  json case_doc;          // the case after every override
  double node_updates = 0.0;  // estimated_work(): what the queue is ordered by
  double memory_bytes = 0.0;  // lattice and process, of all its ranks
  int ranks = 1;              // run.ranks: processes of the job (srun), one a rank
  json extra = json::object();  // further keys of its entry in plan.json (tune: "value")
};

// The job of a valid case (`doc`, parsed as `c`), with its estimates.
PlanJob plan_job(std::string benchmark, std::string run, const json& doc, const CaseSpec& c);

struct SlurmOptions {
  std::string partition, account;
  double time_factor = 3.0;        // --time: this times the longest job's estimate
  int max_parallel = 0;            // the array's %N throttle; 0: none
  int cpus_per_task = 1;
  std::vector<std::string> extra;  // further sbatch options, one #SBATCH line each, after ours
};

// Refuses (InputError naming --sbatch) an option that is no sbatch option or that the plan
// writes itself (--array, --output, --error, --cpus-per-task).
void check_sbatch_option(const std::string& option);

// Writes a plan into `dir` (created; refused if it is not empty): the jobs numbered longest
// first, the order in which the array's tasks start; plan.json last, so that a plan directory
// with plan.json is complete. `command` is what collect rebuilds the report from; `not_run`
// lists the runs refused as bad input while expanding ({benchmark, run, error}). Returns plan.json.
json write_plan(const std::filesystem::path& dir, const json& command, std::vector<PlanJob> jobs,
                const SlurmOptions& slurm, const json& not_run);

// The batch script of the plan's tasks `array` ("0-72", "3,7,12").
std::string sbatch_script(const json& plan, const std::string& array);

// DIR/plan.json; InputError naming it if it is missing or no plan.
json read_plan(const std::filesystem::path& dir);

// FNV-1a (64 bits) of the case's canonical JSON text (keys sorted, no spaces), in hex.
std::string case_hash(const json& case_doc);

// Refuses (InputError naming DIR/runs/<k>/case.json, its benchmark and run) a job whose
// case.json is missing or differs from the case plan.json recorded.
void check_job_case(const std::filesystem::path& dir, const json& job);

// What became of a job. `ok`: exit 0 and a readable summary; `failed`: the run itself failed
// (exit 2, bad input, or 3, diverged), as it would have in the local command; `missing`:
// everything else (not started, unfinished, killed, interrupted, corrupt output).
struct JobOutcome {
  enum class State { ok, failed, missing };
  State state = State::missing;
  int exit_code = -1;
  std::string message;  // failed: the run's own message; missing: why there is no result
  json summary;         // ok: out/summary.json
  double start = NAN, end = NAN;  // status.json's times (seconds since the epoch)
};
JobOutcome job_outcome(const std::filesystem::path& dir, const json& job);

// `ibdem run-plan DIR`: every job of the plan, `jobs` at a time sharing `threads` (0: all
// cores), writing what a Slurm task writes. Returns 0 if every job succeeded, else 1.
int run_plan_locally(const std::filesystem::path& dir, int jobs, int threads, bool progress);

struct CollectOptions {
  std::filesystem::path plan_dir;
  std::filesystem::path out_dir;     // empty: DIR/report
  std::filesystem::path source_dir;  // benchmarks, reference data, figure script
  bool partial = false;              // a report even with jobs missing, marked MISSING
  BaselineOptions baseline;          // verify plans: what changed since it (suite.hpp)
};

// `ibdem collect DIR`: names every job without a result (index, benchmark, run, reason), writes
// DIR/resubmit.sbatch for exactly those (removes a stale one when there are none) and, if every
// job has a result or `partial`, the report of the local command into out_dir. Returns the
// local command's exit code, 1 if any job has no result.
int collect_plan(const CollectOptions& opt);

}  // namespace ibdem
