// Maximum-likelihood fits, KS distances and the pile-up measure (see fits.h).
#include "stats/fits.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace frag::stats {

namespace {

// Effective number of independent pieces, (sum w)^2 / sum w^2.
double effective_count(double w_sum, double w2_sum) { return w2_sum > 0 ? w_sum * w_sum / w2_sum : 0.0; }

struct Sorted {
  std::vector<double> m;  // increasing [kg]
  std::vector<double> w;  // weights in the same order [count]
};
Sorted sorted_at_least(const Population& p, double m_lo) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.mass[i] >= m_lo && p.weight[i] > 0) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return p.mass[a] < p.mass[b]; });
  Sorted s;
  for (std::size_t i : idx) {
    s.m.push_back(p.mass[i]);
    s.w.push_back(p.weight[i]);
  }
  return s;
}

// KS distance between the weighted empirical CDF of s (from index `from`) and
// the power-law CDF 1 - (m/m_lo)^(1-alpha).
double ks_to_power_law(const Sorted& s, std::size_t from, double m_lo, double alpha) {
  double W = 0;
  for (std::size_t j = from; j < s.m.size(); ++j) W += s.w[j];
  double c = 0, d = 0;
  for (std::size_t j = from; j < s.m.size();) {
    const double mj = s.m[j];
    const double model = 1 - std::pow(mj / m_lo, 1 - alpha);
    d = std::max(d, std::abs(model - c / W));  // just below mj
    while (j < s.m.size() && s.m[j] == mj) c += s.w[j++];
    d = std::max(d, std::abs(model - c / W));  // at mj
  }
  return d;
}

PowerLawFit power_law_on(const Sorted& s, std::size_t from, double m_lo) {
  PowerLawFit f;
  f.lower = m_lo;
  double W = 0, W2 = 0, L = 0;
  for (std::size_t j = from; j < s.m.size(); ++j) {
    W += s.w[j];
    W2 += s.w[j] * s.w[j];
    L += s.w[j] * std::log(s.m[j] / m_lo);
  }
  f.n_used = W;
  f.n_eff = effective_count(W, W2);
  if (f.n_eff < 2 || !(L > 0)) {
    f.note = "fewer than 2 pieces above the lower mass, or all at it";
    return f;
  }
  f.alpha = 1 + W / L;
  f.b = f.alpha - 1;
  f.alpha_se = f.b / std::sqrt(f.n_eff);
  f.b_se = f.alpha_se;
  f.ks = ks_to_power_law(s, from, m_lo, f.alpha);
  f.ok = true;
  return f;
}

}  // namespace

// ---- Mott ----

MottFit fit_mott(const Population& p, double m_lo) {
  MottFit f;
  f.lower = m_lo;
  const double s_lo = std::sqrt(std::max(m_lo, 0.0));
  double W = 0, W2 = 0, S = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.mass[i] < m_lo || !(p.weight[i] > 0)) continue;
    W += p.weight[i];
    W2 += p.weight[i] * p.weight[i];
    S += p.weight[i] * (std::sqrt(p.mass[i]) - s_lo);
  }
  f.n_used = W;
  f.n_eff = effective_count(W, W2);
  if (f.n_eff < 2 || !(S > 0)) {
    f.note = "fewer than 2 pieces above the lower mass, or all at it";
    return f;
  }
  const double lambda = W / S;  // 1/sqrt(mu) [kg^-1/2]
  f.mu = 1 / (lambda * lambda);
  f.mu_se = 2 * f.mu / std::sqrt(f.n_eff);
  f.n0 = W * std::exp(lambda * s_lo);
  f.log_likelihood = mott_log_likelihood(p, m_lo, f.mu);
  f.ok = true;
  return f;
}

double mott_log_likelihood(const Population& p, double m_lo, double mu) {
  // density of m >= m_lo: exp(-(sqrt(m) - s_lo)/sqrt(mu)) / (2 sqrt(mu m))
  const double s_lo = std::sqrt(std::max(m_lo, 0.0)), smu = std::sqrt(mu);
  double l = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.mass[i] < m_lo || !(p.weight[i] > 0)) continue;
    const double s = std::sqrt(p.mass[i]);
    l += p.weight[i] * (-(s - s_lo) / smu - std::log(2 * smu * s));
  }
  return l;
}

double mott_n_above(const MottFit& f, double m) { return f.n0 * std::exp(-std::sqrt(m / f.mu)); }

// ---- power law ----

PowerLawFit fit_power_law(const Population& p, double m_lo) {
  if (!(m_lo > 0)) {
    PowerLawFit f;
    f.note = "the lower mass of a power law must be positive";
    return f;
  }
  return power_law_on(sorted_at_least(p, m_lo), 0, m_lo);
}

