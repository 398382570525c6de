#include "verification/run/case.hpp"
#include "verification/run/ib_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <set>
#include <sstream>

#include "verification/run/case_schema.hpp"
#include "verification/run/errors.hpp"

namespace ibdem {

namespace {


// The table entry of a key the loader reads (case_schema.cpp); a key missing from the table is a
// bug of the loader, not of the case.
const CaseKey& key_of(const std::string& dotted) {
  const CaseKey* k = find_case_key(schema_path_of(dotted));
  if (!k) throw std::logic_error("case key " + dotted + " is not in the table of case_schema.cpp");
  return *k;
}

std::string list_of(const std::set<std::string>& names) {
  std::string list;
  for (const auto& a : names) list += (list.empty() ? "" : ", ") + a;
  return list;
}

// Every object of the case lists the keys it knows (the table); anything else is an error, so that
// a typo never becomes a silent default.
void require_known_keys(const json& obj, const std::string& where) {
  if (!obj.is_object()) throw InputError(where, "must be an object");
  const auto names = child_keys(schema_path_of(where));
  const std::set<std::string> known(names.begin(), names.end());
  for (const auto& [key, value] : obj.items()) {
    (void)value;
    if (!known.count(key)) {
      const std::string dotted = where.empty() ? key : where + "." + key;
      throw InputError(dotted, "unknown key (allowed: " + list_of(known) + ")" + did_you_mean(dotted));
    }
  }
}

using Range = KeyRange;

Range any() { return {}; }

double number(const json& v, const std::string& key, Range r) {
  if (!v.is_number()) throw InputError(key, "must be a number, allowed " + r.describe());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(key, "must be finite, allowed " + r.describe());
  if (!r.contains(x)) throw InputError(key, "is " + format_number(x) + ", allowed " + r.describe());
  return x;
}

double number(const json& v, const std::string& key) { return number(v, key, key_of(key).range); }

double number_at(const json& obj, const std::string& where, const std::string& name) {
  const std::string key = where + "." + name;
  const Range r = key_of(key).range;
  auto it = obj.find(name);
  if (it == obj.end()) throw InputError(key, "is required (" + r.describe() + ")");
  return number(*it, key, r);
}

double number_or(const json& obj, const std::string& where, const std::string& name, double fallback) {
  auto it = obj.find(name);
  if (it == obj.end() || it->is_null()) return fallback;
  return number(*it, where + "." + name);
}

int integer(const json& v, const std::string& key) {
  const Range r = key_of(key).range;
  const long lo = static_cast<long>(r.lo), hi = static_cast<long>(r.hi);
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number()) throw InputError(key, "must be " + range);
  const double x = v.get<double>();
  if (!std::isfinite(x) || std::floor(x) != x) throw InputError(key, "must be " + range);
  if (x < lo || x > hi) throw InputError(key, "is " + format_number(x) + ", allowed " + range);
  return static_cast<int>(x);
}

Vec2 vec2(const json& v, const std::string& key, Range r) {
  if (!v.is_array() || v.size() != 2) throw InputError(key, "must be an array of two numbers");
  return {number(v[0], key + ".0", r), number(v[1], key + ".1", r)};
}

Vec2 vec2(const json& v, const std::string& key) { return vec2(v, key, any()); }

std::string string_in(const json& v, const std::string& key, const std::set<std::string>& allowed) {
  const std::string list = list_of(allowed);
  if (!v.is_string()) throw InputError(key, "must be a string, one of: " + list);
  const auto s = v.get<std::string>();
  if (!allowed.count(s)) throw InputError(key, "is \"" + s + "\", allowed: " + list);
  return s;
}

// One of the names the table allows at `key`.
std::string name_at(const json& v, const std::string& key) {
  const auto& names = key_of(key).names;
  return string_in(v, key, std::set<std::string>(names.begin(), names.end()));
}

bool boolean(const json& v, const std::string& key) {
  if (!v.is_boolean()) throw InputError(key, "must be true or false");
  return v.get<bool>();
}

// Periodic sides come in pairs; domain.periodic, if given, must say the same.
void check_periodic_pair(const std::string& a, const std::string& z, const char* key, const char* axis,
                         bool& periodic) {
  if ((a == "periodic") != (z == "periodic"))
    throw InputError(std::string("domain.boundaries.") + key,
                     std::string("a periodic side needs its opposite side periodic too (axis ") + axis + ")");
  if (periodic && a != "periodic")
    throw InputError(std::string("domain.boundaries.") + key,
                     std::string("must be periodic: domain.periodic names the axis ") + axis);
  periodic = a == "periodic";
}

void parse_boundaries(const json* given, DomainSpec& s) {
  BoundariesSpec& b = s.boundaries;
  if (s.periodic_x) b.left = b.right = "periodic";
  if (s.periodic_y) b.bottom = b.top = "periodic";
  if (s.periodic_z) b.back = b.front = "periodic";
  if (!given) return;
  const json& bj = *given;
  require_known_keys(bj, "domain.boundaries");
  for (auto [name, side] : {std::pair{"left", &b.left}, {"right", &b.right}, {"bottom", &b.bottom}, {"top", &b.top},
                            {"back", &b.back}, {"front", &b.front}})
    if (bj.contains(name)) {
      const bool z_side = std::string_view(name) == "back" || std::string_view(name) == "front";
      if (z_side && s.dimension != 3)
        throw InputError(std::string("domain.boundaries.") + name, "is a side of a box: it needs domain.dimension = 3");
      *side = name_at(bj[name], std::string("domain.boundaries.") + name);
    }
  check_periodic_pair(b.left, b.right, "left", "x", s.periodic_x);
  check_periodic_pair(b.bottom, b.top, "bottom", "y", s.periodic_y);
  check_periodic_pair(b.back, b.front, "back", "z", s.periodic_z);
}

// A dry case has no lattice: domain.cells_across_width is needed with a fluid only.
DomainSpec parse_domain(const json& d, bool dry, std::vector<std::string>* warnings) {
  require_known_keys(d, "domain");
  DomainSpec s;
  if (d.contains("dimension")) {
    s.dimension = integer(d["dimension"], "domain.dimension");
    if (s.dimension != 2 && s.dimension != 3) throw InputError("domain.dimension", "must be 2 or 3");
  }
  s.width = number_at(d, "domain", "width");
  s.height = number_at(d, "domain", "height");
  if (s.dimension == 3) s.depth = number_at(d, "domain", "depth");
  else if (d.contains("depth"))
    throw InputError("domain.depth", "is the extent along z of a box: it needs domain.dimension = 3");
  if (d.contains("cells_across_width")) {
    const int cells = integer(d["cells_across_width"], "domain.cells_across_width");
    if (!dry) s.cells_across_width = cells;
    else if (warnings) warnings->push_back("domain.cells_across_width is ignored without a fluid (\"fluid\": null)");
  } else if (!dry) {
    throw InputError("domain.cells_across_width", "is required with a fluid (an integer in [4, 100000])");
  }
  if (d.contains("periodic")) {
    const auto& p = d["periodic"];
    if (!p.is_array()) throw InputError("domain.periodic", "must be an array of axis names (\"x\", \"y\")");
    const auto& axes = key_of("domain.periodic").names;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto axis = string_in(p[i], "domain.periodic." + std::to_string(i), {axes.begin(), axes.end()});
      if (axis == "z" && s.dimension != 3)
        throw InputError("domain.periodic." + std::to_string(i), "\"z\" needs domain.dimension = 3 (allowed here: \"x\", \"y\")");
      (axis == "x" ? s.periodic_x : axis == "y" ? s.periodic_y : s.periodic_z) = true;
    }
  }
  parse_boundaries(d.contains("boundaries") ? &d["boundaries"] : nullptr, s);
  return s;
}

