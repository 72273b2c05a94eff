#include "subgrid/split.h"

#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "frag/error.h"

namespace frag::subgrid {
namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double pi = 3.14159265358979323846;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

void push_whole(const ParentIn& p, std::int64_t index, std::int32_t material, Debris& out) {
  out.push(PieceKind::particle, index, p.mass, p.position.data(), p.velocity.data(), p.internal_energy, nan,
           material);
}
}  // namespace

const char* velocity_option_name(VelocityOption v) { return v == VelocityOption::inherit ? "inherit" : "spread"; }

VelocityOption parse_velocity_option(const std::string& name, const std::string& what) {
  if (name == "inherit") return VelocityOption::inherit;
  if (name == "spread") return VelocityOption::spread;
  throw usage_error(what + ": unknown velocity option '" + name + "' (expected inherit or spread)");
}

const char* rng_kind_name(RngKind k) { return k == RngKind::taus2 ? "taus2" : "mt19937"; }

RngKind parse_rng_kind(const std::string& name, const std::string& what) {
  if (name == "taus2") return RngKind::taus2;
  if (name == "mt19937") return RngKind::mt19937;
  throw usage_error(what + ": unknown generator '" + name + "' (expected taus2 or mt19937)");
}

std::uint32_t stream_seed(std::uint64_t seed, std::uint64_t index, int which) {
  const std::uint64_t base = which == 0 ? seed : seed ^ 0x9E3779B97F4A7C15ull;
  const std::uint64_t h = splitmix64(splitmix64(base) + index);
  return static_cast<std::uint32_t>((h ^ (h >> 32)) & 0xffffffffull);
}

ParentOut classify_parent(const ParentIn& p, const SplitParams& prm) {
  ParentOut r;
  r.x0 = r.m0 = r.m_min = r.m_max = nan;
  r.pieces = 1;
  r.rate = stretching_rate(p.strain_rate, prm.rate_measure);
  if (!(p.mass > 0)) {
    r.status = ParticleStatus::whole_zero_mass;
  } else if (!(p.density > 0) || !(p.sound_speed > 0) || !std::isfinite(p.density) ||
             !std::isfinite(p.sound_speed)) {
    r.status = ParticleStatus::whole_material;
  } else if (!(r.rate > 0) || !std::isfinite(r.rate)) {
    r.status = ParticleStatus::whole_rate;
  } else {
    r.x0 = grady_size(prm.grady, p.density, p.sound_speed, r.rate);
    r.m0 = grady_mass(prm.grady, p.density, r.x0);
    // m0 not below the mass (or m0 so small it underflows to 0): left whole.
    r.status = (r.m0 < p.mass && r.m0 > 0) ? ParticleStatus::split : ParticleStatus::whole_mean_mass;
  }
  return r;
}

ParentOut draw_children(const ParentIn& p, const SplitParams& prm, std::int64_t index, gsl_rng* rng,
                        SplitScratch& scratch) {
  // 1. Decide whether to split.
  ParentOut r = classify_parent(p, prm);
  std::vector<double>& pc = scratch.pieces;
  pc.clear();
  if (r.status != ParticleStatus::split) return r;
  const double M = p.mass;
  // 2. Bounds.
  TruncatedPowerLaw law{prm.exponent, median_lower_bound(prm.exponent, r.m0, M), M};
  if (!(law.m_min > 0) || !(law.m_min < M)) {  // m0 so small that m_min underflows
    r.status = ParticleStatus::whole_mean_mass;
    return r;
  }
  r.m_min = law.m_min;
  r.m_max = law.m_max;
  gsl_rng_set(rng, stream_seed(prm.seed, static_cast<std::uint64_t>(index)));

  // 3. Draw until the next draw would exceed the mass left.
  const std::size_t cap = std::max<std::size_t>(prm.max_children, 1);
  const std::size_t keep = cap - 1;  // pieces kept when capped
  const std::size_t compress_at = std::max<std::size_t>(4 * cap, 4096);
  bool capped = false;
  double left = M;
  std::size_t draws = 0;
  auto compress = [&]() {  // keep the `keep` largest pieces, the rest goes to the coarse child
    if (pc.size() > keep) {
      std::nth_element(pc.begin(), pc.begin() + static_cast<std::ptrdiff_t>(keep), pc.end(), std::greater<>());
      pc.resize(keep);
    }
    capped = true;
  };
  // law.quantile(u) = m_min exp(-log1p(-u t) / beta), t = 1 - (m_min/m_max)^beta, constants hoisted
  const double beta = prm.exponent - 1.0, inv_beta = 1.0 / beta;
  const double t = -std::expm1(beta * std::log(law.m_min / law.m_max));
  for (;;) {
    if (draws >= prm.max_draws) {
      r.draw_limit = true;
      break;
    }
    const double m = std::clamp(law.m_min * std::exp(-std::log1p(-gsl_rng_uniform(rng) * t) * inv_beta), law.m_min, M);
    ++draws;
    if (m > left) break;
    pc.push_back(m);
    left -= m;
    if (pc.size() >= compress_at) compress();
  }
  // Remainder rule (a draw-limit stop sends what is left to the coarse child).
  double small_rest = 0;  // mass below m_min to share or coarsen
  if (!r.draw_limit && left >= law.m_min) {
    pc.push_back(left);
  } else {
    small_rest = left;
  }
  if (r.draw_limit) capped = true;  // max_draws > max_children: the coarse child holds >= 1 draw
  // 4. Cap.
  if (capped || pc.size() > cap) {
    compress();
    double kept = 0;
    for (double m : pc) kept += m;
    pc.push_back(M - kept);  // the coarse child: everything else
    r.status = ParticleStatus::split_capped;
  } else if (small_rest > 0) {
    double sum = 0;
    for (double m : pc) sum += m;
    const double scale = M / sum;
    for (double& m : pc) m = std::min(m * scale, M);
  }
  r.pieces = pc.size();
  return r;
}

