// Same results on 1 and 2 threads, and after a restart, bit for bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <filesystem>

#include "frag/h5.h"
#include "solver_test_util.h"

using namespace frag::solver;
using solver_test::num;

namespace {

struct Block {
  frag::Mesh mesh;
  SolverSetup setup;
  int cycles = 0, restart_after = 0;
  int convert_after = 0;               // cycle at which `convert` converts (SPH blocks)
  std::vector<std::int32_t> convert;   // elements converted then (empty: none)
};

// axi: the same problem in axisymmetry (issue #8): a charge below an iron
// plug in (r, z), lit on the axis, the axis and z = 0 held, with more
// elements than kParallelMin so that the loops run on both threads.
// sph: with fracture on and SPH particles (issues #4, #8): the elements of
// the plug above the charge within conversion_radius of the axis convert after
// convert_after cycles (Simulation::convert_now), so that the particles are
// struck by the products and press on the mesh through the contact.
Block make_block(HourglassForm form, bool axi = false, bool sph = false) {
  const auto d = solver_test::load_data("determinism.toml");
  const int n = static_cast<int>(num(d, axi ? "cells_2d" : "cells"));
  const double L = num(d, axi ? "size_2d" : "size"), hc = num(d, "charge_height");
  Block b;
  b.mesh = axi ? solver_test::make_quad_box(frag::MeshDomain::axisymmetric, n, n, 0.0, L, L,
                                            {"armco_iron", "composition_b"},
                                            [&](double, double z) { return z < hc ? 1 : 0; })
               : solver_test::make_box(n, n, n, L, L, L, {"armco_iron", "composition_b"},
                                       [&](double, double, double z) { return z < hc ? 1 : 0; });
  Params prm;
  prm.hourglass_form = form;
  prm.initiation_point = {0, 0, 0};
  if (sph) {
    prm.fracture.enabled = true;
    prm.fracture.convert_on_damage = false;
    prm.fracture.particle_motion = ParticleMotion::sph;
  }
  b.setup = solver_test::setup_for(b.mesh, prm);
  b.setup.boundaries = {solver_test::bc(b.mesh, axi ? "axis" : "xmin"), solver_test::bc(b.mesh, "ymin")};
  b.cycles = static_cast<int>(num(d, "cycles"));
  b.restart_after = static_cast<int>(num(d, "restart_after"));
  if (sph) {
    b.convert_after = static_cast<int>(num(d, "convert_after"));
    const double rc = num(d, "conversion_radius"), zc = num(d, "conversion_height");
    const std::size_t npe = static_cast<std::size_t>(b.mesh.npe());
    for (std::size_t e = 0; e < b.mesh.num_elements(); ++e) {
      double c[3] = {0, 0, 0};
      for (std::size_t k = 0; k < npe; ++k)
        for (int j = 0; j < 3; ++j) c[j] += b.mesh.x[3 * static_cast<std::size_t>(b.mesh.conn[npe * e + k]) + j] / npe;
      const double z = axi ? c[1] : c[2], r = axi ? c[0] : std::hypot(c[0], c[1]);
      if (b.mesh.material[e] == 0 && z < hc + zc && r < rc) b.convert.push_back(static_cast<std::int32_t>(e));
    }
  }
  return b;
}

// Cycles n times; with Block::convert, converts those elements once cycle
// convert_after is reached.
void run_cycles(Simulation& s, int n, const Block* b = nullptr) {
  for (int i = 0; i < n; ++i) {
    if (b && !b->convert.empty() && s.cycle() == b->convert_after) s.convert_now(b->convert, frag::Criterion::skew);
    s.step(1.0);
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_identical(const Simulation& a, const Simulation& b) {
  EXPECT_EQ(a.cycle(), b.cycle());
  EXPECT_EQ(std::memcmp(&a.energy(), &b.energy(), sizeof(Energy)), 0) << "energies differ";
  double t1 = a.time(), t2 = b.time();
  EXPECT_EQ(std::memcmp(&t1, &t2, sizeof t1), 0);
  EXPECT_TRUE(same_bits(a.nodes().x, b.nodes().x)) << "positions differ";
  EXPECT_TRUE(same_bits(a.nodes().v, b.nodes().v)) << "velocities differ";
  const auto &sa = a.state(), &sb = b.state();
  EXPECT_TRUE(same_bits(sa.s, sb.s)) << "stress differs";
  EXPECT_TRUE(same_bits(sa.p, sb.p)) << "pressure differs";
  EXPECT_TRUE(same_bits(sa.e, sb.e)) << "energy differs";
  EXPECT_TRUE(same_bits(sa.hg, sb.hg)) << "hourglass forces differ";
  EXPECT_TRUE(same_bits(sa.hist.eps_p, sb.hist.eps_p)) << "plastic strain differs";
  EXPECT_TRUE(same_bits(sa.hist.temperature, sb.hist.temperature)) << "temperature differs";
  EXPECT_TRUE(same_bits(sa.hist.burn_fraction, sb.hist.burn_fraction)) << "burn fraction differs";
  const auto &pa = a.particles(), &pb = b.particles();
  EXPECT_EQ(pa.n, pb.n);
  EXPECT_TRUE(same_bits(pa.position, pb.position)) << "particle positions differ";
  EXPECT_TRUE(same_bits(pa.velocity, pb.velocity)) << "particle velocities differ";
  EXPECT_TRUE(same_bits(pa.density, pb.density)) << "particle densities differ";
  EXPECT_TRUE(same_bits(pa.internal_energy, pb.internal_energy)) << "particle energies differ";
  EXPECT_TRUE(same_bits(pa.h, pb.h)) << "particle smoothing lengths differ";
  EXPECT_TRUE(same_bits(a.contact().node_force, b.contact().node_force)) << "contact reactions differ";
}

}  // namespace

static void check_threads(Block b) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  Simulation s1(b.mesh, b.setup);
  run_cycles(s1, b.cycles, &b);
  omp_set_num_threads(2);
  Simulation s2(b.mesh, b.setup);
  run_cycles(s2, b.cycles, &b);
  omp_set_num_threads(saved);
  if (!b.convert.empty()) {
    EXPECT_EQ(s1.particles().n, b.convert.size());
    EXPECT_GT(s1.contact().state.contacts, 0u) << "no particle touches the mesh";
    std::printf("determinism with %zu SPH particles: %zu in contact at the end\n", s1.particles().n,
                s1.contact().state.contacts);
  }
  // The problem did something: the charge burnt and the iron yields.
  EXPECT_GT(s1.energy().released, 0);
  double maxeps = 0;
  for (double e : s1.state().hist.eps_p) maxeps = std::max(maxeps, e);
  EXPECT_GT(maxeps, 0);
  std::printf("determinism: t = %.3f us, released %.4g J, max eps_p %.3g, energy error %.2e\n", s1.time() * 1e6,
              s1.energy().released, maxeps, s1.energy().error);
  expect_identical(s1, s2);
}

// Faces mode (issue #14): an iron block (the block's cells, above the serial
// threshold for elements, faces and nodes) stretched along x from its plane
// x = 0, with per-face flaws and a damage that fails at 1% plastic strain,
// so that faces break by the criterion of the cycle and nodes split on both
// thread counts. Everything the cycle carries must agree bit for bit: the
// state above and the split mesh (node ids, connectivity, constraints) with
// the crack state (broken faces, node pairs and their cohesive states).
Block make_faces_block() {
  const auto d = solver_test::load_data("determinism.toml");
  const int n = static_cast<int>(num(d, "cells"));
  const double L = num(d, "size"), rate = num(d, "faces_stretch_rate");
  Block b;
  b.mesh = solver_test::make_box(n, n, n, L, L, L, {"armco_iron"});
  Params prm;
  prm.fracture.enabled = true;
  prm.fracture.mode = FractureMode::faces;
  prm.fracture.crack.fracture_energy = num(d, "faces_fracture_energy");
  b.setup = solver_test::setup_for(b.mesh, prm);
  b.setup.seed = 17;
  auto& dm = b.setup.models[0].damage;
  dm.D1 = num(d, "faces_failure_strain");
  dm.D2 = dm.D3 = dm.D4 = dm.D5 = 0.0;
  b.setup.boundaries = {solver_test::bc(b.mesh, "xmin")};
  b.setup.initial_velocity.assign(3 * b.mesh.num_nodes(), 0.0);
  for (std::size_t i = 0; i < b.mesh.num_nodes(); ++i) b.setup.initial_velocity[3 * i] = rate * b.mesh.x[3 * i];
  b.cycles = static_cast<int>(num(d, "cycles"));
  b.restart_after = static_cast<int>(num(d, "restart_after"));
  return b;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_identical_cracks(const Simulation& a, const Simulation& b) {
  EXPECT_TRUE(same_bytes(a.nodes().id, b.nodes().id)) << "node ids differ";
  EXPECT_TRUE(same_bytes(a.nodes().mass, b.nodes().mass)) << "nodal masses differ";
  EXPECT_TRUE(same_bytes(a.elements().conn, b.elements().conn)) << "connectivity differs";
  const CrackPhase &ca = a.crack(), &cb = b.crack();
  EXPECT_TRUE(same_bytes(ca.broken, cb.broken)) << "broken faces differ";
  EXPECT_TRUE(same_bytes(ca.traction, cb.traction)) << "face tractions differ";
  EXPECT_TRUE(same_bytes(ca.pair_face, cb.pair_face)) << "pairs differ";
  EXPECT_TRUE(same_bytes(ca.pair_na, cb.pair_na) && same_bytes(ca.pair_nb, cb.pair_nb)) << "pair nodes differ";
  EXPECT_TRUE(same_bytes(ca.pair_open, cb.pair_open) && same_bytes(ca.waiting, cb.waiting)) << "open pairs differ";
  EXPECT_TRUE(same_bytes(ca.pair_area, cb.pair_area) && same_bytes(ca.pair_t0, cb.pair_t0) &&
              same_bytes(ca.pair_stiffness, cb.pair_stiffness))
      << "pair areas, tractions or stiffnesses differ";
  EXPECT_TRUE(same_bytes(ca.pair_state, cb.pair_state)) << "cohesive states differ";
  EXPECT_EQ(ca.nodes_added, cb.nodes_added);
  EXPECT_EQ(ca.pairs_open, cb.pairs_open);
  EXPECT_EQ(std::memcmp(&ca.max_unloading_ratio, &cb.max_unloading_ratio, sizeof(double)), 0);
}

TEST(Determinism, FacesModeOneAndTwoThreadsGiveIdenticalResults) {
  const Block b = make_faces_block();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  Simulation s1(b.mesh, b.setup);
  run_cycles(s1, b.cycles);
  omp_set_num_threads(2);
  Simulation s2(b.mesh, b.setup);
  run_cycles(s2, b.cycles);
  omp_set_num_threads(saved);
  // The run did what the test is about: faces broke and nodes split, on more
  // entities than the serial threshold.
  EXPECT_GT(s1.crack().faces_broken, 0u);
  EXPECT_GT(s1.crack().nodes_added, 0u);
  EXPECT_GT(static_cast<long long>(s1.crack().table.size()), kParallelMin);
  EXPECT_EQ(s1.conversions(), 0u);
  std::printf("faces determinism: t = %.3f us, %zu faces broken, %zu nodes added, %zu pairs open\n", s1.time() * 1e6,
              s1.crack().faces_broken, s1.crack().nodes_added, s1.crack().pairs_open);
  expect_identical(s1, s2);
  expect_identical_cracks(s1, s2);
}

TEST(Determinism, OneAndTwoThreadsGiveIdenticalResults) { check_threads(make_block(HourglassForm::viscous)); }
TEST(Determinism, AxisymmetricOneAndTwoThreadsGiveIdenticalResults) {
  check_threads(make_block(HourglassForm::viscous, true));
}

TEST(Determinism, AxisymmetricSphOneAndTwoThreadsGiveIdenticalResults) {
  check_threads(make_block(HourglassForm::viscous, true, true));
}

static void check_restart(Block b) {
  Simulation whole(b.mesh, b.setup);
  run_cycles(whole, b.cycles, &b);

  const auto path = std::filesystem::temp_directory_path() / ("solver_restart_test_" + std::to_string(::getpid()) + ".h5");
  {
    Simulation first(b.mesh, b.setup);
    run_cycles(first, b.restart_after, &b);
    auto f = frag::h5::File::create(path.string());
    first.write_checkpoint(f.create_group("checkpoint"));
  }
  Simulation resumed(b.mesh, b.setup);
  {
    auto f = frag::h5::File::open_read(path.string());
    resumed.read_checkpoint(f.open_group("checkpoint"));
  }
  std::filesystem::remove(path);
  for (int i = b.restart_after; i < b.cycles; ++i) resumed.step(1.0);  // (converted before the restart)
  expect_identical(whole, resumed);
}

TEST(Restart, StoppedAndResumedEqualsUninterrupted) { check_restart(make_block(HourglassForm::stiffness)); }
TEST(Restart, AxisymmetricStoppedAndResumedEqualsUninterrupted) {
  check_restart(make_block(HourglassForm::stiffness, true));
}
TEST(Restart, AxisymmetricSphStoppedAndResumedEqualsUninterrupted) {
  check_restart(make_block(HourglassForm::stiffness, true, true));
}

// Faces mode: a checkpoint taken after nodes have split, read into a
// simulation built from the conforming mesh, continues bit for bit while
// more faces break (the in-memory state; test_restart.cpp compares the run files).
TEST(Restart, FacesModeStoppedAndResumedEqualsUninterrupted) {
  const Block b = make_faces_block();
  Simulation whole(b.mesh, b.setup);
  run_cycles(whole, b.cycles);
  const auto path = std::filesystem::temp_directory_path() / ("solver_restart_faces_" + std::to_string(::getpid()) + ".h5");
  std::size_t nodes_at_checkpoint = 0;
  {
    Simulation first(b.mesh, b.setup);
    run_cycles(first, b.restart_after);
    nodes_at_checkpoint = first.nodes().size();
    auto f = frag::h5::File::create(path.string());
    first.write_checkpoint(f.create_group("checkpoint"));
  }
  Simulation resumed(b.mesh, b.setup);
  {
    auto f = frag::h5::File::open_read(path.string());
    resumed.read_checkpoint(f.open_group("checkpoint"));
  }
  std::filesystem::remove(path);
  EXPECT_EQ(resumed.nodes().size(), nodes_at_checkpoint);
  run_cycles(resumed, b.cycles - b.restart_after);
  // Nodes had split before the checkpoint, and more split after it.
  EXPECT_GT(nodes_at_checkpoint, b.mesh.num_nodes());
  EXPECT_GT(whole.nodes().size(), nodes_at_checkpoint);
  expect_identical(whole, resumed);
  expect_identical_cracks(whole, resumed);
}
