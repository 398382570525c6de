#pragma once
// A pool of runs on one machine (ibdem verify/tune --jobs): workers sharing a thread budget.

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace ibdem {

// Threads shared by the workers of a pool of runs: `total` threads over `slots` workers (1 <=
// slots <= total), at least one each, the shares differing by at most one. A worker that takes
// no more runs retires; its threads go to the workers still running, one at a time to the one
// with the fewest (so a share never shrinks, and the shares of the working slots sum to `total`:
// threads are only handed on once the worker that had them is idle, never more than `total` are
// in use). A run polls its slot's share once a step (an atomic load) and follows it.
class ThreadBudget {
 public:
  ThreadBudget(int total, int slots);
  int total() const { return total_; }
  int slots() const { return slots_; }
  const std::atomic<int>& share(int slot) const { return shares_[static_cast<std::size_t>(slot)]; }
  void retire(int slot);
  int working() const;            // slots not yet retired
  int sum_of_shares() const;      // over the working slots; equals total() while any works

 private:
  int total_, slots_;
  mutable std::mutex mutex_;
  std::unique_ptr<std::atomic<int>[]> shares_;  // 0 once retired
};

// Runs task(i, share) once for every i in `order` (taken in that order) on up to `jobs` workers,
// the calling thread among them, with `threads` threads in all shared through a ThreadBudget:
// min(jobs, threads, order.size()) workers, so that no run has less than one thread and none
// more than `threads` run at once. Workers take no new task once a stop is requested. An
// exception escaping a task is rethrown once every worker has joined.
int pool_workers(int jobs, int threads, std::size_t tasks);
// The order in which a pool of `workers` takes tasks of the given estimated work: with more than
// one worker the longest first (ties keep their order), so that no long run is left alone at the
// end; with one, as given.
std::vector<std::size_t> pool_order(const std::vector<double>& work, int workers);
void run_pool(const std::vector<std::size_t>& order, int jobs, int threads,
              const std::function<void(std::size_t, const std::atomic<int>&)>& task);

}  // namespace ibdem
