// Sod's shock tube in 1D SPH against the exact Riemann solution
// (data/sod.toml). Choices: 1D (the 3D slab would cost ~100x more for the
// same resolution; the kernels are the same code, dim is a parameter);
// summation density (the standard for gas shock tubes), variable h, Monaghan
// viscosity alpha = 1, beta = 2, equal-mass particles (800 on the left over
// [-0.5, 0.5], 100 on the right over [0.5, 1.5]; the domain is extended so
// that the ends' disturbances do not reach the measured region by t = 0.2).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "solver/sph.h"
#include "util.h"

using namespace frag::sph;

namespace {
const char* F = "sod.toml";
double R(const char* k) { return sphtest::ref(F, k); }

// x where the density (ordered by x) first crosses `level` going right from x_from.
double crossing(const Particles& p, double level, double x_from, double x_to) {
  for (std::size_t i = 0; i + 1 < p.n; ++i) {
    const double x0 = p.position[3 * i], x1 = p.position[3 * (i + 1)];
    if (x0 < x_from || x1 > x_to) continue;
    const double r0 = p.density[i] - level, r1 = p.density[i + 1] - level;
    if (r0 * r1 <= 0 && r0 != r1) return x0 + (x1 - x0) * r0 / (r0 - r1);
  }
  return std::nan("");
}

struct Means {
  double rho = 0, u = 0, p = 0;
  int count = 0;
};
Means plateau(const Particles& p, double a, double b) {
  Means m;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double x = p.position[3 * i];
    if (x < a || x > b) continue;
    m.rho += p.density[i];
    m.u += p.velocity[3 * i];
    m.p += p.pressure[i];
    ++m.count;
  }
  m.rho /= m.count;
  m.u /= m.count;
  m.p /= m.count;
  return m;
}
}  // namespace

namespace {
// The checks read the particles in x order (a sorted copy of x, u, rho, p).
void check_against_exact(const Particles& p_in, const char* what) {
  const double gamma = R("problem.gamma"), rl = R("problem.rho_left"), pl = R("problem.p_left");
  const double rr = R("problem.rho_right"), x0 = R("problem.x0");
  const double t = R("problem.time");
  // x-ordered copy of the fields the checks read
  Particles p;
  std::vector<std::size_t> order(p_in.n);
  for (std::size_t i = 0; i < p_in.n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p_in.position[3 * a] < p_in.position[3 * b]; });
  p.n = p_in.n;
  for (const std::size_t i : order) {
    p.position.insert(p.position.end(), {p_in.position[3 * i], 0.0, 0.0});
    p.velocity.insert(p.velocity.end(), {p_in.velocity[3 * i], 0.0, 0.0});
    p.density.push_back(p_in.density[i]);
    p.pressure.push_back(p_in.pressure[i]);
  }

  const double ps = R("exact.p_star"), us = R("exact.u_star");
  const double rsl = R("exact.rho_star_left"), rsr = R("exact.rho_star_right");
  const double xt = R("exact.x_tail"), xc = R("exact.x_contact"), xs = R("exact.x_shock");
  const double xh = R("exact.x_head");
  const double tol = R("tolerance.plateau"), tolx = R("tolerance.position");
  // Plateaus, sampled away from their ends by 3 smoothing lengths (the smeared parts).
  const Means a = plateau(p, xt + 0.03, xc - 0.03), b = plateau(p, xc + 0.03, xs - 0.03);
  ASSERT_GT(a.count, 20);
  ASSERT_GT(b.count, 10);
  std::printf("%s\n", what);
  std::printf("region 2: rho %.5f u %.5f p %.5f (%d particles)\n", a.rho, a.u, a.p, a.count);
  std::printf("region 3: rho %.5f u %.5f p %.5f (%d particles)\n", b.rho, b.u, b.p, b.count);
  EXPECT_NEAR(a.rho, rsl, tol * rsl);
  EXPECT_NEAR(a.u, us, tol * us);
  EXPECT_NEAR(a.p, ps, tol * ps);
  EXPECT_NEAR(b.rho, rsr, tol * rsr);
  EXPECT_NEAR(b.u, us, tol * us);
  EXPECT_NEAR(b.p, ps, tol * ps);
  // Waves: where the density crosses the middle of each jump; the fan by the
  // exact isentropic profile rho = rho_L (2/(g+1) + (g-1)/((g+1) c_L) (x0 - x)/t)^(2/(g-1))
  // at the level halfway between rho_L and rho*L.
  const double x_shock = crossing(p, 0.5 * (rsr + rr), xc + 0.05, 1.2);
  (void)rr;
  const double x_contact = crossing(p, 0.5 * (rsl + rsr), xt + 0.05, xs - 0.05);
  const double cl = std::sqrt(gamma * pl / rl), level = 0.5 * (rl + rsl);
  const double xi = (std::pow(level / rl, 0.5 * (gamma - 1)) - 2 / (gamma + 1)) * (gamma + 1) * cl / (gamma - 1);
  const double x_fan_exact = x0 - xi * t;
  const double x_fan = crossing(p, level, xh - 0.1, xt);
  std::printf("shock %.5f (exact %.5f), contact %.5f (%.5f), fan mid %.5f (%.5f)\n", x_shock, xs, x_contact, xc,
              x_fan, x_fan_exact);
  EXPECT_NEAR(x_shock, xs, tolx);
  EXPECT_NEAR(x_contact, xc, tolx);
  EXPECT_NEAR(x_fan, x_fan_exact, tolx);
  EXPECT_GT(x_fan_exact, xh);
  EXPECT_LT(x_fan_exact, xt);
}
}  // namespace

TEST(SphSod, PlateausAndWavesMatchTheExactSolution) {
  const double gamma = R("problem.gamma"), rl = R("problem.rho_left"), pl = R("problem.p_left");
  const double rr = R("problem.rho_right"), pr = R("problem.p_right"), x0 = R("problem.x0");
  Params prm;
  prm.dim = 1;
  prm.density = DensityForm::summation;
  prm.artificial_stress = false;
  prm.materials.push_back(sphtest::ideal_gas(gamma));
  Particles p;
  const int nl = 800;
  const double dxl = 1.0 / nl, m = rl * dxl;
  const double dxr = m / rr;
  auto add = [&](double x, double rho, double pres) {
    NewParticle q;
    q.position[0] = x;
    q.mass = m;
    q.density = rho;
    q.internal_energy = pres / ((gamma - 1) * rho);
    append(p, q);
  };
  for (int i = 0; i < nl; ++i) add(x0 - 1.0 + (i + 0.5) * dxl, rl, pl);
  for (int i = 0; i < static_cast<int>(std::lround(1.0 / dxr)); ++i) add(x0 + (i + 0.5) * dxr, rr, pr);
  Work w;
  const long steps = sphtest::run_to(prm, p, w, R("problem.time"));
  EXPECT_GT(steps, 100);
  check_against_exact(p, "1D, 800 + 100 particles");
}

