// Weibull variability and element-to-particle conversion.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <toml++/toml.h>

#include "solver/conversion.h"
#include "solver/weibull.h"

using namespace frag::fracture;

namespace {
double ref(const char* k) {
  static toml::table t = toml::parse_file(std::string(FRACTURE_DATA_DIR) + "/reference.toml");
  return t[k].value<double>().value();
}
std::vector<double> draw(const WeibullParams& p, std::uint64_t seed, std::size_t n, double volume = 8e-9) {
  std::vector<std::int64_t> id(n);
  std::iota(id.begin(), id.end(), 0);
  std::vector<double> v(n, volume), f(n);
  weibull_factors(p, seed, id, v, static_cast<std::int64_t>(n), f);
  return f;
}
}  // namespace

TEST(Weibull, DefaultMeanIsNearOne) {
  EXPECT_NEAR(weibull_mean(WeibullParams{}), ref("default_mean"), 1e-9);
}

TEST(Weibull, SampleMeanAndVarianceMatchTheAnalyticValues) {
  for (double k : {1.5, 4.0, 10.0}) {
    WeibullParams p;
    p.shape = k;
    const std::size_t n = 200000;
    auto f = draw(p, 12345, n);
    double mean = std::accumulate(f.begin(), f.end(), 0.0) / n, var = 0;
    for (double x : f) var += (x - mean) * (x - mean);
    var /= n - 1;
    double sd = std::sqrt(weibull_variance(p));
    EXPECT_NEAR(mean, weibull_mean(p), 4 * sd / std::sqrt(n)) << "shape " << k;
    // The variance of the sample variance is about (mu4 - sigma^4)/n; 5% is many of its standard errors here.
    EXPECT_NEAR(var / weibull_variance(p), 1.0, 0.05) << "shape " << k;
    EXPECT_GE(*std::min_element(f.begin(), f.end()), p.cutoff);
  }
}

TEST(Weibull, KolmogorovSmirnovAgainstTheDistribution) {
  WeibullParams p;
  const std::size_t n = 50000;
  auto f = draw(p, 777, n);
  std::sort(f.begin(), f.end());
  double d = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double F = weibull_cdf(p, f[i]);
    d = std::max({d, F - double(i) / n, double(i + 1) / n - F});
  }
  EXPECT_LT(std::sqrt(double(n)) * d, ref("ks_critical_1pct"));
}

TEST(Weibull, SameSeedSameFieldWhateverTheOrderOtherSeedOtherField) {
  WeibullParams p;
  const std::size_t n = 10000;
  auto a = draw(p, 42, n), b = draw(p, 42, n), c = draw(p, 43, n);
  EXPECT_EQ(a, b);
  std::size_t same = 0;
  for (std::size_t i = 0; i < n; ++i) same += a[i] == c[i] ? 1 : 0;
  EXPECT_LT(same, 5u);
  // The elements in another order (as another decomposition would hold them) get the same factors.
  std::vector<std::int64_t> id(n);
  std::iota(id.begin(), id.end(), 0);
  std::shuffle(id.begin(), id.end(), std::mt19937_64(1));
  std::vector<double> v(n, 8e-9), f(n);
  weibull_factors(p, 42, id, v, static_cast<std::int64_t>(n), f);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(f[i], a[static_cast<std::size_t>(id[i])]);
}

TEST(Weibull, VolumeScalingIsTheWeakestLinkSizeEffect) {
  WeibullParams p;
  p.volume_scaling = true;
  // One element of volume V survives a factor f as often as n elements of V/n all do.
  const double V = 8e-9;
  for (int n : {2, 8, 27})
    for (double f : {0.7, 0.9, 1.1, 1.3}) {
      double one = 1 - weibull_cdf(p, f, V), many = std::pow(1 - weibull_cdf(p, f, V / n), n);
      EXPECT_NEAR(one, many, 1e-12) << n << " " << f;
    }
  // Smaller elements are stronger on average: the scale grows as (V_ref/V)^(1/k).
  auto small = draw(p, 5, 100000, V / 8), big = draw(p, 5, 100000, V);
  double ms = std::accumulate(small.begin(), small.end(), 0.0) / small.size() - p.cutoff;
  double mb = std::accumulate(big.begin(), big.end(), 0.0) / big.size() - p.cutoff;
  EXPECT_NEAR(ms / mb, std::pow(8.0, 1 / p.shape), 0.01);
}

