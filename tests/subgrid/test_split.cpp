// The split of one parent: conservation, bounds, remainder and cap, edge cases,
// velocities, seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "helpers.h"
#include "subgrid/split.h"

using namespace frag::subgrid;
using frag::Debris;
using frag::ParticleStatus;
using frag::PieceKind;

namespace {
struct Rng0 {
  gsl_rng* r = gsl_rng_alloc(gsl_rng_mt19937);
  ~Rng0() { gsl_rng_free(r); }
};

// An iron particle of a 2 mm element (mass 6.3e-5 kg) with a given strain-rate tensor.
ParentIn iron_parent(std::array<double, 6> d, double mass = 7890 * 8e-9) {
  ParentIn p;
  p.mass = mass;
  p.position = {0.05, -0.02, 0.1};
  p.velocity = {850.0, -310.0, 42.0};
  p.internal_energy = 3.0;  // J
  p.relative_kinetic_energy = 0.8;
  p.strain_rate = d;
  p.density = 7890;
  p.sound_speed = 3574;
  return p;
}

// The strain-rate magnitude (uniaxial stretch) that gives Grady mass m0 for iron, k = 1.
double rate_for_mass(double m0, const GradyParams& g = {}) {
  const double x0 = std::cbrt(m0 / (g.shape_factor * 7890));
  return g.alpha * g.fracture_toughness / (7890 * 3574 * std::pow(x0, 1.5));
}

struct Sums {
  double m = 0, p[3] = {0, 0, 0}, mv = 0, k = 0, u = 0;
};
Sums sums(const Debris& d, std::size_t b, std::size_t e) {
  Sums s;
  for (std::size_t i = b; i < e; ++i) {
    const double* v = &d.velocity[3 * i];
    s.m += d.mass[i];
    for (int k = 0; k < 3; ++k) s.p[k] += d.mass[i] * v[k];
    const double sp = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    s.mv += d.mass[i] * sp;
    s.k += 0.5 * d.mass[i] * sp * sp;
    s.u += d.internal_energy[i];
  }
  return s;
}
}  // namespace

TEST(Split, ConservesMassMomentumAndEnergyPerParentForBothVelocityOptions) {
  sgtest::Rng g(5);
  Rng0 rng;
  SplitScratch scratch;
  for (VelocityOption opt : {VelocityOption::inherit, VelocityOption::spread}) {
    SplitParams prm;
    prm.exponent = 1.9;
    prm.velocity = opt;
    prm.seed = 99;
    int split = 0;
    double transferred = 0;
    for (int i = 0; i < 300; ++i) {
      const double r = std::pow(10.0, 5 + 1.5 * g.uniform());
      std::array<double, 6> d{r, -0.3 * r * g.uniform(), 0.2 * r * (g.uniform() - 0.5), 0.3 * r * (g.uniform() - 0.5),
                              0.1 * r * g.uniform(), -0.2 * r * g.uniform()};
      ParentIn p = iron_parent(d, 7890 * 8e-9 * (0.5 + g.uniform()));
      p.velocity = {1000 * (g.uniform() - 0.5), 1000 * (g.uniform() - 0.5), 200 * (g.uniform() - 0.5)};
      p.relative_kinetic_energy = 2.0 * g.uniform();
      p.internal_energy = p.relative_kinetic_energy + 5.0 * g.uniform();
      Debris out;
      const ParentOut o = split_parent(p, prm, i, 0, rng.r, scratch, out);
      ASSERT_EQ(out.size(), o.pieces);
      if (o.status == ParticleStatus::split || o.status == ParticleStatus::split_capped) ++split;
      const Sums s = sums(out, 0, out.size());
      const double M = p.mass, V = std::hypot(p.velocity[0], p.velocity[1], p.velocity[2]);
      EXPECT_LE(std::abs(s.m - M) / M, 1e-12);
      const double dp = std::hypot(s.p[0] - M * p.velocity[0], s.p[1] - M * p.velocity[1], s.p[2] - M * p.velocity[2]);
      EXPECT_LE(dp / s.mv, 1e-12);
      const double k_in = 0.5 * M * V * V;
      if (opt == VelocityOption::inherit) {
        EXPECT_EQ(o.spread_energy, 0.0);
        EXPECT_LE(std::abs(s.k - k_in) / k_in, 1e-12);
        EXPECT_LE(std::abs(s.u - p.internal_energy) / p.internal_energy, 1e-12);
      } else {
        EXPECT_LE(std::abs(s.k + s.u - k_in - p.internal_energy) / (k_in + p.internal_energy), 1e-12);
        EXPECT_NEAR(s.k - k_in, o.spread_energy, 1e-9 * k_in);
        EXPECT_LE(o.spread_energy, p.relative_kinetic_energy * (1 + 1e-12));
        EXPECT_GE(s.u, -1e-12);
        transferred += o.spread_energy;
      }
      for (std::size_t c = 0; c < out.size(); ++c) {
        EXPECT_EQ(out.source[c], i);
        if (o.pieces > 1) {
          EXPECT_EQ(out.kind[c], static_cast<std::uint8_t>(PieceKind::child));
        }
      }
    }
    EXPECT_GT(split, 250);  // the rates above call for splitting
    if (opt == VelocityOption::spread) {
      EXPECT_GT(transferred, 0.0);
    }
  }
}

