// Cracks along faces in the solver ([fracture] mode = "faces"; solver/crack_phase.h,
// docs/physics.md "Cracks along faces"): splitting conserves mass, momentum
// and kinetic energy; a bar pulled apart dissipates G_c per crack area and
// the energy balance closes with the cohesive term; the cohesive force acts
// on the crack's current area; the closing penalty lets go of sides that no
// longer face each other; a crack that closes again
// does not interpenetrate; 1 and 2 threads agree bit for bit; a node shared
// by eight failed elements, cracks meeting symmetry planes, finish finite.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "frag/scene.h"
#include "solver/crack_phase.h"
#include "solver/driver.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

Params faces_params() {
  Params prm;
  prm.fracture.enabled = true;
  prm.fracture.mode = FractureMode::faces;
  prm.fracture.crack.face_weibull = false;
  return prm;
}

using solver_test::Totals;
using solver_test::totals;

bool all_finite(const Simulation& s) {
  for (double x : s.nodes().x)
    if (!std::isfinite(x)) return false;
  for (double v : s.nodes().v)
    if (!std::isfinite(v)) return false;
  for (double p : s.state().p)
    if (!std::isfinite(p)) return false;
  return std::isfinite(s.energy().total());
}

// Faces of the table whose normal is along `axis` and whose centroid lies at `value` (the initial mesh).
std::vector<std::int32_t> faces_on_plane(const Simulation& s, int axis, double value) {
  const auto& t = s.crack().table;
  std::vector<std::int32_t> out;
  std::int32_t ids[4];
  for (std::size_t i = 0; i < t.size(); ++i) {
    frag::fracture::face_nodes(t, s.elements().conn, static_cast<std::int32_t>(i), 0, ids);
    bool on = true;
    for (int k = 0; k < 4; ++k) on = on && std::fabs(s.nodes().x[3 * static_cast<std::size_t>(ids[k]) + axis] - value) < 1e-9;
    if (on) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

// A bar along x of n x 1 x 1 elements of size h (length hx along x, h by
// default) with symmetry planes on its four sides (uniaxial strain), armco iron.
frag::Mesh bar(int n, double h, double hx = 0) {
  return solver_test::make_box(n, 1, 1, n * (hx > 0 ? hx : h), h, h, {"armco_iron"});
}

// That bar with G_c = Gc, its two ends pulled apart at 5 m/s each (velocity node sets).
std::unique_ptr<Simulation> pulled_bar(int n, double h, double Gc, double hx = 0) {
  const double v = 5.0;
  frag::Mesh m = bar(n, h, hx);
  for (auto& ns : m.nodesets)
    if (ns.name == "xmin" || ns.name == "xmax") ns.kind = "velocity";
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = Gc;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = solver_test::column_sides(m);
  su.boundaries.push_back(solver_test::bc(m, "xmin", BcKind::velocity, {-v, 0, 0}));
  su.boundaries.push_back(solver_test::bc(m, "xmax", BcKind::velocity, {v, 0, 0}));
  return std::make_unique<Simulation>(m, su);
}

// Whether side b of the first broken face lies towards +x (1) or -x (-1) of
// side a, from the two elements' centroids.
double side_b_along_x(const CrackPhase& c, const Elements& el, const Nodes& nd) {
  const auto f = static_cast<std::size_t>(c.pair_face[0]);
  auto cx = [&](std::size_t e) {
    double s = 0;
    for (int k = 0; k < 8; ++k) s += nd.x[3 * static_cast<std::size_t>(el.conn[8 * e + static_cast<std::size_t>(k)])] / 8;
    return s;
  };
  return cx(static_cast<std::size_t>(c.table.elem[2 * f + 1])) > cx(static_cast<std::size_t>(c.table.elem[2 * f])) ? 1.0 : -1.0;
}

}  // namespace

// (a) Splitting in the solver conserves mass and momentum to 1e-12 and the
// kinetic energy to round-off at the cycle of insertion.
TEST(CrackFaces, SplittingConservesMassMomentumAndKineticEnergy) {
  frag::Mesh m = solver_test::make_box(4, 4, 4, 4e-3, 4e-3, 4e-3, {"armco_iron"});
  SolverSetup su = solver_test::setup_for(m, faces_params());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  su.initial_velocity.resize(3 * m.num_nodes());
  for (auto& v : su.initial_velocity) v = u(rng);
  Simulation sim(m, su);
  // a plane of faces and a second plane crossing it (on the initial mesh)
  std::vector<std::int32_t> f = faces_on_plane(sim, 0, 2e-3);
  for (auto g : faces_on_plane(sim, 1, 1e-3)) f.push_back(g);
  ASSERT_EQ(f.size(), 32u);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  const Totals before = totals(sim);
  sim.crack_now(f);
  const Totals after = totals(sim);
  EXPECT_GT(sim.crack().nodes_added, 0u);
  EXPECT_NEAR(after.mass, before.mass, 1e-12 * before.mass);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(after.mom[c], before.mom[c], 1e-12 * before.abs_mom);
  EXPECT_NEAR(after.kinetic, before.kinetic, 1e-14 * before.kinetic);
  // every node's mass is the sum of its elements' corner shares
  std::vector<double> share(sim.nodes().size(), 0.0);
  for (std::size_t k = 0; k < sim.elements().conn.size(); ++k)
    share[static_cast<std::size_t>(sim.elements().conn[k])] += sim.elements().mass[k / 8] / 8;
  for (std::size_t i = 0; i < share.size(); ++i) EXPECT_NEAR(sim.nodes().mass[i], share[i], 1e-12 * share[i]);
  EXPECT_EQ(sim.nodes().id.size(), sim.nodes().size());
  EXPECT_EQ(sim.nodes().x_prev.size(), 3 * sim.nodes().size());
  for (int i = 0; i < 20; ++i) sim.step(1.0);
  EXPECT_TRUE(all_finite(sim));
}

// (a') Elements that leave the mesh (eroded, or converted to particles) join
// nothing at their nodes: in a 4 x 4 x 4 block, the two columns (1, 2, k) and
// (2, 1, k) leave, and the columns (1, 1, k) and (2, 2, k), which met across
// them only, no longer share the 5 nodes of the edge x = y = 2h: each node
// there gets a copy, though no face is broken. Afterwards every node's
// elements hang together across faces; mass and momentum are unchanged to
// 1e-12, the kinetic energy does not grow, and 1 and 2 threads agree bit for
// bit through the cycles after it.
TEST(CrackFaces, ElementsThatLeaveSplitTheNodesTheyAloneHeld) {
  const double h = 1e-3;
  for (const bool erode : {true, false}) {
    auto run = [&](int threads) {
      const int saved = omp_get_max_threads();
      omp_set_num_threads(threads);
      frag::Mesh m = solver_test::make_box(4, 4, 4, 4 * h, 4 * h, 4 * h, {"armco_iron"});
      Params prm = faces_params();
      prm.fracture.erode_distorted_solids = erode;
      SolverSetup su = solver_test::setup_for(m, prm);
      std::mt19937 rng(5);
      std::uniform_real_distribution<double> u(-20, 20);
      su.initial_velocity.resize(3 * m.num_nodes());
      for (auto& v : su.initial_velocity) v = u(rng);
      auto sim = std::make_unique<Simulation>(m, su);
      for (int i = 0; i < 3; ++i) sim->step(1.0);
      std::vector<std::int32_t> leave;
      for (int k = 0; k < 4; ++k)
        for (const auto& [i, j] : {std::pair{1, 2}, std::pair{2, 1}}) leave.push_back((k * 4 + j) * 4 + i);
      const Totals before = totals(*sim);
      const std::size_t nn0 = sim->nodes().size();
      sim->convert_now(leave, frag::Criterion::skew);
      const Totals after = totals(*sim);
      EXPECT_EQ(sim->nodes().size() - nn0, 5u) << (erode ? "erode" : "particles");
      EXPECT_EQ(sim->particles().n, erode ? 0u : leave.size());
      EXPECT_NEAR(after.mass, before.mass, 1e-12 * before.mass);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(after.mom[c], before.mom[c], 1e-12 * before.abs_mom);
      EXPECT_LE(after.kinetic, before.kinetic * (1 + 1e-14));
      // every node's active elements: one group across shared faces
      const Elements& el = sim->elements();
      std::vector<std::vector<std::size_t>> star(sim->nodes().size());
      for (std::size_t q = 0; q < el.conn.size(); ++q)
        if (!el.status[q / 8]) star[static_cast<std::size_t>(el.conn[q])].push_back(q / 8);
      auto common = [&](std::size_t a, std::size_t b) {
        int n = 0;
        for (int x = 0; x < 8; ++x)
          for (int y = 0; y < 8; ++y) n += el.conn[8 * a + static_cast<std::size_t>(x)] == el.conn[8 * b + static_cast<std::size_t>(y)];
        return n;
      };
      std::size_t cut = 0;
      for (const auto& st : star) {
        if (st.size() < 2) continue;
        std::vector<std::size_t> group(st.size());
        std::iota(group.begin(), group.end(), std::size_t{0});
        for (bool changed = true; changed;) {
          changed = false;
          for (std::size_t a = 0; a < st.size(); ++a)
            for (std::size_t b = 0; b < st.size(); ++b)
              if (group[b] < group[a] && common(st[a], st[b]) >= 4) group[a] = group[b], changed = true;
        }
        cut += std::any_of(group.begin(), group.end(), [](std::size_t g) { return g != 0; });
      }
      EXPECT_EQ(cut, 0u) << "nodes whose active elements meet across no face";
      for (int i = 0; i < 10; ++i) sim->step(1.0);
      EXPECT_TRUE(all_finite(*sim));
      omp_set_num_threads(saved);
      return sim;
    };
    const auto s1 = run(1), s2 = run(2);
    EXPECT_EQ(s1->nodes().id, s2->nodes().id);
    EXPECT_EQ(s1->elements().conn, s2->elements().conn);
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    EXPECT_TRUE(same(s1->nodes().x, s2->nodes().x));
    EXPECT_TRUE(same(s1->nodes().mass, s2->nodes().mass));
  }
}

// (b) A bar pulled apart at constant velocity at both ends, the middle face
// broken once the two waves have met there: the face opens past delta_c and
// the cohesive law dissipates G_c x the crack area; the energy balance with
// the cohesive term closes (without it, it would miss about G_c A).
TEST(CrackFaces, BarPulledApartDissipatesFractureEnergyTimesArea) {
  const int n = 20;
  const double h = 1e-3, Gc = 2e4;
  const auto run = pulled_bar(n, h, Gc);
  Simulation& sim = *run;
  const auto mid = faces_on_plane(sim, 0, n * h / 2);
  const double c = sim.state().c[0];
  sim.run_to(1.2 * (n * h / 2) / c);  // the two tension waves have met at the middle
  ASSERT_EQ(mid.size(), 1u);
  double s[6];
  cauchy_stress(sim.state(), static_cast<std::size_t>(n / 2), s);
  ASSERT_GT(s[0], 0.0);  // in tension
  // The balance before the crack (the ends' sudden start costs the leapfrog
  // a little, of the order of 4% of the boundary work here).
  const double imb0 = sim.energy().total() - sim.energy().initial_total - sim.energy().boundary_work;
  sim.crack_now(mid);
  EXPECT_EQ(sim.crack().nodes_added, 4u);
  const double area = h * h;
  sim.run_to(sim.time() + 30e-6);
  ASSERT_TRUE(all_finite(sim));
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);  // separated for good
  const Energy& e = sim.energy();
  EXPECT_NEAR(e.cohesive_dissipated, Gc * area, 0.01 * Gc * area);
  // the unloading slope stayed inside the explicit step's stable range (bounded at insertion)
  EXPECT_LT(sim.crack().max_unloading_ratio, 4.0);
  EXPECT_EQ(e.cohesive, e.cohesive_dissipated);  // separated: nothing stored, no penalty
  // The crack changes the balance by a few % of G_c A at most (without the
  // cohesive term it would be off by G_c A).
  const double imbalance = e.total() - e.initial_total - e.boundary_work;
  EXPECT_LT(std::fabs(imbalance - imb0), 0.05 * Gc * area) << "kinetic " << e.kinetic << " internal " << e.internal;
  EXPECT_GT(std::fabs(imbalance - e.cohesive - imb0), 0.9 * Gc * area);
}

