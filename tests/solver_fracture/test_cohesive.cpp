// Cohesive law on an opened face and the fracture energy from the toughness
// (solver/cohesive.h).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <toml++/toml.h>

#include "frag/error.h"
#include "frag/materials.h"
#include "solver/cohesive.h"

using namespace frag::fracture;

namespace {

double ref(const char* k) {
  static toml::table t = toml::parse_file(std::string(FRACTURE_DATA_DIR) + "/cracks.toml");
  return t[k].value<double>().value();
}

// Walks the opening along a path of small steps from the state's current
// opening, adding the work T . d(delta) by the trapezoidal rule.
struct Walker {
  CohesiveParams p;
  CohesiveState s;
  double d[3] = {0, 0, 0}, T[3] = {0, 0, 0};
  double work = 0;  // per area [J/m^2]
  Walker(const CohesiveParams& pp, double tn, double ts1 = 0, double ts2 = 0) : p(pp), s(cohesive_insert(pp, tn, ts1, ts2)) {
    cohesive_traction(p, s, d, T);
  }
  void to(const double target[3], int steps) {
    const double start[3] = {d[0], d[1], d[2]};
    for (int i = 1; i <= steps; ++i) {
      double nd[3], nT[3];
      for (int k = 0; k < 3; ++k) nd[k] = start[k] + (target[k] - start[k]) * i / steps;
      cohesive_traction(p, s, nd, nT);
      for (int k = 0; k < 3; ++k) {
        work += 0.5 * (T[k] + nT[k]) * (nd[k] - d[k]);
        d[k] = nd[k];
        T[k] = nT[k];
      }
    }
  }
};

}  // namespace

TEST(Cohesive, OpeningAtAConstantRateDissipatesTheFractureEnergy) {
  CohesiveParams p{5e4, 1.0};
  Walker w(p, 1e9);
  EXPECT_DOUBLE_EQ(w.s.delta_c, 2 * p.fracture_energy / 1e9);
  EXPECT_DOUBLE_EQ(w.T[0], 1e9);  // time continuity: the traction at insertion
  const double end[3] = {1.5 * w.s.delta_c, 0, 0};
  w.to(end, 300);  // a constant opening rate
  EXPECT_NEAR(w.work / p.fracture_energy, 1.0, 0.01);
  EXPECT_NEAR(w.s.dissipated / p.fracture_energy, 1.0, 1e-12);
  EXPECT_EQ(cohesive_damage(w.s), 1.0);
  EXPECT_EQ(w.T[0], 0.0);  // traction-free beyond delta_c
  // Halfway, the traction is half the strength (linear softening).
  Walker h(p, 1e9);
  const double mid[3] = {0.5 * h.s.delta_c, 0, 0};
  h.to(mid, 10);
  EXPECT_NEAR(h.T[0], 0.5e9, 1e-6 * 1e9);
}

TEST(Cohesive, MixedModeDissipatesTheSameEnergyAtAnyAngle) {
  for (double beta : {0.5, 1.0, 2.0})
    for (double deg : {0.0, 30.0, 60.0, 90.0}) {
      CohesiveParams p{5e4, beta};
      Walker w(p, 1e9);
      const double th = deg * std::numbers::pi / 180;
      // Far enough in that direction for the effective opening, L sqrt(cos^2 + beta^2 sin^2), to pass delta_c.
      const double L = 1.5 * w.s.delta_c / std::hypot(std::cos(th), beta * std::sin(th));
      const double end[3] = {L * std::cos(th), L * std::sin(th), 0};
      w.to(end, 600);
      EXPECT_NEAR(w.work / p.fracture_energy, 1.0, 0.01) << "beta " << beta << " angle " << deg;
      EXPECT_NEAR(w.s.dissipated / p.fracture_energy, 1.0, 1e-12);
    }
  // Pure shear: the peak shear traction is beta sigma_c, the separation shear opening delta_c / beta.
  for (double beta : {0.5, 2.0}) {
    CohesiveParams p{5e4, beta};
    Walker w(p, 1e9);
    const double small[3] = {0, 1e-6 * w.s.delta_c, 0};
    w.to(small, 1);
    EXPECT_NEAR(w.T[1] / (beta * 1e9), 1.0, 1e-5);
    EXPECT_EQ(w.T[0], 0.0);
    const double just_before[3] = {0, 0.999 * w.s.delta_c / beta, 0}, after[3] = {0, 1.001 * w.s.delta_c / beta, 0};
    w.to(just_before, 100);
    EXPECT_GT(w.T[1], 0.0);
    w.to(after, 1);
    EXPECT_EQ(w.T[1], 0.0);
  }
}

