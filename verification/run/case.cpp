#include "verification/run/case.hpp"
#include "verification/run/ib_calibration.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "verification/run/errors.hpp"

namespace ibdem {

namespace {

std::string fmt(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

// Every object of the case lists the keys it knows; anything else is an error, so that a typo
// never becomes a silent default.
void require_known_keys(const json& obj, const std::string& where, const std::set<std::string>& known) {
  if (!obj.is_object()) throw InputError(where, "must be an object");
  for (const auto& [key, value] : obj.items()) {
    (void)value;
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(where.empty() ? key : where + "." + key, "unknown key (allowed: " + list + ")");
    }
  }
}

struct Range {
  double lo = -INFINITY;
  double hi = INFINITY;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string describe() const {
    if (std::isinf(lo) && std::isinf(hi)) return "any finite number";
    if (std::isinf(hi)) return std::string(lo_open ? "> " : ">= ") + fmt(lo);
    if (std::isinf(lo)) return std::string(hi_open ? "< " : "<= ") + fmt(hi);
    return std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  }
};

Range positive() { return {0.0, INFINITY, true, false}; }
Range non_negative() { return {0.0, INFINITY, false, false}; }
Range any() { return {}; }

double number(const json& v, const std::string& key, Range r) {
  if (!v.is_number()) throw InputError(key, "must be a number, allowed " + r.describe());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(key, "must be finite, allowed " + r.describe());
  if (!r.contains(x)) throw InputError(key, "is " + fmt(x) + ", allowed " + r.describe());
  return x;
}

double number_at(const json& obj, const std::string& where, const std::string& name, Range r) {
  const std::string key = where + "." + name;
  auto it = obj.find(name);
  if (it == obj.end()) throw InputError(key, "is required (" + r.describe() + ")");
  return number(*it, key, r);
}

double number_or(const json& obj, const std::string& where, const std::string& name, Range r,
                 double fallback) {
  auto it = obj.find(name);
  if (it == obj.end() || it->is_null()) return fallback;
  return number(*it, where + "." + name, r);
}

int integer(const json& v, const std::string& key, long lo, long hi) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number()) throw InputError(key, "must be " + range);
  const double x = v.get<double>();
  if (!std::isfinite(x) || std::floor(x) != x) throw InputError(key, "must be " + range);
  if (x < lo || x > hi) throw InputError(key, "is " + fmt(x) + ", allowed " + range);
  return static_cast<int>(x);
}

Vec2 vec2(const json& v, const std::string& key, Range r) {
  if (!v.is_array() || v.size() != 2) throw InputError(key, "must be an array of two numbers");
  return {number(v[0], key + ".0", r), number(v[1], key + ".1", r)};
}

std::string string_in(const json& v, const std::string& key, const std::set<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!v.is_string()) throw InputError(key, "must be a string, one of: " + list);
  const auto s = v.get<std::string>();
  if (!allowed.count(s)) throw InputError(key, "is \"" + s + "\", allowed: " + list);
  return s;
}

bool boolean(const json& v, const std::string& key) {
  if (!v.is_boolean()) throw InputError(key, "must be true or false");
  return v.get<bool>();
}

