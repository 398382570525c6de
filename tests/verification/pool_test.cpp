// One pool of runs for the whole suite (verification/run/runner.hpp run_pool, ThreadBudget,
// ThreadFollower; verification/suite/suite.cpp run_suite): every task runs exactly once, never more
// threads than the budget are handed out, the threads of a worker that has run out of tasks go to
// the runs still going, and neither the number of jobs nor a thread count that changes during a
// run changes a result.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "tests/verification/cli_process.hpp"
#include "tests/verification/scoped_env.hpp"
#include "tests/verification/two_disk_case.hpp"
#include "verification/run/case.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/pool.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem::test {
namespace {

using namespace std::chrono_literals;

// --- ThreadBudget ---------------------------------------------------------------------------

std::vector<int> shares_of(const ThreadBudget& b) {
  std::vector<int> s;
  for (int k = 0; k < b.slots(); ++k) s.push_back(b.share(k).load());
  return s;
}

TEST(ThreadBudget, SharesSumToTheTotalDifferByAtMostOneAndNeverShrinkAsWorkersRetire) {
  std::mt19937 rng(7);
  for (int total = 1; total <= 9; ++total)
    for (int slots = 1; slots <= total; ++slots)
      for (int trial = 0; trial < 6; ++trial) {
        ThreadBudget b(total, slots);
        ASSERT_EQ(b.slots(), slots);
        ASSERT_EQ(b.working(), slots);
        ASSERT_EQ(b.sum_of_shares(), total);
        std::vector<int> retire_order(slots);
        std::iota(retire_order.begin(), retire_order.end(), 0);
        std::shuffle(retire_order.begin(), retire_order.end(), rng);
        std::vector<int> before = shares_of(b);
        for (std::size_t n = 0; n < retire_order.size(); ++n) {
          b.retire(retire_order[n]);
          b.retire(retire_order[n]);  // a second retirement hands out nothing more
          const std::vector<int> now = shares_of(b);
          const bool any_left = n + 1 < retire_order.size();
          EXPECT_EQ(b.sum_of_shares(), any_left ? total : 0) << "total " << total << ", slots " << slots;
          int lo = total, hi = 0;
          for (int k = 0; k < slots; ++k) {
            if (now[k] == 0) continue;  // retired
            EXPECT_GE(now[k], before[k]) << "a working slot lost threads";
            EXPECT_GE(now[k], 1);
            lo = std::min(lo, now[k]);
            hi = std::max(hi, now[k]);
          }
          if (any_left) {
            EXPECT_LE(hi - lo, 1) << "unbalanced shares";
          }
          before = now;
        }
        EXPECT_EQ(b.working(), 0);
      }
}

TEST(ThreadBudget, MoreSlotsThanThreadsAreCappedAtOneThreadEach) {
  ThreadBudget b(2, 5);
  EXPECT_EQ(b.slots(), 2);
  EXPECT_EQ(shares_of(b), (std::vector<int>{1, 1}));
  EXPECT_EQ(pool_workers(5, 2, 10), 2);
  EXPECT_EQ(pool_workers(4, 8, 3), 3);
  EXPECT_EQ(pool_workers(0, 8, 3), 1);
  EXPECT_EQ(pool_workers(2, 2, 0), 1);
}

// --- run_pool -------------------------------------------------------------------------------

// A task that "uses" its share as a run would: takes the threads it is given, follows its share
// for a while, then gives its threads back. in_use counts the threads held by all tasks.
struct Usage {
  std::atomic<int> in_use{0}, peak{0};
  void take(int n) {
    const int now = in_use.fetch_add(n) + n;
    for (int p = peak.load(); now > p && !peak.compare_exchange_weak(p, now);) {}
  }
};

TEST(RunPool, EveryTaskRunsExactlyOnceAndTheThreadsInUseNeverExceedTheBudget) {
  for (const auto& setting : std::vector<std::pair<int, int>>{{1, 1}, {2, 2}, {3, 4}, {4, 3}, {8, 8}}) {
    const int jobs = setting.first, threads = setting.second;
    const std::size_t n = 60;
    std::vector<std::atomic<int>> count(n);
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(jobs * 31 + threads));
    Usage usage;
    std::atomic<int> last_share{0};
    std::mutex mutex;
    std::vector<std::size_t> started;
    run_pool(order, jobs, threads, [&](std::size_t i, const std::atomic<int>& share) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        started.push_back(i);
      }
      ++count[i];
      int held = share.load(std::memory_order_acquire);
      usage.take(held);
      // The task taken last runs long, so that the others run out of work while it goes on: at
      // least 100 ms, then until it holds every thread (at most 10 s).
      const bool last = i == order.back();
      const auto start = std::chrono::steady_clock::now();
      for (;;) {
        const int now = share.load(std::memory_order_acquire);
        if (now != held) usage.take(now - held), held = now;
        const auto elapsed = std::chrono::steady_clock::now() - start;
        if (!last && elapsed >= 2ms) break;
        if (last && ((elapsed >= 100ms && held == threads) || elapsed >= 10s)) break;
        std::this_thread::sleep_for(200us);
      }
      if (i == order.back()) last_share = held;
      usage.take(-held);
    });
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(count[i].load(), 1) << "task " << i;
    EXPECT_LE(usage.peak.load(), threads) << jobs << " jobs, " << threads << " threads";
    EXPECT_EQ(usage.in_use.load(), 0);
    // Once every other worker has retired, the last task holds every thread of the budget.
    EXPECT_EQ(last_share.load(), threads) << jobs << " jobs, " << threads << " threads";
    // With one worker the tasks run in the order given.
    if (pool_workers(jobs, threads, n) == 1) {
      EXPECT_EQ(started, order);
    }
  }
}

