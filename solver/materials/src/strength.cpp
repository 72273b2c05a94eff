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

RateArgument rate_argument_from(const std::string& name, const std::string& where) {
  if (name == "plastic") return RateArgument::plastic;
  if (name == "total") return RateArgument::total;
  throw frag::input_error(where + ": '" + name + "' is not a rate argument (plastic or total)");
}

StrengthParams strength_params(const frag::Material& m, const StrengthOptions& opt) {
  StrengthParams p;
  p.heating = opt.heating;
  p.rate_floor = opt.rate_floor;
  p.rate_argument = opt.rate_argument;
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
                              double rate_guess, double total_rate) {
  const ReturnLanes<double> r = jc_return(p, q_tr, eps_p, T, dt, rate_guess, total_rate);
  return {r.delta, r.sigma_y, r.iterations};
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
  out = deviatoric_return_point(p, dt, d, rho, s_rot, s, eps_p, eps_p_rate, temperature);
  deviatoric_rotate_last(w, dt, s);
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
