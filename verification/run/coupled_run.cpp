// Coupled runs: fluid with immersed disks (METHOD.md §5, paper §2.5). The case's physical
// inputs are converted once through LatticeUnits; solver/coupling does the step in lattice
// units; everything written out is converted back.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "solver/core/archive.hpp"
#include "solver/coupling/coupled_solver.hpp"
#include "solver/dem/contact_model.hpp"
#include "solver/ib/solid_fraction.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/parallel/communicator.hpp"
#include "verification/run/block_loop.hpp"
#include "verification/run/checkpoint.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/runner.hpp"
#include "verification/run/suspension.hpp"
#include "verification/run/vtk.hpp"

namespace ibdem {

namespace {

using Clock = std::chrono::steady_clock;

// Marker spacing pi D / N_L in lattice spacings: the usual rule is about one spacing; far below
// it markers crowd the same nodes (the forcing system becomes ill conditioned), far above it
// fluid leaks between markers (METHOD.md §2).
constexpr double spacing_warn_lo = 0.5, spacing_warn_hi = 2.0;
constexpr double spacing_refuse_lo = 0.25, spacing_refuse_hi = 4.0;
// With more particles than this a run writes no overlap column per pair (there would be n^2/2 of
// them) but contacts.csv, one line per active contact and output time, and it samples the speeds
// (terminal velocities, max_speed) at the output times instead of every step.
constexpr int pair_columns_max = 16;


// Settling speed scale of a disk from a drag balance with C_D = 1 per unit depth:
// (rho_p - rho_f) pi D^2/4 g = 1/2 rho_f U^2 D  ->  U = sqrt(pi/2 |rho_p/rho_f - 1| g D).
// At the Reynolds numbers of these cases C_D exceeds 1, so this errs high (a safe Mach bound).
double settling_speed_estimate(double density_ratio, double gravity, double diameter) {
  return std::sqrt(0.5 * std::numbers::pi * std::abs(density_ratio - 1.0) * gravity * diameter);
}

// The settling speed once it has levelled off (INTERFACE.md "terminal_velocity").  The speed
// of a disk resolved by a few tens of spacings fluctuates by about a per cent as it crosses the
// grid, so it is first smoothed by a centred moving average over `window` (5 % of the run: many
// grid-crossing periods, short against the approach to the terminal speed).  The terminal
// velocity is the peak of the smoothed speed, accepted only on a plateau: the smoothed speed
// stays within `band` of its peak for at least `min_fraction` of the time it took to get there,
// and either falls away before the end (the bottom wall) or is still level at the end.
struct Terminal {
  std::optional<double> speed;
  double t_peak = 0.0;
  double plateau_start = 0.0, plateau_end = 0.0;
  double plateau_mean = 0.0;
};

Terminal terminal_speed(const std::vector<double>& t, const std::vector<double>& s, double band = 0.01,
                        double min_fraction = 0.2) {
  Terminal r;
  const std::size_t n = s.size();
  if (n < 5) return r;
  const double window = 0.05 * (t.back() - t.front());
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  const std::size_t half = std::max<std::size_t>(1, static_cast<std::size_t>(0.5 * window / dt));
  std::vector<double> prefix(n + 1, 0.0), sm(n);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + s[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(n - 1, i + half);
    sm[i] = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi - lo + 1);
  }
  const std::size_t k = static_cast<std::size_t>(std::max_element(sm.begin(), sm.end()) - sm.begin());
  const double peak = sm[k];
  if (!(peak > 0.0)) return r;
  std::size_t a = k, b = k;
  while (a > 0 && sm[a - 1] >= (1.0 - band) * peak) --a;
  while (b + 1 < n && sm[b + 1] >= (1.0 - band) * peak) ++b;
  r.t_peak = t[k];
  r.plateau_start = t[a];
  r.plateau_end = t[b];
  r.plateau_mean = (prefix[b + 1] - prefix[a]) / static_cast<double>(b - a + 1);
  const bool long_enough = t[b] - t[a] >= min_fraction * (t[a] - t.front());
  // Still level at the end: the smoothed speed changed by less than band / 4 over the last window.
  const std::size_t back = std::min(n - 1, 2 * half);
  const bool level_at_end = b + 1 < n || std::abs(sm[n - 1] - sm[n - 1 - back]) < 0.25 * band * peak;
  if (long_enough && level_at_end) r.speed = peak;
  return r;
}

json number_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// Checkpoint file of a coupled run (OUT/checkpoint.bin, solver/core/archive.hpp): section
// "ibdem::run_coupled", the case document after overrides (without run.checkpoint_interval,
// which may change between the parts of a run), the last completed step, the solver
// (CoupledSolver::save: lattice, DEM, coupling state) and everything the loop accumulates for
// summary.json, timeseries.csv and the field snapshots.
constexpr const char* run_section = "ibdem::run_coupled";
constexpr int run_section_version = 1;


void check_coupled_case(const CaseSpec& c) {
  const FluidSpec& f = *c.fluid;
  check_immersed_body_tau(f, "cases with particles");
  if (f.initial != "rest") throw InputError("fluid.initial", "must be \"rest\" for cases with particles");
  require_analyses(c, {"dkt", "body_forces", "momentum_budget", "suspension"}, "a case with particles in a fluid");
  check_suspension_analyses(c);
}

// Velocity scale for the Mach check: settling estimate plus any initial motion.
double particle_velocity_scale(const CaseSpec& c) {
  const double g_mag = c.gravity.norm();
  double u_scale = 0.0;
  for (const auto& p : c.particles) {
    const double ratio = *p.density / c.fluid->density;
    u_scale = std::max(u_scale, settling_speed_estimate(ratio, g_mag, p.diameter));
    u_scale = std::max(u_scale, p.velocity.norm() + std::abs(p.angular_velocity) * p.diameter / 2);
  }
  return u_scale;
}

// Markers of each disk: particles.N.markers or about one per lattice spacing.
std::vector<int> marker_counts(const CaseSpec& c, const LatticeUnits& u, std::vector<std::string>& warnings) {
  std::vector<int> markers(c.particles.size());
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    const double d_lu = u.length_to_lu(p.diameter);
    if (d_lu < 2.0)
      throw InputError("particles." + std::to_string(i) + ".diameter",
                       "is " + format_number(d_lu) + " lattice spacings, allowed >= 2 (refine domain.cells_across_width)");
    markers[i] = p.markers > 0 ? p.markers : std::max(3, static_cast<int>(std::lround(std::numbers::pi * d_lu)));
    const double spacing = std::numbers::pi * d_lu / markers[i];
    const std::string key = "particles." + std::to_string(i) + ".markers";
    if (spacing < spacing_refuse_lo || spacing > spacing_refuse_hi)
      throw InputError(key, "gives a marker spacing of " + format_number(spacing) + " lattice spacings, allowed [" +
                                format_number(spacing_refuse_lo) + ", " + format_number(spacing_refuse_hi) + "] (pi D / N_L = " +
                                format_number(std::numbers::pi * d_lu) + " / N_L)");
    if (spacing < spacing_warn_lo || spacing > spacing_warn_hi)
      warnings.push_back(key + " = " + std::to_string(markers[i]) + " gives a marker spacing of " + format_number(spacing) +
                         " lattice spacings, outside the recommended " + format_number(spacing_warn_lo) + "-" +
                         format_number(spacing_warn_hi));
  }
  return markers;
}