PowerLawFit fit_power_law_csn(const Population& p, double min_lower, std::size_t min_tail) {
  const Sorted s = sorted_at_least(p, std::max(min_lower, std::numeric_limits<double>::min()));
  PowerLawFit best;
  best.note = "no candidate lower mass leaves enough pieces above it";
  best.ks = std::numeric_limits<double>::infinity();
  // Candidates: the distinct masses that leave at least min_tail pieces above
  // (at most ~256 of them, evenly by index: the KS minimum is broad).
  std::vector<std::size_t> starts;
  for (std::size_t j = 0; j < s.m.size(); ++j)
    if ((j == 0 || s.m[j] != s.m[j - 1]) && s.m.size() - j >= std::max<std::size_t>(min_tail, 2)) starts.push_back(j);
  const std::size_t stride = std::max<std::size_t>(1, starts.size() / 256);
  for (std::size_t c = 0; c < starts.size(); c += stride) {
    const std::size_t j = starts[c];
    PowerLawFit f = power_law_on(s, j, s.m[j]);
    if (f.ok && f.ks < best.ks) best = f;
  }
  if (!best.ok) best.ks = 0;
  return best;
}

double power_law_n_above(const PowerLawFit& f, double m) { return f.n_used * std::pow(m / f.lower, -f.b); }

// ---- distances ----

double kolmogorov_q(double lambda) {
  if (lambda < 0.2) return 1.0;
  double sum = 0, sign = 1;
  for (int j = 1; j <= 100; ++j) {
    const double t = sign * std::exp(-2.0 * j * j * lambda * lambda);
    sum += t;
    if (std::abs(t) < 1e-12 * std::abs(sum)) break;
    sign = -sign;
  }
  return std::clamp(2 * sum, 0.0, 1.0);
}

KsResult ks_distance(const Population& a, const Population& b, double m_lo) {
  KsResult r;
  const Sorted sa = sorted_at_least(a, m_lo), sb = sorted_at_least(b, m_lo);
  double Wa = 0, Wa2 = 0, Wb = 0, Wb2 = 0;
  for (double w : sa.w) Wa += w, Wa2 += w * w;
  for (double w : sb.w) Wb += w, Wb2 += w * w;
  r.n_a = effective_count(Wa, Wa2);
  r.n_b = effective_count(Wb, Wb2);
  if (Wa <= 0 || Wb <= 0) return r;
  std::size_t i = 0, j = 0;
  double ca = 0, cb = 0;
  while (i < sa.m.size() || j < sb.m.size()) {
    const double m = std::min(i < sa.m.size() ? sa.m[i] : INFINITY, j < sb.m.size() ? sb.m[j] : INFINITY);
    while (i < sa.m.size() && sa.m[i] == m) ca += sa.w[i++];
    while (j < sb.m.size() && sb.m[j] == m) cb += sb.w[j++];
    const double d = std::abs(ca / Wa - cb / Wb);
    if (d > r.d) {
      r.d = d;
      r.at_mass = m;
    }
  }
  const double n = r.n_a * r.n_b / (r.n_a + r.n_b), sn = std::sqrt(n);
  r.p_value = kolmogorov_q((sn + 0.12 + 0.11 / sn) * r.d);
  r.ok = true;
  return r;
}

TopRatio top_log_ratio(const Population& a, const Population& b, int n) {
  const RankCurve ra = top_n(a, n), rb = top_n(b, n);
  TopRatio t;
  t.ranks = static_cast<int>(std::min(ra.mass.size(), rb.mass.size()));
  double s = 0;
  for (int r = 0; r < t.ranks; ++r) s += std::log(ra.mass[r] / rb.mass[r]);
  t.mean_ln_ratio = t.ranks ? s / t.ranks : 0.0;
  return t;
}

// ---- pile-up ----

PileUp pile_up(const Population& p, double element_mass, double fit_factor) {
  PileUp u;
  u.element_mass = element_mass;
  if (!(element_mass > 0) || !(fit_factor >= 2)) {
    u.note = "needs a positive element mass and a fit bound of at least 2 element masses";
    return u;
  }
  const double lo = element_mass / 2, hi = 2 * element_mass, m_fit = fit_factor * element_mass;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.mass[i] >= lo && p.mass[i] < hi) u.observed += p.weight[i];
  u.fit = fit_power_law(p, m_fit);
  if (!u.fit.ok) {
    u.note = "power law above " + std::to_string(fit_factor) + " element masses: " + u.fit.note;
    return u;
  }
  u.predicted = u.fit.n_used * (std::pow(lo / m_fit, -u.fit.b) - std::pow(hi / m_fit, -u.fit.b));
  u.ratio = u.predicted > 0 ? u.observed / u.predicted : 0.0;
  u.ok = u.predicted > 0;
  return u;
}

}  // namespace frag::stats
