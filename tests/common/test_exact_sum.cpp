// frag::ExactSum (frag/exact_sum.h): exact, order-independent sums (issue #18).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "frag/exact_sum.h"

namespace {

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Neumaier's compensated sum in long double (64-bit significand): the reference.
double reference_sum(const std::vector<double>& v) {
  long double s = 0, c = 0;
  for (double x : v) {
    const long double t = s + x;
    if (std::fabs(s) >= std::fabs(static_cast<long double>(x)))
      c += (s - t) + x;
    else
      c += (x - t) + s;
    s = t;
  }
  return static_cast<double>(s + c);
}

// Terms over many magnitudes and both signs, as energy terms are.
std::vector<double> wide_terms(std::size_t n, std::uint64_t seed, bool mixed_signs) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), ex(-12.0, 6.0);
  std::vector<double> v(n);
  for (auto& x : v) {
    x = u(g) * std::pow(10.0, ex(g));
    if (mixed_signs && u(g) < 0.4) x = -x;
  }
  return v;
}

double ulp_distance(double a, double b) {
  if (a == b) return 0;
  return std::fabs(a - b) / (std::nextafter(std::fabs(b), std::numeric_limits<double>::infinity()) - std::fabs(b));
}

}  // namespace

TEST(ExactSum, KnownCases) {
  EXPECT_EQ(frag::exact_sum(std::vector<double>{1e16, 1.0, -1e16}), 1.0);  // naive: 0
  EXPECT_EQ(frag::exact_sum(std::vector<double>{1e308, 1e308, -1e308, -1e308, 1.0}), 1.0);  // no overflow on the way
  EXPECT_EQ(frag::exact_sum(std::vector<double>(10, 0.1)), 1.0);  // ten 0.1 are 1 + 5.55e-17: 1 (naive: 1 - 1.1e-16)
  EXPECT_EQ(frag::exact_sum(std::vector<double>{-1e16, -1.0, 1e16}), -1.0);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{}), 0.0);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{0.5, -0.5}), 0.0);
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(frag::exact_sum(std::vector<double>{tiny, tiny, tiny}), 3 * tiny);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{1.0, tiny, -1.0}), tiny);
  const double big = std::numeric_limits<double>::max();
  EXPECT_EQ(frag::exact_sum(std::vector<double>{big, -big, big}), big);
  // Ties to even, and the sticky bit below the tie.
  const double two53 = 9007199254740992.0;
  EXPECT_EQ(frag::exact_sum(std::vector<double>{two53, 1.0}), two53);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{two53, 1.0, 0x1p-100}), two53 + 2);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{two53 + 2, 1.0}), two53 + 4);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{-two53, -1.0, -0x1p-100}), -(two53 + 2));
  // Non-finite terms give what a floating-point sum gives.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(frag::exact_sum(std::vector<double>{1.0, inf, 2.0}), inf);
  EXPECT_EQ(frag::exact_sum(std::vector<double>{-inf, 1.0}), -inf);
  EXPECT_TRUE(std::isnan(frag::exact_sum(std::vector<double>{inf, -inf})));
  EXPECT_TRUE(std::isnan(frag::exact_sum(std::vector<double>{1.0, std::nan("")})));
  EXPECT_EQ(frag::exact_sum(std::vector<double>{big, big}), inf);  // the exact sum overflows a double
}

TEST(ExactSum, SameBitsInEveryOrderAndGrouping) {
  for (bool mixed : {false, true}) {
    std::vector<double> v = wide_terms(20000, mixed ? 7 : 3, mixed);
    // A few exact cancellations and extreme terms among them.
    v.push_back(1e300);
    v.push_back(-1e300);
    v.push_back(std::numeric_limits<double>::denorm_min());
    const double first = frag::exact_sum(v);
    std::mt19937_64 g(11);
    for (int k = 0; k < 50; ++k) {
      std::shuffle(v.begin(), v.end(), g);
      ASSERT_EQ(bits(frag::exact_sum(v)), bits(first)) << "order " << k;
      // Partial accumulators over random contiguous pieces, merged in a random order
      // (threads, blocks, ranks).
      std::uniform_int_distribution<std::size_t> cut(0, v.size());
      std::vector<std::size_t> cuts{0, v.size()};
      for (int c = 0; c < 7; ++c) cuts.push_back(cut(g));
      std::sort(cuts.begin(), cuts.end());
      std::vector<frag::ExactSum> parts(cuts.size() - 1);
      for (std::size_t p = 0; p + 1 < cuts.size(); ++p)
        for (std::size_t i = cuts[p]; i < cuts[p + 1]; ++i) parts[p].add(v[i]);
      std::shuffle(parts.begin(), parts.end(), g);
      frag::ExactSum all;
      for (const auto& p : parts) all += p;
      ASSERT_EQ(bits(all.value()), bits(first)) << "grouping " << k;
    }
  }
}

TEST(ExactSum, MatchesCompensatedLongDoubleWithinOneUlp) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed)
    for (bool mixed : {false, true}) {
      const std::vector<double> v = wide_terms(50000, seed, mixed);
      const double exact = frag::exact_sum(v), ref = reference_sum(v);
      EXPECT_LE(ulp_distance(exact, ref), 1.0) << "seed " << seed << (mixed ? " mixed" : "") << ": " << exact
                                               << " against " << ref;
    }
}

TEST(ExactSum, ManyLargeTerms) {
  // 3 * 2^20 terms near 2^1001 (the sum near 2^1022.6), added and then removed.
  frag::ExactSum s;
  const double x = 0x1.fffffffffffffp+1000;
  for (int i = 0; i < 3 * (1 << 20); ++i) s.add(x);
  for (int i = 0; i < 3 * (1 << 20) - 1; ++i) s.add(-x);
  EXPECT_EQ(s.value(), x);
  frag::ExactSum t;
  for (int i = 0; i < (1 << 21); ++i) t.add(0.1);
  EXPECT_EQ(t.value(), 0.1 * (1 << 21));  // exact: 2^21 fl(0.1) is a double
}

// Terms of moderate size take a 128-bit fast path folded into the digits
// every 4096 terms: sums across many folds, mixed with terms outside it
// (1e20, 1e-12), and cancelling in any order, stay exact.
TEST(ExactSum, FastWindowFoldsExactly) {
  const int n = 3 * 4096 + 5;
  const double x = 1.0 + std::ldexp(1.0, -52);  // in the window, full 53-bit mantissa
  frag::ExactSum s;
  for (int i = 0; i < n; ++i) s.add(x);
  // exact sum n + n 2^-52, rounded once
  EXPECT_EQ(s.value(), static_cast<double>(n) + std::ldexp(static_cast<double>(n), -52));
  frag::ExactSum c;
  for (int i = 0; i < n; ++i) {
    c.add(x);
    c.add(1e20);
    c.add(1e-12);
    c.add(-x);
    c.add(-1e20);
  }
  EXPECT_EQ(c.value(), frag::exact_sum(std::vector<double>(static_cast<std::size_t>(n), 1e-12)));
  frag::ExactSum a, b;  // partial sums over folds, merged
  for (int i = 0; i < n; ++i) (i % 2 ? a : b).add(i % 3 ? 0.375 : -0.125);
  a += b;
  double expect = 0;
  for (int i = 0; i < n; ++i) expect += i % 3 ? 0.375 : -0.125;  // exact in a double (multiples of 1/8, small)
  EXPECT_EQ(a.value(), expect);
}
