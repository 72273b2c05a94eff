// Johnson-Cook strength and the deviatoric update (solver/strength.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "frag/error.h"
#include "reference.h"
#include "solver/strength.h"

using namespace frag::mat;

namespace {

StrengthParams iron(bool heating = false) {
  StrengthOptions o;
  o.heating = heating;
  return strength_params(ref::armco_iron(), o);
}

// Equation (1) written out in the test from the reference file's constants, for
// a plastic strain rate at or above the reference rate and T in [T_room, T_melt].
double jc_equation_1(double eps_p, double rate_star, double T) {
  auto t = ref::data()["armco_iron"];
  const double A = ref::num(t["jc_A"], "A"), B = ref::num(t["jc_B"], "B"), n = ref::num(t["jc_n"], "n");
  const double C = ref::num(t["jc_C"], "C"), m = ref::num(t["jc_m"], "m");
  const double Tr = ref::num(t["room_temperature"], "Tr"), Tm = ref::num(t["melt_temperature"], "Tm");
  const double Ts = (T - Tr) / (Tm - Tr);
  return (A + B * std::pow(eps_p, n)) * (1 + C * std::log(rate_star)) * (1 - std::pow(Ts, m));
}

}  // namespace

TEST(JohnsonCook, AnchorsOfMaterialsMd) {
  const StrengthParams p = iron();
  const double tol = ref::tol("jc_flow_stress");
  auto* rows = ref::data()["jc_flow_stress"].as_array();
  ASSERT_TRUE(rows && rows->size() == 5);
  for (auto& row : *rows) {
    auto r = toml::node_view<const toml::node>(row);
    const double eps = ref::num(r["eps_p"], "eps_p"), rs = ref::num(r["rate_star"], "rate_star");
    const double T = ref::num(r["temperature"], "temperature"), want = ref::num(r["stress_MPa"], "stress") * 1e6;
    const double got = jc_flow_stress(p, eps, rs * p.ref_strain_rate, T);
    EXPECT_NEAR(got / want, 1.0, tol) << "eps_p " << eps << " rate* " << rs << " T " << T;
    std::printf("[measured] JC eps_p %.1f rate* %g T %.0f K: %.3f MPa (reference %.2f)\n", eps, rs, T, got / 1e6,
                want / 1e6);
  }
}

TEST(JohnsonCook, BatchEqualsPoint) {
  const StrengthParams p = iron();
  std::vector<double> e = {0, 0.1, 0.5, 0.5}, r = {1, 1, 1e4, 1e4}, T = {294, 294, 294, 600}, out(4);
  jc_flow_stress(p, e, r, T, out);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], jc_flow_stress(p, e[i], r[i], T[i]));
}

TEST(JohnsonCook, GuardsOfPhysicsMd) {
  StrengthParams p = iron();
  const double at_ref = jc_flow_stress(p, 0.2, 1.0, 400.0);
  // Rate floor: below the reference rate no softening.
  EXPECT_EQ(jc_flow_stress(p, 0.2, 1e-3, 400.0), at_ref);
  EXPECT_EQ(jc_flow_stress(p, 0.2, 0.0, 400.0), at_ref);
  // T* clamped to [0, 1]: below room temperature as at room temperature; zero at and above melt.
  EXPECT_EQ(jc_flow_stress(p, 0.2, 1.0, 100.0), jc_flow_stress(p, 0.2, 1.0, 294.0));
  EXPECT_EQ(jc_flow_stress(p, 0.2, 1e4, p.melt_temperature), 0.0);
  EXPECT_EQ(jc_flow_stress(p, 0.2, 1e4, 5000.0), 0.0);
  EXPECT_GT(jc_flow_stress(p, 0.2, 1e4, p.melt_temperature - 1.0), 0.0);
  // Each bracket on its own: thermal (T* = 1/2), rate (rate* = e), strain (eps_p = 1).
  const double Th = 0.5 * (p.room_temperature + p.melt_temperature);
  EXPECT_NEAR(jc_thermal_factor(p, Th), 1.0 - std::pow(0.5, p.m), 1e-15);
  EXPECT_NEAR(jc_rate_factor(p, std::exp(1.0)), 1.0 + p.C, 1e-15);
  EXPECT_NEAR(jc_strain_term(p, 1.0), p.A + p.B, 1e-6);
  // Without the floor the rate term softens below the reference rate, never below zero.
  p.rate_floor = false;
  EXPECT_LT(jc_flow_stress(p, 0.2, 1e-3, 400.0), at_ref);
  EXPECT_NEAR(jc_rate_factor(p, std::exp(-1.0)), 1.0 - p.C, 1e-15);
  EXPECT_EQ(jc_flow_stress(p, 0.2, 0.0, 400.0), 0.0);
}

