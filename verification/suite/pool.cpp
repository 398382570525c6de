#include "verification/suite/pool.hpp"

#include <algorithm>
#include <exception>
#include <thread>

#include "verification/run/runner.hpp"

namespace ibdem {

ThreadBudget::ThreadBudget(int total, int slots)
    : total_(std::max(1, total)), slots_(std::clamp(slots, 1, std::max(1, total))),
      shares_(new std::atomic<int>[static_cast<std::size_t>(slots_)]) {
  for (int k = 0; k < slots_; ++k)
    shares_[k].store(total_ / slots_ + (k < total_ % slots_ ? 1 : 0), std::memory_order_relaxed);
}

void ThreadBudget::retire(int slot) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::atomic<int>& mine = shares_[static_cast<std::size_t>(slot)];
  int freed = mine.load(std::memory_order_relaxed);
  if (freed == 0) return;  // retired already
  mine.store(0, std::memory_order_release);
  // One thread at a time to the working slot with the fewest (the lowest index on a tie).
  while (freed > 0) {
    int best = -1;
    for (int k = 0; k < slots_; ++k) {
      const int n = shares_[k].load(std::memory_order_relaxed);
      if (n > 0 && (best < 0 || n < shares_[best].load(std::memory_order_relaxed))) best = k;
    }
    if (best < 0) return;  // nobody left to hand them to
    shares_[best].fetch_add(1, std::memory_order_release);
    --freed;
  }
}

int ThreadBudget::working() const {
  std::lock_guard<std::mutex> lock(mutex_);
  int n = 0;
  for (int k = 0; k < slots_; ++k) n += shares_[k].load(std::memory_order_relaxed) > 0;
  return n;
}

int ThreadBudget::sum_of_shares() const {
  std::lock_guard<std::mutex> lock(mutex_);
  int n = 0;
  for (int k = 0; k < slots_; ++k) n += shares_[k].load(std::memory_order_relaxed);
  return n;
}

int pool_workers(int jobs, int threads, std::size_t tasks) {
  const std::size_t cap = std::min<std::size_t>(tasks, static_cast<std::size_t>(std::max(1, threads)));
  return std::clamp(jobs, 1, static_cast<int>(std::max<std::size_t>(1, cap)));
}

std::vector<std::size_t> pool_order(const std::vector<double>& work, int workers) {
  std::vector<std::size_t> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (workers > 1)
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return work[a] > work[b]; });
  return order;
}

void run_pool(const std::vector<std::size_t>& order, int jobs, int threads,
              const std::function<void(std::size_t, const std::atomic<int>&)>& task) {
  if (order.empty()) return;
  threads = std::max(1, threads);
  const int workers = pool_workers(jobs, threads, order.size());
  ThreadBudget budget(threads, workers);
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&](int slot) {
    try {
      for (std::size_t i; !stop_requested() && (i = next++) < order.size();) task(order[i], budget.share(slot));
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = order.size();  // the others take no new task
    }
    budget.retire(slot);
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < workers; ++j) pool.emplace_back(worker, j);
  worker(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ibdem
