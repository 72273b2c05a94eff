// Stability of cracks along faces (issue #14, "What must hold": every node of
// an element splitting in one cycle, a node shared by eight failed elements,
// a one-element fragment spinning, a crack reaching a symmetry plane in plane
// strain, a crack reaching the axis in axisymmetry, a crack along a symmetry
// plane, a sliver fragment). Each runs a tiny mesh
// through its corner case to a finished run with finite fields, the mass
// unchanged and, where no boundary acts, the momentum conserved to 1e-12 of
// sum m |v|; never a NaN or a hang (every run is a bounded number of cycles).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "solver_test_util.h"

using namespace frag::solver;
using solver_test::Totals;
using solver_test::totals;

namespace {

Params faces_params(double fracture_energy) {
  Params prm;
  prm.fracture.enabled = true;
  prm.fracture.mode = FractureMode::faces;
  prm.fracture.crack.face_weibull = false;
  prm.fracture.crack.fracture_energy = fracture_energy;
  return prm;
}

// Every nodal and element field the cycle carries is finite, and so is every energy term.
void expect_finite(const Simulation& s) {
  auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  EXPECT_TRUE(finite(s.nodes().x)) << "positions";
  EXPECT_TRUE(finite(s.nodes().v)) << "velocities";
  EXPECT_TRUE(finite(s.nodes().mass)) << "nodal masses";
  const ElementState& st = s.state();
  for (const auto* v : {&st.vol, &st.s, &st.p, &st.q, &st.e, &st.c, &st.d}) EXPECT_TRUE(finite(*v));
  const Energy& e = s.energy();
  for (double x : {e.kinetic, e.internal, e.hourglass, e.cohesive, e.cohesive_dissipated, e.error})
    EXPECT_TRUE(std::isfinite(x));
  for (const auto& p : s.crack().pair_state) EXPECT_TRUE(std::isfinite(p.delta_max) && std::isfinite(p.sigma_c));
}

// Runs at most `cycles` cycles towards t_end; returns the time reached.
double run_bounded(Simulation& s, double t_end, int cycles) {
  for (int i = 0; i < cycles && s.time() < t_end; ++i) s.step(t_end);
  return s.time();
}

// Mass unchanged; momentum components `free` (no boundary acts along them) conserved.
void expect_conserved(const Totals& before, const Totals& after, std::array<bool, 3> free = {true, true, true}) {
  EXPECT_NEAR(after.mass, before.mass, 1e-12 * before.mass);
  const double scale = std::max(before.abs_mom, after.abs_mom);
  for (int c = 0; c < 3; ++c) {
    if (free[static_cast<std::size_t>(c)]) {
      EXPECT_NEAR(after.mom[c], before.mom[c], 1e-12 * scale) << "component " << c;
    }
  }
}

std::vector<double> random_velocities(const frag::Mesh& m, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  std::vector<double> v(3 * m.num_nodes());
  for (auto& x : v) x = u(rng);
  if (m.type == frag::ElementType::quad4)
    for (std::size_t i = 0; i < m.num_nodes(); ++i) v[3 * i + 2] = 0.0;
  return v;
}

// The faces of element e that are in the table (its interior faces).
std::vector<std::int32_t> faces_of(const Simulation& s, std::size_t e) {
  const auto& t = s.crack().table;
  std::vector<std::int32_t> out;
  for (int f = 0; f < t.fpe; ++f)
    if (const auto i = t.face_of[static_cast<std::size_t>(t.fpe) * e + static_cast<std::size_t>(f)]; i >= 0) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

// Elements that use node i.
std::size_t users(const Simulation& s, std::int32_t i) {
  return static_cast<std::size_t>(std::count(s.elements().conn.begin(), s.elements().conn.end(), i));
}

// A 4 x 4 block of side L whose halves above and below y (or z) = L/2 move
// apart at +-u; its faces-mode set-up (G_c 100 J/m^2).
SolverSetup pulled_apart(const frag::Mesh& m, double L, double u) {
  SolverSetup su = solver_test::setup_for(m, faces_params(100));
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double y = m.x[3 * i + 1];
    su.initial_velocity[3 * i + 1] = y > L / 2 + 1e-12 ? u : (y < L / 2 - 1e-12 ? -u : 0.0);
  }
  return su;
}

// After three cycles, breaks the row of four faces at y = L/2 (five nodes
// split); returns the totals just before.
Totals crack_middle_row(Simulation& sim, double L) {
  const std::vector<std::int32_t> row = solver_test::faces_on_line(sim, 1, L / 2);
  EXPECT_EQ(row.size(), 4u);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  const Totals before = totals(sim);
  sim.crack_now(row);
  EXPECT_EQ(sim.crack().nodes_added, 5u);  // the five nodes of the row, the one on the plane or axis included
  return before;
}

}  // namespace