TEST(JohnsonCook, BadMaterialNamesTheField) {
  frag::Material m = ref::armco_iron();
  m.melt_temperature = 200.0;
  try {
    strength_params(m);
    FAIL() << "expected an error";
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("melt_temperature"), std::string::npos) << e.what();
  }
  m = ref::armco_iron();
  m.specific_heat = 0.0;
  EXPECT_THROW(strength_params(m, {.heating = true}), frag::Error);
  EXPECT_NO_THROW(strength_params(m, {.heating = false}));
}

// A material point in uniaxial strain, D = diag(rate, 0, 0), at fixed
// temperature with heating off: after yield the von Mises stress follows (1)
// at the plastic rate (2/3) rate, and crosses the anchors of docs/materials.md.
struct PathCase {
  double rate_star;         // nominal plastic strain rate (2/3) eps_dot / eps0
  double T;                 // [K]
  bool rate_floor = true;   // max(rate*, 1) in (1); off: (1) as written, softening below eps0
};

class UniaxialStrainPath : public ::testing::TestWithParam<PathCase> {};

TEST_P(UniaxialStrainPath, FollowsEquation1) {
  const PathCase c = GetParam();
  StrengthParams p = iron(false);
  p.rate_floor = c.rate_floor;
  // What (1) gives at this rate: with the floor, rate* below 1 counts as 1.
  const double rate_in_1 = c.rate_floor ? std::max(c.rate_star, 1.0) : c.rate_star;
  const double rate = 1.5 * c.rate_star * p.ref_strain_rate;  // eps_dot_xx [1/s]
  const double total = 0.8;                                    // final eps_xx [-]
  const int steps = 8000;
  const double dt = total / rate / steps;
  const double D[6] = {rate, 0, 0, 0, 0, 0}, W[3] = {0, 0, 0};
  double s[6] = {0, 0, 0, 0, 0, 0}, eps = 0, eps_rate = 0, T = c.T;
  const double tol = ref::tol("jc_path");
  double worst = 0, prev_eps = 0, prev_q = 0;
  int checked = 0, anchors = 0;
  for (int k = 0; k < steps; ++k) {
    update_deviatoric_point(p, dt, D, W, 7890.0, s, eps, eps_rate, T);
    ASSERT_EQ(T, c.T);  // heating off
    const double q = von_mises6(s);
    // Uniaxial strain keeps s = q (2/3, -1/3, -1/3) with no shear.
    EXPECT_NEAR(s[1], s[2], 1e-9 * q);
    if (eps > 0.01) {
      const double want = jc_equation_1(eps, rate_in_1, c.T);
      worst = std::max(worst, std::abs(q / want - 1.0));
      ++checked;
    }
    // Where the path crosses an anchor's plastic strain, the stress is the anchor's.
    for (auto& row : *ref::data()["jc_flow_stress"].as_array()) {
      auto r = toml::node_view<const toml::node>(row);
      const double ea = ref::num(r["eps_p"], "eps_p");
      if (ref::num(r["rate_star"], "rate_star") != c.rate_star || ref::num(r["temperature"], "T") != c.T ||
          ea <= 0.0)
        continue;
      if (prev_eps < ea && eps >= ea) {
        const double qa = prev_q + (q - prev_q) * (ea - prev_eps) / (eps - prev_eps);
        EXPECT_NEAR(qa / (ref::num(r["stress_MPa"], "stress") * 1e6), 1.0, tol) << "anchor eps_p " << ea;
        ++anchors;
      }
    }
    prev_eps = eps;
    prev_q = q;
  }
  EXPECT_GT(checked, steps / 2);
  EXPECT_LT(worst, tol) << "largest relative departure from (1) along the path";
  std::printf("[measured] uniaxial strain rate* %g T %g K floor %d: largest |q/(1) - 1| over %d steps with eps_p > 0.01 = %.3e, final eps_p %.4f\n",
              c.rate_star, c.T, int(c.rate_floor), checked, worst, eps);
  if (c.rate_star >= 1.0) {
    EXPECT_GT(anchors, 0);  // the anchors of docs/materials.md are at rate* 1 and 1e4
  }
  // The plastic strain rate at the end is the imposed deviatoric rate.
  EXPECT_NEAR(eps_rate / (c.rate_star * p.ref_strain_rate), 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Anchors, UniaxialStrainPath,
                         ::testing::Values(PathCase{1.0, 294.0}, PathCase{1.0e4, 294.0}, PathCase{1.0e4, 600.0},
                                           PathCase{1.0e-2, 294.0, true}, PathCase{1.0e-2, 294.0, false}));

// With heating on, the temperature rise is beta times the plastic work over
// rho c_p, the plastic work taken independently as the deviatoric work done on
// the point minus the elastic energy it stores at the end.
TEST(DeviatoricUpdate, HeatingFromPlasticWork) {
  const StrengthParams p = iron(true);
  const StrengthParams cold = iron(false);
  const double rho = 7890.0, rate = 1.5e4, total = 0.8;
  const int steps = 8000;
  const double dt = total / rate / steps;
  const double D[6] = {rate, 0, 0, 0, 0, 0}, W[3] = {0, 0, 0};
  double s[6] = {0}, eps = 0, er = 0, T = p.room_temperature;
  double s2[6] = {0}, eps2 = 0, er2 = 0, T2 = p.room_temperature;
  double work = 0;  // deviatoric work per unit volume [J/m^3]
  for (int k = 0; k < steps; ++k) {
    work += update_deviatoric_point(p, dt, D, W, rho, s, eps, er, T).dev_work;
    update_deviatoric_point(cold, dt, D, W, rho, s2, eps2, er2, T2);
  }
  const double stored = ddot6(s, s) / (4.0 * p.shear_modulus);
  const double wp = work - stored;
  const double rise = T - p.room_temperature;
  EXPECT_GT(rise, 50.0);  // a real rise: about 0.9 * 300 MPa * 0.5 / (7890 * 452)
  EXPECT_NEAR(rise / (p.taylor_quinney * wp / (rho * p.specific_heat)), 1.0, ref::tol("heating"));
  std::printf("[measured] heating: dT = %.3f K, 0.9 W_p/(rho c_p) = %.3f K, ratio - 1 = %.2e\n", rise,
              p.taylor_quinney * wp / (rho * p.specific_heat), rise / (p.taylor_quinney * wp / (rho * p.specific_heat)) - 1);
  // Thermal softening: the hot point carries less stress than the cold one.
  EXPECT_LT(von_mises6(s), von_mises6(s2));
  EXPECT_EQ(T2, p.room_temperature);
}

// Radial return: the stress lands on the yield surface of the updated history
// to round-off, along the trial direction, and the return is consistent
// (q_trial - 3 G delta = sigma_y).
TEST(DeviatoricUpdate, RadialReturnLandsOnYieldSurface) {
  const StrengthParams p = iron(false);
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int plastic = 0, max_it = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double s[6], d[6], w[3];
    for (double& x : s) x = 100e6 * u(gen);
    const double m = (s[0] + s[1] + s[2]) / 3;
    s[0] -= m, s[1] -= m, s[2] -= m;
    const double scale = std::pow(10.0, 3.5 + 2.5 * u(gen));  // 1e1 .. 1e6 /s
    for (double& x : d) x = scale * u(gen);
    for (double& x : w) x = scale * u(gen);
    const double dt = 1e-7 * (1.0 + u(gen));
    double eps0 = trial % 4 == 0 ? 0.0 : 0.5 * (1.0 + u(gen)), eps = eps0, er = 1e3, T = 294 + 700 * (1 + u(gen));
    const double T0 = T;
    // The trial state, as the kernel forms it: the stress rotated to the
    // mid-step (half the step's rotation) plus the increment.
    double tr[6];
    for (int k = 0; k < 6; ++k) tr[k] = s[k];
    jaumann_rotate6(tr, w, 0.5 * dt);
    double dd[6];
    deviator6(d, dd);
    for (int k = 0; k < 6; ++k) tr[k] += 2 * p.shear_modulus * dt * dd[k];
    update_deviatoric_point(p, dt, d, w, 7890.0, s, eps, er, T);
    const double q = von_mises6(s), qtr = von_mises6(tr);
    if (eps > eps0) {
      ++plastic;
      // The return converges well inside its iteration cap, from the guess the kernel had.
      const ReturnResult rr = jc_radial_return(p, qtr, eps0, T0, dt, 1e3);
      EXPECT_EQ(eps0 + rr.delta, eps);  // the kernel's own increment
      EXPECT_LE(rr.iterations, 12);
      max_it = std::max(max_it, rr.iterations);
      const double sy = jc_flow_stress(p, eps, er, T0);
      EXPECT_NEAR(q / sy, 1.0, 1e-13);
      EXPECT_NEAR(qtr - 3 * p.shear_modulus * (eps - eps0), sy, 2e-12 * qtr + 1e-12 * sy);
      EXPECT_NEAR(er, (eps - eps0) / dt, 1e-12 * er + 4e-16 * eps / dt);  // round-off of eps0 + delta
      // along the trial direction, then turned by the other half of the rotation
      double ret[6];
      for (int k = 0; k < 6; ++k) ret[k] = tr[k] * q / qtr;
      jaumann_rotate6(ret, w, 0.5 * dt);
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(s[k], ret[k], 1e-9 * q);
    } else {
      EXPECT_LE(q, jc_flow_stress(p, eps, 0.0, T0) * (1 + 1e-14));
      EXPECT_EQ(er, 0.0);
    }
  }
  EXPECT_GT(plastic, 200);
  EXPECT_LT(plastic, 1900);
  std::printf("[measured] radial return: %d plastic of 2000 random states, at most %d iterations\n", plastic, max_it);
}

