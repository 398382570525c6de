// The analytical references a benchmark may name ({"analytic": NAME}), each a function of the
// resolved case document, with the citation the report prints beside it.

#include "verification/analytic/fluid.hpp"
#include "verification/json_io.hpp"
#include "verification/references.hpp"

namespace ibdem {

namespace {
double at(const json& c, const std::string& path, double fallback = 0.0) {
  const json* v = find_path(c, path);
  return v && v->is_number() ? v->get<double>() : fallback;
}
}  // namespace

void register_collision_references(std::map<std::string, std::pair<AnalyticFunction, std::string>>& reg);

const std::map<std::string, std::pair<AnalyticFunction, std::string>>& analytic_registry() {
  static const auto reg = [] {
    std::map<std::string, std::pair<AnalyticFunction, std::string>> r;
    r["taylor_green_decay_rate"] = {
        [](const json& c) {
          analytic::TaylorGreen tg{at(c, "domain.width"), at(c, "domain.height"), at(c, "fluid.kinematic_viscosity"),
                                   at(c, "fluid.initial_amplitude")};
          return tg.decay_rate();
        },
        "nu (kx^2 + ky^2)"};
    register_collision_references(r);
    return r;
  }();
  return reg;
}

}  // namespace ibdem