// (b') The cohesive force acts on the crack as it is now: the traction is a
// Cauchy traction, per area of the crack's current mid-surface. The bar of
// (b) breaks at its middle face; then the crack is opened by hand, pairs
// driven along a path on which the face is also stretched sideways by
// s = 1 + a min(u, 1) (u = opening / delta_c), so that its area grows from
// A0 to (1 + a)^2 A0. At every point of the path the force on side b is
// sigma_c (1 - u) s^2 A0 (linear softening on the area now), and the
// energy dissipated, per area dD = sigma_c / 2 d(opening) on the area now,
// totals A0 G_c (1 + a + a^2 / 3) once the face is open, against A0 G_c if
// the force kept the area the face had when it broke. The work the forces
// did is less, by the stored energy the sideways stretch added with no work
// of the traction: the integral of psi dA with psi = G_c u (1 - u) and
// dA = 2 a (1 + a u) A0 du, A0 G_c (a/3 + a^2/6) (docs/physics.md, "Cracks
// along faces", its item Energy).

TEST(CrackFaces, CohesiveForceActsOnTheCracksCurrentArea) {
  const int n = 20;
  const double h = 1e-3, Gc = 2e4, a = 1.0;
  const auto run = pulled_bar(n, h, Gc);
  Simulation& sim = *run;
  const auto mid = faces_on_plane(sim, 0, n * h / 2);
  ASSERT_EQ(mid.size(), 1u);
  sim.run_to(1.2 * (n * h / 2) / sim.state().c[0]);  // in tension at the middle
  sim.crack_now(mid);
  // The crack's state, driven by hand from here (copies: the run is left as it is).
  CrackPhase c = sim.crack();
  Elements el = sim.elements();
  Nodes nd = sim.nodes();
  ASSERT_EQ(c.pair_face.size(), 4u);
  const double sigma_c = c.pair_state[0].sigma_c, delta_c = c.pair_state[0].delta_c;
  ASSERT_GT(sigma_c, 0.0);
  EXPECT_NEAR(delta_c, 2 * Gc / sigma_c, 1e-12 * delta_c);
  const double side = side_b_along_x(c, el, nd);
  double y0[4], z0[4], yc = 0, zc = 0;
  const double xc = nd.x[3 * static_cast<std::size_t>(c.pair_na[0])];
  for (int k = 0; k < 4; ++k) {
    const auto na = static_cast<std::size_t>(c.pair_na[static_cast<std::size_t>(k)]);
    y0[k] = nd.x[3 * na + 1];
    z0[k] = nd.x[3 * na + 2];
    yc += y0[k] / 4;
    zc += z0[k] / 4;
  }
  // the face when it broke: a rectangle (the bar's sides have moved a little)
  const double A0 = (*std::max_element(y0, y0 + 4) - *std::min_element(y0, y0 + 4)) *
                    (*std::max_element(z0, z0 + 4) - *std::min_element(z0, z0 + 4));
  EXPECT_NEAR(A0, h * h, 1e-2 * h * h);
  const int steps = 4000;
  double worst = 0, work = 0, pull_prev = sigma_c * A0, d_prev = 0;  // at zero opening: the insertion traction
  for (int i = 1; i <= steps; ++i) {
    const double u = 1.25 * i / steps, s = 1 + a * std::min(u, 1.0), d = u * delta_c;
    for (int k = 0; k < 4; ++k) {
      const auto na = static_cast<std::size_t>(c.pair_na[static_cast<std::size_t>(k)]);
      const auto nb = static_cast<std::size_t>(c.pair_nb[static_cast<std::size_t>(k)]);
      const double y = yc + s * (y0[k] - yc), z = zc + s * (z0[k] - zc);
      nd.x[3 * na] = xc, nd.x[3 * na + 1] = y, nd.x[3 * na + 2] = z;
      nd.x[3 * nb] = xc + side * d, nd.x[3 * nb + 1] = y, nd.x[3 * nb + 2] = z;
    }
    std::fill(nd.f.begin(), nd.f.end(), 0.0);
    crack_forces(c, el, nd, 1e-9);
    double pull = 0;  // the cohesive force on side b, towards side a
    for (int k = 0; k < 4; ++k) pull -= side * nd.f[3 * static_cast<std::size_t>(c.pair_nb[static_cast<std::size_t>(k)])];
    const double expect = sigma_c * std::max(0.0, 1 - u) * s * s * A0;
    worst = std::max(worst, std::fabs(pull - expect) / (sigma_c * A0));
    work += 0.5 * (pull + pull_prev) * (d - d_prev);  // trapezoid over the step
    pull_prev = pull;
    d_prev = d;
  }
  EXPECT_LT(worst, 1e-9);
  double diss = 0;
  for (double x : c.pair_dissipated) diss += x;
  const double expect = A0 * Gc * (1 + a + a * a / 3);  // the integral of s(u)^2 over u in [0, 1]
  EXPECT_NEAR(diss, expect, 1e-3 * expect);  // a right Riemann sum over 3200 steps of the opening
  EXPECT_NEAR(c.dissipated, diss, 1e-12 * diss);
  EXPECT_EQ(c.stored, 0.0);  // open past delta_c: nothing stored
  EXPECT_NEAR(diss - work, A0 * Gc * (a / 3 + a * a / 6), 5e-3 * A0 * Gc);
}