TEST(Cohesive, InsertionWithShearKeepsTheTractionContinuous) {
  CohesiveParams p{5e4, 0.8};
  Walker w(p, 8e8, 3e8, -1e8);
  EXPECT_NEAR(w.s.sigma_c, std::sqrt(8e8 * 8e8 + (9e16 + 1e16) / 0.64), 1.0);
  EXPECT_EQ(w.T[0], 8e8);
  EXPECT_EQ(w.T[1], 3e8);
  EXPECT_EQ(w.T[2], -1e8);
  // Opening in the direction the traction drives (dn : ds = tn : ts / beta^2) continues it smoothly.
  const double eps = 1e-8 * w.s.delta_c;
  const double dir[3] = {8e8 * eps / w.s.sigma_c, 3e8 / 0.64 * eps / w.s.sigma_c, -1e8 / 0.64 * eps / w.s.sigma_c};
  w.to(dir, 1);
  EXPECT_NEAR(w.T[0], 8e8, 1e-4 * 8e8);
  EXPECT_NEAR(w.T[1], 3e8, 1e-4 * 3e8);
  EXPECT_NEAR(w.T[2], -1e8, 1e-4 * 1e8);
}

TEST(Cohesive, CompressionCarriesNoNormalTraction) {
  CohesiveParams p{5e4, 1.0};
  CohesiveState s = cohesive_insert(p, 1e9, 0, 0);
  double T[3];
  const double closed[3] = {-1e-6, 0, 0};
  cohesive_traction(p, s, closed, T);
  EXPECT_EQ(T[0], 0.0);
  EXPECT_EQ(s.delta_max, 0.0);  // closing does not damage
  const double sheared[3] = {-1e-6, 1e-6, 0};
  cohesive_traction(p, s, sheared, T);
  EXPECT_EQ(T[0], 0.0);
  EXPECT_GT(T[1], 0.0);  // the shear part still holds
  EXPECT_THROW(cohesive_insert(p, -1e9, 0, 0), frag::Error);  // no tension, no shear: nothing to insert
  EXPECT_THROW(cohesive_insert(CohesiveParams{0.0, 1.0}, 1e9, 0, 0), frag::Error);
}

// A face broken in compression (compressive_growth) has no cohesive zone:
// no traction at any opening (sliding, opening or closed), nothing stored or
// dissipated, fully released from the start (it binds no fragment), and the
// snapshots' d_max / delta_c is +inf.
TEST(Cohesive, AReleasedPairCarriesNothing) {
  CohesiveParams p{5e4, 1.0};
  CohesiveState s = cohesive_released();
  EXPECT_EQ(cohesive_damage(s), 1.0);
  EXPECT_TRUE(std::isinf(cohesive_opening_ratio(s)));
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> U(-1e-4, 1e-4);
  for (int i = 0; i < 200; ++i) {
    const double d[3] = {U(g), U(g), U(g)};
    double T[3] = {1, 1, 1};
    EXPECT_EQ(cohesive_traction(p, s, d, T), 0.0);
    for (double t : T) EXPECT_EQ(t, 0.0);
    EXPECT_EQ(cohesive_stored_energy(p, s, d), 0.0);
    EXPECT_EQ(s.dissipated, 0.0);
    EXPECT_EQ(cohesive_damage(s), 1.0);
  }
}

TEST(Cohesive, UnloadingAndReloadingBelowTheMaximumDissipateNothing) {
  CohesiveParams p{5e4, 1.0};
  Walker w(p, 1e9);
  const double a[3] = {0.4 * w.s.delta_c, 0, 0}, zero[3] = {0, 0, 0};
  w.to(a, 200);
  const double D = w.s.dissipated, W = w.work, Ta = w.T[0];
  EXPECT_NEAR(D / p.fracture_energy, 0.4, 1e-12);
  // Unloading: the traction falls along the line to the origin.
  const double quarter[3] = {0.1 * w.s.delta_c, 0, 0};
  w.to(quarter, 50);
  EXPECT_NEAR(w.T[0], Ta * 0.25, 1e-9 * Ta);
  w.to(zero, 50);
  EXPECT_NEAR(w.work, D, 1e-9 * p.fracture_energy);  // the stored energy came back
  w.to(a, 100);
  EXPECT_EQ(w.s.dissipated, D);
  EXPECT_NEAR(w.work, W, 1e-9 * p.fracture_energy);  // the cycle cost nothing
  EXPECT_NEAR(w.T[0], Ta, 1e-9 * Ta);
  const double end[3] = {1.2 * w.s.delta_c, 0, 0};
  w.to(end, 300);
  EXPECT_NEAR(w.work / p.fracture_energy, 1.0, 0.01);
}

