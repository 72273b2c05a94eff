#pragma once
// Axisymmetric SPH (issue #8): particles in the meridional half plane (r, z),
// each one the ring it sweeps about the axis, with the 2D cubic spline.
//
// Coordinates. position[0] = r (> 0), position[1] = z, position[2] unused;
// velocity (v_r, v_z, 0), no swirl. Tensors keep the tensor6.h order with the
// hoop direction as the third axis: (rr, zz, thetatheta, rz, 0, 0).
// Params::dim is 2 (the planar kernels search and sum in (r, z)).
//
// Mass. A particle's mass m is that of its ring, m = 2 pi r A rho (A its
// share of the meridional area): sums of m over particles are masses of the
// body (Pappus), and the particle masses never change.
//
// Densities. rho (Particles::density) is the density of the material, the one
// every material law reads. The planar SPH sums work with the meridional
// density eta = 2 pi r rho, the ring mass per unit area of the (r, z) plane
// (Brookshaw 2003; Garcia-Senz, Relano, Cabezon & Bravo 2009, MNRAS 392, 346):
//   eta_i = sum_j m_j W_ij                              (summation form), or
//   d eta_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij    (continuity, default),
// the planar continuity equation: d eta/dt = -eta (dv_r/dr + dv_z/dz), the hoop
// part of the volume change being carried by r. eta is evolved (AxiWork::eta)
// and rho_i = eta_i / (2 pi r_i) follows from it and the current radius.
//
// Velocity gradient. The planar estimate with the meridional volumes m_j/eta_j,
//   L_i = sum_j (m_j / eta_j) (v_j - v_i) (x) grad_i W_ij   (rr, rz, zr, zz),
// and the hoop strain rate L_thetatheta = D_thetatheta = v_r,i / r_i. The
// strength update (Jaumann, radial return) and the energy then see the full
// 3D strain rate, hoop included.
//
// Momentum. From rho dv/dt = div sigma in cylindrical coordinates,
//   rho dv_r/dt = (1/r) d(r sigma_rr)/dr + d sigma_rz/dz - sigma_thetatheta / r,
//   rho dv_z/dt = (1/r) d(r sigma_rz)/dr + d sigma_zz/dz,
// i.e. eta dv/dt = div_(r,z) tau - 2 pi sigma_thetatheta e_r with the ring
// stress tau = 2 pi r sigma. Its symmetric SPH form (that of sph.h with eta
// for rho and tau for sigma) plus the hoop stress term:
//   dv_i/dt = sum_j m_j [ tau_i/eta_i^2 + tau_j/eta_j^2 + (R_i + R_j) f_ij^n - Pi_ij I ] . grad_i W_ij
//             - sigma_thetatheta,i / (rho_i r_i) e_r,
//   tau/eta^2 = sigma / (2 pi r rho^2), R the artificial stress scaled alike,
//   Pi_ij = (-alpha cbar mu + beta mu^2) / etabar (Monaghan viscosity in the
//   meridional plane; viscous heating 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij).
// The pair terms are equal and opposite: the axial momentum sum m v_z is
// conserved to round-off (the radial one is not a conserved quantity of a
// ring). The power of the pair terms and of the hoop term is that of the
// stress over L and over v_r/r: with the material laws' energy update the
// total energy sum m (v^2/2 + e) is conserved to the accuracy of the planar
// scheme.
//
// Smoothing length h = h_factor (m / eta)^(1/2) = h_factor (particle spacing).
//
// Reuse. Every phase is the planar one of sph.h (neighbours, viscosity,
// artificial stress, materials, time step, ghosts): the planar kernels read
// Particles::density as the mass per unit measure of their space, so the
// axisymmetric phases lend them eta in its place (a swap of the two arrays,
// no copy) and add the hoop terms.
//
// Limits. The axis is not treated: every particle keeps r > 0 (check() and
// interact() throw otherwise), and one within 2h of the axis sees the kernel
// truncated there (Garcia-Senz et al. 2009 correct that; not done). Symmetry
// planes (ghosts) are planes z = const only (normal (0, +-1, 0)); Params::walls
// (reflection only, any plane) may hold the axis and planes r = const: a
// particle that crosses one is mirrored back (at the axis: r -> -r, v_r -> -v_r,
// the same ring), with no ghosts.
//
// Threads and allocation as in sph.h: results are the same on any thread
// count; the work arrays only grow.
#include <cstddef>
#include <numbers>
#include <vector>

#include "solver/sph.h"

namespace frag::sph::axi {

// Mass of the ring swept by the meridional area `area` [m^2] at radius r [m]
// of density rho [kg/m^3]: 2 pi r area rho [kg].
inline double ring_mass(double r, double area, double rho) { return 2.0 * std::numbers::pi * r * area * rho; }

// Scratch of the axisymmetric step: that of the planar one and the meridional density.
struct AxiWork : frag::sph::Work {
  std::vector<double> eta;   // eta = 2 pi r rho, n + n_ghost entries; real ones evolved, ghosts their parents' [kg/m^2]
  std::size_t eta_real = 0;  // real particles whose eta is evolved; those appended since start at 2 pi r rho [-]
};

// Throws frag::Error (bad input) unless the set-up is axisymmetric: dim 2,
// symmetry planes z = const, every real particle at r > 0 with mass and density.
void check(const Params& prm, const Particles& p);

// Sizes w.eta to the entries, starts the eta of particles appended since the
// last call (2 pi r rho; and h = h_factor (m/eta)^(1/2) where h <= 0), copies
// each ghost's from its parent.
void sync_meridional_density(const Params& prm, Particles& p, AxiWork& w);

// --- phases (the planar ones of sph.h with eta, plus the hoop terms) -------------
// L_i into w.vel_grad, hoop strain rate v_r/r included.
void compute_velocity_gradient(const Params& prm, Particles& p, AxiWork& w);
// eta_{n+1} (continuity or summation), then rho = eta / (2 pi r), volume m / rho.
void update_density(const Params& prm, Particles& p, AxiWork& w, double dt);
// tau / eta^2 and the artificial stress of every entry into w.sig_rho2, w.art_stress.
void compute_pair_stresses(const Params& prm, const Particles& p, AxiWork& w);
// dv/dt into w.accel (pair terms and hoop term), viscous heating, largest |mu|.
void compute_accelerations(const Params& prm, Particles& p, AxiWork& w);
// h = h_factor (m / eta)^(1/2), within the bounds of prm, whose reference
// h_ref = h_factor (m / (2 pi r rho_ref))^(1/2) is the particle's h at its
// material's reference density.
void update_smoothing_length(const Params& prm, Particles& p, AxiWork& w);

// --- the integrator (the time levels of sph.h) ---------------------------------
// Checks the set-up, computes the state, neighbours and accelerations at the
// initial time; returns the first stable dt. A particle with h <= 0 gets
// h_factor (m/eta)^(1/2).
double initialise(const Params& prm, Particles& p, AxiWork& w, double time = 0);
// One leapfrog step of length dt: kick, drift, interact; returns the next stable dt.
double step(const Params& prm, Particles& p, AxiWork& w, double dt);
// Everything of a step after the particles have moved (see sph.h interact).
// Throws frag::Error (numerical) when a particle has reached the axis.
double interact(const Params& prm, Particles& p, AxiWork& w, double dt);
// The accelerations of the present state without advancing it (sph.h
// accelerations; for particles appended between steps). Throws as interact.
double accelerations(const Params& prm, Particles& p, AxiWork& w);

}  // namespace frag::sph::axi