// The closing penalty is released for good on a pair whose two sides no
// longer face each other node to node (crack_forces): when one side has
// turned relative to the other, so that the mid-surface of the pairs has
// shrunk below half its area at opening, or when the nodes are more than the
// element size apart; and only while the pair is open (dn >= 0), so that no
// penalty energy is thrown away. Driven by hand on the bar's broken middle
// face: side b is opened past delta_c, then twisted about the face's normal
// by theta, which leaves every dn as it was and shrinks the mid-surface to
// cos^2(theta/2) of its area. Then b is pushed through a: a released pair
// carries no force. The controls: without the twist the penalty pushes back;
// twisted while penetrating, the penalty is kept. The elements are 4 h long,
// so that the element size L = 4^(1/3) h stays above the twist's node
// distances (1.1 h at 100 degrees) and only the area rule acts.
TEST(CrackFaces, ClosingPenaltyReleasedWhenTheSidesNoLongerFaceEachOther) {
  const int n = 10;
  const double h = 1e-3, hx = 4e-3, Gc = 2e4;
  const auto run = pulled_bar(n, h, Gc, hx);
  Simulation& sim = *run;
  const auto mid = faces_on_plane(sim, 0, n * hx / 2);
  ASSERT_EQ(mid.size(), 1u);
  sim.run_to(1.2 * (n * hx / 2) / sim.state().c[0]);
  sim.crack_now(mid);
  const CrackPhase c0 = sim.crack();
  ASSERT_EQ(c0.pair_face.size(), 4u);
  for (double k : c0.pair_stiffness) ASSERT_GT(k, 0.0);
  const Elements& el = sim.elements();
  const Nodes nd0 = sim.nodes();
  const auto f = static_cast<std::size_t>(c0.pair_face[0]);
  const double side = side_b_along_x(c0, el, nd0);
  double yc = 0, zc = 0;
  for (int k = 0; k < 4; ++k) {
    yc += nd0.x[3 * static_cast<std::size_t>(c0.pair_na[static_cast<std::size_t>(k)]) + 1] / 4;
    zc += nd0.x[3 * static_cast<std::size_t>(c0.pair_na[static_cast<std::size_t>(k)]) + 2] / 4;
  }
  const double delta_c = c0.pair_state[0].delta_c;
  ASSERT_LT(delta_c, 0.15 * h);  // opened by 0.2 h below: past delta_c, no cohesive traction left
  // Side b at normal opening dn, twisted by theta about the normal through the
  // face centre and shifted sideways by shift (y); side a where it broke.
  auto place = [&](Nodes& nd, double dn, double theta, double shift) {
    const double ct = std::cos(theta), st = std::sin(theta);
    for (int k = 0; k < 4; ++k) {
      const auto na = static_cast<std::size_t>(c0.pair_na[static_cast<std::size_t>(k)]);
      const auto nb = static_cast<std::size_t>(c0.pair_nb[static_cast<std::size_t>(k)]);
      const double y = nd0.x[3 * na + 1] - yc, z = nd0.x[3 * na + 2] - zc;
      nd.x[3 * nb] = nd0.x[3 * na] + side * dn;
      nd.x[3 * nb + 1] = yc + shift + ct * y - st * z;
      nd.x[3 * nb + 2] = zc + st * y + ct * z;
    }
  };
  // The force on side b along the normal towards a's outside (+side: pushed back out of a).
  auto push_back = [&](CrackPhase& c, Nodes& nd) {
    std::fill(nd.f.begin(), nd.f.end(), 0.0);
    crack_forces(c, el, nd, 1e-9);
    double F = 0;
    for (int k = 0; k < 4; ++k) F += side * nd.f[3 * static_cast<std::size_t>(c.pair_nb[static_cast<std::size_t>(k)])];
    return F;
  };
  const double pi = std::acos(-1.0);
  {  // twisted while open: released past 90 degrees (cos^2(theta/2) < 1/2), not before
    CrackPhase c = c0;
    Nodes nd = nd0;
    for (int i = 0; i <= 100; ++i) {
      const double theta = pi * 100 / 180 * i / 100;
      place(nd, 0.2 * h, theta, 0.0);
      push_back(c, nd);
      const bool shrunk = std::cos(theta / 2) * std::cos(theta / 2) < 0.5 - 1e-6;
      const bool kept = std::cos(theta / 2) * std::cos(theta / 2) > 0.5 + 1e-6;
      for (double k : c.pair_stiffness) {
        if (kept) {
          EXPECT_GT(k, 0.0) << "theta " << theta * 180 / pi;
        }
        if (shrunk) {
          EXPECT_EQ(k, 0.0) << "theta " << theta * 180 / pi;
        }
      }
    }
    place(nd, -0.1 * h, pi * 100 / 180, 0.0);  // pushed through a: nothing resists
    EXPECT_EQ(push_back(c, nd), 0.0);
    EXPECT_EQ(c.penalty, 0.0);
  }
  {  // the control: not twisted, pushed through: the penalty pushes back
    CrackPhase c = c0;
    Nodes nd = nd0;
    place(nd, 0.2 * h, 0.0, 0.0);
    push_back(c, nd);
    place(nd, -0.01 * h, 0.0, 0.0);
    const double F = push_back(c, nd);
    EXPECT_GT(F, 0.0);
    // a linear spring on every pair at the same dn: the energy is F |dn| / 2
    EXPECT_NEAR(c.penalty, 0.5 * F * 0.01 * h, 1e-12 * c.penalty);
  }
  {  // twisted while penetrating: kept (the rule acts only while dn >= 0)
    CrackPhase c = c0;
    Nodes nd = nd0;
    place(nd, -0.01 * h, 0.0, 0.0);
    push_back(c, nd);
    place(nd, -0.01 * h, pi * 100 / 180, 0.0);
    const double F = push_back(c, nd);
    EXPECT_GT(F, 0.0);
    EXPECT_NEAR(c.penalty, 0.5 * F * 0.01 * h, 1e-12 * c.penalty);  // along the faces' normal, as untwisted
    for (double k : c.pair_stiffness) EXPECT_GT(k, 0.0);
  }
  {  // moved sideways by more than the element size while open: released
    CrackPhase c = c0;
    Nodes nd = nd0;
    const double L = c0.element_length[f];
    EXPECT_NEAR(L, std::cbrt(hx * h * h), 1e-3 * L);
    place(nd, 0.2 * h, 0.0, 0.9 * L);
    push_back(c, nd);
    for (double k : c.pair_stiffness) EXPECT_GT(k, 0.0);
    place(nd, 0.2 * h, 0.0, 1.1 * L);
    push_back(c, nd);
    for (double k : c.pair_stiffness) EXPECT_EQ(k, 0.0);
  }
}