DomainSpec parse_domain(const json& d) {
  require_known_keys(d, "domain", {"width", "height", "cells_across_width", "periodic", "boundaries"});
  DomainSpec s;
  s.width = number_at(d, "domain", "width", positive());
  s.height = number_at(d, "domain", "height", positive());
  if (!d.contains("cells_across_width"))
    throw InputError("domain.cells_across_width", "is required (an integer in [4, 100000])");
  s.cells_across_width = integer(d["cells_across_width"], "domain.cells_across_width", 4, 100000);
  if (d.contains("periodic")) {
    const auto& p = d["periodic"];
    if (!p.is_array()) throw InputError("domain.periodic", "must be an array of axis names (\"x\", \"y\")");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto axis = string_in(p[i], "domain.periodic." + std::to_string(i), {"x", "y"});
      (axis == "x" ? s.periodic_x : s.periodic_y) = true;
    }
  }
  BoundariesSpec& b = s.boundaries;
  if (s.periodic_x) b.left = b.right = "periodic";
  if (s.periodic_y) b.bottom = b.top = "periodic";
  if (d.contains("boundaries")) {
    const json& bj = d["boundaries"];
    require_known_keys(bj, "domain.boundaries", {"left", "right", "bottom", "top"});
    const std::set<std::string> kinds = {"wall", "periodic", "velocity_inlet", "pressure_outlet"};
    for (auto [name, side] : {std::pair{"left", &b.left}, {"right", &b.right}, {"bottom", &b.bottom}, {"top", &b.top}})
      if (bj.contains(name)) *side = string_in(bj[name], std::string("domain.boundaries.") + name, kinds);
    // Periodic sides come in pairs; domain.periodic, if given, must say the same.
    auto pair = [&](const std::string& a, const std::string& z, const char* key, const char* axis, bool& periodic) {
      if ((a == "periodic") != (z == "periodic"))
        throw InputError(std::string("domain.boundaries.") + key,
                         std::string("a periodic side needs its opposite side periodic too (axis ") + axis + ")");
      if (periodic && a != "periodic")
        throw InputError(std::string("domain.boundaries.") + key,
                         std::string("must be periodic: domain.periodic names the axis ") + axis);
      periodic = a == "periodic";
    };
    pair(b.left, b.right, "left", "x", s.periodic_x);
    pair(b.bottom, b.top, "bottom", "y", s.periodic_y);
  }
  return s;
}

FluidSpec parse_fluid(const json& f) {
  require_known_keys(f, "fluid", {"density", "kinematic_viscosity", "tau", "body_force", "initial",
                                  "initial_amplitude", "collision", "relaxation", "magic", "inlet",
                                  "outlet_density"});
  FluidSpec s;
  s.density = number_or(f, "fluid", "density", positive(), 1.0);
  s.kinematic_viscosity = number_at(f, "fluid", "kinematic_viscosity", positive());
  s.tau = number_at(f, "fluid", "tau", {0.5, 1e6, true, false});
  if (s.tau > 2.0) {
    // BGK is accurate for tau of order one; far above, the halfway wall error grows like tau^2.
  }
  if (f.contains("body_force")) s.body_force = vec2(f["body_force"], "fluid.body_force", any());
  if (f.contains("initial")) s.initial = string_in(f["initial"], "fluid.initial", {"rest", "taylor_green"});
  s.initial_amplitude = number_or(f, "fluid", "initial_amplitude", non_negative(), 0.0);
  if (f.contains("collision"))
    s.collision = string_in(f["collision"], "fluid.collision", {"fused", "reference"});
  // Both kernel paths (fused, reference) implement both collision operators.
  if (f.contains("relaxation")) s.relaxation = string_in(f["relaxation"], "fluid.relaxation", {"bgk", "trt"});
  if (f.contains("magic")) {
    if (s.relaxation != "trt")
      throw InputError("fluid.magic", "is the TRT magic parameter; it needs fluid.relaxation = \"trt\" (allowed > 0, "
                                      "e.g. 3/16 = 0.1875 or 1/4)");
    s.magic = number(f["magic"], "fluid.magic", positive());
  }
  if (f.contains("inlet") && !f["inlet"].is_null()) {
    const json& in = f["inlet"];
    require_known_keys(in, "fluid.inlet", {"type", "max_velocity", "ramp_time"});
    InletSpec i;
    if (in.contains("type")) i.type = string_in(in["type"], "fluid.inlet.type", {"parabolic", "uniform"});
    i.max_velocity = number_at(in, "fluid.inlet", "max_velocity", positive());
    i.ramp_time = number_or(in, "fluid.inlet", "ramp_time", non_negative(), 0.0);
    s.inlet = i;
  }
  if (f.contains("outlet_density") && !f["outlet_density"].is_null())
    s.outlet_density = number(f["outlet_density"], "fluid.outlet_density", positive());
  return s;
}

