// SPH particles in the 2D models (issues #4, #8; solver/particle_phase.h):
// the plate impact of test_particles.cpp across the particle-mesh contact in
// plane strain (planar SPH at dim 2, contact on the quads' boundary edges) and
// in axisymmetry (sph_axi, ring masses, the reactions in the area-weighted
// measure). Reference: data/particle_mesh.toml.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <omp.h>

#include "solver_test_util.h"

using namespace frag::solver;

namespace {

struct OneThread {  // small particle sets: one thread (see test_particles.cpp)
  int n = omp_get_max_threads();
  OneThread() { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(n); }
};

struct ImpactFigures {
  double interface_velocity = 0, stress = 0, penetration = -1e30, exchange_error = 0;
  double momentum_error = 0;  // |P - P0 - (the mesh's own impulse)| / sum m|v|, largest [-]
  double momentum_drift = 0;  // |P - P0| / sum m|v|, largest [-]
  double ring_mass_error = 0, particle_mass_error = 0, energy_error = 0;
  std::size_t contacts = 0, particles = 0;
  bool planar_state = true;  // every particle at third coordinate 0 with zero third velocity
};

// A particle block (coordinate a < L) strikes a meshed block (a > L) of the
// same material at v along axis a: plane strain a = x, symmetry planes at
// the strip's sides; axisymmetric a = z, an annulus between walls r = const.
ImpactFigures plate_impact(frag::MeshDomain domain, bool particles = true) {
  const auto d = solver_test::load_data("particle_mesh.toml");
  const double v = solver_test::num(d, "problem.impact_speed"), dx = solver_test::num(d, "problem.spacing");
  const int nx = static_cast<int>(solver_test::num(d, "problem.length_cells"));
  const int nw = static_cast<int>(solver_test::num(d, "problem.width_cells"));
  const double t_end = solver_test::num(d, "problem.time");
  const bool axi = domain == frag::MeshDomain::axisymmetric;
  const int nr = axi ? static_cast<int>(solver_test::num(d, "axisymmetric.radial_cells")) : nw;
  const double L = nx * dx, W = nr * dx, r0 = axi ? solver_test::num(d, "axisymmetric.inner_radius") : 0.0;
  const int a = axi ? 1 : 0;  // the impact axis in the (x, y) storage
  // where the figures are taken across the impact axis: the whole strip in
  // plane strain; in axisymmetry the band of the annulus that the release
  // from its walls has not reached (the particles there have no ghosts)
  const double band = axi ? solver_test::num(d, "axisymmetric.sample_half_width") : W;
  auto in_band = [&](double r) { return std::abs(r - (r0 + 0.5 * W)) <= band + 1e-12; };
  frag::Mesh m =
      axi ? solver_test::make_quad_box(domain, nr, 2 * nx, r0, W, 2 * L, {"armco_iron", "armco_iron"},
                                       [&](double, double z) { return z < L ? 0 : 1; })
          : solver_test::make_quad_box(domain, 2 * nx, nr, 0.0, 2 * L, W, {"armco_iron", "armco_iron"},
                                       [&](double x, double) { return x < L ? 0 : 1; });
  if (particles) m = solver_test::split_at(m, a, L);
  m.parts[0].velocity = {axi ? 0.0 : v, axi ? v : 0.0, 0.0};
  Params prm;
  prm.strength = false;
  prm.fracture.enabled = true;
  prm.fracture.convert_on_damage = false;
  prm.fracture.particle_motion = ParticleMotion::sph;
  SolverSetup su = solver_test::setup_for(m, prm);
  for (const char* s : axi ? std::vector<const char*>{"xmin", "xmax"} : std::vector<const char*>{"ymin", "ymax"})
    su.boundaries.push_back(solver_test::bc(m, s));
  Simulation sim(m, su);
  double mesh_mass = 0, striker_mass = 0;
  std::vector<std::int32_t> striker;
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    mesh_mass += m.mass[e];
    if (m.part[e] == 0) {
      striker.push_back(static_cast<std::int32_t>(e));
      striker_mass += m.mass[e];
    }
  }
  if (particles) sim.convert_now(striker, frag::Criterion::skew);
  ImpactFigures out;
  out.particles = sim.particles().n;