// The centre element of a 3 x 3 x 3 block (and of a 3 x 3 plane-strain
// block) loses all its faces in one call: every one of its nodes splits in
// the same cycle and the element is a piece of its own. No boundary acts:
// mass and momentum are conserved through the split and the run after it.
TEST(CrackStability, EveryNodeOfAnElementSplitsInOneCycle) {
  for (const bool plane : {false, true}) {
    SCOPED_TRACE(plane ? "plane strain" : "hexahedra");
    frag::Mesh m = plane ? solver_test::make_quad_box(frag::MeshDomain::plane_strain, 3, 3, 0.0, 3e-3, 3e-3, {"armco_iron"})
                         : solver_test::make_box(3, 3, 3, 3e-3, 3e-3, 3e-3, {"armco_iron"});
    SolverSetup su = solver_test::setup_for(m, faces_params(500));
    su.initial_velocity = random_velocities(m, 30, 5);
    Simulation sim(m, su);
    const std::size_t centre = plane ? 4 : 13;
    const auto f = faces_of(sim, centre);
    ASSERT_EQ(f.size(), plane ? 4u : 6u);
    for (int i = 0; i < 3; ++i) sim.step(1.0);
    const Totals before = totals(sim);
    sim.crack_now(f);
    const std::size_t npe = static_cast<std::size_t>(sim.elements().npe);
    EXPECT_EQ(sim.crack().nodes_added, npe);  // each of its corners once
    for (std::size_t a = 0; a < npe; ++a) EXPECT_EQ(users(sim, sim.elements().conn[npe * centre + a]), 1u);
    const Totals split = totals(sim);
    expect_conserved(before, split);
    EXPECT_NEAR(split.kinetic, before.kinetic, 1e-14 * before.kinetic);
    const double t_end = sim.time() + 20e-6;
    EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
    expect_finite(sim);
    expect_conserved(before, totals(sim));
  }
}

// A node shared by eight failed elements: a free 2 x 2 x 2 block with every
// interior face broken in one call, its pieces thrown about at random (some
// towards each other, into the closing penalty). The centre node has eight
// copies; the run finishes finite with mass and momentum conserved.
TEST(CrackStability, NodeSharedByEightFailedElementsFreeBlock) {
  frag::Mesh m = solver_test::make_box(2, 2, 2, 2e-3, 2e-3, 2e-3, {"armco_iron"});
  SolverSetup su = solver_test::setup_for(m, faces_params(200));
  su.initial_velocity = random_velocities(m, 40, 9);
  Simulation sim(m, su);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  std::vector<std::int32_t> all(sim.crack().table.size());
  for (std::size_t f = 0; f < all.size(); ++f) all[f] = static_cast<std::int32_t>(f);
  const Totals before = totals(sim);
  sim.crack_now(all);
  ASSERT_EQ(sim.nodes().size(), 64u);  // eight separate hexahedra
  for (std::int32_t i = 0; i < 64; ++i) EXPECT_EQ(users(sim, i), 1u);
  const double t_end = sim.time() + 20e-6;
  EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
  expect_finite(sim);
  expect_conserved(before, totals(sim));
}

