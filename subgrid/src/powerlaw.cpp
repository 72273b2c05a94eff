#include "subgrid/powerlaw.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "subgrid/pileup.h"

namespace frag::subgrid {
namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kCoarseCandidates = 500;  // beyond all_candidates: a coarse grid of this many, then refine

// Finite positive values, sorted ascending.
std::vector<double> usable_sorted(std::span<const double> x) {
  std::vector<double> s;
  s.reserve(x.size());
  for (double v : x)
    if (std::isfinite(v) && v > 0) s.push_back(v);
  std::sort(s.begin(), s.end());
  return s;
}

// KS distance of the sorted tail s[i..n) (logs ls) against the law (alpha, s[i]);
// stops early once the distance exceeds `stop` (the result is then > stop).
double ks_tail(const std::vector<double>& s, const std::vector<double>& ls, std::size_t i, double alpha,
               double stop) {
  const std::size_t n = s.size();
  const double nt = static_cast<double>(n - i);
  const double l0 = ls[i];
  double d = 0;
  std::size_t j = i;
  while (j < n) {
    std::size_t k = j + 1;
    while (k < n && s[k] == s[j]) ++k;
    const double f = -std::expm1((1.0 - alpha) * (ls[j] - l0));  // 1 - (x/m_lo)^(1-alpha)
    const double before = static_cast<double>(j - i) / nt, after = static_cast<double>(k - i) / nt;
    d = std::max(d, std::max(std::abs(f - before), std::abs(after - f)));
    if (d > stop) return d;
    j = k;
  }
  return d;
}
}  // namespace

PowerLawFit fit_power_law_above(std::span<const double> x, double m_lo) {
  PowerLawFit f;
  f.m_lo = m_lo;
  double sum = 0;
  std::size_t n = 0;
  for (double v : x) {
    if (!std::isfinite(v) || !(v > 0)) continue;
    ++f.n_total;
    if (v >= m_lo) {
      sum += std::log(v / m_lo);
      ++n;
    }
  }
  f.n_tail = n;
  if (n < 2 || !(sum > 0) || !(m_lo > 0)) {
    f.alpha = f.alpha_se = f.b = f.ks_distance = nan;
    return f;
  }
  f.alpha = 1.0 + static_cast<double>(n) / sum;
  f.alpha_se = (f.alpha - 1.0) / std::sqrt(static_cast<double>(n));
  f.b = f.alpha - 1.0;
  f.ks_distance = ks_distance_power_law(x, f.alpha, m_lo);
  return f;
}

double ks_distance_power_law(std::span<const double> x, double alpha, double m_lo) {
  std::vector<double> s;
  for (double v : x)
    if (std::isfinite(v) && v >= m_lo && v > 0) s.push_back(v);
  if (s.empty()) return nan;
  std::sort(s.begin(), s.end());
  std::vector<double> ls(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) ls[i] = std::log(s[i]);
  const double l0 = std::log(m_lo);  // the tail starts at m_lo, which need not be a sample value
  const double nt = static_cast<double>(s.size());
  double d = 0;
  std::size_t j = 0;
  while (j < s.size()) {
    std::size_t k = j + 1;
    while (k < s.size() && s[k] == s[j]) ++k;
    const double f = -std::expm1((1.0 - alpha) * (ls[j] - l0));
    d = std::max(d, std::max(std::abs(f - j / nt), std::abs(k / nt - f)));
    j = k;
  }
  return d;
}