// Molten (T* = 1): the return takes the deviatoric stress to zero.
TEST(DeviatoricUpdate, MoltenPointCarriesNoShear) {
  const StrengthParams p = iron(false);
  double s[6] = {100e6, -50e6, -50e6, 20e6, 0, 0}, eps = 0.3, er = 0, T = p.melt_temperature;
  const double D[6] = {1e4, 0, 0, 0, 0, 0}, W[3] = {0, 0, 0};
  update_deviatoric_point(p, 1e-7, D, W, 7890.0, s, eps, er, T);
  for (double x : s) EXPECT_EQ(x, 0.0);
}

// Objectivity: a rigid rotation (D = 0) turns the stress without changing its
// invariants (to round-off) and without doing work; after a finite rotation
// the stress is the rotated one (second order in dt).
TEST(DeviatoricUpdate, JaumannRigidRotationKeepsInvariants) {
  const StrengthParams p = iron(false);
  const double s0[6] = {75e6, -20e6, -55e6, 30e6, -12.5e6, 17.5e6};  // von Mises 133 MPa, below yield
  // Spin of a rotation at angular velocity omega about the unit axis n: W_ij = -eps_ijk omega n_k.
  const double omega = 2.0e4;  // [rad/s]
  const double nx = 1 / std::sqrt(14.0), ny = 2 / std::sqrt(14.0), nz = 3 / std::sqrt(14.0);
  const double w[3] = {-omega * nz, -omega * nx, -omega * ny};  // W_xy, W_yz, W_zx
  const double D[6] = {0, 0, 0, 0, 0, 0};
  const int steps = 2000;
  const double dt = 1.0 / omega / steps;  // one radian in all
  double s[6];
  for (int k = 0; k < 6; ++k) s[k] = s0[k];
  double eps = 0.0, er = 0.0, T = 294.0, work = 0.0;
  for (int k = 0; k < steps; ++k) work += update_deviatoric_point(p, dt, D, w, 7890.0, s, eps, er, T).dev_work;
  const double j2_0 = ddot6(s0, s0), j3_0 = det6(s0);
  EXPECT_NEAR(trace6(s) / std::sqrt(j2_0), 0.0, 1e-12);
  EXPECT_NEAR(ddot6(s, s) / j2_0, 1.0, 1e-12);
  EXPECT_NEAR(det6(s) / j3_0, 1.0, 1e-11);
  EXPECT_EQ(work, 0.0);
  EXPECT_EQ(eps, 0.0);
  // Exact rotation by one radian (Rodrigues) for comparison.
  const double th = 1.0, c = std::cos(th), sn = std::sin(th);
  const double n[3] = {nx, ny, nz};
  double R[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[i][j] = (i == j ? c : 0.0) + (1 - c) * n[i] * n[j];
  R[0][1] -= sn * nz, R[0][2] += sn * ny, R[1][0] += sn * nz, R[1][2] -= sn * nx, R[2][0] -= sn * ny,
      R[2][1] += sn * nx;
  const double S[3][3] = {{s0[0], s0[3], s0[5]}, {s0[3], s0[1], s0[4]}, {s0[5], s0[4], s0[2]}};
  auto rot = [&](int i, int j) {
    double x = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) x += R[i][a] * S[a][b] * R[j][b];
    return x;
  };
  const double want[6] = {rot(0, 0), rot(1, 1), rot(2, 2), rot(0, 1), rot(1, 2), rot(2, 0)};
  const double scale = std::sqrt(j2_0);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(s[k] / scale, want[k] / scale, 1e-6) << "component " << k;
}

