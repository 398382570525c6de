#include "verification/errors.hpp"
#include "verification/fluid_setup.hpp"

namespace ibdem {
RunOutput run_coupled(const CaseSpec&, Progress&) {
  throw InputError("particles", "fluid cases with particles are not available yet");
}
}  // namespace ibdem