// (c) A crack that opens and closes again: the halves of a free bar move
// apart with too little kinetic energy to separate, the cohesive law pulls
// them back and they collide; the closing penalty keeps the interpenetration
// below 1% of the element size.
TEST(CrackFaces, CrackThatClosesAgainPenetratesLessThanOnePercent) {
  const int n = 10;
  const double h = 1e-3, u = 2.0;
  frag::Mesh m = bar(n, h);
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = 5e4;  // G_c A = 0.05 J >> the kinetic energy (3e-4 J)
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = solver_test::column_sides(m);
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.x[3 * i];
    su.initial_velocity[3 * i] = x < n * h / 2 - 1e-9 ? -u : (x > n * h / 2 + 1e-9 ? u : 0.0);
  }
  Simulation sim(m, su);
  const auto mid = faces_on_plane(sim, 0, n * h / 2);
  for (int i = 0; i < 3; ++i) sim.step(1.0);  // the middle in tension
  sim.crack_now(mid);
  ASSERT_EQ(sim.crack().nodes_added, 4u);
  double dn_max = 0, dn_min = 0;
  const auto& cr = sim.crack();
  for (int i = 0; i < 3000 && sim.time() < 40e-6; ++i) {
    sim.step(1.0);
    for (std::size_t k = 0; k < cr.pair_face.size(); ++k) {
      const auto a = static_cast<std::size_t>(cr.pair_na[k]), b = static_cast<std::size_t>(cr.pair_nb[k]);
      const double dn = sim.nodes().x[3 * b] - sim.nodes().x[3 * a];
      dn_max = std::max(dn_max, dn);
      dn_min = std::min(dn_min, dn);
    }
  }
  ASSERT_TRUE(all_finite(sim));
  EXPECT_GT(dn_max, 0.0);                        // it opened
  EXPECT_LT(dn_min, 0.0);                        // and closed again, into the penalty
  EXPECT_LT(-dn_min, 0.01 * h);                  // less than 1% of the element size
  EXPECT_LT(cr.max_penetration, 0.01);
  for (const auto& st : cr.pair_state) EXPECT_LT(st.delta_max, st.delta_c);  // never separated
}

