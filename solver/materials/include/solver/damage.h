#pragma once
// Johnson-Cook damage: fracture strain (paper (4)) and damage accumulation (5).
//   eps_f = [D1 + D2 exp(D3 sigma*)] [1 + D4 ln rate*] [1 + D5 T*]          (4)
//   D     = sum over steps of delta eps_p / (f eps_f)                      (5)
// sigma* = sigma_m / sigma_eq the stress triaxiality, sigma_m = -p the mean
// stress (tension positive), sigma_eq the von Mises stress; rate* and T* as in
// (2), (3); f the point's fracture factor (Weibull (6), 1 without variability).
//
// Guards:
//  - rate*: max(rate*, 1) when rate_floor is on (as for strength); T* clamped to [0, 1].
//  - triaxiality clamped to [triax_min, triax_max] (defaults: no clamp);
//  - eps_f >= eps_f_min > 0: (4) reaches zero and then goes negative at high
//    triaxiality for sets with D1 < 0 (the original Armco set at
//    sigma* = ln(-D1/D2)/D3 = 1.922); there the floor holds, so a point fails
//    after eps_f_min of plastic strain instead of dividing by zero or
//    "healing" with a negative increment;
//  - sigma_eq = 0 (no deviatoric stress): sigma* = 0 (it then has no plastic
//    increment to damage it anyway).
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "solver/point_history.h"

namespace frag {
struct Material;
}

namespace frag::mat {

struct DamageParams {
  bool enabled = false;          // false: damage stays 0
  double D1 = 0, D2 = 0, D3 = 0, D4 = 0, D5 = 0;  // Johnson-Cook (4) [-]
  double ref_strain_rate = 1;    // eps0 [1/s]
  double room_temperature = 294; // [K]
  double melt_temperature = 0;   // [K]
  bool rate_floor = true;        // max(rate*, 1) in the rate bracket
  double triax_min = -std::numeric_limits<double>::infinity();  // lower clamp on sigma* [-]
  double triax_max = std::numeric_limits<double>::infinity();   // upper clamp on sigma* [-]
  double eps_f_min = 0.01;       // floor on eps_f [-] (an assumption of this project; a scene may change it)
};

// From a library material (damage "none" -> disabled). Throws frag::Error
// (bad_input) naming the material and the field when a value is invalid.
DamageParams damage_params(const frag::Material& m, bool rate_floor = true);

// Triaxiality sigma* = -p / sigma_eq, clamped as above [-]. p [Pa], sigma_eq [Pa].
inline double jc_triaxiality(const DamageParams& d, double p, double sigma_eq) {
  const double t = sigma_eq > 0.0 ? -p / sigma_eq : 0.0;
  return std::clamp(t, d.triax_min, d.triax_max);
}

// Fracture strain (4) [-] with the guards above: triax [-] (already clamped),
// rate = plastic strain rate [1/s], T [K].
inline double jc_fracture_strain(const DamageParams& d, double triax, double rate, double T) {
  const double r = rate / d.ref_strain_rate;
  const double rate_term =
      1.0 + d.D4 * std::log(d.rate_floor ? std::max(r, 1.0) : std::max(r, std::numeric_limits<double>::min()));
  double ts = (T - d.room_temperature) / (d.melt_temperature - d.room_temperature);
  ts = std::isfinite(ts) ? std::clamp(ts, 0.0, 1.0) : 0.0;
  const double eps_f = (d.D1 + d.D2 * std::exp(d.D3 * triax)) * rate_term * (1.0 + d.D5 * ts);
  return std::max(d.eps_f_min, eps_f);  // this order also maps a NaN to the floor
}

// Damage increment (5) of one step: delta eps_p / (f eps_f) [-].
inline double jc_damage_increment(const DamageParams& d, double delta_eps_p, double factor, double eps_f) {
  return delta_eps_p / (factor * eps_f);
}

// Batch over n points: pressure p (n) [Pa] and deviatoric stress s (6n) [Pa] at
// t_{n+1}, history at t_{n+1} after update_deviatoric_stress (its eps_p_rate
// times dt is the step's plastic increment); adds (5) to hist.damage.
void update_damage(const DamageParams& d, double dt, std::span<const double> p, std::span<const double> s,
                   const HistorySpan& hist);

}  // namespace frag::mat
