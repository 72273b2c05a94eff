// fragfind kernels on hand-built meshes: pieces, connectivity, geometry,
// conservation, symmetry planes, damage threshold, determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <toml++/toml.h>

#include "frag/error.h"
#include "fragfind/fragfind.h"
#include "synthetic.h"

using namespace frag;
using namespace frag::fragfind;
using fragtest::Block;

namespace {

FragmentSet find(const Mesh& m, const Snapshot& s, const Params& p = {}) {
  const auto sel = select_debris(m, p, "test");
  return find_fragments(m, s, sel, p, material_table(m, MaterialLibrary::builtin()), "test");
}

std::set<std::int64_t> elements_of(const FragmentSet& s, std::int64_t id) {
  std::set<std::int64_t> out;
  for (std::size_t e = 0; e < s.element_fragment.size(); ++e)
    if (s.element_fragment[e] == id) out.insert(static_cast<std::int64_t>(e));
  return out;
}

// Rotation matrix from three angles (z-x-z), applied to a point.
void rotate(const double R[9], const double* in, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = R[3 * i] * in[0] + R[3 * i + 1] * in[1] + R[3 * i + 2] * in[2];
}
void rotation(double a, double b, double c, double R[9]) {
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c),
               sc = std::sin(c);
  const double Z1[9] = {ca, -sa, 0, sa, ca, 0, 0, 0, 1}, X[9] = {1, 0, 0, 0, cb, -sb, 0, sb, cb},
               Z2[9] = {cc, -sc, 0, sc, cc, 0, 0, 0, 1};
  double T[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      T[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) T[3 * i + j] += Z1[3 * i + k] * X[3 * k + j];
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) R[3 * i + j] += T[3 * i + k] * Z2[3 * k + j];
    }
}

}  // namespace

TEST(Adjacency, NeighbourCountsInACube) {
  Block b = fragtest::make_block(3, 3, 3, 1, 1, 1);
  const auto& m = b.mesh;
  const auto face = element_adjacency(m.type, m.conn, m.num_nodes(), Connectivity::face);
  const auto edge = element_adjacency(m.type, m.conn, m.num_nodes(), Connectivity::edge);
  const auto node = element_adjacency(m.type, m.conn, m.num_nodes(), Connectivity::node);
  const auto centre = static_cast<std::size_t>(b.elem(1, 1, 1)), corner = static_cast<std::size_t>(b.elem(0, 0, 0));
  EXPECT_EQ(face.row(centre).size(), 6u);   // one per face
  EXPECT_EQ(edge.row(centre).size(), 18u);  // faces + edges
  EXPECT_EQ(node.row(centre).size(), 26u);  // the whole 3x3x3 less itself
  EXPECT_EQ(face.row(corner).size(), 3u);
  EXPECT_EQ(edge.row(corner).size(), 6u);
  EXPECT_EQ(node.row(corner).size(), 7u);
}

TEST(Components, BlockCutIntoKnownPieces) {
  // 6 x 2 x 2 block; the element columns i = 2 and i = 4 are converted:
  // pieces i in {0, 1} (8 elements), {3} (4), {5} (4).
  Block b = fragtest::make_block(6, 2, 2, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      fragtest::convert(b.mesh, s, b.elem(2, j, k));
      fragtest::convert(b.mesh, s, b.elem(4, j, k));
    }
  const auto r = find(b.mesh, s);
  ASSERT_EQ(r.fragments.size(), 3u);
  const double me = fragtest::kRho * 1e-9;
  std::set<std::int64_t> piece[3];
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      piece[0].insert(b.elem(0, j, k));
      piece[0].insert(b.elem(1, j, k));
      piece[1].insert(b.elem(3, j, k));  // equal mass to piece 2: the smaller first element id comes first
      piece[2].insert(b.elem(5, j, k));
    }
  const int count[3] = {8, 4, 4};
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(elements_of(r, f), piece[f]) << "fragment " << f;
    EXPECT_EQ(r.fragments.n_elements[f], count[f]);
    EXPECT_NEAR(r.fragments.mass[f], count[f] * me, 1e-15 * count[f] * me);
  }
  EXPECT_EQ(r.particles.size(), 8u);
  // converted elements belong to no fragment
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(r.element_fragment[static_cast<std::size_t>(b.elem(2, j, k))], kNotDebris);
}

