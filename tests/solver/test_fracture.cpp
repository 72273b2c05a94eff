// Fracture and element-to-particle conversion (issue #4): conservation
// through the conversion on 1 and 2 threads, Johnson-Cook damage (4)-(5) of
// one element in uniaxial tension, Weibull factors in the run file, and a
// restart with particles present.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "frag/error.h"
#include "frag/h5.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/run_file.h"
#include "frag/scene.h"
#include "solver/driver.h"
#include "solver/tensor6.h"
#include "solver/weibull.h"
#include "solver_test_util.h"

namespace fs = std::filesystem;
using namespace frag::solver;
using solver_test::num;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

using solver_test::Totals;
using solver_test::totals;

struct Block {
  frag::Mesh mesh;
  SolverSetup setup;
};
Block make_block(const toml::table& d, const std::string& sec) {
  const int n = static_cast<int>(num(d, "conservation.cells"));
  const double L = num(d, "conservation.size"), hc = num(d, "conservation.charge_height");
  (void)sec;
  Block b;
  b.mesh = solver_test::make_box(n, n, n, L, L, L, {"armco_iron", "composition_b"},
                                 [&](double, double, double z) { return z < hc ? 1 : 0; });
  Params prm;
  prm.initiation_point = {0, 0, 0};
  prm.fracture.enabled = true;  // damage on; only forced conversions in these tests (criteria off)
  prm.fracture.convert_on_damage = false;
  b.setup = solver_test::setup_for(b.mesh, prm);
  b.setup.boundaries = {solver_test::bc(b.mesh, "xmin"), solver_test::bc(b.mesh, "ymin")};
  b.setup.weibull = true;
  b.setup.seed = 7;
  return b;
}

// The elements forced to convert: the 2x2x2 cluster around the node (i,j,k)
// = (6,6,3) of the n^3 block (a node of the charge-iron region that loses all
// its elements), and a scattered few.
std::vector<std::int32_t> forced_elements(int n) {
  std::vector<std::int32_t> list;
  for (int k = 2; k <= 3; ++k)
    for (int j = 5; j <= 6; ++j)
      for (int i = 5; i <= 6; ++i) list.push_back((k * n + j) * n + i);
  for (int e : {n * n * n - 1, n * n * 7 + n * 3 + 10, n * n * 11 + 2})
    list.push_back(e);
  return list;
}

struct ConservationRun {
  Totals before, after;
  std::size_t particles = 0;
  std::size_t zeroed_nodes = 0;
};
ConservationRun conversion_run(const toml::table& d, int threads, std::unique_ptr<Simulation>& keep) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Block b = make_block(d, "conservation");
  keep = std::make_unique<Simulation>(b.mesh, b.setup);
  Simulation& s = *keep;
  for (int c = 0; c < static_cast<int>(num(d, "conservation.cycles_before")); ++c) s.step(1.0);
  ConservationRun r;
  r.before = totals(s);
  s.convert_now(forced_elements(static_cast<int>(num(d, "conservation.cells"))), frag::Criterion::damage);
  r.after = totals(s);
  r.particles = s.particles().n;
  for (double m : s.nodes().mass) r.zeroed_nodes += m == 0.0;
  for (int c = 0; c < static_cast<int>(num(d, "conservation.cycles_after")); ++c) s.step(1.0);
  omp_set_num_threads(saved);
  return r;
}

}  // namespace

