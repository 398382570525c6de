// The analytical references a benchmark may name ({"analytic": NAME}), each a function of the
// resolved case document, with the citation the report prints beside it.

#include "verification/analytic/couette.hpp"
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
    r["circular_couette_inner_torque"] = {
        [](const json& c) {
          // particles.0 and particles.1 are the two circles, in either order.
          const bool first_inner = at(c, "particles.0.diameter") < at(c, "particles.1.diameter");
          const std::string in = first_inner ? "particles.0." : "particles.1.";
          const std::string out = first_inner ? "particles.1." : "particles.0.";
          analytic::CircularCouette cc{0.5 * at(c, in + "diameter"), 0.5 * at(c, out + "diameter"),
                                       at(c, in + "angular_velocity"), at(c, out + "angular_velocity")};
          return cc.inner_torque(at(c, "fluid.density", 1.0), at(c, "fluid.kinematic_viscosity"));
        },
        "-4 pi rho nu B, u = A r + B / r (circular Couette)"};
    register_collision_references(r);
    return r;
  }();
  return reg;
}

}  // namespace ibdem
