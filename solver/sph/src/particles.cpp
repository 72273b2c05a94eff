#include "solver/sph_particles.h"

#include <cmath>

namespace frag::sph {

namespace {
template <class T>
void resize_pair(std::vector<T>& v, std::size_t count, std::size_t per) {
  v.resize(count * per);
}
}  // namespace

void Particles::resize_ghosts(std::size_t count) {
  const std::size_t t = n + count;
  resize_pair(position, t, 3);
  resize_pair(velocity, t, 3);
  resize_pair(mass, t, 1);
  resize_pair(density, t, 1);
  resize_pair(pressure, t, 1);
  resize_pair(sound_speed, t, 1);
  resize_pair(h, t, 1);
  resize_pair(stress_dev, t, 6);
  resize_pair(material, t, 1);
  ghost_parent.resize(count);
  ghost_plane.resize(count);
  ghost_source.resize(count);
  n_ghost = count;
}

void Particles::drop_ghosts() { resize_ghosts(0); }

std::size_t append(Particles& p, const NewParticle& q) {
  p.drop_ghosts();
  for (int k = 0; k < 3; ++k) p.position.push_back(q.position[k]);
  for (int k = 0; k < 3; ++k) p.velocity.push_back(q.velocity[k]);
  p.mass.push_back(q.mass);
  p.density.push_back(q.density);
  p.pressure.push_back(q.pressure);
  p.sound_speed.push_back(0.0);
  p.h.push_back(q.h);
  for (int k = 0; k < 6; ++k) p.stress_dev.push_back(q.stress_dev[k]);
  p.material.push_back(q.material);

  p.volume.push_back(q.density > 0 ? q.mass / q.density : 0.0);
  p.internal_energy.push_back(q.internal_energy);
  p.sound_speed2.push_back(0.0);
  auto& hi = p.history;
  hi.eps_p.push_back(q.eps_p);
  hi.eps_p_rate.push_back(q.eps_p_rate);
  hi.temperature.push_back(q.temperature);
  hi.damage.push_back(q.damage);
  hi.fracture_factor.push_back(q.fracture_factor);
  hi.burn_fraction.push_back(q.burn_fraction);
  hi.lighting_time.push_back(q.lighting_time);
  p.prescribed.push_back(q.prescribed ? 1 : 0);
  p.conversion_time.push_back(q.conversion_time);
  for (int k = 0; k < 6; ++k) p.conversion_strain_rate.push_back(q.conversion_strain_rate[k]);
  p.source_element.push_back(q.source_element);
  p.criterion.push_back(q.criterion);
  p.relative_kinetic_energy.push_back(q.relative_kinetic_energy);
  return p.n++;
}

NewParticle from_conversion(const frag::fracture::ConvertedParticle& c, std::int32_t material, double density,
                            const double* stress_dev, const frag::mat::PointHistory& eh, std::size_t e,
                            double time, const double* strain_rate, std::int32_t criterion, double h_factor) {
  NewParticle q;
  for (int k = 0; k < 3; ++k) {
    q.position[k] = c.position[k];
    q.velocity[k] = c.velocity[k];
  }
  q.mass = c.mass;
  q.density = density;
  q.h = h_factor * std::cbrt(c.mass / density);
  q.internal_energy = c.mass > 0 ? c.internal_energy / c.mass : 0.0;  // [J] -> [J/kg]
  for (int k = 0; k < 6; ++k) {
    q.stress_dev[k] = stress_dev[k];
    q.conversion_strain_rate[k] = strain_rate[k];
  }
  q.material = material;
  q.eps_p = eh.eps_p[e];
  q.eps_p_rate = eh.eps_p_rate[e];
  q.temperature = eh.temperature[e];
  q.damage = eh.damage[e];
  q.fracture_factor = eh.fracture_factor[e];
  q.burn_fraction = eh.burn_fraction[e];
  q.lighting_time = eh.lighting_time[e];
  q.conversion_time = time;
  q.source_element = c.source_element;
  q.criterion = criterion;
  q.relative_kinetic_energy = c.relative_kinetic_energy;
  return q;
}

}  // namespace frag::sph