TEST(Components, FaceAgainstEdgeAgainstNodeOnADiagonalTouch) {
  // 2 x 2 x 1: elements (0,0) and (1,1) share only the vertical edge at the centre.
  {
    Block b = fragtest::make_block(2, 2, 1, 1, 1, 1);
    auto s = fragtest::rest_snapshot(b.mesh);
    s.status[static_cast<std::size_t>(b.elem(1, 0, 0))] = 1;
    s.status[static_cast<std::size_t>(b.elem(0, 1, 0))] = 1;
    Params p;
    p.connectivity = Connectivity::face;
    EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 2u);
    p.connectivity = Connectivity::edge;
    EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 1u);
    p.connectivity = Connectivity::node;
    EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 1u);
  }
  // 2 x 2 x 2: elements (0,0,0) and (1,1,1) share only the centre node.
  {
    Block b = fragtest::make_block(2, 2, 2, 1, 1, 1);
    auto s = fragtest::rest_snapshot(b.mesh);
    for (std::size_t e = 0; e < s.status.size(); ++e) s.status[e] = 1;
    s.status[static_cast<std::size_t>(b.elem(0, 0, 0))] = 0;
    s.status[static_cast<std::size_t>(b.elem(1, 1, 1))] = 0;
    Params p;
    p.connectivity = Connectivity::face;
    EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 2u);
    p.connectivity = Connectivity::edge;
    EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 2u);
    p.connectivity = Connectivity::node;
    const auto r = find(b.mesh, s, p);
    ASSERT_EQ(r.fragments.size(), 1u);
    EXPECT_EQ(r.fragments.n_elements[0], 2);
  }
}

TEST(Components, OneElementFragment) {
  Block b = fragtest::make_block(3, 3, 3, 2e-3, 2e-3, 2e-3);
  auto s = fragtest::rest_snapshot(b.mesh);
  for (std::size_t e = 0; e < s.status.size(); ++e) s.status[e] = 1;
  s.status[static_cast<std::size_t>(b.elem(1, 1, 1))] = 0;
  const auto r = find(b.mesh, s);
  ASSERT_EQ(r.fragments.size(), 1u);
  EXPECT_EQ(r.fragments.n_elements[0], 1);
  EXPECT_EQ(r.fragments.first_element[0], b.elem(1, 1, 1));
  const double v = 8e-9;
  EXPECT_NEAR(r.fragments.mass[0], fragtest::kRho * v, 1e-15);
  EXPECT_NEAR(r.fragments.hull_volume[0], v, 1e-12 * v);
  EXPECT_NEAR(r.fragments.hull_area[0], 6 * 4e-6, 1e-12 * 24e-6);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.fragments.center[c], 3e-3, 1e-15);
}

TEST(Components, QuadMeshEdgeAndNodeConnectivity) {
  // 2D: a 3 x 2 quad block; converting quads (1,0) and (0,1)... a diagonal touch.
  Mesh m = fragtest::quad_plate(MeshDomain::plane_strain, 2, 2, 1.0);
  m.volume.assign(m.num_elements(), 1.0);
  m.mass.assign(m.num_elements(), 1.0);
  auto s = fragtest::rest_snapshot(m);
  s.status[1] = 1;  // (1,0)
  s.status[2] = 1;  // (0,1)
  Params p;
  p.connectivity = Connectivity::face;  // 2D: a shared edge
  EXPECT_EQ(find(m, s, p).fragments.size(), 2u);
  p.connectivity = Connectivity::edge;
  EXPECT_EQ(find(m, s, p).fragments.size(), 2u);
  p.connectivity = Connectivity::node;
  EXPECT_EQ(find(m, s, p).fragments.size(), 1u);
  // In-plane box of a unit square: 1 x 1 x 0.
  s.status.assign(4, 1);
  s.status[0] = 0;
  const auto r = find(m, s);
  EXPECT_NEAR(r.fragments.box_lengths[0], 1.0, 1e-12);
  EXPECT_NEAR(r.fragments.box_lengths[1], 1.0, 1e-12);
  EXPECT_NEAR(r.fragments.box_lengths[2], 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(r.fragments.hull_volume[0]));
}

