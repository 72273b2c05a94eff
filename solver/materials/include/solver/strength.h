#pragma once
// Strength: Johnson-Cook flow stress (paper (1)-(3)) and the deviatoric stress
// update of one step (Jaumann rotation, elastic trial, radial return, plastic
// work heating).
//
// Point functions are inline (the solver may fuse them into its own element
// loop); the batch functions loop them over arrays of points of one material.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

#include "solver/point_history.h"
#include "solver/tensor6.h"

namespace frag {
struct Material;
}

namespace frag::mat {

// Parameters of the strength model of one material.
struct StrengthParams {
  double shear_modulus = 0;      // G [Pa]; 0: no deviatoric stress at all
  bool johnson_cook = false;     // true: Johnson-Cook yield; false: elastic without yield (when G > 0)
  double A = 0;                  // JC yield stress at zero plastic strain [Pa]
  double B = 0;                  // JC hardening modulus [Pa]
  double n = 1;                  // JC hardening exponent [-]
  double C = 0;                  // JC strain-rate coefficient [-]
  double m = 1;                  // JC thermal-softening exponent [-]
  double ref_strain_rate = 1;    // eps0 of (2) [1/s]
  double room_temperature = 294; // T_room of (3) [K]
  double melt_temperature = 0;   // T_melt of (3) [K]
  double specific_heat = 0;      // c_p [J/(kg K)]
  double taylor_quinney = 0.9;   // beta, fraction of plastic work that heats [-]
  bool heating = true;           // plastic work raises the temperature
  bool rate_floor = true;        // (2) enters (1) as max(rate*, 1): no softening below eps0
  int max_iterations = 40;       // cap on the iterations of the radial return
  double tolerance = 1e-12;      // relative tolerance on the von Mises stress in the return [-]
};

// Options a scene may set on top of the material's values.
struct StrengthOptions {
  bool heating = true;     // plastic-work heating on
  bool rate_floor = true;  // max(rate*, 1) in the rate term
};

// From a library material (strength "none" -> elastic with its shear modulus,
// or no strength when that is 0). Throws frag::Error (bad_input) naming the
// material and the field when a value the model needs is missing or invalid.
StrengthParams strength_params(const frag::Material& m, const StrengthOptions& opt = {});

// --- Johnson-Cook flow stress, paper (1)-(3) --------------------------------
//   sigma_y = [A + B eps_p^n] [1 + C ln rate*] [1 - T*^m]                  (1)
//   rate*   = eps_p_rate / eps0                                            (2)
//   T*      = (T - T_room) / (T_melt - T_room)                             (3)
// Guards (docs/physics.md, "Johnson-Cook strength"): rate* enters as max(rate*, 1) when rate_floor is on;
// with it off, the rate bracket is max(0, 1 + C ln rate*); T* is clamped to
// [0, 1] and sigma_y = 0 at T* = 1; eps_p < 0 is taken as 0.

// Homologous temperature T* of (3), clamped to [0, 1] [-]. T [K].
inline double jc_homologous_temperature(const StrengthParams& p, double T) {
  const double t = (T - p.room_temperature) / (p.melt_temperature - p.room_temperature);
  return std::clamp(t, 0.0, 1.0);
}

// Thermal bracket 1 - T*^m of (1) [-]; 0 at and above melt. T [K].
inline double jc_thermal_factor(const StrengthParams& p, double T) {
  const double ts = jc_homologous_temperature(p, T);
  return ts >= 1.0 ? 0.0 : 1.0 - std::pow(ts, p.m);
}

// Rate bracket 1 + C ln rate* of (1) with the guard above [-]. rate [1/s].
inline double jc_rate_factor(const StrengthParams& p, double rate) {
  double r = rate / p.ref_strain_rate;
  if (p.rate_floor) return 1.0 + p.C * std::log(std::max(r, 1.0));
  r = std::max(r, std::numeric_limits<double>::min());
  return std::max(0.0, 1.0 + p.C * std::log(r));
}

// Strain bracket A + B eps_p^n of (1) [Pa].
inline double jc_strain_term(const StrengthParams& p, double eps_p) {
  return p.A + p.B * std::pow(std::max(eps_p, 0.0), p.n);
}

// Johnson-Cook flow stress (1) [Pa]: eps_p [-], rate = plastic strain rate [1/s], T [K].
inline double jc_flow_stress(const StrengthParams& p, double eps_p, double rate, double T) {
  return jc_strain_term(p, eps_p) * jc_rate_factor(p, rate) * jc_thermal_factor(p, T);
}

// Batch form of (1): out[i] = sigma_y(eps_p[i], rate[i], T[i]) [Pa].
void jc_flow_stress(const StrengthParams& p, std::span<const double> eps_p, std::span<const double> rate,
                    std::span<const double> T, std::span<double> out);

// --- The deviatoric update of one step ---------------------------------------
// Inputs (point i): deviatoric stress s at t_n [Pa] (6 values, tensor6.h),
// strain rate D and spin W at t_{n+1/2} [1/s] (6 and 3 values), density rho at
// t_{n+1} [kg/m^3], time step dt [s], history at t_n.
// Outputs: s at t_{n+1}; eps_p, eps_p_rate, temperature at t_{n+1}; the
// deviatoric work of the step per unit current volume [J/m^3],
//   dev_work = 1/2 (s_rot + s_{n+1}) : D dt,
// for the energy equation (eos.h), and the plastic work per unit volume
// dW_p = sigma_y delta eps_p [J/m^3].
//
// Algorithm:
//  1. Jaumann rotation s_rot = Q s_n Q^T (tensor6.h, Hughes-Winget).
//  2. Elastic trial s_tr = s_rot + 2 G dev(D) dt; q_tr = sqrt(3/2 s_tr:s_tr).
//  3. Yield check against sigma_y(eps_p,n, rate 0, T_n) (with the rate floor
//     the rate bracket is then 1). Elastic: s = s_tr, eps_p_rate = 0.
//  4. Radial return, solved so that the flow stress uses this step's plastic
//     strain increment: find delta >= 0 with
//        g(delta) = q_tr - 3 G delta - sigma_y(eps_p,n + delta, delta/dt, T_n) = 0,
//     by Newton's method safeguarded by bisection on the bracket
//     [0, (q_tr - sigma_0)/(3G)] (g is decreasing; g(0) > 0 >= g at the
//     upper end, the perfectly plastic increment; without the rate floor the
//     upper end is q_tr/(3G)); iterated to |g| <= tolerance * q_tr. The first
//     iterate is the previous step's rate times dt (pass the history's
//     eps_p_rate in): steady flow converges in 2-3 evaluations, those after
//     the first mostly without transcendentals (series, see strength.cpp).
//     Without a guess (first yield) the start is the smallest of the
//     increments that elasticity, hardening or the rate term alone would need
//     to take up the overstress: 3-5 evaluations on average, at most 9 over
//     10^5 random states. The kink of the rate floor at rate* = 1 is handled
//     (iterates that would cross it are put on it). Temperature is explicit: T_n in the return, heating added after.
//     s = s_tr sigma_y / q_tr, so sqrt(3/2 s:s) equals the flow stress of the
//     updated history to round-off. At T* = 1 (molten) s = 0.
//  5. dW_p = sigma_y delta; with heating T += beta dW_p / (rho c_p).
struct PointStepResult {
  double dev_work = 0;      // 1/2 (s_rot + s_new) : D dt [J/m^3]
  double plastic_work = 0;  // sigma_y delta eps_p [J/m^3]
};

// Radial return of a trial state (step 4 above): returns delta eps_p >= 0 and
// the flow stress sigma_y at the solution (sigma_y = q_tr when elastic).
struct ReturnResult {
  double delta = 0;   // plastic strain increment [-]
  double sigma_y = 0; // flow stress at eps_p + delta, delta/dt, T [Pa]
  int iterations = 0; // Newton/bisection iterations used
};
ReturnResult jc_radial_return(const StrengthParams& p, double q_trial, double eps_p, double T, double dt,
                              double rate_guess);

// One point (s, d: 6 values; w: 3 values). eps_p_rate on entry: the previous
// step's rate (the return's first guess; 0 works, at the cost of iterations).
PointStepResult update_deviatoric_point(const StrengthParams& p, double dt, const double* d, const double* w,
                                        double rho, double* s, double& eps_p, double& eps_p_rate,
                                        double& temperature);

// update_deviatoric_point in two parts, for a caller that runs the first over
// several points at once (the solver: one point per SIMD lane) and the second
// point by point; for G > 0 and dt > 0, update_deviatoric_point is exactly
// deviatoric_trial followed by deviatoric_return_point.
// Steps 1-2: s <- the rotated stress plus 2 G dev(D) dt (the trial), s_rot <-
// the rotated stress. T: double, or a GCC vector of doubles (one point per
// lane, the same operations on each).
template <class T>
inline __attribute__((always_inline)) void deviatoric_trial(double G, double dt, const T* d, const T* w, T* s,
                                                            T* s_rot) {
  jaumann_rotate6(s, w, dt);
  for (int k = 0; k < 6; ++k) s_rot[k] = s[k];
  T dd[6];
  deviator6(d, dd);
  for (int k = 0; k < 6; ++k) s[k] += 2.0 * G * dt * dd[k];
}
// Steps 3-5 from the trial s and the rotated s_rot.
PointStepResult deviatoric_return_point(const StrengthParams& p, double dt, const double* d, double rho,
                                        const double* s_rot, double* s, double& eps_p, double& eps_p_rate,
                                        double& temperature);

// A batch of n points of one material: d (6n), w (3n), rho (n), s (6n, in/out),
// history (n), dev_work (n, out), plastic_work (n, out; may be empty).
void update_deviatoric_stress(const StrengthParams& p, double dt, std::span<const double> d,
                              std::span<const double> w, std::span<const double> rho, std::span<double> s,
                              const HistorySpan& h, std::span<double> dev_work,
                              std::span<double> plastic_work = {});

}  // namespace frag::mat
