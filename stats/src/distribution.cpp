// Cumulative counts, ranks, mirroring and ensemble bands (see distribution.h).
#include "stats/distribution.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <sstream>

#include "frag/error.h"

namespace frag::stats {

void Population::append(const Population& o) {
  // velocities are kept only while every piece has one
  const bool v = velocity.size() == 3 * mass.size() && o.velocity.size() == 3 * o.mass.size();
  mass.insert(mass.end(), o.mass.begin(), o.mass.end());
  weight.insert(weight.end(), o.weight.begin(), o.weight.end());
  if (v)
    velocity.insert(velocity.end(), o.velocity.begin(), o.velocity.end());
  else
    velocity.clear();
}

double Population::total_weight() const { return std::accumulate(weight.begin(), weight.end(), 0.0); }

double Population::total_mass() const {
  double s = 0;
  for (std::size_t i = 0; i < mass.size(); ++i) s += mass[i] * weight[i];
  return s;
}

Population unit_population(std::span<const double> mass) {
  Population p;
  p.mass.assign(mass.begin(), mass.end());
  p.weight.assign(mass.size(), 1.0);
  return p;
}

namespace {
// Indices of the pieces by decreasing mass (ties in input order: deterministic).
std::vector<std::size_t> order_decreasing(const Population& p) {
  std::vector<std::size_t> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return p.mass[a] > p.mass[b]; });
  return idx;
}
}  // namespace

Cumulative cumulative(const Population& p) {
  Cumulative c;
  const auto idx = order_decreasing(p);
  double n = 0;
  for (std::size_t i : idx) {
    n += p.weight[i];
    if (!c.mass.empty() && c.mass.back() == p.mass[i]) {
      c.n_ge.back() = n;  // same mass: one step
    } else {
      c.mass.push_back(p.mass[i]);
      c.n_ge.push_back(n);
    }
  }
  return c;
}

double count_above(const Population& p, double m) {
  double n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.mass[i] > m) n += p.weight[i];
  return n;
}

std::vector<double> count_at_least_on_grid(const Population& p, std::span<const double> grid) {
  // Sort once, then a binary search per grid point over the increasing masses.
  std::vector<std::size_t> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return p.mass[a] < p.mass[b]; });
  std::vector<double> m(p.size()), tail(p.size() + 1, 0.0);  // tail[j]: weight of pieces j.. (increasing order)
  for (std::size_t j = 0; j < idx.size(); ++j) m[j] = p.mass[idx[j]];
  for (std::size_t j = idx.size(); j-- > 0;) tail[j] = tail[j + 1] + p.weight[idx[j]];
  std::vector<double> out;
  out.reserve(grid.size());
  for (double g : grid) {
    const auto j = static_cast<std::size_t>(std::lower_bound(m.begin(), m.end(), g) - m.begin());
    out.push_back(tail[j]);
  }
  return out;
}

RankCurve top_n(const Population& p, int n) {
  RankCurve r;
  const auto idx = order_decreasing(p);
  double c_prev = 0;
  int rank = 1;
  for (std::size_t i : idx) {
    const double c = c_prev + p.weight[i];
    // ranks r with c_prev < r <= c (tolerant of round-off in non-integer weights)
    while (rank <= n && rank <= c + 1e-9 * std::max(1.0, c)) {
      r.rank.push_back(rank);
      r.mass.push_back(p.mass[i]);
      ++rank;
    }
    c_prev = c;
    if (rank > n) break;
  }
  return r;
}

// ---- mirroring ----

double MirrorGeometry::copies() const { return k * std::pow(2.0, std::popcount(axial_planes)); }

MirrorGeometry sector_geometry(double sector_angle) {
  MirrorGeometry g;
  g.k = sectors_in_cylinder(sector_angle);
  g.sector_planes = g.k > 1 ? 3u : 0u;
  return g;
}

std::string MirrorSummary::how() const {
  std::ostringstream s;
  if (copies == 1) {
    s << "full cylinder modelled: no mirroring";
    return s.str();
  }
  s << "model = 1/" << copies << " of the cylinder";
  if (k > 1) s << " (sector of 360/" << k << " deg)";
  s << ": " << interior << " pieces touching no symmetry plane counted " << copies << " times; " << one_plane
    << " touching one sector plane taken as halves of pieces of twice their mass; " << two_planes
    << " touching both sector planes closed into rings of " << k << " times their mass; " << axial
    << " touching an axial plane mirrored across it (twice the mass, half the count)";
  return s.str();
}