TEST(Geometry, HullOfABoxFragmentIsTheBox) {
  Block b = fragtest::make_block(4, 3, 2, 2.5e-3, 1.5e-3, 0.7e-3);
  const double a = 10e-3, bb = 4.5e-3, c = 1.4e-3;
  const auto r = find(b.mesh, fragtest::rest_snapshot(b.mesh));
  ASSERT_EQ(r.fragments.size(), 1u);
  EXPECT_NEAR(r.fragments.hull_volume[0], a * bb * c, 1e-12 * a * bb * c);
  const double area = 2 * (a * bb + bb * c + c * a);
  EXPECT_NEAR(r.fragments.hull_area[0], area, 1e-12 * area);
  EXPECT_NEAR(r.fragments.presented_area[0], area / 4, 1e-12 * area);
}

TEST(Geometry, RotatedBlockBoxesGiveItsEdgeLengths) {
  Block b = fragtest::make_block(4, 3, 2, 2.5e-3, 1.5e-3, 0.7e-3);
  const double L[3] = {10e-3, 4.5e-3, 1.4e-3};
  double R[9];
  rotation(0.3, 0.7, 1.1, R);
  auto s = fragtest::rest_snapshot(b.mesh);
  for (std::size_t n = 0; n < b.mesh.num_nodes(); ++n) {
    double p[3];
    rotate(R, &b.mesh.x[3 * n], p);
    for (int d = 0; d < 3; ++d) s.x[3 * n + d] = p[d] + 0.05 * (d + 1);  // rotated and moved
  }
  Params p;
  p.obb_min_elements = 0;
  const auto r = find(b.mesh, s, p);
  ASSERT_EQ(r.fragments.size(), 1u);
  const auto& f = r.fragments;
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(f.box_lengths[d], L[d], 1e-6 * L[d]) << "principal-axis box, edge " << d;
    EXPECT_NEAR(f.obb_lengths[d], L[d], 1e-6 * L[d]) << "optimal box, edge " << d;
  }
  EXPECT_NEAR(f.aspect_ratio[0], L[0] / L[2], 1e-6 * L[0] / L[2]);
  EXPECT_NEAR(f.aspect_ratio_middle[0], L[0] / L[1], 1e-6 * L[0] / L[1]);
  // Principal moments of a uniform box, m (b^2 + c^2) / 12 etc., descending.
  const double m = f.mass[0];
  const double I[3] = {m * (L[0] * L[0] + L[1] * L[1]) / 12, m * (L[0] * L[0] + L[2] * L[2]) / 12,
                       m * (L[1] * L[1] + L[2] * L[2]) / 12};
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(f.principal_moments[d], I[d], 1e-10 * I[0]);
  // The longest box edge lies along the rotated x axis.
  const double ex[3] = {R[0], R[3], R[6]};
  const double dot = std::abs(ex[0] * f.box_axes[0] + ex[1] * f.box_axes[1] + ex[2] * f.box_axes[2]);
  EXPECT_NEAR(dot, 1.0, 1e-12);
}

namespace {
// A block with an explosive fill on top, a smooth velocity field with noise,
// and about a fifth of the casing converted at random.
struct Scenario {
  Block b;
  Snapshot s;
};
Scenario conservation_scenario(unsigned seed) {
  Scenario sc{fragtest::make_block(10, 8, 6, 1e-3, 1.2e-3, 0.9e-3, 5), {}};
  auto& m = sc.b.mesh;
  sc.s = fragtest::rest_snapshot(m, 2e-5, 400);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t n = 0; n < m.num_nodes(); ++n) {
    const double* x = &m.x[3 * n];
    sc.s.v[3 * n] = 800 * x[0] / 1e-2 + 30 * u(rng);
    sc.s.v[3 * n + 1] = -300 + 500 * x[1] / 1e-2 + 30 * u(rng);
    sc.s.v[3 * n + 2] = 1200 * x[2] / 1e-2 + 30 * u(rng);
    for (int d = 0; d < 3; ++d) sc.s.x[3 * n + d] += 1e-5 * u(rng);  // a deformed shape
  }
  // Two cuts (i = 5, j = 4) make at least four pieces; random conversions more.
  for (int k = 0; k < sc.b.nz; ++k)
    for (int j = 0; j < sc.b.ny; ++j)
      for (int i = 0; i < sc.b.nx; ++i) {
        const auto e = sc.b.elem(i, j, k);
        if (m.part[static_cast<std::size_t>(e)] == 0 && (i == 5 || j == 4 || u(rng) < -0.7))
          fragtest::convert(m, sc.s, e);
      }
  return sc;
}
}  // namespace

