#pragma once
// The DEM system: particles, box walls, the contact model and the per-pair contact histories,
// advanced by a second-order step (METHOD.md §4).  One algorithm for disks in a plane (System)
// and spheres in space (SphereSystem), the dimension a type (dimension.hpp); the plane's
// trajectories are those of the 2D-only code it replaced, bit for bit.
//
// Integrator.  Velocity Verlet (kick–drift–kick) with the velocity-dependent damping evaluated
// on the predicted velocity v_n + dt a_n, which keeps the scheme second order.  Velocity
// Verlet alone is first order for a dashpot: the damping force jumps from 0 to −2 γ_n m U_n at
// first touch (and the elastic force has a kink), and the trapezoidal impulse of a step that
// contains the jump is wrong by O(F dt) (BENCHMARKS.md A2).  Here a step in which a contact
// starts or ends locates the zero crossing of the overlap by linear interpolation,
// s = δ_n/(δ_n − δ_{n+1}), and that contact's impulse over the step is the trapezoid over
// the part of the step in which it was active:
//   onset: (1 − s) dt (F_on + F_{n+1})/2,  F_on the force at δ = 0 (pure damping);
//   exit:  s dt (F_n + F_off)/2,           F_off the force at δ = 0.
// The second half-kick carries whatever the first half-kick did not.  Forces at δ = 0 have no
// tangential part (the Coulomb bound μ k_n δ vanishes).  All parts of a contact's impulse are
// applied in the frame at the new positions, so linear and angular momentum of the pair are
// conserved to round-off.  A contact that starts and ends inside one step is missed; with
// dt = T_c/100 it cannot occur for impacts near U_0.
//
// Tangential history (Eq. 23): ε_{n+1} = ε_n + dt U_t(n+½), with U_t from the half-step
// velocities and the mid-step geometry, then the Coulomb truncation at the new positions.  For
// spheres ε_n is first turned into the new tangent plane (its length kept) and the increment
// projected onto it, so that the spring stays in the contact plane as the pair rolls.
//
// Lubrication (METHOD.md §7, off unless set_lubrication() switches it on): every pair and every
// body–wall pair with a gap below h_c, in contact or not, gets the correction's normal force
// (lubrication.hpp), evaluated like the dashpot: at the new positions on the predicted velocities.
// It is a damping force, explicit in the step: lubrication_time_step() is the longest step that
// keeps it stable and monotone.
//
// Bodies with prescribed motion move with their own velocity and act as infinite masses.
// External loads (fx_ext, fy_ext, torque_ext) are held fixed over a step: the caller sets them
// (gravity, the hydrodynamic load) before calling step().

#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "solver/core/archive.hpp"
#include "solver/dem/contact_kernel.hpp"
#include "solver/dem/contact_model.hpp"
#include "solver/dem/dimension.hpp"
#include "solver/dem/lubrication.hpp"
#include "solver/dem/neighbor_search.hpp"
#include "solver/dem/particles.hpp"

namespace ibdem::dem {

// Summary of one contact pair over the run (INTERFACE.md "contacts").  body_a is a particle,
// body_b a particle with a larger index or a wall id (see body_name()).
struct ContactRecord {
  int body_a = 0;
  int body_b = 0;
  double first_time = std::numeric_limits<double>::quiet_NaN();  // start of the first episode
  double last_time = std::numeric_limits<double>::quiet_NaN();   // end of the last (or now)
  double duration = 0.0;   // total time in contact, zero crossings interpolated within a step
  int count = 0;           // contact episodes
  double max_overlap = 0.0;
  double max_overlap_over_radius = 0.0;  // max_overlap / R_eq of the pair
  // Relative normal velocity U_ij·n (positive while approaching) just before the first contact
  // starts and just after it ends; restitution = −after/before.  NaN until known.
  double normal_velocity_before = std::numeric_limits<double>::quiet_NaN();
  double normal_velocity_after = std::numeric_limits<double>::quiet_NaN();
  double restitution = std::numeric_limits<double>::quiet_NaN();
  bool ongoing = false;  // in contact now; duration and last_time then run up to now
};

struct PairOverlap {
  int body_a = 0;
  int body_b = 0;
  double overlap = 0.0;
};

// A contact as it stands at the current time (for tests and diagnostics).  T: the tangential
// value, a double along t = e_z × n in the plane, a Vec3 in the tangent plane in space.
template <class T>
struct BasicContactSnapshot {
  int body_a = 0;
  int body_b = 0;
  double overlap = 0.0;
  double normal_force = 0.0;  // on body_a along n (a → b)
  T tangential_force = zero_value<T>();  // on body_a
  double elastic_normal = 0.0;  // k_n δ
  T history = zero_value<T>();  // ε
  bool sliding = false;
};
using ContactSnapshot = BasicContactSnapshot<double>;

enum class SearchMethod { cell_list, brute_force };

template <class D>
class BasicSystem {
 public:
  using Vec = typename D::Vec;
  using Spin = typename D::Spin;
  using Tangent = typename D::Tangent;
  using Frame = typename D::Frame;
  using ParticlesType = typename D::Particles;
  using BoxType = typename D::Box;
  using Snapshot = BasicContactSnapshot<Tangent>;

