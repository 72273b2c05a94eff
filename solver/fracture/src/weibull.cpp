// Weibull factors on the fracture strain: see solver/weibull.h.
#include "solver/weibull.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sf_gamma.h>

#include <cmath>
#include <memory>
#include <vector>

#include "frag/error.h"

namespace frag::fracture {

double weibull_mean(const WeibullParams& p) { return p.cutoff + p.scale * gsl_sf_gamma(1 + 1 / p.shape); }

double weibull_variance(const WeibullParams& p) {
  double g1 = gsl_sf_gamma(1 + 1 / p.shape), g2 = gsl_sf_gamma(1 + 2 / p.shape);
  return p.scale * p.scale * (g2 - g1 * g1);
}

static double scale_for(const WeibullParams& p, double volume) {
  if (!p.volume_scaling) return p.scale;
  return p.scale * std::pow(p.reference_volume / volume, 1 / p.shape);
}

double weibull_cdf(const WeibullParams& p, double f, double volume) {
  if (f <= p.cutoff) return 0;
  return 1 - std::exp(-std::pow((f - p.cutoff) / scale_for(p, volume), p.shape));
}

void weibull_factors(const WeibullParams& p, std::uint64_t seed, std::span<const std::int64_t> id,
                     std::span<const double> volume, std::int64_t max_id, std::span<double> factor) {
  if (!(p.shape > 0) || !(p.scale > 0) || !(p.cutoff >= 0))
    throw input_error("[fracture] Weibull parameters: shape and scale must be positive and the cut-off not negative");
  if (p.volume_scaling && !(p.reference_volume > 0))
    throw input_error("[fracture] weibull_reference_volume must be positive");
  // One draw per global id, in id order: the unit variates u[id] do not depend on
  // which elements this process holds nor on their order.
  std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng(gsl_rng_alloc(gsl_rng_mt19937), &gsl_rng_free);
  gsl_rng_set(rng.get(), static_cast<unsigned long>(seed));
  std::vector<double> u(static_cast<std::size_t>(max_id));
  for (auto& x : u) x = gsl_rng_uniform_pos(rng.get());  // in (0, 1)
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (id[i] < 0 || id[i] >= max_id) throw Error(ExitCode::internal, "weibull_factors: element id out of range");
    double lam = scale_for(p, p.volume_scaling ? volume[i] : 1.0);
    // Inverse of F: f = f0 + lambda (-ln(1 - u))^(1/k).
    factor[i] = p.cutoff + lam * std::pow(-std::log1p(-u[static_cast<std::size_t>(id[i])]), 1 / p.shape);
  }
}

// Face factors: weibull_factors over face ids, the area in the place of the
// volume (the weakest-link formula is the same with the measure of the face).
namespace {
WeibullParams as_volume_params(const FaceWeibullParams& p) {
  WeibullParams q = p.weibull;
  q.volume_scaling = p.area_scaling;
  q.reference_volume = p.reference_area;
  return q;
}
}  // namespace

std::uint64_t face_stream_seed(std::uint64_t seed) {
  // MT19937 takes the low 32 bits of its seed: change them (the 32-bit golden ratio).
  return seed ^ 0x9E3779B9ull;
}

double weibull_face_cdf(const FaceWeibullParams& p, double f, double area) {
  return weibull_cdf(as_volume_params(p), f, area);
}

void weibull_face_factors(const FaceWeibullParams& p, std::uint64_t seed, std::span<const std::int64_t> face_id,
                          std::span<const double> area, std::int64_t max_face_id, std::span<double> factor) {
  if (p.area_scaling && !(p.reference_area > 0)) throw input_error("[cracks] flaw_reference_area must be positive");
  weibull_factors(as_volume_params(p), face_stream_seed(seed), face_id, area, max_face_id, factor);
}

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// A standard normal for lattice node (i, j, k) of stream `seed` (Box-Muller on two hashed uniforms).
double lattice_normal(std::uint64_t seed, std::int64_t i, std::int64_t j, std::int64_t k) {
  std::uint64_t h = splitmix64(seed ^ 0x5851F42D4C957F2Dull);
  h = splitmix64(h ^ static_cast<std::uint64_t>(i));
  h = splitmix64(h ^ static_cast<std::uint64_t>(j));
  h = splitmix64(h ^ static_cast<std::uint64_t>(k));
  const std::uint64_t h2 = splitmix64(h);
  const double u1 = (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;  // in (0, 1)
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}
}  // namespace

void weibull_field_factors(const WeibullParams& p, std::uint64_t seed, std::span<const double> points, double ell,
                           std::span<double> factor) {
  if (!(p.shape > 0) || !(p.scale > 0) || !(p.cutoff >= 0))
    throw input_error("[fracture] Weibull parameters: shape and scale must be positive and the cut-off not negative");
  if (!(ell > 0) || !std::isfinite(ell)) throw input_error("[fracture] flaw_correlation_length must be positive");
  if (points.size() != 3 * factor.size()) throw Error(ExitCode::internal, "weibull_field_factors: 3 coordinates per point");
  const std::uint64_t s = face_stream_seed(seed);
#pragma omp parallel for schedule(static) if (factor.size() > 4096)
  for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(factor.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    std::int64_t c[3];
    double t[3];
    for (int q = 0; q < 3; ++q) {
      const double x = points[3 * i + static_cast<std::size_t>(q)] / ell, fl = std::floor(x);
      c[q] = static_cast<std::int64_t>(fl);
      t[q] = x - fl;
    }
    double g = 0, w2 = 0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) {
          const double w = (a ? t[0] : 1 - t[0]) * (b ? t[1] : 1 - t[1]) * (d ? t[2] : 1 - t[2]);
          if (w == 0) continue;
          g += w * lattice_normal(s, c[0] + a, c[1] + b, c[2] + d);
          w2 += w * w;
        }
    g /= std::sqrt(w2);
    // -ln(1 - Phi(g)) = -ln(erfc(g / sqrt 2) / 2), accurate in both tails
    const double e = -std::log(0.5 * std::erfc(g / std::sqrt(2.0)));
    factor[i] = p.cutoff + p.scale * std::pow(e, 1 / p.shape);
  }
}

}  // namespace frag::fracture