// The unloading slope bounded by k_max (the explicit step's stability just
// after insertion): where it acts, the face turning to close drops from the
// envelope to the line k_max d; the drop is dissipated, the line gives back
// what it stored, the traction is continuous at the origin, and opening on
// to separation still costs G_c in all.
TEST(Cohesive, BoundedUnloadingSlopeDissipatesTheDropAndStillCostsGc) {
  CohesiveParams p{5e4, 1.0};
  Walker w(p, 1e9);
  const double sc = w.s.sigma_c, dc = w.s.delta_c;
  w.s.k_max = sc / (0.01 * dc);  // acts while d_max < about 0.01 delta_c
  const double a[3] = {1e-3 * dc, 0, 0}, zero[3] = {0, 0, 0};
  w.to(a, 100);
  const double td = sc * (1 - 1e-3);
  EXPECT_NEAR(w.T[0], td, 1e-9 * sc);
  EXPECT_EQ(cohesive_unloading_slope(w.s), w.s.k_max);
  const double W = sc * a[0] * (1 - 0.5e-3);  // the envelope's work to d_max
  const double psi = 0.5 * w.s.k_max * a[0] * a[0];
  EXPECT_NEAR(w.s.dissipated, W - psi, 1e-12 * p.fracture_energy);
  EXPECT_NEAR(cohesive_stored_energy(p, w.s, w.d), psi, 1e-12 * p.fracture_energy);
  // Turning back: the line k_max d, far below the envelope's t(d_max).
  const double back[3] = {0.5 * a[0], 0, 0};
  w.to(back, 50);
  EXPECT_NEAR(w.T[0], w.s.k_max * back[0], 1e-9 * sc);
  EXPECT_LT(w.T[0], 0.2 * td);
  w.to(zero, 50);
  EXPECT_EQ(w.T[0], 0.0);  // continuous at the origin
  // Work given back on the line = what it stored (the trapezoid's first step
  // across the drop costs at most (t(d_max) - k_max d_max) x one step).
  const double drop_step = (td - w.s.k_max * a[0]) * a[0] / 100;
  EXPECT_NEAR(w.work, W - psi, drop_step);
  EXPECT_GE(w.work, w.s.dissipated - drop_step);  // the face gave back no more than it stored
  // On to separation: G_c in all (the drop counted once).
  const double end[3] = {1.2 * dc, 0, 0};
  w.to(end, 2000);
  EXPECT_NEAR(w.s.dissipated, p.fracture_energy, 1e-12 * p.fracture_energy);
  EXPECT_NEAR(w.work / p.fracture_energy, 1.0, 0.01);
  // Past t(d_max) / k_max the bound plays no part: the slope is t(d_max) / d_max again.
  CohesiveState s2 = cohesive_insert(p, 1e9, 0, 0);
  s2.k_max = w.s.k_max;
  const double b[3] = {0.2 * dc, 0, 0};
  double T[3];
  cohesive_traction(p, s2, b, T);
  EXPECT_NEAR(cohesive_unloading_slope(s2), T[0] / b[0], 1e-9 * T[0] / b[0]);
}

TEST(Cohesive, EnergyNeverGrowsOnARandomPath) {
  for (double beta : {0.7, 1.0}) {
    CohesiveParams p{5e4, beta};
    Walker w(p, 1e9);
    std::mt19937_64 g(17);
    std::normal_distribution<double> N(0, 1);
    const double step = 2e-3 * w.s.delta_c;
    double last_D = 0;
    for (int i = 0; i < 6000; ++i) {
      // A random walk with an outward drift, through compression, unloading and reloading.
      const double target[3] = {w.d[0] + step * (N(g) + 0.15), w.d[1] + step * N(g), w.d[2] + step * N(g)};
      w.to(target, 4);
      const double psi = cohesive_stored_energy(p, w.s, w.d);
      ASSERT_GE(w.s.dissipated, last_D);                          // dissipation is irreversible
      ASSERT_LE(w.s.dissipated, p.fracture_energy * (1 + 1e-12));  // and bounded by G_c
      ASSERT_GE(psi, 0.0);
      // Work done on the face = dissipated + stored: the face gives back no more than it received.
      ASSERT_NEAR(w.work, w.s.dissipated + psi, 2e-3 * p.fracture_energy) << "step " << i;
      last_D = w.s.dissipated;
    }
    // Closed again, the face has given back all it stored: the work left is the dissipation.
    const double zero[3] = {0, 0, 0};
    w.to(zero, 2000);
    EXPECT_NEAR(w.work, w.s.dissipated, 2e-3 * p.fracture_energy);
    EXPECT_GT(w.s.dissipated, 0.0);
    EXPECT_EQ(cohesive_damage(w.s), 1.0);  // the walk went past full separation
  }
}

