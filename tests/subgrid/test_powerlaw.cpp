// The power-law fit (Clauset, Shalizi & Newman 2009), the truncated law, its
// bounds and the sampler.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.h"
#include "subgrid/powerlaw.h"

using namespace frag::subgrid;
using sgtest::Rng;

TEST(PowerLawFit, RecoversAlphaWithinThreeStandardErrorsAboveKnownBound) {
  unsigned long seed = 11;
  for (double alpha : {1.5, 1.8, 2.2, 3.0})
    for (std::size_t n : {100u, 1000u, 10000u}) {
      Rng g(seed++);
      const auto x = sgtest::power_law_sample(g, alpha, 1e-3, n);
      const PowerLawFit f = fit_power_law_above(x, 1e-3);
      EXPECT_EQ(f.n_tail, n);
      EXPECT_NEAR(f.alpha_se, (f.alpha - 1) / std::sqrt(double(n)), 1e-15);
      EXPECT_LT(std::abs(f.alpha - alpha), 3 * f.alpha_se) << "alpha " << alpha << " n " << n << " fit " << f.alpha;
      EXPECT_DOUBLE_EQ(f.b, f.alpha - 1);
    }
}

TEST(PowerLawFit, RecoversAlphaWithKolmogorovSmirnovBound) {
  unsigned long seed = 101;
  for (double alpha : {1.6, 2.0, 2.5})
    for (std::size_t n : {300u, 3000u}) {
      Rng g(seed++);
      const auto x = sgtest::power_law_sample(g, alpha, 2.0, n);
      const PowerLawFit f = fit_power_law(x, 10);
      ASSERT_GT(f.n_tail, 0u);
      EXPECT_GE(f.m_lo, 2.0);
      EXPECT_LT(std::abs(f.alpha - alpha), 3 * f.alpha_se) << "alpha " << alpha << " n " << n << " fit " << f.alpha;
      EXPECT_EQ(f.n_total, n);
      // The fit's KS distance is small for a true power law (well inside the 1% critical value).
      EXPECT_LT(f.ks_distance, 1.63 / std::sqrt(double(f.n_tail)));
    }
}

TEST(PowerLawFit, FindsTheLowerBoundOfASampleThatIsAPowerLawOnlyAboveIt) {
  // Below m_lo = 1: a uniform body on [0.05, 1) (2000 values); above: a power
  // law with alpha = 2.5 (3000 values). The KS choice must find m_lo near 1.
  unsigned long seed = 7;
  for (double alpha : {2.0, 2.5, 3.0}) {
    Rng g(seed++);
    std::vector<double> x = sgtest::power_law_sample(g, alpha, 1.0, 3000);
    for (int i = 0; i < 2000; ++i) x.push_back(0.05 + 0.95 * g.uniform());
    const PowerLawFit f = fit_power_law(x, 10);
    EXPECT_GE(f.m_lo, 0.9) << alpha;
    EXPECT_LE(f.m_lo, 1.3) << alpha;
    EXPECT_LT(std::abs(f.alpha - alpha), 3 * f.alpha_se) << "alpha " << alpha << " fit " << f.alpha;
    EXPECT_EQ(f.n_total, 5000u);
    // Fitting everything instead gives a clearly wrong exponent.
    const PowerLawFit all = fit_power_law_above(x, 0.05);
    EXPECT_GT(std::abs(all.alpha - alpha), 5 * all.alpha_se);
  }
}

TEST(PowerLawFit, LargeSampleUsesTheCoarseThenFineSearchAndStillFindsTheBound) {
  // 12,000 values (over 1000 candidate bounds): the coarse grid and refinement.
  Rng g(77);
  std::vector<double> x = sgtest::power_law_sample(g, 2.2, 1.0, 8000);
  for (int i = 0; i < 4000; ++i) x.push_back(0.05 + 0.95 * g.uniform());
  const PowerLawFit f = fit_power_law(x, 10);
  // The same bound as the exhaustive scan of all ~12,000 candidates.
  const PowerLawFit full = fit_power_law(x, 10, 1'000'000);
  EXPECT_EQ(f.m_lo, full.m_lo);
  EXPECT_EQ(f.alpha, full.alpha);
  // Near the true bound (KS picks within the range where the law holds) and alpha within 3 se.
  EXPECT_GE(f.m_lo, 0.95);
  EXPECT_LE(f.m_lo, 1.5);
  EXPECT_LT(std::abs(f.alpha - 2.2), 3 * f.alpha_se) << f.alpha;
}

