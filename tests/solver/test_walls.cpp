// Rigid walls (issue #15, section 3): a wall is a unilateral contact (it
// holds a node only while it pushes it) with Coulomb friction whose work is
// booked in the energy balance; a symmetry plane stays bilateral. References:
// data/walls.toml.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "solver/phases.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

struct Bounce {
  double p0 = 0, p1 = 0;    // axial momentum before and after [kg m/s] (axisymmetric: ring masses)
  double ke0 = 0, ke1 = 0;  // kinetic energy before and after [J]
  double left_at = -1;      // time at which the last node left the wall [s] (-1: never)
  double min_gap = 0;       // end: the smallest distance of a node from the wall [m]
  double energy_error = 0;
};

// An elastic column (uniaxial strain: symmetry planes on its sides) moving
// onto a wall at its low end: 3D hexahedra along z, or axisymmetric quads
// along z ((x, y) = (r, z), the wall at y = 0, the sides r = R a symmetry plane).
Bounce bounce(bool axisymmetric, BcKind wall_kind, double h,
              const std::function<void(const Simulation&)>& each_cycle = {}) {
  const auto d = solver_test::load_data("walls.toml");
  const double v = solver_test::num(d, "bounce.impact_speed"), L = solver_test::num(d, "bounce.length");
  const double c = solver_test::num(d, "bounce.speed");
  const int n = static_cast<int>(std::lround(L / h));
  const int ax = axisymmetric ? 1 : 2;  // the axial component
  frag::Mesh m = axisymmetric
                     ? solver_test::make_quad_box(frag::MeshDomain::axisymmetric, 2, n, 0.0, 2 * h, L, {"armco_iron"})
                     : solver_test::make_box(1, 1, n, h, h, L, {"armco_iron"});
  m.parts[0].velocity = {0, 0, 0};
  m.parts[0].velocity[static_cast<std::size_t>(ax)] = -v;
  Params prm;
  const double t_end = 3.0 * L / c;  // the rebound at 2 L / c, then free flight
  prm.end_time = t_end;
  SolverSetup su = solver_test::setup_for(m, prm);
  if (axisymmetric) {
    su.boundaries.push_back(solver_test::bc(m, "xmax"));
    su.boundaries.push_back(solver_test::bc(m, "ymin", wall_kind));
  } else {
    for (auto& b : solver_test::column_sides(m)) su.boundaries.push_back(b);
    su.boundaries.push_back(solver_test::bc(m, "zmin", wall_kind));
  }
  Simulation sim(m, su);
  auto sums = [&](double& p, double& ke) {
    p = ke = 0;
    const auto& nd = sim.nodes();
    for (std::size_t i = 0; i < nd.size(); ++i) {
      p += nd.mass[i] * nd.v[3 * i + static_cast<std::size_t>(ax)];
      for (int k = 0; k < 3; ++k) ke += 0.5 * nd.mass[i] * nd.v[3 * i + k] * nd.v[3 * i + k];
    }
  };
  Bounce b;
  double mass = 0;
  for (double x : sim.nodes().mass) mass += x;
  b.p0 = -mass * v;
  b.ke0 = 0.5 * mass * v * v;
  bool touching = true;
  while (sim.time() < t_end) {
    sim.step(t_end);
    if (each_cycle) each_cycle(sim);
    double gmin = 1e30;
    for (std::size_t i = 0; i < sim.nodes().size(); ++i)
      gmin = std::min(gmin, sim.nodes().x[3 * i + static_cast<std::size_t>(ax)]);
    if (touching && gmin > 0) b.left_at = sim.time();
    touching = !(gmin > 0);
    if (touching) b.left_at = -1;
    b.min_gap = gmin;
  }
  sums(b.p1, b.ke1);
  b.energy_error = sim.energy().error;
  std::printf("%s column, %.3g mm, %s: momentum %.5g -> %.5g kg m/s, kinetic energy %.5g -> %.5g J, left the wall at %.4g us "
              "(2 L / c = %.4g us), energy error %.2e\n",
              axisymmetric ? "axisymmetric" : "3D", h * 1e3, wall_kind == BcKind::rigid_wall ? "rigid wall" : "symmetry plane",
              b.p0, b.p1, b.ke0, b.ke1, b.left_at * 1e6, 2 * L / c * 1e6, b.energy_error);
  return b;
}

std::vector<double> sizes() {
  std::vector<double> h;
  const auto d = solver_test::load_data("walls.toml");
  for (auto& x : *d.at_path("bounce.element_sizes").as_array())
    h.push_back(*x.value<double>());
  return h;
}

}  // namespace

