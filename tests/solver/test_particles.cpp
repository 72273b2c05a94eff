// The particles in the solver's cycle (issue #4; solver/particle_phase.h):
// particle-mesh contact in plane impact (3D; plane strain and axisymmetric,
// issue #8: the 2D SPH and the contact on the quads' edges), stability where
// the Lagrangian mesh fails (a rod struck against a wall), and detonation
// products expanding into vacuum. References: data/particle_mesh.toml, data/particle_stability.toml.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>

#include <gtest/gtest.h>
#include <omp.h>

#include "frag/error.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

// The particle sets here are small (a few hundred): the SPH step's parallel
// loops cost more than they give on a shared machine (14-38 s against
// 0.3-0.7 s on two threads, load 7), so these physics tests run on one
// thread; thread-count independence is its own test below.
struct OneThread {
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
// same material at v along axis a (strength off): 3D a = x, symmetry planes on
// the four sides; plane strain a = x, symmetry planes at the strip's sides;
// axisymmetric a = z, an annulus between walls r = const. Across the contact
// the interface moves at v/2 and the shock in the mesh carries the Hugoniot
// stress rho0 U_s v/2 (data/particle_mesh.toml).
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
  const bool hex = domain == frag::MeshDomain::full3d;
  // Parts: 0 the striker (becomes particles), 1 the target; the same material.
  const std::vector<std::string> mats{"armco_iron", "armco_iron"};
  frag::Mesh m =
      hex   ? solver_test::make_box(2 * nx, nw, nw, 2 * L, W, W, mats,
                                    [&](double x, double, double) { return x < L ? 0 : 1; })
      : axi ? solver_test::make_quad_box(domain, nr, 2 * nx, r0, W, 2 * L, mats,
                                         [&](double, double z) { return z < L ? 0 : 1; })
            : solver_test::make_quad_box(domain, 2 * nx, nr, 0.0, 2 * L, W, mats,
                                         [&](double x, double) { return x < L ? 0 : 1; });
  if (particles) m = solver_test::split_at(m, a, L);
  m.parts[0].velocity = {axi ? 0.0 : v, axi ? v : 0.0, 0.0};
  Params prm;
  prm.strength = false;
  prm.fracture.enabled = true;
  prm.fracture.convert_on_damage = false;
  prm.fracture.particle_motion = ParticleMotion::sph;
  SolverSetup su = solver_test::setup_for(m, prm);
  const std::vector<const char*> sides = hex   ? std::vector<const char*>{"ymin", "ymax", "zmin", "zmax"}
                                        : axi ? std::vector<const char*>{"xmin", "xmax"}
                                              : std::vector<const char*>{"ymin", "ymax"};
  for (const char* s : sides) su.boundaries.push_back(solver_test::bc(m, s));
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
  for (std::size_t i = 0; i < p.n && !hex; ++i)
    out.planar_state = out.planar_state && p.position[3 * i + 2] == 0.0 && p.velocity[3 * i + 2] == 0.0;
  out.energy_error = sim.energy().error;
  std::printf("%s impact: interface velocity %.2f m/s, stress %.4g GPa, contacts up to %zu of %zu particles, "
              "deepest particle centre %.3g m beyond the face, momentum error %.2e (drift %.2e with the mesh's own), "
              "contact exchange %.2e, ring mass %.2e (particles %.2e), energy error %.2e\n",
              hex ? "3D" : axi ? "axisymmetric" : "plane-strain", out.interface_velocity, out.stress * 1e-9, out.contacts,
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
  EXPECT_TRUE(f.planar_state) << "a 2D particle left the plane (third position or velocity component not 0)";
}

}  // namespace

// 3D: the interface at v/2, the Hugoniot stress, no particle centre past the
// face; the momentum of particles and nodes together conserved to round-off.
TEST(ParticleMeshContact, PlateImpactAcrossTheContact) {
  const OneThread one;
  expect_impact(plate_impact(frag::MeshDomain::full3d), true);
}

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

