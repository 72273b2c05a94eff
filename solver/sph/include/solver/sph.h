#pragma once
// Smoothed particle hydrodynamics for the particles that failed elements
// become (docs/physics.md, "SPH"; issue #4).
//
// The step reads as the algorithm (leapfrog, the same time levels as the hex
// solver's central difference; a step from t_n to t_{n+1} = t_n + dt):
//   kick_velocities         v_{n+1/2} = v_{n-1/2} + a_n (dt_{n-1} + dt_n)/2   (dt_n/2 on the first step)
//   drift_positions         x_{n+1} = x_n + v_{n+1/2} dt; a particle behind a symmetry plane is put back
//   make_ghosts             mirror images across the symmetry planes
//   find_neighbours         cell lists -> neighbour lists, kernel values cached per pair
//   compute_velocity_gradient  L_i = (1 / rho_i) sum_j m_j (v_j - v_i) (x) grad_i W_ij
//                           (the form conjugate to the momentum equation: the work of the
//                           stress, (m_i/rho_i) sigma_i : L_i summed over i, is exactly what the
//                           pair forces take from the kinetic energy, and tr L_i = -(d rho_i/dt)/rho_i
//                           of the continuity equation; the (m_j/rho_j) form is not, and heats a
//                           compressed pile of particles at rest)
//   update_density          continuity: d ln(rho)/dt = (1/rho_i) sum_j m_j (v_i - v_j) . grad_i W_ij,
//                           rho_{n+1} = rho_n exp(dt sum_j m_j v_ij . grad_i W_ij / rho_n) (positive
//                           however fast the particles separate; = rho_n + dt sum + O(dt^2));
//                           or summation: rho_{n+1} = sum_j m_j W_ij (self included)
//   update_materials        D, W from L; deviatoric stress (Jaumann rotation, radial return:
//                           solver_materials update_deviatoric_point); energy and pressure
//                           (update_energy_point, + viscous heating); damage (jc_fracture_strain)
//   refresh_ghosts          ghosts take the new state of their sources
//   compute_accelerations   momentum with the full stress, artificial viscosity, artificial stress
//   compute_stable_dt       next dt
//   update_smoothing_length h = h_factor (m / rho)^(1/dim) (for the next step's search),
//                           bounded to [h_min_ratio, h_max_ratio] x h_ref when the bounds are set,
//                           h_ref = h_factor (m / rho_ref)^(1/dim), rho_ref the material's EOS
//                           reference density (the particle's smoothing length at rest)
//
// Pair interaction. The kernel of a pair is W_ij = W(r_ij, hbar_ij), hbar =
// (h_i + h_j)/2, so W_ij = W_ji and the pair forces are equal and opposite:
// momentum is conserved to round-off. Neighbours: r_ij < 2 hbar_ij.
//   dv_i/dt = sum_j m_j [ sigma_i/rho_i^2 + sigma_j/rho_j^2 + (R_i + R_j) f_ij^n - Pi_ij I ] . grad_i W_ij
//   sigma = s - p I (tension positive);
//   Pi_ij = (-alpha cbar mu + beta mu^2) / rhobar for v_ij . x_ij < 0, else 0,
//   mu = hbar v_ij . x_ij / (r^2 + eps hbar^2)          (Monaghan 1992)
//   f_ij = W(r_ij, hbar) / W(dp, hbar), dp = hbar / h_factor (the particle spacing), n = 4;
//   R_i, in the principal axes of sigma_i: R^aa = -eps_as sigma^aa / rho_i^2 where sigma^aa > 0,
//   0 otherwise (Monaghan 2000; Gray, Monaghan & Swift 2001 for elastic solids).
//   Viscous heating de_i/dt = 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij, added in the next
//   step's energy update. The pressure work is that of update_energy_point
//   (time-centred p over the density change of the step), the deviatoric work
//   that of the strength update.
//
// Symmetry planes: ghost particles (the mirror images, across each plane, of
// every particle -- real or an earlier ghost -- within 2 h_max of it, velocity
// and stress reflected). A particle near the plane then sees the same
// neighbourhood as in the full problem; several planes give ghosts of ghosts
// (corners). Particles are not allowed behind a plane (drift_positions
// mirrors one that got there back, with its normal velocity reversed).
//
// Failed material: a particle whose damage has reached 1 (most converted
// particles: D >= 1 is a conversion criterion) keeps its history and record
// but, with failed_no_tension (default), no deviatoric stress and no negative
// pressure: it resists compression only, so particles do not hold fragments
// or each other together in tension (our choice; the issue is silent).
//
// Expanding gas. A particle whose neighbours have left it (detonation products
// flying apart) has no pair terms: its continuity density, hence its pressure
// and sound speed, stay as they were (finite and positive), and with bounded h
// its support stays finite (the unbounded h = h_factor (m/rho)^(1/3) of a
// dispersing cloud grows without limit). Explosive particles (JWL) with a
// burn fraction F < 1 keep the unreleased energy (1 - F) E0/rho0 in their
// pressure, as the elements do (solver/README.md), never in e.
//
// Stable time step (Monaghan 1992, with the particle speed):
//   dt = cfl min_i h_i / (c_i + |v_i| + 1.2 (alpha c_i + beta max_j |mu_ij|)),
// c_i the longitudinal sound speed (the signal speed of a solid).
//
// Threads: every loop is over particles, each particle sums over its own
// neighbours in the order of its list (cell order, then increasing index):
// the results are bit for bit the same on any thread count. The neighbour
// list and the scratch arrays live in Work and only grow; after the first
// steps the step allocates nothing.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/damage.h"
#include "solver/eos.h"
#include "solver/sph_particles.h"
#include "solver/strength.h"

