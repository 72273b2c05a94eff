// A cycle that cannot be made to work stops the run with a numerical error
// that names the element, its part, the time and the reason.
#include <gtest/gtest.h>

#include "frag/error.h"
#include "solver_test_util.h"

using namespace frag::solver;

TEST(Failure, CrushedElementStopsWithAMessageNamingIt) {
  // One 1 mm iron element whose top is driven down at 1000 km/s: every
  // retry still inverts it.
  const frag::Mesh m = solver_test::make_box(1, 1, 1, 1e-3, 1e-3, 1e-3, {"armco_iron"});
  Params prm;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::velocity, {0, 0, 0}));
  su.boundaries.push_back(solver_test::bc(m, "zmax", BcKind::velocity, {0, 0, -1e6}));
  Simulation sim(m, su);
  try {
    sim.run_to(1e-6);
    FAIL() << "the run should have stopped";
  } catch (const frag::Error& e) {
    EXPECT_EQ(e.code(), frag::ExitCode::numerical);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("element 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("part 'armco_iron'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(" us"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Jacobian"), std::string::npos) << msg;
    EXPECT_EQ(sim.retries(), prm.max_retries);
  }
  // The state was left as it was before the failing cycle: no NaN.
  for (double x : sim.nodes().x) EXPECT_TRUE(std::isfinite(x));
  for (double p : sim.state().p) EXPECT_TRUE(std::isfinite(p));
}

// A part's initial velocity: a free iron block in uniform motion translates
// rigidly (no stress, kinetic energy and momentum kept, energy error zero).
TEST(InitialVelocity, FreeBlockTranslatesRigidly) {
  frag::Mesh m = solver_test::make_box(3, 3, 3, 3e-3, 3e-3, 3e-3, {"armco_iron"});
  m.parts[0].velocity = {100.0, -50.0, 20.0};
  Params prm;
  Simulation sim(m, solver_test::setup_for(m, prm));
  double mass = 0;
  for (double e : m.mass) mass += e;
  const double ke0 = 0.5 * mass * (100.0 * 100.0 + 50.0 * 50.0 + 20.0 * 20.0);
  EXPECT_NEAR(sim.energy().kinetic, ke0, 1e-12 * ke0);
  const double t = 2e-6;
  sim.run_to(t);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    EXPECT_NEAR(sim.nodes().x[3 * i] - m.x[3 * i], 100.0 * t, 1e-12);
    EXPECT_NEAR(sim.nodes().x[3 * i + 1] - m.x[3 * i + 1], -50.0 * t, 1e-12);
    EXPECT_NEAR(sim.nodes().x[3 * i + 2] - m.x[3 * i + 2], 20.0 * t, 1e-12);
  }
  EXPECT_NEAR(sim.energy().kinetic, ke0, 1e-9 * ke0);
  for (double p : sim.state().p) EXPECT_LT(std::fabs(p), 1e-3);
  EXPECT_LT(sim.energy().error, 1e-9);
}