namespace {

struct RodRun {
  bool failed = false;        // stopped with the numerical error
  frag::ExitCode code = frag::ExitCode::ok;
  std::string message;
  double time = 0, energy_error = 0, worst_error = 0;
  double mass_error = 0;      // |active elements + particles - initial mass| / initial mass
  std::size_t particles = 0;
  bool finite = true;         // every node, element and particle value finite
};

// The struck rod of data/particle_stability.toml, with conversion or without.
std::unique_ptr<Simulation> rod_simulation(bool conversion) {
  const auto d = solver_test::load_data("particle_stability.toml");
  const double v = solver_test::num(d, "rod.impact_speed"), dx = solver_test::num(d, "rod.spacing");
  const int nw = static_cast<int>(solver_test::num(d, "rod.half_width_cells"));
  const int nz = static_cast<int>(solver_test::num(d, "rod.length_cells"));
  frag::Mesh m = solver_test::make_box(nw, nw, nz, nw * dx, nw * dx, nz * dx, {"armco_iron"});
  m.parts[0].velocity = {0, 0, -v};
  Params prm;
  prm.end_time = solver_test::num(d, "rod.end_time");
  prm.dt_initial = solver_test::num(d, "rod.dt_initial");
  prm.fracture.enabled = true;
  prm.fracture.min_scaled_jacobian = conversion ? solver_test::num(d, "rod.min_scaled_jacobian") : 0.0;
  prm.fracture.convert_on_damage = conversion;
  prm.fracture.particle_motion = ParticleMotion::sph;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries.push_back(solver_test::bc(m, "xmin"));
  su.boundaries.push_back(solver_test::bc(m, "ymin"));
  su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::rigid_wall));
  return std::make_unique<Simulation>(m, su);
}

RodRun strike_rod(bool conversion) {
  const auto d = solver_test::load_data("particle_stability.toml");
  const double t_end = solver_test::num(d, "rod.end_time");
  const std::unique_ptr<Simulation> run = rod_simulation(conversion);
  Simulation& sim = *run;
  RodRun r;
  double m0 = 0;
  for (double m : sim.elements().mass) m0 += m;
  try {
    while (sim.time() < t_end) {
      sim.step(t_end);
      if (sim.energy().released == 0 && sim.time() > 0.5e-6) r.worst_error = std::max(r.worst_error, sim.energy().error);
    }
  } catch (const frag::Error& e) {
    r.failed = true;
    r.code = e.code();
    r.message = e.what();
  }
  r.time = sim.time();
  r.energy_error = sim.energy().error;
  r.particles = sim.particles().n;
  for (double x : sim.nodes().x) r.finite = r.finite && std::isfinite(x);
  for (double x : sim.nodes().v) r.finite = r.finite && std::isfinite(x);
  for (double x : sim.state().p) r.finite = r.finite && std::isfinite(x);
  for (double x : sim.state().s) r.finite = r.finite && std::isfinite(x);
  for (double x : sim.particles().position) r.finite = r.finite && std::isfinite(x);
  for (double x : sim.particles().pressure) r.finite = r.finite && std::isfinite(x);
  double m1 = frag::sph::totals(sim.particles()).mass;
  for (std::size_t e = 0; e < sim.elements().size(); ++e) m1 += sim.elements().status[e] ? 0.0 : sim.elements().mass[e];
  r.mass_error = std::abs(m1 - m0) / m0;
  std::printf("rod, conversion %s: reached %.3f us, %zu particles, mass error %.2e, energy error %.2e (largest after 0.5 us %.2e)%s%s\n",
              conversion ? "on " : "off", r.time * 1e6, r.particles, r.mass_error, r.energy_error, r.worst_error,
              r.failed ? ", stopped: " : "", r.message.c_str());
  return r;
}

}  // namespace

// Without conversion the struck rod tangles: the run stops with the
// numerical-failure error naming a Jacobian, and leaves a finite state.
TEST(ParticleStability, StruckRodStopsCleanlyWithoutConversion) {
  const OneThread one;
  const RodRun r = strike_rod(false);
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.code, frag::ExitCode::numerical);
  EXPECT_NE(r.message.find("numerical failure"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("Jacobian"), std::string::npos) << r.message;
  EXPECT_TRUE(r.finite);
}