// A one-element fragment spinning: the end element of a free 3 x 1 x 1 bar
// breaks off at t = 0 and spins about the z axis (in the plane of its broken
// face) at 1e5 rad/s while it leaves at 50 m/s (the bar's nodes on the crack
// start with it, then split: the bar takes the kick). It turns more than
// once, so its crack face turns away from the bar and back. The run finishes
// finite, mass and momentum conserved. (Before the fix the closing penalty
// of its node pairs, acting across the gap on a mid-surface turned inside
// out at half a turn, threw it into a tangle at 32 us. Its energy balance is
// not asserted: it ends at an error of 3.7%, not broken down; a lone
// hexahedron in free flight keeps its energy, test_lone_element.cpp.)
TEST(CrackStability, OneElementFragmentSpinning) {
  const double h = 1e-3, omega = 1e5, v0 = 50;
  frag::Mesh m = solver_test::make_box(3, 1, 1, 3 * h, h, h, {"armco_iron"});
  SolverSetup su = solver_test::setup_for(m, faces_params(100));
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    if (m.x[3 * i] > h + 1e-12) continue;  // the rest of the bar at rest
    const double x = m.x[3 * i] - 0.5 * h, y = m.x[3 * i + 1] - 0.5 * h;  // from the element's axis
    su.initial_velocity[3 * i] = -v0 - omega * y;
    su.initial_velocity[3 * i + 1] = omega * x;
  }
  Simulation sim(m, su);
  const auto f = faces_of(sim, 0);
  ASSERT_EQ(f.size(), 1u);
  const Totals before = totals(sim);
  sim.crack_now(f);
  ASSERT_EQ(sim.crack().nodes_added, 4u);
  // edge 0-1 of element 0: its direction tells the angle turned
  const auto& conn = sim.elements().conn;
  const auto n0 = static_cast<std::size_t>(conn[0]), n1 = static_cast<std::size_t>(conn[1]);
  double turned = 0, last = 0;
  const double t_end = 1.5 * 2 * M_PI / omega;
  for (int i = 0; i < 20000 && sim.time() < t_end; ++i) {
    sim.step(t_end);
    const double a = std::atan2(sim.nodes().x[3 * n1 + 1] - sim.nodes().x[3 * n0 + 1],
                                sim.nodes().x[3 * n1] - sim.nodes().x[3 * n0]);
    double d = a - last;
    if (d > M_PI) d -= 2 * M_PI;
    if (d < -M_PI) d += 2 * M_PI;
    turned += d;
    last = a;
  }
  EXPECT_GE(sim.time(), t_end);
  expect_finite(sim);
  EXPECT_GT(turned, 2 * M_PI);  // it spun more than once
  expect_conserved(before, totals(sim));
}

// A crack reaching a symmetry plane in plane strain. A 4 x 4 block with the plane x = 0:
// the row of edges y = 2 mm breaks across the whole width, so the node on
// the plane splits too, and the halves are pulled apart. Both copies stay on
// the plane (no x velocity), the run finishes finite, mass and the
// y momentum (along the plane: no boundary acts along it) conserved.
TEST(CrackStability, CrackReachingASymmetryPlaneInPlaneStrain) {
  const double L = 4e-3, u = 20;
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::plane_strain, 4, 4, 0.0, L, L, {"armco_iron"});
  SolverSetup su = pulled_apart(m, L, u);
  su.boundaries = {solver_test::bc(m, "xmin")};
  Simulation sim(m, su);
  const Totals before = crack_middle_row(sim, L);
  const double t_end = sim.time() + 20e-6;
  EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
  expect_finite(sim);
  expect_conserved(before, totals(sim), {false, true, false});
  std::size_t on_plane = 0;
  for (std::size_t i = 0; i < sim.nodes().size(); ++i)
    if (std::fabs(sim.nodes().x[3 * i]) < 1e-12) {
      ++on_plane;
      EXPECT_EQ(sim.nodes().v[3 * i], 0.0) << "node " << i;
    }
  EXPECT_EQ(on_plane, 6u);  // the five of the plane and the copy
  // The two halves separated: every pair past its critical opening.
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);
}

// A crack reaching the axis: the same 4 x 4 block as an axisymmetric section,
// r from 0 (the axis) to 4 mm; the ring edges z = 2 mm break across the
// whole radius, the node on the axis included, and the halves are pulled
// apart along z. The split conserves the ring mass and momentum; the run
// finishes finite with the ring mass unchanged (the area-weighted scheme
// conserves no momentum exactly: its hoop terms are not equal and
// opposite); the nodes on the axis, the copy included, stay on it (r >= 0);
// the halves come apart.
TEST(CrackStability, CrackReachingTheAxis) {
  const double L = 4e-3, u = 20;
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::axisymmetric, 4, 4, 0.0, L, L, {"armco_iron"});
  Simulation sim(m, pulled_apart(m, L, u));
  const Totals before = crack_middle_row(sim, L);
  expect_conserved(before, totals(sim));
  const double t_end = sim.time() + 20e-6;
  EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
  expect_finite(sim);
  expect_conserved(before, totals(sim), {false, false, false});
  std::size_t on_axis = 0;
  for (std::size_t i = 0; i < sim.nodes().size(); ++i) {
    EXPECT_GE(sim.nodes().x[3 * i], -1e-12) << "node " << i << " crossed the axis";
    if (std::fabs(sim.nodes().x[3 * i]) < 1e-9) ++on_axis;
  }
  EXPECT_EQ(on_axis, 6u);  // the five of the axis and the copy
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);
}