  BasicSystem(ContactModel model, BoxType box);

  int add_particle(const typename D::Spec& s);
  ParticlesType& particles() { return p_; }
  const ParticlesType& particles() const { return p_; }
  const BoxType& box() const { return box_; }
  const ContactModel& model() const { return model_; }

  // External load of particle i, held fixed over the following steps until set again.
  void set_external_load(int i, const Vec& force, const Spin& torque);

  // Recompute the contact forces at the current state.  Needed after editing positions or
  // velocities by hand; adding a particle does it on the next step.  Contacts already
  // overlapping start here (at the current time) with ε = 0.
  void refresh();
  void step(double dt);
  // Impulse the walls have given the particles (not the prescribed ones) since construction, with
  // the weights of the two half-kicks: a particle's momentum changes over a step by its external
  // load times dt plus its contact impulse, and the contact impulses between particles cancel, so
  // sum_i m_i u_i - (external impulse) - wall_impulse() stays constant over the free particles
  // when none is prescribed (a prescribed particle acts on the others as a wall would; tests/dem/conservation_test.cpp).
  const Vec& wall_impulse() const { return wall_impulse_; }
  double time() const { return time_; }
  void set_time(double t) { time_ = t; }

  void set_search(SearchMethod m) { search_ = m; }

  // The lubrication correction, in the system's units (h_c, h_min and mu).  Throws
  // std::invalid_argument on parameters lubrication.hpp refuses.
  void set_lubrication(const LubricationParameters& p);
  const LubricationParameters& lubrication() const { return lub_; }
  // Half the shortest relaxation time m / (R(h_min) − R(h_c)) of a free particle against a wall
  // (a pair of particles relaxes no faster), infinity with the correction off.  A step at most this
  // long makes the explicit damping decay monotonically (RK2 factor 1 − z + z²/2 with z ≤ 1/2).
  double lubrication_time_step() const;
  // Gap below which the correction acts (0 with it off): the contact search's margin.
  double lubrication_reach() const { return lub_.enabled ? lub_.cutoff : 0.0; }

  // Pair coefficients and times of the calibration (a, b: particles or a wall id in b).
  double equivalent_radius(int a, int b) const;
  double effective_mass(int a, int b) const;
  PairCoefficients coefficients(int a, int b) const;
  double contact_duration(int a, int b) const { return model_.contact_duration(equivalent_radius(a, b)); }
  double max_overlap_target(int a, int b) const { return model_.max_overlap(equivalent_radius(a, b)); }
  // The shortest T_c any pair of the system can have: at the smallest R_eq, the smallest radius.
  double shortest_contact_duration() const;
  double time_step(int steps_per_contact = 100) const {
    return dem::time_step(shortest_contact_duration(), steps_per_contact);
  }
  // DEM steps per fluid step of length fluid_dt while surfaces are close: steps_per_contact per
  // shortest contact duration, and no step longer than lubrication_time_step().
  int substeps(double fluid_dt, int steps_per_contact) const;

  std::vector<ContactRecord> contact_log() const;
  std::vector<PairOverlap> overlaps() const;   // contacts active now
  double overlap(int a, int b) const;          // max(δ, 0) for any pair, active or not
  std::vector<Snapshot> contacts() const;      // contacts active now
  int active_contacts() const { return static_cast<int>(states_.size()); }

  // Checkpoint (solver/core/archive.hpp): every particle array, the time, the active contacts
  // with their tangential histories, the contact log, the dirty flag and the search method.
  // Box and contact model are configuration: load() throws ArchiveError unless they equal the
  // saved ones (and, if particles were added before load(), unless count, radii, masses,
  // inertias and prescribed flags match).  On a throw the system is unchanged.
  void save(Archive& out) const;
  void load(Reader& in);

