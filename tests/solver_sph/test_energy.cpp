// Energy bookkeeping of the SPH step where its special cases act: a density
// held at its floor, and the ghost images near the axis of a sector.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "solver/sph.h"
#include "solver/sph_kernel.h"
#include "util.h"

using namespace frag::sph;

// Two gas particles pushed apart by their pressure while their density sits
// at the floor of DensityForm::continuity_floor (m W(0, h) with h held at its
// upper bound): the pair's kinetic energy comes from its internal energy
// (the pair forces and the energy equation take the same work, whatever the
// density they use). Fact: KE + IE is conserved; the leapfrog keeps it to
// second order in the step: 1% once the pair has separated beyond the
// kernel's reach (2 h), when the kinetic energy is no longer a mid-step
// estimate (measured 0.56%; 2% while the pair still pushes). Before the energy equation took the
// continuity equation's volume change, the floored density did not change,
// the internal energy stayed, and the energy rose by 16%.
TEST(FlooredDensity, ExpandingPairDoesTheWorkOfItsExpansion) {
  Params prm;
  prm.materials.push_back(sphtest::ideal_gas(1.4));  // rho0 = 1
  prm.density = DensityForm::continuity_floor;
  prm.h_min_ratio = 0.5;
  prm.h_max_ratio = 1.0;  // h <= h_ref = h_factor (m / rho0)^(1/3): the floor is m W(0, h_ref)
  Particles p;
  sphtest::add_block(p, {0, 0, 0}, {2, 1, 1}, 1.0, 1.0, {0, 0, 0}, 1.0);  // 1 kg each, 1 m apart
  const double h_ref = prm.h_factor;
  const double floor = p.mass[0] * kernel_w(0.0, h_ref, 3);
  for (std::size_t i = 0; i < p.n; ++i) p.density[i] = 1.04 * floor;  // just above the floor
  Work w;
  const Totals t0 = totals(p);
  const double e0 = t0.kinetic + t0.internal;
  bool floored = false;
  double worst = 0;
  sphtest::run_to(prm, p, w, 4.0, [&] {
    const Totals t = totals(p);
    worst = std::max(worst, std::abs(t.kinetic + t.internal - e0) / e0);
    floored = floored || p.density[0] <= floor * (1 + 1e-12);
  });
  const Totals t1 = totals(p);
  EXPECT_TRUE(floored) << "the floor never acted";
  EXPECT_GT(t1.kinetic, 0.1 * e0);  // the pair did fly apart
  EXPECT_GT(p.position[3] - p.position[0], 2.0 * h_ref);  // out of each other's reach
  EXPECT_LT(std::abs(t1.kinetic + t1.internal - e0) / e0, 0.01)
      << "kinetic " << t1.kinetic << " internal " << t1.internal << " of " << e0 << " (worst on the way " << worst << ")";
}

// Ghost images in a 45 degree sector (two planes through the z axis): a
// particle near the axis has the 7 images of the dihedral group of order 8
// (reflections and rotations by multiples of 90 degrees), each once, so that
// every pair (i, image of j) has its mirror pair (j, image of i). A set that
// stopped at "plane A, then plane B" (angles -phi, 90 - phi, 90 + phi) made the
// pair forces near the axis gain energy.
TEST(SectorGhosts, ImagesNearTheAxisAreClosedUnderTheReflections) {
  const double s45 = std::sqrt(0.5);
  Params prm;
  prm.planes = {{{0, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {s45, -s45, 0}}};
  Particles p;
  NewParticle q;
  const double r = 1e-3, phi = 10.0 * M_PI / 180.0;
  q.position[0] = r * std::cos(phi);
  q.position[1] = r * std::sin(phi);
  q.mass = 1e-3;
  q.density = 1000;
  q.h = 2e-3;  // range 2 h: every image within 2 r of it counts
  append(p, q);
  make_ghosts(prm, p);
  std::vector<double> angles;
  for (std::size_t g = 0; g < p.n_ghost; ++g) {
    const double* x = &p.position[3 * (p.n + g)];
    EXPECT_NEAR(std::hypot(x[0], x[1]), r, 1e-15);
    EXPECT_EQ(p.ghost_source[g], 0);
    angles.push_back(std::atan2(x[1], x[0]) * 180.0 / M_PI);
  }
  const std::vector<double> expected = {-10, 80, 100, -80, -100, 170, -170};
  ASSERT_EQ(angles.size(), expected.size());
  for (const double a : expected) {
    const auto n = std::count_if(angles.begin(), angles.end(), [&](double b) {
      double d = std::fmod(std::abs(a - b), 360.0);
      return std::min(d, 360.0 - d) < 1e-9;
    });
    EXPECT_EQ(n, 1) << "image at " << a << " degrees";
  }
}

// Orthogonal planes: the images of images commute, so the set is that of one
// pass (3 images for a particle near the edge of two planes, 7 near a corner of three).
TEST(SectorGhosts, OrthogonalPlanesGiveOneImagePerOctant) {
  Params prm;
  prm.planes = {{{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 0, 1}}};
  Particles p;
  NewParticle q;
  q.position[0] = 0.3e-3;
  q.position[1] = 0.2e-3;
  q.position[2] = 0.1e-3;
  q.mass = 1e-3;
  q.density = 1000;
  q.h = 1e-3;
  append(p, q);
  make_ghosts(prm, p);
  EXPECT_EQ(p.n_ghost, 7u);
}

// An iron rod (quarter section, 4 x 4 x 32 particles of 0.5 mm) strikes a
// rigid wall at 1500 m/s with strength and JC damage: the mushroom's rim
// fails and flows. Fact: the energy is conserved; after the impact's first
// steps (the velocity jump costs 0.64% at once, first order in the step) the
// leapfrog adds second-order errors only: from 1 to 6 us it drifts by
// +0.20% (measured, 49% of the particles failed). Bound 0.5%.
// Before the fixes it drifted by +1.8%: failed
// particles took the work of an elastic trial stress each step (zeroed again,
// never exerted), and the artificial stress's work was not in the energy.
TEST(RodOnAWall, EnergyIsKeptWhileTheRimFailsAndFlows) {
  Params prm;
  prm.materials.push_back(sphtest::library_laws("armco_iron", true, true));
  prm.planes = {{{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 0, 1}}};
  const double rho0 = prm.materials[0].eos.rho0;
  Particles p;
  sphtest::add_block(p, {0, 0, 0}, {4, 4, 32}, 0.5e-3, rho0, {0, 0, -1500.0});
  Work w;
  double e1 = 0, failed_share = 0;
  sphtest::run_to(prm, p, w, 1e-6, {});
  const Totals t1 = totals(p);
  e1 = t1.kinetic + t1.internal;
  sphtest::run_to(prm, p, w, 6e-6, {});
  const Totals t6 = totals(p);
  for (std::size_t i = 0; i < p.n; ++i) failed_share += p.history.damage[i] >= 1.0 ? 1.0 / p.n : 0.0;
  std::printf("rod on a wall: %.4g J at 1 us, %.4g J at 6 us (%+.3f%%), %.1f%% of the particles failed\n", e1,
              t6.kinetic + t6.internal, 100 * (t6.kinetic + t6.internal - e1) / e1, 100 * failed_share);
  EXPECT_GT(failed_share, 0.05) << "too few particles failed to test their energy";
  EXPECT_LT(std::abs(t6.kinetic + t6.internal - e1) / e1, 0.005)
      << "from " << e1 << " J at 1 us to " << t6.kinetic + t6.internal << " J at 6 us";
}