std::optional<InletSpec> parse_inlet(const json& f) {
  if (!f.contains("inlet") || f["inlet"].is_null()) return std::nullopt;
  const json& in = f["inlet"];
  require_known_keys(in, "fluid.inlet");
  InletSpec i;
  if (in.contains("type")) i.type = name_at(in["type"], "fluid.inlet.type");
  i.max_velocity = number_at(in, "fluid.inlet", "max_velocity");
  i.ramp_time = number_or(in, "fluid.inlet", "ramp_time", 0.0);
  return i;
}

FluidSpec parse_fluid(const json& f) {
  require_known_keys(f, "fluid");
  FluidSpec s;
  s.density = number_or(f, "fluid", "density", 1.0);
  s.kinematic_viscosity = number_at(f, "fluid", "kinematic_viscosity");
  // BGK is accurate for tau of order one; far above, the halfway wall error grows like tau^2.
  s.tau = number_at(f, "fluid", "tau");
  if (f.contains("body_force")) {
    const json& b = f["body_force"];
    if (b.is_array() && b.size() == 3) {
      s.body_force_z = number(b[2], "fluid.body_force.2", any());
      s.body_force = vec2(json::array({b[0], b[1]}), "fluid.body_force");
    } else {
      s.body_force = vec2(b, "fluid.body_force");
    }
  }
  if (f.contains("initial")) s.initial = name_at(f["initial"], "fluid.initial");
  s.initial_amplitude = number_or(f, "fluid", "initial_amplitude", 0.0);
  // Every kernel path (in_place, fused, reference) implements both collision operators.
  if (f.contains("collision")) s.collision = name_at(f["collision"], "fluid.collision");
  if (f.contains("relaxation")) s.relaxation = name_at(f["relaxation"], "fluid.relaxation");
  if (f.contains("magic")) {
    if (s.relaxation != "trt")
      throw InputError("fluid.magic", "is the TRT magic parameter; it needs fluid.relaxation = \"trt\" (allowed > 0, "
                                      "e.g. 3/16 = 0.1875 or 1/4)");
    s.magic = number(f["magic"], "fluid.magic");
  }
  s.inlet = parse_inlet(f);
  if (f.contains("outlet_density") && !f["outlet_density"].is_null())
    s.outlet_density = number(f["outlet_density"], "fluid.outlet_density");
  return s;
}

