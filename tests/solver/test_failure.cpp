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