TEST(PowerLawFit, TooFewValuesAndJunkAreReported) {
  std::vector<double> x = {1.0, 2.0, 3.0};
  PowerLawFit f = fit_power_law(x, 10);
  EXPECT_EQ(f.n_tail, 0u);
  EXPECT_TRUE(std::isnan(f.alpha));
  std::vector<double> y(20, 5.0);  // all equal: no exponent
  f = fit_power_law(y, 10);
  EXPECT_EQ(f.n_tail, 0u);
  EXPECT_TRUE(std::isnan(f.alpha));
  std::vector<double> z = {NAN, -1.0, 0.0, INFINITY};
  f = fit_power_law(z, 2);
  EXPECT_EQ(f.n_total, 0u);
  EXPECT_TRUE(std::isnan(f.alpha));
}

TEST(TruncatedPowerLaw, QuantileInvertsCdfAndRespectsBounds) {
  for (double alpha : {1.2, 2.0, 3.5}) {
    TruncatedPowerLaw law{alpha, 1e-6, 1e-3};
    for (double u : {0.0, 1e-9, 0.1, 0.5, 0.9, 0.999999, 1.0 - 1e-16}) {
      const double m = law.quantile(u);
      EXPECT_GE(m, law.m_min);
      EXPECT_LE(m, law.m_max);
      EXPECT_NEAR(law.cdf(m), u, 1e-12);
    }
    EXPECT_EQ(law.quantile(0.0), law.m_min);
    EXPECT_EQ(law.cdf(law.m_max), 1.0);
  }
}

TEST(TruncatedPowerLaw, MedianLowerBoundPutsTheMedianAtTheGradyMass) {
  for (double alpha : {1.1, 1.5, 2.0, 2.7, 6.0})
    for (double ratio : {1e-8, 1e-3, 0.1, 0.5, 0.99}) {
      const double m_max = 2e-3, m0 = ratio * m_max;
      const double m_min = median_lower_bound(alpha, m0, m_max);
      ASSERT_TRUE(std::isfinite(m_min));
      EXPECT_LT(m_min, m0);
      EXPECT_GT(m_min, m0 * std::pow(2.0, -1.0 / (alpha - 1)) * (1 - 1e-15));
      TruncatedPowerLaw law{alpha, m_min, m_max};
      EXPECT_NEAR(law.cdf(m0), 0.5, 1e-12) << alpha << " " << ratio;
      EXPECT_NEAR(std::log(law.quantile(0.5)), std::log(m0), 1e-11);
    }
  EXPECT_TRUE(std::isnan(median_lower_bound(2.0, 1.0, 1.0)));  // m0 not below m_max
  EXPECT_TRUE(std::isnan(median_lower_bound(1.0, 0.1, 1.0)));  // alpha <= 1 refused
  EXPECT_TRUE(std::isnan(median_lower_bound(2.0, 0.0, 1.0)));
}

TEST(TruncatedPowerLaw, SamplerPassesKolmogorovSmirnovAtOnePercent) {
  // 400 laws with various exponents and ranges, 500 draws each; at the 1% level
  // about 4 rejections are expected (binomial sd 2): allow at most 12.
  Rng g(2024);
  int rejected = 0;
  const int parents = 400;
  for (int p = 0; p < parents; ++p) {
    const double alpha = 1.3 + 2.0 * g.uniform();
    const double m_max = 1e-4 * (1 + g.uniform());
    const double m0 = m_max * std::pow(10.0, -1 - 3 * g.uniform());
    TruncatedPowerLaw law{alpha, median_lower_bound(alpha, m0, m_max), m_max};
    std::vector<double> u(500), m(500);
    for (auto& v : u) v = g.uniform();
    sample_truncated(law, u, m);
    for (double v : m) ASSERT_TRUE(v >= law.m_min && v <= law.m_max);
    const double d = sgtest::ks_statistic(m, [&](double x) { return law.cdf(x); });
    if (sgtest::ks_pvalue(d, m.size()) < 0.01) ++rejected;
  }
  EXPECT_LE(rejected, 12);
  std::printf("[ks] sampler rejected %d of %d\n", rejected, parents);
}