// [x, y] into xy, or [x, y, z] into xy and z; whether z was given.
bool vec2_or_3(const json& v, const std::string& key, Vec2& xy, double& z) {
  if (v.is_array() && v.size() == 3) {
    z = number(v[2], key + ".2", any());
    xy = vec2(json::array({v[0], v[1]}), key);
    return true;
  }
  xy = vec2(v, key);
  return false;
}

ParticleSpec parse_particle(const json& p, const std::string& where, bool dry) {
  require_known_keys(p, where);
  ParticleSpec s;
  s.diameter = number_at(p, where, "diameter");
  if (p.contains("density")) s.density = number(p["density"], where + ".density");
  if (p.contains("mass")) {
    if (!dry) throw InputError(where + ".mass", "is only allowed in dry cases; give density");
    s.mass = number(p["mass"], where + ".mass");
  }
  if (s.density && s.mass) throw InputError(where, "give density or mass, not both");
  if (!s.density && !s.mass)
    throw InputError(where + ".density", dry ? "is required (or mass), > 0" : "is required, > 0");
  if (!p.contains("position")) throw InputError(where + ".position", "is required ([x, y] inside the domain)");
  s.position_has_z = vec2_or_3(p["position"], where + ".position", s.position, s.position_z);
  if (p.contains("velocity")) s.velocity_has_z = vec2_or_3(p["velocity"], where + ".velocity", s.velocity, s.velocity_z);
  s.angular_velocity = number_or(p, where, "angular_velocity", 0.0);
  if (p.contains("markers")) s.markers = integer(p["markers"], where + ".markers");
  if (p.contains("fixed")) s.fixed = boolean(p["fixed"], where + ".fixed");
  if (p.contains("prescribed")) s.prescribed = boolean(p["prescribed"], where + ".prescribed");
  if (s.fixed && s.prescribed) throw InputError(where + ".prescribed", "a particle is fixed or prescribed, not both");
  return s;
}

ContactSpec parse_contact(const json& c) {
  require_known_keys(c, "contact");
  ContactSpec s;
  s.delta_max_over_radius = number_or(c, "contact", "delta_max_over_radius", s.delta_max_over_radius);
  s.restitution = number_or(c, "contact", "restitution", s.restitution);
  s.friction = number_or(c, "contact", "friction", s.friction);
  if (c.contains("impact_velocity") && !(c["impact_velocity"].is_string() && c["impact_velocity"] == "auto"))
    s.impact_velocity = number(c["impact_velocity"], "contact.impact_velocity");
  s.tangential_stiffness_ratio = number_or(c, "contact", "tangential_stiffness_ratio", s.tangential_stiffness_ratio);
  s.tangential_damping = number_or(c, "contact", "tangential_damping", s.tangential_damping);
  if (c.contains("lubrication")) s.lubrication = boolean(c["lubrication"], "contact.lubrication");
  return s;
}

