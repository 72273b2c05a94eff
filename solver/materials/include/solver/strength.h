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
#include <string>

#include "solver/point_history.h"
#include "solver/tensor6.h"

namespace frag {
struct Material;
}

namespace frag::mat {

// The rate argument of (2) (scene [solver] rate_argument): the plastic strain
// rate of the step, solved with the return map (the default), or the
// equivalent deviatoric total strain rate of the step,
//   rate = sqrt(2/3 dev(D):dev(D)),
// known before the return (the rate bracket is then a constant of the step).
enum class RateArgument { plastic, total };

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
  RateArgument rate_argument = RateArgument::plastic;  // what the rate of (2) is
  int max_iterations = 40;       // cap on the iterations of the radial return
  double tolerance = 1e-12;      // relative tolerance on the von Mises stress in the return [-]
};

// Options a scene may set on top of the material's values.
struct StrengthOptions {
  bool heating = true;     // plastic-work heating on
  bool rate_floor = true;  // max(rate*, 1) in the rate term
  RateArgument rate_argument = RateArgument::plastic;  // the rate of (2)
};

// "plastic" or "total" (scene [solver] rate_argument); throws frag::Error
// (bad_input) naming `where` for anything else.
RateArgument rate_argument_from(const std::string& name, const std::string& where);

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
template <class T>
inline __attribute__((always_inline)) T jc_homologous_temperature(const StrengthParams& p, T temp) {
  const T t = (temp - p.room_temperature) / (p.melt_temperature - p.room_temperature);
  return simd::clamp(t, T{}, simd::splat<T>(1.0));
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

// Johnson-Cook flow stress (1) [Pa]: eps_p [-], rate = the rate argument (plastic or total strain rate) [1/s], T [K].
inline double jc_flow_stress(const StrengthParams& p, double eps_p, double rate, double T) {
  return jc_strain_term(p, eps_p) * jc_rate_factor(p, rate) * jc_thermal_factor(p, T);
}

// Batch form of (1): out[i] = sigma_y(eps_p[i], rate[i], T[i]) [Pa].
void jc_flow_stress(const StrengthParams& p, std::span<const double> eps_p, std::span<const double> rate,
                    std::span<const double> T, std::span<double> out);

// Equivalent strain rate of a rate of deformation D (6 values): sqrt(2/3
// dev(D):dev(D)) [1/s] (for D = diag(r, -r/2, -r/2), r).
template <class T>
inline __attribute__((always_inline)) T equivalent_strain_rate(const T* d) {
  T dd[6];
  deviator6(d, dd);
  return simd::sqrt<T>((2.0 / 3.0) * ddot6(dd, dd));
}

// Johnson-Cook points that cannot yield in this step, whatever the rate: with
// the rate floor, never flowed nor heated (eps_p <= 0, T <= T_room: the flow
// stress at zero increment is A, times a rate bracket >= 1) and q_trial <= A.
// jc_radial_return returns the trial for them at once (no thermal bracket, no
// power), and the solver checks a block of points with it before any return.
// A mask (solver/simd.h) for T a vector.
template <class T>
inline __attribute__((always_inline)) auto cannot_yield(const StrengthParams& p, T q_tr, T eps_p, T temperature) {
  const bool virgin_rule = p.rate_floor && p.melt_temperature > p.room_temperature;
  if constexpr (std::is_same_v<T, double>) {
    return virgin_rule && eps_p <= 0.0 && temperature <= p.room_temperature && q_tr <= p.A;
  } else {
    const auto m = (eps_p <= 0.0) & (temperature <= p.room_temperature) & (q_tr <= p.A);
    return virgin_rule ? m : decltype(m){};
  }
}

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
//     the rate bracket is then 1); with rate_argument total, against
//     sigma_y(eps_p,n, total rate, T_n). Elastic: s = s_tr, eps_p_rate = 0.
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
//     (iterates that would cross it are put on it). With rate_argument
//     total the rate bracket is that of the total rate (passed in), fixed
//     over the iterations: only the hardening depends on delta. Temperature is explicit: T_n in the return, heating added after.
//     s = s_tr sigma_y / q_tr, so sqrt(3/2 s:s) equals the flow stress of the
//     updated history to round-off. At T* = 1 (molten) s = 0.
//  5. dW_p = sigma_y delta; with heating T += beta dW_p / (rho c_p).
template <class T>
struct PointStep {
  T dev_work{};      // 1/2 (s_rot + s_new) : D dt [J/m^3]
  T plastic_work{};  // sigma_y delta eps_p [J/m^3]
};
using PointStepResult = PointStep<double>;

// Radial return of a trial state (step 4 above): returns delta eps_p >= 0 and
// the flow stress sigma_y at the solution (sigma_y = q_tr when elastic).
struct ReturnResult {
  double delta = 0;   // plastic strain increment [-]
  double sigma_y = 0; // flow stress at eps_p + delta, delta/dt, T [Pa]
  int iterations = 0; // Newton/bisection iterations used
};
// total_rate: the equivalent total strain rate of the step (used with
// rate_argument total only) [1/s].
ReturnResult jc_radial_return(const StrengthParams& p, double q_trial, double eps_p, double T, double dt,
                              double rate_guess, double total_rate = 0.0);

// The radial return (jc_radial_return) written once for a double and for a
// vector of points (solver/simd.h): every lane follows the iterations of its
// point as a double would, bit for bit (branches of one point are selects;
// lanes that have converged stay as they are while the others iterate; the
// transcendentals are taken one lane at a time, where a lane needs them).
// iterations: the most any lane used.
template <class T>
struct ReturnLanes {
  T delta{};    // plastic strain increment [-]
  T sigma_y{};  // flow stress at eps_p + delta, the rate, T [Pa]
  int iterations = 0;
};
template <class T>
inline __attribute__((always_inline)) ReturnLanes<T> jc_return(const StrengthParams& p, T q_tr, T eps_p, T temp,
                                                               double dt, T rate_guess, T total_rate) {
  using simd::mand, simd::mnot, simd::mor, simd::select, simd::splat, simd::where;
  using M = simd::mask_t<T>;
  auto lane = [](T v, int l) __attribute__((always_inline)) { return simd::lane(v, l); };
  ReturnLanes<T> r;
  // A point that has not yet flowed nor been heated (eps_p <= 0, T <= T_room,
  // most of a casing before the shock reaches it) has theta = 1 and e0^n = 0
  // below: sigma_0 = A exactly (times a rate bracket >= 1), checked without
  // the homologous temperature's division (the same result as the general
  // path, bit for bit).
  M done = cannot_yield(p, q_tr, eps_p, temp);
  r.sigma_y = select(done, q_tr, T{});
  if (simd::all(done)) return r;
  // The rate bracket of the total rate, fixed over the step (1: the plastic form).
  const bool total = p.rate_argument == RateArgument::total;
  T R = splat<T>(1.0);
  if (total) R = where(mnot(done), R, [&](int l) __attribute__((always_inline)) { return jc_rate_factor(p, lane(total_rate, l)); });
  const double G3 = 3.0 * p.shear_modulus;
  // Thermal bracket, fixed over the step (temperature explicit). Powers are
  // taken as exp(n log x) (cheaper than std::pow, same accuracy to ~1e-15).
  const T ts = jc_homologous_temperature(p, temp);
  T theta = select(ts <= 0.0, splat<T>(1.0), T{});
  theta = where(mand(mnot(done), mand(mnot(ts <= 0.0), mnot(ts >= 1.0))), theta,
                [&](int l) __attribute__((always_inline)) { return 1.0 - std::exp(p.m * std::log(lane(ts, l))); });
  const M molten = mand(mnot(done), theta <= 0.0);  // no deviatoric stress
  r.delta = select(molten, q_tr / G3, r.delta);
  r.sigma_y = select(molten, T{}, r.sigma_y);
  done = mor(done, molten);
  // Yield check with zero plastic rate in this step: rate bracket 1 with the
  // floor, 0 without it; in the total form, that of the total rate.
  const T e0 = simd::max(eps_p, T{});
  const T ep0 = where(mand(mnot(done), e0 > 0.0), T{}, [&](int l) __attribute__((always_inline)) { return std::exp(p.n * std::log(lane(e0, l))); });  // e0^n
  const T sig0 = total ? theta * (p.A + p.B * ep0) * R : (p.rate_floor ? theta * (p.A + p.B * ep0) : T{});
  const M elastic = mand(mnot(done), q_tr <= sig0);
  r.sigma_y = select(elastic, q_tr, r.sigma_y);
  done = mor(done, elastic);
  if (simd::all(done)) return r;
  const M newton = mnot(done);
  // sigma_y(delta) and its derivative; rate* = delta / (dt eps0).
  // Powers and logarithms of the iterates: each evaluation starts from the
  // last one taken exactly (first e0^n above), and when the relative change x
  // is below 0.02 uses the binomial series of (1 + x)^n to x^7 (truncation
  // |C(n,8)| x^8 < 1e-15 for 0 < n <= 1) and that of log1p to x^7 (truncation
  // x^8/8 < 4e-15, times C in the rate bracket): the Newton iterates after
  // the first cost no transcendental, nor the first one once eps_p > 50 delta.
  const double inv_rate = 1.0 / (dt * p.ref_strain_rate);
  const double n = p.n;
  const double c2 = (n - 1.0) / 2.0, c3 = (n - 2.0) / 3.0, c4 = (n - 3.0) / 4.0, c5 = (n - 4.0) / 5.0,
               c6 = (n - 5.0) / 6.0, c7 = (n - 6.0) / 7.0;
  constexpr double kSeries = 0.02;
  // (Reciprocals are kept so that an evaluation costs two divisions.)
  T base_e = e0, base_ep = ep0, base_ie = select(e0 > 0.0, 1.0 / e0, T{});  // last exact e, e^n, 1/e
  T base_d = splat<T>(-1.0), base_ln{}, base_id{};  // last exact delta, ln(delta / (dt eps0)), 1/delta
  // Each for the lanes of `act` only (the others' bases stay).
  auto pow_n = [&](T e, M act) __attribute__((always_inline)) {
    const T x = (e - base_e) * base_ie;
    const M series = mand(base_e > 0.0, simd::abs(x) < kSeries);
    const M exact = mand(act, mnot(series));
    if (simd::any(exact)) {
      base_e = select(exact, e, base_e);
      base_ie = select(exact, select(e > 0.0, 1.0 / e, T{}), base_ie);
      base_ep = where(exact, base_ep, [&](int l) __attribute__((always_inline)) {
        const double el = lane(e, l);
        return el > 0.0 ? std::exp(n * std::log(el)) : 0.0;
      });
    }
    return select(series,
                  base_ep * (1.0 + n * x * (1.0 + c2 * x * (1.0 + c3 * x * (1.0 + c4 * x * (1.0 + c5 * x * (1.0 + c6 * x * (1.0 + c7 * x))))))),
                  base_ep);
  };
  auto log_rate = [&](T delta, T inv_delta, M act) __attribute__((always_inline)) {  // ln rate* = ln(delta / (dt eps0))
    const T y = (delta - base_d) * base_id;
    const M series = mand(base_d > 0.0, simd::abs(y) < kSeries);
    const M exact = mand(act, mnot(series));
    if (simd::any(exact)) {
      base_d = select(exact, delta, base_d);
      base_id = select(exact, inv_delta, base_id);
      base_ln = where(exact, base_ln, [&](int l) __attribute__((always_inline)) { return std::log(lane(delta, l) * inv_rate); });
    }
    return select(series, base_ln + y * (1.0 + y * (-1.0 / 2 + y * (1.0 / 3 + y * (-1.0 / 4 + y * (1.0 / 5 + y * (-1.0 / 6 + y / 7)))))),
                  base_ln);
  };
  auto flow = [&](T delta, T& dsig, M act) __attribute__((always_inline)) {
    const T e = e0 + delta;
    const T ep = pow_n(e, act);
    const T strain = p.A + p.B * ep;
    const T dstrain = select(e > 0.0, p.B * n * ep / e, splat<T>(std::numeric_limits<double>::infinity()));
    const T rs = delta * inv_rate;
    T rate = splat<T>(1.0), drate{};
    if (total) {
      rate = R;
    } else if (p.rate_floor) {
      const M on = rs >= 1.0;  // at rate* = 1 the slope of the log side (the kink's right derivative)
      const T id = 1.0 / delta;
      rate = select(on, 1.0 + p.C * log_rate(delta, id, mand(act, on)), rate);
      drate = select(on, p.C * id, drate);
    } else {
      const M on = delta > 0.0;
      const T id = 1.0 / delta;
      const T v = 1.0 + p.C * log_rate(delta, id, mand(act, on));
      rate = select(mand(on, v > 0.0), v, T{});
      drate = select(mand(on, v > 0.0), p.C * id, drate);
    }
    dsig = theta * (dstrain * rate + strain * drate);
    return theta * strain * rate;
  };
  // Bracket: g(0) > 0; with the floor sigma_y >= sig0, so the perfectly
  // plastic increment (q_tr - sig0)/3G is an upper bound; without it q_tr/3G.
  T lo{}, hi = (q_tr - sig0) / G3;
  // First guess: the increment at the previous step's plastic rate (steady
  // flow converges in one or two iterations). Without one (first yield), the
  // smallest of three estimates, each of one term taking up the overstress
  // q_tr - sig0 alone: elasticity, hi; hardening, (q_tr - sig0)/H0 with
  // H0 = theta B n e0^(n-1) (for e0 = 0: ((q_tr - sig0)/(theta B))^(1/n));
  // rate, delta_k exp((q_tr - sig_h)/(C sig_h)) with sig_h = theta (A + B e0^n)
  // and delta_k = dt eps0 (rate* = 1).
  T delta = rate_guess * dt;
  const M guess_out = mand(newton, mnot(mand(delta > lo, delta < hi)));
  if (simd::any(guess_out)) {
    const T over = q_tr - sig0;
    T d = hi;
    const T thR = total ? theta * R : theta;  // the factor of the hardening term
    if (p.B > 0.0) {
      T dh = over / (thR * p.B * n * ep0 / e0);
      dh = where(mand(guess_out, mnot(e0 > 0.0)), dh,
                 [&](int l) __attribute__((always_inline)) { return std::exp(std::log(lane(over, l) / (lane(thR, l) * p.B)) / n); });
      d = select(dh > 0.0, simd::min(d, dh), d);
    }
    if (p.C > 0.0 && !total) {
      const T sig_h = theta * (p.A + p.B * ep0);
      const T x = (q_tr - sig_h) / (p.C * sig_h);
      const M small = mand(guess_out, x < 700.0);
      const T ex = where(small, T{}, [&](int l) __attribute__((always_inline)) { return std::exp(lane(x, l)); });
      d = select(small, simd::min(d, dt * p.ref_strain_rate * ex), d);
    }
    d = select(mnot(mand(d > lo, d <= hi)), hi, d);
    delta = select(guess_out, d, delta);
  }
  // Bisection when Newton leaves the bracket: geometric when the bracket spans
  // more than a factor 4 (roots can be 1e-14 at first yield), and from lo = 0
  // a factor 16 below hi.
  auto bisect = [&]() __attribute__((always_inline)) {
    return select(lo <= 0.0, hi / 16.0, select(hi > 4.0 * lo, simd::sqrt(lo * hi), 0.5 * (lo + hi)));
  };
  // With the rate floor, sigma_y has a kink at rate* = 1 (delta_k = dt eps0):
  // an iterate that would cross it is put on it instead, so that the
  // bracket then holds one smooth piece and Newton converges fast on it.
  const double delta_k = p.rate_floor && !total ? dt * p.ref_strain_rate : -1.0;
  T sig{}, dsig{};
  const T tol = p.tolerance * q_tr;
  M active = newton;
  for (int it = 1; it <= p.max_iterations && simd::any(active); ++it) {
    r.iterations = it;
    T ds;
    const T s1 = flow(delta, ds, active);
    sig = select(active, s1, sig);
    dsig = select(active, ds, dsig);
    const T g = q_tr - G3 * delta - sig;
    active = mand(active, mnot(simd::abs(g) <= tol));
    if (!simd::any(active)) break;
    lo = select(mand(active, g > 0.0), delta, lo);
    hi = select(mand(active, mnot(g > 0.0)), delta, hi);
    const T dg = -G3 - dsig;  // < 0
    T next = select(dg - dg == 0.0, delta - g / dg, bisect());
    next = select(mnot(mand(next > lo, next < hi)), bisect(), next);
    next = select(mand(mand(lo < delta_k, delta_k < hi), (next - delta_k) * (delta - delta_k) < 0.0), splat<T>(delta_k),
                  next);
    // Converged in delta (the increment no longer changes to 1e-14): take it.
    const M fin = mand(active, mor(hi - lo <= 1e-15 * hi, simd::abs(next - delta) <= 1e-14 * delta));
    delta = select(active, next, delta);
    if (simd::any(fin)) {
      const T s2 = flow(delta, ds, fin);
      sig = select(fin, s2, sig);
      dsig = select(fin, ds, dsig);
      active = mand(active, mnot(fin));
    }
  }
  r.delta = select(newton, delta, r.delta);
  r.sigma_y = select(newton, sig, r.sigma_y);
  return r;
}


// One point (s, d: 6 values; w: 3 values). eps_p_rate on entry: the previous
// step's rate (the return's first guess; 0 works, at the cost of iterations).
PointStepResult update_deviatoric_point(const StrengthParams& p, double dt, const double* d, const double* w,
                                        double rho, double* s, double& eps_p, double& eps_p_rate,
                                        double& temperature);

// update_deviatoric_point in two parts, for a caller that runs the first over
// several points at once (the solver: one point per SIMD lane) and the second
// point by point; for G > 0 and dt > 0, update_deviatoric_point is exactly
// deviatoric_trial followed by deviatoric_return_point.
// Steps 1-2: s <- the stress rotated to the mid-step plus 2 G dev(D) dt (the
// trial; D and W are the mid-step's, so the increment is added in the frame
// of the mid-step), s_rot <- the rotated stress. T: double, or a GCC vector
// of doubles (one point per lane, the same operations on each). The caller
// finishes with deviatoric_rotate_last after the return.
template <class T>
inline __attribute__((always_inline)) void deviatoric_trial(double G, double dt, const T* d, const T* w, T* s,
                                                            T* s_rot) {
  jaumann_rotate6(s, w, 0.5 * dt);
  for (int k = 0; k < 6; ++k) s_rot[k] = s[k];
  T dd[6];
  deviator6(d, dd);
  for (int k = 0; k < 6; ++k) s[k] += 2.0 * G * dt * dd[k];
}
// Step 6: the returned stress, in the mid-step's frame, rotated on to t^(n+1)
// by the second half of the step's rotation.
template <class T>
inline __attribute__((always_inline)) void deviatoric_rotate_last(const T* w, double dt, T* s) {
  jaumann_rotate6(s, w, 0.5 * dt);
}
// Steps 3-5 from the trial s and the rotated s_rot; deviatoric_return is the
// same for T a vector of points (one per lane, bit for bit those of
// deviatoric_return_point).
template <class T>
inline __attribute__((always_inline)) PointStep<T> deviatoric_return(const StrengthParams& p, double dt, const T* d,
                                                                     T rho, const T* s_rot, T* s, T& eps_p,
                                                                     T& eps_p_rate, T& temperature) {
  using simd::select;
  PointStep<T> out;
  // 3.-4. Yield check and radial return.
  const T rate_prev = eps_p_rate;
  eps_p_rate = T{};
  if (p.johnson_cook) {
    const T q_tr = von_mises6(s);
    const T total_rate = p.rate_argument == RateArgument::total ? equivalent_strain_rate(d) : T{};
    const ReturnLanes<T> rr = jc_return(p, q_tr, eps_p, temperature, dt, rate_prev, total_rate);
    const auto flowed = rr.delta > 0.0;
    if (simd::any(flowed)) {
      const T f = select(q_tr > 0.0, rr.sigma_y / q_tr, T{});
      for (int k = 0; k < 6; ++k) s[k] = select(flowed, s[k] * f, s[k]);
      eps_p = select(flowed, eps_p + rr.delta, eps_p);
      eps_p_rate = select(flowed, rr.delta / dt, eps_p_rate);
      // 5. Plastic work and heating.
      out.plastic_work = select(flowed, rr.sigma_y * rr.delta, out.plastic_work);
      if (p.heating)
        temperature = select(simd::mand(flowed, rho > 0.0),
                             temperature + p.taylor_quinney * out.plastic_work / (rho * p.specific_heat), temperature);
    }
  }
  T s_mid[6];
  for (int k = 0; k < 6; ++k) s_mid[k] = 0.5 * (s_rot[k] + s[k]);
  out.dev_work = ddot6(s_mid, d) * dt;
  return out;
}
inline PointStepResult deviatoric_return_point(const StrengthParams& p, double dt, const double* d, double rho,
                                               const double* s_rot, double* s, double& eps_p, double& eps_p_rate,
                                               double& temperature) {
  return deviatoric_return<double>(p, dt, d, rho, s_rot, s, eps_p, eps_p_rate, temperature);
}

// A batch of n points of one material: d (6n), w (3n), rho (n), s (6n, in/out),
// history (n), dev_work (n, out), plastic_work (n, out; may be empty).
void update_deviatoric_stress(const StrengthParams& p, double dt, std::span<const double> d,
                              std::span<const double> w, std::span<const double> rho, std::span<double> s,
                              const HistorySpan& h, std::span<double> dev_work,
                              std::span<double> plastic_work = {});

}  // namespace frag::mat
