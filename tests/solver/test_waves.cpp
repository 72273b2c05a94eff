// Wave speeds: the longitudinal elastic wave and a planar shock in iron.
#include <gtest/gtest.h>

#include <cmath>

#include "solver_test_util.h"

using namespace frag::solver;
using solver_test::num;

namespace {

// Time at which the z velocity of the node column at height z first reaches
// `level`, by linear interpolation between cycles (negative if never).
struct Arrival {
  std::vector<std::size_t> node;  // one node on the column's axis line at each station
  std::vector<double> time;
  std::vector<double> last_v, last_t;
};

std::size_t node_at_z(const frag::Mesh& m, double z) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    if (std::fabs(m.x[3 * i + 2] - z) < std::fabs(m.x[3 * best + 2] - z)) best = i;
  return best;
}

}  // namespace

TEST(Waves, ElasticWaveRunsAtTheLongitudinalSpeed) {
  const auto d = solver_test::load_data("elastic_wave.toml");
  const double K = num(d, "K"), G = num(d, "G"), rho = num(d, "rho");
  const double c_ref = num(d, "speed");
  ASSERT_NEAR(c_ref, std::sqrt((K + 4 * G / 3) / rho), 1e-4 * c_ref);  // the data file is self-consistent
  const double h = num(d, "element_size"), len = num(d, "length"), up = num(d, "piston_velocity");
  const int n = static_cast<int>(std::lround(len / h));
  const frag::Mesh m = solver_test::make_box(1, 1, n, h, h, len, {*d["material"].value<std::string>()});
  Params prm;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = solver_test::column_sides(m);
  su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::velocity, {0, 0, up}));
  Simulation sim(m, su);
  std::vector<std::size_t> nodes;
  std::vector<double> times;
  for (auto& s : *d["stations"].as_array()) {
    nodes.push_back(node_at_z(m, *s.value<double>()));
    times.push_back(-1);
  }
  std::vector<double> vprev(nodes.size(), 0.0);
  double tprev = 0;
  const double t_end = 0.09 / c_ref;
  while (sim.time() < t_end) {
    sim.step(t_end);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const double v = sim.nodes().v[3 * nodes[k] + 2];
      if (times[k] < 0 && v >= 0.5 * up)
        times[k] = tprev + (sim.time() - tprev) * (0.5 * up - vprev[k]) / (v - vprev[k]);
      vprev[k] = v;
    }
    tprev = sim.time();
  }
  ASSERT_GT(times[0], 0);
  ASSERT_GT(times[1], 0);
  const double dz = m.x[3 * nodes[1] + 2] - m.x[3 * nodes[0] + 2];
  const double c = dz / (times[1] - times[0]);
  RecordProperty("measured_speed", std::to_string(c));
  std::printf("elastic wave: measured %.1f m/s, reference %.1f m/s (%+.3f%%)\n", c, c_ref, 100 * (c / c_ref - 1));
  EXPECT_NEAR(c / c_ref, 1.0, num(d, "tolerance"));
}

TEST(Waves, PlanarShockInIronFollowsTheHugoniot) {
  const auto d = solver_test::load_data("planar_shock.toml");
  const double h = num(d, "element_size"), len = num(d, "length");
  const int n = static_cast<int>(std::lround(len / h));
  const frag::Mesh m = solver_test::make_box(1, 1, n, h, h, len, {*d["material"].value<std::string>()});
  for (auto& node : *d["case"].as_array()) {
    const auto& c = *node.as_table();
    const double up = num(c, "piston_velocity"), us_ref = num(c, "shock_speed"), p_ref = num(c, "pressure");
    Params prm;
    prm.strength = false;
    SolverSetup su = solver_test::setup_for(m, prm);
    su.boundaries = solver_test::column_sides(m);
    su.boundaries.push_back(solver_test::bc(m, "zmin", BcKind::velocity, {0, 0, up}));
    Simulation sim(m, su);
    // Lagrangian position of the front (where p crosses half the reference
    // pressure, scanning from the undisturbed end), at two times.
    auto front = [&]() {
      const auto& p = sim.state().p;
      for (int e = n - 1; e > 0; --e)
        if (p[e - 1] >= 0.5 * p_ref && p[e] < 0.5 * p_ref) {
          const double z0 = (e - 0.5) * h, z1 = (e + 0.5) * h;
          return z0 + (z1 - z0) * (p[e - 1] - 0.5 * p_ref) / (p[e - 1] - p[e]);
        }
      return -1.0;
    };
    const double t1 = 0.3 * len / us_ref, t2 = 0.8 * len / us_ref;
    sim.run_to(t1);
    const double z1 = front();
    sim.run_to(t2);
    const double z2 = front();
    ASSERT_GT(z1, 0);
    ASSERT_GT(z2, z1);
    const double us = (z2 - z1) / (t2 - t1);
    // Plateau pressure between 30% and 80% of the shocked length.
    double psum = 0;
    int cnt = 0;
    for (int e = 0; e < n; ++e) {
      const double z = (e + 0.5) * h;
      if (z > 0.3 * z2 && z < 0.8 * z2) {
        psum += sim.state().p[e];
        ++cnt;
      }
    }
    const double p = psum / cnt;
    std::printf("shock u_p = %.0f m/s: U_s %.1f m/s (ref %.1f, %+.2f%%), P %.3f GPa (ref %.3f, %+.2f%%)\n", up, us,
                us_ref, 100 * (us / us_ref - 1), p * 1e-9, p_ref * 1e-9, 100 * (p / p_ref - 1));
    EXPECT_NEAR(us / us_ref, 1.0, num(d, "speed_tolerance"));
    EXPECT_NEAR(p / p_ref, 1.0, num(d, "pressure_tolerance"));
  }
}
