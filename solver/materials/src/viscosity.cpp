// Artificial viscosity and stable time step: see solver/viscosity.h.
#include "solver/viscosity.h"

#include <algorithm>
#include <limits>

namespace frag::mat {

void compute_bulk_viscosity(const ViscosityParams& v, std::span<const double> rho, std::span<const double> l,
                            std::span<const double> c2, std::span<const double> tr_d, std::span<double> q) {
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = bulk_viscosity(v, rho[i], l[i], std::sqrt(c2[i]), tr_d[i]);
}

double stable_time_step(const ViscosityParams& v, double G, std::span<const double> rho, std::span<const double> l,
                        std::span<const double> c2, std::span<const double> tr_d) {
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rho.size(); ++i) {
    const double cl = std::sqrt(longitudinal_sound_speed2(c2[i], G, rho[i]));
    dt = std::min(dt, l[i] / effective_wave_speed(v, cl, l[i], tr_d[i]));
  }
  return dt;
}

}  // namespace frag::mat
