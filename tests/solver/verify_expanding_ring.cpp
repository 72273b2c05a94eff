// Expanding rings in the faces fracture mode (issue #14; docs/physics.md,
// "Cracks along faces"): a thin Armco iron ring given a uniform radial
// velocity v0 (hoop strain rate eps_rate = v0 / R, no explosive) stretches
// until its faces crack. Its fragment count, over five Weibull seeds, is
// compared at three rates and three element sizes with
//  - Grady's energy estimate (Grady 1982; docs/physics.md, subgrid 1):
//      x_G = (alpha K_f / (rho c eps_rate))^(2/3), N_G = 2 pi R / x_G,
//    alpha = sqrt(12), K_f the [subgrid] fracture toughness that also gives
//    the cohesive G_c = K_f^2 (1 - nu^2) / E;
//  - Mott's estimate (Mott 1947; Grady 2006, "Fragmentation of Rings and
//    Shells", ch. 2): x_M = sqrt(2 sigma_Y / (rho gamma)) / eps_rate,
//    N_M = 2 pi R / x_M, sigma_Y the Johnson-Cook flow stress at the median
//    fracture strain and the ring's rate, gamma = (k - 1) / (eps - f0 eps_f)
//    the logarithmic growth of the per-face Weibull hazard per unit strain
//    at the median fracture strain (shape k, location f0, eps_f the JC
//    fracture strain at the ring's triaxiality).
// What must hold: the mean counts within a factor of two of both estimates;
// the exponent of count against rate between 2/3 - 0.15 and 1 + 0.15 (Grady's
// 2/3, Mott's 1); at each rate the mean counts of the two finer sizes within
// max(15%, two combined standard errors).
// The ring: radius R = 50 mm (mean), wall 1 mm; plane strain (per metre of
// length) with 1 mm / h elements through the wall, and a thin 3D ring of one
// element through the wall and the height (h x h x h hexahedra).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "frag/materials.h"
#include "solver/cohesive.h"
#include "solver/driver.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

constexpr double kR = 0.05, kWall = 1e-3;

// A ring of nt elements around and nr through the wall (plane strain quads,
// or hexahedra of height `height` when nz > 0), mean radius kR.
frag::Mesh make_ring(int nt, int nr, int nz, double height) {
  frag::Mesh m;
  const bool hex = nz > 0;
  m.type = hex ? frag::ElementType::hex8 : frag::ElementType::quad4;
  m.domain = hex ? frag::MeshDomain::full3d : frag::MeshDomain::plane_strain;
  m.sector_angle = 2 * M_PI;
  const auto& lib = frag::MaterialLibrary::builtin();
  const double rho = lib.get("armco_iron").density;
  const int nl = hex ? nz + 1 : 1;
  auto nid = [&](int i, int j, int k) { return (static_cast<long long>(k) * (nr + 1) + j) * nt + (i % nt); };
  for (int k = 0; k < nl; ++k)
    for (int j = 0; j <= nr; ++j)
      for (int i = 0; i < nt; ++i) {
        const double r = kR - kWall / 2 + kWall * j / nr, th = 2 * M_PI * i / nt;
        m.x.push_back(r * std::cos(th));
        m.x.push_back(r * std::sin(th));
        m.x.push_back(hex ? height * k / nz : 0.0);
        m.node_id.push_back(nid(i, j, k));
      }
  long long e = 0;
  const int npe = hex ? 8 : 4;
  for (int k = 0; k < (hex ? nz : 1); ++k)
    for (int j = 0; j < nr; ++j)
      for (int i = 0; i < nt; ++i, ++e) {
        std::vector<long long> c = {nid(i, j, k), nid(i, j + 1, k), nid(i + 1, j + 1, k), nid(i + 1, j, k)};
        if (hex)
          for (int a = 0; a < 4; ++a) c.push_back(c[static_cast<std::size_t>(a)] + static_cast<long long>(nr + 1) * nt);
        m.conn.insert(m.conn.end(), c.begin(), c.end());
        m.elem_id.push_back(e);
        m.material.push_back(0);
        m.part.push_back(0);
        double xyz[24];
        for (int a = 0; a < npe; ++a)
          for (int q = 0; q < 3; ++q) xyz[3 * a + q] = m.x[3 * static_cast<std::size_t>(c[static_cast<std::size_t>(a)]) + q];
        const double vol = frag::element_volume(m.type, m.domain, xyz);
        m.volume.push_back(vol);
        m.mass.push_back(rho * vol);
        m.min_scaled_jacobian.push_back(1.0);
        m.aspect_ratio.push_back(1.0);
      }
  solver_test::add_parts(m, {"armco_iron"});
  return m;
}