// An elastic column bounces off a rigid wall: it leaves at 2 L / c_L with
// the momentum reversed and its kinetic energy back (restitution 1), the
// discrete rebound converging to that as the mesh is refined.
TEST(RigidWall, ElasticColumnBouncesOff) {
  const auto d = solver_test::load_data("walls.toml");
  const double L = solver_test::num(d, "bounce.length"), c = solver_test::num(d, "bounce.speed");
  for (bool axi : {false, true}) {
    double deficit = 1.0;
    Bounce b;
    for (double h : sizes()) {
      b = bounce(axi, BcKind::rigid_wall, h);
      ASSERT_GT(b.left_at, 0) << "the column never left the wall";
      EXPECT_GT(b.min_gap, 0);
      EXPECT_LT(b.energy_error, 1e-2);
      const double r = 1 - b.p1 / -b.p0;  // 1 - restitution
      EXPECT_LT(r, deficit) << "the rebound does not converge with the mesh, " << h << " m";
      deficit = r;
    }
    EXPECT_NEAR(b.p1, -b.p0, solver_test::num(d, "bounce.momentum_tolerance") * std::abs(b.p0)) << (axi ? "axi" : "3D");
    EXPECT_NEAR(b.ke1, b.ke0, solver_test::num(d, "bounce.energy_tolerance") * b.ke0) << (axi ? "axi" : "3D");
    EXPECT_NEAR(b.left_at, 2 * L / c, solver_test::num(d, "bounce.contact_time_tolerance") * 2 * L / c);
  }
}

// The energy error's scale through an impact (issue #15, section 3): the
// running maximum of max(released, kinetic), not the kinetic energy of the
// moment, which falls towards zero while the column is stopped on the wall
// and would make a healthy run's error grow without bound. At the column's
// stop its kinetic energy is a small part of the scale, and the scale
// stays the impact's kinetic energy.
TEST(RigidWall, EnergyErrorScaleIsTheRunningMaximumThroughAnImpact) {
  double run_max = 0, ke_min = 1e300, scale_at_min = 0;
  std::size_t cycles = 0, mismatches = 0;
  const Bounce b = bounce(false, BcKind::rigid_wall, sizes().front(), [&](const Simulation& sim) {
    const Energy& e = sim.energy();
    run_max = std::max(run_max, std::max(e.released, e.kinetic));
    mismatches += e.scale == run_max ? 0 : 1;
    if (e.kinetic < ke_min) {
      ke_min = e.kinetic;
      scale_at_min = e.scale;
    }
    ++cycles;
  });
  EXPECT_EQ(mismatches, 0u) << "of " << cycles << " cycles";
  std::printf("kinetic energy at the column's stop %.4g J, the scale then %.4g J (impact %.4g J)\n", ke_min,
              scale_at_min, b.ke0);
  EXPECT_LT(ke_min, 0.2 * scale_at_min) << "the column's kinetic energy at its stop";
  // the impact's kinetic energy, less what the wall took from the nodes on it at the start
  EXPECT_GT(scale_at_min, 0.9 * b.ke0);
  EXPECT_LE(scale_at_min, b.ke0 * (1 + 1e-12));
  EXPECT_LT(b.energy_error, 1e-2);
}

// A symmetry plane is bilateral: the same column stays on it (the wave
// reflects as tension and the column never leaves) - what a rigid wall did
// before it became a contact.
TEST(RigidWall, SymmetryPlaneHoldsTheColumn) {
  for (bool axi : {false, true}) {
    const Bounce b = bounce(axi, BcKind::symmetry, sizes().front());
    EXPECT_LT(b.left_at, 0) << (axi ? "axi" : "3D");
    EXPECT_EQ(b.min_gap, 0.0);
  }
}