TEST(Conservation, MassAndMomentumOfFragmentsAndParticles) {
  auto sc = conservation_scenario(7);
  const auto& m = sc.b.mesh;
  // Without lumping, then lumping everything lighter than 1.5 x the lightest fragment.
  const auto r0 = find(m, sc.s);
  for (double lump : {0.0, 1.5 * r0.fragments.mass.back()}) {
    Params p;
    p.lump_below = lump;
    const auto r = find(m, sc.s, p);
    ASSERT_GT(r.fragments.size(), lump > 0 ? 0u : 3u);
    ASSERT_GT(r.particles.size(), 10u);
    // The run's debris: initial casing mass; momentum from lumped nodal masses of the active casing elements.
    double m0 = 0, P[3] = {0, 0, 0}, scale = 0;
    std::vector<double> Mn(m.num_nodes(), 0.0);
    for (std::size_t e = 0; e < m.num_elements(); ++e) {
      if (m.part[e] != 0) continue;
      m0 += m.mass[e];
      if (sc.s.status[e]) continue;
      for (int k = 0; k < 8; ++k) Mn[static_cast<std::size_t>(m.conn[8 * e + k])] += m.mass[e] / 8;
    }
    for (std::size_t n = 0; n < m.num_nodes(); ++n)
      for (int d = 0; d < 3; ++d) P[d] += Mn[n] * sc.s.v[3 * n + d];
    for (std::size_t n = 0; n < m.num_nodes(); ++n)
      scale += Mn[n] * std::sqrt(sc.s.v[3 * n] * sc.s.v[3 * n] + sc.s.v[3 * n + 1] * sc.s.v[3 * n + 1] +
                                 sc.s.v[3 * n + 2] * sc.s.v[3 * n + 2]);
    for (std::size_t i = 0; i < sc.s.particles.size(); ++i) {
      for (int d = 0; d < 3; ++d) P[d] += sc.s.particles.mass[i] * sc.s.particles.v[3 * i + d];
      const double* v = &sc.s.particles.v[3 * i];
      scale += sc.s.particles.mass[i] * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    double mf = 0, Pf[3] = {0, 0, 0};
    for (std::size_t f = 0; f < r.fragments.size(); ++f) {
      mf += r.fragments.mass[f];
      for (int d = 0; d < 3; ++d) Pf[d] += r.fragments.mass[f] * r.fragments.velocity[3 * f + d];
    }
    mf += r.lumped.mass;
    for (int d = 0; d < 3; ++d) Pf[d] += r.lumped.momentum[d];
    for (std::size_t i = 0; i < r.particles.size(); ++i) {
      mf += r.particles.mass[i];
      for (int d = 0; d < 3; ++d) Pf[d] += r.particles.mass[i] * r.particles.v[3 * i + d];
    }
    EXPECT_NEAR(r.initial_debris_mass, m0, 1e-14 * m0);
    EXPECT_NEAR(mf, m0, 1e-13 * m0) << "lump " << lump;
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(Pf[d], P[d], 1e-12 * scale) << "lump " << lump << " component " << d;
    if (lump > 0) {
      EXPECT_GT(r.lumped.count, 0);
      for (double fm : r.fragments.mass) EXPECT_GE(fm, lump);
    }
    // sorted by decreasing mass
    for (std::size_t f = 1; f < r.fragments.size(); ++f) EXPECT_GE(r.fragments.mass[f - 1], r.fragments.mass[f]);
  }
}

TEST(Determinism, SameNumbersOnAnyThreadCountAndElementOrder) {
  auto sc = conservation_scenario(11);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto r1 = find(sc.b.mesh, sc.s);
  omp_set_num_threads(2);
  const auto r2 = find(sc.b.mesh, sc.s);
  omp_set_num_threads(saved);
  ASSERT_EQ(r1.fragments.size(), r2.fragments.size());
  EXPECT_EQ(r1.fragments.mass, r2.fragments.mass);
  EXPECT_EQ(r1.fragments.center, r2.fragments.center);
  EXPECT_EQ(r1.fragments.inertia, r2.fragments.inertia);
  EXPECT_EQ(r1.fragments.hull_volume, r2.fragments.hull_volume);
  EXPECT_EQ(r1.element_fragment, r2.element_fragment);

  // The same mesh with its elements stored in reverse order (same global ids).
  Mesh m = sc.b.mesh;
  Snapshot s = sc.s;
  const std::size_t ne = m.num_elements();
  std::vector<std::size_t> perm(ne);
  std::iota(perm.rbegin(), perm.rend(), 0);  // new row r holds old element perm[r]
  Mesh q = m;
  Snapshot t = s;
  for (std::size_t r = 0; r < ne; ++r) {
    const auto o = perm[r];
    for (int k = 0; k < 8; ++k) q.conn[8 * r + k] = m.conn[8 * o + k];
    q.elem_id[r] = m.elem_id[o];
    q.part[r] = m.part[o];
    q.material[r] = m.material[o];
    q.mass[r] = m.mass[o];
    q.volume[r] = m.volume[o];
    t.status[r] = s.status[o];
  }
  for (auto& src : t.particles.source_element) src = static_cast<std::int64_t>(ne - 1 - static_cast<std::size_t>(src));
  const auto r3 = find(q, t);
  ASSERT_EQ(r3.fragments.size(), r1.fragments.size());
  EXPECT_EQ(r3.fragments.mass, r1.fragments.mass);
  EXPECT_EQ(r3.fragments.first_element, r1.fragments.first_element);
  EXPECT_EQ(r3.fragments.n_elements, r1.fragments.n_elements);
  EXPECT_EQ(r3.fragments.center, r1.fragments.center);
  EXPECT_EQ(r3.fragments.velocity, r1.fragments.velocity);
  for (std::size_t r = 0; r < ne; ++r) EXPECT_EQ(r3.element_fragment[r], r1.element_fragment[perm[r]]);
}

TEST(Symmetry, FragmentsOnPlanesAreFlaggedAndMirrored) {
  // 4 x 4 x 2 block with symmetry planes x = 0 (plane 0) and y = 0 (plane 1);
  // the columns i = 2 and j = 2 are converted, leaving four pieces.
  Block b = fragtest::make_block(4, 4, 2, 1e-3, 1e-3, 1e-3);
  fragtest::add_symmetry_plane(b, 0, "symmetry_x");
  fragtest::add_symmetry_plane(b, 1, "symmetry_y");
  auto s = fragtest::rest_snapshot(b.mesh);
  for (int k = 0; k < 2; ++k)
    for (int t = 0; t < 4; ++t) {
      s.status[static_cast<std::size_t>(b.elem(2, t, k))] = 1;
      s.status[static_cast<std::size_t>(b.elem(t, 2, k))] = 1;
    }
  const auto r = find(b.mesh, s);
  ASSERT_EQ(r.fragments.size(), 4u);
  ASSERT_EQ(r.symmetry_planes.size(), 2u);
  EXPECT_EQ(r.symmetry_planes[0].name, "symmetry_x");
  // Expected planes by the piece's corner element.
  struct Want {
    int i, j;
    std::uint32_t planes;
  } want[] = {{0, 0, 3u}, {0, 3, 1u}, {3, 0, 2u}, {3, 3, 0u}};
  for (const auto& w : want) {
    const auto f = r.element_fragment[static_cast<std::size_t>(b.elem(w.i, w.j, 0))];
    ASSERT_GE(f, 0);
    const auto uf = static_cast<std::size_t>(f);
    EXPECT_EQ(r.fragments.symmetry_planes[uf], w.planes) << "piece at " << w.i << "," << w.j;
    const int k = std::popcount(w.planes);
    EXPECT_DOUBLE_EQ(r.fragments.mirrored_mass[uf], r.fragments.mass[uf] * (1 << k));
  }
}

TEST(DamageThreshold, SplitsWhereTheDamageIsAbove) {
  Block b = fragtest::make_block(6, 2, 2, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh);
  s.damage.assign(b.mesh.num_elements(), 0.2);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) s.damage[static_cast<std::size_t>(b.elem(3, j, k))] = 0.9;
  Params p;
  EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 1u);  // default: broken = converted (or D >= 1)
  p.damage_threshold = 0.95;
  EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 1u);
  p.damage_threshold = 0.5;
  const auto r = find(b.mesh, s, p);
  ASSERT_EQ(r.fragments.size(), 2u);
  EXPECT_EQ(r.fragments.n_elements[0], 12);  // i = 0..2
  EXPECT_EQ(r.fragments.n_elements[1], 8);   // i = 4..5
  EXPECT_NEAR(r.broken_element_mass, 4 * fragtest::kRho * 1e-9, 1e-20);
  EXPECT_EQ(r.criterion.rfind("damage>=0.5", 0), 0u);
  // The threshold asked for without a damage field is an error naming the dataset.
  s.damage.clear();
  p.damage_required = true;
  try {
    find(b.mesh, s, p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("elements/damage"), std::string::npos) << e.what();
  }
}