TEST(Split, ChildrenLieInsideTheBoundsAndTheRemainderRuleHolds) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.exponent = 2.1;
  for (int i = 0; i < 500; ++i) {
    const double M = 6.3e-5;
    const double r = rate_for_mass(M / (2 + 200.0 * i / 500.0));
    Debris out;
    const ParentOut o = split_parent(iron_parent({r, 0, 0, 0, 0, 0}, M), prm, i, 3, rng.r, scratch, out);
    ASSERT_EQ(o.status, ParticleStatus::split);
    EXPECT_DOUBLE_EQ(o.m_max, M);
    EXPECT_NEAR((TruncatedPowerLaw{prm.exponent, o.m_min, o.m_max}.cdf(o.m0)), 0.5, 1e-12);
    for (std::size_t c = 0; c < out.size(); ++c) {
      EXPECT_GE(out.mass[c], o.m_min);
      EXPECT_LE(out.mass[c], o.m_max);
      EXPECT_EQ(out.material[c], 3);
    }
  }
}

TEST(Split, ChildrenFollowTheTruncatedLawKolmogorovSmirnovAtOnePercent) {
  // 200 parents with M / m0 from 300 to 3000 (tens to thousands of children). The
  // last child (it may be the remainder) is left out; the remainder sharing
  // shifts masses by less than m_min / M. At 1%: ~2 rejections expected, allow 8.
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.max_children = 100000;
  int rejected = 0, tested = 0;
  for (int i = 0; i < 200; ++i) {
    prm.exponent = 1.5 + (i % 5) * 0.3;
    const double M = 6.3e-5, m0 = M / (300 + 2700.0 * (i % 17) / 16.0);
    Debris out;
    const ParentOut o = split_parent(iron_parent({rate_for_mass(m0), 0, 0, 0, 0, 0}, M), prm, i, 0, rng.r, scratch, out);
    ASSERT_EQ(o.status, ParticleStatus::split);
    // (heavy-tailed laws stop early: a draw above the mass left ends the loop, so
    // some parents have only a few children; the KS test holds for any count)
    ASSERT_GE(out.size(), 5u);
    std::vector<double> m(out.mass.begin(), out.mass.end() - 1);
    const TruncatedPowerLaw law{prm.exponent, o.m_min, o.m_max};
    const double d = sgtest::ks_statistic(m, [&](double x) { return law.cdf(x); });
    ++tested;
    if (sgtest::ks_pvalue(d, m.size()) < 0.01) ++rejected;
  }
  EXPECT_EQ(tested, 200);
  EXPECT_LE(rejected, 8);
  std::printf("[ks] rejected %d of %d\n", rejected, tested);
}

