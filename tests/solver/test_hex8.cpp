// Element math and patch tests of the uniform-strain hexahedron.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "solver/hex8.h"
#include "solver/lanes.h"
#include "solver/phases.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

const double kXi[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                          {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

// Volume by 2x2x2 Gauss quadrature of det J (exact for the trilinear map).
double gauss_volume(const double* x, const double* y, const double* z) {
  const double g = 1 / std::sqrt(3.0);
  double v = 0;
  for (const auto& q : kXi) {
    double J[3][3] = {};
    for (int a = 0; a < 8; ++a) {
      double dn[3];
      for (int d = 0; d < 3; ++d) {
        dn[d] = 0.125 * kXi[a][d];
        for (int o = 0; o < 3; ++o)
          if (o != d) dn[d] *= 1 + kXi[a][o] * q[o] * g;
      }
      for (int d = 0; d < 3; ++d) {
        J[0][d] += x[a] * dn[d];
        J[1][d] += y[a] * dn[d];
        J[2][d] += z[a] * dn[d];
      }
    }
    v += J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
         J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  }
  return v;
}

// A 3x3x3 box of 1 mm elements whose nodes are moved at random by up to
// `distortion` of the element size.
frag::Mesh distorted_box(double distortion, unsigned seed = 7) {
  frag::Mesh m = solver_test::make_box(3, 3, 3, 3e-3, 3e-3, 3e-3, {"armco_iron"});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-distortion * 1e-3, distortion * 1e-3);
  for (auto& c : m.x) c += u(rng);
  for (std::size_t e = 0; e < m.num_elements(); ++e) {  // masses of the distorted volumes
    double x[8], y[8], z[8], bx[8], by[8], bz[8];
    for (int a = 0; a < 8; ++a) {
      const double* p = &m.x[3 * static_cast<std::size_t>(m.conn[8 * e + a])];
      x[a] = p[0];
      y[a] = p[1];
      z[a] = p[2];
    }
    m.volume[e] = hex8::gradients(x, y, z, bx, by, bz);
    m.mass[e] = 7890.0 * m.volume[e];
  }
  return m;
}

struct Bare {
  Nodes nodes;
  Elements el;
  ElementState st;
};
Bare bare(const frag::Mesh& m) {
  Bare b;
  b.nodes.x = m.x;
  b.nodes.v.assign(m.x.size(), 0.0);
  b.nodes.f.assign(m.x.size(), 0.0);
  for (auto c : m.conn) b.el.conn.push_back(static_cast<std::int32_t>(c));
  const std::size_t ne = m.num_elements();
  b.el.mass = m.mass;
  b.el.w.assign(3 * ne, 0.0);
  b.el.fcorner.assign(24 * ne, 0.0);
  b.el.hg_power.assign(ne, 0.0);
  b.el.status.assign(ne, 0);
  b.el.criterion.assign(ne, 0);
  b.st.resize(ne, false);
  return b;
}

}  // namespace

TEST(Hex8, GradientsAreTheDerivativesOfTheExactVolume) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int trial = 0; trial < 20; ++trial) {
    double x[8], y[8], z[8], bx[8], by[8], bz[8];
    for (int a = 0; a < 8; ++a) {
      x[a] = 0.5 * (kXi[a][0] + 1) + u(rng);
      y[a] = 0.7 * (kXi[a][1] + 1) + u(rng);
      z[a] = 0.9 * (kXi[a][2] + 1) + u(rng);
    }
    const double v = hex8::gradients(x, y, z, bx, by, bz);
    EXPECT_NEAR(v, gauss_volume(x, y, z), 1e-13);
    const double h = 1e-6;
    for (int a = 0; a < 8; ++a)
      for (int c = 0; c < 3; ++c) {
        double* p = c == 0 ? x : c == 1 ? y : z;
        const double keep = p[a];
        p[a] = keep + h;
        const double vp = gauss_volume(x, y, z);
        p[a] = keep - h;
        const double vm = gauss_volume(x, y, z);
        p[a] = keep;
        const double b = c == 0 ? bx[a] : c == 1 ? by[a] : bz[a];
        EXPECT_NEAR(b, (vp - vm) / (2 * h), 1e-8);
      }
    EXPECT_GT(hex8::min_corner_jacobian(x, y, z), 0);
  }
}

TEST(Hex8, InvertedElementHasNegativeCornerJacobian) {
  double x[8], y[8], z[8];
  for (int a = 0; a < 8; ++a) {
    x[a] = kXi[a][0];
    y[a] = kXi[a][1];
    z[a] = kXi[a][2];
  }
  EXPECT_NEAR(hex8::min_corner_jacobian(x, y, z), 8.0, 1e-12);
  std::swap(z[0], z[4]);  // fold a corner through the opposite face
  EXPECT_LT(hex8::min_corner_jacobian(x, y, z), 0);
}

