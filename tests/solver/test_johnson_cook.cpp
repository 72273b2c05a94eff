// Johnson-Cook strength through the whole solver: one element in uniaxial strain.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/tensor6.h"
#include "solver_test_util.h"

using namespace frag::solver;
using solver_test::num;

namespace {

struct UniaxialRun {
  double vm = 0, eps_p = 0, rate = 0, temperature = 0, plastic_work_heat = 0;
  double axial_rate = 0;  // current axial strain rate, v / L [1/s]
};

UniaxialRun run_uniaxial(const toml::table& d, bool heating) {
  const double L = 1e-3, rate = num(d, "strain_rate");
  const frag::Mesh m = solver_test::make_box(1, 1, 1, L, L, L, {"armco_iron"});
  Params prm;
  prm.heating = heating;
  prm.hourglass = 0;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = solver_test::column_sides(m);
  su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::velocity, {0, 0, 0}));
  su.boundaries.push_back(solver_test::bc(m, "zmax", BcKind::velocity, {0, 0, -rate * L}));
  Simulation sim(m, su);
  const double t_end = num(d, "final_strain") / rate;  // engineering strain at a constant piston velocity
  UniaxialRun r;
  double work_heat = 0, eps_old = 0;
  while (sim.time() < t_end) {
    sim.step(t_end);
    const double eps = sim.state().hist.eps_p[0];
    const double vm = frag::mat::von_mises6(&sim.state().s[0]);
    const double rho = sim.elements().mass[0] / sim.state().vol[0];
    work_heat += num(d, "beta") * vm * (eps - eps_old) / (rho * num(d, "c_p"));
    eps_old = eps;
  }
  r.vm = frag::mat::von_mises6(&sim.state().s[0]);
  r.eps_p = sim.state().hist.eps_p[0];
  r.rate = sim.state().hist.eps_p_rate[0];
  r.axial_rate = rate * L / (sim.state().vol[0] / (L * L));
  r.temperature = sim.state().hist.temperature[0];
  r.plastic_work_heat = work_heat;
  return r;
}

}  // namespace

TEST(JohnsonCook, UniaxialStrainFollowsTheFlowStressAndHeats) {
  const auto d = solver_test::load_data("johnson_cook.toml");
  const UniaxialRun cold = run_uniaxial(d, false);
  const double rstar = std::max(cold.rate / num(d, "ref_rate"), 1.0);
  const double sy = (num(d, "A") + num(d, "B") * std::pow(cold.eps_p, num(d, "n"))) * (1 + num(d, "C") * std::log(rstar));
  std::printf("JC uniaxial strain, heating off: eps_p %.4f, rate %.4g /s, von Mises %.2f MPa, (1) gives %.2f MPa "
              "(%+.3f%%)\n",
              cold.eps_p, cold.rate, cold.vm * 1e-6, sy * 1e-6, 100 * (cold.vm / sy - 1));
  EXPECT_GT(cold.eps_p, 0.1);
  EXPECT_NEAR(cold.vm / sy, 1.0, num(d, "stress_tolerance"));
  EXPECT_NEAR(cold.rate / cold.axial_rate, num(d, "plastic_rate_ratio"), num(d, "plastic_rate_tolerance"));
  EXPECT_DOUBLE_EQ(cold.temperature, num(d, "T_room"));

  const UniaxialRun hot = run_uniaxial(d, true);
  const double rise = hot.temperature - num(d, "T_room");
  std::printf("JC uniaxial strain, heating on: temperature rise %.3f K, beta W_p / (rho c_p) %.3f K (%+.3f%%)\n", rise,
              hot.plastic_work_heat, 100 * (rise / hot.plastic_work_heat - 1));
  EXPECT_GT(rise, 1.0);
  EXPECT_NEAR(rise / hot.plastic_work_heat, 1.0, num(d, "heating_tolerance"));
  EXPECT_LT(hot.vm, cold.vm);  // thermal softening
}
