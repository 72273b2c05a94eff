#pragma once
// Shared helpers of the subgrid tests: a seeded GSL generator, the one-sample
// Kolmogorov-Smirnov test, and synthetic samples.
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace sgtest {

struct Rng {
  gsl_rng* r;
  explicit Rng(unsigned long seed) : r(gsl_rng_alloc(gsl_rng_mt19937)) { gsl_rng_set(r, seed); }
  ~Rng() { gsl_rng_free(r); }
  Rng(const Rng&) = delete;
  double uniform() { return gsl_rng_uniform(r); }
  double gaussian(double s) { return gsl_ran_gaussian(r, s); }
};

// KS statistic D_n of a sample against a continuous CDF.
inline double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - i / n, (i + 1) / n - f});
  }
  return d;
}

// P(D > d) for a sample of n under the null (Kolmogorov distribution with
// Stephens' small-sample correction, as in Numerical Recipes' probks).
inline double ks_pvalue(double d, std::size_t n) {
  const double en = std::sqrt(static_cast<double>(n));
  const double lambda = (en + 0.12 + 0.11 / en) * d;
  if (lambda < 0.2) return 1.0;
  double sum = 0, sign = 1;
  for (int j = 1; j <= 100; ++j) {
    const double term = sign * std::exp(-2.0 * j * j * lambda * lambda);
    sum += term;
    if (std::abs(term) < 1e-12 * std::abs(sum)) break;
    sign = -sign;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

// Pure power law p(x) ~ x^-alpha above x_min (no upper bound), by inverse CDF.
inline std::vector<double> power_law_sample(Rng& g, double alpha, double x_min, std::size_t n) {
  std::vector<double> x(n);
  for (auto& v : x) v = x_min * std::pow(1.0 - g.uniform(), -1.0 / (alpha - 1.0));
  return x;
}

}  // namespace sgtest