ParticleSpec parse_particle(const json& p, const std::string& where, bool dry) {
  require_known_keys(p, where, {"diameter", "density", "mass", "position", "velocity",
                                "angular_velocity", "markers", "fixed", "prescribed"});
  ParticleSpec s;
  s.diameter = number_at(p, where, "diameter", positive());
  if (p.contains("density")) s.density = number(p["density"], where + ".density", positive());
  if (p.contains("mass")) {
    if (!dry) throw InputError(where + ".mass", "is only allowed in dry cases; give density");
    s.mass = number(p["mass"], where + ".mass", positive());
  }
  if (s.density && s.mass) throw InputError(where, "give density or mass, not both");
  if (!s.density && !s.mass)
    throw InputError(where + ".density", dry ? "is required (or mass), > 0" : "is required, > 0");
  if (!p.contains("position")) throw InputError(where + ".position", "is required ([x, y] inside the domain)");
  s.position = vec2(p["position"], where + ".position", any());
  if (p.contains("velocity")) s.velocity = vec2(p["velocity"], where + ".velocity", any());
  s.angular_velocity = number_or(p, where, "angular_velocity", any(), 0.0);
  if (p.contains("markers")) s.markers = integer(p["markers"], where + ".markers", 4, 100000);
  if (p.contains("fixed")) s.fixed = boolean(p["fixed"], where + ".fixed");
  if (p.contains("prescribed")) s.prescribed = boolean(p["prescribed"], where + ".prescribed");
  if (s.fixed && s.prescribed) throw InputError(where + ".prescribed", "a particle is fixed or prescribed, not both");
  return s;
}

ContactSpec parse_contact(const json& c) {
  require_known_keys(c, "contact", {"delta_max_over_radius", "restitution", "friction",
                                    "impact_velocity", "tangential_stiffness_ratio",
                                    "tangential_damping"});
  ContactSpec s;
  s.delta_max_over_radius =
      number_or(c, "contact", "delta_max_over_radius", {0.0, 0.1, true, true}, s.delta_max_over_radius);
  s.restitution = number_or(c, "contact", "restitution", {0.0, 1.0, true, false}, s.restitution);
  s.friction = number_or(c, "contact", "friction", non_negative(), s.friction);
  if (c.contains("impact_velocity") && !(c["impact_velocity"].is_string() && c["impact_velocity"] == "auto"))
    s.impact_velocity = number(c["impact_velocity"], "contact.impact_velocity", positive());
  s.tangential_stiffness_ratio =
      number_or(c, "contact", "tangential_stiffness_ratio", non_negative(), s.tangential_stiffness_ratio);
  s.tangential_damping = number_or(c, "contact", "tangential_damping", non_negative(), s.tangential_damping);
  return s;
}

RunSpec parse_run(const json& r, bool dry) {
  require_known_keys(r, "run", {"end_time", "output_interval", "steps_per_contact", "dt", "mach_limit",
                                "analysis", "field_output", "steady_tolerance", "checkpoint_interval"});
  RunSpec s;
  s.end_time = number_at(r, "run", "end_time", positive());
  s.output_interval = number_or(r, "run", "output_interval", non_negative(), 0.0);
  if (r.contains("steps_per_contact"))
    s.steps_per_contact = integer(r["steps_per_contact"], "run.steps_per_contact", 4, 1000000);
  if (r.contains("dt")) {
    if (!dry) throw InputError("run.dt", "is only allowed in dry cases (fluid cases take dt from tau)");
    s.dt = number(r["dt"], "run.dt", positive());
  }
  s.mach_limit = number_or(r, "run", "mach_limit", {0.0, 0.5, true, false}, s.mach_limit);
  s.checkpoint_interval = number_or(r, "run", "checkpoint_interval", non_negative(), 0.0);
  if (r.contains("steady_tolerance") && !r["steady_tolerance"].is_null())
    s.steady_tolerance = number(r["steady_tolerance"], "run.steady_tolerance", {0.0, 0.1, true, false});
  if (r.contains("field_output")) {
    const auto& fo = r["field_output"];
    if (!fo.is_array()) throw InputError("run.field_output", "must be an array of times in [0, run.end_time]");
    for (std::size_t i = 0; i < fo.size(); ++i)
      s.field_output.push_back(number(fo[i], "run.field_output." + std::to_string(i), {0.0, s.end_time, false, false}));
  }
  return s;
}