RunSpec parse_run(const json& r, bool dry) {
  require_known_keys(r, "run");
  RunSpec s;
  s.end_time = number_at(r, "run", "end_time");
  s.output_interval = number_or(r, "run", "output_interval", 0.0);
  if (r.contains("steps_per_contact")) s.steps_per_contact = integer(r["steps_per_contact"], "run.steps_per_contact");
  if (r.contains("dt")) {
    if (!dry) throw InputError("run.dt", "is only allowed in dry cases (fluid cases take dt from tau)");
    s.dt = number(r["dt"], "run.dt");
  }
  s.mach_limit = number_or(r, "run", "mach_limit", s.mach_limit);
  s.checkpoint_interval = number_or(r, "run", "checkpoint_interval", 0.0);
  if (r.contains("steady_tolerance") && !r["steady_tolerance"].is_null())
    s.steady_tolerance = number(r["steady_tolerance"], "run.steady_tolerance");
  if (r.contains("ranks")) s.ranks = integer(r["ranks"], "run.ranks");
  if (r.contains("halo_overlap")) s.halo_overlap = boolean(r["halo_overlap"], "run.halo_overlap");
  if (r.contains("decomposition")) {
    const auto& d = r["decomposition"];
    if (!d.is_array() || d.size() < 2 || d.size() > 3)
      throw InputError("run.decomposition", "must be an array of two (plane) or three (box) block counts");
    for (std::size_t i = 0; i < d.size(); ++i) {
      const std::string key = "run.decomposition." + std::to_string(i);
      const double b = number(d[i], key, key_of("run.decomposition").range);
      if (std::floor(b) != b) throw InputError(key, "is " + format_number(b) + ", allowed a whole number of blocks >= 1");
      s.decomposition[i] = static_cast<int>(b);
    }
    if (d.size() == 2) s.decomposition[2] = 1;
  }
  if (r.contains("field_output")) {
    const auto& fo = r["field_output"];
    if (!fo.is_array()) throw InputError("run.field_output", "must be an array of times in [0, run.end_time]");
    Range times = key_of("run.field_output").range;
    times.hi = s.end_time;
    for (std::size_t i = 0; i < fo.size(); ++i)
      s.field_output.push_back(number(fo[i], "run.field_output." + std::to_string(i), times));
  }
  return s;
}

// The analyses that choose the obstacle runner (verification/run/obstacle_run.hpp).
bool is_obstacle_analysis(const std::string& a) {
  return a == "cylinder_drag" || a == "circular_couette" || a == "periodic_array" || a == "disk_wall";
}

// The analyses that need domain.dimension = 3.
bool is_box_analysis(const std::string& a) {
  return a == "duct_poiseuille" || a == "sphere_array" || a == "spherical_couette" || a == "settling_sphere" ||
         a == "sphere_wall";
}

// run.analysis: a name ("none": no analysis) or a list of distinct names.
std::vector<std::string> parse_analysis(const json& r) {
  std::vector<std::string> out;
  if (!r.contains("analysis")) return out;
  const json& a = r["analysis"];
  const auto& names = key_of("run.analysis").names;
  std::set<std::string> allowed(names.begin(), names.end());
  if (a.is_string()) {
    const std::string name = string_in(a, "run.analysis", allowed);
    if (name != "none") out.push_back(name);
    return out;
  }
  if (!a.is_array())
    throw InputError("run.analysis", "must be a name or a list of names, one of: " + list_of(allowed));
  allowed.erase("none");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string key = "run.analysis." + std::to_string(i);
    const std::string name = string_in(a[i], key, allowed);
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw InputError(key, "repeats \"" + name + "\" (each analysis at most once)");
    out.push_back(name);
  }
  for (const auto& name : out)
    if (is_obstacle_analysis(name) && out.size() > 1)
      throw InputError("run.analysis", "\"" + name + "\" chooses the obstacle runner and cannot be combined with "
                                       "other analyses");
  return out;
}

