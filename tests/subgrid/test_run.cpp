// The whole computation over a synthetic fragments-file content: conservation
// in total, thread-count independence, seeds, the pile-up measure, edge cases.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "frag/error.h"
#include "subgrid/pileup.h"
#include "synthetic.h"

using namespace frag::subgrid;
using frag::ParticleStatus;
using sgtest::Synthetic;

namespace {
Synthetic standard(unsigned long seed, std::size_t nf = 800, std::size_t np = 4000) {
  sgtest::Rng g(seed);
  Synthetic s;
  s.add_fragments(g, nf, 2.0, 4 * sgtest::element_mass);
  s.add_particles(g, np, sgtest::rate_for_mass(sgtest::element_mass / 30), 0.7);
  return s;
}
Params params(VelocityOption v = VelocityOption::inherit, std::uint64_t seed = 1) {
  Params p;
  p.split.velocity = v;
  p.split.seed = seed;
  return p;
}
}  // namespace

TEST(Run, TotalsAreConservedForBothVelocityOptions) {
  const Synthetic s = standard(1);
  for (VelocityOption v : {VelocityOption::inherit, VelocityOption::spread}) {
    const frag::DebrisFile d = run_subgrid(s.fragments(), s.particles(), s.materials(), params(v));
    const auto& C = d.conservation;
    EXPECT_LE(C.mass_rel_error, 1e-12);
    EXPECT_LE(C.momentum_rel_error, 1e-12);
    EXPECT_LE(C.energy_rel_error, 1e-12);
    EXPECT_LE(C.max_parent_mass_error, 1e-12);
    EXPECT_LE(C.max_parent_momentum_error, 1e-12);
    EXPECT_LE(C.max_parent_energy_error, 1e-12);
    // Independent sums over the output, against the input.
    double m_in = 0, m_out = 0;
    for (double m : s.f_mass) m_in += m;
    for (double m : s.p_mass) m_in += m;
    for (double m : d.debris.mass) m_out += m;
    EXPECT_NEAR(m_out / m_in, 1.0, 1e-12);
    if (v == VelocityOption::inherit) {
      EXPECT_EQ(C.transferred, 0.0);
      EXPECT_LE(std::abs(C.kinetic_out - C.kinetic_in) / C.kinetic_in, 1e-12);
      EXPECT_LE(std::abs(C.internal_out - C.internal_in) / C.internal_in, 1e-12);
    } else {
      EXPECT_GT(C.transferred, 0.0);
      EXPECT_LE(C.kinetic_rel_error, 1e-12);
      EXPECT_NEAR(C.internal_in - C.internal_out, C.transferred, 1e-9 * C.internal_in);
    }
    // Bookkeeping: fragments first and unchanged, each particle's pieces where it says.
    ASSERT_EQ(d.counts.fragments, static_cast<long long>(s.f_mass.size()));
    for (std::size_t i = 0; i < s.f_mass.size(); ++i) {
      EXPECT_EQ(d.debris.kind[i], 0);
      EXPECT_EQ(d.debris.mass[i], s.f_mass[i]);
      EXPECT_EQ(d.debris.aspect_ratio[i], s.f_aspect[i]);
    }
    long long pieces = 0;
    for (std::size_t i = 0; i < s.p_mass.size(); ++i) {
      const auto b = d.particles.first_piece[i], n = d.particles.piece_count[i];
      pieces += n;
      double m = 0;
      for (auto r = b; r < b + n; ++r) {
        EXPECT_EQ(d.debris.source[r], static_cast<std::int64_t>(i));
        m += d.debris.mass[r];
      }
      EXPECT_NEAR(m / s.p_mass[i], 1.0, 1e-12);
    }
    EXPECT_EQ(pieces + d.counts.fragments, static_cast<long long>(d.debris.size()));
    EXPECT_GT(d.counts.by_status[0], 3000);  // most particles split
    EXPECT_EQ(d.fit.exponent_source, "fitted");
  }
}

TEST(Run, SameResultOnOneAndTwoThreads) {
  const Synthetic s = standard(2, 300, 9000);  // more particles than one chunk
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const frag::DebrisFile a = run_subgrid(s.fragments(), s.particles(), s.materials(), params(VelocityOption::spread));
  omp_set_num_threads(2);
  const frag::DebrisFile b = run_subgrid(s.fragments(), s.particles(), s.materials(), params(VelocityOption::spread));
  omp_set_num_threads(saved);
  EXPECT_EQ(a.debris.mass, b.debris.mass);
  EXPECT_EQ(a.debris.velocity, b.debris.velocity);
  EXPECT_EQ(a.debris.position, b.debris.position);
  EXPECT_EQ(a.particles.first_piece, b.particles.first_piece);
  EXPECT_EQ(a.conservation.mass_out, b.conservation.mass_out);
}