TEST(Selection, DefaultIsTheDebrisPartsAndUnknownOrEmptyIsAnError) {
  Block b = fragtest::make_block(4, 2, 4, 1e-3, 1e-3, 1e-3, 2);  // k >= 2 is explosive fill
  const auto r = find(b.mesh, fragtest::rest_snapshot(b.mesh));
  ASSERT_EQ(r.fragments.size(), 1u);
  EXPECT_EQ(r.fragments.n_elements[0], 16);  // the casing only
  EXPECT_EQ(r.fragments.part[0], 0);
  Params p;
  p.parts = {"fill"};
  EXPECT_EQ(find(b.mesh, fragtest::rest_snapshot(b.mesh), p).fragments.n_elements[0], 16);
  p.parts = {"nosuch"};
  try {
    select_debris(b.mesh, p, "run.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::usage);
    EXPECT_NE(std::string(e.what()).find("nosuch"), std::string::npos);
  }
  p.parts = {"liner"};  // exists, holds no element
  try {
    select_debris(b.mesh, p, "run.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("run.h5"), std::string::npos);
  }
}

// The cases of data/pieces.toml: blocks cut by converted layers, and the
// element counts of the pieces that must come out, in fragment-id order.

TEST(Pieces, FromDataFile) {
  const std::string path = std::string(FRAGFIND_TEST_DATA) + "/pieces.toml";
  const auto doc = toml::parse_file(path);
  const auto* cases = doc["case"].as_array();
  ASSERT_NE(cases, nullptr) << path;
  int n = 0;
  for (const auto& node : *cases) {
    const auto& c = *node.as_table();
    const std::string name = c["name"].value_or(std::string("?"));
    std::vector<int> dim;
    for (const auto& v : *c["block"].as_array()) dim.push_back(static_cast<int>(v.value_or(0LL)));
    Block b = fragtest::make_block(dim[0], dim[1], dim[2], 1e-3, 1e-3, 1e-3);
    auto s = fragtest::rest_snapshot(b.mesh);
    auto layers = [&](const char* key) {
      std::set<int> out;
      if (const auto* a = c[key].as_array())
        for (const auto& v : *a) out.insert(static_cast<int>(v.value_or(0LL)));
      return out;
    };
    const auto ci = layers("convert_i"), cj = layers("convert_j"), ck = layers("convert_k");
    std::set<std::int64_t> keep;
    const bool has_keep = c.contains("keep");
    if (has_keep)
      for (const auto& v : *c["keep"].as_array()) {
        const auto& t = *v.as_array();
        keep.insert(b.elem(static_cast<int>(t[0].value_or(0LL)), static_cast<int>(t[1].value_or(0LL)),
                           static_cast<int>(t[2].value_or(0LL))));
      }
    for (int k = 0; k < dim[2]; ++k)
      for (int j = 0; j < dim[1]; ++j)
        for (int i = 0; i < dim[0]; ++i) {
          const auto e = b.elem(i, j, k);
          const bool cut = ci.count(i) || cj.count(j) || ck.count(k) || (has_keep && !keep.count(e));
          if (cut) fragtest::convert(b.mesh, s, e);
        }
    Params p;
    p.connectivity = connectivity_from_string(c["connectivity"].value_or(std::string("face")));
    const auto r = find(b.mesh, s, p);
    std::vector<std::int64_t> want;
    for (const auto& v : *c["pieces"].as_array()) want.push_back(v.value_or(0LL));
    EXPECT_EQ(r.fragments.n_elements, want) << name;
    const double me = fragtest::kRho * 1e-9;
    for (std::size_t f = 0; f < std::min(want.size(), r.fragments.size()); ++f)
      EXPECT_NEAR(r.fragments.mass[f], want[f] * me, 1e-14 * want[f] * me) << name;
    // mass: fragments + particles = the block
    double total = 0;
    for (double m : r.fragments.mass) total += m;
    for (double m : r.particles.mass) total += m;
    EXPECT_NEAR(total, b.mesh.num_elements() * me, 1e-13 * total) << name;
    ++n;
  }
  EXPECT_GE(n, 9);
}

TEST(BadInput, NonFiniteNodeOfARemainingElementIsNamed) {
  Block b = fragtest::make_block(2, 1, 1, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh);
  s.v[3 * static_cast<std::size_t>(b.node(0, 0, 0))] = std::nan("");
  try {
    find(b.mesh, s);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find("nodes/velocity"), std::string::npos) << e.what();
  }
  // the same node under a converted element only: no error
  s.status[0] = 1;
  EXPECT_EQ(find(b.mesh, s).fragments.size(), 1u);
}

// Nodes of a crushed element can coincide exactly; CGAL 5.5's quickhull reads
// out of bounds on repeated points (CGAL issue #6543), so they are removed first.
TEST(Geometry, HullOfPointsWithRepeatsIsTheHullOfTheDistinctPoints) {
  const double a = 2e-3, b = 3e-3, c = 5e-3;
  std::vector<double> pts;
  for (int rep = 0; rep < 3; ++rep)
    for (int i = 0; i < 8; ++i) pts.insert(pts.end(), {(i & 1) * a, ((i >> 1) & 1) * b, ((i >> 2) & 1) * c});
  pts.insert(pts.end(), {a / 2, b / 2, c / 2, a / 2, b / 2, c / 2});  // an interior point, twice
  auto r = frag::fragfind::convex_hull(pts);
  EXPECT_NEAR(r.volume, a * b * c, 1e-12 * a * b * c);
  EXPECT_NEAR(r.area, 2 * (a * b + b * c + c * a), 1e-12 * (a * b + b * c + c * a));
}

// A snapshot of a faces-mode run (the mesh split along crack faces) carries
// its own nodes and connectivity: the elements on either side of a plane of
// split nodes are separate fragments, with no element converted; the split
// nodes on a symmetry plane stay on it.
TEST(Components, SplitMeshSnapshotSeparatesAlongTheCrack) {
  Block b = fragtest::make_block(4, 2, 2, 1e-3, 1e-3, 1e-3);
  fragtest::add_symmetry_plane(b, 1, "ymin");
  auto s = fragtest::rest_snapshot(b.mesh);
  // copy every node of the plane x = 2 mm for the elements with i >= 2
  const std::size_t nn = b.mesh.num_nodes();
  std::vector<std::int64_t> copy(nn, -1);
  s.node_id = b.mesh.node_id;
  s.conn = b.mesh.conn;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 2; ++j) {
      const auto n = static_cast<std::size_t>(b.node(2, j, k));
      copy[n] = static_cast<std::int64_t>(s.node_id.size());
      s.node_id.push_back(1000 + static_cast<std::int64_t>(n));
      for (int c = 0; c < 3; ++c) s.x.push_back(s.x[3 * n + c]);
      for (int c = 0; c < 3; ++c) s.v.push_back(s.v[3 * n + c]);
    }
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 2; i < 4; ++i)
        for (int a = 0; a < 8; ++a) {
          auto& c = s.conn[8 * static_cast<std::size_t>(b.elem(i, j, k)) + a];
          if (copy[static_cast<std::size_t>(c)] >= 0) c = copy[static_cast<std::size_t>(c)];
        }
  const auto whole = find(b.mesh, fragtest::rest_snapshot(b.mesh));
  EXPECT_EQ(whole.fragments.size(), 1u);
  const auto r = find(b.mesh, s);
  ASSERT_EQ(r.fragments.size(), 2u);
  EXPECT_EQ(r.fragments.n_elements[0], 8);
  EXPECT_EQ(r.fragments.n_elements[1], 8);
  const double me = fragtest::kRho * 1e-9;
  EXPECT_NEAR(r.fragments.mass[0] + r.fragments.mass[1], 16 * me, 1e-14 * me);
  for (int f = 0; f < 2; ++f) EXPECT_EQ(r.fragments.symmetry_planes[f] & 1u, 1u);  // both touch y = 0
}

