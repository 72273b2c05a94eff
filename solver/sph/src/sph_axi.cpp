// Axisymmetric SPH: the planar phases of sph.cpp with the meridional density
// and the hoop terms (see sph_axi.h for the equations).
#include "solver/sph_axi.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "frag/error.h"

namespace frag::sph::axi {

namespace {

using Idx = std::int64_t;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Lends eta to the planar kernels in the place of rho for its lifetime (a
// swap of the two arrays; the sizes match after sync_meridional_density).
class LentDensity {
 public:
  LentDensity(Particles& p, std::vector<double>& eta) : p_(p), eta_(eta) {
    if (eta_.size() != p_.density.size())
      throw frag::Error(frag::ExitCode::internal,
                        "axisymmetric SPH: eta has " + std::to_string(eta_.size()) + " entries for " +
                            std::to_string(p_.density.size()) + " particles (sync_meridional_density first)");
    p_.density.swap(eta_);
  }
  ~LentDensity() { p_.density.swap(eta_); }
  LentDensity(const LentDensity&) = delete;
  LentDensity& operator=(const LentDensity&) = delete;

 private:
  Particles& p_;
  std::vector<double>& eta_;
};

std::string where(std::size_t i, const Particles& p) {
  return "particle " + std::to_string(i) + " at (r, z) = (" + std::to_string(p.position[3 * i]) + ", " +
         std::to_string(p.position[3 * i + 1]) + ") m";
}

// Every real particle at r > 0, else frag::Error (numerical) at time t.
void check_radius(const Particles& p, double t) {
  for (std::size_t i = 0; i < p.n; ++i)
    if (!(p.position[3 * i] > 0.0))
      throw frag::numerical_error("axisymmetric SPH: " + where(i, p) + " has reached the axis at t = " +
                                  std::to_string(t) + " s (the axis is not treated)");
}

}  // namespace

void check(const Params& prm, const Particles& p) {
  if (prm.dim != 2)
    throw frag::input_error("axisymmetric SPH: Params.dim is " + std::to_string(prm.dim) + ", expected 2 (r, z)");
  for (std::size_t k = 0; k < prm.planes.size(); ++k) {
    const auto& nn = prm.planes[k].normal;
    if (nn[0] != 0.0 || nn[2] != 0.0 || std::abs(nn[1]) != 1.0)
      throw frag::input_error("axisymmetric SPH: symmetry plane " + std::to_string(k) +
                              " is not a plane z = const (normal (0, +-1, 0) expected)");
  }
  for (std::size_t i = 0; i < p.n; ++i) {
    if (!(p.position[3 * i] > 0.0))
      throw frag::input_error("axisymmetric SPH: " + where(i, p) + " is not at r > 0 (the axis is not treated)");
    if (p.position[3 * i + 2] != 0.0 || p.velocity[3 * i + 2] != 0.0)
      throw frag::input_error("axisymmetric SPH: " + where(i, p) +
                              " has a third position or velocity component (no swirl: both must be 0)");
    if (!(p.mass[i] > 0.0) || !(p.density[i] > 0.0))
      throw frag::input_error("axisymmetric SPH: " + where(i, p) + " needs a positive ring mass and density");
  }
}

void sync_meridional_density(const Params& prm, Particles& p, AxiWork& w) {
  const std::size_t n = p.n;
  w.eta.resize(p.total());
  if (w.eta_real > n) w.eta_real = 0;  // a different particle set: start again from rho
  for (std::size_t i = w.eta_real; i < n; ++i) {
    w.eta[i] = kTwoPi * p.position[3 * i] * p.density[i];
    if (p.h[i] <= 0.0) p.h[i] = prm.h_factor * std::sqrt(p.mass[i] / w.eta[i]);
  }
  w.eta_real = n;
  // In creation order: a ghost's parent (real or an earlier ghost) comes first.
  for (std::size_t g = 0; g < p.n_ghost; ++g) w.eta[n + g] = w.eta[static_cast<std::size_t>(p.ghost_parent[g])];
}

void compute_velocity_gradient(const Params& prm, Particles& p, AxiWork& w) {
  {
    const LentDensity lend(p, w.eta);
    frag::sph::compute_velocity_gradient(prm, p, w.nl, w.vel_grad);
  }
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) w.vel_grad[9 * i + 8] = p.velocity[3 * i] / p.position[3 * i];
}

void update_density(const Params& prm, Particles& p, AxiWork& w, double dt) {
  w.rho_kin.resize(p.n);
  {
    const LentDensity lend(p, w.eta);
    frag::sph::update_density(prm, p, w.nl, dt, 0.0, w.rho_kin);  // rho_kin: eta before the floor
  }
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    const double ring = kTwoPi * p.position[3 * i];
    p.density[i] = w.eta[i] / ring;
    p.volume[i] = p.mass[i] / p.density[i];
    w.rho_kin[i] /= ring;  // the density of the continuity equation (sph.h update_materials)
  }
}