TEST(Fracture, ConversionConservesMassMomentumAndEnergyOnOneAndTwoThreads) {
  const auto d = solver_test::load_data("fracture.toml");
  const double tol = num(d, "conservation.tolerance");
  std::unique_ptr<Simulation> s1, s2;
  const ConservationRun r1 = conversion_run(d, 1, s1);
  const ConservationRun r2 = conversion_run(d, 2, s2);
  const std::size_t nforced = forced_elements(static_cast<int>(num(d, "conservation.cells"))).size();
  EXPECT_EQ(r1.particles, nforced);
  EXPECT_GE(r1.zeroed_nodes, 1u);  // the cluster's centre node leaves the integration
  EXPECT_GT(r1.before.abs_mom, 0);
  const double dm = std::fabs(r1.after.mass - r1.before.mass) / r1.before.mass;
  double dp = 0;
  for (int k = 0; k < 3; ++k) dp = std::max(dp, std::fabs(r1.after.mom[k] - r1.before.mom[k]) / r1.before.abs_mom);
  const double de = std::fabs(r1.after.energy - r1.before.energy) / std::fabs(r1.before.energy);
  std::printf("conversion of %zu elements (%zu nodes emptied): relative errors mass %.2e, momentum %.2e, energy %.2e\n",
              r1.particles, r1.zeroed_nodes, dm, dp, de);
  EXPECT_LT(dm, tol);
  EXPECT_LT(dp, tol);
  EXPECT_LT(de, tol);
  // The particles took the elements' energy: kinetic + internal of the particles > 0.
  EXPECT_GT(s1->energy().particle_kinetic + s1->energy().particle_internal, 0);
  // 1 and 2 threads: identical through the conversion and the cycles after it.
  EXPECT_EQ(std::memcmp(&r1.after, &r2.after, sizeof(Totals)), 0);
  EXPECT_EQ(std::memcmp(&s1->energy(), &s2->energy(), sizeof(Energy)), 0);
  EXPECT_TRUE(same_bits(s1->nodes().x, s2->nodes().x));
  EXPECT_TRUE(same_bits(s1->nodes().v, s2->nodes().v));
  EXPECT_TRUE(same_bits(s1->nodes().mass, s2->nodes().mass));
  EXPECT_TRUE(same_bits(s1->particles().position, s2->particles().position));
  EXPECT_TRUE(same_bits(s1->particles().internal_energy, s2->particles().internal_energy));
  EXPECT_TRUE(same_bits(s1->state().hist.damage, s2->state().hist.damage));
  EXPECT_EQ(s1->elements().status, s2->elements().status);
  // The run went on after the conversion with finite values.
  for (double x : s1->nodes().x) ASSERT_TRUE(std::isfinite(x));
}