// The distortion criterion's shortcut (hex8::min_scaled_jacobian_at_least)
// gives the answer of min_scaled_jacobian(...) >= thr in every case: random
// distortions from none to inverted, sizes from 1 um to 1 m, thresholds at
// the element's own value and one ulp above it, collapsed edges and NaN; and
// the kinematics' screen (corners_pass_skew_screen, one element and in
// lanes) never clears an element below the threshold.
TEST(Hex8, ScaledJacobianThresholdEqualsTheMinimumCompared) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  long checked = 0, at_value = 0, screened = 0;
  for (int n = 0; n < 200000; ++n) {
    const double size = std::pow(10.0, -6 + 6 * (0.5 + 0.5 * u(rng)));
    const double amp = std::pow(10.0, -4 + 4 * (0.5 + 0.5 * u(rng)));  // 1e-4 to 1 of the size
    double x[8], y[8], z[8];
    for (int a = 0; a < 8; ++a) {
      x[a] = size * (0.5 * kXi[a][0] + amp * u(rng));
      y[a] = size * (0.5 * kXi[a][1] + amp * u(rng));
      z[a] = size * (0.5 * kXi[a][2] + amp * u(rng));
    }
    if (n % 1000 == 0) x[1] = x[0], y[1] = y[0], z[1] = z[0];  // a collapsed edge
    if (n % 1000 == 1) y[3] = NAN;
    const double m = hex8::min_scaled_jacobian(x, y, z);
    std::vector<double> thresholds{0.05, 0.2, 0.5, 0.9, 1e-300};
    if (m > 0 && std::isfinite(m)) {
      thresholds.push_back(m);                  // exactly at the element's value: passes
      thresholds.push_back(std::nextafter(m, 2.0));  // one ulp above: fails
      at_value += 2;
    }
    // The same element in lane 0 of a pair of lanes, the unit cube in lane 1.
    frag::solver::Lanes2 X[8], Y[8], Z[8];
    for (int a = 0; a < 8; ++a) {
      X[a] = frag::solver::Lanes2{x[a], 0.5 * kXi[a][0]};
      Y[a] = frag::solver::Lanes2{y[a], 0.5 * kXi[a][1]};
      Z[a] = frag::solver::Lanes2{z[a], 0.5 * kXi[a][2]};
    }
    for (double t : thresholds) {
      ASSERT_EQ(hex8::min_scaled_jacobian_at_least(x, y, z, t), m >= t)
          << "element " << n << ", min scaled Jacobian " << m << ", threshold " << t;
      // The kinematics' screen (corners_pass_skew_screen) clears only
      // elements at or above the threshold, and in lanes as for one element.
      const double thr2 = t * t * (1.0 + 1e-12);
      const bool cleared = hex8::corners_pass_skew_screen(x, y, z, thr2);
      if (cleared) {
        ASSERT_GE(m, t) << "element " << n << " cleared by the screen below threshold " << t;
      }
      screened += cleared ? 1 : 0;
      const auto lanes = hex8::corners_pass_skew_screen(X, Y, Z, thr2);
      ASSERT_EQ(lanes[0] != 0, cleared) << "element " << n << ", threshold " << t;
      ++checked;
    }
  }
  EXPECT_GT(at_value, 100000);
  EXPECT_GT(checked, 1000000);
  EXPECT_GT(screened, checked / 4);  // the screen clears most elements: it is worth its place
}

TEST(Patch, LinearVelocityGivesExactUniformStrainRate) {
  const auto data = solver_test::load_data("patch.toml");
  double L[3][3], v0[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) L[i][j] = *data.at_path("linear.L")[i][j].value<double>();
    v0[i] = *data.at_path("linear.v0")[i].value<double>();
  }
  const double tol = solver_test::num(data, "linear.relative_tolerance");
  const frag::Mesh m = distorted_box(solver_test::num(data, "linear.distortion"));
  Bare b = bare(m);
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int r = 0; r < 3; ++r) {
      double v = v0[r];
      for (int c = 0; c < 3; ++c) v += L[r][c] * m.x[3 * i + c];
      b.nodes.v[3 * i + r] = v;
    }
  const FailureInfo fi = update_kinematics(b.nodes, b.el, b.st, 0.0);
  ASSERT_FALSE(fi.failed());
  const double scale = 120.0;
  const double dexp[6] = {L[0][0], L[1][1], L[2][2], 0.5 * (L[0][1] + L[1][0]), 0.5 * (L[1][2] + L[2][1]),
                          0.5 * (L[2][0] + L[0][2])};
  const double wexp[3] = {0.5 * (L[0][1] - L[1][0]), 0.5 * (L[1][2] - L[2][1]), 0.5 * (L[2][0] - L[0][2])};
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(b.st.d[6 * e + k], dexp[k], tol * scale) << "element " << e;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.el.w[3 * e + k], wexp[k], tol * scale) << "element " << e;
  }
  // The hourglass shape vectors are orthogonal to a linear field: no hourglass work.
  Params prm;
  prm.hourglass = 0.1;
  for (std::size_t e = 0; e < m.num_elements(); ++e) b.st.c[e] = 5000;
  compute_element_forces(prm, b.nodes, b.el, b.st, b.st, 0.0);
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    const double rho = 7890, c = 5000, h = 1e-3;
    const double ref = prm.hourglass * rho * c * h * h * (scale * h) * (scale * h);  // an hourglass power scale
    EXPECT_LT(std::fabs(b.el.hg_power[e]), 1e-9 * ref) << "element " << e;
  }
}

