// Bad input through the real executable (tests/bad_inputs.md is the table of these rows): every
// class of mistake a user can make in a case file or on the command line ends with exit code 2,
// exactly one line on stderr that names the key (and the allowed range where there is one),
// nothing on stdout and no summary.json. A run that blows up ends with exit code 3 and names the
// step.

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "tests/verification/cli_process.hpp"
#include "tests/verification/two_disk_case.hpp"

namespace ibdem::test {
namespace {

// A small, valid fluid case (a Poiseuille channel of 8 x 4 nodes) that each row breaks in one way.
json base_case() {
  return json::parse(R"({
    "name": "bad_input_base",
    "domain": { "width": 1.0, "height": 0.5, "cells_across_width": 8, "periodic": ["y"] },
    "fluid": { "density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.1] },
    "run": { "end_time": 0.5, "output_interval": 0.1 }
  })");
}

json dry_case() {
  return json::parse(R"({
    "name": "bad_input_dry",
    "domain": { "width": 10.0, "height": 10.0 },
    "fluid": null,
    "particles": [ { "diameter": 1.0, "mass": 1.0, "position": [5.0, 5.0] } ],
    "run": { "end_time": 1.0, "dt": 0.01 }
  })");
}

struct BadInput {
  std::string name;          // test name
  std::string case_text;     // the case file's content ("" : no file is written)
  std::vector<std::string> args;  // after "run CASE"; "CASE" in args[0] is replaced
  std::string key;           // must appear in the message
  std::string range;         // must appear in the message ("" : no range for this row)
};

// Test failures print the row's name rather than its bytes.
void PrintTo(const BadInput& row, std::ostream* os) { *os << row.name; }

std::string with(json doc, const std::function<void(json&)>& edit) {
  edit(doc);
  return doc.dump();
}

std::vector<BadInput> rows() {
  const auto b = base_case;
  std::vector<BadInput> r;
  r.push_back({"missing_file", "", {"run", "no_such_case.json"}, "no_such_case.json", "no such file"});
  r.push_back({"directory_as_case", "", {"run", "."}, ".", "not a regular file"});
  r.push_back({"empty_file", " ", {}, "case.json", "malformed JSON"});
  r.push_back({"malformed_json", R"({"name": "x", "domain": {)", {}, "case.json", "malformed JSON"});
  r.push_back({"trailing_garbage", b().dump() + " }", {}, "case.json", "malformed JSON"});
  r.push_back({"binary_garbage", std::string("\x7f\x45\x4c\x46\x02\x01\x01\x00\xff\xfe", 10), {}, "case.json",
               "malformed JSON"});
  r.push_back({"duplicate_key",
               R"({"name": "d", "domain": {"width": 1, "height": 0.5, "cells_across_width": 8},
                   "fluid": {"kinematic_viscosity": 0.1, "tau": 0.8, "tau": 0.9}, "run": {"end_time": 1}})",
               {}, "fluid.tau", "duplicate key"});
  r.push_back({"deeply_nested", "{\"name\": \"x\", \"description\": " + std::string(1000000, '[') +
               std::string(1000000, ']') + "}", {}, "description.0.0.0", "nested deeper than 100 levels"});
  r.push_back({"case_not_an_object", "[1, 2, 3]", {}, "case", "must be a JSON object"});
  r.push_back({"unknown_key_in_case", with(b(), [](json& j) { j["fluid"]["viscosity"] = 0.1; }), {},
               "fluid.viscosity", "unknown key (allowed: "});
  r.push_back({"unknown_top_level_key", with(b(), [](json& j) { j["domian"] = json::object(); }), {}, "domian",
               "unknown key"});
  r.push_back({"unknown_key_in_set", b().dump(), {"--set", "fluid.viscosity=0.1"}, "fluid.viscosity", "unknown key"});
  r.push_back({"set_on_missing_section", b().dump(), {"--set", "fluidx.tau=0.8"}, "fluidx.tau", "no such key"});
  r.push_back({"set_on_missing_particle", b().dump(), {"--set", "particles.0.density=1.5"}, "particles.0.density",
               "no such key"});
  r.push_back({"set_index_out_of_range", b().dump(), {"--set", "fluid.body_force.2=1"}, "fluid.body_force.2",
               "index 2 out of range (0 to 2 exclusive)"});
  r.push_back({"set_inside_a_number", b().dump(), {"--set", "fluid.tau.x=1"}, "fluid.tau.x", "no such key"});
  r.push_back({"set_without_equals", b().dump(), {"--set", "fluid.tau"}, "--set", "KEY=VALUE"});
  r.push_back({"set_malformed_value", b().dump(), {"--set", "fluid.body_force=[0,"}, "fluid.body_force",
               "malformed JSON"});
  r.push_back({"wrong_type_string_for_number", with(b(), [](json& j) { j["fluid"]["tau"] = "0.8"; }), {},
               "fluid.tau", "(0.5, 1e+06]"});
  r.push_back({"wrong_type_bool_for_number", b().dump(), {"--set", "domain.width=true"}, "domain.width", "> 0"});
  r.push_back({"wrong_type_fraction_for_integer", with(b(), [](json& j) { j["domain"]["cells_across_width"] = 8.5; }),
               {}, "domain.cells_across_width", "an integer in [4, 100000]"});
  r.push_back({"wrong_type_scalar_for_vector", with(b(), [](json& j) { j["fluid"]["body_force"] = 0.1; }), {},
               "fluid.body_force", "an array of two numbers"});
  r.push_back({"wrong_type_string_for_array", with(b(), [](json& j) { j["domain"]["periodic"] = "y"; }), {},
               "domain.periodic", "array of axis names"});
  r.push_back({"wrong_enum_value", with(b(), [](json& j) { j["fluid"]["initial"] = "vortex"; }), {}, "fluid.initial",
               "allowed: rest, taylor_green"});
  r.push_back({"wrong_nesting_key_at_top", with(b(), [](json& j) { j["tau"] = 0.8; }), {}, "tau", "unknown key"});
  r.push_back({"wrong_nesting_key_in_other_section",
               with(b(), [](json& j) { j["domain"]["tau"] = j["fluid"]["tau"]; }), {}, "domain.tau", "unknown key"});
  r.push_back({"wrong_nesting_section_not_object", with(b(), [](json& j) { j["domain"] = json::array({1, 0.5, 8}); }),
               {}, "domain", "must be an object"});
  r.push_back({"missing_required_key", with(b(), [](json& j) { j["fluid"].erase("kinematic_viscosity"); }), {},
               "fluid.kinematic_viscosity", "is required (> 0)"});
  r.push_back({"null_for_number", with(b(), [](json& j) { j["fluid"]["tau"] = nullptr; }), {}, "fluid.tau",
               "(0.5, 1e+06]"});
  r.push_back({"overflowing_number_in_case",
               R"({"name": "o", "domain": {"width": 1, "height": 0.5, "cells_across_width": 8},
                   "fluid": {"kinematic_viscosity": 1e999, "tau": 0.8}, "run": {"end_time": 1}})",
               {}, "fluid.kinematic_viscosity", "not a finite number"});
  r.push_back({"overflowing_number_in_set", b().dump(), {"--set", "fluid.tau=1e999"}, "fluid.tau",
               "not a finite number"});
  r.push_back({"nan_in_set", b().dump(), {"--set", "fluid.tau=NaN"}, "fluid.tau", "must be a number"});
  r.push_back({"infinity_in_set", b().dump(), {"--set", "run.end_time=Infinity"}, "run.end_time", "must be a number"});
  r.push_back({"negative_infinity_in_set", b().dump(), {"--set", "run.end_time=-Infinity"}, "run.end_time",
               "malformed JSON"});
  r.push_back({"tau_one_half", b().dump(), {"--set", "fluid.tau=0.5"}, "fluid.tau", "(0.5, 1e+06]"});
  r.push_back({"tau_below_one_half", b().dump(), {"--set", "fluid.tau=0.3"}, "fluid.tau", "(0.5, 1e+06]"});
  r.push_back({"zero_width", b().dump(), {"--set", "domain.width=0"}, "domain.width", "> 0"});
  r.push_back({"negative_height", b().dump(), {"--set", "domain.height=-0.5"}, "domain.height", "> 0"});
  r.push_back({"zero_cells", b().dump(), {"--set", "domain.cells_across_width=0"}, "domain.cells_across_width",
               "an integer in [4, 100000]"});
  r.push_back({"height_not_whole_cells", b().dump(), {"--set", "domain.height=0.51"}, "domain.height",
               "whole number of lattice spacings"});
  r.push_back({"zero_viscosity", b().dump(), {"--set", "fluid.kinematic_viscosity=0"}, "fluid.kinematic_viscosity",
               "> 0"});
  r.push_back({"negative_viscosity", b().dump(), {"--set", "fluid.kinematic_viscosity=-0.1"},
               "fluid.kinematic_viscosity", "> 0"});
  r.push_back({"zero_fluid_density", b().dump(), {"--set", "fluid.density=0"}, "fluid.density", "> 0"});
  r.push_back({"negative_end_time", b().dump(), {"--set", "run.end_time=-1"}, "run.end_time", "> 0"});
  r.push_back({"zero_end_time", b().dump(), {"--set", "run.end_time=0"}, "run.end_time", "> 0"});
  r.push_back({"negative_output_interval", b().dump(), {"--set", "run.output_interval=-0.1"}, "run.output_interval",
               ">= 0"});
  r.push_back({"negative_dry_dt", dry_case().dump(), {"--set", "run.dt=-0.01"}, "run.dt", "> 0"});
  // 1e300 / dt steps: far beyond any step counter.
  r.push_back({"absurd_end_time", b().dump(), {"--set", "run.end_time=1e300"}, "run.end_time",
               "allowed at most 2e+09 steps"});
  // tau - 1/2 = 1e-12 makes dt 1e12 times shorter than at tau = 1/2 + 1.
  r.push_back({"tau_barely_above_half_long_run", b().dump(), {"--set", "fluid.tau=0.500000000001", "--set",
               "run.end_time=100"}, "run.end_time", "allowed at most 2e+09 steps"});
  // 1000 x 1000 nodes for 1e9 steps: 1e15 node updates.
  r.push_back({"absurd_work", b().dump(), {"--set", "domain.cells_across_width=1000", "--set", "domain.height=1",
               "--set", "fluid.tau=0.8", "--set", "run.end_time=1000"}, "run.end_time", "node updates; allowed at most 1e+14"});
  r.push_back({"absurd_output_rows", b().dump(), {"--set", "run.end_time=1e6", "--set", "run.output_interval=1e-9"},
               "run.output_interval", "allowed at most 1e+07"});
  r.push_back({"absurd_dry_steps", dry_case().dump(), {"--set", "run.dt=1e-12"}, "run.dt", "allowed at most 2e+09"});
  // 100000 x 1000000 nodes need 11 TB: refused from the arithmetic, before any allocation.
  r.push_back({"huge_grid", b().dump(), {"--set", "domain.cells_across_width=100000", "--set", "domain.height=10"},
               "domain.cells_across_width", "GB of memory, more than the"});
  r.push_back({"huge_height", b().dump(), {"--set", "domain.height=1e12"}, "domain.height",
               "GB of memory, more than the"});
  r.push_back({"mach_above_limit_initial_field",
               with(source_case("taylor_green.json"), [](json& j) { j["fluid"]["initial_amplitude"] = 10.0; }), {},
               "run.mach_limit", "(0, 0.5]"});
  r.push_back({"mach_limit_out_of_range", b().dump(), {"--set", "run.mach_limit=0.9"}, "run.mach_limit", "(0, 0.5]"});
  r.push_back({"ib_retraction_out_of_range", with(b(), [](json& j) { j["ib"] = {{"retraction", 1.5}}; }), {},
               "ib.retraction", "is 1.5, allowed [0, 1]"});
  r.push_back({"ib_retraction_unknown_mode", with(b(), [](json& j) { j["ib"] = {{"retraction", "auto"}}; }), {},
               "ib.retraction", "is \"auto\", allowed: calibrated"});
  r.push_back({"relaxation_unknown", b().dump(), {"--set", "fluid.relaxation=\"mrt\""}, "fluid.relaxation",
               "is \"mrt\", allowed: bgk, trt"});
  r.push_back({"trt_magic_zero", b().dump(), {"--set", "fluid.relaxation=\"trt\"", "--set", "fluid.magic=0"},
               "fluid.magic", "is 0, allowed > 0"});
  r.push_back({"trt_magic_negative", b().dump(), {"--set", "fluid.relaxation=\"trt\"", "--set", "fluid.magic=-0.1875"},
               "fluid.magic", "allowed > 0"});
  r.push_back({"magic_without_trt", b().dump(), {"--set", "fluid.magic=0.25"}, "fluid.magic",
               "needs fluid.relaxation = \"trt\""});
  r.push_back({"dry_case_without_particles", dry_case().dump(), {"--set", "particles=[]"}, "particles",
               "at least one particle"});
  r.push_back({"particle_outside_domain", dry_case().dump(), {"--set", "particles.0.position=[50, 5]"},
               "particles.0.position", "outside the domain [0, 10] x [0, 10]"});
  r.push_back({"name_with_parent_directory", b().dump(), {"--set", "name=\"../escape\""}, "name",
               "letters, digits"});
  r.push_back({"name_absolute", b().dump(), {"--set", "name=\"/tmp/escape\""}, "name", "letters, digits"});
  r.push_back({"name_dot_dot", b().dump(), {"--set", "name=\"..\""}, "name", "may not start with '.'"});
  r.push_back({"name_hidden", b().dump(), {"--set", "name=\".hidden\""}, "name", "may not start with '.'"});
  r.push_back({"name_empty", b().dump(), {"--set", "name=\"\""}, "name", "non-empty string"});
  r.push_back({"unknown_option", b().dump(), {"--frobnicate"}, "--frobnicate", "unknown option"});
  r.push_back({"threads_zero", b().dump(), {"--threads", "0"}, "--threads", "an integer in [1, 1024]"});
  r.push_back({"threads_not_a_number", b().dump(), {"--threads", "two"}, "--threads", "an integer in [1, 1024]"});
  r.push_back({"option_without_value", b().dump(), {"--out"}, "--out", "needs a value"});
  r.push_back({"newline_in_key", b().dump(), {"--set", "fluid.a\nb=1"}, "fluid.a b", "unknown key"});
  r.push_back({"no_case_given", "", {"run"}, "run", "needs exactly one CASE.json"});
  r.push_back({"unknown_command", "", {"simulate"}, "simulate", "unknown command"});
  // Plans (verify|tune --plan), collect and run-plan.
  r.push_back({"plan_option_without_plan", "", {"verify", "--partition", "short"}, "--partition",
               "is an option of --plan"});
  r.push_back({"plan_time_factor_zero", "", {"verify", "--plan", "p", "--time-factor", "0"}, "--time-factor",
               "allowed a number in (0, 1000]"});
  r.push_back({"plan_max_parallel_zero", "", {"verify", "--plan", "p", "--max-parallel", "0"}, "--max-parallel",
               "an integer in [1, 100000]"});
  r.push_back({"plan_cpus_per_task_not_a_number", "", {"verify", "--plan", "p", "--cpus-per-task", "two"},
               "--cpus-per-task", "an integer in [1, 1024]"});
  r.push_back({"plan_sbatch_array", "", {"verify", "--plan", "p", "--sbatch", "--array=0-3"}, "--sbatch",
               "written by the plan itself"});
  r.push_back({"plan_sbatch_not_an_option", "", {"verify", "--plan", "p", "--sbatch", "qos=normal"}, "--sbatch",
               "allowed: one sbatch option"});
  r.push_back({"plan_partition_with_blank", "", {"verify", "--plan", "p", "--partition", "a b"}, "--partition",
               "without blanks or quotes"});
  r.push_back({"plan_with_jobs", "", {"verify", "--plan", "p", "--jobs", "2"}, "--jobs", "has no effect with --plan"});
  r.push_back({"plan_with_out", "", {"verify", "--plan", "p", "--out", "r"}, "--out", "ibdem collect DIR --out"});
  r.push_back({"plan_into_non_empty_directory", "", {"verify", "--plan", "."}, "--plan",
               "is not an empty directory"});
  r.push_back({"plan_on_run", "", {"run", "x.json", "--plan", "p"}, "--plan", "is an option of ibdem verify and ibdem tune"});
  r.push_back({"partial_outside_collect", "", {"verify", "--partial"}, "--partial", "is an option of ibdem collect"});
  r.push_back({"collect_without_directory", "", {"collect"}, "collect", "needs exactly one plan directory"});
  r.push_back({"collect_not_a_plan", "", {"collect", "."}, "plan.json", "no such file (not a plan directory"});
  r.push_back({"run_plan_not_a_plan", "", {"run-plan", "."}, "plan.json", "no such file"});
  // The analyses of a suspension (verification/run/suspension.hpp) on cases they cannot measure.
  r.push_back({"momentum_budget_on_fluid_only", b().dump(), {"--set", "run.analysis=[\"momentum_budget\"]"},
               "run.analysis", "\"momentum_budget\" does not apply to a case without bodies"});
  r.push_back({"momentum_budget_with_fixed_particle", two_disk_collision_case(0.01).dump(),
               {"--set", "particles.1.fixed=true", "--set", "run.analysis=[\"momentum_budget\"]"}, "run.analysis",
               "needs free particles only; particle 1 is fixed"});
  r.push_back({"suspension_on_dry_case", dry_case().dump(), {"--set", "run.analysis=suspension"}, "run.analysis",
               "\"suspension\" does not apply"});
  // The case format (case_schema.cpp): suggestions, run.analysis lists, ibdem schema, verify --list.
  r.push_back({"unknown_key_in_set_suggests", b().dump(), {"--set", "ib.iteratons=2"}, "ib.iteratons",
               "unknown key, no such key in the case schema; did you mean ib.iterations?"});
  r.push_back({"unknown_key_in_case_suggests", with(b(), [](json& j) { j["fluid"]["tua"] = 0.8; }), {}, "fluid.tua",
               "did you mean fluid.tau?"});
  r.push_back({"set_on_missing_section_suggests", b().dump(), {"--set", "fluidx.tau=0.8"}, "fluidx.tau",
               "did you mean fluid.tau?"});
  r.push_back({"set_absent_block_then_invalid", b().dump(), {"--set", "ib.iterations=0"}, "ib.iterations",
               "is 0, allowed an integer in [1, 50]"});
  r.push_back({"analysis_list_duplicate",
               with(b(), [](json& j) { j["run"]["analysis"] = {"poiseuille", "poiseuille"}; }), {}, "run.analysis.1",
               "repeats \"poiseuille\""});
  r.push_back({"analysis_list_with_none", b().dump(), {"--set", "run.analysis=[\"poiseuille\",\"none\"]"},
               "run.analysis.1", "is \"none\", allowed: "});
  r.push_back({"analysis_obstacle_combined", b().dump(),
               {"--set", "run.analysis=[\"cylinder_drag\",\"poiseuille\"]"}, "run.analysis", "cannot be combined"});
  r.push_back({"fluid_case_without_cells", with(b(), [](json& j) { j["domain"].erase("cells_across_width"); }), {},
               "domain.cells_across_width", "is required with a fluid"});
  r.push_back({"schema_with_option", "", {"schema", "--out", "x"}, "--out", "is no option of ibdem schema"});
  r.push_back({"schema_with_argument", "", {"schema", "x"}, "x", "schema takes no argument"});
  r.push_back({"verify_only_unknown", "", {"verify", "--only", "Z9"}, "--only",
               "no benchmark with id or name \"Z9\" (ids: "});
  r.push_back({"verify_list_only_unknown", "", {"verify", "--list", "--only", "Z9"}, "--only", "; names: "});
  r.push_back({"verify_list_with_plan", "", {"verify", "--list", "--plan", "p"}, "--plan", "has no effect with --list"});
  r.push_back({"list_outside_verify", "", {"run", "x.json", "--list"}, "--list", "is an option of ibdem verify only"});
  r.push_back({"collect_with_other_option", "", {"collect", ".", "--label", "acceptance"}, "--label",
               "is no option of ibdem collect (allowed: --out, --partial, --baseline, --moved)"});
  return r;
}