double sectors_in_cylinder(double sector_angle) {
  if (!(sector_angle > 0) || sector_angle > 2 * units::pi * (1 + 1e-9))
    throw input_error("sector angle " + std::to_string(sector_angle) + " rad: expected 0 < angle <= 2 pi");
  const double k = 2 * units::pi / sector_angle;
  const double kr = std::round(k);
  if (std::abs(k - kr) > 1e-6 * kr)
    throw input_error("sector angle " + std::to_string(sector_angle * 180 / units::pi) +
                      " deg does not divide 360 deg: a full-cylinder figure needs 360/angle to be an integer");
  return kr;
}

Population mirror_to_full(std::span<const double> mass, std::span<const std::uint32_t> planes,
                          const MirrorGeometry& g, MirrorSummary* summary) {
  if (!planes.empty() && planes.size() != mass.size())
    throw input_error("symmetry-plane flags: " + std::to_string(planes.size()) + " rows for " +
                      std::to_string(mass.size()) + " pieces");
  MirrorSummary s;
  s.k = g.k;
  s.copies = g.copies();
  const std::uint32_t known = g.sector_planes | g.axial_planes;
  Population p;
  p.mass.reserve(mass.size());
  p.weight.reserve(mass.size());
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const std::uint32_t b = planes.empty() ? 0u : planes[i];
    if (b & ~known)
      throw input_error("piece " + std::to_string(i) + " is flagged as touching symmetry plane bits " +
                        std::to_string(b & ~known) + ", which the model does not have (planes " +
                        std::to_string(known) + ")");
    const int ns = std::popcount(b & g.sector_planes), na = std::popcount(b & g.axial_planes);
    double f = ns == 0 ? 1.0 : ns == 1 ? 2.0 : g.k;  // two sector planes: a ring of k sectors
    if (ns > 2) throw input_error("piece " + std::to_string(i) + " touches more than two sector planes");
    f *= std::pow(2.0, na);
    p.add(mass[i] * f, s.copies / f);
    if (ns == 0 && na == 0) ++s.interior;
    if (ns == 1) ++s.one_plane;
    if (ns == 2) ++s.two_planes;
    if (na > 0) ++s.axial;
  }
  if (summary) *summary = s;
  return p;
}

Population replicate_to_full(std::span<const double> mass, const MirrorGeometry& g) {
  Population p;
  p.mass.assign(mass.begin(), mass.end());
  p.weight.assign(mass.size(), g.copies());
  return p;
}

// ---- ensembles ----

std::vector<double> log_grid(double lo, double hi, int n) {
  if (!(lo > 0) || !(hi > lo) || n < 2)
    throw input_error("mass grid: expected 0 < lo < hi and at least 2 points (lo " + std::to_string(lo) +
                      ", hi " + std::to_string(hi) + ", n " + std::to_string(n) + ")");
  std::vector<double> g(n);
  const double a = std::log(lo), d = (std::log(hi) - a) / (n - 1);
  for (int i = 0; i < n; ++i) g[i] = std::exp(a + d * i);
  g.front() = lo;
  g.back() = hi;
  return g;
}

Band ensemble_band(std::span<const Population> runs, std::span<const double> grid) {
  Band b;
  b.mass.assign(grid.begin(), grid.end());
  const std::size_t n = grid.size(), r = runs.size();
  b.median.assign(n, 0);
  b.min.assign(n, 0);
  b.max.assign(n, 0);
  if (r == 0) return b;
  std::vector<std::vector<double>> counts;
  for (const auto& p : runs) counts.push_back(count_at_least_on_grid(p, grid));
  std::vector<double> v(r);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < r; ++k) v[k] = counts[k][j];
    std::sort(v.begin(), v.end());
    b.min[j] = v.front();
    b.max[j] = v.back();
    b.median[j] = (r % 2) ? v[r / 2] : 0.5 * (v[r / 2 - 1] + v[r / 2]);
  }
  return b;
}

}  // namespace frag::stats