// A rigid rotation of an unstressed point produces no stress (the patch test's
// material half).
TEST(DeviatoricUpdate, RigidRotationProducesNoStress) {
  const StrengthParams p = iron(false);
  double s[6] = {0, 0, 0, 0, 0, 0}, eps = 0, er = 0, T = 294;
  const double D[6] = {0, 0, 0, 0, 0, 0}, w[3] = {3e4, -1e4, 2e4};
  for (int k = 0; k < 100; ++k) update_deviatoric_point(p, 1e-7, D, w, 7890.0, s, eps, er, T);
  for (double x : s) EXPECT_EQ(x, 0.0);
}

// Strength "none" with a shear modulus: elastic, never yields.
TEST(DeviatoricUpdate, ElasticWithoutYield) {
  frag::Material m = ref::armco_iron();
  m.strength = frag::StrengthKind::none;
  const StrengthParams p = strength_params(m);
  EXPECT_FALSE(p.johnson_cook);
  double s[6] = {0}, eps = 0, er = 0, T = 294;
  const double rate = 1e4, dt = 1e-7;
  const double D[6] = {rate, 0, 0, 0, 0, 0}, W[3] = {0, 0, 0};
  const int steps = 1000;  // 1% strain: far above yield for iron
  for (int k = 0; k < steps; ++k) update_deviatoric_point(p, dt, D, W, 7890.0, s, eps, er, T);
  // s_xx = 2 G (2/3) eps_xx exactly (hypoelastic, no rotation).
  EXPECT_NEAR(s[0] / (2 * p.shear_modulus * (2.0 / 3.0) * rate * dt * steps), 1.0, 1e-12);
  EXPECT_EQ(eps, 0.0);
}