// With conversion the tangling elements become particles and the run reaches
// its end with a finite state; mass is conserved exactly (elements and
// particles, 1e-12) and the energy error stays below the 2%
// (data/particle_stability.toml). Measured 1.3% at 6 us (1.1% before the contact re-basing fix) (largest after 0.5 us;
// the mesh alone keeps 0.06% to 1.1 us). It was 4.3% while the SPH particles
// that had failed took the work of an elastic trial stress each step that
// their forces never exerted (+9.6 J of 559 J) and the artificial stress's
// work was not in the particles' energy (solver/sph/README.md).
TEST(ParticleStability, StruckRodFinishesWithConversionBelowTwoPercent) {
  const OneThread one;
  const auto d = solver_test::load_data("particle_stability.toml");
  const RodRun r = strike_rod(true);
  EXPECT_FALSE(r.failed) << r.message;
  EXPECT_DOUBLE_EQ(r.time, solver_test::num(d, "rod.end_time"));
  EXPECT_GT(r.particles, 0u);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.mass_error, 1e-12);
  EXPECT_LT(r.worst_error, solver_test::num(d, "rod.max_energy_error"));
}

// Detonation products expanding into vacuum keep a finite, positive pressure
// and sound speed past a hundred times their volume (data/particle_stability.toml).
namespace {
// The products octant of data/particle_stability.toml, burnt to burn_time and
// converted whole.
std::unique_ptr<Simulation> products_cloud(const toml::table& d) {
  const double dx = solver_test::num(d, "products.spacing");
  const int n = static_cast<int>(solver_test::num(d, "products.cells"));
  const double t_burn = solver_test::num(d, "products.burn_time");
  const double L = n * dx;
  frag::Mesh m = solver_test::make_box(n, n, n, L, L, L, {"composition_b"});
  Params prm;
  prm.end_time = solver_test::num(d, "products.end_time");
  prm.initiation_point = {0, 0, 0};
  prm.fracture.enabled = true;
  prm.fracture.min_scaled_jacobian = 0.05;
  prm.fracture.particle_motion = ParticleMotion::sph;
  SolverSetup su = solver_test::setup_for(m, prm);
  for (const char* s : {"xmin", "ymin", "zmin"}) su.boundaries.push_back(solver_test::bc(m, s));
  auto sim = std::make_unique<Simulation>(m, su);
  sim->run_to(t_burn);
  for (std::size_t e = 0; e < m.num_elements(); ++e)
    EXPECT_GE(sim->state().hist.burn_fraction[e], 1.0) << "element " << e << " not burnt at " << t_burn;
  std::vector<std::int32_t> left;
  for (std::size_t e = 0; e < m.num_elements(); ++e)
    if (!sim->elements().status[e]) left.push_back(static_cast<std::int32_t>(e));
  sim->convert_now(left, frag::Criterion::skew);
  return sim;
}
}  // namespace

// SPH particles with ghosts and contact give the same bits on 1 and 2 threads.
TEST(ParticleStability, SameBitsOnOneAndTwoThreads) {
  const auto d = solver_test::load_data("particle_stability.toml");
  const int n0 = omp_get_max_threads();
  std::unique_ptr<Simulation> r[2];
  for (int k = 0; k < 2; ++k) {
    omp_set_num_threads(k + 1);
    r[k] = products_cloud(d);
    r[k]->run_to(solver_test::num(d, "products.burn_time") + 1e-6);
  }
  omp_set_num_threads(n0);
  const auto &a = r[0]->particles(), &b = r[1]->particles();
  ASSERT_EQ(a.n, b.n);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.density, b.density);
  EXPECT_EQ(a.internal_energy, b.internal_energy);
  EXPECT_EQ(r[0]->nodes().x, r[1]->nodes().x);
  EXPECT_EQ(r[0]->energy().error, r[1]->energy().error);
  EXPECT_EQ(r[0]->cycle(), r[1]->cycle());
}

