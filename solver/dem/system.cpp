#include "solver/dem/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solver/dem/contact_kernel.hpp"

namespace ibdem::dem {

namespace {

double wrap(double x, double length) { return x - length * std::floor(x / length); }

// Fraction of a step at which a distance that went from d0 to d1 crosses zero, in [0, 1].
double crossing_fraction(double d0, double d1) { return d0 == d1 ? 0.0 : std::clamp(d0 / (d0 - d1), 0.0, 1.0); }

}  // namespace

template <class D>
BasicSystem<D>::BasicSystem(ContactModel model, BoxType box) : model_(std::move(model)), box_(box) {
  box_.validate();
}

template <class D>
int BasicSystem<D>::add_particle(const typename D::Spec& s) {
  dirty_ = true;
  return p_.add(s);
}

template <class D>
void BasicSystem<D>::set_external_load(int i, const Vec& force, const Spin& torque) {
  auto f = D::force_ext(p_);
  auto t = D::torque_ext(p_);
  for (int k = 0; k < D::dim; ++k) (*f[k])[i] = force[k];
  if constexpr (D::spin_dim == 1) (*t[0])[i] = torque;
  else for (int k = 0; k < D::spin_dim; ++k) (*t[k])[i] = torque[k];
}

template <class D>
std::uint64_t BasicSystem<D>::key_of(int a, int b) {
  // The plane's walls (b = −1 … −4) sort before the particles of the same a; the back and front
  // walls of a box (−5, −6) after them.
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b + 4);
}

template <class D>
typename BasicSystem<D>::ContactState BasicSystem<D>::state_of(std::uint64_t key) {
  ContactState c;
  c.key = key;
  c.a = static_cast<int>(key >> 32);
  c.b = static_cast<int>(static_cast<std::uint32_t>(key & 0xffffffffu)) - 4;
  return c;
}

template <class D>
double BasicSystem<D>::equivalent_radius(int a, int b) const {
  return is_wall(b) ? ContactModel::wall_equivalent_radius(p_.radius[a])
                    : ContactModel::equivalent_radius(p_.radius[a], p_.radius[b]);
}

template <class D>
double BasicSystem<D>::effective_mass(int a, int b) const {
  const double m_b = is_wall(b) ? ContactModel::infinite_mass : p_.contact_mass(b);
  return ContactModel::reduced_mass(p_.contact_mass(a), m_b);
}

template <class D>
PairCoefficients BasicSystem<D>::coefficients(int a, int b) const {
  return model_.pair(equivalent_radius(a, b), effective_mass(a, b));
}

template <class D>
double BasicSystem<D>::shortest_contact_duration() const {
  if (p_.size() == 0) throw std::logic_error("no particles");
  const double r_min = *std::min_element(p_.radius.begin(), p_.radius.end());
  return model_.contact_duration(r_min);
}

// The frame of the pair at positions x (component arrays).
template <class D>
template <class X>
typename D::Frame BasicSystem<D>::frame(int a, int b, const X& x) const {
  const Vec xa = value_at<Vec>(x, a);
  if (is_wall(b)) {
    const Wall w = wall_of(b);
    return D::wall_frame(wall_normal<D>(w), wall_gap<D>(box_, w, xa), p_.radius[a]);
  }
  return D::pair_frame(D::separation(box_, xa, value_at<Vec>(x, b)), p_.radius[a], p_.radius[b]);
}

// Geometry half-way through the step, for the tangential increment dt U_t(n+½).
template <class D>
typename D::Frame BasicSystem<D>::mid_frame(int a, int b) const {
  const auto x1 = D::position(p_);
  if (is_wall(b)) {
    const Wall w = wall_of(b);
    const double gap = 0.5 * (wall_gap<D>(box_, w, value_at<Vec>(x0_, a)) + wall_gap<D>(box_, w, value_at<Vec>(x1, a)));
    return D::wall_frame(wall_normal<D>(w), gap, p_.radius[a]);
  }
  const Vec d0 = D::separation(box_, value_at<Vec>(x0_, a), value_at<Vec>(x0_, b));
  const Vec d1 = D::separation(box_, value_at<Vec>(x1, a), value_at<Vec>(x1, b));
  return D::pair_frame(0.5 * (d0 + d1), p_.radius[a], p_.radius[b]);
}

template <class D>
template <class U>
typename D::Vec BasicSystem<D>::velocity_difference(int a, int b, const U& u) const {
  const Vec ua = value_at<Vec>(u, a);
  return is_wall(b) ? ua : Vec(ua - value_at<Vec>(u, b));
}

