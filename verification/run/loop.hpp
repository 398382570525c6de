#pragma once
// The one time loop of every kind of run (fluid only, immersed bodies, coupled, dry DEM): a
// Simulation advances one step at a time; after each step the loop calls its observers in the
// order they were given (time series, field snapshots, analyses, health checks, checkpoints,
// progress and the stop-signal check). An observer decides itself at which steps it acts
// (`Every`); one may end the run early (a steady state), and each is told when a stop request
// interrupts the run, before the loop rethrows it.

#include <functional>
#include <set>
#include <vector>

namespace ibdem {

class Simulation {
 public:
  virtual ~Simulation() = default;
  // From the state after step - 1 to the state after `step`.
  virtual void advance(long step) = 0;
  // Simulated (physical) time after `step`.
  virtual double time(long step) const = 0;
};

class Observer {
 public:
  virtual ~Observer() = default;
  // After `step` of a run that ends at `last` (unless an observer stops it earlier).
  virtual void after_step(long step, long last) = 0;
  // True once the run should end after this step (checked after every observer has seen it).
  virtual bool wants_stop() const { return false; }
  // The run was interrupted (Interrupted thrown by an observer) after `step`.
  virtual void interrupted(long /*step*/) {}
};

// Calls `fn(step)` every `every` steps and at the run's last step (and at a stop, if `at_stop`).
class Every : public Observer {
 public:
  Every(long every, std::function<void(long)> fn) : every_(every), fn_(std::move(fn)) {}
  void after_step(long step, long last) override {
    if (step % every_ == 0 || step == last) fn_(step);
  }

 private:
  long every_;
  std::function<void(long)> fn_;
};

// Calls `fn(step)` after every step.
class EachStep : public Observer {
 public:
  explicit EachStep(std::function<void(long)> fn) : fn_(std::move(fn)) {}
  void after_step(long step, long) override { fn_(step); }

 private:
  std::function<void(long)> fn_;
};

// Calls `fn(step)` at the given steps.
class AtSteps : public Observer {
 public:
  AtSteps(std::set<long> steps, std::function<void(long)> fn) : steps_(std::move(steps)), fn_(std::move(fn)) {}
  void after_step(long step, long) override {
    if (steps_.count(step)) fn_(step);
  }

 private:
  std::set<long> steps_;
  std::function<void(long)> fn_;
};

// Advances `sim` from step `first` to `last` (inclusive), calling every observer after each
// step; returns the last step done (earlier than `last` if an observer asked to stop).
long run_time_loop(Simulation& sim, long first, long last, const std::vector<Observer*>& observers);

}  // namespace ibdem