// A rigid block (one node) sliding on the wall under its weight: Coulomb
// friction stops it after v0 / (mu g) at v0^2 / (2 mu g), and the friction
// work is the kinetic energy it lost. Stopped, it sticks under a tangential
// push below mu m g and slides under one above, at (push - mu m g) / m.
TEST(RigidWall, BlockSlidesToRestUnderFriction) {
  const auto d = solver_test::load_data("walls.toml");
  const double m = solver_test::num(d, "slide.mass"), g = solver_test::num(d, "slide.g");
  const double mu = solver_test::num(d, "slide.mu"), v0 = solver_test::num(d, "slide.speed");
  const double dt = solver_test::num(d, "slide.dt");
  Nodes n;
  n.x = {0, 0, 0};
  n.v = {v0, 0, 0};
  n.x_prev = n.x;
  n.v_prev = n.v;
  n.f = {0, -m * g, 0};
  n.mass = {m};
  RigidWall w;
  w.normal = {0, -1, 0};  // out of the block, into the wall below it
  w.friction = mu;
  w.nodes = {0};
  const std::vector<RigidWall> walls{w};
  WallWork work;
  auto step = [&] {
    std::swap(n.x, n.x_prev);
    std::swap(n.v, n.v_prev);
    update_velocities(n, dt);
    const WallWork ww = apply_wall_contact(n, walls, dt);
    work.normal += ww.normal;
    work.friction += ww.friction;
    update_positions(n, dt);
  };
  double t = 0;
  while (n.v[0] > 0 && t < 10 * v0 / (mu * g)) {
    step();
    t += dt;
  }
  const double stop = v0 * v0 / (2 * mu * g);
  std::printf("rigid block, mu %.2g, v0 %.3g m/s: stopped after %.6g s at %.6g m (v0/(mu g) = %.6g s, "
              "v0^2/(2 mu g) = %.6g m); friction work %.9g J, kinetic energy lost %.9g J, normal work %.3g J\n",
              mu, v0, t, n.x[0], v0 / (mu * g), stop, work.friction, 0.5 * m * v0 * v0, work.normal);
  EXPECT_EQ(n.v[0], 0.0);  // at rest, stuck
  EXPECT_NEAR(n.x[0], stop, solver_test::num(d, "slide.distance_tolerance") * stop);
  EXPECT_NEAR(t, v0 / (mu * g), 2 * dt);
  EXPECT_NEAR(work.friction, -0.5 * m * v0 * v0, 1e-12 * m * v0 * v0);
  EXPECT_EQ(work.normal, 0.0);  // the wall stops the weight, it never moves the block
  EXPECT_EQ(n.x[1], 0.0);
  // Sticking: a push below the limit does not move it ...
  const double x_stop = n.x[0];
  n.f[0] = 0.9 * mu * m * g;
  for (int i = 0; i < 1000; ++i) step();
  EXPECT_EQ(n.x[0], x_stop);
  EXPECT_EQ(n.v[0], 0.0);
  // ... one above slides it at (push - mu m g) / m.
  n.f[0] = 1.5 * mu * m * g;
  for (int i = 0; i < 1000; ++i) step();
  EXPECT_NEAR(n.v[0], 0.5 * mu * g * 1000 * dt, 1e-9 * mu * g * 1000 * dt);
}

namespace {
struct Slide {
  double dp_t = 0, dp_n = 0;  // changes of the tangential and normal momentum [kg m/s per m]
  double ke_t0 = 0, ke_t1 = 0;  // kinetic energy of the mean tangential motion before, after [J/m]
  double friction_work = 0, boundary_work = 0, energy_error = 0, e0 = 0;
  double slip = 0;  // largest tangential travel of a node while it touched the wall [m]
};

// A plane-strain block strikes the wall y = 0 obliquely.
Slide slide(double mu, double vt, double vn) {
  const auto d = solver_test::load_data("walls.toml");
  const double a = solver_test::num(d, "friction.size"), t_end = solver_test::num(d, "friction.end_time");
  const int n = static_cast<int>(solver_test::num(d, "friction.cells"));
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::plane_strain, n, n, 0.0, a, a, {"armco_iron"});
  m.parts[0].velocity = {vt, -vn, 0};
  Params prm;
  prm.end_time = t_end;
  SolverSetup su = solver_test::setup_for(m, prm);
  BoundaryCondition wall = solver_test::bc(m, "ymin", BcKind::rigid_wall);
  wall.friction = mu;
  su.boundaries.push_back(wall);
  Simulation sim(m, su);
  auto momentum = [&](int k) {
    double p = 0;
    for (std::size_t i = 0; i < sim.nodes().size(); ++i) p += sim.nodes().mass[i] * sim.nodes().v[3 * i + k];
    return p;
  };
  double mass = 0;
  for (double x : sim.nodes().mass) mass += x;
  Slide s;
  // Before the wall acts (the set-up's contact at t = 0 is part of the impact).
  const double px0 = mass * vt, py0 = -mass * vn;
  s.ke_t0 = 0.5 * mass * vt * vt;
  s.e0 = sim.energy().initial_total;
  std::vector<double> x_on(sim.nodes().size(), NAN);
  while (sim.time() < t_end) {
    sim.step(t_end);
    for (std::size_t i = 0; i < sim.nodes().size(); ++i) {
      const bool on = std::abs(sim.nodes().x[3 * i + 1]) < 1e-12;
      if (on && std::isnan(x_on[i])) x_on[i] = sim.nodes().x[3 * i];
      if (on) s.slip = std::max(s.slip, std::abs(sim.nodes().x[3 * i] - x_on[i]));
    }
  }
  s.dp_t = momentum(0) - px0;
  s.dp_n = momentum(1) - py0;
  s.ke_t1 = 0.5 * momentum(0) * momentum(0) / mass;
  s.friction_work = sim.energy().friction_work;
  s.boundary_work = sim.energy().boundary_work;
  s.energy_error = sim.energy().error;
  std::printf("oblique impact, mu %.2g, v_t %.3g m/s, v_n %.3g m/s: dp_t %.6e, dp_n %.6e (ratio %.9f), friction work "
              "%.5e J/m, tangential KE lost %.5e J/m, normal work %.3e J/m, largest slip on the wall %.3g um, energy "
              "error %.2e\n",
              mu, vt, vn, s.dp_t, s.dp_n, -s.dp_t / s.dp_n, s.friction_work, s.ke_t0 - s.ke_t1, s.boundary_work,
              s.slip * 1e6, s.energy_error);
  return s;
}
}  // namespace

