#pragma once
// Continuous power laws: the maximum-likelihood fit with the lower bound chosen
// by the Kolmogorov-Smirnov distance (Clauset, Shalizi & Newman 2009, SIAM
// Review 51, 661, sections 3.1 and 3.3), and the truncated power law that the
// sub-grid split draws from. Pure functions, no I/O.
//
// Conventions: the density is p(m) ~ m^(-alpha); the cumulative count falls as
// N(>m) ~ m^(-b) with b = alpha - 1 (the "cumulative slope").
#include <cstddef>
#include <span>
#include <vector>

namespace frag::subgrid {

struct PowerLawFit {
  double alpha = 0;        // density exponent (MLE) [-]
  double alpha_se = 0;     // its standard error (alpha - 1) / sqrt(n_tail) [-]
  double b = 0;            // cumulative slope alpha - 1 [-]; its standard error is alpha_se
  double m_lo = 0;         // lower bound of the power-law range [same unit as the sample]
  double ks_distance = 0;  // KS distance between the tail's empirical CDF and the fit [-]
  std::size_t n_tail = 0;  // sample values >= m_lo used in the fit [count]
  std::size_t n_total = 0; // finite positive sample values offered [count]
};

// MLE of alpha above a given lower bound m_lo (Clauset et al. eq. 3.1):
// alpha = 1 + n / sum ln(x_i / m_lo) over the x_i >= m_lo. Needs at least two
// values >= m_lo, not all equal to m_lo; otherwise n_tail is set and alpha is NaN.
PowerLawFit fit_power_law_above(std::span<const double> x, double m_lo);

// Full fit: every distinct sample value with at least `min_tail` values at or
// above it is tried as m_lo; the one whose fit has the smallest KS distance
// D = max |S(x) - P(x)| (S the tail's empirical CDF, P(x) = 1 - (x/m_lo)^(1-alpha))
// wins (ties: the smaller m_lo, more data). Non-finite and non-positive values are
// ignored. With fewer than `min_tail` (at least 2) usable values alpha is NaN and
// n_tail = 0: the caller reports "too few fragments". Cost O(n k) for k candidates:
// with more than `all_candidates` candidates, 500 evenly spaced in rank are tried first, then
// every candidate between the best one's neighbours on that grid (the KS distance
// varies slowly with the bound; a large sample keeps the search affordable).
PowerLawFit fit_power_law(std::span<const double> x, std::size_t min_tail, std::size_t all_candidates = 1000);

// KS distance between the values of x at or above fit.m_lo and the fitted law.
double ks_distance_power_law(std::span<const double> x, double alpha, double m_lo);

// A power law p(m) ~ m^(-alpha) truncated to [m_min, m_max], alpha > 1.
struct TruncatedPowerLaw {
  double alpha = 2;   // density exponent [-]
  double m_min = 0;   // lower bound [kg]
  double m_max = 0;   // upper bound [kg]

  // CDF F(m) = (1 - (m/m_min)^(-beta)) / (1 - (m_max/m_min)^(-beta)), beta = alpha - 1.
  double cdf(double m) const;
  // Inverse CDF: m = m_min (1 - u (1 - (m_min/m_max)^beta))^(-1/beta), u in [0, 1).
  double quantile(double u) const;
};

// The lower bound that makes the median of ln m (equivalently, since ln is
// monotone, the median of m) equal to ln m0 for a law on [m_min, m_max], alpha > 1,
// 0 < m0 < m_max. Derivation: with beta = alpha - 1 the CDF is
//   F(m) = (m_min^-beta - m^-beta) / (m_min^-beta - m_max^-beta).
// F(m0) = 1/2 gives 2 (m_min^-beta - m0^-beta) = m_min^-beta - m_max^-beta, so
//   m_min^-beta = 2 m0^-beta - m_max^-beta,
//   m_min = m0 (2 - (m0/m_max)^beta)^(-1/beta),
// the last form free of overflow for large beta. Since 0 < (m0/m_max)^beta < 1 the
// bracket lies in (1, 2): a solution always exists, and m0 2^(-1/beta) < m_min < m0
// (m_min -> m0 2^(-1/beta) as m_max -> infinity, -> m0 as m0 -> m_max).
// (For alpha = 1, the log-uniform law, the same condition gives m_min = m0^2/m_max;
// alpha <= 1 is refused by the caller.) Returns NaN when the preconditions fail.
double median_lower_bound(double alpha, double m0, double m_max);

// Fills out[i] = law.quantile(u[i]) (u uniform in [0, 1) gives draws of the law).
void sample_truncated(const TruncatedPowerLaw& law, std::span<const double> u, std::span<double> out);

}  // namespace frag::subgrid