// The batch kernel gives the point kernel's numbers.
TEST(DeviatoricUpdate, BatchEqualsPoint) {
  const StrengthParams p = iron(true);
  const std::size_t n = 5;
  PointHistory h;
  h.resize(n, p.room_temperature);
  std::vector<double> d(6 * n), w(3 * n), rho(n, 7890.0), s(6 * n, 0.0), work(n), wp(n);
  for (std::size_t i = 0; i < n; ++i) {
    d[6 * i] = 1e4 * (i + 1);
    d[6 * i + 3] = 3e3 * i;
    w[3 * i + 1] = 2e3 * i;
  }
  std::vector<double> s_ref = s;
  PointHistory h_ref = h;
  for (int k = 0; k < 200; ++k) {
    update_deviatoric_stress(p, 1e-7, d, w, rho, s, h.span(), work, wp);
    for (std::size_t i = 0; i < n; ++i)
      update_deviatoric_point(p, 1e-7, &d[6 * i], &w[3 * i], rho[i], &s_ref[6 * i], h_ref.eps_p[i],
                              h_ref.eps_p_rate[i], h_ref.temperature[i]);
  }
  EXPECT_EQ(s, s_ref);
  EXPECT_EQ(h.eps_p, h_ref.eps_p);
  EXPECT_EQ(h.temperature, h_ref.temperature);
  EXPECT_GT(h.eps_p[n - 1], 0.0);
}

