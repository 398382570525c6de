#pragma once
// The ways a run ends early, each with its exit code (INTERFACE.md, tests/bad_inputs.md):
// InputError -> 2 (the case or the command line is wrong), Divergence -> 3 (the run left the
// model's validity), Interrupted -> 4 (SIGINT or SIGTERM asked the run to stop). Each carries a
// one-line message for stderr.

#include <cstdio>
#include <stdexcept>
#include <string>

namespace ibdem {

// A number as messages show it (printf %g: six significant digits).
inline std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class InputError : public std::runtime_error {
 public:
  InputError(std::string key, std::string reason)
      : std::runtime_error(key.empty() ? reason : key + ": " + reason),
        key_(std::move(key)), reason_(std::move(reason)) {}
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string key_;
  std::string reason_;
};

class Divergence : public std::runtime_error {
 public:
  Divergence(long step, double time, const std::string& what)
      : std::runtime_error("diverged at step " + std::to_string(step) + " (t = " +
                           std::to_string(time) + "): " + what),
        step_(step), time_(time) {}
  long step() const { return step_; }
  double time() const { return time_; }

 private:
  long step_;
  double time_;
};

class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, long step, double time)
      : std::runtime_error("interrupted by " + signal_name(signal) + " at step " + std::to_string(step) +
                           " (t = " + std::to_string(time) + "); no summary written"),
        signal_(signal), step_(step) {}
  // Between runs (a suite or a sweep stops before its next run).
  explicit Interrupted(int signal)
      : std::runtime_error("interrupted by " + signal_name(signal) + "; no further runs, no report written"),
        signal_(signal), step_(-1) {}
  int signal() const { return signal_; }
  long step() const { return step_; }

 private:
  static std::string signal_name(int s) {
    if (s == 2) return "SIGINT";
    if (s == 15) return "SIGTERM";
    return "signal " + std::to_string(s);
  }
  int signal_;
  long step_;
};

// A rank other than the root of a run on several processes ends because the root's run ended
// with `code` (the root says why, on its own stderr): the other ranks exit with the same code and
// say nothing.
class RankStopped : public std::runtime_error {
 public:
  explicit RankStopped(int code) : std::runtime_error("the root rank ended the run"), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

namespace exit_code {
inline constexpr int ok = 0;
inline constexpr int check_failed = 1;
inline constexpr int bad_input = 2;
inline constexpr int diverged = 3;
inline constexpr int interrupted = 4;
inline constexpr int rank_lost = 5;  // a run on several processes lost one (runner.cpp)
}  // namespace exit_code

}  // namespace ibdem