 private:
  // Component arrays of the work state: one std::vector per component.
  using Components = std::array<std::vector<double>, D::dim>;
  using SpinComponents = std::array<std::vector<double>, D::spin_dim>;

  struct ContactState {
    std::uint64_t key = 0;
    int a = 0, b = 0;
    Tangent history = zero_value<Tangent>();  // ε
    double f_n = 0.0;   // force on a at the current time, along n, and its tangential part
    Tangent f_t = zero_value<Tangent>();
    double elastic = 0.0;
    double overlap = 0.0;
    bool sliding = false;
    double t_on = 0.0;  // start of the current episode
  };
  struct Transition {  // a contact that started or ended inside the last step
    int a = 0, b = 0;
    bool onset = false;
    double s = 0.0;          // fraction of the step at the zero crossing
    double impulse_n = 0.0;  // this contact's own normal impulse over the step (on a, along n)
    Vec n = Vec::Zero();
    double t_on = 0.0;       // start of the episode
  };

  static std::uint64_t key_of(int a, int b);
  static ContactState state_of(std::uint64_t key);  // key, a and b of the contact of `key`
  static bool valid_pair(const ContactState& c, int n);
  template <class X>
  Frame frame(int a, int b, const X& x) const;
  Frame mid_frame(int a, int b) const;
  template <class U>
  Vec velocity_difference(int a, int b, const U& u) const;
  template <class W>
  Spin spin_of(int b, const W& w) const;
  void candidates(std::vector<std::uint64_t>& keys);
  // The correction's force of every pair in near_ at the current positions on the velocities u,
  // into the current contact forces and, if kick, the second half-kick's.
  template <class U>
  void add_lubrication(const U& u, bool kick);
  // Adds the contact's force to forces and torques (both bodies) and, for a wall on a free
  // particle, to wall.
  template <class F, class T>
  void apply(int a, int b, const Frame& f, double f_n, const Tangent& f_t, F& forces, T& torques, Vec& wall) const;
  void apply_now(const ContactState& c, const Frame& f);
  void evaluate(ContactState& c, const Frame& f1, const Tangent& history) const;
  void log_onset(const ContactState& c, double t_on, double u_n_before);
  void log_exit(const ContactState& c, double t_off, double u_n_after);
  void log_overlap(const ContactState& c);
  void clear_contact_forces();

  // The stages of step().
  void first_half_kick_and_drift(double dt);
  Tangent mid_step_tangential_velocity(int a, int b) const;
  double crossing_normal_velocity(int a, int b, const Vec& nrm, double s) const;
  void continue_contact(ContactState c, double dt);
  void start_contact(std::uint64_t key, double dt);
  void end_contact(const ContactState& c, double dt);
  void second_half_kick(double dt);
  void log_transitions(double dt);

  // The parts of save() and load().
  void save_contacts(Archive& out) const;
  void check_configuration(Reader& in) const;
  ParticlesType read_particles(Reader& in) const;
  std::vector<ContactState> read_contacts(Reader& in, int n) const;
  std::map<std::uint64_t, ContactRecord> read_contact_log(Reader& in, int n) const;

  ContactModel model_;
  BoxType box_;
  LubricationParameters lub_;
  ParticlesType p_;
  double time_ = 0.0;
  bool dirty_ = true;
  SearchMethod search_ = SearchMethod::cell_list;
  BasicVerletPairs<D> pair_search_;  // the cell list behind a list of near pairs kept over sub-steps

  Vec wall_force_ = Vec::Zero();    // walls' part of the contact forces
  Vec wall_kick_ = Vec::Zero();     // walls' part of the second half-kick forces (k_)
  Vec wall_impulse_ = Vec::Zero();  // see wall_impulse()
  std::vector<ContactState> states_;  // active contacts, sorted by key
  std::map<std::uint64_t, ContactRecord> log_;

  // Work arrays of a step, kept to avoid reallocating.
  Components x0_, u0_;   // state at t_n
  SpinComponents w0_;
  Components up_;        // predicted velocities at t_{n+1}
  SpinComponents wp_;
  Components k_;         // contact forces and torques of the second half-kick
  SpinComponents kt_;
  std::vector<ContactState> next_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint64_t> near_;  // pairs within the lubrication's reach (with it on)
  std::vector<Transition> transitions_;
  PairList pairs_;
};

using System = BasicSystem<Disks>;
using SphereSystem = BasicSystem<Spheres>;

extern template class BasicSystem<Disks>;
extern template class BasicSystem<Spheres>;

}  // namespace ibdem::dem
