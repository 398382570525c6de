#pragma once
// A progress bar on stderr: simulated time, steps per second and ETA. Drawn only when asked
// (stderr is a terminal and --quiet was not given) and only once the run has lasted a second.
// Every update also polls for a stop request (SIGINT, SIGTERM; runner.hpp), so that a runner
// that reports its progress once a step stops cleanly: update() throws Interrupted. Call it
// from the step loop, outside parallel regions. A run of a pool also follows its thread share
// there (follow_threads; runner.hpp ThreadFollower).

#include <chrono>
#include <cstdio>
#include <string>

#include "verification/run/runner.hpp"

namespace ibdem {

class Progress {
 public:
  Progress(bool enabled, double end_time, std::string label)
      : enabled_(enabled), end_time_(end_time), label_(std::move(label)),
        start_(std::chrono::steady_clock::now()), last_(start_) {}
  ~Progress() { finish(); }

  void follow_threads(ThreadFollower* threads) { threads_ = threads; }

  void update(double t, long step) {
    throw_if_stop_requested(step, t);
    if (threads_) threads_->poll(step);
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200)) return;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 1.0) return;
    last_ = now;
    drawn_ = true;
    const double frac = end_time_ > 0 ? std::min(1.0, t / end_time_) : 0.0;
    const int width = 30;
    const int filled = static_cast<int>(frac * width);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    const double rate = step / elapsed;
    const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    std::fprintf(stderr, "\r%s [%s] %5.1f%%  t = %.4g / %.4g  %.0f steps/s  ETA %.0f s   ",
                 label_.c_str(), bar.c_str(), 100.0 * frac, t, end_time_, rate, eta);
    std::fflush(stderr);
  }
  void finish() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  bool enabled_;
  double end_time_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
  ThreadFollower* threads_ = nullptr;
};

}  // namespace ibdem