TEST(Run, SameSeedSameDebrisOtherSeedOtherDebrisSameStatistics) {
  const Synthetic s = standard(3, 800, 6000);
  const auto a = run_subgrid(s.fragments(), s.particles(), s.materials(), params(VelocityOption::inherit, 7));
  const auto b = run_subgrid(s.fragments(), s.particles(), s.materials(), params(VelocityOption::inherit, 7));
  const auto c = run_subgrid(s.fragments(), s.particles(), s.materials(), params(VelocityOption::inherit, 8));
  EXPECT_EQ(a.debris.mass, b.debris.mass);
  EXPECT_NE(a.debris.mass, c.debris.mass);
  // Same statistics: the children of both seeds are samples of one
  // distribution. Children of one parent are not independent (they share its
  // mass), so the unit of the two-sample KS tests is the parent: the pooled
  // child masses are tested with the number of parents as sample size
  // (conservative), and the per-parent child counts directly, both at 1%.
  auto two_sample_d = [](std::vector<double> x, std::vector<double> y) {
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    double dmax = 0;
    std::size_t i = 0, j = 0;
    while (i < x.size() && j < y.size()) {
      const double v = std::min(x[i], y[j]);
      while (i < x.size() && x[i] <= v) ++i;
      while (j < y.size() && y[j] <= v) ++j;
      dmax = std::max(dmax, std::abs(double(i) / x.size() - double(j) / y.size()));
    }
    return dmax;
  };
  std::vector<double> ca, cc, na, nc;
  for (std::size_t i = 0; i < a.debris.size(); ++i)
    if (a.debris.kind[i] == 2) ca.push_back(a.debris.mass[i]);
  for (std::size_t i = 0; i < c.debris.size(); ++i)
    if (c.debris.kind[i] == 2) cc.push_back(c.debris.mass[i]);
  for (std::size_t i = 0; i < s.p_mass.size(); ++i) {
    na.push_back(double(a.particles.piece_count[i]) + 1e-3 * i / s.p_mass.size());  // break ties
    nc.push_back(double(c.particles.piece_count[i]) + 1e-3 * i / s.p_mass.size());
  }
  ASSERT_GT(ca.size(), 10000u);
  EXPECT_NEAR(double(cc.size()) / ca.size(), 1.0, 0.05);
  const std::size_t parents = s.p_mass.size();
  const double dm = two_sample_d(ca, cc), dn = two_sample_d(na, nc);
  std::printf("[seeds] children %zu vs %zu, KS D masses %.4f, counts %.4f\n", ca.size(), cc.size(), dm, dn);
  EXPECT_GT(sgtest::ks_pvalue(dm, parents / 2), 0.01) << "D = " << dm;
  EXPECT_GT(sgtest::ks_pvalue(dn, parents / 2), 0.01) << "D = " << dn;
}

TEST(Run, PileUpAtTheElementMassFallsToAtMostOnePointFive) {
  // Fragments: alpha = 2 above 4 element masses. Particles: one element mass
  // each, as many as the extrapolated power law's mass between the children's
  // smallest sizes (~m_e / 100) and 2 m_e, so the pieces, once split, can
  // continue the fragments' law (for b = 1 that mass is n m_lo ln(200)).
  sgtest::Rng g(4);
  Synthetic s;
  const double me = sgtest::element_mass, m_lo = 4 * me;
  const std::size_t nf = 1500;
  s.add_fragments(g, nf, 2.0, m_lo);
  const std::size_t np = static_cast<std::size_t>(nf * m_lo * std::log(200.0) / me);
  s.add_particles(g, np, sgtest::rate_for_mass(me / 50), 0.5);
  const PowerLawFit fit = fit_power_law(s.f_mass, 10);
  std::vector<double> before(s.f_mass);
  before.insert(before.end(), s.p_mass.begin(), s.p_mass.end());
  const PileUp in = pileup_measure(before, me, fit);
  const frag::DebrisFile d = run_subgrid(s.fragments(), s.particles(), s.materials(), params());
  const PileUp out = pileup_measure(d.debris.mass, me, fit);
  std::printf("[pile-up] %zu fragments, %zu particles: before %.3f (%g in window, %.1f predicted), after %.3f (%g)\n",
              nf, np, in.ratio, in.observed, in.predicted, out.ratio, out.observed);
  EXPECT_GT(in.ratio, 3.0);
  EXPECT_LE(out.ratio, 1.5);
  EXPECT_GT(out.ratio, 0.2);  // split, not wiped out
  // The self-contained form fits above the window itself and agrees.
  PowerLawFit f2;
  const PileUp out2 = pileup_measure(d.debris.mass, me, 10, &f2);
  EXPECT_LE(out2.ratio, 1.5);
  EXPECT_NEAR(f2.alpha, 2.0, 3 * f2.alpha_se + 1e-9);
}