PowerLawFit fit_power_law(std::span<const double> x, std::size_t min_tail, std::size_t all_candidates) {
  min_tail = std::max<std::size_t>(min_tail, 2);
  const std::vector<double> s = usable_sorted(x);
  const std::size_t n = s.size();
  PowerLawFit best;
  best.n_total = n;
  best.alpha = best.alpha_se = best.b = best.ks_distance = best.m_lo = nan;
  if (n < min_tail) return best;
  std::vector<double> ls(n), suffix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) ls[i] = std::log(s[i]);
  // suffix[i] = sum of ln s[j] for j >= i, summed from the top (largest) down.
  for (std::size_t i = n; i-- > 0;) suffix[i] = suffix[i + 1] + ls[i];
  // Candidate lower bounds: the distinct values with at least min_tail values at or above.
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i + min_tail <= n; ++i)
    if (i == 0 || s[i] != s[i - 1]) cand.push_back(i);
  double best_d = std::numeric_limits<double>::infinity();
  std::size_t best_k = 0;
  auto try_candidate = [&](std::size_t k) {
    const std::size_t i = cand[k];
    const double nt = static_cast<double>(n - i);
    const double denom = suffix[i] - nt * ls[i];  // sum ln(x / m_lo) over the tail
    if (!(denom > 0)) return;
    const double alpha = 1.0 + nt / denom;
    const double d = ks_tail(s, ls, i, alpha, best_d);
    if (d < best_d || (d == best_d && k < best_k)) {
      best_d = d;
      best_k = k;
      best.alpha = alpha;
      best.m_lo = s[i];
      best.n_tail = n - i;
      best.ks_distance = d;
    }
  };
  if (cand.size() <= std::max(all_candidates, kCoarseCandidates)) {
    for (std::size_t k = 0; k < cand.size(); ++k) try_candidate(k);
  } else {
    // Coarse scan on an even grid in rank, then every candidate between the best one's neighbours.
    const std::size_t step = (cand.size() + kCoarseCandidates - 1) / kCoarseCandidates;
    for (std::size_t k = 0; k < cand.size(); k += step) try_candidate(k);
    const std::size_t c = best_k, lo = c >= step ? c - step + 1 : 0, hi = std::min(cand.size(), c + step);
    for (std::size_t k = lo; k < hi; ++k)
      if (k != c) try_candidate(k);
  }
  if (best.n_tail == 0) return best;
  best.alpha_se = (best.alpha - 1.0) / std::sqrt(static_cast<double>(best.n_tail));
  best.b = best.alpha - 1.0;
  return best;
}

double TruncatedPowerLaw::cdf(double m) const {
  if (m <= m_min) return 0.0;
  if (m >= m_max) return 1.0;
  const double beta = alpha - 1.0;
  // (1 - (m/m_min)^-beta) / (1 - (m_max/m_min)^-beta), with expm1 for small ranges.
  return std::expm1(-beta * std::log(m / m_min)) / std::expm1(-beta * std::log(m_max / m_min));
}

double TruncatedPowerLaw::quantile(double u) const {
  const double beta = alpha - 1.0;
  // t = 1 - rho with rho = (m_min/m_max)^beta; m = m_min (1 - u t)^(-1/beta).
  const double t = -std::expm1(beta * std::log(m_min / m_max));
  const double m = m_min * std::exp(-std::log1p(-u * t) / beta);
  return std::clamp(m, m_min, m_max);
}

double median_lower_bound(double alpha, double m0, double m_max) {
  if (!(alpha > 1) || !(m0 > 0) || !(m0 < m_max) || !std::isfinite(alpha) || !std::isfinite(m_max)) return nan;
  const double beta = alpha - 1.0;
  const double r = std::exp(beta * std::log(m0 / m_max));  // (m0/m_max)^beta in (0, 1)
  return m0 * std::exp(-std::log(2.0 - r) / beta);
}

void sample_truncated(const TruncatedPowerLaw& law, std::span<const double> u, std::span<double> out) {
  for (std::size_t i = 0; i < u.size() && i < out.size(); ++i) out[i] = law.quantile(u[i]);
}

// ---- pile-up ---------------------------------------------------------------

PileUp pileup_measure(std::span<const double> masses, double element_mass, const PowerLawFit& fit) {
  PileUp p;
  const double lo = 0.5 * element_mass, hi = 2.0 * element_mass;
  for (double m : masses)
    if (m >= lo && m <= hi) p.observed += 1;
  const auto ncum = [&](double m) { return static_cast<double>(fit.n_tail) * std::pow(m / fit.m_lo, -fit.b); };
  p.predicted = ncum(lo) - ncum(hi);
  if (!std::isfinite(p.predicted)) {
    p.ratio = nan;
  } else if (p.predicted > 0) {
    p.ratio = p.observed / p.predicted;
  } else {
    p.ratio = p.observed > 0 ? std::numeric_limits<double>::infinity() : nan;
  }
  return p;
}

PileUp pileup_measure(std::span<const double> masses, double element_mass, std::size_t min_tail,
                      PowerLawFit* fit_out) {
  std::vector<double> above;
  for (double m : masses)
    if (m > 2.0 * element_mass) above.push_back(m);
  const PowerLawFit fit = fit_power_law(above, min_tail);
  if (fit_out) *fit_out = fit;
  if (fit.n_tail == 0 || !std::isfinite(fit.alpha)) {
    PileUp p;
    for (double m : masses)
      if (m >= 0.5 * element_mass && m <= 2.0 * element_mass) p.observed += 1;
    p.predicted = nan;
    p.ratio = nan;
    return p;
  }
  return pileup_measure(masses, element_mass, fit);
}

}  // namespace frag::subgrid
