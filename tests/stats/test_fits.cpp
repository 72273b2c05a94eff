// Fits on drawn samples, KS distances, the pile-up measure, spray and mass balance.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "csv_table.h"
#include "frag/error.h"
#include "stats/fits.h"
#include "stats/report.h"
#include "stats/spray.h"

using namespace frag::stats;

namespace {
struct Rng {
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> r{gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free};
  explicit Rng(unsigned long seed) { gsl_rng_set(r.get(), seed); }
  double uniform_pos() { return gsl_rng_uniform_pos(r.get()); }  // (0, 1)
};

// Mott sample: if U is uniform on (0,1), m = mu (ln 1/U)^2 has N(>m) ~ exp(-sqrt(m/mu)).
std::vector<double> mott_sample(Rng& g, double mu, std::size_t n) {
  std::vector<double> m(n);
  for (auto& x : m) {
    const double l = std::log(1 / g.uniform_pos());
    x = mu * l * l;
  }
  return m;
}

// Power-law sample above m_lo: m = m_lo U^(-1/(alpha-1)).
std::vector<double> power_law_sample(Rng& g, double m_lo, double alpha, std::size_t n) {
  std::vector<double> m(n);
  for (auto& x : m) x = m_lo * std::pow(g.uniform_pos(), -1 / (alpha - 1));
  return m;
}

Population above(const std::vector<double>& m, double lo) {
  Population p;
  for (double x : m)
    if (x >= lo) p.add(x, 1);
  return p;
}

constexpr double mu_test = 3e-3;  // 3 g: the Mott-Linfoot estimate for the paper's cylinder [kg]
}  // namespace

TEST(Mott, FittedMuWithinThreeStandardErrors) {
  for (unsigned long seed : {1ul, 2ul, 3ul, 4ul, 5ul}) {
    Rng g(seed);
    const Population p = unit_population(mott_sample(g, mu_test, 2000));
    const MottFit f = fit_mott(p, 0.0);
    ASSERT_TRUE(f.ok) << f.note;
    EXPECT_NEAR(f.mu, mu_test, 3 * f.mu_se) << "seed " << seed;
    EXPECT_NEAR(f.mu_se / f.mu, 2 / std::sqrt(2000.0), 1e-12);
    EXPECT_DOUBLE_EQ(f.n0, 2000.0);  // untruncated: N0 is the sample size
  }
}

TEST(Mott, TruncatedBelowFitsTheSameMu) {
  // Truncation at 1 grain (the experiments' recovery limit) and at mu itself
  // (two thirds of the pieces dropped): the truncated likelihood still finds mu.
  for (double lo : {from_grains(1.0), mu_test}) {
    for (unsigned long seed : {11ul, 12ul, 13ul}) {
      Rng g(seed);
      const auto m = mott_sample(g, mu_test, 3000);
      const Population p = above(m, lo);
      const MottFit f = fit_mott(p, lo);
      ASSERT_TRUE(f.ok) << f.note;
      EXPECT_NEAR(f.mu, mu_test, 3 * f.mu_se) << "lower " << lo << " seed " << seed;
      // N0 extrapolates the truncated sample to the whole: about 3000 pieces
      EXPECT_NEAR(f.n0, 3000, 3 * std::sqrt(3000.0) + 3000 * 3 * f.mu_se / f.mu);
      // the untruncated fit of the truncated sample is biased (it ignores the cut)
      if (lo == mu_test) {
        EXPECT_GT(fit_mott(p, 0.0).mu, f.mu + 3 * f.mu_se);
      }
    }
  }
}

TEST(Mott, StandardErrorMatchesTheSpreadOverRepeatedSamples) {
  // 400 samples of 200 pieces truncated at mu/4: the spread of the fitted mu
  // agrees with the reported standard error (observed information) to 15%.
  Rng g(99);
  const int reps = 400;
  double s = 0, s2 = 0, se = 0;
  for (int r = 0; r < reps; ++r) {
    const Population p = above(mott_sample(g, mu_test, 260), mu_test / 4);
    const MottFit f = fit_mott(p, mu_test / 4);
    s += f.mu;
    s2 += f.mu * f.mu;
    se += f.mu_se;
  }
  const double mean = s / reps, sd = std::sqrt(s2 / reps - mean * mean);
  EXPECT_NEAR(sd / (se / reps), 1.0, 0.15);
  EXPECT_NEAR(mean, mu_test, 3 * sd / std::sqrt(reps) + 0.02 * mu_test);  // ML bias is O(1/n)
}

