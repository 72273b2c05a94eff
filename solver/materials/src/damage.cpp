// Johnson-Cook damage: see solver/damage.h.
#include "solver/damage.h"

#include <string>

#include "frag/error.h"
#include "frag/materials.h"
#include "solver/tensor6.h"

namespace frag::mat {

DamageParams damage_params(const frag::Material& m, bool rate_floor) {
  DamageParams d;
  d.rate_floor = rate_floor;
  if (m.damage != frag::DamageKind::johnson_cook) return d;
  auto need = [&](bool ok, const char* field, const std::string& what) {
    if (!ok)
      throw frag::input_error("material '" + m.name + "': field '" + field + "' " + what +
                              " (needed by the Johnson-Cook damage model)");
  };
  const double D[5] = {m.jc_D1, m.jc_D2, m.jc_D3, m.jc_D4, m.jc_D5};
  const char* names[5] = {"jc_D1", "jc_D2", "jc_D3", "jc_D4", "jc_D5"};
  for (int k = 0; k < 5; ++k) need(std::isfinite(D[k]), names[k], "must be a finite number");
  need(std::isfinite(m.ref_strain_rate) && m.ref_strain_rate > 0, "ref_strain_rate", "must be > 0 1/s");
  need(std::isfinite(m.melt_temperature) && m.melt_temperature > m.room_temperature, "melt_temperature",
       "must be above room_temperature");
  d.enabled = true;
  d.D1 = m.jc_D1;
  d.D2 = m.jc_D2;
  d.D3 = m.jc_D3;
  d.D4 = m.jc_D4;
  d.D5 = m.jc_D5;
  d.ref_strain_rate = m.ref_strain_rate;
  d.room_temperature = m.room_temperature;
  d.melt_temperature = m.melt_temperature;
  return d;
}

void update_damage(const DamageParams& d, double dt, std::span<const double> p, std::span<const double> s,
                   const HistorySpan& hist) {
  if (!d.enabled) return;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double rate = hist.eps_p_rate[i];
    if (!(rate > 0.0)) continue;  // no plastic increment this step
    const double triax = jc_triaxiality(d, p[i], von_mises6(&s[6 * i]));
    const double eps_f = jc_fracture_strain(d, triax, rate, hist.temperature[i]);
    hist.damage[i] += jc_damage_increment(d, rate * dt, hist.fracture_factor[i], eps_f);
  }
}

}  // namespace frag::mat