// The closing penalty is a node's: a crack through a bar of 2 x 2 elements
// has four faces, and their four pairs share the middle node pair, so their
// springs add. At the largest closing_penalty (2, each pair at half the
// pair's stable limit) the middle pair's springs sum to twice that limit
// without the node cap; with it, the halves pushed together stay finite,
// penetrate a small part of the element size and gain no energy.
TEST(CrackFaces, PenaltySpringsOfANodeStayStableTogether) {
  // The viscous hourglass coefficients of the scenes: the solver's 0.05 and
  // Test 2's 0.1. (At 0.2 the hourglass damping leaves too little room under
  // the stable limit: the energy grows 4.5 times at penalty_factor 2 and the
  // node cap of 2 (1 - C^2) = 1.1; it holds at a cap of 0.25; docs/physics.md,
  // "Cracks along faces", its item Closing.)
  for (const double hg : {0.05, 0.1}) {
  SCOPED_TRACE(hg);
  const int n = 8;
  const double h = 1e-3, u = 20.0;
  frag::Mesh m = solver_test::make_box(n, 2, 2, n * h, 2 * h, 2 * h, {"armco_iron"});
  Params prm = faces_params();
  prm.hourglass = hg;
  prm.fracture.crack.fracture_energy = 5e4;
  prm.fracture.crack.penalty_factor = 2.0;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = solver_test::column_sides(m);
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {  // the halves pushed together
    const double x = m.x[3 * i];
    su.initial_velocity[3 * i] = x < n * h / 2 - 1e-9 ? u : (x > n * h / 2 + 1e-9 ? -u : 0.0);
  }
  Simulation sim(m, su);
  sim.crack_now(faces_on_plane(sim, 0, n * h / 2));
  ASSERT_EQ(sim.crack().nodes_added, 9u);
  double worst = 0;
  for (int i = 0; i < 2000 && sim.time() < 20e-6; ++i) {
    sim.step(1.0);
    worst = std::max(worst, sim.crack().max_penetration);
  }
  ASSERT_TRUE(all_finite(sim));
  EXPECT_LT(worst, 0.05);
  const Energy& e = sim.energy();
  // Nothing works on the bar (symmetry planes), so its energy cannot grow;
  // without the node cap it grows to 2.3 times the initial kinetic energy,
  // and with a node cap of 2 (not leaving the elements their room) to 0.994
  // times it at hourglass 0.1, at the edge.
  EXPECT_LT(e.total(), 1.01 * e.initial_total) << "initial " << e.initial_total << " penetration " << worst;
  }
}

