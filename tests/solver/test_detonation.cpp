// Programmed-burn detonation of a Composition B column.
#include <gtest/gtest.h>

#include <cmath>

#include "solver_test_util.h"

using namespace frag::solver;
using solver_test::num;

TEST(Detonation, CompositionBColumnRunsAtDAndReachesCJ) {
  const auto d = solver_test::load_data("detonation.toml");
  const double D = num(d, "D"), pcj = num(d, "P_CJ"), e0 = num(d, "E0"), len = num(d, "length");
  const double z1 = *d["stations"][0].value<double>(), z2 = *d["stations"][1].value<double>();
  std::vector<double> peak_err;
  for (auto& hv : *d["element_sizes"].as_array()) {
    const double h = *hv.value<double>();
    const int n = static_cast<int>(std::lround(len / h));
    const frag::Mesh m = solver_test::make_box(1, 1, n, h, h, len, {*d["material"].value<std::string>()});
    Params prm;
    prm.initiation_point = {0.5 * h, 0.5 * h, 0.0};
    SolverSetup su = solver_test::setup_for(m, prm);
    su.boundaries = solver_test::column_sides(m);
    Simulation sim(m, su);
    const int e1 = static_cast<int>(z1 / h), e2 = static_cast<int>(z2 / h);
    // Arrival: the time at which the pressure first exceeds P_CJ / 2,
    // interpolated linearly between cycles.
    double t1 = -1, t2 = -1, peak = 0, p1 = 0, p2 = 0, tp = 0;
    auto crossing = [&](double pold, double pnew) {
      return tp + (sim.time() - tp) * (0.5 * pcj - pold) / (pnew - pold);
    };
    while (sim.time() < 1.2 * len / D) {
      sim.step(1.2 * len / D);
      const double q1 = sim.state().p[e1], q2 = sim.state().p[e2];
      if (t1 < 0 && q1 > 0.5 * pcj) t1 = crossing(p1, q1);
      if (t2 < 0 && q2 > 0.5 * pcj) t2 = crossing(p2, q2);
      p1 = q1, p2 = q2, tp = sim.time();
      for (int e = n / 5; e < n - n / 10; ++e) peak = std::max(peak, sim.state().p[e]);
    }
    ASSERT_GT(t1, 0);
    ASSERT_GT(t2, t1);
    const double speed = (e2 - e1) * h / (t2 - t1);
    const double released = sim.energy().released, expected = e0 * len * h * h;
    std::printf("detonation h = %.3g mm: front %.1f m/s (%+.2f%%), peak %.2f GPa (%+.1f%%), released %.6g J "
                "(%+.3f%%), energy error %.2e\n",
                h * 1e3, speed, 100 * (speed / D - 1), peak * 1e-9, 100 * (peak / pcj - 1), released,
                100 * (released / expected - 1), sim.energy().error);
    EXPECT_NEAR(speed / D, 1.0, num(d, "speed_tolerance")) << "h = " << h;
    EXPECT_NEAR(released / expected, 1.0, num(d, "energy_tolerance")) << "h = " << h;
    peak_err.push_back(std::fabs(peak / pcj - 1));
  }
  EXPECT_LT(peak_err[0], num(d, "peak_tolerance"));
  EXPECT_LT(peak_err[1], peak_err[0]);
}