TEST(Mott, FitIsTheMaximumOfTheTruncatedLikelihood) {
  Rng g(7);
  const double lo = mu_test / 2;
  const Population p = above(mott_sample(g, mu_test, 1000), lo);
  const MottFit f = fit_mott(p, lo);
  for (double x : {0.9, 0.99, 1.01, 1.1}) EXPECT_LT(mott_log_likelihood(p, lo, f.mu * x), f.log_likelihood);
}

TEST(Mott, WeightedCopiesGiveTheSameFitAndError) {
  // A sector's pieces counted 4 times: same mu, same standard error (n_eff is
  // the number simulated), N0 four times as large.
  Rng g(5);
  const auto m = mott_sample(g, mu_test, 500);
  Population p1 = unit_population(m), p4;
  for (double x : m) p4.add(x, 4);
  const MottFit a = fit_mott(p1, 0), b = fit_mott(p4, 0);
  EXPECT_NEAR(b.mu, a.mu, 1e-12 * a.mu);
  EXPECT_NEAR(b.mu_se, a.mu_se, 1e-12 * a.mu);
  EXPECT_NEAR(b.n0, 4 * a.n0, 1e-9);
  EXPECT_NEAR(b.n_eff, 500, 1e-9);
}

TEST(Mott, CurveHasTheDistributionsKnownProperties) {
  const auto t = CsvTable::load(data_path("mott_facts.csv"));
  MottFit f;
  f.mu = mu_test;
  f.n0 = 1;
  // median by number: N(>m) = 1/2
  EXPECT_NEAR(mott_n_above(f, t.col("median_over_mu")[0] * mu_test), 0.5, 1e-4);
  // fraction above the mean 2 mu
  EXPECT_NEAR(mott_n_above(f, t.col("mean_over_mu")[0] * mu_test), t.col("fraction_above_mean")[0], 1e-4);
  // and the sampler has mean 2 mu
  Rng g(3);
  const auto m = mott_sample(g, mu_test, 200000);
  double s = 0;
  for (double x : m) s += x;
  EXPECT_NEAR(s / m.size() / mu_test, t.col("mean_over_mu")[0], 0.02);
}

TEST(Mott, TooFewPiecesIsNotAFit) {
  EXPECT_FALSE(fit_mott(unit_population(std::vector<double>{1e-3}), 0).ok);
  EXPECT_FALSE(fit_mott(unit_population(std::vector<double>{1e-3, 1e-3}), 1e-3).ok);  // all at the bound
  EXPECT_FALSE(fit_mott(Population{}, 0).ok);
}

TEST(PowerLaw, FittedExponentWithinThreeStandardErrors) {
  for (unsigned long seed : {21ul, 22ul, 23ul}) {
    Rng g(seed);
    const double alpha = 1.8, lo = 1e-4;
    const Population p = unit_population(power_law_sample(g, lo, alpha, 3000));
    const PowerLawFit f = fit_power_law(p, lo);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.alpha, alpha, 3 * f.alpha_se);
    EXPECT_DOUBLE_EQ(f.b, f.alpha - 1);
    EXPECT_LT(f.ks, 1.63 / std::sqrt(3000.0));  // KS 1% critical value: the sample is a power law
  }
}

TEST(PowerLaw, ClausetShaliziNewmanFindsTheLowerBound) {
  // A power law above 1 g with a flat density below: the KS choice of m_lo
  // lands near 1 g and the exponent is recovered.
  Rng g(31);
  const double alpha = 2.0, m0 = 1e-3;
  auto m = power_law_sample(g, m0, alpha, 4000);
  for (int i = 0; i < 2000; ++i) m.push_back(m0 * (0.1 + 0.9 * g.uniform_pos()));
  const PowerLawFit f = fit_power_law_csn(unit_population(m), 0, 50);
  ASSERT_TRUE(f.ok);
  EXPECT_GT(f.lower, 0.8 * m0);
  EXPECT_LT(f.lower, 1.5 * m0);
  EXPECT_NEAR(f.alpha, alpha, 3 * f.alpha_se + 0.02);
}