void compute_pair_stresses(const Params& prm, const Particles& p, AxiWork& w) {
  frag::sph::compute_pair_stresses(prm, p, w);  // sigma / rho^2 and R
  const Idx N = static_cast<Idx>(p.total());
#pragma omp parallel for schedule(static)
  for (Idx e = 0; e < N; ++e) {
    const double f = 1.0 / (kTwoPi * std::abs(p.position[3 * e]));  // tau/eta^2 = sigma / (2 pi r rho^2)
    for (int c = 0; c < 6; ++c) {
      w.sig_rho2[6 * e + c] *= f;
      w.art_stress[6 * e + c] *= f;
    }
  }
}

void compute_accelerations(const Params& prm, Particles& p, AxiWork& w) {
  {
    const LentDensity lend(p, w.eta);
    frag::sph::compute_accelerations(prm, p, w.nl, w.sig_rho2, w.art_stress, w.accel, w.de_visc, w.mu_max);
  }
  // Hoop term -sigma_thetatheta / (rho r) e_r, sigma_thetatheta = s_thetatheta - p.
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    if (p.prescribed[i]) continue;
    w.accel[3 * i] += (p.pressure[i] - p.stress_dev[6 * i + 2]) / (p.density[i] * p.position[3 * i]);
  }
}

void update_smoothing_length(const Params& prm, Particles& p, AxiWork& w) {
  // the bounds' reference is the meridional density at the material's
  // reference density, 2 pi r rho_ref (rho_ref itself is not a mass per area)
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    const double rho_ref = prm.materials.empty() ? 0.0 : prm.materials[p.material[i]].eos.rho0;
    p.h[i] = frag::sph::smoothing_length(prm, p.mass[i], w.eta[i], kTwoPi * p.position[3 * i] * rho_ref);
  }
}

double initialise(const Params& prm, Particles& p, AxiWork& w, double time) {
  check(prm, p);
  w.time = time;
  w.dt_prev = 0;
  w.steps = 0;
  w.eta_real = 0;
  p.drop_ghosts();
  size_work(p, w);
  sync_meridional_density(prm, p, w);
  evaluate_state(prm, p);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  sync_meridional_density(prm, p, w);
  if (prm.density == DensityForm::summation) {
    update_density(prm, p, w, 0.0);
    evaluate_state(prm, p);
    refresh_ghosts(prm, p);
    sync_meridional_density(prm, p, w);
  }
  compute_pair_stresses(prm, p, w);
  compute_accelerations(prm, p, w);
  return compute_stable_dt(prm, p, w.mu_max);
}

double accelerations(const Params& prm, Particles& p, AxiWork& w) {
  check_radius(p, w.time);
  size_work(p, w);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  sync_meridional_density(prm, p, w);
  compute_pair_stresses(prm, p, w);
  compute_accelerations(prm, p, w);
  return compute_stable_dt(prm, p, w.mu_max);
}

double step(const Params& prm, Particles& p, AxiWork& w, double dt) {
  kick_and_drift(prm, p, w, dt);
  return interact(prm, p, w, dt);
}

double interact(const Params& prm, Particles& p, AxiWork& w, double dt) {
  check_radius(p, w.time + dt);
  size_work(p, w);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  sync_meridional_density(prm, p, w);
  compute_velocity_gradient(prm, p, w);
  std::copy(p.density.begin(), p.density.begin() + static_cast<std::ptrdiff_t>(p.n), w.rho_old.begin());
  update_density(prm, p, w, dt);
  update_materials(prm, p, dt, w.rho_old, w.vel_grad, w.de_visc, w.rho_kin);
  refresh_ghosts(prm, p);
  sync_meridional_density(prm, p, w);
  compute_pair_stresses(prm, p, w);
  compute_accelerations(prm, p, w);
  const double dt_next = compute_stable_dt(prm, p, w.mu_max);
  if (prm.variable_h) update_smoothing_length(prm, p, w);
  w.dt_prev = dt;
  w.time += dt;
  ++w.steps;
  return dt_next;
}

}  // namespace frag::sph::axi