IbSpec parse_ib(const json& j) {
  require_known_keys(j, "ib");
  IbSpec s;
  if (j.contains("kernel")) s.kernel = name_at(j["kernel"], "ib.kernel");
  if (j.contains("iterations")) s.iterations = integer(j["iterations"], "ib.iterations");
  if (j.contains("walls")) s.walls = name_at(j["walls"], "ib.walls");
  if (j.contains("retraction")) {
    if (j["retraction"].is_string()) {
      name_at(j["retraction"], "ib.retraction");
    } else {
      if (!j["retraction"].is_number())
        throw InputError("ib.retraction", "must be \"calibrated\" or a number, allowed [0, 1]");
      s.retraction = number(j["retraction"], "ib.retraction");
      s.retraction_mode = "given";
    }
  }
  return s;
}

void parse_name(const json& doc, CaseSpec& c) {
  if (!doc.contains("name") || !doc["name"].is_string() || doc["name"].get<std::string>().empty())
    throw InputError("name", "is required (a non-empty string of letters, digits, '_', '-', '.')");
  c.name = doc["name"].get<std::string>();
  for (char ch : c.name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      throw InputError("name", "may contain only letters, digits, '_', '-', '.'");
  if (c.name.find("..") != std::string::npos || c.name[0] == '.')
    throw InputError("name", "may not start with '.' or contain '..'");
  if (doc.contains("$schema") && !doc["$schema"].is_string())
    throw InputError("$schema", "must be a string (the case schema's URL or path, for editors; ignored)");
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) throw InputError("description", "must be a string");
    c.description = doc["description"].get<std::string>();
  }
}

// The blocks of the case, each on its own.
void parse_blocks(const json& doc, CaseSpec& c, std::vector<std::string>* warnings) {
  if (!doc.contains("domain")) throw InputError("domain", "is required");
  const bool dry = !doc.contains("fluid") || doc["fluid"].is_null();
  c.domain = parse_domain(doc["domain"], dry, warnings);
  if (!dry) {
    c.fluid = parse_fluid(doc["fluid"]);
    const json& f = doc["fluid"];
    if (c.domain.dimension == 2 && f.contains("body_force") && f["body_force"].is_array() && f["body_force"].size() == 3)
      throw InputError("fluid.body_force", "has three components: that needs domain.dimension = 3 (here [x, y])");
  }
  if (doc.contains("gravity")) {
    const json& g = doc["gravity"];
    if (g.is_array() && g.size() == 3) {
      if (c.domain.dimension == 2)
        throw InputError("gravity", "has three components: that needs domain.dimension = 3 (here [x, y])");
      c.gravity_z = number(g[2], "gravity.2", any());
      c.gravity = vec2(json::array({g[0], g[1]}), "gravity");
    } else {
      c.gravity = vec2(g, "gravity");
    }
  }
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
    c.ib.retraction = calibrated_retraction(c.ib.kernel, c.fluid->tau, c.ib.iterations, warnings, c.fluid->relaxation,
                                            c.domain.dimension);
  if (!doc.contains("run")) throw InputError("run", "is required (with end_time)");
  c.run = parse_run(doc["run"], c.dry());
  if (c.dry() && c.contact.lubrication)
    throw InputError("contact.lubrication", "needs a fluid (its resistance is the fluid's viscosity); remove it or set false");
  c.analysis = parse_analysis(doc["run"]);
}