// The case's lattice, contact model (U_0 in the case's units) and bodies in one solver.
coupling::CoupledSolver make_solver(const CaseSpec& c, const FluidSetup& s, double u0_phys,
                                    const std::vector<int>& markers, std::vector<std::string>& warnings) {
  const FluidSpec& f = *c.fluid;
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  lbm::Lattice lat = make_lattice(s, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  lat.set_body_force_density(u.acceleration_to_lu(f.body_force.x()), u.acceleration_to_lu(f.body_force.y()));
  const dem::ContactModel model = lattice_contact_model(c.contact, u, u0_phys);
  for (const auto& w : model.warnings()) warnings.push_back(w);
  const dem::Box box = dem::Box::closed(g.nx, g.ny, g.periodic_x, g.periodic_y);
  coupling::CouplingOptions opt;
  opt.forcing = forcing_options(c);
  opt.marker_retraction = c.ib.retraction;
  opt.gravity = Vec2(u.acceleration_to_lu(c.gravity.x()), u.acceleration_to_lu(c.gravity.y()));
  opt.steps_per_contact = c.run.steps_per_contact;
  dem::System dem(model, box);
  dem.set_lubrication(lattice_lubrication(c.contact, u));
  coupling::CoupledSolver solver(std::move(lat), std::move(dem), opt);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    coupling::BodySpec b;
    b.position = Vec2(u.length_to_lu(p.position.x()), u.length_to_lu(p.position.y()));
    b.velocity = Vec2(u.velocity_to_lu(p.velocity.x()), u.velocity_to_lu(p.velocity.y()));
    b.angular_velocity = u.angular_velocity_to_lu(p.angular_velocity);
    b.radius = u.length_to_lu(p.diameter / 2);
    b.density = *p.density / f.density;
    b.markers = markers[i];
    b.motion = p.fixed ? coupling::Motion::fixed : p.prescribed ? coupling::Motion::prescribed : coupling::Motion::free;
    solver.add_body(b);
  }
  return solver;
}