// An eroding run (distorted_solids = "erode"): the snapshot's elements/mass
// is each element's own mass plus what eroded neighbours left at its
// corners. A 4 x 1 x 1 bar whose element 1 eroded (status 2), its mass
// carried half by element 0 and half by element 2: two fragments whose
// masses are the carried ones, and the bar's whole mass is in them.
TEST(Components, ErodedMassIsCountedWithTheFragmentsThatCarryIt) {
  Block b = fragtest::make_block(4, 1, 1, 1e-3, 1e-3, 1e-3);
  auto s = fragtest::rest_snapshot(b.mesh);
  const double me = fragtest::kRho * 1e-9;
  s.status[static_cast<std::size_t>(b.elem(1, 0, 0))] = 2;
  s.mass.assign(4, me);
  s.mass[static_cast<std::size_t>(b.elem(0, 0, 0))] = 1.5 * me;
  s.mass[static_cast<std::size_t>(b.elem(1, 0, 0))] = me;  // not counted: eroded
  s.mass[static_cast<std::size_t>(b.elem(2, 0, 0))] = 1.5 * me;
  const auto r = find(b.mesh, s);
  ASSERT_EQ(r.fragments.size(), 2u);
  EXPECT_NEAR(r.fragments.mass[0], 2.5 * me, 1e-14 * me);  // elements 2 and 3
  EXPECT_NEAR(r.fragments.mass[1], 1.5 * me, 1e-14 * me);  // element 0
  EXPECT_NEAR(r.fragments.mass[0] + r.fragments.mass[1], r.initial_debris_mass, 1e-14 * me);
}