// What a three-dimensional case may have so far: a fluid between walls and periodic sides,
// analysed as the duct flow, or the spheres of the sphere analyses (held in an array or a
// Couette cell, or one settling); dry spheres with the dry analyses; and the box analyses and
// three-component positions and velocities only in three dimensions.
void check_dimension(const CaseSpec& c) {
  if (c.domain.dimension == 2) {
    for (const std::string& a : c.analysis)
      if (is_box_analysis(a))
        throw InputError("run.analysis", "\"" + a + "\" is a flow in a box: it needs domain.dimension = 3");
    for (std::size_t i = 0; i < c.particles.size(); ++i)
      for (auto [has_z, name] : {std::pair{c.particles[i].position_has_z, "position"}, {c.particles[i].velocity_has_z, "velocity"}})
        if (has_z)
          throw InputError("particles." + std::to_string(i) + "." + name,
                           "has three components: that needs domain.dimension = 3 (here [x, y])");
    return;
  }
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    if (!c.particles[i].position_has_z)
      throw InputError("particles." + std::to_string(i) + ".position", "needs three components [x, y, z] with "
                                                                       "domain.dimension = 3");
  if (c.dry()) {
    const std::string other = c.analysis_outside({"none", "head_on", "rolling", "oblique"});
    if (!other.empty())
      throw InputError("run.analysis", "\"" + other + "\" is not available in a dry box (allowed: head_on, rolling, oblique)");
    return;
  }
  const bool spheres =
      c.has_analysis("sphere_array") || c.has_analysis("spherical_couette") || c.has_analysis("settling_sphere") ||
      c.has_analysis("sphere_wall");
  if (!c.particles.empty() && !spheres)
    throw InputError("particles", "spheres in a fluid are supported in run.analysis \"sphere_array\", "
                                  "\"spherical_couette\", \"settling_sphere\" or \"sphere_wall\" only so far (or dry, "
                                  "without a fluid)");
  const auto& b = c.domain.boundaries;
  for (auto [name, side] : {std::pair{"left", &b.left}, {"right", &b.right}, {"bottom", &b.bottom}, {"top", &b.top},
                            {"back", &b.back}, {"front", &b.front}})
    if (*side != "wall" && *side != "periodic")
      throw InputError(std::string("domain.boundaries.") + name,
                       "is " + *side + "; a case with domain.dimension = 3 allows wall or periodic so far");
  const std::string other = c.analysis_outside(
      {"none", "duct_poiseuille", "sphere_array", "spherical_couette", "settling_sphere", "sphere_wall", "dkt"});
  if (!other.empty())
    throw InputError("run.analysis", "\"" + other +
                                         "\" is not available with domain.dimension = 3 (allowed: duct_poiseuille, "
                                         "sphere_array, spherical_couette, settling_sphere, sphere_wall, dkt, none)");
  if (c.has_analysis("dkt") && !c.has_analysis("settling_sphere"))
    throw InputError("run.analysis", "\"dkt\" of two spheres goes with \"settling_sphere\": [\"settling_sphere\", \"dkt\"]");
  if (c.fluid->initial != "rest")
    throw InputError("fluid.initial", "a case with domain.dimension = 3 starts from rest so far (allowed: rest)");
  const double dx = c.domain.width / c.domain.cells_across_width;
  const double nz = c.domain.depth / dx;
  if (std::abs(nz - std::round(nz)) > 1e-6 * nz)
    throw InputError("domain.depth", "must be a whole number of lattice spacings (width / cells_across_width = " +
                                         format_number(dx) + "), got " + format_number(nz) + " spacings");
}

// What the blocks allow only together.
void check_combinations(const CaseSpec& c, std::vector<std::string>* warnings) {
  check_dimension(c);
  // Open boundaries and nested bodies are handled by the obstacle runner only
  // (verification/run/obstacle_run.hpp); the other runners would ignore them.
  const bool obstacle_run = std::any_of(c.analysis.begin(), c.analysis.end(), is_obstacle_analysis);
  if (c.domain.boundaries.open() && !obstacle_run)
    throw InputError("domain.boundaries", "velocity_inlet and pressure_outlet sides are supported with run.analysis "
                                          "cylinder_drag or circular_couette only");
  const auto& b = c.domain.boundaries;
  const bool has_inlet = b.left == "velocity_inlet" || b.right == "velocity_inlet" || b.bottom == "velocity_inlet" ||
                         b.top == "velocity_inlet";
  if (has_inlet && (c.dry() || !c.fluid->inlet))
    throw InputError("fluid.inlet", "is required when a side of domain.boundaries is velocity_inlet "
                                    "({\"type\": \"parabolic\" or \"uniform\", \"max_velocity\": > 0})");
  if (obstacle_run && c.dry()) throw InputError("run.analysis", "\"" + c.analysis.front() + "\" needs a fluid");
  if (c.run.checkpoint_interval > 0 && !supports_checkpoints(c))
    throw InputError("run.checkpoint_interval", "checkpoints are supported for every case with a fluid (particles "
                                                "in it or not); not for dry runs; allowed here: 0");
  if (c.has_analysis("dkt") && (c.dry() || c.particles.size() != 2))
    throw InputError("run.analysis", "\"dkt\" needs a fluid case with exactly two particles");
  if (c.dry() && c.particles.empty()) throw InputError("particles", "a dry case needs at least one particle");
  if (!c.dry()) {
    const double dx = c.domain.width / c.domain.cells_across_width;
    const double ny = c.domain.height / dx;
    if (std::abs(ny - std::round(ny)) > 1e-6 * ny)
      throw InputError("domain.height", "must be a whole number of lattice spacings (width / cells_across_width = " +
                                            format_number(dx) + "), got " + format_number(ny) + " spacings");
  }
  if (warnings && (c.contact.delta_max_over_radius < 0.001 || c.contact.delta_max_over_radius > 0.005) &&
      !c.particles.empty())
    warnings->push_back("contact.delta_max_over_radius = " + format_number(c.contact.delta_max_over_radius) +
                        " is outside the recommended 0.001-0.005");
}