namespace frag::sph {

// The material laws of one material (solver_materials parameter structs).
struct MaterialLaws {
  frag::mat::EosParams eos;            // equation of state
  frag::mat::StrengthParams strength;  // deviatoric strength (shear_modulus 0: none)
  frag::mat::DamageParams damage;      // Johnson-Cook damage (enabled false: none)
};

// A symmetry plane: points x with (x - point) . normal = 0; particles live on
// the side (x - point) . normal >= 0.
struct SymmetryPlane {
  std::array<double, 3> point{0, 0, 0};   // a point of the plane [m]
  std::array<double, 3> normal{1, 0, 0};  // unit normal into the material [-]
};

enum class DensityForm {
  continuity,  // d rho/dt = sum_j m_j v_ij . grad W (solids: free surfaces keep their density)
  summation,   // rho = sum_j m_j W_ij (gases; exact mass per kernel volume)
  // continuity, but never below m_i W(0, h_i), the particle's own share of
  // the summation density (rho_ref / 55 at h = 2 h_ref in 3D): the continuity
  // density of a particle whose neighbours fly off runs to zero in finite time
  // (its rate (1/rho_i) sum_j m_j v_ij . grad W grows as rho_i falls; seen in
  // expanding detonation products). The floor acts only on such a particle,
  // whose pressure is then small; the full summation density as a floor
  // would make density jumps (a particle near its own ghost) that no force
  // pays for. The solver's form.
  continuity_floor,
};

struct Params {
  int dim = 3;                       // 1, 2 or 3: coordinates beyond dim are ignored
  double h_factor = 1.3;             // h = h_factor * particle spacing, spacing (m/rho)^(1/dim) [-]
  bool variable_h = true;            // update h from the density every step
  double h_min_ratio = 0;            // h >= h_min_ratio h_ref (0: no lower bound) [-]
  double h_max_ratio = 0;            // h <= h_max_ratio h_ref (0: no upper bound) [-]
  DensityForm density = DensityForm::continuity;
  double visc_alpha = 1.0;           // Monaghan viscosity, linear coefficient [-]
  double visc_beta = 2.0;            // Monaghan viscosity, quadratic coefficient [-]
  double visc_eps = 0.01;            // singularity guard of mu [-]
  bool artificial_stress = true;     // Monaghan's (2000) artificial stress against the tensile instability
  double art_stress_eps = 0.3;       // its coefficient epsilon [-]
  int art_stress_n = 4;              // exponent n of f_ij^n [-]
  double cfl = 0.3;                  // safety factor of the stable time step [-]
  bool failed_no_tension = true;     // a particle with damage >= 1 carries no deviatoric stress and no
                                     // tension (s = 0, p >= 0): failed material flows, in compression only
  std::vector<SymmetryPlane> planes; // symmetry planes (ghost particles)
  std::vector<SymmetryPlane> walls;  // reflecting planes without ghosts: drift_positions mirrors a particle
                                     // that crossed one back, nothing else (a free surface to the pair
                                     // sums); for planes a particle set cannot mirror (axisymmetry: the axis
                                     // and planes r = const, sph_axi.h)
  std::vector<MaterialLaws> materials;  // indexed by Particles::material
};

// Neighbour lists (CSR over the real particles) and the kernel of each pair
// (W and dW/dr / r: 20 bytes a pair with the index; the gradient is formed
// from the positions where it is used).
struct NeighbourList {
  std::vector<std::int64_t> offset;  // neighbours of i are [offset[i], offset[i+1]) [-]
  std::vector<std::int32_t> index;   // neighbour entry j (real or ghost) [-]
  std::vector<double> w;             // W(r_ij, hbar_ij) [m^-dim]
  std::vector<double> dwr;           // (dW/dr)(r_ij, hbar_ij) / r_ij: grad_i W_ij = dwr (x_i - x_j) [m^-(dim+2)]
  // cell-list scratch
  std::vector<std::int64_t> cell_key;                        // cell of each entry (real and ghost) [-]
  std::vector<std::pair<std::int64_t, std::int32_t>> sorted;  // (cell, entry), sorted [-]
  std::vector<std::int64_t> cell_start;                      // dense table: cell c's entries start at cell_start[c] [-]
  std::vector<std::int32_t> count;                           // neighbours of each real particle [-]
  std::vector<std::vector<std::int32_t>> t_index;            // per-thread lists before joining [-]
  std::vector<std::vector<double>> t_w;                      // per-thread W [m^-dim]
  std::vector<std::vector<double>> t_grad;                   // per-thread dwr [m^-(dim+2)]
  std::vector<std::int64_t> t_first;                         // first particle of each thread's block [-]
  std::size_t pairs() const { return index.size(); }
};

// Scratch of the step (sized by the particles; only grows).
struct Work {
  NeighbourList nl;
  std::vector<double> accel;      // dv/dt at t_n, 3 per particle [m/s^2]
  std::vector<double> de_visc;    // viscous heating rate, per real particle [W/kg]
  std::vector<double> vel_grad;   // L = grad v, 9 per real particle, L[3a+b] = dv_a/dx_b [1/s]
  std::vector<double> rho_old;    // density at t_n [kg/m^3]
  std::vector<double> rho_kin;    // density of the continuity equation at t_n+1, before the floor [kg/m^3]
  std::vector<double> sig_rho2;   // sigma / rho^2, 6 per entry (real and ghost) [Pa m^6/kg^2]
  std::vector<double> art_stress; // R, 6 per entry [Pa m^6/kg^2]
  std::vector<double> mu_max;     // largest |mu_ij| of each real particle [m/s]
  double dt_prev = 0;             // the previous step's dt (0 before the first step) [s]
  double time = 0;                // t_n [s]
  std::int64_t steps = 0;         // steps taken
};

// --- phases ------------------------------------------------------------------
// h = h_factor (mass / density)^(1/dim), within [h_min_ratio, h_max_ratio] x
// h_ref, h_ref = h_factor (mass / density_ref)^(1/dim) (density_ref <= 0: no bounds).
// density is the mass per unit measure of the kernels' space (sph_axi.h: eta).
double smoothing_length(const Params& prm, double mass, double density, double density_ref);
// h_i = h_factor (m_i / rho_i)^(1/dim) for i in [0, n), within the bounds of prm
// (density_ref: the material's EOS reference density).
void update_smoothing_length(const Params& prm, Particles& p);
// v += a dt_kick for particles whose velocity is not prescribed.
void kick_velocities(Particles& p, std::span<const double> accel, double dt_kick);
// x += v dt; particles behind a symmetry plane or a wall are mirrored back.
void drift_positions(const Params& prm, Particles& p, double dt);
// Builds the ghosts of every symmetry plane (drops the old ones first).
void make_ghosts(const Params& prm, Particles& p);
// Copies the current state of each ghost's parent into it (same ghost set).
void refresh_ghosts(const Params& prm, Particles& p);
// Cell lists, neighbour lists of the real particles, W and grad W per pair.
void find_neighbours(const Params& prm, const Particles& p, NeighbourList& nl);
// L_i into out (9 per real particle). mid_dt > 0: the pair gradients at the
// mid-step positions x - v mid_dt/2 (as update_density; interact passes its dt).
void compute_velocity_gradient(const Params& prm, const Particles& p, const NeighbourList& nl,
                               std::span<double> out, double mid_dt = 0);
// rho_{n+1} (continuity from v and the old density, or summation). rho_kin
// (given: one per real particle) receives the continuity equation's density
// before the floor of continuity_floor (the summation density otherwise).
void update_density(const Params& prm, Particles& p, const NeighbourList& nl, double dt, double mid_dt = 0,
                    std::span<double> rho_kin = {});
// Strength, energy, pressure, sound speed, damage of every real particle over dt.
// rho_old: density at t_n; vel_grad: L; de_visc: viscous heating rate [W/kg];
// rho_kin (given): the density whose change from rho_old is the step's volume
// change in the energy equation (update_density's; empty: the density).
void update_materials(const Params& prm, Particles& p, double dt, std::span<const double> rho_old,
                      std::span<const double> vel_grad, std::span<const double> de_visc,
                      std::span<const double> rho_kin = {});
// Pressure, bulk and longitudinal sound speed from (rho, e) without a step (initial state).
void evaluate_state(const Params& prm, Particles& p);
// Artificial stress tensor R of every entry (real and ghost) into w.art_stress
// (zero when prm.artificial_stress is off), and sigma/rho^2 into w.sig_rho2.
void compute_pair_stresses(const Params& prm, const Particles& p, Work& w);
// dv/dt (3 per real particle; 0 for prescribed ones and in the components
// beyond dim), viscous heating, largest |mu|.
void compute_accelerations(const Params& prm, const Particles& p, const NeighbourList& nl,
                           std::span<const double> sig_rho2, std::span<const double> art_stress,
                           std::span<double> accel, std::span<double> de_visc, std::span<double> mu_max);
// The stable time step (cfl included) [s]; +inf without particles.
double compute_stable_dt(const Params& prm, const Particles& p, std::span<const double> mu_max);

// --- the integrator ----------------------------------------------------------
// Sizes the per-particle arrays of w to the real particles.
void size_work(const Particles& p, Work& w);
// Sizes the work arrays and computes the state, neighbours and accelerations
// at the initial time; returns the first stable dt.
double initialise(const Params& prm, Particles& p, Work& w, double time = 0);
// One leapfrog step of length dt (see the top of this file); returns the next stable dt.
// = kick_and_drift, interact.
double step(const Params& prm, Particles& p, Work& w, double dt);
// The first half of step: kick_velocities over (dt_prev + dt)/2, drift_positions over dt.
void kick_and_drift(const Params& prm, Particles& p, Work& w, double dt);
// Everything of a step after the particles have moved by dt (make_ghosts ..
// update_smoothing_length): for a driver that kicks and drifts the particles
// itself (the hex solver's cycle). Work::accel then holds a_{n+1}; contact
// forces (sph_contact.h) are added to it before the next kick. Particles
// appended since the last call get their work arrays here, but their state
// (pressure, sound speed) must come from evaluate_state first.
double interact(const Params& prm, Particles& p, Work& w, double dt);
// The accelerations (and viscous heating rates, signal speeds) of the
// present state, without advancing it: ghosts, neighbours, pair stresses,
// compute_accelerations. For particles appended between steps (a driver's
// conversion): without it their first kick has no pair force while their
// first density update already sees their neighbours' approach, and the
// work of that compression is stored as internal energy that no force took
// from the motion (an energy gain, seen in a struck rod: 10 J of 500).
// Returns the stable dt of the state.
// Particles first .. n-1 (appended by the conversion) of a JWL material
// whose density is below half the SPH summation density at their place,
// sum_j m_j W_ij with themselves, first take that density (and its
// smoothing length, pressure and sound speed; mass, momentum and specific
// energy unchanged): an element of products that stretched far before
// converting (V/V0 of 2e4-5e4 on the default scene) otherwise becomes a
// particle a thousand times less dense than those round it, whose pair
// force m_j p_i / rho_i^2 grad W throws it off in one step. (Half: the
// summation's own bias inside a cloud is a few per cent; lifting every
// particle to it, the default scene with SPH ended at an energy error of
// 0.29% at 300 us, against 0.21% lifting only those below half.)
double accelerations(const Params& prm, Particles& p, Work& w, std::size_t first = SIZE_MAX);

// --- diagnostics -------------------------------------------------------------
struct Totals {
  double mass = 0;            // sum m [kg]
  double momentum[3] = {0, 0, 0};  // sum m v [kg m/s]
  double abs_momentum = 0;    // sum m |v| [kg m/s]
  double kinetic = 0;         // sum m |v|^2 / 2 [J]
  double internal = 0;        // sum m e [J]
};
// Over the real particles, each sum exact (frag/exact_sum.h): the same in any order.
// energies_only: kinetic and internal alone (the solver's energy balance,
// every cycle; the others stay 0), two exact sums per particle instead of seven.
Totals totals(const Particles& p, bool energies_only = false);

// The first real particle with a non-finite position, velocity, density,
// pressure, sound speed, energy or deviatoric stress; -1 when all are finite.
std::int64_t first_non_finite(const Particles& p);

// Coefficient of variation (std / mean) of the distance from each listed real
// particle to its nearest neighbour in the lists of nl [-].
double nearest_neighbour_cov(const Particles& p, const NeighbourList& nl, std::span<const std::int32_t> which, int dim);

}  // namespace frag::sph