namespace {
// A bar pulled hard with a damage that fails at 1% plastic strain: faces
// break by the criterion of the cycle (not forced).
std::unique_ptr<Simulation> failing_bar(bool weibull) {
  const int n = 16;
  const double h = 1e-3, v = 40.0;
  frag::Mesh m = bar(n, h);
  for (auto& ns : m.nodesets)
    if (ns.name == "xmin" || ns.name == "xmax") ns.kind = "velocity";
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = 2e3;
  prm.fracture.crack.face_weibull = weibull;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.seed = 11;
  su.models[0].damage.D1 = 0.01;
  su.models[0].damage.D2 = su.models[0].damage.D3 = su.models[0].damage.D4 = su.models[0].damage.D5 = 0.0;
  su.boundaries = solver_test::column_sides(m);
  su.boundaries.push_back(solver_test::bc(m, "xmin", BcKind::velocity, {-v, 0, 0}));
  su.boundaries.push_back(solver_test::bc(m, "xmax", BcKind::velocity, {v, 0, 0}));
  return std::make_unique<Simulation>(m, su);
}
}  // namespace

// (d) Faces mode with faces breaking by the criterion: 1 and 2 threads give
// the same run bit for bit (node ids, connectivity, positions, energies).
TEST(CrackFaces, OneAndTwoThreadsBitForBit) {
  std::vector<std::unique_ptr<Simulation>> runs;
  const int saved = omp_get_max_threads();
  for (int th : {1, 2}) {
    omp_set_num_threads(th);
    runs.push_back(failing_bar(true));
    runs.back()->run_to(8e-6);
  }
  omp_set_num_threads(saved);
  const Simulation &a = *runs[0], &b = *runs[1];
  ASSERT_GT(a.crack().faces_broken, 0u);
  ASSERT_GT(a.crack().nodes_added, 0u);
  EXPECT_EQ(a.cycle(), b.cycle());
  EXPECT_EQ(a.nodes().id, b.nodes().id);
  EXPECT_EQ(a.elements().conn, b.elements().conn);
  EXPECT_EQ(a.crack().broken, b.crack().broken);
  ASSERT_EQ(a.nodes().x.size(), b.nodes().x.size());
  for (std::size_t i = 0; i < a.nodes().x.size(); ++i) {
    ASSERT_EQ(a.nodes().x[i], b.nodes().x[i]);
    ASSERT_EQ(a.nodes().v[i], b.nodes().v[i]);
  }
  EXPECT_EQ(a.energy().total(), b.energy().total());
  EXPECT_EQ(a.energy().cohesive, b.energy().cohesive);
  EXPECT_TRUE(all_finite(a));
  // No element became a particle on damage in faces mode.
  EXPECT_EQ(a.conversions(), 0u);
}

