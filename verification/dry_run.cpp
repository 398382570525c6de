#include "verification/errors.hpp"
#include "verification/references.hpp"
#include "verification/runner.hpp"

namespace ibdem {
RunOutput run_dry(const CaseSpec&, Progress&) { throw InputError("fluid", "dry cases are not available yet"); }
void register_collision_references(std::map<std::string, std::pair<AnalyticFunction, std::string>>&) {}
}  // namespace ibdem