class CoupledSimulation : public Simulation {
 public:
  CoupledSimulation(coupling::CoupledSolver& solver, const LatticeUnits& u) : solver_(solver), u_(u) {}
  void advance(long step) override {
    solver_.step();
    if (auto issue = solver_.check_bodies()) throw Divergence(step, time(step), *issue);
  }
  double time(long step) const override { return u_.time_to_phys(static_cast<double>(step)); }

 private:
  coupling::CoupledSolver& solver_;
  const LatticeUnits& u_;
};

// What the loop of a coupled run accumulates for summary.json, timeseries.csv and the field
// snapshots (with the solver, what a checkpoint holds).
struct CoupledRecord {
  std::vector<double> times;               // of every tracked step
  std::vector<std::vector<double>> speed;  // of each particle at every tracked step
  std::vector<double> max_speed, x_start, max_drift;
  double max_fluid_mach = 0.0, max_particle_mach = 0.0, max_slip = 0.0, rms_slip_sum = 0.0, max_slip_rel = 0.0;
  double output_seconds = 0.0;
  double loop_seconds_before = 0.0;  // wall time of the loop in the earlier parts of a resumed run
  FieldSnapshots snapshots;
  std::string contacts_csv;  // many particles: t, body_a, body_b, overlap of each active contact
};

// One coupled run: the solver, the outputs and the accumulators, and what the observers do.
class CoupledRun {
 public:
  CoupledRun(const CaseSpec& c, const FluidSetup& s, coupling::CoupledSolver& solver,
             std::vector<SeriesAnalysis*> analyses)
      : c_(c), s_(s), u_(s.units), solver_(solver), np_(solver.bodies()), analyses_(std::move(analyses)) {
    const dem::Particles& P = solver_.dem().particles();
    rec_.speed.resize(np_);
    rec_.times.reserve(static_cast<std::size_t>(s.steps) + 1);
    rec_.max_speed.assign(np_, 0.0);
    rec_.max_drift.assign(np_, 0.0);
    rec_.x_start.resize(np_);
    for (int a = 0; a < np_; ++a) rec_.x_start[a] = P.x[a];
    set_columns();
  }
  RunOutput& out() { return out_; }
  CoupledRecord& record() { return rec_; }

  void set_columns();
  void add_row(long step);
  void track(long step);
  void after_step(long step);  // slip diagnostics and tracking, every step
  void health_checked() { rec_.max_fluid_mach = std::max(rec_.max_fluid_mach, lattice_mach(solver_.lattice())); }
  void write_fields(long step);
  void save_checkpoint(const std::filesystem::path& file, long step, double loop_seconds) const;
  void load_checkpoint(Reader& in, long resume_step);

 private:
  const CaseSpec& c_;
  const FluidSetup& s_;
  const LatticeUnits& u_;
  coupling::CoupledSolver& solver_;
  int np_;
  std::vector<SeriesAnalysis*> analyses_;   // columns after ib_max_slip, in this order
  std::vector<std::pair<int, int>> pairs_;  // contact pairs with an overlap column
  RunOutput out_;
  CoupledRecord rec_;
};

void CoupledRun::set_columns() {
  // Contact pairs that get an overlap column: every particle pair and every particle-wall pair.
  const dem::Box& box = solver_.dem().box();
  for (int a = 0; a < np_ && np_ <= pair_columns_max; ++a) {
    for (int b = a + 1; b < np_; ++b) pairs_.emplace_back(a, b);
    for (dem::Wall w : {dem::Wall::left, dem::Wall::right, dem::Wall::bottom, dem::Wall::top})
      if (box.has_wall(w)) pairs_.emplace_back(a, dem::wall_body(w));
  }
  auto& cols = out_.series.columns;
  cols = {"t"};
  for (int a = 0; a < np_; ++a)
    for (const char* col : {"x", "y", "u", "v", "omega", "fx", "fy"}) cols.push_back(std::string(col) + "_" + std::to_string(a));
  for (const auto& [a, b] : pairs_) cols.push_back("overlap_" + std::to_string(a) + "_" + dem::body_name(b));
  cols.push_back("ib_max_slip");
  for (const SeriesAnalysis* a : analyses_)
    for (const std::string& col : a->columns()) cols.push_back(col);
  if (np_ > pair_columns_max) rec_.contacts_csv = "t,body_a,body_b,overlap\n";
}