// Faces mode: a block of 2 x 1 x 1 split along the face between its elements
// (element 1 took copies of the four nodes at x = h). While some node pair of
// that face has opened less than crack_open (d_max / delta_c), the cohesive
// traction still binds: one fragment. Once all four pairs are past it: two.
TEST(Kernels, CrackFacesBindUntilFullyOpen) {
  auto b = fragtest::make_block(2, 1, 1, 1e-3, 1e-3, 1e-3);
  Snapshot s = fragtest::rest_snapshot(b.mesh, 1e-5, 10);
  s.node_id = b.mesh.node_id;
  s.conn = b.mesh.conn;
  const std::size_t e1 = static_cast<std::size_t>(b.elem(1, 0, 0));
  std::int64_t next = static_cast<std::int64_t>(b.mesh.num_nodes());
  for (int c = 0; c < 8; ++c) {
    auto& n = s.conn[8 * e1 + static_cast<std::size_t>(c)];
    if (b.mesh.x[3 * static_cast<std::size_t>(n)] != 1e-3) continue;
    s.node_id.push_back(1000 + n);
    for (int q = 0; q < 3; ++q) s.x.push_back(b.mesh.x[3 * static_cast<std::size_t>(n) + q] + (q == 0 ? 1e-5 : 0));
    s.v.insert(s.v.end(), {0.0, 0.0, 0.0});
    n = next++;
  }
  // The face id of the solver's table: 6 x (global id of the smaller side) + its local face normal to x.
  const std::int64_t a = std::min(b.mesh.elem_id[0], b.mesh.elem_id[1]);
  std::int64_t face = -1;
  for (std::int64_t k = 0; k < 6; ++k) {
    s.crack_face.assign(4, 6 * a + k);
    s.crack_opening.assign(4, 0.5);  // binding: only the interior face joins the two
    try {
      if (find(b.mesh, s).fragments.size() == 1) face = 6 * a + k;
    } catch (const Error&) {  // not an interior face of the mesh
    }
  }
  ASSERT_GE(face, 0) << "no local face of element 0 is the interior face";
  s.crack_face.assign(4, face);
  s.crack_opening.assign(4, 2.0);  // every pair past delta_c: two pieces
  EXPECT_EQ(find(b.mesh, s).fragments.size(), 2u);
  s.crack_opening = {2.0, 2.0, 2.0, 0.5};  // one pair still under delta_c
  EXPECT_EQ(find(b.mesh, s).fragments.size(), 1u);
  Params p;
  p.crack_open = 0.4;  // a lower threshold: that pair counts as open
  EXPECT_EQ(find(b.mesh, s, p).fragments.size(), 2u);
  s.crack_face.assign(3, face);  // a pair not separated yet: the face shares a node
  s.crack_opening.assign(3, 2.0);
  EXPECT_EQ(find(b.mesh, s).fragments.size(), 1u);
  // Without any crack rows the split nodes alone separate the two.
  s.crack_face.clear();
  s.crack_opening.clear();
  EXPECT_EQ(find(b.mesh, s).fragments.size(), 2u);
}
