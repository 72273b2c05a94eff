// Strength: see solver/strength.h.
#include "solver/strength.h"

#include <string>

#include "frag/error.h"
#include "frag/materials.h"

namespace frag::mat {

namespace {

void require(bool ok, const frag::Material& m, const char* field, const std::string& expected) {
  if (!ok)
    throw frag::input_error("material '" + m.name + "': field '" + field + "' " + expected +
                            " (needed by the strength model)");
}

}  // namespace

StrengthParams strength_params(const frag::Material& m, const StrengthOptions& opt) {
  StrengthParams p;
  p.heating = opt.heating;
  p.rate_floor = opt.rate_floor;
  p.shear_modulus = std::isfinite(m.shear_modulus) ? m.shear_modulus : 0.0;
  require(p.shear_modulus >= 0, m, "shear_modulus", "must be >= 0 Pa");
  if (m.strength != frag::StrengthKind::johnson_cook) return p;  // elastic (G > 0) or none
  p.johnson_cook = true;
  require(p.shear_modulus > 0, m, "shear_modulus", "must be > 0 Pa for Johnson-Cook strength");
  require(std::isfinite(m.jc_A) && m.jc_A >= 0, m, "jc_A", "must be a finite stress >= 0 Pa");
  require(std::isfinite(m.jc_B) && m.jc_B >= 0, m, "jc_B", "must be a finite stress >= 0 Pa");
  require(std::isfinite(m.jc_n) && m.jc_n > 0, m, "jc_n", "must be > 0");
  require(std::isfinite(m.jc_C) && m.jc_C >= 0, m, "jc_C", "must be >= 0");
  require(std::isfinite(m.jc_m) && m.jc_m > 0, m, "jc_m", "must be > 0");
  require(std::isfinite(m.ref_strain_rate) && m.ref_strain_rate > 0, m, "ref_strain_rate", "must be > 0 1/s");
  require(std::isfinite(m.room_temperature) && m.room_temperature > 0, m, "room_temperature", "must be > 0 K");
  require(std::isfinite(m.melt_temperature) && m.melt_temperature > m.room_temperature, m, "melt_temperature",
          "must be above room_temperature");
  require(std::isfinite(m.taylor_quinney) && m.taylor_quinney >= 0 && m.taylor_quinney <= 1, m, "taylor_quinney",
          "must lie in [0, 1]");
  if (opt.heating)
    require(std::isfinite(m.specific_heat) && m.specific_heat > 0, m, "specific_heat",
            "must be > 0 J/(kg K) when plastic heating is on");
  p.A = m.jc_A;
  p.B = m.jc_B;
  p.n = m.jc_n;
  p.C = m.jc_C;
  p.m = m.jc_m;
  p.ref_strain_rate = m.ref_strain_rate;
  p.room_temperature = m.room_temperature;
  p.melt_temperature = m.melt_temperature;
  p.specific_heat = m.specific_heat;
  p.taylor_quinney = m.taylor_quinney;
  return p;
}

void jc_flow_stress(const StrengthParams& p, std::span<const double> eps_p, std::span<const double> rate,
                    std::span<const double> T, std::span<double> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = jc_flow_stress(p, eps_p[i], rate[i], T[i]);
}

ReturnResult jc_radial_return(const StrengthParams& p, double q_tr, double eps_p, double T, double dt,
                              double rate_guess) {
  ReturnResult r;
  // A point that has not yet flowed nor been heated (eps_p <= 0, T <= T_room,
  // most of a casing before the shock reaches it) has theta = 1 and e0^n = 0
  // below: sigma_0 = A exactly, checked without the homologous temperature's
  // division (the same result as the general path, bit for bit).
  if (p.rate_floor && eps_p <= 0.0 && T <= p.room_temperature && q_tr <= p.A &&
      p.melt_temperature > p.room_temperature) {
    r.sigma_y = q_tr;
    return r;
  }
  const double G3 = 3.0 * p.shear_modulus;
  // Thermal bracket, fixed over the step (temperature explicit). Powers are
  // taken as exp(n log x) (cheaper than std::pow, same accuracy to ~1e-15).
  const double ts = jc_homologous_temperature(p, T);
  const double theta = ts <= 0.0 ? 1.0 : (ts >= 1.0 ? 0.0 : 1.0 - std::exp(p.m * std::log(ts)));
  if (theta <= 0.0) {  // molten: no deviatoric stress
    r.delta = q_tr / G3;
    r.sigma_y = 0.0;
    return r;
  }
  // Yield check with zero plastic rate in this step: rate bracket 1 with the
  // floor, 0 without it.
  const double e0 = std::max(eps_p, 0.0);
  const double ep0 = e0 > 0.0 ? std::exp(p.n * std::log(e0)) : 0.0;  // e0^n
  const double sig0 = p.rate_floor ? theta * (p.A + p.B * ep0) : 0.0;
  if (q_tr <= sig0) {
    r.sigma_y = q_tr;
    return r;
  }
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
  double base_e = e0, base_ep = ep0, base_ie = e0 > 0.0 ? 1.0 / e0 : 0.0;  // last exact e, e^n, 1/e
  double base_d = -1.0, base_ln = 0.0, base_id = 0.0;  // last exact delta, ln(delta / (dt eps0)), 1/delta
  auto pow_n = [&](double e) {
    if (base_e > 0.0) {
      const double x = (e - base_e) * base_ie;
      if (std::abs(x) < kSeries)
        return base_ep *
               (1.0 + n * x * (1.0 + c2 * x * (1.0 + c3 * x * (1.0 + c4 * x * (1.0 + c5 * x * (1.0 + c6 * x * (1.0 + c7 * x)))))));
    }
    base_e = e;
    base_ie = e > 0.0 ? 1.0 / e : 0.0;
    base_ep = e > 0.0 ? std::exp(n * std::log(e)) : 0.0;
    return base_ep;
  };
  auto log_rate = [&](double delta, double inv_delta) {  // ln rate* = ln(delta / (dt eps0))
    if (base_d > 0.0) {
      const double y = (delta - base_d) * base_id;
      if (std::abs(y) < kSeries)
        return base_ln +
               y * (1.0 + y * (-1.0 / 2 + y * (1.0 / 3 + y * (-1.0 / 4 + y * (1.0 / 5 + y * (-1.0 / 6 + y / 7))))));
    }
    base_d = delta;
    base_id = inv_delta;
    base_ln = std::log(delta * inv_rate);
    return base_ln;
  };
  auto flow = [&](double delta, double& dsig) {
    const double e = e0 + delta;
    const double ep = pow_n(e);
    const double strain = p.A + p.B * ep;
    const double dstrain = e > 0.0 ? p.B * n * ep / e : std::numeric_limits<double>::infinity();
    const double rs = delta * inv_rate;
    double rate = 1.0, drate = 0.0;
    if (p.rate_floor) {
      if (rs >= 1.0) {  // at rate* = 1 the slope of the log side (the kink's right derivative)
        const double id = 1.0 / delta;
        rate = 1.0 + p.C * log_rate(delta, id);
        drate = p.C * id;
      }
    } else if (delta > 0.0) {
      const double id = 1.0 / delta;
      const double v = 1.0 + p.C * log_rate(delta, id);
      if (v > 0.0) {
        rate = v;
        drate = p.C * id;
      } else {
        rate = 0.0;
      }
    } else {
      rate = 0.0;
    }
    dsig = theta * (dstrain * rate + strain * drate);
    return theta * strain * rate;
  };
  // Bracket: g(0) > 0; with the floor sigma_y >= sig0, so the perfectly
  // plastic increment (q_tr - sig0)/3G is an upper bound; without it q_tr/3G.
  double lo = 0.0, hi = (q_tr - sig0) / G3;
  // First guess: the increment at the previous step's plastic rate (steady
  // flow converges in one or two iterations). Without one (first yield), the
  // smallest of three estimates, each of one term taking up the overstress
  // q_tr - sig0 alone: elasticity, hi; hardening, (q_tr - sig0)/H0 with
  // H0 = theta B n e0^(n-1) (for e0 = 0: ((q_tr - sig0)/(theta B))^(1/n));
  // rate, delta_k exp((q_tr - sig_h)/(C sig_h)) with sig_h = theta (A + B e0^n)
  // and delta_k = dt eps0 (rate* = 1).
  double delta = rate_guess * dt;
  if (!(delta > lo && delta < hi)) {
    const double over = q_tr - sig0;
    delta = hi;
    if (p.B > 0.0) {
      const double dh = e0 > 0.0 ? over / (theta * p.B * n * ep0 / e0)
                                 : std::exp(std::log(over / (theta * p.B)) / n);
      if (dh > 0.0) delta = std::min(delta, dh);
    }
    if (p.C > 0.0) {
      const double sig_h = theta * (p.A + p.B * ep0);
      const double x = (q_tr - sig_h) / (p.C * sig_h);
      if (x < 700.0) delta = std::min(delta, dt * p.ref_strain_rate * std::exp(x));
    }
    if (!(delta > lo && delta <= hi)) delta = hi;
  }
  // Bisection when Newton leaves the bracket: geometric when the bracket spans
  // more than a factor 4 (roots can be 1e-14 at first yield), and from lo = 0
  // a factor 16 below hi.
  auto bisect = [&]() {
    if (lo <= 0.0) return hi / 16.0;
    if (hi > 4.0 * lo) return std::sqrt(lo * hi);
    return 0.5 * (lo + hi);
  };
  // With the rate floor, sigma_y has a kink at rate* = 1 (delta_k = dt eps0):
  // an iterate that would cross it is put on it instead, so that the
  // bracket then holds one smooth piece and Newton converges fast on it.
  const double delta_k = p.rate_floor ? dt * p.ref_strain_rate : -1.0;
  double sig = 0.0, dsig = 0.0;
  const double tol = p.tolerance * q_tr;
  for (int it = 1; it <= p.max_iterations; ++it) {
    r.iterations = it;
    sig = flow(delta, dsig);
    const double g = q_tr - G3 * delta - sig;
    if (std::abs(g) <= tol) break;
    if (g > 0.0)
      lo = delta;
    else
      hi = delta;
    const double dg = -G3 - dsig;  // < 0
    double next = std::isfinite(dg) ? delta - g / dg : bisect();
    if (!(next > lo && next < hi)) next = bisect();
    if (lo < delta_k && delta_k < hi && (next - delta_k) * (delta - delta_k) < 0.0) next = delta_k;
    // Converged in delta (the increment no longer changes to 1e-14): take it.
    if (hi - lo <= 1e-15 * hi || std::abs(next - delta) <= 1e-14 * delta) {
      delta = next;
      sig = flow(delta, dsig);
      break;
    }
    delta = next;
  }
  r.delta = delta;
  r.sigma_y = sig;
  return r;
}

PointStepResult update_deviatoric_point(const StrengthParams& p, double dt, const double* d, const double* w,
                                        double rho, double* s, double& eps_p, double& eps_p_rate,
                                        double& temperature) {
  PointStepResult out;
  const double G = p.shear_modulus;
  if (G <= 0.0) {  // no strength: no deviatoric stress
    for (int k = 0; k < 6; ++k) s[k] = 0.0;
    eps_p_rate = 0.0;
    return out;
  }
  if (!(dt > 0.0)) return out;  // an empty step changes nothing
  // 1.-2. Jaumann rotation of the deviatoric stress and the elastic trial.
  double s_rot[6];
  deviatoric_trial(G, dt, d, w, s, s_rot);
  return deviatoric_return_point(p, dt, d, rho, s_rot, s, eps_p, eps_p_rate, temperature);
}

PointStepResult deviatoric_return_point(const StrengthParams& p, double dt, const double* d, double rho,
                                        const double* s_rot, double* s, double& eps_p, double& eps_p_rate,
                                        double& temperature) {
  PointStepResult out;
  // 3.-4. Yield check and radial return.
  const double rate_prev = eps_p_rate;
  eps_p_rate = 0.0;
  if (p.johnson_cook) {
    const double q_tr = von_mises6(s);
    const ReturnResult rr = jc_radial_return(p, q_tr, eps_p, temperature, dt, rate_prev);
    if (rr.delta > 0.0) {
      const double f = q_tr > 0.0 ? rr.sigma_y / q_tr : 0.0;
      for (int k = 0; k < 6; ++k) s[k] *= f;
      eps_p += rr.delta;
      eps_p_rate = rr.delta / dt;
      // 5. Plastic work and heating.
      out.plastic_work = rr.sigma_y * rr.delta;
      if (p.heating && rho > 0.0)
        temperature += p.taylor_quinney * out.plastic_work / (rho * p.specific_heat);
    }
  }
  double s_mid[6];
  for (int k = 0; k < 6; ++k) s_mid[k] = 0.5 * (s_rot[k] + s[k]);
  out.dev_work = ddot6(s_mid, d) * dt;
  return out;
}

void update_deviatoric_stress(const StrengthParams& p, double dt, std::span<const double> d,
                              std::span<const double> w, std::span<const double> rho, std::span<double> s,
                              const HistorySpan& h, std::span<double> dev_work, std::span<double> plastic_work) {
  const std::size_t n = rho.size();
  const bool want_wp = !plastic_work.empty();
  for (std::size_t i = 0; i < n; ++i) {
    const PointStepResult r = update_deviatoric_point(p, dt, &d[6 * i], &w[3 * i], rho[i], &s[6 * i], h.eps_p[i],
                                                      h.eps_p_rate[i], h.temperature[i]);
    dev_work[i] = r.dev_work;
    if (want_wp) plastic_work[i] = r.plastic_work;
  }
}

}  // namespace frag::mat