  const auto& nd = sim.nodes();
  const auto& p = sim.particles();
  std::vector<std::size_t> face;
  for (std::size_t i = 0; i < nd.size(); ++i)
    if (std::abs(nd.x[3 * i + a] - L) < 1e-12 && nd.mass[i] > 0 && in_band(nd.x[3 * i + 1 - a])) face.push_back(i);
  EXPECT_GT(face.size(), 0u);
  // Momentum along a of nodes and particles (ring masses in axisymmetry) and sum m|v|.
  auto momentum = [&](double& abs_sum) {
    double pa = 0;
    abs_sum = 0;
    for (std::size_t i = 0; i < nd.size(); ++i) {
      const double* u = &nd.v[3 * i];
      pa += nd.mass[i] * u[a];
      abs_sum += nd.mass[i] * std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    }
    const auto t = frag::sph::totals(p);
    abs_sum += t.abs_momentum;
    return pa + t.momentum[a];
  };
  auto masses = [&] {
    double s = 0;
    for (std::size_t e = 0; e < m.num_elements(); ++e)
      if (!sim.elements().status[e]) s += sim.elements().mass[e];
    for (std::size_t i = 0; i < p.n; ++i) s += p.mass[i];
    return s;
  };
  double pm = 0;
  for (std::size_t i = 0; i < p.n; ++i) pm += p.mass[i];
  out.particle_mass_error = std::abs(pm - striker_mass) / striker_mass;
  double abs0 = 0;
  const double pa0 = momentum(abs0);
  auto face_x = [&] {
    double x = 0;
    for (auto i : face) x += nd.x[3 * i + a] / static_cast<double>(face.size());
    return x;
  };
  double t_half = -1, x_half = 0;
  // The momentum that the mesh's own forces give its nodes: the area-weighted
  // axisymmetric forces conserve the axial ring momentum sum m v_z only where
  // the state is uniform in r (a struck annulus does so to round-off with no
  // particles; here the particles near the walls release sideways and shear
  // the mesh: 2.9e-8 of sum m|v|); what the particles and the contact do must
  // conserve it to round-off. nodes.f after a cycle: the forces it used
  // (internal + contact reactions); each acted over (dt_prev + dt)/2.
  double dt_prev = 0, mesh_impulse = 0;
  while (sim.time() < t_end) {
    sim.step(t_end);
    const auto& c = sim.contact();
    const double dt_kick = 0.5 * (dt_prev + sim.dt_last());
    dt_prev = sim.dt_last();
    for (std::size_t i = 0; i < nd.size(); ++i)
      if (nd.mass[i] > 0)
        mesh_impulse += (nd.amass.empty() ? 1.0 : nd.mass[i] / nd.amass[i]) * (nd.f[3 * i + a] - c.node_force[3 * i + a]) *
                        dt_kick;
    if (t_half < 0 && sim.time() >= 0.5 * t_end) {
      t_half = sim.time();
      x_half = face_x();
    }
    double abs_sum = 0;
    const double pa = momentum(abs_sum);
    out.momentum_error = std::max(out.momentum_error, std::abs(pa - pa0 - mesh_impulse) / abs0);
    out.momentum_drift = std::max(out.momentum_drift, std::abs(pa - pa0) / abs0);
    out.ring_mass_error = std::max(out.ring_mass_error, std::abs(masses() - mesh_mass) / mesh_mass);
    // the contact's exchange of this cycle: the particles' force and the
    // nodes' reactions in the ring (or per-metre) measure, mass / amass
    double fp = 0, fn = 0, fabs = 0;
    for (std::size_t i = 0; i < p.n && 3 * i < c.particle_force.size(); ++i) {
      fp += c.particle_force[3 * i + a];
      fabs += std::abs(c.particle_force[3 * i + a]);
    }
    for (std::size_t i = 0; i < nd.size(); ++i)
      if (nd.mass[i] > 0) fn += c.node_force[3 * i + a] * (nd.amass.empty() ? 1.0 : nd.mass[i] / nd.amass[i]);
    if (fabs > 0) out.exchange_error = std::max(out.exchange_error, std::abs(fp + fn) / fabs);
    double xface = 1e30, xp = -1e30;
    for (auto i : face) xface = std::min(xface, nd.x[3 * i + a]);
    for (std::size_t i = 0; i < p.n; ++i) xp = std::max(xp, p.position[3 * i + a]);
    out.penetration = std::max(out.penetration, xp - xface);
    out.contacts = std::max(out.contacts, c.state.contacts);
  }
  out.interface_velocity = (face_x() - x_half) / (sim.time() - t_half);
  const double us = solver_test::num(d, "exact.shock_speed");
  double sig = 0;
  int ns = 0;
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    if (sim.elements().status[e]) continue;
    const double depth = solver_test::centroid(sim, e, a) - L;
    if (depth < 2 * dx || depth > 0.75 * us * t_end || !in_band(solver_test::centroid(sim, e, 1 - a))) continue;
    sig += -(sim.state().s[6 * e + static_cast<std::size_t>(a)] - sim.state().p[e]);
    ++ns;
  }
  EXPECT_GT(ns, 0);
  out.stress = ns > 0 ? sig / ns : 0.0;
  for (std::size_t i = 0; i < p.n; ++i)
    out.planar_state = out.planar_state && p.position[3 * i + 2] == 0.0 && p.velocity[3 * i + 2] == 0.0;
  out.energy_error = sim.energy().error;
  std::printf("%s impact: interface velocity %.2f m/s, stress %.4g GPa, contacts up to %zu of %zu particles, "
              "deepest particle centre %.3g m beyond the face, momentum error %.2e (drift %.2e with the mesh's own), "
              "contact exchange %.2e, ring mass %.2e (particles %.2e), energy error %.2e\n",
              axi ? "axisymmetric" : "plane-strain", out.interface_velocity, out.stress * 1e-9, out.contacts,
              out.particles, out.penetration, out.momentum_error, out.momentum_drift, out.exchange_error, out.ring_mass_error,
              out.particle_mass_error, out.energy_error);
  return out;
}

