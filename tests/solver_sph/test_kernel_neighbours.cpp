// The cubic-spline kernel (normalisation, derivative), the cell-list
// neighbour search against a brute-force search, ghosts of symmetry planes,
// the conversion record, and the thread-count independence of a step.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <gtest/gtest.h>

#include "solver/sph.h"
#include "solver/sph_kernel.h"
#include "util.h"

using namespace frag::sph;

// Integral of W over space is 1 in 1, 2, 3 dimensions (midpoint sums; the
// error of the sum is far below the 1e-4 asked).
TEST(SphKernel, UnitIntegralIn1D2D3D) {
  const double h = 0.37;
  for (int dim = 1; dim <= 3; ++dim) {
    const int m = dim == 3 ? 80 : 400;
    const double d = 4.0 * h / m;
    double sum = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < (dim >= 2 ? m : 1); ++j)
        for (int k = 0; k < (dim >= 3 ? m : 1); ++k) {
          const double x = -2 * h + (i + 0.5) * d;
          const double y = dim >= 2 ? -2 * h + (j + 0.5) * d : 0.0;
          const double z = dim >= 3 ? -2 * h + (k + 0.5) * d : 0.0;
          sum += kernel_w(std::sqrt(x * x + y * y + z * z), h, dim) * std::pow(d, dim);
        }
    EXPECT_NEAR(sum, 1.0, 1e-4) << "dim " << dim;
  }
}

// dW/dr is the derivative of W (central differences), zero at r = 0 and beyond 2h.
TEST(SphKernel, DerivativeMatchesFiniteDifference) {
  const double h = 0.5;
  for (int dim = 1; dim <= 3; ++dim) {
    for (double q = 0.05; q < 2.0; q += 0.1) {
      const double r = q * h, eps = 1e-6;
      const double fd = (kernel_w(r + eps, h, dim) - kernel_w(r - eps, h, dim)) / (2 * eps);
      EXPECT_NEAR(kernel_dwdr(r, h, dim), fd, 1e-6 * std::abs(kernel_w(0, h, dim)) / h) << dim << " " << q;
    }
    EXPECT_EQ(kernel_dwdr(0.0, h, dim), 0.0);
    EXPECT_EQ(kernel_w(2.0 * h, h, dim), 0.0);
    EXPECT_EQ(kernel_dwdr(2.0 * h, h, dim), 0.0);
  }
}

// Cell lists find exactly the pairs r < 2 hbar of a brute-force search, the
// lists are symmetric, and their order is deterministic (increasing index
// within a cell, cells in a fixed order).
// Run for a compact set (dense cell table) and a sparse one (half the
// particles moved far away: sorted cells and binary searches).
class SphNeighbours : public ::testing::TestWithParam<double> {};
INSTANTIATE_TEST_SUITE_P(CompactAndSparse, SphNeighbours, ::testing::Values(0.0, 1000.0));

TEST_P(SphNeighbours, SameAsBruteForceAndSymmetric) {
  const double shift = GetParam();
  Params prm;
  prm.dim = 3;
  prm.materials.push_back(sphtest::ideal_gas(1.4));
  Particles p;
  unsigned s = 12345;
  auto rnd = [&] {
    s = s * 1103515245u + 12345u;
    return ((s >> 8) & 0xffff) / 65536.0;
  };
  for (int i = 0; i < 600; ++i) {
    NewParticle q;
    for (int c = 0; c < 3; ++c) q.position[c] = rnd();
    if (i % 2) q.position[0] += shift;
    q.mass = 1;
    q.density = 1;
    q.h = 0.04 + 0.04 * rnd();
    append(p, q);
  }
  NeighbourList nl;
  find_neighbours(prm, p, nl);
  std::set<std::pair<int, int>> found;
  for (std::size_t i = 0; i < p.n; ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) found.insert({static_cast<int>(i), nl.index[k]});
  std::size_t brute = 0;
  for (std::size_t i = 0; i < p.n; ++i)
    for (std::size_t j = 0; j < p.n; ++j) {
      if (i == j) continue;
      double r2 = 0;
      for (int c = 0; c < 3; ++c) r2 += std::pow(p.position[3 * i + c] - p.position[3 * j + c], 2);
      const double hb = 0.5 * (p.h[i] + p.h[j]);
      if (r2 < 4 * hb * hb) {
        ++brute;
        EXPECT_TRUE(found.count({static_cast<int>(i), static_cast<int>(j)})) << i << " " << j;
        EXPECT_TRUE(found.count({static_cast<int>(j), static_cast<int>(i)}));
      }
    }
  EXPECT_EQ(brute, nl.pairs());
  EXPECT_GT(brute, 250u);
}

// A ghost is the mirror image of its source: position and normal velocity
// reflected, the stress reflected (s' = P s P), the scalars copied.
TEST(SphGhosts, MirrorImagesAcrossAPlane) {
  Params prm;
  prm.materials.push_back(sphtest::ideal_gas(1.4));
  prm.planes.push_back({{0, 0, 0}, {0, 1, 0}});
  Particles p;
  NewParticle q;
  q.position[0] = 0.1;
  q.position[1] = 0.05;
  q.velocity[0] = 1;
  q.velocity[1] = -2;
  q.velocity[2] = 3;
  q.mass = 1;
  q.density = 1;
  q.h = 0.1;
  const double s[6] = {1, 2, -3, 4, 5, 6};
  std::copy(s, s + 6, q.stress_dev);
  append(p, q);
  q.position[1] = 0.5;  // too far from the plane for a ghost
  append(p, q);
  make_ghosts(prm, p);
  ASSERT_EQ(p.n_ghost, 1u);
  const std::size_t g = p.n;
  EXPECT_DOUBLE_EQ(p.position[3 * g + 1], -0.05);
  EXPECT_DOUBLE_EQ(p.velocity[3 * g + 1], 2.0);
  EXPECT_DOUBLE_EQ(p.velocity[3 * g + 0], 1.0);
  // reflection in y flips the xy and yz shear components only
  const double want[6] = {1, 2, -3, -4, -5, 6};
  for (int c = 0; c < 6; ++c) EXPECT_DOUBLE_EQ(p.stress_dev[6 * g + c], want[c]) << c;
  EXPECT_EQ(p.ghost_source[0], 0);
}