// Erosion (distorted_solids = "erode"): a 2x2x2 cluster of iron elements
// round an interior node (the last of them leaves that node with no element),
// the block's outer corner element (its free corner likewise) and two more,
// eroded as the skew criterion would. No particle is made: an orphaned
// corner merges into the element's kept corners. Mass and momentum are
// conserved to round-off, the kinetic energy does not grow and the total
// energy (with the eroded term, which takes the merge's loss) is conserved;
// every node's mass is the sum of its active elements' corner shares
// (mass/8 + carried), and the masses the elements carry are the block's.
TEST(Fracture, ErosionKeepsTheMassOnTheNodesOnOneAndTwoThreads) {
  const auto d = solver_test::load_data("fracture.toml");
  const double tol = num(d, "conservation.tolerance");
  const int n = static_cast<int>(num(d, "conservation.cells"));
  std::vector<std::int32_t> list;
  for (int k = 8; k <= 9; ++k)
    for (int j = 5; j <= 6; ++j)
      for (int i = 5; i <= 6; ++i) list.push_back((k * n + j) * n + i);
  for (int e : {n * n * n - 1, n * n * 7 + n * 3 + 10, n * n * 11 + 2}) list.push_back(e);
  // A 2x2 patch of the iron's first layer round the node (9, 9, 5) on the
  // charge: that node keeps its charge elements, which take none of the iron's mass.
  for (int j = 8; j <= 9; ++j)
    for (int i = 8; i <= 9; ++i) list.push_back((5 * n + j) * n + i);
  struct Out {
    Totals before, after;
    std::unique_ptr<Simulation> sim;
  };
  auto run = [&](int threads) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    Block b = make_block(d, "conservation");
    b.setup.params.fracture.erode_distorted_solids = true;
    Out o;
    o.sim = std::make_unique<Simulation>(b.mesh, b.setup);
    Simulation& s = *o.sim;
    for (int c = 0; c < static_cast<int>(num(d, "conservation.cycles_before")); ++c) s.step(1.0);
    for (auto e : list) EXPECT_EQ(s.elements().material[static_cast<std::size_t>(e)], 0) << "element " << e << " is not iron";
    o.before = totals(s);
    s.convert_now(list, frag::Criterion::skew);
    o.after = totals(s);
    for (int c = 0; c < static_cast<int>(num(d, "conservation.cycles_after")); ++c) s.step(1.0);
    omp_set_num_threads(saved);
    return o;
  };
  Out r1 = run(1), r2 = run(2);
  const Simulation& s = *r1.sim;
  const Elements& el = s.elements();
  std::size_t eroded = 0;
  for (auto e : list) eroded += el.status[static_cast<std::size_t>(e)] == static_cast<std::uint8_t>(frag::ElementStatus::eroded);
  EXPECT_EQ(eroded, list.size());
  EXPECT_EQ(s.particles().n, 0u);
  const double dm = std::fabs(r1.after.mass - r1.before.mass) / r1.before.mass;
  double dp = 0;
  for (int k = 0; k < 3; ++k) dp = std::max(dp, std::fabs(r1.after.mom[k] - r1.before.mom[k]) / r1.before.abs_mom);
  const double dk = (r1.after.kinetic - r1.before.kinetic) / r1.before.kinetic;
  const double de = std::fabs(r1.after.energy - r1.before.energy) / std::fabs(r1.before.energy);
  std::printf("erosion of %zu elements (%zu particles): relative errors mass %.2e, momentum %.2e, kinetic %.2e, "
              "energy %.2e; eroded energy %.3e J\n",
              eroded, s.particles().n, dm, dp, dk, de, s.energy().eroded);
  EXPECT_LT(dm, tol);
  EXPECT_LT(dp, tol);
  EXPECT_LT(dk, tol);  // no gain (the merges lose some)
  EXPECT_LT(de, tol);
  EXPECT_GT(s.energy().eroded, 0);
  // The ledger, after the cycles that followed.
  const std::size_t npe = static_cast<std::size_t>(el.npe);
  std::vector<double> corner_sum(s.nodes().size(), 0.0);
  double carried_total = 0;
  for (std::size_t e = 0; e < el.size(); ++e) {
    if (el.status[e]) continue;
    for (std::size_t a = 0; a < npe; ++a) {
      const double share = el.mass[e] / static_cast<double>(npe) + el.carried[npe * e + a];
      corner_sum[static_cast<std::size_t>(el.conn[npe * e + a])] += share;
      carried_total += share;
    }
  }
  double worst = 0;
  for (std::size_t i = 0; i < corner_sum.size(); ++i)
    worst = std::max(worst, std::fabs(corner_sum[i] - s.nodes().mass[i]) / std::max(s.nodes().mass[i], 1e-300));
  EXPECT_LT(worst, 1e-13);
  double pm = 0;
  for (std::size_t i = 0; i < s.particles().n; ++i) pm += s.particles().mass[i];
  EXPECT_NEAR(carried_total + pm, r1.before.mass, tol * r1.before.mass);
  // The charge's elements carry nothing, and the iron's carried mass is what eroded.
  double iron_carried = 0, iron_eroded = 0;
  for (std::size_t e = 0; e < el.size(); ++e) {
    for (std::size_t a = 0; a < npe; ++a) {
      if (el.material[e] != 0) EXPECT_EQ(el.carried[npe * e + a], 0.0) << "charge element " << e;
      else iron_carried += el.carried[npe * e + a];
    }
    if (el.status[e] == static_cast<std::uint8_t>(frag::ElementStatus::eroded)) iron_eroded += el.mass[e];
  }
  EXPECT_NEAR(iron_carried, iron_eroded, 1e-12 * iron_eroded);
  // 1 and 2 threads: the same bits.
  EXPECT_EQ(std::memcmp(&r1.after, &r2.after, sizeof(Totals)), 0);
  EXPECT_TRUE(same_bits(r1.sim->elements().carried, r2.sim->elements().carried));
  EXPECT_TRUE(same_bits(r1.sim->nodes().x, r2.sim->nodes().x));
  EXPECT_EQ(std::memcmp(&r1.sim->energy(), &r2.sim->energy(), sizeof(Energy)), 0);
  for (double x : s.nodes().x) ASSERT_TRUE(std::isfinite(x));
}