// The cycle's one-pass update gives what the three separate calls give, bit
// for bit (the energy balance and the stability bound read its stored energy
// and slope): on a random path through loading, unloading, compression, a
// bounded slope and past delta_c, and on a released pair.
TEST(Cohesive, OnePassUpdateIsTheSeparateCalls) {
  CohesiveParams p{5e4, 0.8};
  std::mt19937_64 g(5);
  std::normal_distribution<double> N(0, 1);
  for (const bool bounded : {false, true})
    for (const bool released : {false, true}) {
      CohesiveState a = released ? cohesive_released() : cohesive_insert(p, 8e8, 1e8, 0);
      if (bounded && !released) a.k_max = 0.5 * a.sigma_c / a.delta_c;
      CohesiveState b = a;
      const double step = 4e-3 * (released ? 1e-4 : a.delta_c);
      double d[3] = {0, 0, 0};
      for (int i = 0; i < 4000; ++i) {
        for (int k = 0; k < 3; ++k) d[k] += step * (N(g) + (k == 0 ? 0.1 : 0.0));
        double Ta[3], Tb[3];
        const double t = cohesive_traction(p, a, d, Ta);
        const CohesiveUpdate u = cohesive_update(p, b, d, Tb);
        ASSERT_EQ(t, u.teff);
        for (int k = 0; k < 3; ++k) ASSERT_EQ(Ta[k], Tb[k]);
        ASSERT_EQ(a.delta_max, b.delta_max);
        ASSERT_EQ(a.dissipated, b.dissipated);
        ASSERT_EQ(cohesive_effective_opening(p, d), u.deff);
        ASSERT_EQ(cohesive_stored_energy(p, a, d), u.stored) << "step " << i;
        ASSERT_EQ(cohesive_unloading_slope(a), u.slope);
      }
      if (!released) EXPECT_EQ(cohesive_damage(a), 1.0);  // the path went past delta_c
    }
}