TEST(Patch, UniformStressGivesNoForceOnInteriorNodes) {
  const auto data = solver_test::load_data("patch.toml");
  double sig[6];
  for (int k = 0; k < 6; ++k) sig[k] = *data.at_path("stress.sigma")[k].value<double>();
  const double tol = solver_test::num(data, "stress.relative_tolerance");
  const frag::Mesh m = distorted_box(0.2, 11);
  frag::solver::SolverSetup su = solver_test::setup_for(m, Params{});
  su.params.hourglass = 0;
  Simulation sim(m, su);
  Bare b = bare(m);
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    const double p = -(sig[0] + sig[1] + sig[2]) / 3;
    b.st.p[e] = p;
    for (int k = 0; k < 3; ++k) b.st.s[6 * e + k] = sig[k] + p;
    for (int k = 3; k < 6; ++k) b.st.s[6 * e + k] = sig[k];
  }
  compute_gradients(b.nodes, b.el);
  compute_element_forces(su.params, b.nodes, b.el, b.st, b.st, 0.0);
  b.nodes.elem_offset = sim.nodes().elem_offset;
  b.nodes.elem_corner = sim.nodes().elem_corner;
  b.nodes.mass = sim.nodes().mass;
  assemble_nodal_forces(b.nodes, b.el);
  const double fscale = 2e8 * 1e-6;  // sigma x face area
  int interior = 0;
  for (int k = 1; k < 3; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 3; ++i) {
        const std::size_t n = static_cast<std::size_t>((k * 4 + j) * 4 + i);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.nodes.f[3 * n + c], 0.0, tol * fscale) << "node " << n;
        ++interior;
      }
  EXPECT_EQ(interior, 8);
}

TEST(Patch, RigidRotationProducesNoStress) {
  const auto data = solver_test::load_data("patch.toml");
  double ax[3];
  for (int k = 0; k < 3; ++k) ax[k] = *data.at_path("rotation.axis")[k].value<double>();
  const double an = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
  for (double& a : ax) a /= an;
  const double dth = solver_test::num(data, "rotation.angle_step");
  const int steps = static_cast<int>(solver_test::num(data, "rotation.steps"));
  const double dt = solver_test::num(data, "rotation.dt");
  const double max_stress = solver_test::num(data, "rotation.max_stress");

  const frag::Mesh m = distorted_box(0.2, 5);
  Params prm;
  frag::solver::SolverSetup su = solver_test::setup_for(m, prm);
  Simulation sim(m, su);  // for the material groups' inputs
  Bare b = bare(m);
  b.el.vol0 = sim.elements().vol0;
  b.el.release.assign(m.num_elements(), 0.0);
  b.el.qwork.assign(m.num_elements(), 0.0);
  b.st = sim.state();
  ElementState next = b.st;
  MaterialGroups g;
  g.elems.resize(1);
  for (std::size_t e = 0; e < m.num_elements(); ++e) g.elems[0].push_back(static_cast<std::int32_t>(e));
  // Rodrigues rotation of the initial positions by angle th about ax.
  auto rotate = [&](double th, std::vector<double>& out) {
    const double c = std::cos(th), s = std::sin(th);
    for (std::size_t i = 0; i < m.num_nodes(); ++i) {
      const double* p = &m.x[3 * i];
      const double kd = ax[0] * p[0] + ax[1] * p[1] + ax[2] * p[2];
      const double kx[3] = {ax[1] * p[2] - ax[2] * p[1], ax[2] * p[0] - ax[0] * p[2], ax[0] * p[1] - ax[1] * p[0]};
      for (int r = 0; r < 3; ++r) out[3 * i + r] = p[r] * c + kx[r] * s + ax[r] * kd * (1 - c);
    }
  };
  std::vector<double> x0(m.x.size()), x1(m.x.size());
  double maxd = 0;
  for (int n = 0; n < steps; ++n) {
    rotate(n * dth, x0);
    rotate((n + 1) * dth, x1);
    for (std::size_t k = 0; k < x1.size(); ++k) {
      b.nodes.x[k] = x1[k];
      b.nodes.v[k] = (x1[k] - x0[k]) / dt;
    }
    ASSERT_FALSE(update_kinematics(b.nodes, b.el, next, dt).failed());
    for (double d : next.d) maxd = std::max(maxd, std::fabs(d));
    ASSERT_FALSE(update_materials(prm, su.models, g, b.el, b.st, next, (n + 1) * dt, dt).failed());
    std::swap(b.st, next);
  }
  const double omega = dth / dt;
  EXPECT_LT(maxd, 1e-10 * omega);
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    EXPECT_LT(std::fabs(b.st.p[e]), max_stress) << "element " << e;
    for (int k = 0; k < 6; ++k) EXPECT_LT(std::fabs(b.st.s[6 * e + k]), max_stress) << "element " << e;
  }
}