TEST(Fracture, DamageInUniaxialTensionFollowsJohnsonCook) {
  const auto d = solver_test::load_data("fracture.toml");
  const double L = num(d, "uniaxial_tension.size"), rate = num(d, "uniaxial_tension.strain_rate");
  const frag::Mesh m = solver_test::make_box(1, 1, 1, L, L, L, {"armco_iron"});
  const frag::Material mat = frag::MaterialLibrary::builtin().get("armco_iron");
  ASSERT_EQ(mat.damage, frag::DamageKind::johnson_cook);
  Params prm;
  prm.hourglass = 0;
  prm.heating = true;
  prm.fracture.enabled = true;
  SolverSetup su = solver_test::setup_for(m, prm);
  // Symmetry on x = 0, y = 0, z = 0; the face z = L pulled; x = L and y = L free.
  su.boundaries = {solver_test::bc(m, "xmin"), solver_test::bc(m, "ymin"), solver_test::bc(m, "zmin")};
  su.boundaries.push_back(solver_test::bc(m, "zmax", BcKind::velocity, {0, 0, rate * L}));
  Simulation sim(m, su);
  const double t_end = num(d, "uniaxial_tension.final_strain") / rate;
  // (4) and (5) evaluated here from the library's parameters.
  auto eps_f = [&](double triax, double r, double T) {
    const double rs = std::max(r / mat.ref_strain_rate, 1.0);
    const double ts = std::clamp((T - mat.room_temperature) / (mat.melt_temperature - mat.room_temperature), 0.0, 1.0);
    return std::max(0.01, (mat.jc_D1 + mat.jc_D2 * std::exp(mat.jc_D3 * triax)) * (1 + mat.jc_D4 * std::log(rs)) *
                              (1 + mat.jc_D5 * ts));
  };
  double D = 0, eps_old = 0, triax_last = 0, max_rel = 0;
  bool converted = false;
  while (sim.time() < t_end) {
    sim.step(t_end);
    const auto& st = sim.state();
    const double eps = st.hist.eps_p[0];
    if (eps > eps_old) {
      const double triax = -st.p[0] / frag::mat::von_mises6(&st.s[0]);
      D += (eps - eps_old) / (st.hist.fracture_factor[0] * eps_f(triax, st.hist.eps_p_rate[0], st.hist.temperature[0]));
      triax_last = triax;
    }
    eps_old = eps;
    max_rel = std::max(max_rel, std::fabs(st.hist.damage[0] - D) / std::max(D, 1e-30));
    if (sim.elements().status[0]) {
      converted = true;
      break;
    }
  }
  std::printf("uniaxial tension: triaxiality %.4f, eps_p at failure %.4f, eps_f(4) %.4f, damage %.6f, "
              "largest relative difference from (5) %.2e\n",
              triax_last, eps_old, eps_f(triax_last, sim.state().hist.eps_p_rate[0], sim.state().hist.temperature[0]),
              sim.state().hist.damage[0], max_rel);
  // Tension: at least the 1/3 of uniaxial stress (the gripped face z = L
  // cannot contract, which adds lateral tension).
  EXPECT_GT(triax_last, num(d, "uniaxial_tension.triaxiality_min"));
  EXPECT_LT(max_rel, num(d, "uniaxial_tension.damage_tolerance"));
  ASSERT_TRUE(converted) << "the element did not fail by t = " << sim.time();
  EXPECT_GE(sim.state().hist.damage[0], 1.0);
  EXPECT_EQ(sim.elements().criterion[0], static_cast<std::uint8_t>(frag::Criterion::damage));
  ASSERT_EQ(sim.particles().n, 1u);
  EXPECT_DOUBLE_EQ(sim.particles().mass[0], sim.elements().mass[0]);
  EXPECT_EQ(sim.particles().source_element[0], 0);
}