void place_children(const ParentIn& p, const SplitParams& prm, std::int64_t index, gsl_rng* rng,
                    SplitScratch& scratch, ParentOut& r) {
  const std::vector<double>& pc = scratch.pieces;
  const std::size_t n = pc.size();
  const double M = p.mass;
  const auto& D = p.strain_rate;  // xx yy zz xy yz zx
  std::vector<double>& off = scratch.offsets;
  off.assign(3 * n, 0.0);
  double lambda = 0, T = 0;
  const double budget = std::max(0.0, std::min(p.relative_kinetic_energy, p.internal_energy));
  if (prm.velocity == VelocityOption::spread && n > 1 && budget > 0) {
    const double R = std::cbrt(3.0 * M / (4.0 * pi * p.density));
    gsl_rng_set(rng, stream_seed(prm.seed, static_cast<std::uint64_t>(index), 1));
    double cm[3] = {0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      double d[3];
      do {  // uniform in the unit ball by rejection from the cube
        for (double& c : d) c = 2.0 * gsl_rng_uniform(rng) - 1.0;
      } while (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 1.0);
      for (int k = 0; k < 3; ++k) {
        off[3 * i + k] = R * d[k];
        cm[k] += pc[i] * R * d[k];
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) off[3 * i + k] -= cm[k] / M;
    for (std::size_t i = 0; i < n; ++i) {
      const double* d = &off[3 * i];
      const double u0 = D[0] * d[0] + D[3] * d[1] + D[5] * d[2];
      const double u1 = D[3] * d[0] + D[1] * d[1] + D[4] * d[2];
      const double u2 = D[5] * d[0] + D[4] * d[1] + D[2] * d[2];
      T += 0.5 * pc[i] * (u0 * u0 + u1 * u1 + u2 * u2);
    }
    if (T > 0 && std::isfinite(T)) lambda = std::min(1.0, std::sqrt(budget / T));
  }
  r.spread_energy = lambda * lambda * T;
  const double u_per_mass = (p.internal_energy - r.spread_energy) / M;
  scratch.x.resize(3 * n);
  scratch.v.resize(3 * n);
  scratch.e.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double* xi = &scratch.x[3 * i];
    double* vi = &scratch.v[3 * i];
    const double* d = &off[3 * i];
    if (lambda > 0) {
      const double u0 = D[0] * d[0] + D[3] * d[1] + D[5] * d[2];
      const double u1 = D[3] * d[0] + D[1] * d[1] + D[4] * d[2];
      const double u2 = D[5] * d[0] + D[4] * d[1] + D[2] * d[2];
      vi[0] = p.velocity[0] + lambda * u0, vi[1] = p.velocity[1] + lambda * u1, vi[2] = p.velocity[2] + lambda * u2;
      for (int k = 0; k < 3; ++k) xi[k] = p.position[k] + d[k];
    } else {
      for (int k = 0; k < 3; ++k) xi[k] = p.position[k], vi[k] = p.velocity[k];
    }
    // 6. Internal energy in proportion to mass.
    scratch.e[i] = u_per_mass * pc[i];
  }
}

ParentOut split_parent(const ParentIn& p, const SplitParams& prm, std::int64_t index, std::int32_t material,
                       gsl_rng* rng, SplitScratch& scratch, Debris& out) {
  ParentOut r = draw_children(p, prm, index, rng, scratch);
  if (r.status != ParticleStatus::split && r.status != ParticleStatus::split_capped) {
    push_whole(p, index, material, out);
    return r;
  }
  place_children(p, prm, index, rng, scratch, r);
  for (std::size_t i = 0; i < scratch.pieces.size(); ++i)
    out.push(PieceKind::child, index, scratch.pieces[i], &scratch.x[3 * i], &scratch.v[3 * i], scratch.e[i], nan,
             material);
  return r;
}

}  // namespace frag::subgrid