TEST(Run, TooFewFragmentsStopsUnlessAnExponentIsGiven) {
  sgtest::Rng g(5);
  Synthetic s;
  s.add_fragments(g, 5, 2.0, 4 * sgtest::element_mass);
  s.add_particles(g, 100, sgtest::rate_for_mass(sgtest::element_mass / 20), 0.3);
  try {
    run_subgrid(s.fragments(), s.particles(), s.materials(), params(), "file 'x.h5'");
    FAIL() << "expected an error";
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    const std::string m = e.what();
    EXPECT_NE(m.find("x.h5"), std::string::npos);
    EXPECT_NE(m.find("too few fragments"), std::string::npos);
    EXPECT_NE(m.find("power_law_exponent"), std::string::npos);
  }
  Params p = params();
  p.exponent = 1.9;
  const auto d = run_subgrid(s.fragments(), s.particles(), s.materials(), p);
  EXPECT_EQ(d.fit.exponent_source, "given");
  EXPECT_EQ(d.fit.alpha, 1.9);
  EXPECT_GT(d.counts.children, 100);
  // Nothing to split (rates too low): no exponent needed, no error.
  Synthetic q;
  q.add_fragments(g, 5, 2.0, 4 * sgtest::element_mass);
  q.add_particles(g, 50, 1e3, 0.1);
  const auto e = run_subgrid(q.fragments(), q.particles(), q.materials(), params());
  EXPECT_EQ(e.fit.exponent_source, "none");
  EXPECT_EQ(e.counts.by_status[static_cast<int>(ParticleStatus::whole_mean_mass)], 50);
}

TEST(Run, NoParticlesGivesTheFragmentsAlone) {
  sgtest::Rng g(6);
  Synthetic s;
  s.add_fragments(g, 200, 2.2, 4 * sgtest::element_mass);
  const auto d = run_subgrid(s.fragments(), s.particles(), s.materials(), params());
  EXPECT_EQ(d.debris.size(), 200u);
  EXPECT_EQ(d.counts.particles, 0);
  EXPECT_EQ(d.particles.size(), 0u);
  EXPECT_EQ(d.conservation.mass_rel_error, 0.0);
  EXPECT_EQ(d.rate_distribution.n_invalid, 0);
  EXPECT_TRUE(d.rate_distribution.edges.empty());
  EXPECT_TRUE(std::isnan(d.rate_distribution.quantiles[2]));
  // And no fragments either: an empty debris table.
  Synthetic none;
  const auto e = run_subgrid(none.fragments(), none.particles(), none.materials(), params());
  EXPECT_EQ(e.debris.size(), 0u);
}

TEST(Run, BadInputIsAClearError) {
  sgtest::Rng g(7);
  Synthetic s;
  s.add_fragments(g, 50, 2.0, 4 * sgtest::element_mass);
  s.add_particles(g, 10, 1e6, 0.1);
  auto expect_error = [&](Synthetic t, const std::string& what) {
    try {
      run_subgrid(t.fragments(), t.particles(), t.materials(), params(), "file 'bad.h5'");
      ADD_FAILURE() << "no error for " << what;
    } catch (const frag::Error& e) {
      EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.h5"), std::string::npos) << e.what();
    }
  };
  Synthetic t = s;
  t.p_mass[3] = -1.0;
  expect_error(t, "/particles/mass");
  t = s;
  t.p_mass[2] = NAN;
  expect_error(t, "/particles/mass");
  t = s;
  t.p_mat[4] = 3;
  expect_error(t, "/particles/material");
  t = s;
  t.p_d.pop_back();
  expect_error(t, "conversion_strain_rate");
  // Zero mass is allowed and left whole.
  t = s;
  t.p_mass[0] = 0.0;
  const auto d = run_subgrid(t.fragments(), t.particles(), t.materials(), params());
  EXPECT_EQ(d.particles.status[0], static_cast<std::uint8_t>(ParticleStatus::whole_zero_mass));
}

TEST(Run, DistributionsCoverTheParticles) {
  const Synthetic s = standard(8, 300, 2000);
  const auto d = run_subgrid(s.fragments(), s.particles(), s.materials(), params());
  long long n = 0;
  for (long long c : d.rate_distribution.counts) n += c;
  EXPECT_EQ(n + d.rate_distribution.n_invalid, 2000);
  n = 0;
  for (long long c : d.grady_mass_distribution.counts) n += c;
  EXPECT_EQ(n + d.grady_mass_distribution.n_invalid, 2000);
  // Every rate lies in the bin that holds it.
  const auto& e = d.rate_distribution.edges;
  EXPECT_LE(e.front(), d.rate_distribution.quantiles[0]);
  EXPECT_GE(e.back(), d.rate_distribution.quantiles[4]);
  // The aspect fit recovers the synthetic correlation exponent -0.1 (scatter 0.1 in ln).
  EXPECT_NEAR(d.fit.aspect_c1, -0.1, 0.02);
  for (std::size_t i = 300; i < d.debris.size(); ++i) EXPECT_GE(d.debris.aspect_ratio[i], 1.0);
}