// The tool's run: Weibull factors in the snapshots equal weibull_factors() for
// the scene's seed; a run stopped after a checkpoint with particles present
// and resumed gives the same run file.
TEST(Fracture, WeibullFactorsInTheRunFileAndRestartWithParticles) {
  const fs::path dir = fs::temp_directory_path() / ("solver_fracture_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  frag::set_quiet(true);
  frag::Mesh mesh = solver_test::plate_on_charge(8, 8, 12, 4e-3, 4e-3, 6e-3, 2e-3);
  const std::string scene_path = std::string(SOLVER_TEST_DATA) + "/fracture_scene.toml";
  const frag::Scene scene = frag::Scene::load(scene_path);
  frag::RunRecord rec;
  rec.program = "solver";
  rec.scene_text = scene.text();
  rec.scene_source = scene.source();
  RunOptions a;
  a.input = scene_path;
  a.output = (dir / "a.h5").string();
  a.quiet = true;
  run(mesh, scene, rec, a);
  RunOptions b = a;
  b.output = (dir / "b.h5").string();
  b.stop_after = 0.9e-6;
  EXPECT_TRUE(run(mesh, scene, rec, b).stopped);
  b.stop_after = -1;
  b.restart = true;
  run(mesh, scene, rec, b);

  auto fa = frag::h5::File::open_read(a.output);
  auto fb = frag::h5::File::open_read(b.output);
  const frag::Mesh ma = frag::read_mesh(fa.open_group("mesh"));
  const auto la = frag::list_snapshots(fa);
  ASSERT_GE(la.size(), 2u);
  // Weibull factors for the seed, drawn by the library from the scene's keys.
  const frag::Section& f = scene.section("fracture");
  frag::fracture::WeibullParams wp;
  wp.shape = f.number("weibull_shape");
  wp.scale = f.number("weibull_scale");
  wp.cutoff = f.number("weibull_cutoff");
  wp.volume_scaling = f.boolean("weibull_volume_scaling");
  wp.reference_volume = f.number("weibull_reference_volume");
  std::vector<double> expect(ma.num_elements());
  frag::fracture::weibull_factors(wp, static_cast<std::uint64_t>(scene.seed()), ma.elem_id, ma.volume,
                                  static_cast<std::int64_t>(ma.num_elements()), expect);
  std::size_t particles_last = 0, particles_mid = 0;
  for (std::size_t k = 0; k < la.size(); ++k) {
    const auto s1 = frag::read_snapshot(fa, k, ma), s2 = frag::read_snapshot(fb, k, ma);
    EXPECT_TRUE(same_bits(s1.fracture_factor, expect)) << "snapshot " << k;
    EXPECT_TRUE(same_bits(s1.x, s2.x)) << "snapshot " << k;
    EXPECT_TRUE(same_bits(s1.damage, s2.damage)) << "snapshot " << k;
    EXPECT_EQ(s1.status, s2.status) << "snapshot " << k;
    EXPECT_TRUE(same_bits(s1.particles.x, s2.particles.x)) << "snapshot " << k;
    EXPECT_TRUE(same_bits(s1.particles.internal_energy, s2.particles.internal_energy)) << "snapshot " << k;
    EXPECT_EQ(s1.particles.source_element, s2.particles.source_element);
    std::size_t conv = 0;
    for (auto st : s1.status) conv += st;
    EXPECT_EQ(conv, s1.particles.size());
    if (k == 1) particles_mid = s1.particles.size();
    particles_last = s1.particles.size();
  }
  std::printf("fracture scene: %zu particles at the middle snapshot, %zu at the end\n", particles_mid, particles_last);
  EXPECT_GT(particles_mid, 0u);  // particles existed before the checkpoint the restart used
  const auto ha = frag::read_run_history(fa), hb = frag::read_run_history(fb);
  ASSERT_EQ(ha.size(), hb.size());
  for (std::size_t c = 0; c < ha.size(); ++c) EXPECT_TRUE(same_bits(ha[c].values, hb[c].values)) << ha[c].name;
  // The XDMF shows the particles as a point set beside the mesh, at the last
  // snapshot with the count the run file holds.
  {
    std::ifstream in(dir / "a.xmf");
    const std::string x((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(x.find("CollectionType=\"Spatial\""), std::string::npos);
    EXPECT_NE(x.find("<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(particles_last) + "\""),
              std::string::npos);
    EXPECT_NE(x.find("a.h5:/snapshots/"), std::string::npos);
    EXPECT_NE(x.find("/particles/position</DataItem>"), std::string::npos);
  }
  fs::remove_all(dir);
}
