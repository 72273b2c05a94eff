// Spray zones, speed against mass, mass balance (see spray.h).
#include "stats/spray.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "frag/error.h"

namespace frag::stats {

std::vector<double> polar_angles_deg(std::span<const double> v) {
  std::vector<double> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double vx = v[3 * i], vy = v[3 * i + 1], vz = v[3 * i + 2];
    const double r = std::hypot(vx, vy);
    out[i] = (r == 0 && vz == 0) ? 90.0 : std::atan2(r, vz) * 180.0 / units::pi;
  }
  return out;
}

std::vector<double> speeds(std::span<const double> v) {
  std::vector<double> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
  return out;
}

Spray spray_zones(std::span<const double> polar_deg, const Population& p, double width_deg) {
  if (polar_deg.size() != p.size()) throw input_error("spray: one polar angle per piece expected");
  const double nz = 180.0 / width_deg;
  if (!(width_deg > 0) || std::abs(nz - std::round(nz)) > 1e-9 * nz)
    throw input_error("spray: the polar zone width " + std::to_string(width_deg) + " deg must divide 180 deg");
  const int n = static_cast<int>(std::round(nz));
  Spray s;
  for (int k = 0; k < n; ++k) {
    s.lo_deg.push_back(k * width_deg);
    s.hi_deg.push_back((k + 1) * width_deg);
  }
  s.number.assign(n, 0);
  s.mass.assign(n, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int k = std::clamp(static_cast<int>(std::floor(polar_deg[i] / width_deg)), 0, n - 1);  // 180 deg in the last zone
    s.number[k] += p.weight[i];
    s.mass[k] += p.weight[i] * p.mass[i];
  }
  return s;
}

VelocityByMass velocity_by_mass(const Population& p, std::span<const double> speed, int bins_per_decade) {
  if (speed.size() != p.size()) throw input_error("velocity by mass: one speed per piece expected");
  VelocityByMass v;
  double lo = INFINITY, hi = 0;
  for (double m : p.mass)
    if (m > 0) lo = std::min(lo, m), hi = std::max(hi, m);
  if (!(hi > 0) || bins_per_decade < 1) return v;
  const double e0 = std::floor(std::log10(lo) * bins_per_decade), e1 = std::floor(std::log10(hi) * bins_per_decade);
  const int n = static_cast<int>(e1 - e0) + 1;
  for (int k = 0; k < n; ++k) {
    v.mass_lo.push_back(std::pow(10.0, (e0 + k) / bins_per_decade));
    v.mass_hi.push_back(std::pow(10.0, (e0 + k + 1) / bins_per_decade));
  }
  v.number.assign(n, 0);
  v.mean_speed.assign(n, 0);
  v.min_speed.assign(n, INFINITY);
  v.max_speed.assign(n, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.mass[i] > 0)) continue;
    const int k = std::clamp(static_cast<int>(std::floor(std::log10(p.mass[i]) * bins_per_decade) - e0), 0, n - 1);
    v.number[k] += p.weight[i];
    v.mean_speed[k] += p.weight[i] * speed[i];
    v.min_speed[k] = std::min(v.min_speed[k], speed[i]);
    v.max_speed[k] = std::max(v.max_speed[k], speed[i]);
  }
  // keep only bins with pieces
  VelocityByMass out;
  for (int k = 0; k < n; ++k) {
    if (v.number[k] <= 0) continue;
    out.mass_lo.push_back(v.mass_lo[k]);
    out.mass_hi.push_back(v.mass_hi[k]);
    out.number.push_back(v.number[k]);
    out.mean_speed.push_back(v.mean_speed[k] / v.number[k]);
    out.min_speed.push_back(v.min_speed[k]);
    out.max_speed.push_back(v.max_speed[k]);
  }
  return out;
}

MassBalance mass_balance(double initial, const Population& fragments, const Population& particles, double lower,
                         double lumped) {
  MassBalance b;
  b.initial = initial;
  b.fragments = fragments.total_mass();
  b.particles = particles.total_mass();
  b.lumped = lumped;
  b.recovered = b.fragments + b.particles + b.lumped;
  for (const Population* p : {&fragments, &particles})
    for (std::size_t i = 0; i < p->size(); ++i)
      if (p->mass[i] >= lower * (1 - 1e-12)) b.above_lower += p->mass[i] * p->weight[i];
  if (initial > 0) {
    b.ratio = b.recovered / initial;
    b.ratio_above_lower = b.above_lower / initial;
  }
  return b;
}

}  // namespace frag::stats