template <class D>
template <class W>
typename D::Spin BasicSystem<D>::spin_of(int b, const W& w) const {
  return is_wall(b) ? zero_value<Spin>() : value_at<Spin>(w, b);
}

template <class D>
void BasicSystem<D>::set_lubrication(const LubricationParameters& p) {
  p.validate();
  lub_ = p;
  dirty_ = true;
}

template <class D>
double BasicSystem<D>::lubrication_time_step() const {
  double dt = std::numeric_limits<double>::infinity();
  if (!lub_.enabled) return dt;
  for (int i = 0; i < p_.size(); ++i) {
    if (p_.prescribed[i]) continue;
    const double a = p_.radius[i];
    const double r = lubrication_resistance(D::dim, lub_.viscosity, a, lub_.minimum) -
                     lubrication_resistance(D::dim, lub_.viscosity, a, lub_.cutoff);
    dt = std::min(dt, 0.5 * p_.mass[i] / r);
  }
  return dt;
}

template <class D>
int BasicSystem<D>::substeps(double fluid_dt, int steps_per_contact) const {
  const int n = dem::substeps(fluid_dt, shortest_contact_duration(), steps_per_contact);
  if (!lub_.enabled) return n;
  return std::max(n, static_cast<int>(std::ceil(fluid_dt / lubrication_time_step())));
}

// Contacts (overlapping pairs, sorted keys) and, with lubrication on, every pair closer than h_c
// (near_, sorted).  Without lubrication the search and its results are those of contacts alone.
template <class D>
void BasicSystem<D>::candidates(std::vector<std::uint64_t>& keys) {
  keys.clear();
  near_.clear();
  const double margin = lubrication_reach();
  if (search_ == SearchMethod::cell_list) {
    pair_search_.pairs(p_, box_, margin, pairs_);
  } else {
    brute_force_pairs(p_, box_, pairs_, margin);
  }
  const auto x = D::position(p_);
  for (const auto& [i, j] : pairs_) {
    if (margin > 0.0) near_.push_back(key_of(i, j));
    if (margin == 0.0 || frame(i, j, x).overlap > 0.0) keys.push_back(key_of(i, j));
  }
  for (int i = 0; i < p_.size(); ++i) {
    if (p_.prescribed[i]) continue;
    for (Wall w : D::wall_list) {
      if (!box_.has_wall(w)) continue;
      const double gap = wall_gap<D>(box_, w, value_at<Vec>(x, i));
      if (p_.radius[i] > gap) keys.push_back(key_of(i, wall_body(w)));
      if (margin > 0.0 && gap - p_.radius[i] < margin) near_.push_back(key_of(i, wall_body(w)));
    }
  }
  std::sort(keys.begin(), keys.end());
  std::sort(near_.begin(), near_.end());
}

template <class D>
template <class U>
void BasicSystem<D>::add_lubrication(const U& u, bool kick) {
  auto forces = D::force_contact(p_);
  auto torques = D::torque_contact(p_);
  const auto x = D::position(p_);
  const Tangent none = zero_value<Tangent>();
  for (std::uint64_t key : near_) {
    const ContactState c = state_of(key);
    const Frame f = frame(c.a, c.b, x);
    const double a_star = is_wall(c.b) ? p_.radius[c.a] : reduced_radius(p_.radius[c.a], p_.radius[c.b]);
    const double u_n = velocity_difference(c.a, c.b, u).dot(f.n);
    const double f_n = lubrication_force(lub_, D::dim, a_star, -f.overlap, u_n);
    if (f_n == 0.0) continue;
    apply(c.a, c.b, f, f_n, none, forces, torques, wall_force_);
    if (kick) apply(c.a, c.b, f, f_n, none, k_, kt_, wall_kick_);
  }
}

template <class D>
template <class F, class T>
void BasicSystem<D>::apply(int a, int b, const Frame& f, double f_n, const Tangent& f_t, F& forces, T& torques,
                           Vec& wall) const {
  const Vec force = f_n * f.n + D::tangential_vector(f, f_t);
  add_at(forces, a, force);
  add_at(torques, a, Spin(torque_on_i(f, f_t)));
  if (is_wall(b) && !p_.prescribed[a]) wall += force;
  if (!is_wall(b)) {
    add_at(forces, b, Vec(-force));
    add_at(torques, b, Spin(torque_on_j(f, f_t)));
  }
}