// Sliding: every node in contact slides, so each tangential impulse is mu
// times the normal one, and the block's tangential momentum changes by -mu
// times the change of its normal momentum (a deceleration mu N / m). The
// friction work is booked: the energy balance closes with it.
TEST(RigidWall, CoulombFrictionTakesMuTimesTheNormalImpulse) {
  const auto d = solver_test::load_data("walls.toml");
  const double mu = solver_test::num(d, "friction.mu");
  const Slide s = slide(mu, solver_test::num(d, "friction.tangential_speed"), solver_test::num(d, "friction.normal_speed"));
  ASSERT_GT(s.dp_n, 0);
  EXPECT_NEAR(-s.dp_t, mu * s.dp_n, solver_test::num(d, "friction.impulse_tolerance") * mu * s.dp_n);
  EXPECT_LT(s.friction_work, 0);
  // Without the friction work the balance would be off by |W_f| / E0.
  EXPECT_GT(-s.friction_work / s.e0, 100 * s.energy_error);
  EXPECT_LT(s.energy_error, 1e-3);
  // The block also turns (friction acts at its base) and rings, so its
  // tangential mean motion loses more than the friction takes: as a rigid
  // square, the rotation takes J^2 a^2 / (8 I) = 3 J^2 / (4 M) of it (J the
  // tangential impulse, I = M a^2 / 6).
  EXPECT_GT(s.ke_t0 - s.ke_t1, -s.friction_work);
}

// Without friction the tangential momentum is untouched.
TEST(RigidWall, FrictionlessWallKeepsTheTangentialMomentum) {
  const auto d = solver_test::load_data("walls.toml");
  const Slide s = slide(0.0, solver_test::num(d, "friction.tangential_speed"), solver_test::num(d, "friction.normal_speed"));
  ASSERT_GT(s.dp_n, 0);
  EXPECT_EQ(s.friction_work, 0.0);
  EXPECT_LT(std::abs(s.dp_t), 1e-12 * s.dp_n);
}

// A rigid wall bounds the body: a plane through it is refused at set-up (it
// would throw the nodes beyond it onto the plane in the first step).
TEST(RigidWall, WallThroughTheBodyIsAnInputError) {
  frag::Mesh m = solver_test::make_box(1, 1, 4, 1e-3, 1e-3, 4e-3, {"armco_iron"});
  Params prm;
  SolverSetup su = solver_test::setup_for(m, prm);
  BoundaryCondition wall = solver_test::bc(m, "zmin", BcKind::rigid_wall);
  wall.nodes.clear();
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    if (std::abs(m.x[3 * i + 2] - 2e-3) < 1e-12) wall.nodes.push_back(static_cast<std::int32_t>(i));  // z = 2 mm
  su.boundaries.push_back(wall);
  try {
    Simulation sim(m, su);
    ADD_FAILURE() << "a wall through the body was accepted";
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("beyond the wall"), std::string::npos) << e.what();
  }
  // The same plane as a symmetry plane is accepted.
  su.boundaries.back().kind = BcKind::symmetry;
  EXPECT_NO_THROW({ Simulation s(m, su); });
}
