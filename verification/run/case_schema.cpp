#include "verification/run/case_schema.hpp"

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"

namespace ibdem {

namespace {


const KeyRange kAny{};
const KeyRange kPositive{0.0, INFINITY, true, false};
const KeyRange kNonNegative{0.0, INFINITY, false, false};

const std::vector<std::string> kAnalyses = {"none",     "poiseuille", "taylor_green",  "head_on",
                                            "rolling",  "oblique",    "dkt",           "cylinder_drag",
                                            "circular_couette", "periodic_array", "body_forces",
                                            "momentum_budget",  "suspension", "duct_poiseuille", "sphere_array", "spherical_couette",
                                            "settling_sphere", "sphere_wall", "disk_wall"};
const std::vector<std::string> kSides = {"wall", "periodic", "velocity_inlet", "pressure_outlet"};

// Builders of the table's rows.
CaseKey block(std::string path, std::string what, bool required = false, bool nullable = false) {
  CaseKey k;
  k.path = std::move(path);
  k.kind = KeyKind::object;
  k.description = std::move(what);
  k.required = required;
  k.nullable = nullable;
  return k;
}

CaseKey num(std::string path, KeyRange r, std::string what, json def = nullptr, bool nullable = true) {
  CaseKey k;
  k.path = std::move(path);
  k.kind = KeyKind::number;
  k.range = r;
  k.description = std::move(what);
  k.default_value = std::move(def);
  k.nullable = nullable && !k.default_value.is_null();
  return k;
}

CaseKey required_num(std::string path, KeyRange r, std::string what) {
  CaseKey k = num(std::move(path), r, std::move(what), nullptr, false);
  k.required = true;
  return k;
}

CaseKey integer(std::string path, double lo, double hi, std::string what, json def = nullptr) {
  CaseKey k;
  k.path = std::move(path);
  k.kind = KeyKind::integer;
  k.range = {lo, hi, false, false};
  k.description = std::move(what);
  k.default_value = std::move(def);
  return k;
}

CaseKey of_kind(KeyKind kind, std::string path, std::string what, json def = nullptr,
                std::vector<std::string> names = {}) {
  CaseKey k;
  k.path = std::move(path);
  k.kind = kind;
  k.description = std::move(what);
  k.default_value = std::move(def);
  k.names = std::move(names);
  return k;
}

json vec(const Vec2& v) { return json::array({v.x(), v.y()}); }

void add_domain(std::vector<CaseKey>& t) {
  const DomainSpec d;
  t.push_back(block("domain", "The rectangle [0, width] x [0, height] (or the box [0, width] x [0, height] x [0, depth]) and its sides.", true));
  t.push_back(integer("domain.dimension", 2, 3,
                      "2: the plane (D2Q9); 3: a box (D3Q19; so far a fluid without bodies, walls and periodic "
                      "sides, run.analysis duct_poiseuille).", d.dimension));
  t.push_back(required_num("domain.width", kPositive, "Width of the domain (case units)."));
  t.push_back(required_num("domain.height", kPositive,
                           "Height of the domain; with a fluid a whole number of lattice spacings."));
  CaseKey depth = num("domain.depth", kPositive,
                      "Depth of a box along z (domain.dimension = 3 only, required there); a whole number of lattice "
                      "spacings.", nullptr, false);
  t.push_back(depth);
  t.push_back(integer("domain.cells_across_width", 4, 100000,
                      "Lattice spacings across the width. Required with a fluid; ignored (with a warning) "
                      "without one."));
  CaseKey periodic = of_kind(KeyKind::enum_array, "domain.periodic", "Periodic axes (\"z\" in a box only).", json::array(), {"x", "y", "z"});
  t.push_back(periodic);
  t.push_back(block("domain.boundaries", "Kind of each side; periodic sides come in pairs and agree with "
                                          "domain.periodic."));
  for (const char* side : {"left", "right", "bottom", "top", "back", "front"})
    t.push_back(of_kind(KeyKind::enumeration, std::string("domain.boundaries.") + side,
                        std::string("Kind of the ") + side + " side (velocity_inlet and pressure_outlet: "
                        "run.analysis cylinder_drag or circular_couette only).", d.boundaries.left, kSides));
}

void add_fluid(std::vector<CaseKey>& t) {
  const FluidSpec f;
  const InletSpec in;
  t.push_back(block("fluid", "The lattice-Boltzmann fluid; null or absent: a dry DEM case.", false, true));
  t.push_back(num("fluid.density", kPositive, "Fluid density.", f.density));
  t.push_back(required_num("fluid.kinematic_viscosity", kPositive, "Kinematic viscosity (case units)."));
  t.push_back(required_num("fluid.tau", {0.5, 1e6, true, false}, "Relaxation time (lattice units); sets dt."));
  t.push_back(of_kind(KeyKind::vector, "fluid.body_force",
                      "Acceleration driving the fluid (not the particles): [x, y], or [x, y, z] in a box.",
                      vec(f.body_force)));
  t.push_back(of_kind(KeyKind::enumeration, "fluid.initial", "Initial velocity field.", f.initial,
                      {"rest", "taylor_green"}));
  t.push_back(num("fluid.initial_amplitude", kNonNegative, "Velocity scale of the initial field.",
                  f.initial_amplitude));
  t.push_back(of_kind(KeyKind::enumeration, "fluid.collision",
                     "Kernel path: in_place (one population buffer), fused (two), reference (the generic q-loop); "
                     "the three give the same flow, in_place and fused the same bits.",
                     f.collision, {"in_place", "fused", "reference"}));
  t.push_back(of_kind(KeyKind::enumeration, "fluid.relaxation", "Collision operator.", f.relaxation, {"bgk", "trt"}));
  t.push_back(num("fluid.magic", kPositive, "TRT magic parameter Lambda; needs fluid.relaxation \"trt\".",
                  f.magic, false));
  t.push_back(block("fluid.inlet", "Velocity on every velocity_inlet side (required when there is one).", false,
                    true));
  t.push_back(of_kind(KeyKind::enumeration, "fluid.inlet.type", "Profile across the side.", in.type,
                      {"parabolic", "uniform"}));
  CaseKey umax = required_num("fluid.inlet.max_velocity", kPositive, "Peak velocity of the profile.");
  t.push_back(umax);
  t.push_back(num("fluid.inlet.ramp_time", kNonNegative, "The inflow rises as sin^2 over this time (0: at once).",
                  in.ramp_time));
  CaseKey outlet = num("fluid.outlet_density", kPositive, "Density on pressure_outlet sides (default: fluid.density).");
  outlet.nullable = true;
  t.push_back(outlet);
}

void add_particles(std::vector<CaseKey>& t) {
  const ParticleSpec p;
  t.push_back(of_kind(KeyKind::vector, "gravity", "Acceleration of the particles: [x, y], or [x, y, z] in a box.",
                      json::array({0.0, 0.0})));
  t.push_back(of_kind(KeyKind::object_array, "particles", "The disks (spheres in a box)."));
  t.push_back(required_num("particles.*.diameter", kPositive, "Diameter."));
  t.push_back(num("particles.*.density", kPositive, "Density (required, or mass in a dry case).", nullptr, false));
  t.push_back(num("particles.*.mass", kPositive, "Mass (dry cases only; instead of density).", nullptr, false));
  CaseKey pos = of_kind(KeyKind::vector, "particles.*.position", "Centre, inside the domain: [x, y], or [x, y, z] in a box.");
  pos.required = true;
  t.push_back(pos);
  t.push_back(of_kind(KeyKind::vector, "particles.*.velocity", "Initial velocity: [x, y], or [x, y, z] in a box.", vec(p.velocity)));
  t.push_back(num("particles.*.angular_velocity", kAny, "Initial angular velocity (about z in a box).", p.angular_velocity));
  t.push_back(integer("particles.*.markers", 4, 100000, "IB markers on the surface (absent: chosen from the "
                                                        "diameter)."));
  t.push_back(of_kind(KeyKind::boolean, "particles.*.fixed", "Held in place.", p.fixed));
  t.push_back(of_kind(KeyKind::boolean, "particles.*.prescribed",
                      "Keeps its given velocity and angular velocity (not with fixed).", p.prescribed));
}

void add_contact(std::vector<CaseKey>& t) {
  const ContactSpec c;
  t.push_back(block("contact", "The soft-contact DEM model."));
  t.push_back(num("contact.delta_max_over_radius", {0.0, 0.1, true, true},
                  "Largest overlap over the radius at the impact velocity (recommended 0.001-0.005).",
                  c.delta_max_over_radius));
  t.push_back(num("contact.restitution", {0.0, 1.0, true, false}, "Normal coefficient of restitution.",
                  c.restitution));
  t.push_back(num("contact.friction", kNonNegative, "Coulomb friction coefficient.", c.friction));
  CaseKey v = of_kind(KeyKind::name_or_number, "contact.impact_velocity",
                      "Impact velocity the stiffness is calibrated for, or \"auto\".", "auto", {"auto"});
  v.range = kPositive;
  t.push_back(v);
  t.push_back(num("contact.tangential_stiffness_ratio", kNonNegative, "Tangential over normal stiffness.",
                  c.tangential_stiffness_ratio));
  t.push_back(num("contact.tangential_damping", kNonNegative, "Tangential damping.", c.tangential_damping));
  t.push_back(of_kind(KeyKind::boolean, "contact.lubrication",
                      "Lubrication correction below a gap h_c (METHOD.md section 7; fluid cases only).", c.lubrication));
}

void add_run(std::vector<CaseKey>& t) {
  const RunSpec r;
  t.push_back(block("run", "Duration, outputs and analyses.", true));
  t.push_back(required_num("run.end_time", kPositive, "Simulated time to run."));
  t.push_back(num("run.output_interval", kNonNegative, "Time between rows of timeseries.csv (0: every step "
                                                       "(dry) or the end only).", r.output_interval));
  t.push_back(integer("run.steps_per_contact", 4, 1000000, "DEM steps per contact duration.", r.steps_per_contact));
  t.push_back(num("run.dt", kPositive, "Explicit DEM step (dry cases only).", nullptr, false));
  t.push_back(num("run.mach_limit", {0.0, 0.5, true, false}, "Lattice Mach number above which a run is refused "
                                                             "or stopped.", r.mach_limit));
  t.push_back(of_kind(KeyKind::name_or_list, "run.analysis",
                      "Case-specific metrics: a name, \"none\", or a list of distinct names.", "none", kAnalyses));
  CaseKey fo = of_kind(KeyKind::number_array, "run.field_output",
                       "Times (each <= run.end_time) at which fluid fields are written (VTK).", json::array());
  fo.range = kNonNegative;
  t.push_back(fo);
  CaseKey st = num("run.steady_tolerance", {0.0, 0.1, true, false},
                   "Stop once the drag coefficient changes less than this over a convective time (absent: "
                   "run to end_time).");
  st.nullable = true;
  t.push_back(st);
  CaseKey dec = of_kind(KeyKind::number_array, "run.decomposition",
                        "Blocks along x, y (and z) of a run on several processes, one per rank (absent: "
                        "chosen from the number of ranks).", nullptr);
  dec.range = {1.0, 65536.0, false, false};
  t.push_back(dec);
  t.push_back(of_kind(KeyKind::boolean, "run.halo_overlap",
                      "On several processes, step the rows without halo while the halo is in flight.",
                      r.halo_overlap));
  t.push_back(integer("run.ranks", 1, 65536, "Processes a planned job of this case runs on (Slurm --ntasks, srun); "
                                             "local runs use the processes they were started with.", r.ranks));
  t.push_back(num("run.checkpoint_interval", kNonNegative, "Simulated time between checkpoints (0: none; "
                                                           "cases with a fluid only).", r.checkpoint_interval));
}

void add_ib(std::vector<CaseKey>& t) {
  const IbSpec ib;
  t.push_back(block("ib", "Immersed-boundary options of bodies in a fluid."));
  t.push_back(of_kind(KeyKind::enumeration, "ib.kernel", "Delta kernel.", ib.kernel, {"peskin4", "roma3", "hat2"}));
  t.push_back(integer("ib.iterations", 1, 50, "Direct-forcing passes (1: single pass; > 1 multi-direct forcing).",
                      ib.iterations));
  t.push_back(of_kind(KeyKind::enumeration, "ib.walls", "Kernel weights beyond a wall.", ib.walls,
                      {"renormalise", "truncate"}));
  CaseKey r = of_kind(KeyKind::name_or_number, "ib.retraction",
                      "Markers this many lattice spacings inside the surface: \"calibrated\" or a number.",
                      "calibrated", {"calibrated"});
  r.range = {0.0, 1.0, false, false};
  t.push_back(r);
}

std::vector<CaseKey> build_table() {
  std::vector<CaseKey> t;
  CaseKey name = of_kind(KeyKind::string, "name", "Name of the case (results/<name>).");
  name.required = true;
  name.pattern = "^(?!\\.)(?!.*\\.\\.)[A-Za-z0-9_.-]+$";
  t.push_back(name);
  t.push_back(of_kind(KeyKind::string, "description", "Free text."));
  t.push_back(of_kind(KeyKind::string, "$schema", "The JSON Schema this file follows, for editors "
                                                  "(verification/cases/case.schema.json); ignored."));
  add_domain(t);
  add_fluid(t);
  add_particles(t);
  add_contact(t);
  add_run(t);
  add_ib(t);
  return t;
}

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

std::string last_of(const std::string& path) { return path.substr(path.rfind('.') + 1); }

// Optimal string alignment distance (Levenshtein with adjacent transpositions).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// A schema path with the particle index of `dotted` in place of "*".
std::string with_indices(const std::string& schema_path, const std::string& dotted) {
  std::vector<std::string> indices;
  for (const auto& p : split_path(dotted))
    if (is_array_index(p)) indices.push_back(p);
  std::string out;
  std::size_t next = 0;
  for (const auto& p : split_path(schema_path)) {
    const std::string part = p == "*" ? (next < indices.size() ? indices[next++] : "0") : p;
    out += (out.empty() ? "" : ".") + part;
  }
  return out;
}

bool is_array_value(KeyKind k) {
  return k == KeyKind::vec2 || k == KeyKind::vector || k == KeyKind::number_array || k == KeyKind::enum_array || k == KeyKind::name_or_list;
}

[[noreturn]] void unknown_key(const std::string& dotted) {
  throw InputError(dotted, "unknown key, no such key in the case schema" + did_you_mean(dotted) +
                               " (ibdem schema lists every key)");
}

// The schema key `dotted` falls under; refuses a key outside the format. Components past an
// array value (fluid.body_force.0) address its elements.
const CaseKey& checked_key(const std::string& dotted) {
  std::string path;
  const CaseKey* key = nullptr;
  const auto parts = split_path(dotted);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    if (key && key->kind == KeyKind::object_array && is_array_index(part)) {
      path += ".*";
      continue;
    }
    if (key && is_array_value(key->kind) && is_array_index(part) && i + 1 == parts.size()) return *key;
    path += (path.empty() ? "" : ".") + part;
    key = part.empty() ? nullptr : find_case_key(path);
    if (!key) unknown_key(dotted);
  }
  // particles.0: a whole particle (which must exist).
  if (key->path != path && !(key->kind == KeyKind::object_array && path == key->path + ".*")) unknown_key(dotted);
  return *key;
}

}  // namespace