// The contact's force into the particles' contact forces (the force at the current time).
template <class D>
void BasicSystem<D>::apply_now(const ContactState& c, const Frame& f) {
  auto forces = D::force_contact(p_);
  auto torques = D::torque_contact(p_);
  apply(c.a, c.b, f, c.f_n, c.f_t, forces, torques, wall_force_);
}

// Force of the contact at the new positions, damping on the predicted velocities.
template <class D>
void BasicSystem<D>::evaluate(ContactState& c, const Frame& f1, const Tangent& history) const {
  const PairCoefficients k = coefficients(c.a, c.b);
  const auto rv = relative_velocity(f1, velocity_difference(c.a, c.b, up_), spin_of(c.a, wp_), spin_of(c.b, wp_));
  c.overlap = f1.overlap;
  c.elastic = normal_elastic(k.k_n, f1.overlap);
  c.f_n = normal_force(k.k_n, k.gamma_n, k.m_eff, f1.overlap, rv.normal);
  const auto tf = tangential_force(k.k_t, k.gamma_t, k.m_eff, k.mu, c.elastic, history, rv.tangential);
  c.f_t = tf.force;
  c.history = tf.history;
  c.sliding = tf.sliding;
}

template <class D>
void BasicSystem<D>::refresh() {
  const auto vel = D::velocity(p_);
  const auto spin = D::spin(p_);
  for (int k = 0; k < D::dim; ++k) up_[k] = *vel[k];
  for (int k = 0; k < D::spin_dim; ++k) wp_[k] = *spin[k];
  clear_contact_forces();
  candidates(keys_);
  next_.clear();
  const auto x = D::position(p_);
  std::size_t is = 0, ik = 0;
  while (is < states_.size() || ik < keys_.size()) {
    const std::uint64_t ks = is < states_.size() ? states_[is].key : UINT64_MAX;
    const std::uint64_t kc = ik < keys_.size() ? keys_[ik] : UINT64_MAX;
    if (kc <= ks) {
      ContactState c;
      if (kc == ks) {
        c = states_[is++];
      } else {
        c = state_of(kc);
        c.t_on = time_;
      }
      ++ik;
      const Frame f1 = frame(c.a, c.b, x);
      const bool is_new = c.key != ks;
      evaluate(c, f1, c.history);
      if (is_new) log_onset(c, time_, velocity_difference(c.a, c.b, vel).dot(f1.n));
      apply_now(c, f1);
      log_overlap(c);
      next_.push_back(c);
    } else {
      const ContactState& c = states_[is++];
      const Frame f1 = frame(c.a, c.b, x);
      log_exit(c, time_, velocity_difference(c.a, c.b, vel).dot(f1.n));
    }
  }
  states_.swap(next_);
  add_lubrication(vel, false);
  dirty_ = false;
}

template <class D>
void BasicSystem<D>::clear_contact_forces() {
  wall_force_ = Vec::Zero();
  for (auto* a : D::force_contact(p_)) std::fill(a->begin(), a->end(), 0.0);
  for (auto* a : D::torque_contact(p_)) std::fill(a->begin(), a->end(), 0.0);
}

template <class D>
void BasicSystem<D>::step(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("time step must be > 0");
  if (dirty_) refresh();
  first_half_kick_and_drift(dt);
  wall_impulse_ += 0.5 * dt * wall_force_;  // the first half-kick's share, at t_n
  candidates(keys_);
  clear_contact_forces();
  wall_kick_ = Vec::Zero();
  const int n = p_.size();
  for (auto& a : k_) a.assign(n, 0.0);
  for (auto& a : kt_) a.assign(n, 0.0);
  next_.clear();
  transitions_.clear();
  std::size_t is = 0, ik = 0;
  while (is < states_.size() || ik < keys_.size()) {
    const std::uint64_t ks = is < states_.size() ? states_[is].key : UINT64_MAX;
    const std::uint64_t kc = ik < keys_.size() ? keys_[ik] : UINT64_MAX;
    if (ks == kc) {
      continue_contact(states_[is++], dt);
      ++ik;
    } else if (kc < ks) {
      start_contact(kc, dt);
      ++ik;
    } else {
      end_contact(states_[is++], dt);
    }
  }
  add_lubrication(up_, true);
  second_half_kick(dt);
  wall_impulse_ += 0.5 * dt * wall_kick_;
  log_transitions(dt);
  time_ += dt;
  states_.swap(next_);
  for (const ContactState& c : states_) log_overlap(c);
}