// Pieces of the ring: elements joined across faces that are not broken, or
// broken but not fully open (some node pair below the critical opening).
std::vector<int> pieces(const Simulation& s, bool broken_only = false) {
  const auto& c = s.crack();
  const std::size_t ne = s.elements().size();
  std::vector<int> parent(ne);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) a = parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    return a;
  };
  std::vector<std::uint8_t> open(c.table.size(), 0);
  const std::size_t npf = static_cast<std::size_t>(c.table.npf);
  for (std::size_t p0 = 0; p0 < c.pair_face.size(); p0 += npf) {
    bool all = true;
    for (std::size_t k = 0; k < npf; ++k)
      all = all && c.pair_open[p0 + k] && c.pair_state[p0 + k].delta_max >= c.pair_state[p0 + k].delta_c;
    if (all || broken_only) open[static_cast<std::size_t>(c.pair_face[p0])] = 1;
  }
  for (std::size_t i = 0; i < c.table.size(); ++i)
    if (!open[i]) {
      const int a = find(c.table.elem[2 * i]), b = find(c.table.elem[2 * i + 1]);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> size(ne, 0);
  for (std::size_t e = 0; e < ne; ++e) ++size[static_cast<std::size_t>(find(static_cast<int>(e)))];
  std::vector<int> out;
  for (int n : size)
    if (n > 0) out.push_back(n);
  return out;
}

struct RingRun {
  int fragments = 0;       // pieces (elements joined across faces not fully open)
  int single = 0;          // pieces of one element
  double single_mass = 0;  // their share of the ring's mass [-]
  double t_first = 0;      // first face broken [s]
  double t_median = 0;     // half the faces that broke had broken [s]
  double strain = 0;       // hoop strain ln(r / r0) of the mean radius at t_median [-]
  double radius = 0;       // mean radius at t_median [m]
  double t_end = 0;        // [s]
  int converted = 0;       // elements turned into particles (distortion)
};

// The ring given v0 = rate R, until 2.5 x the time of its first crack (the
// cracks have opened and the pieces have separated by then in every case run).
RingRun run_ring(bool hex, double h, double rate, std::uint64_t seed) {
  const int nt = static_cast<int>(std::lround(2 * M_PI * kR / h));
  const int nr = hex ? 1 : static_cast<int>(std::lround(kWall / h));
  frag::Mesh m = make_ring(nt, nr, hex ? 1 : 0, h);
  Params prm;
  prm.fracture.enabled = true;
  prm.fracture.mode = FractureMode::faces;
  prm.fracture.min_scaled_jacobian = 0.05;  // as the scenes: a distorted element becomes a particle
  SolverSetup su = solver_test::setup_for(m, prm);
  su.seed = seed;
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  const double v0 = rate * kR;
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.x[3 * i], y = m.x[3 * i + 1], r = std::hypot(x, y);
    su.initial_velocity[3 * i] = v0 * x / r;
    su.initial_velocity[3 * i + 1] = v0 * y / r;
  }
  const double total_mass = std::accumulate(m.mass.begin(), m.mass.end(), 0.0);
  const double elem_mass = m.mass[0];
  Simulation sim(m, su);
  RingRun out;
  auto mean_radius = [&] {
    double r = 0;
    const auto& x = sim.nodes().x;
    for (std::size_t i = 0; i < sim.nodes().size(); ++i) r += std::hypot(x[3 * i], x[3 * i + 1]);
    return r / static_cast<double>(sim.nodes().size());
  };
  const double r0 = mean_radius();
  const double t_max = 3.0 / rate;
  std::vector<std::array<double, 3>> track;  // time, faces broken, mean radius
  while (sim.time() < t_max) {
    sim.run_to(sim.time() + 0.01 / rate);
    track.push_back({sim.time(), static_cast<double>(sim.crack().faces_broken), mean_radius()});
    if (out.t_first == 0 && sim.crack().faces_broken > 0) out.t_first = sim.time();
    if (out.t_first > 0 && sim.time() > 2.5 * out.t_first) break;
  }
  // the ring at the median crack: the sample where half the faces had broken
  for (const auto& row : track)
    if (row[1] >= 0.5 * track.back()[1]) {
      out.t_median = row[0];
      out.radius = row[2];
      out.strain = std::log(row[2] / r0);
      break;
    }
  const auto p = pieces(sim);
  out.fragments = static_cast<int>(p.size());
  out.single = static_cast<int>(std::count(p.begin(), p.end(), 1));
  out.single_mass = out.single * elem_mass / total_mass;
  out.t_end = sim.time();
  out.converted = static_cast<int>(sim.particles().n);
  return out;
}

