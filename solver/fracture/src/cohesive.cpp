// Cohesive law on an opened face. See solver/cohesive.h.
#include "solver/cohesive.h"

#include <cmath>
#include <numbers>
#include <string>

#include "frag/error.h"

namespace frag::fracture {

CohesiveState cohesive_insert(const CohesiveParams& p, double tn, double ts1, double ts2) {
  if (!(p.fracture_energy > 0)) throw input_error("[cracks] fracture_energy (G_c) must be positive");
  if (!(p.shear_weight >= 0)) throw input_error("[cracks] shear_weight (beta) must not be negative");
  const double b = p.shear_weight;
  const double n = tn > 0 ? tn : 0.0;
  const double s2 = ts1 * ts1 + ts2 * ts2;
  const double sig = b > 0 ? std::sqrt(n * n + s2 / (b * b)) : n;
  if (!(sig > 0) || !std::isfinite(sig))
    throw input_error("[cracks] a face breaks with effective traction " + std::to_string(sig) +
                      " Pa: it must be positive and finite");
  CohesiveState s;
  s.sigma_c = sig;
  s.delta_c = 2 * p.fracture_energy / sig;
  s.t0[0] = n;
  s.t0[1] = b > 0 ? ts1 : 0.0;
  s.t0[2] = b > 0 ? ts2 : 0.0;
  return s;
}

double cohesive_effective_opening(const CohesiveParams& p, const double d[3]) {
  const double n = d[0] > 0 ? d[0] : 0.0, b = p.shear_weight;
  return std::sqrt(n * n + b * b * (d[1] * d[1] + d[2] * d[2]));
}

namespace {
double envelope(const CohesiveState& s, double d) { return d < s.delta_c ? s.sigma_c * (1 - d / s.delta_c) : 0.0; }
// Work per area along the envelope from 0 to d.
double envelope_work(const CohesiveState& s, double d) {
  return d < s.delta_c ? s.sigma_c * d * (1 - 0.5 * d / s.delta_c) : 0.5 * s.sigma_c * s.delta_c;
}
// Unloading slope at d_max = dm > 0 with envelope traction td there.
double slope(const CohesiveState& s, double dm, double td) {
  const double k = td / dm;
  return s.k_max > 0 && k > s.k_max ? s.k_max : k;
}
// Effective traction on the unloading branch from d_max = dm at d <= dm: the
// line to the origin of slope k.
double unloading(const CohesiveState& s, double dm, double td, double d) { return slope(s, dm, td) * d; }
}  // namespace

CohesiveUpdate cohesive_update(const CohesiveParams& p, CohesiveState& s, const double d[3], double T[3]) {
  CohesiveUpdate u;
  const double deff = cohesive_effective_opening(p, d);
  u.deff = deff;
  if (deff > s.delta_max) {
    s.delta_max = deff;
    const double td = envelope(s, deff);
    s.dissipated = envelope_work(s, deff) - 0.5 * slope(s, deff, td) * deff * deff;
  }
  // After the update d_max >= deff: the stored energy on the unloading line of d_max.
  if (s.delta_max > 0) {
    u.slope = slope(s, s.delta_max, envelope(s, s.delta_max));
    u.stored = 0.5 * u.slope * deff * deff;
  }
  if (!(deff > 0)) {
    // Zero effective opening: the traction at insertion while the face has not
    // opened yet (time continuity); once opened, the origin of the unloading line.
    const bool fresh = s.delta_max == 0 && d[0] >= 0;
    for (int k = 0; k < 3; ++k) T[k] = fresh ? s.t0[k] : 0.0;
    u.teff = fresh ? s.sigma_c : 0.0;
    return u;
  }
  // On the envelope when loading, on the unloading branch when below d_max.
  const double t = deff >= s.delta_max ? envelope(s, deff) : unloading(s, s.delta_max, envelope(s, s.delta_max), deff);
  const double r = t / deff, b2 = p.shear_weight * p.shear_weight;
  T[0] = d[0] > 0 ? r * d[0] : 0.0;
  T[1] = r * b2 * d[1];
  T[2] = r * b2 * d[2];
  u.teff = t;
  return u;
}

double cohesive_traction(const CohesiveParams& p, CohesiveState& s, const double d[3], double T[3]) {
  return cohesive_update(p, s, d, T).teff;
}

double cohesive_stored_energy(const CohesiveParams& p, const CohesiveState& s, const double d[3]) {
  if (!(s.delta_max > 0)) return 0;
  const double deff = cohesive_effective_opening(p, d);
  const double dm = deff > s.delta_max ? deff : s.delta_max;  // as if the traction call had seen this opening
  return 0.5 * slope(s, dm, envelope(s, dm)) * deff * deff;
}

double cohesive_unloading_slope(const CohesiveState& s) {
  if (!(s.delta_max > 0)) return 0;
  return slope(s, s.delta_max, envelope(s, s.delta_max));
}

ElasticConstants elastic_constants(double G, double rho, double c0) {
  if (!(G > 0) || !(rho > 0) || !(c0 > 0))
    throw input_error("[cracks] shear modulus, density and bulk sound speed must be positive to derive E and nu");
  ElasticConstants e;
  e.bulk = rho * c0 * c0;
  e.young = 9 * e.bulk * G / (3 * e.bulk + G);
  e.poisson = (3 * e.bulk - 2 * G) / (2 * (3 * e.bulk + G));
  return e;
}

double fracture_energy_from_toughness(double K_f, const ElasticConstants& el) {
  return K_f * K_f / el.plane_strain_young();
}

double cohesive_zone_length(const ElasticConstants& el, double G_c, double sigma_c) {
  return std::numbers::pi / 8 * el.plane_strain_young() * G_c / (sigma_c * sigma_c);
}

}  // namespace frag::fracture