// The state at t_n kept; first half-kick with the force at t_n, drift, and the velocity
// predicted for t_{n+1}.  Each component array is updated with the same scalar arithmetic.
template <class D>
void BasicSystem<D>::first_half_kick_and_drift(double dt) {
  const int n = p_.size();
  const auto x = D::position(p_), u = D::velocity(p_), w = D::spin(p_);
  const auto fc = D::force_contact(p_), fe = D::force_ext(p_);
  const auto tc = D::torque_contact(p_), te = D::torque_ext(p_);
  for (int k = 0; k < D::dim; ++k) x0_[k] = *x[k], u0_[k] = *u[k], up_[k].resize(n);
  for (int k = 0; k < D::spin_dim; ++k) w0_[k] = *w[k], wp_[k].resize(n);
  for (int i = 0; i < n; ++i) {
    if (!p_.prescribed[i]) {
      for (int k = 0; k < D::dim; ++k) {
        const double a = ((*fc[k])[i] + (*fe[k])[i]) / p_.mass[i];
        (*u[k])[i] += 0.5 * dt * a;
        up_[k][i] = (*u[k])[i] + 0.5 * dt * a;
      }
      for (int k = 0; k < D::spin_dim; ++k) {
        const double a = ((*tc[k])[i] + (*te[k])[i]) / p_.inertia[i];
        (*w[k])[i] += 0.5 * dt * a;
        wp_[k][i] = (*w[k])[i] + 0.5 * dt * a;
      }
    } else {
      for (int k = 0; k < D::dim; ++k) up_[k][i] = (*u[k])[i];
      for (int k = 0; k < D::spin_dim; ++k) wp_[k][i] = (*w[k])[i];
    }
    for (int k = 0; k < D::dim; ++k) (*x[k])[i] += dt * (*u[k])[i];
    D::turn(p_, i, dt);
    for (int k = 0; k < D::dim; ++k)
      if (D::periodic(box_, k)) (*x[k])[i] = wrap((*x[k])[i], D::length(box_, k));
  }
}

// Tangential relative velocity at the mid-step geometry, for the increment dt U_t(n+½).
template <class D>
typename D::Tangent BasicSystem<D>::mid_step_tangential_velocity(int a, int b) const {
  const auto u = D::velocity(p_);
  const auto w = D::spin(p_);
  return relative_velocity(mid_frame(a, b), velocity_difference(a, b, u), spin_of(a, w), spin_of(b, w)).tangential;
}

// Relative normal velocity at the zero crossing, interpolated between t_n and the prediction.
template <class D>
double BasicSystem<D>::crossing_normal_velocity(int a, int b, const Vec& nrm, double s) const {
  const Vec du = (1.0 - s) * velocity_difference(a, b, u0_) + s * velocity_difference(a, b, up_);
  return du.dot(nrm);
}

// A contact active at t_n and t_{n+1}: its force at the new positions, in both kicks.
template <class D>
void BasicSystem<D>::continue_contact(ContactState c, double dt) {
  const Frame f1 = frame(c.a, c.b, D::position(p_));
  const Tangent ut = mid_step_tangential_velocity(c.a, c.b);
  evaluate(c, f1, D::turn_history(c.history, f1) + D::in_plane(dt * ut, f1));
  apply_now(c, f1);
  apply(c.a, c.b, f1, c.f_n, c.f_t, k_, kt_, wall_kick_);
  next_.push_back(c);
}

// A contact that starts inside the step: its history and second-kick force from the crossing on,
// with the damping impulse of the onset.
template <class D>
void BasicSystem<D>::start_contact(std::uint64_t key, double dt) {
  ContactState c = state_of(key);
  const Frame f0 = frame(c.a, c.b, x0_);
  const Frame f1 = frame(c.a, c.b, D::position(p_));
  const double s = f0.overlap > 0.0 ? 0.0 : crossing_fraction(f0.overlap, f1.overlap);
  const Tangent ut = mid_step_tangential_velocity(c.a, c.b);
  evaluate(c, f1, D::in_plane((1.0 - s) * dt * ut, f1));
  c.t_on = time_ + s * dt;
  const PairCoefficients k = coefficients(c.a, c.b);
  const double f_on = -2.0 * k.gamma_n * k.m_eff * crossing_normal_velocity(c.a, c.b, f1.n, s);
  apply_now(c, f1);
  const double kn = (1.0 - s) * (f_on + c.f_n);
  const Tangent kt = (1.0 - s) * c.f_t;
  apply(c.a, c.b, f1, kn, kt, k_, kt_, wall_kick_);
  transitions_.push_back({c.a, c.b, true, s, 0.5 * dt * kn, f1.n, c.t_on});
  next_.push_back(c);
}