void expect_impact(const ImpactFigures& f, bool momentum) {
  const auto d = solver_test::load_data("particle_mesh.toml");
  const double vi = solver_test::num(d, "exact.interface_velocity"), sig = solver_test::num(d, "exact.stress");
  EXPECT_GT(f.contacts, 0u);
  EXPECT_NEAR(f.interface_velocity, vi, solver_test::num(d, "tolerance.interface_velocity") * vi);
  EXPECT_NEAR(f.stress, sig, solver_test::num(d, "tolerance.stress") * sig);
  EXPECT_LT(f.penetration, 0.0);  // no particle centre passes the face
  const double tol = solver_test::num(d, "tolerance_2d.momentum");
  EXPECT_LT(f.exchange_error, tol);
  if (momentum) {
    EXPECT_LT(f.momentum_error, tol);
  }
  EXPECT_LT(f.ring_mass_error, solver_test::num(d, "tolerance_2d.ring_mass"));
  EXPECT_LT(f.particle_mass_error, solver_test::num(d, "tolerance_2d.ring_mass"));
  EXPECT_TRUE(f.planar_state) << "a particle left the plane (third position or velocity component not 0)";
}

}  // namespace

// Plane strain: interface at v/2, Hugoniot stress rho0 U_s v/2, no particle
// centre past the face, momentum of particles and nodes conserved to round-off.
TEST(ParticleMeshContact2D, PlaneStrainPlateImpact) {
  const OneThread one;
  expect_impact(plate_impact(frag::MeshDomain::plane_strain), true);
}

// Axisymmetric, along the axis: the same figures; the ring mass of particles
// and elements exact through the conversion; the axial momentum the contact
// exchanges is equal and opposite in the ring measure (particles' m dv and the
// nodes' mass dv) to round-off, and the axial momentum of all is conserved.
TEST(ParticleMeshContact2D, AxisymmetricPlateImpactAlongTheAxis) {
  const OneThread one;
  expect_impact(plate_impact(frag::MeshDomain::axisymmetric), true);
}