void CoupledRun::add_row(long step) {
  const dem::Particles& P = solver_.dem().particles();
  std::vector<double> row{u_.time_to_phys(static_cast<double>(step))};
  for (int a = 0; a < np_; ++a) {
    const auto& h = solver_.loads()[a];
    row.insert(row.end(), {u_.length_to_phys(P.x[a]), u_.length_to_phys(P.y[a]), u_.velocity_to_phys(P.u[a]),
                           u_.velocity_to_phys(P.v[a]), u_.angular_velocity_to_phys(P.omega[a]),
                           u_.force_to_phys(h.force.x()), u_.force_to_phys(h.force.y())});
  }
  for (const auto& [a, b] : pairs_) row.push_back(u_.length_to_phys(solver_.dem().overlap(a, b)));
  row.push_back(u_.velocity_to_phys(solver_.diagnostics().max_slip));
  for (SeriesAnalysis* a : analyses_) a->append(step, row);
  out_.series.rows.push_back(std::move(row));
  if (np_ > pair_columns_max) {
    char line[128];
    for (const dem::PairOverlap& o : solver_.dem().overlaps()) {
      std::snprintf(line, sizeof line, "%.10g,%d,%s,%.10g\n", u_.time_to_phys(static_cast<double>(step)), o.body_a,
                    dem::body_name(o.body_b).c_str(), u_.length_to_phys(o.overlap));
      rec_.contacts_csv += line;
    }
  }
}

void CoupledRun::track(long step) {
  const dem::Particles& P = solver_.dem().particles();
  rec_.times.push_back(u_.time_to_phys(static_cast<double>(step)));
  for (int a = 0; a < np_; ++a) {
    const double sp = std::hypot(P.u[a], P.v[a]);
    rec_.speed[a].push_back(u_.velocity_to_phys(sp));
    rec_.max_speed[a] = std::max(rec_.max_speed[a], sp);
    rec_.max_particle_mach = std::max(rec_.max_particle_mach, sp / std::sqrt(d2q9::cs2));
    rec_.max_drift[a] = std::max(rec_.max_drift[a], std::abs(P.x[a] - rec_.x_start[a]));
  }
}

void CoupledRun::after_step(long step) {
  const dem::Particles& P = solver_.dem().particles();
  const auto& d = solver_.diagnostics();
  rec_.max_slip = std::max(rec_.max_slip, d.max_slip);
  rec_.rms_slip_sum += d.rms_slip;
  if (np_ <= pair_columns_max || step % s_.output_every == 0 || step == s_.steps) track(step);
  for (int a = 0; a < np_; ++a) {
    const double sp = std::hypot(P.u[a], P.v[a]);
    if (sp > 0.0) rec_.max_slip_rel = std::max(rec_.max_slip_rel, d.max_slip / sp);
  }
}

void CoupledRun::write_fields(long step) {
  const dem::Particles& P = solver_.dem().particles();
  const Grid& g = s_.grid;
  vtk::Image im = fluid_image(solver_.lattice(), u_, u_.time_to_phys(static_cast<double>(step)));
  vtk::Field solid{"solid_fraction", 1, std::vector<double>(g.cells(), 0.0)};
  for (int a = 0; a < np_; ++a) ib::add_disk_solid_fraction(g, Vec2(P.x[a], P.y[a]), P.radius[a], solid.values);
  im.fields.push_back(std::move(solid));
  rec_.snapshots.add(im, out_.files);
  // The disks of the snapshot beside it (fields/disks_NNNN.csv), for figures of many disks.
  std::string disks = "x,y,radius\n";
  char line[96];
  for (int a = 0; a < np_; ++a) {
    std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g\n", u_.length_to_phys(P.x[a]), u_.length_to_phys(P.y[a]),
                  u_.length_to_phys(P.radius[a]));
    disks += line;
  }
  std::snprintf(line, sizeof line, "fields/disks_%04d.csv", static_cast<int>(rec_.snapshots.written().size()) - 1);
  out_.files.emplace_back(line, std::move(disks));
}

constexpr const char* accumulators_section = "ibdem::run_coupled::accumulators";
constexpr int accumulators_version = 2;  // 2: tracked steps counted, contacts.csv, the analyses' state