// A contact that ends inside the step: the second kick takes back the force after the crossing
// and adds the damping impulse of the exit.
template <class D>
void BasicSystem<D>::end_contact(const ContactState& c, double dt) {
  const Frame f1 = frame(c.a, c.b, D::position(p_));
  const double s = crossing_fraction(c.overlap, f1.overlap);
  const PairCoefficients k = coefficients(c.a, c.b);
  const double f_off = -2.0 * k.gamma_n * k.m_eff * crossing_normal_velocity(c.a, c.b, f1.n, s);
  const double kn = s * (c.f_n + f_off) - c.f_n;
  const Tangent kt = s * c.f_t - c.f_t;
  apply(c.a, c.b, f1, kn, kt, k_, kt_, wall_kick_);
  transitions_.push_back({c.a, c.b, false, s, 0.5 * dt * (c.f_n + kn), f1.n, c.t_on});
}

// Second half-kick; the external load is the same as in the first (held over the step).
template <class D>
void BasicSystem<D>::second_half_kick(double dt) {
  const auto u = D::velocity(p_), w = D::spin(p_);
  const auto fe = D::force_ext(p_);
  const auto te = D::torque_ext(p_);
  for (int i = 0; i < p_.size(); ++i) {
    if (p_.prescribed[i]) continue;
    for (int k = 0; k < D::dim; ++k) (*u[k])[i] += 0.5 * dt * (k_[k][i] + (*fe[k])[i]) / p_.mass[i];
    for (int k = 0; k < D::spin_dim; ++k) (*w[k])[i] += 0.5 * dt * (kt_[k][i] + (*te[k])[i]) / p_.inertia[i];
  }
}

// Normal velocities at the crossings for the log.  Over the step the relative normal
// velocity changed by the contact's own impulse (all of it before an exit, all after an
// onset) plus whatever else acted, taken as uniform over the step.
template <class D>
void BasicSystem<D>::log_transitions(double dt) {
  const auto u = D::velocity(p_);
  for (const Transition& tr : transitions_) {
    const double u_start = velocity_difference(tr.a, tr.b, u0_).dot(tr.n);
    const double u_end = velocity_difference(tr.a, tr.b, u).dot(tr.n);
    const double own = tr.impulse_n / effective_mass(tr.a, tr.b);
    const double other = u_end - u_start - own;
    ContactState c = state_of(key_of(tr.a, tr.b));
    c.t_on = tr.t_on;
    const double t_cross = time_ + tr.s * dt;
    if (tr.onset) log_onset(c, t_cross, u_start + tr.s * other);
    else log_exit(c, t_cross, u_start + tr.s * other + own);
  }
}

template <class D>
void BasicSystem<D>::log_onset(const ContactState& c, double t_on, double u_n_before) {
  auto [it, inserted] = log_.try_emplace(c.key);
  ContactRecord& r = it->second;
  if (inserted) {
    r.body_a = c.a;
    r.body_b = c.b;
    r.first_time = t_on;
    r.normal_velocity_before = u_n_before;
  }
  ++r.count;
}

template <class D>
void BasicSystem<D>::log_exit(const ContactState& c, double t_off, double u_n_after) {
  ContactRecord& r = log_[c.key];
  r.duration += t_off - c.t_on;
  r.last_time = t_off;
  if (std::isnan(r.normal_velocity_after)) {
    r.normal_velocity_after = u_n_after;
    r.restitution = -u_n_after / r.normal_velocity_before;
  }
}

template <class D>
void BasicSystem<D>::log_overlap(const ContactState& c) {
  ContactRecord& r = log_[c.key];
  if (c.overlap > r.max_overlap) {
    r.max_overlap = c.overlap;
    r.max_overlap_over_radius = c.overlap / equivalent_radius(c.a, c.b);
  }
}

template <class D>
std::vector<ContactRecord> BasicSystem<D>::contact_log() const {
  std::map<std::uint64_t, ContactRecord> now = log_;
  for (const ContactState& c : states_) {
    ContactRecord& r = now[c.key];
    r.duration += time_ - c.t_on;
    r.last_time = time_;
    r.ongoing = true;
  }
  std::vector<ContactRecord> out;
  out.reserve(now.size());
  for (const auto& [key, r] : now) out.push_back(r);
  return out;
}

template <class D>
std::vector<PairOverlap> BasicSystem<D>::overlaps() const {
  std::vector<PairOverlap> out;
  out.reserve(states_.size());
  for (const ContactState& c : states_) out.push_back({c.a, c.b, c.overlap});
  return out;
}

