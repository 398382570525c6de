// The analytical references a benchmark may name ({"analytic": NAME}), each a function of the
// resolved case document, with the citation the report prints beside it.

#include "solver/lbm/lattice.hpp"
#include "verification/analytic/brenner.hpp"
#include "verification/analytic/couette.hpp"
#include "verification/analytic/fluid.hpp"
#include "verification/run/json_io.hpp"
#include "verification/suite/references.hpp"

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
    r["poiseuille_bounce_back_slip"] = {
        [](const json& c) {
          const Vec2 g(at(c, "fluid.body_force.0"), at(c, "fluid.body_force.1"));
          const json* pd = find_path(c, "domain.periodic");
          bool px = false, py = false;
          if (pd && pd->is_array())
            for (const auto& a : *pd) (a == "x" ? px : py) = true;
          const auto p = analytic::poiseuille_for_case(at(c, "domain.width"), at(c, "domain.height"), px, py, g,
                                                       at(c, "fluid.kinematic_viscosity"));
          const double tau = at(c, "fluid.tau");
          const json* rel = find_path(c, "fluid.relaxation");
          const bool trt = rel && *rel == "trt";
          const lbm::Collision col{trt ? lbm::Relaxation::trt : lbm::Relaxation::bgk, at(c, "fluid.magic", 3.0 / 16.0)};
          const double magic = col.effective_magic(tau);
          return p.bounce_back_slip(at(c, "domain.width") / at(c, "domain.cells_across_width", 1.0), magic);
        },
        "g dx^2 (16 Lambda - 3) / (24 nu), Lambda = (tau - 1/2)^2 for BGK (halfway bounce-back)"};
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
    r["brenner_wall_correction"] = {
        [](const json& c) {
          // S3: the sphere's centre at z above the wall z = 0 (h/a = z / (D / 2)).
          return analytic::brenner_wall_correction(at(c, "particles.0.position.2") / (0.5 * at(c, "particles.0.diameter")));
        },
        "lambda = F / (6 pi mu a U), Brenner (1961) Eq. 2.19, cosh(alpha) = h / a"};
    register_collision_references(r);
    return r;
  }();
  return reg;
}

}  // namespace ibdem