namespace {
// A structured block of nx x ny x nz hexahedra with random nodal velocities.
struct Block {
  int nx, ny, nz;
  std::vector<double> x, v, m;
  std::vector<std::int64_t> conn;
  std::vector<double> elem_mass, elem_ie;
  Block(int a, int b, int c, unsigned seed) : nx(a), ny(b), nz(c) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
          x.insert(x.end(), {1e-3 * i, 1e-3 * j, 1e-3 * k});
          v.insert(v.end(), {300 * U(g) + 1000, 300 * U(g), 300 * U(g)});
        }
    m.assign(x.size() / 3, 0.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          std::int64_t c[8] = {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                               id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
          conn.insert(conn.end(), c, c + 8);
          double me = 7.89e-6 * (1 + 0.3 * U(g));  // distorted densities: shares differ per element
          elem_mass.push_back(me);
          elem_ie.push_back(50 * (1 + U(g)));
          for (auto n : c) m[static_cast<std::size_t>(n)] += me / 8;
        }
  }
  std::size_t ne() const { return elem_mass.size(); }
};

struct Totals {
  double mass = 0, p[3] = {0, 0, 0}, energy = 0, pscale = 0;
};
Totals totals(const Block& b, const std::vector<std::uint8_t>& active, const std::vector<ConvertedParticle>& parts) {
  Totals t;
  for (std::size_t n = 0; n < b.m.size(); ++n) {
    double v2 = 0;
    for (int k = 0; k < 3; ++k) {
      t.p[k] += b.m[n] * b.v[3 * n + k];
      v2 += b.v[3 * n + k] * b.v[3 * n + k];
    }
    t.mass += b.m[n];
    t.energy += 0.5 * b.m[n] * v2;
    t.pscale += b.m[n] * std::sqrt(v2);
  }
  for (std::size_t e = 0; e < b.ne(); ++e)
    if (active[e]) t.energy += b.elem_ie[e];
  for (auto& q : parts) {
    double v2 = 0;
    for (int k = 0; k < 3; ++k) {
      t.p[k] += q.mass * q.velocity[k];
      v2 += q.velocity[k] * q.velocity[k];
    }
    t.mass += q.mass;
    t.energy += 0.5 * q.mass * v2 + q.internal_energy;
    t.pscale += q.mass * std::sqrt(v2);
  }
  return t;
}

std::vector<ConvertedParticle> convert(Block& b, std::vector<std::uint8_t>& active, const std::vector<std::size_t>& which) {
  auto count = active_elements_per_node(b.m.size(), 8, b.conn, active);
  NodeView nv{b.m, b.x, b.v, count};
  std::vector<ConvertedParticle> out;
  for (auto e : which) {
    std::vector<double> share(8, b.elem_mass[e] / 8);
    out.push_back(convert_element(static_cast<std::int64_t>(e), std::span(&b.conn[8 * e], 8), share, b.elem_ie[e], nv));
    active[e] = 0;
  }
  return out;
}

void expect_conserved(const Totals& a, const Totals& b) {
  EXPECT_NEAR(b.mass / a.mass, 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR((b.p[k] - a.p[k]) / a.pscale, 0.0, 1e-12) << "momentum " << k;
  EXPECT_NEAR(b.energy / a.energy, 1.0, 1e-12);
}
}  // namespace

TEST(Conversion, OneElementConservesMassMomentumEnergy) {
  Block b(3, 3, 3, 1);
  std::vector<std::uint8_t> active(b.ne(), 1);
  Totals before = totals(b, active, {});
  auto parts = convert(b, active, {13});  // the middle element
  Totals after = totals(b, active, parts);
  expect_conserved(before, after);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_DOUBLE_EQ(parts[0].mass, b.elem_mass[13]);
  EXPECT_GT(parts[0].relative_kinetic_energy, 0);
  EXPECT_NEAR(parts[0].internal_energy, b.elem_ie[13] + parts[0].relative_kinetic_energy, 1e-12);
}

TEST(Conversion, ManyElementsAtOnceOnOneAndTwoThreads) {
  std::vector<std::vector<double>> results;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Block b(4, 4, 4, 2);
    std::vector<std::uint8_t> active(b.ne(), 1);
    Totals before = totals(b, active, {});
    std::vector<std::size_t> which;
    for (std::size_t e = 0; e < b.ne(); e += 2) which.push_back(e);  // half of them, sharing nodes
    for (std::size_t e = 0; e < 16; ++e) which.push_back(2 * e + 1); // and the whole first layer
    std::sort(which.begin(), which.end());
    which.erase(std::unique(which.begin(), which.end()), which.end());
    auto parts = convert(b, active, which);
    Totals after = totals(b, active, parts);
    expect_conserved(before, after);
    // Nodes whose elements have all converted carry no mass.
    auto count = active_elements_per_node(b.m.size(), 8, b.conn, active);
    for (std::size_t n = 0; n < b.m.size(); ++n)
      if (count[n] == 0) EXPECT_EQ(b.m[n], 0.0) << n;
    std::vector<double> flat(b.m);
    for (auto& q : parts) flat.insert(flat.end(), {q.mass, q.velocity[0], q.internal_energy});
    results.push_back(flat);
  }
  EXPECT_EQ(results[0], results[1]);
}
