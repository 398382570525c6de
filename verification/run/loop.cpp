#include "verification/run/loop.hpp"

#include "verification/run/errors.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

long run_time_loop(Simulation& sim, long first, long last, const std::vector<Observer*>& observers) {
  for (long step = first; step <= last; ++step) {
    sim.advance(step);
    note_step(step);
    try {
      for (Observer* o : observers) o->after_step(step, last);
    } catch (const Interrupted&) {
      for (Observer* o : observers) o->interrupted(step);
      throw;
    }
    for (const Observer* o : observers)
      if (o->wants_stop()) return step;
  }
  return last;
}

}  // namespace ibdem