// The rate argument of (2) ([solver] rate_argument). total: the rate bracket
// is that of the step's equivalent deviatoric total strain rate, known before
// the return, so even an elastic step sees it: at a high total rate the yield
// point is A (1 + C ln rate*) exactly. plastic (the default): the yield check
// is at zero plastic rate, so without plastic flow the yield point is the
// quasi-static A whatever the total rate.
TEST(JohnsonCook, RateArgumentTotalRaisesTheYieldPointPlasticDoesNot) {
  const StrengthParams pp = iron();
  StrengthOptions o;
  o.heating = false;
  o.rate_argument = RateArgument::total;
  const StrengthParams pt = strength_params(ref::armco_iron(), o);
  EXPECT_EQ(pp.rate_argument, RateArgument::plastic);
  const double T = pp.room_temperature, dt = 1e-8;
  const double rate = 1e4 * pp.ref_strain_rate;          // rate* = 1e4
  const double R = 1.0 + pp.C * std::log(1e4), A = pp.A;  // the rate bracket, written out
  ASSERT_GT(R, 1.1);
  // Total form: elastic just below A R, flowing just above it.
  const ReturnResult below = jc_radial_return(pt, A * R * (1 - 1e-12), 0.0, T, dt, 0.0, rate);
  EXPECT_EQ(below.delta, 0.0);
  const ReturnResult above = jc_radial_return(pt, A * R * (1 + 1e-9), 0.0, T, dt, 0.0, rate);
  EXPECT_GT(above.delta, 0.0);
  EXPECT_GE(above.sigma_y / (A * R), 1.0 - 1e-12);
  EXPECT_LE(above.sigma_y / (A * R), 1.0 + 1e-9);
  // Plastic form: the same trial below A R flows (its yield point is A), and
  // just below A it is elastic at any total rate.
  const ReturnResult pl = jc_radial_return(pp, A * R * (1 - 1e-12), 0.0, T, dt, 0.0, rate);
  EXPECT_GT(pl.delta, 0.0);
  EXPECT_EQ(jc_radial_return(pp, A * (1 - 1e-12), 0.0, T, dt, 0.0, rate).delta, 0.0);
  EXPECT_EQ(jc_radial_return(pp, A * (1 + 1e-9), 0.0, T, dt, 0.0, rate).delta > 0.0, true);
  // A flowing point in the total form ends on the flow stress of (1) at the
  // total rate: uniaxial D = diag(r, -r/2, -r/2) has equivalent rate r.
  const double d[6] = {rate, -0.5 * rate, -0.5 * rate, 0, 0, 0}, w[3] = {0, 0, 0};
  EXPECT_NEAR(equivalent_strain_rate(d) / rate, 1.0, 1e-15);
  double eps_p = 0.05, eps_rate = 0.0, temp = T;
  const double X = 1.5 * jc_flow_stress(pt, eps_p, rate, temp);  // von Mises X: half above the flow stress
  double s[6] = {2.0 * X / 3.0, -X / 3.0, -X / 3.0, 0, 0, 0};
  update_deviatoric_point(pt, dt, d, w, 7870.0, s, eps_p, eps_rate, temp);
  ASSERT_GT(eps_p, 0.05);
  EXPECT_NEAR(von_mises6(s) / jc_flow_stress(pt, eps_p, rate, temp), 1.0, 1e-11);
  EXPECT_THROW(rate_argument_from("elastic", "test"), frag::Error);
  EXPECT_EQ(rate_argument_from("total", "test"), RateArgument::total);
}
