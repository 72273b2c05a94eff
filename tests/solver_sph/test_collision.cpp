// Two equal blocks of Armco iron in plane impact (data/collision.toml):
// block A (x < 0) moving at v into block B (x > 0) at rest, between four
// symmetry planes (uniaxial strain, the 1D plate-impact state).
// Facts: the interface moves at v/2 (symmetry of equal materials); the stress
// behind the shocks is the Hugoniot stress rho0 U_s v/2 (strength off); no
// particle of A passes one of B; mass is exact, momentum along x conserved to
// round-off (the symmetry planes take no x momentum: their ghosts mirror in y, z).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "solver/sph.h"
#include "util.h"

using namespace frag::sph;

namespace {
const char* F = "collision.toml";
double R(const char* k) { return sphtest::ref(F, k); }
}  // namespace

namespace {
struct Outcome {
  double vi = 0, vi_ref = 0, sig = 0, gap = 0, momentum = 0, energy = 0;
};

Outcome collide(bool strength) {
  const std::string mat = sphtest::ref_string(F, "problem.material");
  const double v = R("problem.impact_speed"), dx = R("problem.spacing"), t_end = R("problem.time");
  const int nx = static_cast<int>(R("problem.length_cells")), nw = static_cast<int>(R("problem.width_cells"));
  Params prm;
  prm.materials.push_back(sphtest::library_laws(mat, strength, false));
  const double rho0 = prm.materials[0].eos.rho0;
  const double W = nw * dx;
  prm.planes = {{{0, 0, 0}, {0, 1, 0}}, {{0, W, 0}, {0, -1, 0}}, {{0, 0, 0}, {0, 0, 1}}, {{0, 0, W}, {0, 0, -1}}};
  Particles p;
  sphtest::add_block(p, {-nx * dx, 0, 0}, {nx, nw, nw}, dx, rho0, {v, 0, 0});
  const std::size_t na = p.n;
  sphtest::add_block(p, {0, 0, 0}, {nx, nw, nw}, dx, rho0, {0, 0, 0});
  Work w;
  const Totals t0 = totals(p);
  double worst_gap = std::numeric_limits<double>::infinity();
  double worst_px = 0;
  const long steps = sphtest::run_to(prm, p, w, t_end, [&] {
    double amax = -1e30, bmin = 1e30;
    for (std::size_t i = 0; i < p.n; ++i)
      (i < na ? amax : bmin) = i < na ? std::max(amax, p.position[3 * i]) : std::min(bmin, p.position[3 * i]);
    worst_gap = std::min(worst_gap, bmin - amax);
    const Totals t = totals(p);
    worst_px = std::max(worst_px, std::abs(t.momentum[0] - t0.momentum[0]) / t0.abs_momentum);
    EXPECT_EQ(t.mass, t0.mass);  // exact: particles carry constant masses
  });
  EXPECT_GT(steps, 20);

  // Interface: between the last layer of A and the first of B.
  double amax = -1e30, bmin = 1e30;
  for (std::size_t i = 0; i < p.n; ++i)
    (i < na ? amax : bmin) = i < na ? std::max(amax, p.position[3 * i]) : std::min(bmin, p.position[3 * i]);
  const double xi = 0.5 * (amax + bmin);
  double vi = 0, sig = 0;
  int ni = 0, ns = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double d = std::abs(p.position[3 * i] - xi);
    if (d < 2.0 * dx) {
      vi += p.velocity[3 * i];
      ++ni;
    }
    // shocked material, 3 spacings away from the interface (wall heating) and
    // well behind the shock fronts (at about +-9 mm)
    if (d > 3.0 * dx && d < 12.0 * dx) {
      sig += -(p.stress_dev[6 * i] - p.pressure[i]);
      ++ns;
    }
  }
  vi /= ni;
  sig /= ns;
  const Totals t1 = totals(p);
  const double energy_error = std::abs(t1.kinetic + t1.internal - t0.kinetic - t0.internal) / t0.kinetic;
  std::printf("energy: kinetic %.6g -> %.6g J, internal %.6g -> %.6g J, error %.3g of the initial kinetic energy\n",
              t0.kinetic, t1.kinetic, t0.internal, t1.internal, energy_error);
  const double vi_ref = R("exact.interface_velocity");
  std::printf("strength %s: steps %ld, interface at %.4g m moving %.5g m/s (exact %.5g); stress %.5g Pa; "
              "smallest gap A-B %.3g m; momentum error %.3g\n",
              strength ? "on" : "off", steps, xi, vi, vi_ref, sig, worst_gap, worst_px);
  // The interface has moved v/2 t (within the 5% of the velocity).
  EXPECT_NEAR(xi, vi_ref * t_end, 0.05 * vi_ref * t_end + 0.1 * dx);
  return {vi, vi_ref, sig, worst_gap, worst_px, energy_error};
}
}  // namespace

// Strength off: hydrodynamic shocks, the Hugoniot stress is the reference.
TEST(SphCollision, InterfaceVelocityStressNoInterpenetrationConservation) {
  const Outcome o = collide(false);
  EXPECT_NEAR(o.vi, o.vi_ref, R("tolerance.interface_velocity") * o.vi_ref);
  EXPECT_NEAR(o.sig, R("exact.stress"), R("tolerance.stress") * R("exact.stress"));
  EXPECT_LT(o.energy, R("tolerance.energy"));
  EXPECT_GT(o.gap, 0.0);
  EXPECT_LT(o.momentum, R("tolerance.momentum"));
}

// Strength on (Johnson-Cook): an elastic precursor and a plastic wave. The
// interface velocity v/2 is still exact (the symmetry of equal materials). In
// uniaxial strain behind the plastic wave sigma_xx = p + 2/3 Y: the axial
// stress exceeds that of the strength-off run by 2/3 of a flow stress, between
// 2/3 A and 2/3 of the largest JC flow stress the wave can reach (data file).
TEST(SphCollision, WithStrengthInterfaceVelocityAndNoInterpenetration) {
  const Outcome o = collide(true);
  const Outcome hydro = collide(false);
  const double extra = o.sig - hydro.sig;
  std::printf("deviatoric part of the axial stress: %.4g Pa (bounds %.4g .. %.4g)\n", extra,
              R("strength.extra_stress_min"), R("strength.extra_stress_max"));
  EXPECT_NEAR(o.vi, o.vi_ref, R("tolerance.interface_velocity") * o.vi_ref);
  EXPECT_GT(extra, R("strength.extra_stress_min"));
  EXPECT_LT(extra, R("strength.extra_stress_max"));
  EXPECT_LT(o.energy, R("tolerance.energy"));
  EXPECT_GT(o.gap, 0.0);
  EXPECT_LT(o.momentum, R("tolerance.momentum"));
}