bool KeyRange::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string KeyRange::describe() const {
  if (std::isinf(lo) && std::isinf(hi)) return "any finite number";
  if (std::isinf(hi)) return std::string(lo_open ? "> " : ">= ") + format_number(lo);
  if (std::isinf(lo)) return std::string(hi_open ? "< " : "<= ") + format_number(hi);
  return std::string(lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
}

const std::vector<CaseKey>& case_keys() {
  static const std::vector<CaseKey> table = build_table();
  return table;
}

const CaseKey* find_case_key(const std::string& schema_path) {
  for (const auto& k : case_keys())
    if (k.path == schema_path) return &k;
  return nullptr;
}

std::string schema_path_of(const std::string& dotted) {
  std::string out;
  bool first = true;
  for (const auto& p : split_path(dotted)) {
    out += (first ? "" : ".") + (is_array_index(p) ? std::string("*") : p);
    first = false;
  }
  return out;
}

std::vector<std::string> child_keys(const std::string& schema_path) {
  const std::string parent = find_case_key(schema_path) && find_case_key(schema_path)->kind == KeyKind::object_array
                                 ? schema_path + ".*"
                                 : schema_path;
  std::vector<std::string> out;
  for (const auto& k : case_keys())
    if (parent_of(k.path) == parent) out.push_back(last_of(k.path));
  return out;
}

std::string closest_case_key(const std::string& dotted) {
  const std::string want = schema_path_of(dotted);
  // Close in spelling: at most 1 edit for short keys, 2 up to 11 characters, 3 beyond.
  const std::size_t limit = want.size() < 6 ? 1 : want.size() < 12 ? 2 : 3;
  const CaseKey* best = nullptr;
  std::size_t best_d = limit + 1;
  for (const auto& k : case_keys()) {
    const std::size_t d = edit_distance(want, k.path);
    if (d < best_d) best = &k, best_d = d;
  }
  // Else a key of that name (or 1 edit from it) in another block: tau -> fluid.tau.
  if (!best) {
    const std::string name = last_of(want);
    for (const auto& k : case_keys()) {
      const std::size_t d = edit_distance(want, k.path);
      if (edit_distance(name, last_of(k.path)) <= (name.size() < 4 ? 0u : 1u) && (!best || d < best_d))
        best = &k, best_d = d;
    }
  }
  if (!best || best->path == want) return "";
  return with_indices(best->path, dotted);
}

std::string did_you_mean(const std::string& dotted) {
  const std::string k = closest_case_key(dotted);
  return k.empty() ? "" : "; did you mean " + k + "?";
}

void set_case_value(json& doc, const std::string& dotted, const json& value) {
  checked_key(dotted);
  // On a copy, so that a refused key leaves the document as it was. Create the absent blocks on
  // the way; particles and array elements must exist.
  json out = doc;
  json* cur = &out;
  const auto parts = split_path(dotted);
  std::string path;
  for (std::size_t i = 0; i + 1 < parts.size() && cur->is_object(); ++i) {
    const std::string& part = parts[i];
    path += (path.empty() ? "" : ".") + part;
    const CaseKey* k = find_case_key(schema_path_of(path));
    auto it = cur->find(part);
    const bool absent = it == cur->end() || it->is_null();
    if (absent && k && k->kind == KeyKind::object_array)
      throw InputError(dotted, "no such key in the case (the case has no particles; --set changes existing "
                               "particles, or sets \"particles\" whole)");
    if (absent && !(k && k->kind == KeyKind::object)) break;  // set_path names the problem
    if (absent) (*cur)[part] = json::object();
    cur = &(*cur)[part];
    if (cur->is_array() && k && k->kind == KeyKind::object_array && i + 2 < parts.size()) {
      const std::size_t n = std::stoul(parts[i + 1]);
      if (n >= cur->size())
        throw InputError(dotted, "no such key in the case (the case has " + std::to_string(cur->size()) +
                                     " particle(s); --set changes existing particles, or sets \"particles\" whole)");
      cur = &(*cur)[n];
      path += "." + parts[++i];
    }
  }
  set_path(out, dotted, value);
  doc = std::move(out);
}

void apply_case_override(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) return apply_override(doc, assignment);  // names the error
  const std::string key = assignment.substr(0, eq);
  // Parse the value exactly as apply_override does, on a scratch document.
  json scratch = json::object();
  scratch["v"] = nullptr;
  try {
    apply_override(scratch, "v" + assignment.substr(eq));
  } catch (const InputError& e) {
    // Its messages name the scratch key "v"; name the user's key instead.
    const std::string k = e.key();
    throw InputError(!k.empty() && k[0] == 'v' ? key + k.substr(1) : key, e.reason());
  }
  set_case_value(doc, key, scratch["v"]);
}

}  // namespace ibdem