// The particle made from a conversion keeps the mass, momentum and energy the
// conversion gave it (exactly), and the element's stress, history and record.
TEST(SphParticles, FromConversionKeepsEverything) {
  frag::fracture::ConvertedParticle c;
  c.source_element = 77;
  c.mass = 0.0625;
  c.position[0] = 1;
  c.velocity[0] = 310.5;
  c.velocity[2] = -12.25;
  c.internal_energy = 41.5;
  c.relative_kinetic_energy = 3.5;
  frag::mat::PointHistory eh;
  eh.resize(3, 294);
  eh.eps_p[1] = 0.4;
  eh.damage[1] = 1.01;
  eh.fracture_factor[1] = 0.93;
  const double s[6] = {1e8, -5e7, -5e7, 1e7, 0, 0};
  const double d[6] = {1e4, -5e3, -5e3, 0, 0, 2e3};
  Particles p;
  const std::size_t i = append(p, from_conversion(c, 0, 7890.0, s, eh, 1, 12e-6, d, 3, 1.3));
  EXPECT_EQ(p.mass[i], c.mass);
  EXPECT_EQ(p.mass[i] * p.velocity[3 * i], c.mass * c.velocity[0]);
  EXPECT_EQ(p.mass[i] * p.internal_energy[i], c.internal_energy);
  EXPECT_DOUBLE_EQ(p.h[i], 1.3 * std::cbrt(c.mass / 7890.0));
  EXPECT_EQ(p.history.eps_p[i], 0.4);
  EXPECT_EQ(p.history.damage[i], 1.01);
  EXPECT_EQ(p.history.fracture_factor[i], 0.93);
  EXPECT_EQ(p.conversion_time[i], 12e-6);
  EXPECT_EQ(p.conversion_strain_rate[6 * i + 5], 2e3);
  EXPECT_EQ(p.stress_dev[6 * i], 1e8);
  EXPECT_EQ(p.source_element[i], 77);
  EXPECT_EQ(p.criterion[i], 3);
  EXPECT_EQ(p.relative_kinetic_energy[i], 3.5);
}

// 1 and 2 threads give the same bits (gather sums in a fixed neighbour order).
TEST(SphStep, SameBitsOnOneAndTwoThreads) {
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    Params prm;
    prm.materials.push_back(sphtest::library_laws("armco_iron", true, true));
    prm.planes.push_back({{0, 0, 0}, {0, 1, 0}});
    Particles p;
    const double dx = 0.5e-3;
    sphtest::add_block(p, {-8 * dx, 0, 0}, {8, 4, 4}, dx, 7890, {300, 0, 0});
    sphtest::add_block(p, {0, 0, 0}, {8, 4, 4}, dx, 7890, {0, 0, 0});
    Work w;
    double dt = initialise(prm, p, w);
    for (int s = 0; s < 40; ++s) dt = step(prm, p, w, dt);
    return p;
  };
  const Particles a = run(1), b = run(2);
  omp_set_num_threads(2);
  ASSERT_EQ(a.n, b.n);
  EXPECT_EQ(0, std::memcmp(a.position.data(), b.position.data(), 3 * a.n * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.velocity.data(), b.velocity.data(), 3 * a.n * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.stress_dev.data(), b.stress_dev.data(), 6 * a.n * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.internal_energy.data(), b.internal_energy.data(), a.n * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(a.history.eps_p.data(), b.history.eps_p.data(), a.n * sizeof(double)));
}

// Failed particles (damage >= 1) carry no tension: a block of failed iron set
// expanding (v = rate x) feels no force at all, its velocities stay exactly
// as they were; the same block intact is slowed by its tension.
TEST(SphFailure, FailedParticlesCarryNoTension) {
  auto expand = [](bool failed) {
    Params prm;
    prm.materials.push_back(sphtest::library_laws("armco_iron", true, false));
    Particles p;
    const double dx = 0.5e-3;
    sphtest::add_block(p, {-4 * dx, -4 * dx, -4 * dx}, {8, 8, 8}, dx, 7890, {0, 0, 0});
    for (std::size_t i = 0; i < p.n; ++i) {
      for (int c = 0; c < 3; ++c) p.velocity[3 * i + c] = 1e4 * p.position[3 * i + c];
      if (failed) p.history.damage[i] = 1.0;
      p.stress_dev[6 * i] = 1e8;  // a stress at conversion, which the failed particle drops
    }
    const Totals t0 = totals(p);
    Work w;
    double dt = initialise(prm, p, w);
    for (int s = 0; s < 30; ++s) dt = step(prm, p, w, dt);
    return std::pair{t0.kinetic, totals(p).kinetic};
  };
  const auto [k0f, k1f] = expand(true);
  const auto [k0i, k1i] = expand(false);
  std::printf("kinetic energy: failed %.6g -> %.6g J, intact %.6g -> %.6g J\n", k0f, k1f, k0i, k1i);
  EXPECT_EQ(k1f, k0f);
  EXPECT_LT(k1i, 0.99 * k0i);
}
