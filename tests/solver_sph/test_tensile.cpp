// An SPH bar of Armco iron stretched at 1e4 /s to 20% strain
// (data/tensile.toml): with Monaghan's artificial stress the particles stay
// evenly spaced (coefficient of variation of nearest-neighbour distances below
// 0.2 at every sample); without it the tensile instability clumps them (the
// same measure exceeds 0.2; shown in the laterally confined bar, see below).
// Set-up: 40 x 6 x 6 particles, free lateral surfaces (or four symmetry
// planes), positions jittered by 5% of the spacing, the two end layers at each end held at +-rate L0/2 (prescribed
// velocity), the rest started on the homogeneous field v_x = rate x; Johnson-Cook
// strength on, damage off (a stretch "without failure").
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "solver/sph.h"
#include "util.h"

using namespace frag::sph;

namespace {
const char* F = "tensile.toml";
double R(const char* k) { return sphtest::ref(F, k); }

struct BarResult {
  double cov_max = 0;     // largest CoV over the samples
  double cov_end = 0;     // at the end
  double strain = 0;      // engineering strain reached
  double stress_mid = 0;  // mean axial stress of the middle third at the end [Pa]
};

BarResult stretch(bool remedy, bool confined) {
  const std::string mat = sphtest::ref_string(F, "problem.material");
  const double rate = R("problem.strain_rate"), strain = R("problem.strain"), dx = R("problem.spacing");
  const int nx = static_cast<int>(R("problem.length_cells"));
  const int nw = static_cast<int>(R(confined ? "problem.confined_width_cells" : "problem.width_cells"));
  Params prm;
  prm.artificial_stress = remedy;
  prm.materials.push_back(sphtest::library_laws(mat, true, false));
  const double rho0 = prm.materials[0].eos.rho0;
  const double L0 = nx * dx;
  const double W = nw * dx;
  if (confined)
    prm.planes = {{{0, 0, 0}, {0, 1, 0}}, {{0, W, 0}, {0, -1, 0}}, {{0, 0, 0}, {0, 0, 1}}, {{0, 0, W}, {0, 0, -1}}};
  Particles p;
  sphtest::add_block(p, {-0.5 * L0, confined ? 0.0 : -0.5 * W, confined ? 0.0 : -0.5 * W}, {nx, nw, nw}, dx, rho0,
                     {0, 0, 0});
  // Particles from converted elements never sit on a perfect lattice: a
  // deterministic jitter of +-jitter*dx in each coordinate seeds the
  // instability (the same positions in both runs).
  const double jitter = R("problem.jitter");
  unsigned seed = 2024u;
  auto rnd = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) / 16777216.0 * 2.0 - 1.0;
  };
  for (std::size_t i = 0; i < p.n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = jitter * dx * rnd();
      // keep clear of the symmetry planes (particles start half a spacing inside)
      p.position[3 * i + c] += d;
    }
  std::vector<std::int32_t> interior;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double x = p.position[3 * i];
    const bool end = std::abs(x) > 0.5 * L0 - 2.0 * dx;
    p.velocity[3 * i] = end ? (x > 0 ? 0.5 : -0.5) * rate * L0 : rate * x;
    p.prescribed[i] = end ? 1 : 0;
    if (!end) interior.push_back(static_cast<std::int32_t>(i));
  }
  Work w;
  BarResult r;
  long k = 0;
  sphtest::run_to(prm, p, w, strain / rate, [&] {
    if (++k % 20 != 0) return;
    r.cov_max = std::max(r.cov_max, nearest_neighbour_cov(p, w.nl, interior, 3));
  });
  r.cov_end = nearest_neighbour_cov(p, w.nl, interior, 3);
  r.cov_max = std::max(r.cov_max, r.cov_end);
  double xmin = 1e30, xmax = -1e30, s = 0;
  int ns = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    xmin = std::min(xmin, p.position[3 * i]);
    xmax = std::max(xmax, p.position[3 * i]);
    if (std::abs(p.position[3 * i]) < L0 / 6) {
      s += p.stress_dev[6 * i] - p.pressure[i];
      ++ns;
    }
  }
  r.strain = (xmax - xmin) / (L0 - dx) - 1.0;
  r.stress_mid = s / ns;
  std::printf("%s, artificial stress %s: strain %.4f, CoV max %.4f end %.4f, axial stress mid %.4g Pa\n",
              confined ? "confined" : "free", remedy ? "on " : "off", r.strain, r.cov_max, r.cov_end, r.stress_mid);
  return r;
}
}  // namespace

// The bar with free lateral surfaces (a real bar: uniaxial stress, the axial
// stress is the Johnson-Cook flow stress, about 0.6 GPa here).
TEST(SphTensile, FreeBarStaysEvenWithArtificialStress) {
  const BarResult on = stretch(true, false);
  EXPECT_NEAR(on.strain, R("problem.strain"), 0.01);
  EXPECT_LT(on.cov_max, R("limit.cov_max"));
  EXPECT_GT(on.stress_mid, 0.0);  // the bar carries tension
}

// The free bar does NOT clump without the remedy within 20% strain (CoV 0.05,
// measured; the plastic flow caps the tension at ~0.6 GPa). The failure is
// provoked in the same bar under lateral confinement (symmetry planes on the
// four sides, uniaxial strain: hydrostatic tension of several GPa): without
// the artificial stress the particles clump (CoV > 0.2); with it they do not.
// With it the confined bar still separates beyond ~6 GPa of tension (~7%
// strain; the mean axial stress then falls): the remedy keeps the particle
// arrangement even, it does not make SPH hold unlimited tension.
TEST(SphTensile, ConfinedBarClumpsWithoutTheRemedy) {
  const BarResult off = stretch(false, true);
  EXPECT_GT(off.cov_max, R("limit.cov_max"));
}
TEST(SphTensile, ConfinedBarStaysEvenWithTheRemedy) {
  const BarResult on = stretch(true, true);
  EXPECT_LT(on.cov_max, R("limit.cov_max"));
}