// Grady's and Mott's fragment counts for the ring at `rate`, fracture at hoop
// strain `eps` and radius `radius` (the formulas of the file's head).
struct Estimate {
  double grady = 0, mott = 0;
};
Estimate estimates(bool hex, double rate, double eps, double radius) {
  const auto& m = frag::MaterialLibrary::builtin().get("armco_iron");
  const Params prm;
  const double Kf = 100e6;  // the [subgrid] fracture_toughness default, which gives G_c
  const double x_g = std::pow(std::sqrt(12.0) * Kf / (m.density * m.c0 * rate), 2.0 / 3.0);
  // Mott: the JC fracture strain at the ring's triaxiality (plane strain hoop
  // tension: sigma_z = sigma_theta / 2, eta = 1/sqrt(3); a free thin ring: uniaxial, 1/3)
  const double eta = hex ? 1.0 / 3.0 : 1.0 / std::sqrt(3.0);
  const double eps_f = m.jc_D1 + m.jc_D2 * std::exp(m.jc_D3 * eta);
  const auto& w = prm.fracture.crack.face_weibull_params.weibull;
  // the equivalent plastic strain of the hoop strain: 2/sqrt(3) of it in
  // plane strain (eps_z = 0, incompressible), itself in uniaxial stress
  const double eq = hex ? eps : 2.0 / std::sqrt(3.0) * eps;
  const double above = std::max(eq - w.cutoff * eps_f, 1e-3 * eps_f);
  const double gamma = (w.shape - 1.0) / above;
  const double rate_term = 1.0 + m.jc_C * std::log(std::max(rate / m.ref_strain_rate, 1.0));
  const double wp = (m.jc_A * eq + m.jc_B * std::pow(eq, m.jc_n + 1) / (m.jc_n + 1)) * rate_term;
  const double t_star = m.taylor_quinney * wp / (m.density * m.specific_heat) / (m.melt_temperature - m.room_temperature);
  const double sigma_y = (m.jc_A + m.jc_B * std::pow(eq, m.jc_n)) * rate_term * (1.0 - std::pow(t_star, m.jc_m));
  const double x_m = std::sqrt(2.0 * sigma_y / (m.density * gamma)) / rate;
  return {2 * M_PI * radius / x_g, 2 * M_PI * radius / x_m};
}

struct Cell {
  double mean = 0, se = 0, grady = 0, mott = 0, single_mass = 0;
};

Cell study_cell(bool hex, double h, double rate, int seeds) {
  std::vector<double> n;
  Cell c;
  for (int s = 1; s <= seeds; ++s) {
    const RingRun r = run_ring(hex, h, rate, static_cast<std::uint64_t>(s));
    const Estimate e = estimates(hex, rate, r.strain, r.radius);
    n.push_back(r.fragments);
    c.grady += e.grady / seeds;
    c.mott += e.mott / seeds;
    c.single_mass = std::max(c.single_mass, r.single_mass);
    std::printf("%s ring, rate %.0e /s, h %.2f mm, seed %d: %d fragments (%d of one element, %.2f%% of the mass), "
                "first crack %.1f us, median %.1f us at hoop strain %.3f; Grady %.1f, Mott %.1f; %d converted\n",
                hex ? "3D" : "plane-strain", rate, h * 1e3, s, r.fragments, r.single, 100 * r.single_mass,
                r.t_first * 1e6, r.t_median * 1e6, r.strain, e.grady, e.mott, r.converted);
    std::fflush(stdout);
  }
  c.mean = std::accumulate(n.begin(), n.end(), 0.0) / seeds;
  double var = 0;
  for (double x : n) var += (x - c.mean) * (x - c.mean);
  c.se = seeds > 1 ? std::sqrt(var / (seeds - 1) / seeds) : 0.0;
  return c;
}

