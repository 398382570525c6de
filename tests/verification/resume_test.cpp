// Restart of a run (run.checkpoint_interval, ibdem run --resume; verification/run/coupled_run.cpp,
// and lattice_loop.hpp for spheres): a coupled two-disk run, or settling spheres, stopped part-way
// and resumed writes the same timeseries.csv, field snapshots and summary.json (apart from
// wall-clock timings) as one that ran straight through,
// stopped during an active contact and after it; SIGTERM keeps a checkpoint to resume from; a
// changed case, a corrupt or missing checkpoint and unsupported cases are refused with exit 2.
//
// Test hook: IBDEM_STOP_AT_STEP=K makes the coupled runner act as if SIGTERM arrived during step
// K, so that a run can be stopped at a chosen step (a real SIGTERM is tested too).

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <utility>

#include "tests/verification/cli_process.hpp"
#include "tests/verification/scoped_env.hpp"
#include "tests/verification/two_disk_case.hpp"

namespace ibdem::test {
namespace {

using namespace std::chrono_literals;

// two_disk_collision_case with field snapshots before and after the stops and checkpoints.
json two_disk_case(double end_time, double checkpoint_interval) {
  json c = two_disk_collision_case(end_time);
  c["name"] = "dkt_resume";
  c["run"]["field_output"] = {0.02, 0.15};
  c["run"]["checkpoint_interval"] = checkpoint_interval;
  return c;
}

constexpr double kDt = 5e-4;  // lattice time step of two_disk_case [s]

// What must repeat bit for bit: the summary without "performance" (wall-clock timings, the
// time split of the coupled step included), which differs between any two runs, resumed or not.
std::string deterministic_summary(const fs::path& file) {
  json s = json::parse(read_text(file));
  EXPECT_TRUE(s.contains("performance"));
  EXPECT_FALSE(s.contains("timing")) << "wall-clock timings outside \"performance\"";
  s.erase("performance");
  return s.dump(1);
}


std::vector<std::string> run_args(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"run", "case.json", "--out", out, "--quiet", "--threads", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

RunResult run_stopping_at(long step, const std::vector<std::string>& args, const fs::path& cwd) {
  ScopedEnv env("IBDEM_STOP_AT_STEP", std::to_string(step));
  return run_ibdem(args, cwd);
}

void expect_same_outputs(const fs::path& straight, const fs::path& resumed) {
  EXPECT_EQ(read_text(resumed / "timeseries.csv"), read_text(straight / "timeseries.csv"));
  EXPECT_EQ(deterministic_summary(resumed / "summary.json"), deterministic_summary(straight / "summary.json"));
  ASSERT_EQ(fs::exists(resumed / "fields"), fs::exists(straight / "fields"));
  if (!fs::exists(straight / "fields")) return;  // a runner without field output (B5's array)
  for (const auto& e : fs::directory_iterator(straight / "fields")) {
    const fs::path other = resumed / "fields" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(read_text(other), read_text(e.path())) << e.path().filename();
  }
}

TEST(Resume, StoppedDuringAndAfterAContactAndResumedRepeatsTheStraightRun) {
  TempDir tmp;
  write_text(tmp / "case.json", two_disk_case(0.2, 0.05).dump(1));

  const RunResult straight = run_ibdem(run_args("straight"), tmp.path());
  ASSERT_EQ(straight.status.code, 0) << straight.err;
  // The premise: the first stop (after step 3) falls inside the disks' contact.
  const json s = json::parse(read_text(tmp / "straight" / "summary.json"));
  ASSERT_EQ(s["contacts"].size(), 1u) << s["contacts"].dump();
  const json& contact = s["contacts"][0];
  ASSERT_EQ(contact["bodies"], json::array({0, 1}));
  ASSERT_LT(contact["first_time"].get<double>(), 3 * kDt);
  ASSERT_GT(contact["last_time"].get<double>(), 3 * kDt);
  ASSERT_TRUE(fs::exists(tmp / "straight" / "fields" / "field_0001.vti"));

  // Stop 1: during the contact (tangential spring loaded), before the first snapshot.
  const RunResult first = run_stopping_at(3, run_args("parts"), tmp.path());
  ASSERT_EQ(first.status.code, 4) << first.err;
  EXPECT_NE(first.err.find("checkpoint of step 3"), std::string::npos) << first.err;
  EXPECT_TRUE(fs::exists(tmp / "parts" / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(tmp / "parts" / "summary.json"));

  // Stop 2: a resumed run, stopped after two periodic checkpoints and the first snapshot.
  const RunResult second = run_stopping_at(250, run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(second.status.code, 4) << second.err;
  EXPECT_NE(second.err.find("checkpoint of step 250"), std::string::npos) << second.err;
  EXPECT_FALSE(fs::exists(tmp / "parts" / "summary.json"));

  // The last part: a stop requested at step 100 must never come, since the run continues from
  // step 251 (a run that started afresh would stop there with exit code 4).
  const RunResult last = run_stopping_at(100, run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(last.status.code, 0) << last.err;
  expect_same_outputs(tmp / "straight", tmp / "parts");
}

TEST(Resume, SigtermKeepsACheckpointThatResumesToTheStraightRun) {
  TempDir tmp;
  // 2000 steps, a checkpoint every 100: the signal comes at about 5 % of the run.
  write_text(tmp / "case.json", two_disk_case(1.0, 0.05).dump(1));
  const RunResult straight = run_ibdem(run_args("straight"), tmp.path());
  ASSERT_EQ(straight.status.code, 0) << straight.err;

  fs::create_directories(tmp / ".io");
  Child child(run_args("parts"), tmp.path(), tmp / ".io");
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!fs::exists(tmp / "parts" / "checkpoint.bin") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(2ms);
  child.signal(SIGTERM);
  const ExitStatus st = child.wait();
  ASSERT_EQ(st.code, 4) << "the run ended before the signal, or did not stop: " << child.err();
  EXPECT_NE(child.err().find("checkpoint of step"), std::string::npos) << child.err();
  EXPECT_FALSE(fs::exists(tmp / "parts" / "summary.json"));
  ASSERT_TRUE(fs::exists(tmp / "parts" / "checkpoint.bin"));

  const RunResult resumed = run_ibdem(run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(resumed.status.code, 0) << resumed.err;
  expect_same_outputs(tmp / "straight", tmp / "parts");
}

// More than 16 disks (contacts.csv instead of overlap columns, speeds sampled at the output
// times) with the momentum-budget and suspension analyses: the E1 array of 6 x 10 disks, moved
// down onto the floor so that contacts are active at the stops.
TEST(Resume, ManyDiskRunWithItsAnalysesResumesToTheStraightRun) {
  TempDir tmp;
  json c = json::parse(read_text(fs::path(IBDEM_SOURCE_DIR) / "verification/cases/many_disks_small.json"));
  double y_min = 1e9;
  for (const auto& p : c["particles"]) y_min = std::min(y_min, p["position"][1].get<double>());
  const double drop = y_min - 0.5 * c["particles"][0]["diameter"].get<double>();
  for (auto& p : c["particles"]) p["position"][1] = p["position"][1].get<double>() - drop;
  c["run"]["end_time"] = 0.2;
  c["run"]["output_interval"] = 0.01;
  c["run"]["field_output"] = {0.02, 0.15};
  c["run"]["checkpoint_interval"] = 0.05;
  write_text(tmp / "case.json", c.dump(1));
  const RunResult straight = run_ibdem(run_args("straight"), tmp.path());
  ASSERT_EQ(straight.status.code, 0) << straight.err;
  const std::string contacts = read_text(tmp / "straight" / "contacts.csv");
  ASSERT_GT(lines_of(contacts).size(), 100u) << "the premise: contacts at every output time";
  ASSERT_TRUE(fs::exists(tmp / "straight" / "fields" / "disks_0001.csv"));
  const json m = json::parse(read_text(tmp / "straight" / "summary.json"))["metrics"];
  ASSERT_TRUE(m.contains("momentum_budget_residual") && m.contains("max_contacts")) << m.dump();

  ASSERT_EQ(run_stopping_at(30, run_args("parts"), tmp.path()).status.code, 4);
  ASSERT_EQ(run_stopping_at(250, run_args("parts", {"--resume"}), tmp.path()).status.code, 4);
  const RunResult rest = run_ibdem(run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(rest.status.code, 0) << rest.err;
  expect_same_outputs(tmp / "straight", tmp / "parts");
  EXPECT_EQ(read_text(tmp / "parts" / "contacts.csv"), contacts);
}

// One line on stderr, exit code 2, no summary.
void expect_refused(const RunResult& r, const fs::path& out, const std::string& fragment) {
  EXPECT_EQ(r.status.code, 2) << r.err;
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(Resume, TrtRunResumesToTheStraightRunAndAnotherCollisionIsRefused) {
  TempDir tmp;
  json c = two_disk_case(0.2, 0.05);
  c["fluid"]["relaxation"] = "trt";
  write_text(tmp / "case.json", c.dump(1));
  const RunResult straight = run_ibdem(run_args("straight"), tmp.path());
  ASSERT_EQ(straight.status.code, 0) << straight.err;
  ASSERT_EQ(json::parse(read_text(tmp / "straight" / "summary.json"))["lattice"]["relaxation"], "trt");
  ASSERT_EQ(run_stopping_at(3, run_args("parts"), tmp.path()).status.code, 4);
  expect_refused(run_ibdem(run_args("parts", {"--resume", "--set", "fluid.relaxation=bgk"}), tmp.path()),
                 tmp / "parts", "fluid.relaxation: the case differs");
  const RunResult rest = run_ibdem(run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(rest.status.code, 0) << rest.err;
  expect_same_outputs(tmp / "straight", tmp / "parts");
}

TEST(Resume, AnotherCaseIsRefusedNamingTheKeyButTheCheckpointIntervalMayChange) {
  TempDir tmp;
  write_text(tmp / "case.json", two_disk_case(0.2, 0.05).dump(1));
  ASSERT_EQ(run_stopping_at(3, run_args("parts"), tmp.path()).status.code, 4);
  expect_refused(run_ibdem(run_args("parts", {"--resume", "--set", "particles.0.density=1.02"}), tmp.path()),
                 tmp / "parts", "particles.0.density: the case differs from the checkpointed one");
  expect_refused(run_ibdem(run_args("parts", {"--resume", "--set", "run.end_time=0.3"}), tmp.path()),
                 tmp / "parts", "run.end_time: the case differs");
  expect_refused(run_ibdem(run_args("parts", {"--resume", "--set", "contact.friction=0.2"}), tmp.path()),
                 tmp / "parts", "contact.friction: the case differs");
  // The refusals left the checkpoint as it was: it still resumes, with another interval.
  const RunResult r = run_ibdem(run_args("parts", {"--resume", "--set", "run.checkpoint_interval=0.1"}), tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
}

TEST(Resume, CorruptTruncatedOrMissingCheckpointIsRefused) {
  TempDir tmp;
  write_text(tmp / "case.json", two_disk_case(0.2, 0.05).dump(1));
  ASSERT_EQ(run_stopping_at(3, run_args("parts"), tmp.path()).status.code, 4);
  const fs::path ck = tmp / "parts" / "checkpoint.bin";
  const std::string good = read_text(ck);
  ASSERT_GT(good.size(), 1000u);

  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  write_text(ck, flipped);
  expect_refused(run_ibdem(run_args("parts", {"--resume"}), tmp.path()), tmp / "parts", "checksum mismatch");

  write_text(ck, good.substr(0, good.size() / 3));
  expect_refused(run_ibdem(run_args("parts", {"--resume"}), tmp.path()), tmp / "parts", "truncated");

  write_text(ck, "not a checkpoint at all");
  expect_refused(run_ibdem(run_args("parts", {"--resume"}), tmp.path()), tmp / "parts", "wrong magic");

  expect_refused(run_ibdem(run_args("elsewhere", {"--resume"}), tmp.path()), tmp / "elsewhere",
                 "--resume: no checkpoint in elsewhere");
}

// Runs tmp/case.json straight through and in parts: stopped at each of `stops` (the first
// afresh, the others resumed; each ends with exit 4, the checkpoint of its step and no summary),
// then resumed to the end with a stop requested at `never`, a step before the last stop that a
// resumed run does not pass again; the parts must repeat the straight run.
void expect_parts_repeat_straight(const TempDir& tmp, const std::vector<long>& stops, long never) {
  const RunResult straight = run_ibdem(run_args("straight"), tmp.path());
  ASSERT_EQ(straight.status.code, 0) << straight.err;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const RunResult part = run_stopping_at(stops[k], run_args("parts", k == 0 ? std::vector<std::string>{}
                                                                                : std::vector<std::string>{"--resume"}),
                                           tmp.path());
    ASSERT_EQ(part.status.code, 4) << part.err;
    EXPECT_NE(part.err.find("checkpoint of step " + std::to_string(stops[k])), std::string::npos) << part.err;
    EXPECT_FALSE(fs::exists(tmp / "parts" / "summary.json"));
  }
  const RunResult last = run_stopping_at(never, run_args("parts", {"--resume"}), tmp.path());
  ASSERT_EQ(last.status.code, 0) << last.err;
  expect_same_outputs(tmp / "straight", tmp / "parts");
}

// Spheres (verification/run/lattice_loop.hpp's checkpoints, the settling runner's state): S7's
// pair thrown together, stopped during the pair's contact (step 9) and after it and the first
// snapshot (step 40); one sphere falling in S6's box.
json sphere_pair_case() {
  json c = json::parse(read_text(fs::path(IBDEM_SOURCE_DIR) / "verification/cases/sphere_pair.json"));
  c["domain"]["cells_across_width"] = 30;
  c["domain"]["depth"] = 2.0;
  c["particles"][0]["position"] = {0.5, 0.5, 1.2};
  c["particles"][1]["position"] = {0.49, 0.5, 1.41};
  c["particles"][1]["velocity"] = {0.0, 0.0, -2.0};
  c["run"]["end_time"] = 0.15;
  c["run"]["output_interval"] = 0.005;
  c["run"]["field_output"] = {0.02, 0.12};
  c["run"]["checkpoint_interval"] = 0.0139;  // every 5 steps of 2.78e-3 s
  return c;
}

TEST(Resume, SpheresStoppedDuringAndAfterTheirContactResumeToTheStraightRun) {
  TempDir tmp;
  write_text(tmp / "case.json", sphere_pair_case().dump(1));
  expect_parts_repeat_straight(tmp, {9, 40}, 20);
  // The premise: the pair is in contact at step 9 (t = 0.025) and apart again at step 40.
  const json contact = json::parse(read_text(tmp / "straight" / "summary.json"))["contacts"].at(0);
  EXPECT_EQ(contact["bodies"], json::array({0, 1}));
  EXPECT_LT(contact["first_time"].get<double>(), 0.025);
  EXPECT_GT(contact["last_time"].get<double>(), 0.025);
  EXPECT_LT(contact["last_time"].get<double>(), 0.111);
}

TEST(Resume, OneSettlingSphereResumesToTheStraightRun) {
  TempDir tmp;
  json c = json::parse(read_text(fs::path(IBDEM_SOURCE_DIR) / "verification/cases/settling_sphere_box.json"));
  c["domain"]["cells_across_width"] = 16;
  c["run"]["end_time"] = 0.5;
  c["run"]["field_output"] = {0.4};
  c["run"]["checkpoint_interval"] = 0.1;
  write_text(tmp / "case.json", c.dump(1));
  expect_parts_repeat_straight(tmp, {30}, 10);
}

// Fluids alone (the same loop, no state beyond the lattice): B2's Taylor-Green vortex in the plane
// with its field snapshots, and S1's duct in a box.
TEST(Resume, FluidsAloneResumeToTheStraightRun) {
  {
    TempDir tmp;
    json c = source_case("taylor_green.json");  // 32 across: 103 steps of 9.77e-3 s
    c["run"]["field_output"] = {0.0, 0.5};
    c["run"]["checkpoint_interval"] = 0.1;
    write_text(tmp / "case.json", c.dump());
    expect_parts_repeat_straight(tmp, {5, 60}, 3);
  }
  {
    TempDir tmp;
    json c = source_case("duct_poiseuille.json");
    c["domain"]["cells_across_width"] = 13;
    c["domain"]["depth"] = 0.46153846153846156;
    c["run"]["end_time"] = 1.0;
    c["run"]["field_output"] = {0.5};
    c["run"]["checkpoint_interval"] = 0.1;  // 169 steps of 5.9e-3 s
    write_text(tmp / "case.json", c.dump());
    expect_parts_repeat_straight(tmp, {7}, 2);
  }
}

// Bodies held near a wall (S3, the same loop with the forcing of markers that do not move): the
// sphere in a box and the disk in the plane.
TEST(Resume, BodiesHeldNearAWallResumeToTheStraightRun) {
  {
    TempDir tmp;
    json c = source_case("sphere_wall.json");
    c["domain"]["cells_across_width"] = 24;
    c["run"]["end_time"] = 0.3;
    c["run"]["field_output"] = {0.2};
    c["run"]["checkpoint_interval"] = 0.05;
    write_text(tmp / "case.json", c.dump());
    expect_parts_repeat_straight(tmp, {11}, 4);
  }
  {
    TempDir tmp;
    json c = source_case("disk_wall.json");
    c["run"]["end_time"] = 0.02;
    c["run"]["field_output"] = {0.01};
    c["run"]["checkpoint_interval"] = 0.005;
    write_text(tmp / "case.json", c.dump());
    expect_parts_repeat_straight(tmp, {9}, 3);
  }
}

// B3's circles (the lattice loop, the rows with their own forcing) and B5's disk held in its array
// (the coupled solver, its own loop), stopped twice each, the second time after a row.
TEST(Resume, HeldCirclesAndTheArraysDiskResumeToTheStraightRun) {
  // 512 and 2048 steps, a row every 102 and 410: the second stop after the first row.
  for (const auto& [name, stop] : {std::pair<std::string, long>{"circular_couette.json", 150},
                                   std::pair<std::string, long>{"periodic_array.json", 600}}) {
    TempDir tmp;
    json c = source_case(name);
    c["run"].update({{"end_time", 0.5}, {"output_interval", 0.1}, {"checkpoint_interval", 0.05}});
    if (name == "circular_couette.json") c["run"]["field_output"] = {0.2};  // B5's runner writes no fields
    write_text(tmp / "case.json", c.dump());
    expect_parts_repeat_straight(tmp, {7, stop}, 3);
  }
}

// B4's channel (its own loop: the inflow ramp, the averaging windows, the steady stop): stopped
// during the ramp (step 100 of 208) and after it, inside the first window (step 1500).
TEST(Resume, CylinderDragStoppedDuringAndAfterTheRampResumesToTheStraightRun) {
  TempDir tmp;
  json c = source_case("cylinder_drag.json");
  c["domain"]["cells_across_width"] = 220;  // 3114 steps of 9.6e-4 s
  c["fluid"]["inlet"]["ramp_time"] = 0.2;
  c["run"]["end_time"] = 3.0;
  c["run"]["steady_tolerance"] = 0.05;
  c["run"]["checkpoint_interval"] = 0.1;
  write_text(tmp / "case.json", c.dump());
  expect_parts_repeat_straight(tmp, {100, 1500}, 50);
  const json m = json::parse(read_text(tmp / "straight" / "summary.json"))["metrics"];
  EXPECT_TRUE(m["drag_coefficient"].is_number()) << "no averaging window completed: the premise fails";
}

TEST(Resume, CasesWithoutCheckpointsAreRefused) {
  TempDir tmp;
  write_text(tmp / "case.json", source_case("dry_head_on.json").dump());  // no fluid
  expect_refused(run_ibdem(run_args("out", {"--resume"}), tmp.path()), tmp / "out",
                 "--resume: checkpoints are supported for every case with a fluid");
  expect_refused(run_ibdem(run_args("out", {"--set", "run.checkpoint_interval=0.5"}), tmp.path()), tmp / "out",
                 "run.checkpoint_interval: checkpoints are supported for every case with a fluid");
  // Out of range.
  write_text(tmp / "case.json", two_disk_case(0.2, 0.05).dump(1));
  expect_refused(run_ibdem(run_args("out", {"--set", "run.checkpoint_interval=-1"}), tmp.path()), tmp / "out",
                 "run.checkpoint_interval: is -1, allowed >= 0");
  expect_refused(run_ibdem(run_args("out", {"--set", "run.checkpoint_interval=\"x\""}), tmp.path()), tmp / "out",
                 "run.checkpoint_interval: must be a number, allowed >= 0");
  // An option of run only.
  const RunResult v = run_ibdem({"verify", "--resume", "--out", "v"}, tmp.path());
  EXPECT_EQ(v.status.code, 2) << v.err;
  EXPECT_NE(v.err.find("--resume: is an option of ibdem run only"), std::string::npos) << v.err;
}

}  // namespace
}  // namespace ibdem::test