// (e) A node shared by eight failed elements (2 x 2 x 2, every interior face
// broken), the corner on three symmetry planes so that the cracks meet them:
// the centre node takes eight copies, the copies on a plane keep its
// constraint, and the expanding block finishes without NaN.
TEST(CrackFaces, NodeSharedByEightFailedElementsAndSymmetryPlanes) {
  frag::Mesh m = solver_test::make_box(2, 2, 2, 2e-3, 2e-3, 2e-3, {"armco_iron"});
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = 1e3;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = {solver_test::bc(m, "xmin"), solver_test::bc(m, "ymin"), solver_test::bc(m, "zmin")};
  su.initial_velocity.resize(3 * m.num_nodes());
  for (std::size_t i = 0; i < 3 * m.num_nodes(); ++i) su.initial_velocity[i] = 1e5 * m.x[i];  // expansion, 200 m/s at the far corner
  Simulation sim(m, su);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  std::vector<std::int32_t> all;
  for (std::size_t f = 0; f < sim.crack().table.size(); ++f) all.push_back(static_cast<std::int32_t>(f));
  ASSERT_EQ(all.size(), 12u);
  const Totals before = totals(sim);
  sim.crack_now(all);
  EXPECT_EQ(sim.nodes().size(), 64u);  // 27 nodes -> 8 separate hexahedra
  EXPECT_NEAR(totals(sim).mass, before.mass, 1e-12 * before.mass);
  sim.run_to(sim.time() + 20e-6);
  ASSERT_TRUE(all_finite(sim));
  // nodes at x = 0 (the plane's copies included) have no x velocity
  std::size_t on_plane = 0;
  for (std::size_t i = 0; i < sim.nodes().size(); ++i)
    if (std::fabs(sim.nodes().x[3 * i]) < 1e-12) {
      ++on_plane;
      EXPECT_EQ(sim.nodes().v[3 * i], 0.0);
    }
  EXPECT_EQ(on_plane, 16u);  // the 4 elements at x = 0 with 4 nodes each
  // the pieces fly apart: every pair open and traction-free
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);
}

// A split leaves mass and momentum unchanged to 1e-12 and the kinetic energy
// to round-off (1e-14), the copies taking their parent's velocity.
void expect_split_conserves(const Totals& before, const Totals& after) {
  EXPECT_NEAR(after.mass, before.mass, 1e-12 * before.mass);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(after.mom[c], before.mom[c], 1e-12 * before.abs_mom);
  EXPECT_NEAR(after.kinetic, before.kinetic, 1e-14 * before.kinetic);
}

// Plane strain: quadrilaterals whose edges crack. A 2 x 2 block with every
// interior edge broken splits the centre node into four (16 nodes, 4
// pieces) with mass, momentum and kinetic energy unchanged, and the
// expanding pieces separate without NaN.
TEST(CrackFaces, PlaneStrainEdgesCrack) {
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::plane_strain, 2, 2, 0.0, 2e-3, 2e-3, {"armco_iron"});
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = 100;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.boundaries = {solver_test::bc(m, "xmin"), solver_test::bc(m, "ymin")};
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int c = 0; c < 2; ++c) su.initial_velocity[3 * i + c] = 1e4 * m.x[3 * i + c];  // 20 m/s at the far corner
  Simulation sim(m, su);
  ASSERT_EQ(sim.crack().table.size(), 4u);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  const Totals before = totals(sim);
  sim.crack_now({0, 1, 2, 3});
  EXPECT_EQ(sim.nodes().size(), 16u);
  expect_split_conserves(before, totals(sim));
  sim.run_to(sim.time() + 20e-6);
  ASSERT_TRUE(all_finite(sim));
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);  // four pieces, apart
  // 8 node pairs (4 edges x 2) of area h x 1 m / 2 each, all past delta_c: G_c x 4 edges x 1 mm x 1 m
  EXPECT_NEAR(sim.energy().cohesive_dissipated, 100 * 4 * 1e-3, 0.03 * 100 * 4 * 1e-3);
}

// Axisymmetric: the same 2 x 2 block as a ring section, r from 1 to 3 mm,
// its two edges z = 1 mm broken (rings normal to the axis) and the halves
// pulled apart along z. Splitting the three nodes of the row conserves the
// ring mass, the momentum and the kinetic energy; the halves separate; and
// the energy dissipated is G_c times the ring areas of the two edges,
// 2 pi r_c h each (r_c = 1.5 and 2.5 mm): G_c 2 pi (1.5 + 2.5) mm h.
TEST(CrackFaces, AxisymmetricRingEdgesCrack) {
  const double r0 = 1e-3, h = 1e-3, Gc = 100;
  frag::Mesh m = solver_test::make_quad_box(frag::MeshDomain::axisymmetric, 2, 2, r0, 2 * h, 2 * h, {"armco_iron"});
  Params prm = faces_params();
  prm.fracture.crack.fracture_energy = Gc;
  SolverSetup su = solver_test::setup_for(m, prm);
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) su.initial_velocity[3 * i + 1] = 1e4 * (m.x[3 * i + 1] - h);
  Simulation sim(m, su);
  ASSERT_EQ(sim.crack().table.size(), 4u);
  const std::vector<std::int32_t> row = solver_test::faces_on_line(sim, 1, h);
  ASSERT_EQ(row.size(), 2u);
  for (int i = 0; i < 3; ++i) sim.step(1.0);
  const Totals before = totals(sim);
  sim.crack_now(row);
  EXPECT_EQ(sim.nodes().size(), 12u);
  expect_split_conserves(before, totals(sim));
  sim.run_to(sim.time() + 20e-6);
  ASSERT_TRUE(all_finite(sim));
  for (const auto& st : sim.crack().pair_state) EXPECT_GE(st.delta_max, st.delta_c);  // two pieces, apart
  const double area = 2 * M_PI * (1.5e-3 + 2.5e-3) * h;
  EXPECT_NEAR(sim.energy().cohesive_dissipated, Gc * area, 0.03 * Gc * area);
}