// A crack along a symmetry plane: a block pulled away from its plane x = 0
// (uniaxial strain, v_x growing with x) whose iron fails at 1% plastic
// strain, so that faces break by the criterion of the cycle. The faces in
// the plane are boundary faces, not in the face table, and never open (a
// crack there would be between the block and its mirror image); the faces
// normal to x inside break. Every node on the plane, copies included, keeps
// v_x = 0; the run finishes finite, mass and the y, z momentum conserved.
TEST(CrackStability, CrackAlongASymmetryPlane) {
  const double L = 4e-3, rate = 2e4;
  frag::Mesh m = solver_test::make_box(4, 2, 2, L, L / 2, L / 2, {"armco_iron"});
  Params prm = faces_params(100);
  prm.fracture.crack.one_face_per_element = false;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.models[0].damage.D1 = 0.01;
  su.models[0].damage.D2 = su.models[0].damage.D3 = su.models[0].damage.D4 = su.models[0].damage.D5 = 0.0;
  su.boundaries = {solver_test::bc(m, "xmin")};
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) su.initial_velocity[3 * i] = rate * m.x[3 * i];
  Simulation sim(m, su);
  {
    const auto& t = sim.crack().table;
    std::int32_t ids[4];
    for (std::size_t i = 0; i < t.size(); ++i) {
      frag::fracture::face_nodes(t, sim.elements().conn, static_cast<std::int32_t>(i), 0, ids);
      bool in_plane = true;
      for (int k = 0; k < 4; ++k) in_plane = in_plane && sim.nodes().x[3 * static_cast<std::size_t>(ids[k])] < 1e-12;
      EXPECT_FALSE(in_plane) << "face " << i << " of the table lies in the symmetry plane";
    }
  }
  const Totals before = totals(sim);
  const double t_end = 10e-6;
  EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
  expect_finite(sim);
  EXPECT_GT(sim.crack().faces_broken, 0u);
  EXPECT_GT(sim.crack().nodes_added, 0u);
  expect_conserved(before, totals(sim), {false, true, true});
  std::size_t on_plane = 0;
  for (std::size_t i = 0; i < sim.nodes().size(); ++i)
    if (sim.nodes().x[3 * i] == 0.0) {
      ++on_plane;
      EXPECT_EQ(sim.nodes().v[3 * i], 0.0) << "node " << i;
    }
  EXPECT_GE(on_plane, 9u);  // the plane's nodes, and the copies of those on cracks reaching it
}

// A sliver fragment: the middle element of a free 3 x 1 x 1 bar is 20 um
// thick (aspect ratio 50) and both its faces break, so it is a piece of its
// own, a thin plate between two cubes, all thrown about at random (the
// sliver sets the step; the closing penalty acts on it from both sides).
// The run finishes finite, mass and momentum conserved.
TEST(CrackStability, SliverFragment) {
  const double h = 1e-3, t = 20e-6;
  frag::Mesh m = solver_test::make_box(3, 1, 1, 3 * h, h, h, {"armco_iron"});
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    double& x = m.x[3 * i];
    if (x > 1.5 * h) x = x - h + t;  // the nodes at 2h and 3h: the middle element t thick
  }
  const double rho = frag::MaterialLibrary::builtin().get("armco_iron").density;
  for (std::size_t e = 0; e < 3; ++e) {
    m.volume[e] = (e == 1 ? t : h) * h * h;
    m.mass[e] = rho * m.volume[e];
  }
  m.aspect_ratio[1] = h / t;
  SolverSetup su = solver_test::setup_for(m, faces_params(50));
  su.initial_velocity = random_velocities(m, 20, 13);
  Simulation sim(m, su);
  const auto f = faces_of(sim, 1);
  ASSERT_EQ(f.size(), 2u);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  const Totals before = totals(sim);
  sim.crack_now(f);
  EXPECT_EQ(sim.crack().nodes_added, 8u);  // the sliver's eight nodes
  const double t_end = sim.time() + 10e-6;
  EXPECT_GE(run_bounded(sim, t_end, 20000), t_end);
  expect_finite(sim);
  expect_conserved(before, totals(sim));
}
