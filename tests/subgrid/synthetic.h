#pragma once
// A synthetic fragments-file content: Lagrangian fragments whose masses follow
// a power law above a few element masses, and SPH particles of one element
// mass each (the pile-up of the paper's Fig. 10) with strain-rate tensors at
// conversion that call for splitting. Iron (7890 kg/m^3, c0 3574 m/s), 2 mm
// elements.
#include <cmath>
#include <cstdint>
#include <vector>

#include "frag/fragments_file.h"
#include "helpers.h"
#include "subgrid/subgrid.h"

namespace sgtest {

inline constexpr double rho_iron = 7890, c0_iron = 3574;
inline constexpr double element_mass = 7890 * 8e-9;  // 2 mm cube [kg]

// Uniaxial stretching rate whose Grady mass (K_f 100 MPa m^1/2, sqrt 12, k = 1) is m0.
inline double rate_for_mass(double m0) {
  const double x0 = std::cbrt(m0 / rho_iron);
  return std::sqrt(12.0) * 100e6 / (rho_iron * c0_iron * std::pow(x0, 1.5));
}

struct Synthetic {
  // fragments
  std::vector<double> f_mass, f_x, f_v, f_aspect;
  std::vector<std::int64_t> f_n;
  std::vector<std::int32_t> f_mat;
  // particles
  std::vector<double> p_mass, p_x, p_v, p_e, p_d, p_rke;
  std::vector<std::int32_t> p_mat;
  std::vector<double> density{rho_iron}, c0{c0_iron};

  frag::subgrid::FragmentsIn fragments() const { return {f_mass, f_x, f_v, f_n, f_aspect, {}, f_mat}; }
  frag::subgrid::ParticlesIn particles() const { return {p_mass, p_x, p_v, p_e, p_d, p_rke, p_mat}; }
  frag::subgrid::MaterialsIn materials() const { return {density, c0}; }

  // n_frag fragments with p(m) ~ m^-alpha above m_lo (element counts m / m_e,
  // aspect ratio 1.5 (m / 1 g)^-0.1 with scatter), velocities radial ~1 km/s.
  void add_fragments(Rng& g, std::size_t n, double alpha, double m_lo) {
    for (std::size_t i = 0; i < n; ++i) {
      const double m = m_lo * std::pow(1.0 - g.uniform(), -1.0 / (alpha - 1.0));
      f_mass.push_back(m);
      f_n.push_back(std::max<std::int64_t>(2, std::llround(m / element_mass)));
      const double phi = 2 * M_PI * g.uniform();
      f_x.insert(f_x.end(), {0.06 * std::cos(phi), 0.06 * std::sin(phi), 0.2 * g.uniform()});
      f_v.insert(f_v.end(), {1000 * std::cos(phi), 1000 * std::sin(phi), 50 * (g.uniform() - 0.5)});
      f_aspect.push_back(std::max(1.0, 1.5 * std::pow(m / 1e-3, -0.1) * std::exp(0.1 * g.gaussian(1.0))));
      f_mat.push_back(0);
    }
  }
  // n particles of one element mass; tensile rates lognormal about `rate` (sigma
  // `spread` in ln) with some shear; internal and relative kinetic energy.
  void add_particles(Rng& g, std::size_t n, double rate, double spread) {
    for (std::size_t i = 0; i < n; ++i) {
      p_mass.push_back(element_mass);
      const double phi = 2 * M_PI * g.uniform();
      p_x.insert(p_x.end(), {0.057 * std::cos(phi), 0.057 * std::sin(phi), 0.2 * g.uniform()});
      p_v.insert(p_v.end(), {950 * std::cos(phi), 950 * std::sin(phi), 30 * (g.uniform() - 0.5)});
      const double r = rate * std::exp(g.gaussian(spread));
      // hoop stretch r, radial and axial contraction, a little shear
      p_d.insert(p_d.end(), {r, -0.4 * r, -0.3 * r, 0.05 * r * (g.uniform() - 0.5), 0.0, 0.02 * r * g.uniform()});
      const double rke = 0.02 * element_mass * 1e4 * g.uniform();  // J: up to (100 m/s)^2/2 per kg x 2
      p_rke.push_back(rke);
      p_e.push_back(rke + element_mass * 2e5);  // J: plastic work ~200 kJ/kg on top
      p_mat.push_back(0);
    }
  }
};

}  // namespace sgtest