TEST(KolmogorovSmirnov, ExactDistanceOnAHandBuiltPair) {
  // F_a steps by 1/4 at 1, 2, 3, 4; F_b by 1/2 at 2.5, 3.5: the largest gap is 1/2, at 2.
  const Population a = unit_population(std::vector<double>{1, 2, 3, 4});
  const Population b = unit_population(std::vector<double>{2.5, 3.5});
  const KsResult r = ks_distance(a, b, 0);
  EXPECT_DOUBLE_EQ(r.d, 0.5);
  EXPECT_DOUBLE_EQ(r.at_mass, 2);
  EXPECT_DOUBLE_EQ(ks_distance(a, a, 0).d, 0);
  // truncation: above 2.5 both are uniform over two or two-and-a-half steps
  EXPECT_DOUBLE_EQ(ks_distance(a, b, 2.5).d, 0.5);
}

TEST(KolmogorovSmirnov, SameLawPassesADifferentOneFails) {
  Rng g(41);
  const Population a = unit_population(mott_sample(g, mu_test, 1500));
  const Population b = unit_population(mott_sample(g, mu_test, 1500));
  const Population c = unit_population(mott_sample(g, 2 * mu_test, 1500));
  EXPECT_GT(ks_distance(a, b, 0).p_value, 0.01);
  EXPECT_LT(ks_distance(a, c, 0).p_value, 1e-4);
  // Q_KS at the 5% critical value 1.358
  EXPECT_NEAR(kolmogorov_q(1.358), 0.05, 1e-3);
}

TEST(TopRatio, TwiceTheMassIsLnTwo) {
  const std::vector<double> m{5, 4, 3, 2, 1};
  std::vector<double> m2;
  for (double x : m) m2.push_back(2 * x);
  const TopRatio t = top_log_ratio(unit_population(m2), unit_population(m), 3);
  EXPECT_EQ(t.ranks, 3);
  EXPECT_NEAR(t.mean_ln_ratio, std::log(2.0), 1e-14);
  EXPECT_EQ(top_log_ratio(unit_population(m2), unit_population(m), 50).ranks, 5);
}

TEST(PileUp, APowerLawHasNoPileAndAConstructedPileIsMeasured) {
  // Pieces at the quantiles of a power law (alpha 1.8) from m_e/4 up: the
  // count in [m_e/2, 2 m_e] is what the law fitted above 2 m_e predicts.
  const double me = from_grains(1.0), alpha = 1.8, lo = me / 4;
  const int n = 40000;
  Population p;
  for (int i = 0; i < n; ++i) p.add(lo * std::pow(1 - (i + 0.5) / n, -1 / (alpha - 1)), 1);
  const PileUp clean = pile_up(p, me);
  ASSERT_TRUE(clean.ok) << clean.note;
  EXPECT_NEAR(clean.ratio, 1.0, 0.03);
  EXPECT_NEAR(clean.fit.alpha, alpha, 0.01);
  // the law's own count in the window: n ((1/2)^-b - 2^-b) (4)^-b... from m_e/4
  const double b = alpha - 1, window = n * (std::pow(2.0, -b) - std::pow(8.0, -b));
  EXPECT_NEAR(clean.observed, window, 2);
  // pile: as many extra pieces of one element mass as the window held, so the
  // count doubles; the fit above 2 m_e does not see them.
  Population piled = p;
  for (int i = 0; i < static_cast<int>(window); ++i) piled.add(me, 1);
  const PileUp u = pile_up(piled, me);
  EXPECT_NEAR(u.ratio, 2.0, 0.06);
  EXPECT_DOUBLE_EQ(u.fit.alpha, clean.fit.alpha);
  // and a pile spread by a sub-grid split back along the law is gone again:
  // the same extra pieces at the law's quantiles below m_e/2 leave the window alone
  Population spread = p;
  for (int i = 0; i < static_cast<int>(window); ++i) spread.add(me / 3, 1);
  EXPECT_NEAR(pile_up(spread, me).ratio, clean.ratio, 1e-12);
}

TEST(Spray, PolarZonesOfHandBuiltVelocities) {
  // +z (0 deg), 45 deg, 90 deg, 135 deg, -z (180 deg)
  const double s = std::sqrt(0.5);
  const std::vector<double> v{0, 0, 100, s * 100, 0, s * 100, 0, 50, 0, 0, -s, -s, 0, 0, -7};
  const auto th = polar_angles_deg(v);
  ASSERT_EQ(th.size(), 5u);
  EXPECT_NEAR(th[1], 45, 1e-12);
  EXPECT_NEAR(th[3], 135, 1e-12);
  Population p;
  for (double m : {1.0, 2.0, 3.0, 4.0, 5.0}) p.add(m, 2);
  const Spray z = spray_zones(th, p, 10);
  ASSERT_EQ(z.number.size(), 18u);
  const int zone[5] = {0, 4, 9, 13, 17};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(z.number[zone[k]], 2) << k;
    EXPECT_EQ(z.mass[zone[k]], 2 * (k + 1.0)) << k;
  }
  double n = 0;
  for (double x : z.number) n += x;
  EXPECT_EQ(n, 10);
  EXPECT_THROW(spray_zones(th, p, 7), frag::Error);  // 7 does not divide 180
}