// Far from the axis a ring section is a plane-strain section: the 2 x 2 block
// at r = 1 m (h = 1 mm, hoop terms of order h / r) and the same block in
// plane strain, their edges z = 1 mm broken and the halves pulled apart
// along z at 2 m/s, held by the cohesive law (G_c = 2000 J/m^2, more than
// their kinetic energy). 1 us after the crack opens, the axial velocity of
// the upper half (its ring momentum over its ring mass) is the plane-strain
// one to 1e-3 of the change: the cohesive forces on the rings enter the
// area-weighted accelerations as f = F amass / mass (without that factor
// they would be 2 pi r times too strong).
TEST(CrackFaces, AxisymmetricFarFromTheAxisIsPlaneStrain) {
  const double r0 = 1.0, h = 1e-3, v = 2.0;
  double vz[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const auto domain = k == 0 ? frag::MeshDomain::plane_strain : frag::MeshDomain::axisymmetric;
    frag::Mesh m = solver_test::make_quad_box(domain, 2, 2, r0, 2 * h, 2 * h, {"armco_iron"});
    Params prm = faces_params();
    prm.fracture.crack.fracture_energy = 2000;
    SolverSetup su = solver_test::setup_for(m, prm);
    su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
    for (std::size_t i = 0; i < m.num_nodes(); ++i) su.initial_velocity[3 * i + 1] = m.x[3 * i + 1] > h + 1e-12 ? v : m.x[3 * i + 1] < h - 1e-12 ? -v : 0.0;
    Simulation sim(m, su);
    const std::vector<std::int32_t> row = solver_test::faces_on_line(sim, 1, h);
    ASSERT_EQ(row.size(), 2u);
    for (int i = 0; i < 3; ++i) sim.step(1.0);  // the row in tension: the law starts at its traction
    sim.crack_now(row);
    sim.run_to(sim.time() + 1e-6);
    ASSERT_TRUE(all_finite(sim));
    double m_up = 0, p_up = 0;
    for (std::size_t i = 0; i < sim.nodes().size(); ++i)
      if (sim.nodes().x[3 * i + 1] > h) {
        m_up += sim.nodes().mass[i];
        p_up += sim.nodes().mass[i] * sim.nodes().v[3 * i + 1];
      }
    vz[k] = p_up / m_up;
  }
  std::printf("upper half after 1 us: %.4f m/s (plane strain), %.4f m/s (ring at r = 1 m), started at %.1f\n", vz[0], vz[1], v);
  EXPECT_LT(vz[0], 0.9 * v);  // the cohesive law is slowing it
  EXPECT_NEAR(vz[1], vz[0], 1e-3 * std::fabs(v - vz[0]));
}

// Scene checks of faces mode: checkpoints are accepted (they carry the split
// mesh and the crack state: test_restart.cpp); the scene's keys reach the
// parameters, on hexahedra and on an axisymmetric mesh.
TEST(CrackFaces, SceneAcceptsCheckpointsAndAxisymmetryInFacesMode) {
  const std::string base =
      "[scene]\nname = \"t\"\n[[part]]\nname = \"casing\"\nmaterial = \"armco_iron\"\ninner_radius = \"1 mm\"\n"
      "outer_radius = \"2 mm\"\nz_min = \"0 mm\"\nz_max = \"1 mm\"\n[mesh]\nsize = \"1 mm\"\n[fracture]\nenabled = true\nmode = \"faces\"\n";
  EXPECT_DOUBLE_EQ(
      output_plan(frag::Scene::parse(base + "[solver]\ncheckpoint_interval = \"1 us\"\n", "test")).checkpoint_interval, 1e-6);
  const frag::Scene sc = frag::Scene::parse(base + "fracture_energy = 1234.0\nshear_weight = 0.5\n", "test");
  EXPECT_NO_THROW(output_plan(sc));
  frag::Mesh hex = bar(4, 1e-3);
  const SolverSetup su = setup_from_scene(sc, hex);
  EXPECT_EQ(su.params.fracture.mode, FractureMode::faces);
  EXPECT_EQ(su.params.fracture.crack.fracture_energy, 1234.0);
  EXPECT_EQ(su.params.fracture.crack.shear_weight, 0.5);
  EXPECT_FALSE(su.weibull);  // the flaws are on the faces
  frag::Mesh quad = solver_test::make_quad_box(frag::MeshDomain::axisymmetric, 2, 2, 0.0, 2e-3, 2e-3, {"armco_iron"});
  const SolverSetup sa = setup_from_scene(sc, quad);
  EXPECT_EQ(sa.params.fracture.mode, FractureMode::faces);
  Simulation s(quad, sa);
  EXPECT_TRUE(s.crack().on);
  EXPECT_EQ(s.crack().table.size(), 4u);
}