TEST(Split, MedianOfChildrenIsTheGradyMassWithinSamplingError) {
  Rng0 rng;
  SplitScratch scratch;
  for (double alpha : {1.6, 2.0, 2.6}) {
    SplitParams prm;
    prm.exponent = alpha;
    prm.max_children = 100000;
    const double M = 6.3e-5, m0 = M / 100;
    std::vector<double> all;
    double m_min = 0;
    for (int i = 0; i < 400; ++i) {
      Debris out;
      const ParentOut o =
          split_parent(iron_parent({rate_for_mass(m0), 0, 0, 0, 0, 0}, M), prm, i, 0, rng.r, scratch, out);
      ASSERT_NEAR(o.m0 / m0, 1.0, 1e-12);
      m_min = o.m_min;
      all.insert(all.end(), out.mass.begin(), out.mass.end());
    }
    std::sort(all.begin(), all.end());
    const double med = all[all.size() / 2];
    // Sampling error of a median: 1 / (2 f(m0) sqrt(n)), f the law's density at m0.
    const TruncatedPowerLaw law{alpha, m_min, M};
    const double h = 1e-6 * m0;
    const double f = (law.cdf(m0 + h) - law.cdf(m0 - h)) / (2 * h);
    const double se = 1.0 / (2 * f * std::sqrt(double(all.size())));
    EXPECT_LT(std::abs(med - m0), 3 * se) << "alpha " << alpha << " median " << med << " m0 " << m0 << " se " << se;
  }
}

TEST(Split, EdgeCasesLeaveTheParticleWholeAndSayWhy) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  struct Case {
    std::array<double, 6> d;
    double mass, c;
    ParticleStatus want;
  };
  const double M = 6.3e-5, hi = rate_for_mass(M / 50);
  const Case cases[] = {
      {{0, 0, 0, 0, 0, 0}, M, 3574, ParticleStatus::whole_rate},
      {{-1e5, -1e5, -2e5, 0, 0, 0}, M, 3574, ParticleStatus::whole_rate},
      {{NAN, 0, 0, 0, 0, 0}, M, 3574, ParticleStatus::whole_rate},
      {{INFINITY, 0, 0, 0, 0, 0}, M, 3574, ParticleStatus::whole_rate},
      {{1e3, 0, 0, 0, 0, 0}, M, 3574, ParticleStatus::whole_mean_mass},  // m0 far above the mass
      {{rate_for_mass(M), 0, 0, 0, 0, 0}, M * (1 - 1e-12), 3574, ParticleStatus::whole_mean_mass},
      {{hi, 0, 0, 0, 0, 0}, 0.0, 3574, ParticleStatus::whole_zero_mass},
      {{hi, 0, 0, 0, 0, 0}, M, NAN, ParticleStatus::whole_material},
      {{hi, 0, 0, 0, 0, 0}, M, 0.0, ParticleStatus::whole_material},
  };
  int i = 0;
  for (const Case& c : cases) {
    ParentIn p = iron_parent(c.d, c.mass);
    p.sound_speed = c.c;
    Debris out;
    const ParentOut o = split_parent(p, prm, i++, 1, rng.r, scratch, out);
    EXPECT_EQ(o.status, c.want) << i;
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out.kind[0], static_cast<std::uint8_t>(PieceKind::particle));
    EXPECT_EQ(out.mass[0], p.mass);
    EXPECT_EQ(out.internal_energy[0], p.internal_energy);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out.velocity[k], p.velocity[k]);
    EXPECT_TRUE(std::isnan(o.m_min));
  }
}

TEST(Split, CapCoarsensTheSmallestChildrenIntoOne) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.exponent = 2.0;
  const double M = 6.3e-5;
  const ParentIn p = iron_parent({rate_for_mass(M / 1000), 0, 0, 0, 0, 0}, M);
  // Uncapped reference: same stream, many children.
  prm.max_children = 1'000'000;
  Debris full;
  const ParentOut of = split_parent(p, prm, 4, 0, rng.r, scratch, full);
  ASSERT_GT(full.size(), 200u);
  for (std::size_t cap : {1u, 2u, 20u, 150u}) {
    prm.max_children = cap;
    Debris out;
    const ParentOut o = split_parent(p, prm, 4, 0, rng.r, scratch, out);
    EXPECT_EQ(o.status, ParticleStatus::split_capped);
    ASSERT_EQ(out.size(), cap);
    const double sum = std::accumulate(out.mass.begin(), out.mass.end(), 0.0);
    EXPECT_NEAR(sum / M, 1.0, 1e-13);
    // The kept children are the cap - 1 largest of the uncapped draw; the coarse child is last.
    std::vector<double> ref(full.mass.begin(), full.mass.end());
    std::sort(ref.begin(), ref.end(), std::greater<>());
    std::vector<double> kept(out.mass.begin(), out.mass.end() - 1);
    std::sort(kept.begin(), kept.end(), std::greater<>());
    // (the uncapped reference may have shared a remainder below m_min: a factor <= M / (M - m_min))
    for (std::size_t k = 0; k < kept.size(); ++k) EXPECT_NEAR(kept[k] / ref[k], 1.0, 1.01 * o.m_min / (M - o.m_min));
    EXPECT_GE(out.mass.back(), o.m_min);
    EXPECT_LE(out.mass.back(), M);
  }
  (void)of;
}