TEST(Spray, VelocityByMassBinsAndMassBalance) {
  Population p;
  p.add(1e-3, 1);
  p.add(1.1e-3, 3);
  p.add(1e-1, 1);
  const std::vector<double> sp{100, 200, 50};
  const VelocityByMass v = velocity_by_mass(p, sp, 4);
  ASSERT_EQ(v.number.size(), 2u);
  EXPECT_EQ(v.number[0], 4);
  EXPECT_DOUBLE_EQ(v.mean_speed[0], (100 + 3 * 200) / 4.0);
  EXPECT_EQ(v.min_speed[0], 100);
  EXPECT_EQ(v.max_speed[0], 200);
  EXPECT_DOUBLE_EQ(v.mean_speed[1], 50);

  Population parts;
  parts.add(1e-5, 10);
  const MassBalance b = mass_balance(0.2, p, parts, 1e-4);
  EXPECT_DOUBLE_EQ(b.recovered, 1e-3 + 3.3e-3 + 1e-1 + 1e-4);
  EXPECT_DOUBLE_EQ(b.above_lower, 1e-3 + 3.3e-3 + 1e-1);
  EXPECT_DOUBLE_EQ(b.ratio, b.recovered / 0.2);
}

TEST(PowerLaw, WeightedPiecesGiveTheSameExponentAndTheUnweightedError) {
  // A sector's pieces counted 4 times, and 3/2 times (a 360/3 sector's halves):
  // the same alpha and standard error as the pieces once (n_eff = pieces
  // simulated), the counts scaled by the weight.
  Rng g(51);
  const auto m = power_law_sample(g, 1e-4, 1.9, 800);
  Population p1 = unit_population(m), p4, p15;
  for (double x : m) p4.add(x, 4), p15.add(x, 1.5);
  const PowerLawFit a = fit_power_law(p1, 1e-4), b = fit_power_law(p4, 1e-4), c = fit_power_law(p15, 1e-4);
  ASSERT_TRUE(a.ok && b.ok && c.ok);
  EXPECT_NEAR(b.alpha, a.alpha, 1e-12);
  EXPECT_NEAR(c.alpha, a.alpha, 1e-12);
  EXPECT_NEAR(b.alpha_se, a.alpha_se, 1e-12);
  EXPECT_NEAR(c.alpha_se, a.alpha_se, 1e-12);
  EXPECT_NEAR(b.n_used, 4 * 800, 1e-9);
  EXPECT_NEAR(c.n_used, 1.5 * 800, 1e-9);
  EXPECT_NEAR(b.ks, a.ks, 1e-12);
  const PowerLawFit ak = fit_power_law_csn(p1, 0, 20), bk = fit_power_law_csn(p4, 0, 20);
  EXPECT_EQ(bk.lower, ak.lower);
  EXPECT_NEAR(bk.alpha, ak.alpha, 1e-12);
  // weights that are not multiples of 1/2 are refused with a note, not fitted wrongly
  Population odd;
  for (double x : m) odd.add(x, 1.0 / 3);
  EXPECT_FALSE(fit_power_law(odd, 1e-4).ok);
}

TEST(Truncation, APieceAtTheBoundWithinRoundOffCounts) {
  // A particle put back together from its children sums to its mass only to
  // round-off: it still counts as at the lower bound.
  const double lo = from_grains(1.0);
  Population a, b;
  for (double m : {lo, 2 * lo, 5 * lo, 9 * lo}) a.add(m, 1), b.add(m, 1);
  b.mass[0] = lo * (1 - 4e-16);
  const MottFit fa = fit_mott(a, lo), fb = fit_mott(b, lo);
  EXPECT_EQ(fa.n_used, fb.n_used);
  EXPECT_NEAR(fa.mu, fb.mu, 1e-12 * fa.mu);
  EXPECT_EQ(fit_power_law(a, lo).n_used, fit_power_law(b, lo).n_used);
  // well below the bound is out
  b.mass[0] = lo * 0.999;
  EXPECT_EQ(fit_mott(b, lo).n_used, 3);
}