TEST(RunPool, AnExceptionIsRethrownAfterTheJoinAndNoNewTaskStarts) {
  std::vector<std::size_t> order(50);
  std::iota(order.begin(), order.end(), 0);
  std::atomic<int> ran{0};
  EXPECT_THROW(run_pool(order, 2, 2,
                        [&](std::size_t i, const std::atomic<int>&) {
                          ++ran;
                          if (i == 3) throw std::runtime_error("task 3");
                          std::this_thread::sleep_for(5ms);
                        }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 50);
}

TEST(RunPool, NoTaskStartsOnceAStopIsRequested) {
  std::vector<std::size_t> order(10);
  std::iota(order.begin(), order.end(), 0);
  std::atomic<int> ran{0};
  request_stop(15);
  run_pool(order, 2, 2, [&](std::size_t, const std::atomic<int>&) { ++ran; });
  clear_stop_request();
  EXPECT_EQ(ran.load(), 0);
}

// --- ThreadFollower -------------------------------------------------------------------------

TEST(ThreadFollower, SetsTheThreadCountOfItsOwnThreadWhenTheShareChanges) {
  std::thread t([] {
    omp_set_num_threads(1);
    std::atomic<int> share{1};
    ThreadFollower f(&share);
    f.poll(1);
    EXPECT_EQ(omp_get_max_threads(), 1);
    EXPECT_TRUE(f.changes().empty());
    share = 3;
    f.poll(7);
    EXPECT_EQ(omp_get_max_threads(), 3);
    share = 2;
    f.poll(9);
    EXPECT_EQ(omp_get_max_threads(), 2);
    EXPECT_EQ(f.max_threads(), 3);
    EXPECT_EQ(f.changes(), json::parse(R"([{"step": 7, "threads": 3}, {"step": 9, "threads": 2}])"));
  });
  t.join();
  ThreadFollower none(nullptr);
  const int before = omp_get_max_threads();
  none.poll(1);
  EXPECT_EQ(omp_get_max_threads(), before);
  EXPECT_TRUE(none.changes().empty());
}

// --- Results do not depend on the thread count ------------------------------------------------

struct Outputs {
  std::string summary, csv;
  json performance;
};

// One run in this process: a fixed thread count, or a share that another thread switches between
// 1 and 2 every 2 ms while the run goes on (what a pool's budget does, only far more often).
Outputs run_with(const json& doc, const fs::path& dir, int threads, bool toggle) {
  const CaseSpec c = parse_case(doc);
  RunOptions opt{dir, threads, false};
  std::atomic<int> share{1};
  std::atomic<bool> done{false};
  std::thread toggler;
  if (toggle) {
    opt.thread_share = &share;
    toggler = std::thread([&] {
      while (!done) {
        std::this_thread::sleep_for(2ms);
        share = 3 - share.load();
      }
    });
  }
  Outputs o;
  std::thread runner([&] { o.performance = run_case(c, opt)["performance"]; });  // its own OpenMP settings
  runner.join();
  done = true;
  if (toggler.joinable()) toggler.join();
  o.summary = summary_without_performance(dir / "summary.json");
  o.csv = read_text(dir / "timeseries.csv");
  return o;
}

void expect_independent_of_threads(const json& doc) {
  TempDir tmp;
  const Outputs one = run_with(doc, tmp / "one", 1, false);
  const Outputs two = run_with(doc, tmp / "two", 2, false);
  const Outputs changing = run_with(doc, tmp / "changing", 0, true);
  EXPECT_EQ(one.performance["threads"], 1);
  EXPECT_EQ(two.performance["threads"], 2);
  // The lattice update is the only parallel loop, a node's update does not depend on the thread
  // that does it and no reduction runs in parallel: the outputs are the same to the last bit.
  EXPECT_EQ(two.summary, one.summary);
  EXPECT_EQ(two.csv, one.csv);
  EXPECT_EQ(changing.summary, one.summary);
  EXPECT_EQ(changing.csv, one.csv);
  ASSERT_TRUE(changing.performance.contains("thread_changes")) << "the run never saw its share change";
  EXPECT_EQ(changing.performance["threads"], 2);
}

TEST(ThreadIndependence, FluidRunTaylorGreen) {
  json c = source_case("taylor_green.json");
  c["domain"]["cells_across_width"] = 128;
  expect_independent_of_threads(c);
}

TEST(ThreadIndependence, ObstacleRunCylinderDrag) {
  // 10 cells per diameter, the first 1.5 s of the inflow ramp (about 600 steps).
  json c = source_case("cylinder_drag.json");
  c["domain"]["cells_across_width"] = 220;
  c["run"]["end_time"] = 1.5;
  expect_independent_of_threads(c);
}

TEST(ThreadIndependence, CoupledRunTwoDisksThroughAContact) {
  // The two disks collide over lattice steps 3-4 (with friction), then settle together.
  json c = two_disk_collision_case(0.15);
  c["name"] = "dkt_threads";
  expect_independent_of_threads(c);
}

// --- The suite: results do not depend on --jobs -----------------------------------------------


// results.json without what measures time (the suite's elapsed time and date, each benchmark's
// run seconds and MLUPS, each run's performance section) and without the thread setting.
json without_timings(json r) {
  for (const char* k : {"wall_seconds", "date", "threads"}) r["meta"].erase(k);  // threads: a setting
  for (auto& b : r["benchmarks"]) {
    b.erase("run_seconds");
    b.erase("mean_mlups");
    for (auto& run : b["runs"])
      if (run.contains("summary")) run["summary"].erase("performance");
  }
  return r;
}

TEST(SuitePool, ResultsDoNotDependOnTheNumberOfJobsAndEveryRunHasItsSummary) {
  // A source tree of its own: three benchmarks of the suite (fluid sweeps of unequal work, so
  // that the queue of two jobs runs them in another order than one job does, and dry runs) and
  // one whose second run has a key no case knows (a run that fails as bad input).
  TempDir src;
  const fs::path real = IBDEM_SOURCE_DIR;
  fs::create_directories(src / "verification" / "benchmarks");
  fs::create_directory_symlink(real / "verification" / "cases", src / "verification" / "cases");
  fs::create_directory_symlink(real / "reference_data", src / "reference_data");
  for (const char* b : {"taylor_green.json", "poiseuille.json", "dry_elastic.json"})
    fs::copy_file(real / "verification" / "benchmarks" / b, src / "verification" / "benchmarks" / b);
  write_text(src / "verification" / "benchmarks" / "bad_run.json", R"json({
    "name": "bad_run", "id": "T1", "order": 1, "case": "taylor_green.json",
    "variants": { "verification": { "runs": [
      { "label": "fine", "set": { "domain.cells_across_width": 16 } },
      { "label": "unknown key", "set": { "domain.no_such_key": 1 } } ] } },
    "checks": [ { "id": "decay", "type": "bound", "metric": "metrics.velocity_decay_rate", "min": 0 } ]
  })json");
  const ScopedEnv no_figures("IBDEM_PYTHON", "");

  TempDir out;
  auto run = [&](int jobs, int threads, const std::string& sub) {
    SuiteOptions opt;
    opt.source_dir = src.path();
    opt.out_dir = out / sub;
    opt.threads = threads;
    opt.jobs = jobs;
    return run_suite(opt);
  };
  const json serial = run(1, 1, "serial");
  const json pooled = run(2, 2, "pooled");
  const json wide = run(5, 3, "wide");

  ASSERT_EQ(serial["benchmarks"].size(), 4u);
  for (const auto& b : serial["benchmarks"]) {
    // As many runs as the benchmark's verification variant expands to.
    const json doc = json::parse(read_text(src / "verification" / "benchmarks" / (b["name"].get<std::string>() + ".json")));
    const json& v = doc["variants"]["verification"];
    const std::size_t expected = v.contains("runs") ? v["runs"].size() : v.contains("sweep") ? v["sweep"]["values"].size() : 1;
    EXPECT_EQ(b["runs"].size(), expected) << b["name"];
    EXPECT_TRUE(b.contains("run_seconds"));
    EXPECT_FALSE(b.contains("wall_seconds"));
    for (const auto& r : b["runs"]) {
      if (r["label"] == "unknown key") {
        EXPECT_FALSE(r.contains("summary"));
        EXPECT_NE(r.value("error", "").find("domain.no_such_key"), std::string::npos) << r.dump();
      } else {
        EXPECT_TRUE(r.contains("summary")) << b["name"] << " " << r["label"];
        EXPECT_TRUE(fs::exists(out / "serial" / r["dir"].get<std::string>() / "summary.json"));
      }
    }
  }
  EXPECT_FALSE(serial["passed"].get<bool>());  // the bad run fails its benchmark
  EXPECT_EQ(without_timings(pooled).dump(1), without_timings(serial).dump(1));
  EXPECT_EQ(without_timings(wide).dump(1), without_timings(serial).dump(1));
  // The report is written from the same results.
  EXPECT_NE(read_text(out / "pooled" / "VALIDATION.md").find("s of run time"), std::string::npos);
}

}  // namespace
}  // namespace ibdem::test