// The study of the issue: three rates, three sizes, five seeds.
void full_study(bool hex, const std::vector<double>& sizes) {
  const std::vector<double> rates = {1e4, 2e4, 4e4};
  std::vector<std::vector<Cell>> cells;
  for (double rate : rates) {
    cells.emplace_back();
    for (double h : sizes) cells.back().push_back(study_cell(hex, h, rate, 5));
  }
  for (std::size_t i = 0; i < rates.size(); ++i)
    for (std::size_t j = 0; j < sizes.size(); ++j) {
      const Cell& c = cells[i][j];
      std::printf("SUMMARY %s rate %.0e h %.2f mm: mean %.1f +- %.1f fragments, Grady %.1f (ratio %.2f), Mott %.1f "
                  "(ratio %.2f), largest single-element mass %.2f%%\n",
                  hex ? "3D" : "plane-strain", rates[i], sizes[j] * 1e3, c.mean, c.se, c.grady, c.mean / c.grady,
                  c.mott, c.mean / c.mott, 100 * c.single_mass);
      EXPECT_GE(c.mean, c.grady / 2);
      EXPECT_LE(c.mean, c.grady * 2);
      EXPECT_GE(c.mean, c.mott / 2);
      EXPECT_LE(c.mean, c.mott * 2);
    }
  // the exponent of count against rate, finest size: least squares on the logs
  for (std::size_t j = 0; j < sizes.size(); ++j) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < rates.size(); ++i) {
      const double x = std::log(rates[i]), y = std::log(cells[i][j].mean);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double k = static_cast<double>(rates.size());
    const double slope = (k * sxy - sx * sy) / (k * sxx - sx * sx);
    std::printf("SUMMARY %s h %.2f mm: exponent of count against rate %.3f\n", hex ? "3D" : "plane-strain",
                sizes[j] * 1e3, slope);
    EXPECT_GE(slope, 2.0 / 3.0 - 0.15);
    EXPECT_LE(slope, 1.0 + 0.15);
  }
  // convergence: the two finer sizes at each rate
  for (std::size_t i = 0; i < rates.size(); ++i) {
    const Cell& a = cells[i][sizes.size() - 2];
    const Cell& b = cells[i][sizes.size() - 1];
    const double tol = std::max(0.15 * b.mean, 2 * std::hypot(a.se, b.se));
    std::printf("SUMMARY %s rate %.0e: finer sizes %.1f and %.1f, difference %.1f, allowed %.1f\n",
                hex ? "3D" : "plane-strain", rates[i], a.mean, b.mean, std::fabs(a.mean - b.mean), tol);
    EXPECT_LE(std::fabs(a.mean - b.mean), tol);
  }
}

}  // namespace

// CI-sized (label verification): one rate, one size, two seeds: the count
// within a factor of two of Grady's, and almost no mass in pieces of one
// element (the conversion mode's pile-up; issue #14 asks below 5%). Mott's
// estimate is printed; the study below holds the count to it as well.
TEST(ExpandingRing, PlaneStrainCountNearGradyWithFewSingleElements) {
  const Cell c = study_cell(false, 1e-3, 2e4, 2);
  std::printf("mean %.1f fragments: %.2f of Grady's, %.2f of Mott's estimate\n", c.mean, c.mean / c.grady, c.mean / c.mott);
  EXPECT_GE(c.mean, c.grady / 2);
  EXPECT_LE(c.mean, c.grady * 2);
  EXPECT_LT(c.single_mass, 0.05);
}

// The study (label validation: about 15 min on two cores).
TEST(ExpandingRingStudy, PlaneStrain) { full_study(false, {1e-3, 0.5e-3, 0.25e-3}); }
TEST(ExpandingRingStudy, Thin3D) { full_study(true, {1e-3, 0.5e-3, 0.25e-3}); }
