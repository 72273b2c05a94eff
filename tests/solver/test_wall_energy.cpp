// A body that starts on a rigid wall: the constraint removes the normal
// velocity of the wall's nodes at t = 0, and that kinetic energy is booked
// as boundary work (docs/physics.md, "Energy balance"), so the energy balance
// starts closed and the initial energy is the body's whole kinetic energy.
#include <gtest/gtest.h>

#include <cmath>

#include "solver_test_util.h"

using namespace frag::solver;

TEST(RigidWall, InitialKineticEnergyTheWallRemovesIsBoundaryWork) {
  const double v = 150.0, dx = 2e-3;
  frag::Mesh m = solver_test::make_box(3, 3, 6, 3 * dx, 3 * dx, 6 * dx, {"armco_iron"});
  m.parts[0].velocity = {0, 0, -v};
  Params prm;
  prm.end_time = 4e-6;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::rigid_wall));
  Simulation sim(m, su);
  double mass = 0, wall_mass = 0;
  for (double x : sim.elements().mass) mass += x;
  const auto* zmin = m.find_nodeset("zmin");
  for (auto i : zmin->nodes) wall_mass += sim.nodes().mass[static_cast<std::size_t>(i)];
  const double ke_body = 0.5 * mass * v * v, ke_wall = 0.5 * wall_mass * v * v;
  EXPECT_NEAR(sim.energy().initial_total, ke_body, 1e-12 * ke_body);
  EXPECT_NEAR(sim.energy().boundary_work, -ke_wall, 1e-12 * ke_wall);
  EXPECT_NEAR(sim.energy().kinetic, ke_body - ke_wall, 1e-12 * ke_body);
  EXPECT_LT(sim.energy().error, 1e-12);
  // What follows is reported, not asserted: the first cycles of an impact
  // start the leapfrog from a velocity jump at the wall and their energy
  // error is a start-up error of the scheme (issue 15, section 3: measured, not bounded here).
  double worst = 0;
  while (sim.time() < prm.end_time) {
    sim.step(prm.end_time);
    worst = std::max(worst, sim.energy().error);
  }
  std::printf("rod on a wall at %.0f m/s: removed at t = 0 %.4g J of %.4g J (%.2f%%), booked as boundary work; "
              "largest energy error to 4 us %.3g\n",
              v, ke_wall, ke_body, 100 * ke_wall / ke_body, worst);
}