TEST(ParticleStability, ExpandingProductsKeepPositivePressure) {
  const OneThread one;
  const auto d = solver_test::load_data("particle_stability.toml");
  const double L = solver_test::num(d, "products.cells") * solver_test::num(d, "products.spacing");
  const double t_burn = solver_test::num(d, "products.burn_time"), t_end = solver_test::num(d, "products.end_time");
  const std::unique_ptr<Simulation> cloud = products_cloud(d);
  Simulation& sim = *cloud;
  const auto& p = sim.particles();
  ASSERT_EQ(p.n, sim.elements().size());
  const double v_octant = L * L * L;
  double worst = 0, ratio = 0;
  bool ok = true;
  while (sim.time() < t_end) {
    sim.step(t_end);
    if (sim.time() > t_burn + 0.2e-6) worst = std::max(worst, sim.energy().error);
    double hi[3] = {0, 0, 0};
    for (std::size_t i = 0; i < p.n; ++i)
      for (int k = 0; k < 3; ++k) hi[k] = std::max(hi[k], p.position[3 * i + k]);
    ratio = hi[0] * hi[1] * hi[2] / v_octant;
    for (std::size_t i = 0; i < p.n; ++i)
      ok = ok && std::isfinite(p.pressure[i]) && p.pressure[i] > 0 && std::isfinite(p.sound_speed[i]) &&
           p.sound_speed[i] > 0;
    ASSERT_TRUE(ok) << "a particle lost its pressure or sound speed at t = " << sim.time();
  }
  std::vector<double> vr(p.n);
  double pmin = 1e300, cmin = 1e300;
  for (std::size_t i = 0; i < p.n; ++i) {
    vr[i] = p.volume[i] * sim.models()[0].eos.rho0 / p.mass[i];
    pmin = std::min(pmin, p.pressure[i]);
    cmin = std::min(cmin, p.sound_speed[i]);
  }
  std::sort(vr.begin(), vr.end());
  std::printf("products: cloud %.1f times the charge's volume at %.2f us; particle V/V0 median %.1f, max %.1f; "
              "smallest pressure %.3g Pa, sound speed %.4g m/s; energy error %.2e (largest %.2e)\n",
              ratio, sim.time() * 1e6, vr[vr.size() / 2], vr.back(), pmin, cmin, sim.energy().error, worst);
  EXPECT_GT(ratio, solver_test::num(d, "products.min_cloud_volume_ratio"));
  EXPECT_LT(worst, solver_test::num(d, "products.max_energy_error"));
}

// The particle-mesh contact of the struck rod is conservative: over the run,
// the work of the contact forces on the nodes and on the particles (each
// force of t^n times the mid-step velocity change it drives, the leapfrog's
// work) plus the energy left in the springs at the end is small against
// the work exchanged (a penalty potential continuous across faces,
// sph_contact.h; the contact that re-based its springs when a particle
// changed face lost 46 J of the 106 J exchanged here; now 3 J of 70 J). The test prints the
// energy terms.
TEST(ParticleStability, StruckRodContactIsConservative) {
  const OneThread one;
  const auto d = solver_test::load_data("particle_stability.toml");
  const double t_end = solver_test::num(d, "rod.end_time");
  const std::unique_ptr<Simulation> run = rod_simulation(true);
  Simulation& sim = *run;
  double t_prev = 0, dt_prev = 0, wn = 0, wp = 0, exchanged = 0;
  std::vector<double> vp;
  for (int k = 0; sim.time() < t_end; ++k) {
    const std::size_t n0 = sim.particles().n;
    vp.assign(sim.particles().velocity.begin(), sim.particles().velocity.begin() + 3 * static_cast<long>(n0));
    sim.step(t_end);
    const double dt = sim.time() - t_prev, dta = k == 0 ? dt : 0.5 * (dt + dt_prev);
    const auto& c = sim.contact();
    const auto& nd = sim.nodes();
    if (c.state.contacts > 0) {
      double dn = 0, dp = 0;
      for (std::size_t i = 0; i < nd.v.size(); ++i) dn += c.node_force[i] * 0.5 * (nd.v[i] + nd.v_prev[i]) * dta;
      for (std::size_t i = 0; i < 3 * n0 && i < c.particle_force.size(); ++i)
        dp += c.particle_force[i] * 0.5 * (sim.particles().velocity[i] + vp[i]) * dta;
      wn += dn;
      wp += dp;
      exchanged += 0.5 * (std::abs(dn) + std::abs(dp));
    }
    t_prev = sim.time();
    dt_prev = dt;
  }
  const auto& E = sim.energy();
  const double residual = wn + wp + sim.contact().state.energy;
  std::printf("rod contact: work on nodes %.4g J, on particles %.4g J, springs %.3g J, residual %.3g J of %.4g J "
              "exchanged | energy error %.2e: mesh KE %.4g IE %.4g HG %.3g, particles KE %.4g IE %.4g J\n",
              wn, wp, sim.contact().state.energy, residual, exchanged, E.error, E.kinetic, E.internal, E.hourglass,
              E.particle_kinetic, E.particle_internal);
  EXPECT_GT(exchanged, 0.0);
  EXPECT_LT(std::abs(residual), solver_test::num(d, "rod.max_contact_residual") * exchanged);
}