void CoupledRun::save_checkpoint(const std::filesystem::path& file, long step, double loop_seconds) const {
  Archive ar = checkpoint_start(c_, run_section, run_section_version, step);
  solver_.save(ar);
  ar.section(accumulators_section, accumulators_version);
  std::vector<double> flat;
  flat.reserve(out_.series.rows.size() * out_.series.columns.size());
  for (const auto& row : out_.series.rows) flat.insert(flat.end(), row.begin(), row.end());
  ar.put(static_cast<std::uint64_t>(out_.series.rows.size()));
  ar.put(flat);
  ar.put(static_cast<std::uint64_t>(rec_.times.size()));
  ar.put(rec_.times);
  for (int a = 0; a < np_; ++a) ar.put(rec_.speed[a]);
  ar.put(rec_.max_speed);
  ar.put(rec_.x_start);
  ar.put(rec_.max_drift);
  for (double v : {rec_.max_fluid_mach, rec_.max_particle_mach, rec_.max_slip, rec_.rms_slip_sum, rec_.max_slip_rel,
                   rec_.output_seconds, loop_seconds})
    ar.put(v);
  const auto& snapshots = rec_.snapshots.written();
  ar.put(static_cast<std::uint64_t>(snapshots.size()));
  for (const auto& [t, name] : snapshots) {
    ar.put(t);
    ar.put(name);
  }
  ar.put(static_cast<std::uint64_t>(out_.files.size()));
  for (const auto& [path, content] : out_.files) {
    ar.put(path);
    ar.put(content);
  }
  ar.put(rec_.contacts_csv);
  for (const SeriesAnalysis* a : analyses_) a->save(ar);
  write_file_atomic(file, ar.finish());
}

void CoupledRun::load_checkpoint(Reader& in, long resume_step) {
  solver_.load(in);
  in.section(accumulators_section, accumulators_version);
  const std::size_t width = out_.series.columns.size();
  const std::uint64_t nrows = in.get_uint64();
  if (nrows > static_cast<std::uint64_t>(s_.steps) + 1) in.fail(std::to_string(nrows) + " time-series rows");
  const std::vector<double> flat = in.get_doubles(static_cast<std::size_t>(nrows) * width);
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(nrows));
  for (std::size_t i = 0; i < rows.size(); ++i)
    rows[i].assign(flat.begin() + static_cast<std::ptrdiff_t>(i * width),
                   flat.begin() + static_cast<std::ptrdiff_t>((i + 1) * width));
  CoupledRecord r;
  const std::uint64_t n_track = in.get_uint64();
  if (n_track > static_cast<std::uint64_t>(resume_step) + 1) in.fail(std::to_string(n_track) + " tracked steps");
  r.times = in.get_doubles(n_track);
  r.speed.resize(np_);
  for (int a = 0; a < np_; ++a) r.speed[a] = in.get_doubles(n_track);
  const std::size_t nb = static_cast<std::size_t>(np_);
  r.max_speed = in.get_doubles(nb);
  r.x_start = in.get_doubles(nb);
  r.max_drift = in.get_doubles(nb);
  for (double* v : {&r.max_fluid_mach, &r.max_particle_mach, &r.max_slip, &r.rms_slip_sum, &r.max_slip_rel,
                    &r.output_seconds, &r.loop_seconds_before})
    *v = in.get_double();
  auto& snapshots = r.snapshots.written();
  snapshots.resize(static_cast<std::size_t>(in.get_uint64()));
  for (auto& [t, name] : snapshots) {
    t = in.get_double();
    name = in.get_string();
  }
  const std::uint64_t nfiles = in.get_uint64();
  if (nfiles > 2 * snapshots.size())
    in.fail(std::to_string(nfiles) + " output files for " + std::to_string(snapshots.size()) + " snapshots");
  std::vector<std::pair<std::string, std::string>> files(static_cast<std::size_t>(nfiles));
  for (auto& [path, content] : files) {
    path = in.get_string();
    content = in.get_string();
  }
  r.contacts_csv = in.get_string();
  for (SeriesAnalysis* a : analyses_) a->load(in);
  in.expect_end();
  out_.series.rows = std::move(rows);
  rec_ = std::move(r);
  out_.files = std::move(files);
}


// Wall time of the output observers (health check, rows, fields): the "output" share.
class TimedGroup : public Observer {
 public:
  TimedGroup(std::vector<Observer*> inner, double& seconds) : inner_(std::move(inner)), seconds_(seconds) {}
  void after_step(long step, long last) override {
    const auto t0 = Clock::now();
    for (Observer* o : inner_) o->after_step(step, last);
    seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }

 private:
  std::vector<Observer*> inner_;
  double& seconds_;
};

json particles_summary(const CaseSpec& c, const LatticeUnits& u, const coupling::CoupledSolver& solver,
                       const CoupledRecord& rec, const std::vector<int>& markers) {
  const dem::Particles& P = solver.dem().particles();
  json all = json::array();
  for (int a = 0; a < solver.bodies(); ++a) {
    const auto& p = c.particles[a];
    const Terminal term = terminal_speed(rec.times, rec.speed[a]);
    const double vmax = u.velocity_to_phys(rec.max_speed[a]);
    json pj;
    pj["final_position"] = {u.length_to_phys(P.x[a]), u.length_to_phys(P.y[a])};
    pj["final_velocity"] = {u.velocity_to_phys(P.u[a]), u.velocity_to_phys(P.v[a])};
    pj["final_angular_velocity"] = u.angular_velocity_to_phys(P.omega[a]);
    pj["max_speed"] = vmax;
    pj["max_reynolds"] = vmax * p.diameter / c.fluid->kinematic_viscosity;
    pj["terminal_velocity"] = number_or_null(term.speed);
    pj["time_of_max_speed"] = term.t_peak;
    pj["plateau"] = {{"start", term.plateau_start}, {"end", term.plateau_end}, {"mean_speed", term.plateau_mean}};
    pj["max_lateral_drift"] = u.length_to_phys(rec.max_drift[a]);
    pj["markers"] = markers[a];
    pj["marker_spacing_lu"] = std::numbers::pi * u.length_to_lu(p.diameter) / markers[a];
    pj["diameter_lu"] = u.length_to_lu(p.diameter);
    all.push_back(pj);
  }
  return all;
}

// Wall-clock measurements: run_case files them under "performance", apart from the results.
json timing_summary(const coupling::CoupledSolver& solver, const Grid& g, double loop_seconds, double output_seconds) {
  const coupling::Timings& tm = solver.timings();
  const double steps_d = static_cast<double>(std::max(1L, tm.steps));
  json timing;
  timing["loop_seconds"] = loop_seconds;
  timing["per_step_seconds"] = {{"lattice", tm.lattice / steps_d}, {"ib", tm.ib / steps_d}, {"dem", tm.dem / steps_d},
                                {"output", output_seconds / steps_d}};
  timing["lattice_share"] = tm.lattice / loop_seconds;
  timing["ib_share"] = tm.ib / loop_seconds;
  timing["dem_share"] = tm.dem / loop_seconds;
  timing["ib_dem_share"] = (tm.ib + tm.dem) / loop_seconds;
  timing["output_share"] = output_seconds / loop_seconds;
  // MLUPS of the collide-and-stream sweeps alone: what the same lattice would do without bodies.
  timing["lattice_only_mlups"] = tm.lattice > 0 ? static_cast<double>(g.cells()) * steps_d / tm.lattice / 1e6 : 0.0;
  timing["coupled_mlups"] = loop_seconds > 0 ? static_cast<double>(g.cells()) * steps_d / loop_seconds / 1e6 : 0.0;
  timing["coupled_over_lattice_mlups"] = timing["lattice_only_mlups"].get<double>() > 0
                                             ? timing["coupled_mlups"].get<double>() / timing["lattice_only_mlups"].get<double>()
                                             : 0.0;
  // What one marker costs in lattice node updates: (IB + DEM) / markers over lattice / nodes.
  const double markers = static_cast<double>(solver.markers().size());
  timing["markers"] = markers;
  timing["node_updates_per_marker"] = markers > 0 && tm.lattice > 0
                                          ? ((tm.ib + tm.dem) / markers) / (tm.lattice / static_cast<double>(g.cells()))
                                          : 0.0;
  const coupling::Timings::IbParts& p = tm.ib_parts;
  const double ib_steps = static_cast<double>(std::max(1L, p.steps));
  timing["ib_parts_per_step_seconds"] = {{"patch", p.patch / ib_steps},     {"moments", p.moments / ib_steps},
                                         {"forcing", p.forcing / ib_steps}, {"loads", p.loads / ib_steps},
                                         {"hand_over", p.hand_over / ib_steps}};
  return timing;
}