class BadInputCli : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputCli, ExitsTwoWithOneLineNamingTheKeyAndWritesNothing) {
  const BadInput& row = GetParam();
  TempDir tmp;
  std::vector<std::string> args;
  if (!row.case_text.empty()) {
    write_text(tmp / "case.json", row.case_text);
    args = {"run", "case.json"};
  }
  args.insert(args.end(), row.args.begin(), row.args.end());
  const bool has_out = std::find(args.begin(), args.end(), "--out") != args.end();
  if (!has_out && args.size() >= 2 && args[0] == "run") {
    args.push_back("--out");
    args.push_back("out");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_ibdem(args, tmp.path(), std::chrono::seconds(60));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_EQ(r.status.code, 2) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("ibdem: error: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(row.key), std::string::npos) << "key \"" << row.key << "\" not named: " << lines[0];
  if (!row.range.empty())
    EXPECT_NE(lines[0].find(row.range), std::string::npos) << "\"" << row.range << "\" not in: " << lines[0];
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json"));
  EXPECT_FALSE(fs::exists(tmp / "results"));
  // Refused from the input alone: nothing is simulated or allocated first (a 20 TB lattice
  // would fail or swap, a run of 1e300 steps would never end). Generous for a loaded machine.
  EXPECT_LT(seconds, 20.0);
}

INSTANTIATE_TEST_SUITE_P(Rows, BadInputCli, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

TEST(DivergenceCli, BlowUpExitsThreeNamingTheStepAndWritesNoSummary) {
  // A body force of 1000 in a channel of 8 cells accelerates the fluid to a lattice Mach number
  // far above 0.3 within the first 200 steps (the first health check); with analysis "none" there
  // is no analytical centreline speed to refuse it up front, so it is the run that must stop.
  TempDir tmp;
  json c = base_case();
  c["fluid"]["body_force"] = json::array({0.0, 1000.0});
  c["run"]["end_time"] = 100.0;
  write_text(tmp / "case.json", c.dump());
  write_text(tmp / "out" / "summary.json", "{\"stale\": true}\n");  // from an earlier run
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 3) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("diverged at step 200 "), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("lattice Mach number"), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json")) << "a stale summary must not survive a failed run";
}

TEST(DivergenceCli, TauJustAboveHalfWithStrongForcingDiverges) {
  // tau - 1/2 = 1e-3 leaves almost no viscous damping; the same strong forcing drives the lattice
  // out of its validity (density or Mach) before the end: exit 3 naming a step.
  TempDir tmp;
  json c = base_case();
  c["fluid"]["tau"] = 0.501;
  c["fluid"]["kinematic_viscosity"] = 0.1;
  c["fluid"]["body_force"] = json::array({0.0, 1e5});
  c["run"]["end_time"] = 0.2;
  c["run"]["output_interval"] = 0.0;
  write_text(tmp / "case.json", c.dump());
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 3) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("diverged at step "), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json"));
}

TEST(GoodInputCli, TheBaseCaseRunsAndWritesBothFiles) {
  // The rows above break a case that is itself valid: without the mistake it runs (exit 0).
  TempDir tmp;
  write_text(tmp / "case.json", base_case().dump());
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json s = json::parse(read_text(tmp / "out" / "summary.json"));
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["case"], "bad_input_base");
  EXPECT_TRUE(fs::exists(tmp / "out" / "timeseries.csv"));
}

}  // namespace
}  // namespace ibdem::test