template <class D>
double BasicSystem<D>::overlap(int a, int b) const {
  if (is_wall(a)) std::swap(a, b);  // a wall id may be given first
  if (is_wall(a)) throw std::invalid_argument("overlap: at least one body must be a particle");
  if (!is_wall(b) && b < a) std::swap(a, b);
  return std::max(0.0, frame(a, b, D::position(p_)).overlap);
}

template <class D>
std::vector<typename BasicSystem<D>::Snapshot> BasicSystem<D>::contacts() const {
  std::vector<Snapshot> out;
  out.reserve(states_.size());
  for (const ContactState& c : states_)
    out.push_back({c.a, c.b, c.overlap, c.f_n, c.f_t, c.elastic, c.history, c.sliding});
  return out;
}

namespace {

constexpr int system_section_version = 2;  // 2: the walls' force and impulse

// A field added to one of these must be added to save() and load() too (bit-exact restarts).
static_assert(sizeof(Particles) == 16 * sizeof(std::vector<double>), "Particles changed: update save/load");
static_assert(sizeof(Particles3) == 29 * sizeof(std::vector<double>), "Particles3 changed: update save/load");
static_assert(sizeof(ContactRecord) == 88, "ContactRecord changed: update save/load");

// Every array of the particles but the prescribed flags, in one order for save and load.
template <class P, class F>
void for_each_array(P& p, F&& f) {
  if constexpr (std::is_same_v<std::remove_const_t<P>, Particles>) {
    f("x", p.x), f("y", p.y), f("u", p.u), f("v", p.v), f("omega", p.omega), f("theta", p.theta);
    f("radius", p.radius), f("mass", p.mass), f("inertia", p.inertia);
    f("fx_ext", p.fx_ext), f("fy_ext", p.fy_ext), f("torque_ext", p.torque_ext);
    f("fx_contact", p.fx_contact), f("fy_contact", p.fy_contact), f("torque_contact", p.torque_contact);
  } else {
    f("x", p.x), f("y", p.y), f("z", p.z), f("u", p.u), f("v", p.v), f("w", p.w);
    f("omega_x", p.omega_x), f("omega_y", p.omega_y), f("omega_z", p.omega_z);
    f("q_w", p.q_w), f("q_x", p.q_x), f("q_y", p.q_y), f("q_z", p.q_z);
    f("radius", p.radius), f("mass", p.mass), f("inertia", p.inertia);
    f("fx_ext", p.fx_ext), f("fy_ext", p.fy_ext), f("fz_ext", p.fz_ext);
    f("tx_ext", p.tx_ext), f("ty_ext", p.ty_ext), f("tz_ext", p.tz_ext);
    f("fx_contact", p.fx_contact), f("fy_contact", p.fy_contact), f("fz_contact", p.fz_contact);
    f("tx_contact", p.tx_contact), f("ty_contact", p.ty_contact), f("tz_contact", p.tz_contact);
  }
}

// The box's sizes and flags, in one order for save and the check of load.
std::vector<double> box_sizes(const Box& b) { return {b.width, b.height}; }
std::vector<double> box_sizes(const Box3& b) { return {b.width, b.height, b.depth}; }
std::vector<std::pair<const char*, bool>> box_flags(const Box& b) {
  return {{"periodic_x", b.periodic_x}, {"periodic_y", b.periodic_y}, {"wall_left", b.wall_left},
          {"wall_right", b.wall_right}, {"wall_bottom", b.wall_bottom}, {"wall_top", b.wall_top}};
}
std::vector<std::pair<const char*, bool>> box_flags(const Box3& b) {
  return {{"periodic_x", b.periodic_x}, {"periodic_y", b.periodic_y}, {"periodic_z", b.periodic_z},
          {"wall_left", b.wall_left},   {"wall_right", b.wall_right}, {"wall_bottom", b.wall_bottom},
          {"wall_top", b.wall_top},     {"wall_back", b.wall_back},   {"wall_front", b.wall_front}};
}
const char* const box_size_names[] = {"box width", "box height", "box depth"};

// Tangential values of the contacts: one array of doubles in the plane, three in space.
void put_tangents(Archive& out, const std::vector<double>& t) { out.put(t); }
void put_tangents(Archive& out, const std::vector<Vec3>& t) {
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) c[i] = t[i][k];
    out.put(c);
  }
}
void get_tangents(Reader& in, std::size_t n, std::vector<double>& t) { t = in.get_doubles(n); }
void get_tangents(Reader& in, std::size_t n, std::vector<Vec3>& t) {
  t.assign(n, Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> c = in.get_doubles(n);
    for (std::size_t i = 0; i < n; ++i) t[i][k] = c[i];
  }
}

}  // namespace