IbSpec parse_ib(const json& j) {
  require_known_keys(j, "ib", {"kernel", "iterations", "walls", "retraction"});
  IbSpec s;
  if (j.contains("kernel")) s.kernel = string_in(j["kernel"], "ib.kernel", {"peskin4", "roma3", "hat2"});
  if (j.contains("iterations")) s.iterations = integer(j["iterations"], "ib.iterations", 1, 50);
  if (j.contains("walls")) s.walls = string_in(j["walls"], "ib.walls", {"renormalise", "truncate"});
  if (j.contains("retraction")) {
    if (j["retraction"].is_string()) {
      string_in(j["retraction"], "ib.retraction", {"calibrated"});
    } else {
      if (!j["retraction"].is_number())
        throw InputError("ib.retraction", "must be \"calibrated\" or a number, allowed [0, 1]");
      s.retraction = number(j["retraction"], "ib.retraction", {0.0, 1.0, false, false});
      s.retraction_mode = "given";
    }
  }
  return s;
}

}  // namespace

bool supports_checkpoints(const CaseSpec& c) {
  return !c.dry() && !c.particles.empty() && c.analysis != "cylinder_drag" && c.analysis != "circular_couette" &&
         c.analysis != "periodic_array";
}

CaseSpec parse_case(const json& doc, std::vector<std::string>* warnings) {
  if (!doc.is_object()) throw InputError("case", "must be a JSON object");
  require_known_keys(doc, "", {"name", "description", "domain", "fluid", "gravity", "particles",
                               "contact", "run", "ib"});
  CaseSpec c;
  c.raw = doc;
  if (!doc.contains("name") || !doc["name"].is_string() || doc["name"].get<std::string>().empty())
    throw InputError("name", "is required (a non-empty string of letters, digits, '_', '-', '.')");
  c.name = doc["name"].get<std::string>();
  for (char ch : c.name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      throw InputError("name", "may contain only letters, digits, '_', '-', '.'");
  if (c.name.find("..") != std::string::npos || c.name[0] == '.')
    throw InputError("name", "may not start with '.' or contain '..'");
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) throw InputError("description", "must be a string");
    c.description = doc["description"].get<std::string>();
  }
  if (!doc.contains("domain")) throw InputError("domain", "is required");
  c.domain = parse_domain(doc["domain"]);
  if (doc.contains("fluid") && !doc["fluid"].is_null()) c.fluid = parse_fluid(doc["fluid"]);
  if (doc.contains("gravity")) c.gravity = vec2(doc["gravity"], "gravity", any());
  if (doc.contains("particles")) {
    const auto& ps = doc["particles"];
    if (!ps.is_array()) throw InputError("particles", "must be an array of particle objects");
    for (std::size_t i = 0; i < ps.size(); ++i)
      c.particles.push_back(parse_particle(ps[i], "particles." + std::to_string(i), c.dry()));
  }
  if (doc.contains("contact")) c.contact = parse_contact(doc["contact"]);
  if (doc.contains("ib")) c.ib = parse_ib(doc["ib"]);
  // The recommended scheme's retraction for this kernel and tau (bodies in a fluid only).
  if (c.ib.retraction_mode == "calibrated" && c.fluid && !c.particles.empty())
    c.ib.retraction = calibrated_retraction(c.ib.kernel, c.fluid->tau, c.ib.iterations, warnings, c.fluid->relaxation);
  if (!doc.contains("run")) throw InputError("run", "is required (with end_time)");
  c.run = parse_run(doc["run"], c.dry());
  if (doc["run"].contains("analysis")) {
    c.analysis = string_in(doc["run"]["analysis"], "run.analysis",
                           {"none", "poiseuille", "taylor_green", "head_on", "rolling", "oblique", "dkt",
                            "cylinder_drag", "circular_couette", "periodic_array"});
    if (c.analysis == "none") c.analysis.clear();
  }
  // Open boundaries and nested bodies are handled by the obstacle runner only
  // (verification/run/obstacle_run.hpp); the other runners would ignore them.
  const bool obstacle_run =
      c.analysis == "cylinder_drag" || c.analysis == "circular_couette" || c.analysis == "periodic_array";
  if (c.domain.boundaries.open() && !obstacle_run)
    throw InputError("domain.boundaries", "velocity_inlet and pressure_outlet sides are supported with run.analysis "
                                          "cylinder_drag or circular_couette only");
  {
    const auto& b = c.domain.boundaries;
    const bool has_inlet = b.left == "velocity_inlet" || b.right == "velocity_inlet" ||
                           b.bottom == "velocity_inlet" || b.top == "velocity_inlet";
    if (has_inlet && (c.dry() || !c.fluid->inlet))
      throw InputError("fluid.inlet", "is required when a side of domain.boundaries is velocity_inlet "
                                      "({\"type\": \"parabolic\" or \"uniform\", \"max_velocity\": > 0})");
  }
  if (obstacle_run && c.dry()) throw InputError("run.analysis", "\"" + c.analysis + "\" needs a fluid");
  if (c.run.checkpoint_interval > 0 && !supports_checkpoints(c))
    throw InputError("run.checkpoint_interval", "checkpoints are supported for cases with particles in a fluid "
                                                "(not fluid-only, dry or obstacle runs); allowed here: 0");
  if (c.analysis == "dkt" && (c.dry() || c.particles.size() != 2))
    throw InputError("run.analysis", "\"dkt\" needs a fluid case with exactly two particles");

  if (c.dry() && c.particles.empty())
    throw InputError("particles", "a dry case needs at least one particle");
  const double dx = c.domain.width / c.domain.cells_across_width;
  if (!c.dry()) {
    const double ny = c.domain.height / dx;
    if (std::abs(ny - std::round(ny)) > 1e-6 * ny)
      throw InputError("domain.height", "must be a whole number of lattice spacings (width / cells_across_width = " +
                                            fmt(dx) + "), got " + fmt(ny) + " spacings");
  }
  if (warnings && (c.contact.delta_max_over_radius < 0.001 || c.contact.delta_max_over_radius > 0.005) &&
      !c.particles.empty())
    warnings->push_back("contact.delta_max_over_radius = " + fmt(c.contact.delta_max_over_radius) +
                        " is outside the recommended 0.001-0.005");

  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    const double r = p.diameter / 2;
    const std::string key = "particles." + std::to_string(i) + ".position";
    const bool in_x = c.domain.periodic_x || (p.position.x() >= 0 && p.position.x() <= c.domain.width);
    const bool in_y = c.domain.periodic_y || (p.position.y() >= 0 && p.position.y() <= c.domain.height);
    if (!in_x || !in_y)
      throw InputError(key, "is outside the domain [0, " + fmt(c.domain.width) + "] x [0, " +
                                fmt(c.domain.height) + "]");
    // Initial overlaps deeper than the calibrated maximum would start with a huge elastic force.
    const double tol = c.contact.delta_max_over_radius * r;
    auto check_wall = [&](double gap, const char* wall) {
      if (gap < -tol)
        throw InputError(key, std::string("overlaps ") + wall + " by " + fmt(-gap) +
                                  " (allowed: at most delta_max = " + fmt(tol) + ")");
    };
    if (!c.domain.periodic_x) {
      check_wall(p.position.x() - r, "wall_left");
      check_wall(c.domain.width - p.position.x() - r, "wall_right");
    }
    if (!c.domain.periodic_y) {
      check_wall(p.position.y() - r, "wall_bottom");
      check_wall(c.domain.height - p.position.y() - r, "wall_top");
    }
    for (std::size_t j = 0; j < i; ++j) {
      const auto& q = c.particles[j];
      // The circles of a Couette cell: one fixed or prescribed body wholly inside another.
      const bool held = (p.fixed || p.prescribed) && (q.fixed || q.prescribed);
      const bool nested = (p.position - q.position).norm() + std::min(r, q.diameter / 2) < std::max(r, q.diameter / 2);
      if (c.analysis == "circular_couette" && held && nested) continue;
      const double gap = (p.position - q.position).norm() - r - q.diameter / 2;
      const double tol_ij = c.contact.delta_max_over_radius * std::min(r, q.diameter / 2);
      if (gap < -tol_ij)
        throw InputError(key, "overlaps particles." + std::to_string(j) + " by " + fmt(-gap) +
                                  " (allowed: at most delta_max = " + fmt(tol_ij) + ")");
    }
  }
  return c;
}

CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides,
                   std::vector<std::string>* warnings) {
  json doc = read_json_file(path);
  for (const auto& o : overrides) apply_override(doc, o);
  return parse_case(doc, warnings);
}

}  // namespace ibdem