// Initial overlaps deeper than the calibrated maximum would start with a huge elastic force.
void check_overlap(double gap, double tol, const std::string& key, const std::string& other) {
  if (gap < -tol)
    throw InputError(key, "overlaps " + other + " by " + format_number(-gap) + " (allowed: at most delta_max = " + format_number(tol) + ")");
}

void check_particle(const CaseSpec& c, std::size_t i) {
  const auto& p = c.particles[i];
  const double r = p.diameter / 2;
  const std::string key = "particles." + std::to_string(i) + ".position";
  const bool in_x = c.domain.periodic_x || (p.position.x() >= 0 && p.position.x() <= c.domain.width);
  const bool in_y = c.domain.periodic_y || (p.position.y() >= 0 && p.position.y() <= c.domain.height);
  const bool box = c.domain.dimension == 3;
  const bool in_z = !box || c.domain.periodic_z || (p.position_z >= 0 && p.position_z <= c.domain.depth);
  if (!in_x || !in_y || !in_z)
    throw InputError(key, "is outside the domain [0, " + format_number(c.domain.width) + "] x [0, " + format_number(c.domain.height) + "]" +
                              (box ? " x [0, " + format_number(c.domain.depth) + "]" : std::string()));
  const double tol = c.contact.delta_max_over_radius * r;
  if (!c.domain.periodic_x) {
    check_overlap(p.position.x() - r, tol, key, "wall_left");
    check_overlap(c.domain.width - p.position.x() - r, tol, key, "wall_right");
  }
  if (!c.domain.periodic_y) {
    check_overlap(p.position.y() - r, tol, key, "wall_bottom");
    check_overlap(c.domain.height - p.position.y() - r, tol, key, "wall_top");
  }
  if (box && !c.domain.periodic_z) {
    check_overlap(p.position_z - r, tol, key, "wall_back");
    check_overlap(c.domain.depth - p.position_z - r, tol, key, "wall_front");
  }
  for (std::size_t j = 0; j < i; ++j) {
    const auto& q = c.particles[j];
    // The circles of a Couette cell: one fixed or prescribed body wholly inside another.
    const bool held = (p.fixed || p.prescribed) && (q.fixed || q.prescribed);
    const double dz = p.position_z - q.position_z;  // 0 in a plane
    const double distance = std::sqrt((p.position - q.position).squaredNorm() + dz * dz);
    const bool nested = distance + std::min(r, q.diameter / 2) < std::max(r, q.diameter / 2);
    if ((c.has_analysis("circular_couette") || c.has_analysis("spherical_couette")) && held && nested) continue;
    const double gap = distance - r - q.diameter / 2;
    check_overlap(gap, c.contact.delta_max_over_radius * std::min(r, q.diameter / 2), key,
                  "particles." + std::to_string(j));
  }
}

}  // namespace

bool runs_as_obstacle(const CaseSpec& c) {
  return std::any_of(c.analysis.begin(), c.analysis.end(), is_obstacle_analysis);
}

bool supports_checkpoints(const CaseSpec& c) { return !c.dry(); }

CaseSpec parse_case(const json& doc, std::vector<std::string>* warnings) {
  if (!doc.is_object()) throw InputError("case", "must be a JSON object");
  require_known_keys(doc, "");
  CaseSpec c;
  c.raw = doc;
  parse_name(doc, c);
  parse_blocks(doc, c, warnings);
  check_combinations(c, warnings);
  for (std::size_t i = 0; i < c.particles.size(); ++i) check_particle(c, i);
  return c;
}

CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides,
                   std::vector<std::string>* warnings) {
  json doc = read_json_file(path);
  for (const auto& o : overrides) apply_case_override(doc, o);
  return parse_case(doc, warnings);
}

}  // namespace ibdem
