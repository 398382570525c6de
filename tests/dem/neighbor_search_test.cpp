// The cell list must find exactly the pairs of its O(N²) twin (STYLE.md: fast path, reference
// path, equivalence test), on random polydisperse particles in walled and periodic boxes,
// including boxes only one or two cells wide and disks pressed beyond a wall; and a System
// driven by either search must follow bit for bit the same trajectory.

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <string>

#include "solver/dem/neighbor_search.hpp"
#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

Particles random_particles(std::mt19937_64& rng, const Box& box, int n, double r_min, double r_max,
                           double outside) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Particles p;
  for (int i = 0; i < n; ++i) {
    ParticleSpec s;
    s.radius = r_min + (r_max - r_min) * uni(rng);
    s.mass = 1.0;
    // `outside` > 0 lets centres lie a little beyond a wall (a disk pressed into it).
    const double x = -outside + (box.width + 2.0 * outside) * uni(rng);
    const double y = -outside + (box.height + 2.0 * outside) * uni(rng);
    s.position = Vec2(box.periodic_x ? std::fmod(x + box.width, box.width) : x,
                      box.periodic_y ? std::fmod(y + box.height, box.height) : y);
    s.prescribed = uni(rng) < 0.1;
    p.add(s);
  }
  return p;
}

TEST(NeighborSearch, CellListFindsExactlyTheBruteForcePairs) {
  std::mt19937_64 rng(12345);
  struct Case {
    double w, h;
    bool px, py;
    int n;
    double r_min, r_max;
  };
  const Case cases[] = {
      {100.0, 80.0, false, false, 300, 1.0, 4.0},  // walled, many cells
      {100.0, 80.0, true, false, 300, 1.0, 4.0},   // periodic in x
      {100.0, 80.0, false, true, 300, 1.0, 4.0},   // periodic in y
      {100.0, 80.0, true, true, 400, 0.5, 5.0},    // doubly periodic, polydisperse
      {20.0, 100.0, true, true, 120, 4.0, 4.5},    // two cells across x
      {9.5, 9.5, true, true, 10, 2.0, 2.3},        // one cell each way (9.5 / 4.6 = 2)
      {30.0, 30.0, true, true, 60, 7.0, 7.4},      // two cells, seam pairs through both sides
      {400.0, 300.0, false, false, 40, 1.0, 6.0},  // sparse: coarsened cells
      {400.0, 300.0, true, true, 40, 1.0, 6.0},    // sparse and periodic
  };
  int total_pairs = 0, seam_pairs = 0;
  for (const Case& c : cases) {
    Box box{c.w, c.h, c.px, c.py, !c.px, !c.px, !c.py, !c.py};
    for (int rep = 0; rep < 5; ++rep) {
      SCOPED_TRACE("box " + std::to_string(c.w) + "x" + std::to_string(c.h) + " periodic " +
                   std::to_string(c.px) + std::to_string(c.py) + " rep " + std::to_string(rep));
      const Particles p = random_particles(rng, box, c.n, c.r_min, c.r_max, c.px && c.py ? 0.0 : 3.0);
      PairList brute, fast;
      brute_force_pairs(p, box, brute);
      CellList cells;
      cells.build(p, box);
      cells.pairs(p, box, fast);
      EXPECT_EQ(fast, brute);
      EXPECT_LE(cells.cells_x() * cells.cells_y(), 4 * c.n + 64);
      total_pairs += static_cast<int>(brute.size());
      for (const auto& [i, j] : brute) {
        EXPECT_LT(i, j);
        EXPECT_FALSE(p.prescribed[i] && p.prescribed[j]);
        const double dx = std::abs(p.x[j] - p.x[i]), dy = std::abs(p.y[j] - p.y[i]);
        if (dx > p.radius[i] + p.radius[j] || dy > p.radius[i] + p.radius[j]) ++seam_pairs;
      }
    }
  }
  // The sample is not empty and exercises the periodic seams.
  EXPECT_GT(total_pairs, 1000);
  EXPECT_GT(seam_pairs, 20);
}

// The list kept over sub-steps: bodies wandering in small random steps (across periodic seams
// and into walls), with and without a margin, and the prescribed flag of one body switched on
// the way; at every step the list equals the brute force's pairs, and it is rebuilt on far fewer
// steps than it is asked (and on every step where a body moved far).
TEST(NeighborSearch, KeptListFindsExactlyTheBruteForcePairsAsBodiesMove) {
  std::mt19937_64 rng(777);
  std::normal_distribution<double> step(0.0, 0.02);
  for (const bool periodic : {false, true})
    for (const double margin : {0.0, 0.3}) {
      SCOPED_TRACE(std::string(periodic ? "periodic" : "walled") + " margin " + std::to_string(margin));
      Box box{40.0, 30.0, periodic, periodic, !periodic, !periodic, !periodic, !periodic};
      Particles p = random_particles(rng, box, 150, 0.8, 2.0, periodic ? 0.0 : 1.0);
      BasicVerletPairs<Disks> kept;
      PairList brute, fast;
      int found = 0;
      const int steps = 400;
      for (int n = 0; n < steps; ++n) {
        for (int i = 0; i < p.size(); ++i) {
          p.x[i] += step(rng);
          p.y[i] += step(rng);
          if (!periodic) continue;
          p.x[i] = std::fmod(p.x[i] + box.width, box.width);
          p.y[i] = std::fmod(p.y[i] + box.height, box.height);
        }
        if (n == 200) p.prescribed[3] = p.prescribed[3] ? 0 : 1;
        if (n == 300) p.x[7] += 0.5;  // one long move
        const long before = kept.builds();
        brute_force_pairs(p, box, brute, margin);
        kept.pairs(p, box, margin, fast);
        ASSERT_EQ(fast, brute) << "step " << n;
        if (n == 200 || n == 300) EXPECT_EQ(kept.builds(), before + 1) << "step " << n;
        found += static_cast<int>(brute.size());
      }
      EXPECT_GT(found, 10 * steps);
      EXPECT_LT(kept.builds(), steps / 4) << "the list is rebuilt at almost every step";
    }
}