// A bar pulled apart at a constant rate: an elastic bar of 2n linear elements,
// both ends moving outwards at v, leapfrog in time. When the stress at its
// middle node reaches sigma_c the node splits in two (half the mass each, the
// same velocity) and the cohesive law acts between the copies. The work the
// cohesive forces do until the halves separate is G_c times the section.
TEST(Cohesive, ABarPulledApartDissipatesGcTimesItsSection) {
  const double E = ref("bar_young"), rho = ref("bar_density"), Gc = ref("bar_fracture_energy");
  const double sigma_c = ref("bar_strength"), v = ref("bar_end_velocity"), h = ref("bar_element"), A = ref("bar_section");
  const int n = static_cast<int>(ref("bar_half_elements"));
  const double c = std::sqrt(E / rho), dt = 0.5 * h / c;
  // Nodes 0..2n; after the split the right copy of node n is node 2n + 1.
  std::vector<double> u(2 * n + 2, 0.0), vel(2 * n + 2, 0.0), m(2 * n + 2, rho * h * A), f(2 * n + 2, 0.0);
  m[0] = m[2 * n] = rho * h * A / 2;
  vel[0] = -v;
  vel[2 * n] = v;
  bool split = false;
  CohesiveParams p{Gc, 1.0};
  CohesiveState s;
  double T = 0, delta = 0, work = 0, ext_work = 0;
  auto left = [&](int e) { return split && e == n ? 2 * n + 1 : e; };  // element e joins nodes e and e + 1
  auto right = [&](int e) { return e + 1; };
  int after = -1;
  for (int step = 0; step < 200000 && after != 0; ++step) {
    // Forces at t^n.
    std::fill(f.begin(), f.end(), 0.0);
    double smid = 0;
    for (int e = 0; e < 2 * n; ++e) {
      const double sig = E * (u[static_cast<std::size_t>(right(e))] - u[static_cast<std::size_t>(left(e))]) / h;
      f[static_cast<std::size_t>(left(e))] += sig * A;
      f[static_cast<std::size_t>(right(e))] -= sig * A;
      if (e == n - 1 || e == n) smid += 0.5 * sig;
    }
    if (!split && smid >= sigma_c) {
      split = true;  // node n -> n (left, element n - 1) and 2n + 1 (right, element n)
      m[static_cast<std::size_t>(n)] = m[static_cast<std::size_t>(2 * n + 1)] = rho * h * A / 2;
      u[static_cast<std::size_t>(2 * n + 1)] = u[static_cast<std::size_t>(n)];
      vel[static_cast<std::size_t>(2 * n + 1)] = vel[static_cast<std::size_t>(n)];
      s = cohesive_insert(p, smid, 0, 0);
      // Redo the two middle elements' forces on the split nodes.
      std::fill(f.begin(), f.end(), 0.0);
      for (int e = 0; e < 2 * n; ++e) {
        const double sig = E * (u[static_cast<std::size_t>(right(e))] - u[static_cast<std::size_t>(left(e))]) / h;
        f[static_cast<std::size_t>(left(e))] += sig * A;
        f[static_cast<std::size_t>(right(e))] -= sig * A;
      }
    }
    if (split) {
      const double d_now = u[static_cast<std::size_t>(2 * n + 1)] - u[static_cast<std::size_t>(n)];
      const double jump[3] = {d_now, 0, 0};
      double tr[3];
      cohesive_traction(p, s, jump, tr);
      if (d_now != delta) work += 0.5 * (T + tr[0]) * A * (d_now - delta);
      T = tr[0];
      delta = d_now;
      f[static_cast<std::size_t>(n)] += T * A;            // the left face pulled right
      f[static_cast<std::size_t>(2 * n + 1)] -= T * A;    // the right face pulled left
      if (cohesive_damage(s) == 1 && after < 0) after = 50;
      if (after > 0) --after;
    }
    // The ends: prescribed velocity; their reactions do the external work.
    ext_work += (-f[0]) * (-v) * dt + (-f[static_cast<std::size_t>(2 * n)]) * v * dt;
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (i == 0 || i == static_cast<std::size_t>(2 * n) || (i == static_cast<std::size_t>(2 * n + 1) && !split)) {
        u[i] += vel[i] * dt;
        continue;
      }
      vel[i] += dt * f[i] / m[i];
      u[i] += dt * vel[i];
    }
  }
  ASSERT_TRUE(split);
  ASSERT_EQ(after, 0) << "the bar did not separate";
  EXPECT_NEAR(s.dissipated * A / (Gc * A), 1.0, 1e-12);
  EXPECT_NEAR(work / (Gc * A), 1.0, 0.01);
  // Energy balance: the work of the pull went into motion, strain and the crack.
  double ke = 0, strain = 0;
  for (std::size_t i = 0; i < u.size(); ++i) ke += 0.5 * m[i] * vel[i] * vel[i];
  for (int e = 0; e < 2 * n; ++e) {
    const double eps = (u[static_cast<std::size_t>(right(e))] - u[static_cast<std::size_t>(left(e))]) / h;
    strain += 0.5 * E * eps * eps * A * h;
  }
  EXPECT_NEAR((ke + strain + work) / ext_work, 1.0, 0.01);
}

TEST(FractureEnergy, FromTheToughnessOfArmcoIron) {
  const auto lib = frag::MaterialLibrary::builtin();
  const frag::Material& fe = lib.get("armco_iron");
  const ElasticConstants el = elastic_constants(fe.shear_modulus, fe.density, fe.c0);
  // Isotropic elasticity: the constants agree with G and K.
  EXPECT_NEAR(el.young / (2 * (1 + el.poisson)), fe.shear_modulus, 1e-6 * fe.shear_modulus);
  EXPECT_NEAR(el.young / (3 * (1 - 2 * el.poisson)), fe.density * fe.c0 * fe.c0, 1e-6 * el.bulk);
  EXPECT_GT(el.poisson, 0.0);
  EXPECT_LT(el.poisson, 0.5);
  const double K_f = ref("toughness"), sigma_c = ref("typical_strength");
  const double Gc = fracture_energy_from_toughness(K_f, el);
  EXPECT_NEAR(Gc * el.plane_strain_young(), K_f * K_f, 1e-9 * K_f * K_f);  // Irwin: G = K^2 / E'
  const double zone = cohesive_zone_length(el, Gc, sigma_c);
  EXPECT_NEAR(zone, std::numbers::pi / 8 * std::pow(K_f / sigma_c, 2), 1e-12);
  std::cout << "armco_iron: E " << el.young / 1e9 << " GPa, nu " << el.poisson << ", G_c " << Gc
            << " J/m^2 at K_f " << K_f / 1e6 << " MPa m^1/2; cohesive zone " << zone * 1e3 << " mm at sigma_c "
            << sigma_c / 1e9 << " GPa\n";
  RecordProperty("armco_fracture_energy_J_m2", std::to_string(Gc));
  RecordProperty("armco_cohesive_zone_mm", std::to_string(zone * 1e3));
}