template <class D>
void BasicSystem<D>::save(Archive& out) const {
  if constexpr (std::is_same_v<D, Disks>) static_assert(sizeof(ContactState) == 72, "ContactState changed: update save/load");
  out.section(D::section, system_section_version);
  for (double v : box_sizes(box_)) out.put(v);
  for (const auto& [name, flag] : box_flags(box_)) out.put(flag);
  const ContactParameters& m = model_.parameters();
  for (double v : {m.delta_max_over_radius, m.restitution, m.friction, m.impact_velocity,
                   m.tangential_stiffness_ratio, m.tangential_damping})
    out.put(v);

  out.put(p_.size());
  for_each_array(p_, [&out](const char*, const std::vector<double>& a) { out.put(a); });
  out.put(p_.prescribed);
  out.put(time_);
  out.put(dirty_);
  out.put(static_cast<int>(search_));
  for (const Vec* v : {&wall_force_, &wall_impulse_})
    for (int k = 0; k < D::dim; ++k) out.put((*v)[k]);
  save_contacts(out);

  out.put(static_cast<std::uint64_t>(log_.size()));
  for (const auto& [key, r] : log_) {
    out.put(key);
    out.put(r.body_a);
    out.put(r.body_b);
    out.put(r.count);
    out.put(r.ongoing);
    out.put(std::vector<double>{r.first_time, r.last_time, r.duration, r.max_overlap,
                                r.max_overlap_over_radius, r.normal_velocity_before,
                                r.normal_velocity_after, r.restitution});
  }
}

template <class D>
void BasicSystem<D>::save_contacts(Archive& out) const {
  const std::size_t nc = states_.size();
  std::vector<std::uint64_t> keys(nc);
  std::vector<Tangent> history(nc), f_t(nc);
  std::vector<double> f_n(nc), elastic(nc), overlap(nc), t_on(nc);
  std::vector<std::uint8_t> sliding(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    const ContactState& c = states_[i];
    keys[i] = c.key;
    history[i] = c.history, f_n[i] = c.f_n, f_t[i] = c.f_t, elastic[i] = c.elastic;
    overlap[i] = c.overlap, t_on[i] = c.t_on, sliding[i] = c.sliding ? 1 : 0;
  }
  out.put(static_cast<std::uint64_t>(nc));
  for (std::uint64_t k : keys) out.put(k);
  put_tangents(out, history);
  out.put(f_n);
  put_tangents(out, f_t);
  for (const auto* a : {&elastic, &overlap, &t_on}) out.put(*a);
  out.put(sliding);
}

template <class D>
void BasicSystem<D>::load(Reader& in) {
  in.section(D::section, system_section_version);
  check_configuration(in);
  // Read everything into new values first; commit only at the end.
  ParticlesType p = read_particles(in);
  const int n = p.size();
  const double time = in.get_double();
  const bool dirty = in.get_bool();
  const int search = in.get_int();
  if (search != static_cast<int>(SearchMethod::cell_list) && search != static_cast<int>(SearchMethod::brute_force))
    in.fail("unknown search method " + std::to_string(search));
  Vec w[2];
  for (Vec& v : w)
    for (int k = 0; k < D::dim; ++k) v[k] = in.get_double();
  std::vector<ContactState> states = read_contacts(in, n);
  std::map<std::uint64_t, ContactRecord> log = read_contact_log(in, n);

  p_ = std::move(p);
  time_ = time;
  dirty_ = dirty;
  search_ = static_cast<SearchMethod>(search);
  wall_force_ = w[0];
  wall_impulse_ = w[1];
  states_ = std::move(states);
  log_ = std::move(log);
}

// Configuration: bitwise equal, or the trajectory is another one.
template <class D>
void BasicSystem<D>::check_configuration(Reader& in) const {
  const std::vector<double> sizes = box_sizes(box_);
  for (std::size_t k = 0; k < sizes.size(); ++k) in.expect_equal(in.get_double(), sizes[k], box_size_names[k]);
  for (const auto& [name, flag] : box_flags(box_))
    if (in.get_bool() != flag) in.fail(std::string("box ") + name + " differs from the checkpoint");
  const ContactParameters& m = model_.parameters();
  in.expect_equal(in.get_double(), m.delta_max_over_radius, keys::delta_max_over_radius);
  in.expect_equal(in.get_double(), m.restitution, keys::restitution);
  in.expect_equal(in.get_double(), m.friction, keys::friction);
  in.expect_equal(in.get_double(), m.impact_velocity, keys::impact_velocity);
  in.expect_equal(in.get_double(), m.tangential_stiffness_ratio, keys::tangential_stiffness_ratio);
  in.expect_equal(in.get_double(), m.tangential_damping, keys::tangential_damping);
}