// The brute force itself against the definition, on a hand-made set: overlapping across the
// x seam, touching exactly (δ = 0, no contact), and a pair of prescribed bodies (left out).
TEST(NeighborSearch, BruteForceFollowsTheDefinition) {
  Box box{50.0, 50.0, true, false, false, false, true, true};
  Particles p;
  auto add = [&](double x, double y, double r, bool prescribed = false) {
    ParticleSpec s;
    s.position = Vec2(x, y);
    s.radius = r;
    s.mass = 1.0;
    s.prescribed = prescribed;
    p.add(s);
  };
  add(1.0, 25.0, 2.0);    // 0
  add(48.5, 25.0, 2.0);   // 1: 2.5 across the seam from 0, overlap 1.5
  add(10.0, 10.0, 2.0);   // 2
  add(14.0, 10.0, 2.0);   // 3: touches 2 exactly
  add(30.0, 30.0, 3.0, true);  // 4
  add(33.0, 30.0, 3.0, true);  // 5: overlaps 4, both prescribed
  add(35.0, 30.0, 1.0);   // 6: overlaps 5
  PairList out;
  brute_force_pairs(p, box, out);
  const PairList expected = {{0, 1}, {5, 6}};
  EXPECT_EQ(out, expected);
}

// Trajectories: a dense periodic granular gas with friction and damping run twice, with the
// cell list and with the brute force, must agree exactly (same pairs in the same order give
// the same floating-point operations).
TEST(NeighborSearch, SameTrajectoriesWithEitherSearch) {
  for (bool periodic : {true, false}) {
    SCOPED_TRACE(periodic ? "periodic" : "walled");
    std::mt19937_64 rng(periodic ? 5 : 6);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    ContactParameters cp;
    cp.delta_max_over_radius = 0.05;  // soft, so that a short run has many contacts
    cp.restitution = 0.7;
    cp.friction = 0.3;
    cp.impact_velocity = 1.0;
    Box box{90.0, 90.0, periodic, periodic, !periodic, !periodic, !periodic, !periodic};
    System fast(ContactModel(cp), box), brute(ContactModel(cp), box);
    brute.set_search(SearchMethod::brute_force);
    for (int i = 0; i < 81; ++i) {
      ParticleSpec s;
      s.radius = 3.5 + uni(rng);
      s.mass = std::numbers::pi * s.radius * s.radius;
      s.position = Vec2((i % 9 + 0.5) * 10.0 + uni(rng) - 0.5, (i / 9 + 0.5) * 10.0 + uni(rng) - 0.5);
      s.velocity = Vec2(2.0 * uni(rng) - 1.0, 2.0 * uni(rng) - 1.0);
      s.angular_velocity = 0.2 * (2.0 * uni(rng) - 1.0);
      fast.add_particle(s);
      brute.add_particle(s);
    }
    const double dt = fast.time_step(50);
    int max_contacts = 0;
    for (int k = 0; k < 1500; ++k) {
      fast.step(dt);
      brute.step(dt);
      max_contacts = std::max(max_contacts, fast.active_contacts());
      ASSERT_EQ(fast.active_contacts(), brute.active_contacts()) << k;
    }
    EXPECT_GT(max_contacts, 5);
    const Particles &a = fast.particles(), &b = brute.particles();
    for (int i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a.x[i], b.x[i]);
      EXPECT_EQ(a.y[i], b.y[i]);
      EXPECT_EQ(a.u[i], b.u[i]);
      EXPECT_EQ(a.v[i], b.v[i]);
      EXPECT_EQ(a.omega[i], b.omega[i]);
    }
    const auto la = fast.contact_log(), lb = brute.contact_log();
    ASSERT_EQ(la.size(), lb.size());
    for (std::size_t i = 0; i < la.size(); ++i) {
      EXPECT_EQ(la[i].body_a, lb[i].body_a);
      EXPECT_EQ(la[i].body_b, lb[i].body_b);
      EXPECT_EQ(la[i].count, lb[i].count);
    }
  }
}

}  // namespace
}  // namespace ibdem::dem