json coupled_metrics(const CaseSpec& c, const FluidSetup& s, const coupling::CoupledSolver& solver,
                     const CoupledRecord& rec, const json& particles, double u_scale, double u0_phys) {
  const LatticeUnits& u = s.units;
  const double steps_d = static_cast<double>(std::max(1L, solver.timings().steps));
  json m = json::object();
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  m["max_mach"] = std::max(rec.max_fluid_mach, rec.max_particle_mach);
  m["max_fluid_mach"] = rec.max_fluid_mach;
  m["max_particle_mach"] = rec.max_particle_mach;
  m["velocity_scale_estimate"] = u_scale;
  m["dem_substeps"] = solver.substeps();
  m["ib_max_slip"] = u.velocity_to_phys(rec.max_slip);
  m["ib_mean_rms_slip"] = u.velocity_to_phys(rec.rms_slip_sum / steps_d);
  m["ib_max_slip_over_speed"] = rec.max_slip_rel;
  if (solver.bodies() > 0) {
    const json& p0 = particles[0];
    m["terminal_velocity"] = p0["terminal_velocity"];
    m["max_speed"] = p0["max_speed"];
    m["max_reynolds"] = p0["max_reynolds"];
    m["terminal_reynolds"] = p0["terminal_velocity"].is_number()
                                 ? json(p0["terminal_velocity"].get<double>() * c.particles[0].diameter /
                                        c.fluid->kinematic_viscosity)
                                 : json(nullptr);
    m["time_of_max_speed"] = p0["time_of_max_speed"];
    m["lateral_drift_over_diameter"] = p0["max_lateral_drift"].get<double>() / c.particles[0].diameter;
  }
  m["contact_impact_velocity"] = u0_phys;  // U_0 of the calibration ("auto": the settling estimate)
  return m;
}

// Analysis "body_forces": the hydrodynamic force on each body (columns fx_N, fy_N) averaged over
// the rows of the last tenth of the run, and the domain-mean fluid velocity at the end, from
// which a user forms a drag coefficient of any obstacle flow.
void add_body_forces(const RunOutput& out, int bodies, const lbm::Lattice& lat, const LatticeUnits& u, json& m) {
  const auto& cols = out.series.columns;
  const auto& rows = out.series.rows;
  const double t_from = 0.9 * rows.back()[0];
  for (int a = 0; a < bodies; ++a) {
    const auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name + "_" + std::to_string(a)) - cols.begin());
    };
    const std::size_t cx = col("fx"), cy = col("fy");
    double sx = 0.0, sy = 0.0;
    int n = 0;
    for (const auto& row : rows)
      if (row[0] >= t_from) {
        sx += row[cx];
        sy += row[cy];
        ++n;
      }
    m["mean_force_x_" + std::to_string(a)] = sx / n;
    m["mean_force_y_" + std::to_string(a)] = sy / n;
  }
  std::vector<double> ux, uy;
  lat.velocity_field(ux, uy);
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < ux.size(); ++i) {
    mx += ux[i];
    my += uy[i];
  }
  m["mean_fluid_velocity"] = {u.velocity_to_phys(mx / ux.size()), u.velocity_to_phys(my / ux.size())};
  m["force_averaging_time"] = rows.back()[0] - t_from;
}

// The time loop of a run from `first` to its end, with the observers of one process.
struct LoopOf {
  Simulation& sim;
  long first;
  const std::set<long>& field_steps;
  const std::vector<Observer*>& observers;
};

// The loop on several processes (verification/run/block_loop.hpp): the fluid in blocks from the
// state the run starts from (a checkpoint's, whatever number of ranks wrote it), the observers
// on rank 0 over the lattice gathered where they read it: the rows, the health check, the
// fields, the checkpoints, the end, and every step for the momentum budget.
void run_on_blocks(const CaseSpec& c, const FluidSetup& s, const Checkpointing& ckpt, coupling::CoupledSolver& solver,
                   const LoopOf& loop, json& summary) {
  solver.distribute(case_decomposition(s.grid, c.run.decomposition), parallel::rank(), c.run.halo_overlap);
  const long every_checkpoint = checkpoint_every(ckpt, s.units);
  const bool each_step = c.has_analysis("momentum_budget");
  const auto gather_at = [&](long step, long last) {
    return each_step || observers_read_lattice(step, last, s.output_every) || loop.field_steps.count(step) ||
           (every_checkpoint > 0 && step % every_checkpoint == 0);
  };
  RootObservers on_root([&] { solver.gather_lattice(); }, gather_at, loop.observers);
  run_time_loop(loop.sim, loop.first, s.steps, {&on_root});
  add_block_performance(*solver.blocks(), summary["performance"]);
}

}  // namespace