// The particle arrays; if this system has particles, their count, radii, masses, inertias and
// prescribed flags must be the saved ones.
template <class D>
typename D::Particles BasicSystem<D>::read_particles(Reader& in) const {
  const int n = in.get_int();
  if (n < 0) in.fail("negative particle count");
  if (p_.size() != 0 && p_.size() != n)
    in.fail(std::to_string(n) + " particles in the checkpoint, " + std::to_string(p_.size()) + " here");
  ParticlesType p;
  for_each_array(p, [&](const char*, std::vector<double>& a) { a = in.get_doubles(n); });
  p.prescribed = in.get_bytes(n);
  if (p_.size() != 0) {
    const auto check = [&](const char* name, const std::vector<double>& saved, const std::vector<double>& now) {
      for (int i = 0; i < n; ++i)
        in.expect_equal(saved[i], now[i], std::string("particle ") + std::to_string(i) + " " + name);
    };
    check("radius", p.radius, p_.radius);
    check("mass", p.mass, p_.mass);
    check("inertia", p.inertia, p_.inertia);
    for (int i = 0; i < n; ++i)
      if ((p.prescribed[i] != 0) != (p_.prescribed[i] != 0))
        in.fail("particle " + std::to_string(i) + " prescribed flag differs from the checkpoint");
  }
  return p;
}

// A contact between bodies of a system of n particles: a particle a and another particle or a wall.
template <class D>
bool BasicSystem<D>::valid_pair(const ContactState& c, int n) {
  return c.a >= 0 && c.a < n && c.b >= -D::walls && c.b < n && c.a != c.b;
}

// The active contacts, sorted by key, with their state.
template <class D>
std::vector<typename BasicSystem<D>::ContactState> BasicSystem<D>::read_contacts(Reader& in, int n) const {
  const std::size_t nc = in.get_uint64();
  if (nc > in.bytes_left()) in.fail("contact count larger than the checkpoint");
  std::vector<ContactState> states(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    ContactState& c = states[i];
    c = state_of(in.get_uint64());
    if (!valid_pair(c, n) || c.key != key_of(c.a, c.b) || (i > 0 && c.key <= states[i - 1].key))
      in.fail("contact " + std::to_string(i) + " names an invalid or unsorted pair");
  }
  std::vector<Tangent> history, f_t;
  get_tangents(in, nc, history);
  const std::vector<double> f_n = in.get_doubles(nc);
  get_tangents(in, nc, f_t);
  const std::vector<double> elastic = in.get_doubles(nc), overlap = in.get_doubles(nc), t_on = in.get_doubles(nc);
  const std::vector<std::uint8_t> sliding = in.get_bytes(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    ContactState& c = states[i];
    c.history = history[i], c.f_n = f_n[i], c.f_t = f_t[i], c.elastic = elastic[i];
    c.overlap = overlap[i], c.t_on = t_on[i], c.sliding = sliding[i] != 0;
  }
  return states;
}

// The contact log, one record per pair that ever touched.
template <class D>
std::map<std::uint64_t, ContactRecord> BasicSystem<D>::read_contact_log(Reader& in, int n) const {
  const std::size_t nl = in.get_uint64();
  if (nl > in.bytes_left()) in.fail("contact log size larger than the checkpoint");
  std::map<std::uint64_t, ContactRecord> log;
  for (std::size_t i = 0; i < nl; ++i) {
    const std::uint64_t key = in.get_uint64();
    ContactRecord r;
    r.body_a = in.get_int();
    r.body_b = in.get_int();
    if (!valid_pair(state_of(key), n) || log.count(key) != 0)
      in.fail("contact log entry " + std::to_string(i) + " names an invalid or repeated pair");
    r.count = in.get_int();
    r.ongoing = in.get_bool();
    const std::vector<double> v = in.get_doubles(8);
    r.first_time = v[0], r.last_time = v[1], r.duration = v[2], r.max_overlap = v[3];
    r.max_overlap_over_radius = v[4], r.normal_velocity_before = v[5], r.normal_velocity_after = v[6];
    r.restitution = v[7];
    log.emplace(key, r);
  }
  return log;
}

template class BasicSystem<Disks>;
template class BasicSystem<Spheres>;

}  // namespace ibdem::dem