// ---- goodness of fit and the fits' lower bound ----

// Under the fitted law the bootstrap p-value is uniform: over 40 samples
// drawn from a Mott law, the share with p < 0.1 is a Binomial(40, 0.1)
// count (at most 10, 1-in-2000 chance of more); a power law with b = 1
// fitted by Mott is rejected (p < 0.01) at n = 2000.
TEST(GoodnessOfFit, BootstrapPValueIsCalibratedAndRejectsTheWrongLaw) {
  int small = 0;
  for (unsigned long seed = 1; seed <= 40; ++seed) {
    Rng g(100 + seed);
    const Population p = unit_population(mott_sample(g, mu_test, 500));
    const MottFit f = fit_mott(p, 0.0);
    const GoodnessOfFit gf = mott_goodness_of_fit(p, f, 100, seed);
    ASSERT_TRUE(gf.ok);
    EXPECT_EQ(gf.method, "bootstrap");
    if (gf.p_value < 0.1) ++small;
  }
  std::printf("Mott samples with bootstrap p < 0.1: %d of 40 (expected 4)\n", small);
  EXPECT_LE(small, 10);
  Rng g(7);
  const Population pl = unit_population(power_law_sample(g, 1e-4, 2.0, 2000));
  const GoodnessOfFit wrong = mott_goodness_of_fit(pl, fit_mott(pl, 1e-4), 100, 1);
  const GoodnessOfFit right = power_law_goodness_of_fit(pl, fit_power_law(pl, 1e-4), 100, 1);
  std::printf("power-law sample: Mott p %.3g (D %.3g), power-law p %.3g (D %.3g)\n", wrong.p_value, wrong.ks,
              right.p_value, right.ks);
  EXPECT_LT(wrong.p_value, 0.01);
  EXPECT_GT(right.p_value, 0.01);
  // The same inputs give the same p.
  EXPECT_EQ(power_law_goodness_of_fit(pl, fit_power_law(pl, 1e-4), 100, 1).p_value, right.p_value);
}

// A pile of element-sized pieces (a third of the count at m_e = mu/10, as the
// conversion mode leaves) makes a fit over everything reject; leaving out the
// pieces up to 1.5 m_e, or choosing the bound by KS, recovers the law of the
// rest: mu within 3 standard errors and a p-value that does not reject it.
TEST(GoodnessOfFit, FitsAboveThePileUpRecoverTheLawOfTheFragments) {
  Rng g(11);
  const double m_e = mu_test / 10;
  std::vector<double> m = mott_sample(g, mu_test, 3000);
  std::vector<double> rest;
  for (double x : m)
    if (x > 1.5 * m_e) rest.push_back(x);  // the fragments; below 1.5 m_e only the pile
  Population p = unit_population(rest);
  for (std::size_t i = 0; i < rest.size() / 2; ++i) p.add(m_e * (1 + 1e-3 * (i % 7)), 1);
  const MottFit all = fit_mott(p, 0.0);
  StatsOptions o;
  o.lower_mass = 1e-9;
  const double lo = o.fit_lower_mass(m_e);
  EXPECT_DOUBLE_EQ(lo, 1.5 * m_e);
  const MottFit above = fit_mott(p, lo);
  const MottFit ks = fit_mott_ks(p, o.lower_mass, 10);
  const GoodnessOfFit g_all = mott_goodness_of_fit(p, all, 100, 3), g_above = mott_goodness_of_fit(p, above, 100, 3);
  std::printf("pile-up: fit over all mu %.3g g (p %.2g); above 1.5 m_e %.3g +- %.2g g (p %.2g); KS bound %.3g g: "
              "mu %.3g g; true %.3g g\n",
              all.mu * 1e3, g_all.p_value, above.mu * 1e3, above.mu_se * 1e3, g_above.p_value, ks.lower * 1e3,
              ks.mu * 1e3, mu_test * 1e3);
  EXPECT_LT(g_all.p_value, 0.01);  // the fit over everything describes no Mott law
  EXPECT_NEAR(above.mu, mu_test, 3 * above.mu_se);
  EXPECT_GT(g_above.p_value, 0.01);
  EXPECT_GT(ks.lower, 1.5 * m_e);  // KS leaves the pile out
  EXPECT_NEAR(ks.mu, mu_test, 3 * 2 * ks.mu / std::sqrt(ks.n_eff));
}
