// Whether the DEM must sub-cycle: the cell-list test must agree with its all-pairs twin (STYLE.md:
// fast path, reference path, equivalence test) on random configurations that give both answers,
// in walled, open and periodic boxes, with prescribed bodies and loads.

#include "solver/coupling/contact_watch.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace ibdem::coupling {
namespace {

dem::Particles random_bodies(std::mt19937_64& rng, const dem::Box& box, int n, double r_min, double r_max) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  dem::Particles p;
  for (int i = 0; i < n; ++i) {
    dem::ParticleSpec s;
    s.radius = r_min + (r_max - r_min) * uni(rng);
    s.mass = 2.0 + uni(rng);
    s.position = Vec2(s.radius + (box.width - 2.0 * s.radius) * uni(rng), s.radius + (box.height - 2.0 * s.radius) * uni(rng));
    s.velocity = Vec2(0.4 * uni(rng) - 0.2, 0.4 * uni(rng) - 0.2);
    s.prescribed = uni(rng) < 0.2;
    p.add(s);
    p.fx_ext.back() = 0.2 * uni(rng) - 0.1;
    p.fy_contact.back() = 0.2 * uni(rng) - 0.1;
  }
  return p;
}

TEST(ContactWatch, CellListAgreesWithAllPairs) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> count(2, 40);
  struct Case {
    dem::Box box;
    double r_min, r_max;
  };
  // Walled boxes, then boxes without walls (every yes comes from a pair) with nearly equal
  // radii (pairs far apart in their cells).
  const Case cases[] = {{dem::Box::closed(200.0, 150.0, false, false), 1.0, 4.0},
                        {dem::Box::closed(200.0, 150.0, true, false), 1.0, 4.0},
                        {dem::Box::closed(150.0, 200.0, true, true), 3.7, 4.0},
                        {dem::Box::closed(30.0, 30.0, true, true), 1.0, 4.0},
                        {dem::Box{120.0, 100.0, false, false, false, false, false, false}, 3.7, 4.0}};
  int yes = 0, no = 0;
  for (const Case& c : cases) {
    for (int rep = 0; rep < 300; ++rep) {
      const dem::Particles p = random_bodies(rng, c.box, count(rng), c.r_min, c.r_max);
      const bool expected = surfaces_may_meet_reference(p, c.box);
      ASSERT_EQ(surfaces_may_meet(p, c.box), expected) << "box " << c.box.width << " x " << c.box.height << ", rep " << rep;
      (expected ? yes : no) += 1;
    }
  }
  // Both answers occur often enough for the agreement to mean something.
  EXPECT_GT(yes, 200);
  EXPECT_GT(no, 200);
}

// The pair part alone: a box without walls, two bodies approaching head on.  They may meet when
// the gap is below the sum of their reaches, not when it is above.
TEST(ContactWatch, PairWithinTheSumOfReachesMayMeet) {
  const dem::Box open{100.0, 100.0, false, false, false, false, false, false};
  for (double gap : {0.5, 0.3}) {
    dem::Particles p;
    dem::ParticleSpec s;
    s.radius = 5.0;
    s.mass = 1.0;
    s.position = Vec2(20.0, 50.0);
    s.velocity = Vec2(0.05, 0.0);
    p.add(s);
    s.position = Vec2(30.0 + gap, 50.0);
    s.velocity = Vec2(-0.05, 0.0);
    p.add(s);
    const double reaches = step_reach(p, 0) + step_reach(p, 1);  // 0.402
    EXPECT_EQ(surfaces_may_meet(p, open), gap < reaches) << "gap " << gap;
    EXPECT_EQ(surfaces_may_meet_reference(p, open), gap < reaches) << "gap " << gap;
  }
}

TEST(ContactWatch, SpheresMayMeetTheSixWallsAndEachOther) {
  dem::Particles3 p;
  dem::SphereSpec a;
  a.radius = 2.0;
  a.mass = 1.0;
  a.position = Vec3(10.0, 10.0, 10.0);
  p.add(a);
  const dem::Box3 box = dem::Box3::closed(20.0, 20.0, 20.0, false, false, false);
  EXPECT_FALSE(surfaces_may_meet(p, box));
  // Reach 2 (|U| + |a|) + 1e-3: a sphere 0.5 from the back wall moving towards it at 0.3 may meet it.
  p.z[0] = 2.5;
  p.w[0] = -0.3;
  EXPECT_TRUE(surfaces_may_meet(p, box));
  p.w[0] = 0.0;
  p.fz_ext[0] = -0.2;  // the load: |a| = 0.2 per unit mass
  EXPECT_FALSE(surfaces_may_meet(p, box));
  p.fz_ext[0] = -0.3;
  EXPECT_TRUE(surfaces_may_meet(p, box));
  // A periodic z has no wall there.
  EXPECT_FALSE(surfaces_may_meet(p, dem::Box3::closed(20.0, 20.0, 20.0, false, false, true)));
  // Two spheres closing across the periodic seam along x.
  p.z[0] = 10.0, p.fz_ext[0] = 0.0;
  p.x[0] = 1.0;
  dem::SphereSpec b = a;
  b.position = Vec3(16.7, 10.0, 10.0);
  b.velocity = Vec3(0.2, 0.0, 0.0);
  p.add(b);
  const dem::Box3 seam = dem::Box3::closed(20.0, 20.0, 20.0, true, false, false);
  EXPECT_TRUE(surfaces_may_meet(p, seam));   // across the seam the gap is 4.3 - 4 = 0.3 < 0.401 + 0.001
  p.x[1] = 15.5;
  EXPECT_FALSE(surfaces_may_meet(p, seam));  // gap 5.5 - 4 = 1.5
}

}  // namespace
}  // namespace ibdem::coupling