RunOutput run_coupled(const CaseSpec& c, Progress& progress) { return run_coupled(c, progress, Checkpointing{}); }

RunOutput run_coupled(const CaseSpec& c, Progress& progress, const Checkpointing& ckpt) {
  check_coupled_case(c);
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  std::vector<std::string> warnings;
  // Resume: the checkpoint's case is compared with this one before anything is built; the
  // solver and the accumulators are read once they exist (below).
  ResumePoint resume;
  if (ckpt.resume) open_checkpoint(c, ckpt, s.steps, run_section, run_section_version, resume);
  const double u_scale = particle_velocity_scale(c);
  check_mach(c, u, u_scale, "particle velocity scale (settling estimate or initial motion)");
  const std::vector<int> markers = marker_counts(c, u, warnings);
  const double u0_phys = c.contact.impact_velocity ? *c.contact.impact_velocity : u_scale;
  if (!c.contact.impact_velocity && !(u0_phys > 0.0))
    throw InputError("contact.impact_velocity",
                     "\"auto\" needs gravity and a density different from the fluid's; give a value > 0");
  coupling::CoupledSolver solver = make_solver(c, s, u0_phys, markers, warnings);
  if (parallel::is_root())
    for (const auto& w : warnings) std::cerr << "ibdem: warning: " << w << "\n";

  const auto analyses = make_suspension_analyses(c, solver, u);
  std::vector<SeriesAnalysis*> analysis_ptrs;
  for (const auto& a : analyses) analysis_ptrs.push_back(a.get());
  CoupledRun run(c, s, solver, analysis_ptrs);
  CoupledRecord& rec = run.record();
  const std::set<long> field_steps = field_output_steps(c, u, s.steps);
  const auto loop_start = Clock::now();
  const auto loop_seconds = [&] {
    return rec.loop_seconds_before + std::chrono::duration<double>(Clock::now() - loop_start).count();
  };
  resume_or_start(ckpt, resume, [&](Reader& in) { run.load_checkpoint(in, resume.step); }, [&] {
    run.track(0);
    run.add_row(0);
    if (field_steps.count(0)) run.write_fields(0);
  });
  CoupledSimulation sim(solver, u);
  EachStep stats([&](long step) { run.after_step(step); });
  LatticeHealth health(solver.lattice(), u, c.run.mach_limit, [&] { run.health_checked(); });
  Every rows(s.output_every, [&](long step) { run.add_row(step); });
  AtSteps fields(field_steps, [&](long step) { run.write_fields(step); });
  TimedGroup output({&health, &rows, &fields}, rec.output_seconds);
  StopAtStep stop_hook;
  Checkpointer checkpoints([&](long step) { run.save_checkpoint(ckpt.file, step, loop_seconds()); }, ckpt.file,
                           checkpoint_every(ckpt, u), u);
  ProgressObserver shown(progress, sim);
  // The analyses see each step before the rows that read them.
  std::vector<Observer*> observers{&stats};
  observers.insert(observers.end(), analysis_ptrs.begin(), analysis_ptrs.end());
  observers.insert(observers.end(), {&output, &stop_hook, &checkpoints, &shown});
  if (parallel::size() == 1) run_time_loop(sim, resume.step + 1, s.steps, observers);
  else run_on_blocks(c, s, ckpt, solver, {sim, resume.step + 1, field_steps, observers}, run.out().summary);
  const double seconds = loop_seconds();
  RunOutput out = std::move(run.out());
  rec.snapshots.finish(out.files);
  if (!rec.contacts_csv.empty()) out.files.emplace_back("contacts.csv", std::move(rec.contacts_csv));

  json& sum = out.summary;
  sum["lattice"] = lattice_summary(s, s.steps);
  sum["lattice"]["dem_substeps"] = solver.substeps();
  sum["lattice"].update(ib_summary(c));
  sum["particles"] = particles_summary(c, u, solver, rec, markers);
  sum["contacts"] = contacts_summary(u, solver.dem().contact_log());
  sum["timing"] = timing_summary(solver, s.grid, seconds, rec.output_seconds);
  sum["metrics"] = coupled_metrics(c, s, solver, rec, sum["particles"], u_scale, u0_phys);
  if (c.has_analysis("body_forces")) add_body_forces(out, solver.bodies(), solver.lattice(), u, sum["metrics"]);
  for (const auto& a : analyses) a->add_metrics(sum["metrics"]);
  sum["warnings"] = warnings;
  return out;
}

}  // namespace ibdem