TEST(Split, DrawLimitCoarsensTheRestAndConserves) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.exponent = 2.5;
  prm.max_children = 5;
  prm.max_draws = 60;
  const double M = 6.3e-5;
  Debris out;
  const ParentOut o = split_parent(iron_parent({rate_for_mass(M / 1e6), 0, 0, 0, 0, 0}, M), prm, 0, 0, rng.r, scratch, out);
  EXPECT_TRUE(o.draw_limit);
  EXPECT_EQ(o.status, ParticleStatus::split_capped);
  EXPECT_EQ(out.size(), 5u);
  EXPECT_NEAR(std::accumulate(out.mass.begin(), out.mass.end(), 0.0) / M, 1.0, 1e-13);
}

TEST(Split, SameSeedSameChildrenOtherSeedOtherChildrenOrderIrrelevant) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.velocity = VelocityOption::spread;
  const double M = 6.3e-5;
  const ParentIn p = iron_parent({rate_for_mass(M / 30), 0.2e5, 0, 1e4, 0, 0}, M);
  prm.seed = 1;
  Debris a, b, c, other;
  split_parent(p, prm, 17, 0, rng.r, scratch, a);
  // Other parents processed in between do not matter: each parent reseeds its own stream.
  split_parent(p, prm, 3, 0, rng.r, scratch, other);
  split_parent(p, prm, 17, 0, rng.r, scratch, b);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.mass, other.mass);  // another parent index: another stream
  prm.seed = 2;
  split_parent(p, prm, 17, 0, rng.r, scratch, c);
  EXPECT_NE(a.mass, c.mass);
  EXPECT_NE(stream_seed(1, 17), stream_seed(2, 17));
  EXPECT_NE(stream_seed(1, 17), stream_seed(1, 18));
}

TEST(Split, SpreadUsesTheVelocityGradientAndIsLimitedByTheRecordedEnergy) {
  Rng0 rng;
  SplitScratch scratch;
  SplitParams prm;
  prm.velocity = VelocityOption::spread;
  const double M = 6.3e-5, r = rate_for_mass(M / 40);
  ParentIn p = iron_parent({r, 0, 0, 0, 0, 0}, M);  // stretch along x only
  // A huge budget: lambda = 1, relative velocities are exactly D d (only x components).
  p.relative_kinetic_energy = 1e6;
  p.internal_energy = 2e6;
  Debris out;
  ParentOut o = split_parent(p, prm, 0, 0, rng.r, scratch, out);
  ASSERT_GT(out.size(), 3u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double dx = out.position[3 * i] - p.position[0];
    EXPECT_NEAR(out.velocity[3 * i] - p.velocity[0], r * dx, 1e-9 * std::abs(p.velocity[0]));
    EXPECT_NEAR(out.velocity[3 * i + 1], p.velocity[1], 1e-9);
    EXPECT_NEAR(out.velocity[3 * i + 2], p.velocity[2], 1e-9);
  }
  EXPECT_LT(o.spread_energy, p.relative_kinetic_energy);
  // A small budget: the transfer equals the recorded relative kinetic energy.
  p.relative_kinetic_energy = 1e-6;
  p.internal_energy = 1.0;
  Debris small;
  o = split_parent(p, prm, 0, 0, rng.r, scratch, small);
  EXPECT_NEAR(o.spread_energy, 1e-6, 1e-15);
  // No budget: velocities inherited.
  p.relative_kinetic_energy = 0;
  Debris none;
  o = split_parent(p, prm, 0, 0, rng.r, scratch, none);
  EXPECT_EQ(o.spread_energy, 0.0);
  for (std::size_t i = 0; i < none.size(); ++i) EXPECT_EQ(none.velocity[3 * i], p.velocity[0]);
}
