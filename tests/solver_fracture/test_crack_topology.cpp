// Cracks along faces: face table, node splitting, insertion, per-face flaws
// (solver/crack_topology.h, crack_insertion.h, weibull.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <set>

#include "frag/error.h"
#include "solver/crack_insertion.h"
#include "solver/crack_topology.h"
#include "solver/weibull.h"

using namespace frag::fracture;
using frag::ElementType;
using frag::MeshDomain;

namespace {

// A structured block of hexahedra (nz > 0) or quadrilaterals (nz == 0) with
// random element masses, corner shares, nodal masses and velocities. Global
// ids: node (i, j, k) and element (i, j, k) in lexicographic order; storage
// order may be permuted (perm_seed != 0) for elements and nodes.
struct Block {
  ElementType type;
  int nx, ny, nz, npe;
  std::vector<double> x, v, m;         // per node
  std::vector<std::int64_t> node_id;   // per node
  std::vector<std::int32_t> conn;      // per element
  std::vector<std::int64_t> elem_id;
  std::vector<double> share;           // npe per element
  double h = 1e-3;

  Block(int a, int b, int c, unsigned seed, unsigned perm_seed = 0)
      : type(c > 0 ? ElementType::hex8 : ElementType::quad4), nx(a), ny(b), nz(c), npe(c > 0 ? 8 : 4) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    const int kz = nz > 0 ? nz + 1 : 1;
    const std::size_t nn = static_cast<std::size_t>((nx + 1) * (ny + 1) * kz);
    const std::size_t ne = static_cast<std::size_t>(nx * ny * std::max(nz, 1));
    // Storage permutations: slot of node gid n, slot of element gid e.
    std::vector<std::int32_t> nslot(nn), eslot(ne);
    std::iota(nslot.begin(), nslot.end(), 0);
    std::iota(eslot.begin(), eslot.end(), 0);
    if (perm_seed) {
      std::shuffle(nslot.begin(), nslot.end(), std::mt19937_64(perm_seed));
      std::shuffle(eslot.begin(), eslot.end(), std::mt19937_64(perm_seed + 1));
    }
    x.assign(3 * nn, 0);
    v.assign(3 * nn, 0);
    node_id.assign(nn, 0);
    auto nid = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
    for (int k = 0; k < kz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
          const std::size_t s = static_cast<std::size_t>(nslot[static_cast<std::size_t>(nid(i, j, k))]);
          node_id[s] = nid(i, j, k);
          x[3 * s] = h * i + 0.1 * h * U(g);
          x[3 * s + 1] = h * j + 0.1 * h * U(g);
          x[3 * s + 2] = nz > 0 ? h * k + 0.1 * h * U(g) : 0.0;
          v[3 * s] = 1000 + 300 * U(g);
          v[3 * s + 1] = 300 * U(g);
          v[3 * s + 2] = nz > 0 ? 300 * U(g) : 0.0;
        }
    conn.assign(static_cast<std::size_t>(npe) * ne, 0);
    elem_id.assign(ne, 0);
    share.assign(static_cast<std::size_t>(npe) * ne, 0);
    m.assign(nn, 0);
    std::int64_t e = 0;
    for (int k = 0; k < std::max(nz, 1); ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i, ++e) {
          std::vector<int> c;
          if (nz > 0)
            c = {nid(i, j, k),     nid(i + 1, j, k),     nid(i + 1, j + 1, k),     nid(i, j + 1, k),
                 nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1), nid(i, j + 1, k + 1)};
          else
            c = {nid(i, j, 0), nid(i + 1, j, 0), nid(i + 1, j + 1, 0), nid(i, j + 1, 0)};
          const std::size_t s = static_cast<std::size_t>(eslot[static_cast<std::size_t>(e)]);
          elem_id[s] = e;
          const double me = 7.89e-6 * (1 + 0.3 * U(g));
          for (int a = 0; a < npe; ++a) {
            const std::size_t q = static_cast<std::size_t>(npe) * s + static_cast<std::size_t>(a);
            conn[q] = nslot[static_cast<std::size_t>(c[static_cast<std::size_t>(a)])];
            // Corner shares: m_e / npe for hexahedra; uneven (as area weights in axisymmetry) for quads.
            share[q] = nz > 0 ? me / 8 : me * (0.15 + 0.1 * a) ;
          }
        }
    for (std::size_t q = 0; q < conn.size(); ++q) m[static_cast<std::size_t>(conn[q])] += share[q];
    base = static_cast<std::int64_t>(nn);
  }
  std::size_t nn() const { return m.size(); }
  std::size_t ne() const { return elem_id.size(); }
  std::int64_t base = 0;  // the largest node id of the unsplit mesh + 1
  std::int64_t id_base() const { return base; }
};

// Applies a split result to the block's per-node arrays.
void apply(Block& b, const SplitResult& r) {
  distribute_corner_shares(r, b.share, b.m);
  extend_per_node(r, b.x, 3);
  extend_per_node(r, b.v, 3);
  extend_per_node(r, b.node_id);
  for (std::size_t j = 0; j < r.size(); ++j) b.node_id[r.first_new + j] = r.id[j];
}

std::vector<std::int32_t> all_faces(const std::vector<std::uint8_t>& broken) {
  std::vector<std::int32_t> f;
  for (std::size_t i = 0; i < broken.size(); ++i)
    if (broken[i]) f.push_back(static_cast<std::int32_t>(i));
  return f;
}

struct Totals {
  double mass = 0, p[3] = {0, 0, 0}, ke = 0, pscale = 0;
};
Totals totals(const Block& b) {
  Totals t;
  for (std::size_t n = 0; n < b.nn(); ++n) {
    double v2 = 0;
    for (int k = 0; k < 3; ++k) {
      t.p[k] += b.m[n] * b.v[3 * n + static_cast<std::size_t>(k)];
      v2 += b.v[3 * n + static_cast<std::size_t>(k)] * b.v[3 * n + static_cast<std::size_t>(k)];
    }
    t.mass += b.m[n];
    t.ke += 0.5 * b.m[n] * v2;
    t.pscale += b.m[n] * std::sqrt(v2);
  }
  return t;
}

// The split is right when (i) every unbroken face has the same nodes on its
// two sides, and (ii) at every node, the elements around it form one group
// across unbroken faces containing that node (else it should have split).
void expect_groups_right(const Block& b, const FaceTable& t, const std::vector<std::uint8_t>& broken) {
  std::vector<std::int32_t> na(static_cast<std::size_t>(t.npf)), nb(static_cast<std::size_t>(t.npf));
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (broken[i]) continue;
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 1, nb);
    EXPECT_EQ(na, nb) << "unbroken face " << t.id[i];
  }
  std::vector<std::vector<std::size_t>> star(b.nn());
  for (std::size_t q = 0; q < b.conn.size(); ++q) star[static_cast<std::size_t>(b.conn[q])].push_back(q / static_cast<std::size_t>(b.npe));
  for (std::size_t n = 0; n < b.nn(); ++n) {
    ASSERT_FALSE(star[n].empty()) << "node " << n << " without elements";
    std::set<std::size_t> seen{star[n][0]}, todo{star[n][0]};
    while (!todo.empty()) {
      const std::size_t e = *todo.begin();
      todo.erase(todo.begin());
      for (int f = 0; f < t.fpe; ++f) {
        const std::int32_t i = t.face_of[static_cast<std::size_t>(t.fpe) * e + static_cast<std::size_t>(f)];
        if (i < 0 || broken[static_cast<std::size_t>(i)]) continue;
        face_nodes(t, b.conn, i, 0, na);
        if (std::find(na.begin(), na.end(), static_cast<std::int32_t>(n)) == na.end()) continue;
        const std::size_t o = static_cast<std::size_t>(t.elem[2 * static_cast<std::size_t>(i)]) == e
                                  ? static_cast<std::size_t>(t.elem[2 * static_cast<std::size_t>(i) + 1])
                                  : static_cast<std::size_t>(t.elem[2 * static_cast<std::size_t>(i)]);
        if (seen.insert(o).second) todo.insert(o);
      }
    }
    EXPECT_EQ(seen.size(), std::set<std::size_t>(star[n].begin(), star[n].end()).size()) << "node " << b.node_id[n];
  }
}

// Element gid -> its node gids, and node gid -> (mass, position): the mesh as
// global ids see it, whatever the storage order.
std::map<std::int64_t, std::vector<std::int64_t>> by_gid(const Block& b) {
  std::map<std::int64_t, std::vector<std::int64_t>> out;
  for (std::size_t e = 0; e < b.ne(); ++e) {
    auto& l = out[b.elem_id[e]];
    for (int a = 0; a < b.npe; ++a)
      l.push_back(b.node_id[static_cast<std::size_t>(b.conn[static_cast<std::size_t>(b.npe) * e + static_cast<std::size_t>(a)])]);
  }
  return out;
}
std::map<std::int64_t, std::array<double, 4>> nodes_by_gid(const Block& b) {
  std::map<std::int64_t, std::array<double, 4>> out;
  for (std::size_t n = 0; n < b.nn(); ++n) out[b.node_id[n]] = {b.m[n], b.x[3 * n], b.x[3 * n + 1], b.x[3 * n + 2]};
  return out;
}

// Random broken flags (fraction q), by face id so that any storage order breaks the same faces.
std::vector<std::uint8_t> random_broken(const FaceTable& t, double q, unsigned seed) {
  std::vector<std::uint8_t> br(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::mt19937_64 g(seed * 1000003ull + static_cast<std::uint64_t>(t.id[i]));
    br[i] = std::uniform_real_distribution<double>(0, 1)(g) < q;
  }
  return br;
}

// Number of pieces: elements joined when they share a node.
std::size_t pieces(const Block& b) {
  std::vector<std::size_t> p(b.ne());
  std::iota(p.begin(), p.end(), 0);
  std::function<std::size_t(std::size_t)> find = [&](std::size_t i) { return p[i] == i ? i : p[i] = find(p[i]); };
  std::vector<std::int64_t> owner(b.nn(), -1);
  for (std::size_t q = 0; q < b.conn.size(); ++q) {
    const std::size_t e = q / static_cast<std::size_t>(b.npe), n = static_cast<std::size_t>(b.conn[q]);
    if (owner[n] < 0) owner[n] = static_cast<std::int64_t>(e);
    else p[find(e)] = find(static_cast<std::size_t>(owner[n]));
  }
  std::set<std::size_t> roots;
  for (std::size_t e = 0; e < b.ne(); ++e) roots.insert(find(e));
  return roots.size();
}

}  // namespace

TEST(CrackFaces, InteriorFacesOfABlockWithOutwardNormalsFromSideA) {
  for (int nz : {3, 0}) {
    Block b(4, 3, nz, 1);
    const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
    const std::size_t expect = nz > 0 ? static_cast<std::size_t>(3 * 3 * 3 + 4 * 2 * 3 + 4 * 3 * 2)
                                      : static_cast<std::size_t>(3 * 3 + 4 * 2);
    EXPECT_EQ(t.size(), expect);
    std::size_t boundary = static_cast<std::size_t>(std::count(t.face_of.begin(), t.face_of.end(), -1));
    EXPECT_EQ(boundary, nz > 0 ? static_cast<std::size_t>(2 * (4 * 3 + 3 * 3 + 4 * 3)) : static_cast<std::size_t>(2 * (4 + 3)));
    std::vector<std::int32_t> na(static_cast<std::size_t>(t.npf)), nb(static_cast<std::size_t>(t.npf));
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (i > 0) {
        EXPECT_LT(t.id[i - 1], t.id[i]);
      }
      const std::size_t a = static_cast<std::size_t>(t.elem[2 * i]), c = static_cast<std::size_t>(t.elem[2 * i + 1]);
      EXPECT_LT(b.elem_id[a], b.elem_id[c]);
      EXPECT_EQ(t.id[i], t.fpe * b.elem_id[a] + t.local[2 * i]);
      face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
      face_nodes(t, b.conn, static_cast<std::int32_t>(i), 1, nb);
      EXPECT_EQ(na, nb);
      // The normal points from a's centre to b's.
      std::vector<double> xf;
      for (auto n : na) xf.insert(xf.end(), {b.x[3 * static_cast<std::size_t>(n)], b.x[3 * static_cast<std::size_t>(n) + 1], b.x[3 * static_cast<std::size_t>(n) + 2]});
      const FaceGeometry g = face_geometry(b.type, nz > 0 ? MeshDomain::full3d : MeshDomain::plane_strain, xf);
      double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
      for (int q = 0; q < b.npe; ++q)
        for (int k = 0; k < 3; ++k) {
          ca[k] += b.x[3 * static_cast<std::size_t>(b.conn[static_cast<std::size_t>(b.npe) * a + static_cast<std::size_t>(q)]) + static_cast<std::size_t>(k)] / b.npe;
          cb[k] += b.x[3 * static_cast<std::size_t>(b.conn[static_cast<std::size_t>(b.npe) * c + static_cast<std::size_t>(q)]) + static_cast<std::size_t>(k)] / b.npe;
        }
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += g.normal[k] * (cb[k] - ca[k]);
      EXPECT_GT(dot, 0.5 * b.h) << "face " << t.id[i];
      EXPECT_NEAR(g.area, nz > 0 ? b.h * b.h : b.h, 0.5 * b.h * (nz > 0 ? b.h : 1.0));
    }
  }
}

TEST(CrackFaces, GeometryOfAUnitFaceAndOfARingEdge) {
  const std::vector<double> sq = {0, 0, 0, 0, 1, 0, 1, 1, 0, 1, 0, 0};  // face 0 of the unit cube: 0-3-2-1
  FaceGeometry g = face_geometry(ElementType::hex8, MeshDomain::full3d, sq);
  EXPECT_NEAR(g.area, 1.0, 1e-15);
  EXPECT_NEAR(g.normal[2], -1.0, 1e-15);
  const std::vector<double> e = {0.02, 0.1, 0, 0.02, 0.103, 0};  // an edge parallel to the axis at r = 2 cm
  g = face_geometry(ElementType::quad4, MeshDomain::axisymmetric, e);
  EXPECT_NEAR(g.area, 2 * std::numbers::pi * 0.02 * 0.003, 1e-15);  // the cylinder the edge sweeps
  EXPECT_NEAR(g.normal[0], 1.0, 1e-15);  // edge going up (+z): outward is +r
  g = face_geometry(ElementType::quad4, MeshDomain::plane_strain, e);
  EXPECT_NEAR(g.area, 0.003, 1e-15);
}

TEST(CrackFaces, NodeAreasAddUpToTheFaceAndWeightTheRingByRadius) {
  // A plane trapezoid (not a parallelogram): the node areas are the integrals of the
  // bilinear shape functions (checked against a fine midpoint rule) and add up to the area.
  const double P[4][2] = {{0, 0}, {2, 0}, {1, 1}, {0, 1}};  // (xi, eta) = (-,-) (+,-) (+,+) (-,+)
  std::vector<double> tz;
  for (auto& p : P) tz.insert(tz.end(), {p[0], p[1], 0.0});
  double a[4];
  face_node_areas(ElementType::hex8, MeshDomain::full3d, tz, a);
  const int n = 400;
  double fine[4] = {0, 0, 0, 0};
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double xi = -1 + (2 * i + 1.0) / n, eta = -1 + (2 * j + 1.0) / n;
      double xx = 0, xe = 0, yx = 0, ye = 0;
      for (int k = 0; k < 4; ++k) {
        xx += 0.25 * sx[k] * (1 + sy[k] * eta) * P[k][0];
        yx += 0.25 * sx[k] * (1 + sy[k] * eta) * P[k][1];
        xe += 0.25 * sy[k] * (1 + sx[k] * xi) * P[k][0];
        ye += 0.25 * sy[k] * (1 + sx[k] * xi) * P[k][1];
      }
      for (int k = 0; k < 4; ++k) fine[k] += 0.25 * (1 + sx[k] * xi) * (1 + sy[k] * eta) * std::abs(xx * ye - xe * yx) * 4.0 / (n * n);
    }
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(a[k], fine[k], 1e-5) << k;
  EXPECT_NEAR(a[0] + a[1] + a[2] + a[3], 1.5, 1e-14);
  EXPECT_NEAR(a[0] + a[1] + a[2] + a[3], face_geometry(ElementType::hex8, MeshDomain::full3d, tz).area, 1e-14);
  EXPECT_GT(a[1], a[2]);  // the wide end carries more
  // Axisymmetric: the ring area 2 pi r L, with more of it at the outer node.
  const std::vector<double> e = {0.01, 0, 0, 0.03, 0, 0};
  double r[2];
  face_node_areas(ElementType::quad4, MeshDomain::axisymmetric, e, r);
  EXPECT_NEAR(r[0] + r[1], face_geometry(ElementType::quad4, MeshDomain::axisymmetric, e).area, 1e-15);
  EXPECT_GT(r[1], r[0]);
  EXPECT_NEAR(r[0], 2 * std::numbers::pi * 0.02 * (2 * 0.01 + 0.03) / 6, 1e-15);
}

TEST(CrackSplit, ConservesMassMomentumAndKineticEnergy) {
  for (int nz : {4, 0}) {
    Block b(5, 4, nz, 7);
    const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
    const auto broken = random_broken(t, 0.35, 3);
    const Totals before = totals(b);
    const auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
    ASSERT_GT(r.size(), 10u);
    apply(b, r);
    const Totals after = totals(b);
    EXPECT_NEAR(after.mass / before.mass, 1.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((after.p[k] - before.p[k]) / before.pscale, 0.0, 1e-12) << k;
    EXPECT_NEAR(after.ke / before.ke, 1.0, 1e-14);
    // Each node's mass is the lumped share of the elements now around it.
    std::vector<double> gathered(b.nn(), 0.0);
    for (std::size_t q = 0; q < b.conn.size(); ++q) gathered[static_cast<std::size_t>(b.conn[q])] += b.share[q];
    for (std::size_t n = 0; n < b.nn(); ++n) EXPECT_NEAR(b.m[n], gathered[n], 1e-12 * gathered[n]) << n;
    // Copies start where their parents are, with their velocity.
    for (std::size_t j = 0; j < r.size(); ++j)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(b.x[3 * (r.first_new + j) + static_cast<std::size_t>(k)], b.x[3 * static_cast<std::size_t>(r.parent[j]) + static_cast<std::size_t>(k)]);
        EXPECT_EQ(b.v[3 * (r.first_new + j) + static_cast<std::size_t>(k)], b.v[3 * static_cast<std::size_t>(r.parent[j]) + static_cast<std::size_t>(k)]);
      }
    expect_groups_right(b, t, broken);
    // The id of a copy: base + npe g + c, g the smallest element id of its group, c its corner there.
    for (std::size_t j = 0; j < r.size(); ++j) {
      std::int64_t g = INT64_MAX, c = -1;
      for (auto k = r.corner_offset[j]; k < r.corner_offset[j + 1]; ++k) {
        const std::int32_t q = r.corner[static_cast<std::size_t>(k)];
        const std::int64_t e = b.elem_id[static_cast<std::size_t>(q / b.npe)];
        if (e < g) {
          g = e;
          c = q % b.npe;
        }
      }
      EXPECT_EQ(r.id[j], b.id_base() + b.npe * g + c);
    }
    // Global ids stay unique.
    std::set<std::int64_t> ids(b.node_id.begin(), b.node_id.end());
    EXPECT_EQ(ids.size(), b.nn());
  }
}

TEST(CrackSplit, ANodeSharedByEightElementsWhoseFacesAllBreakGetsEightCopies) {
  Block b(2, 2, 2, 11);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  ASSERT_EQ(t.size(), 12u);
  std::vector<std::uint8_t> broken(t.size(), 1);
  const auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  // Node 13, the centre, is corner 6 of element 0 ... corner 0 of element 7: now eight distinct nodes.
  std::set<std::int32_t> centre;
  for (std::size_t e = 0; e < 8; ++e)
    for (int a = 0; a < 8; ++a) {
      const std::int32_t n = b.conn[8 * e + static_cast<std::size_t>(a)];
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += std::pow(b.x[3 * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)] - b.x[3 * 13 + static_cast<std::size_t>(k)], 2);
      if (d2 == 0) centre.insert(n);
    }
  EXPECT_EQ(centre.size(), 8u);
  EXPECT_TRUE(centre.count(13));  // the original stays with element 0 (the smallest id)
  EXPECT_EQ(b.conn[6], 13);
  // Every element is now on its own: 8 x 8 nodes, 8 pieces.
  EXPECT_EQ(b.nn(), 64u);
  EXPECT_EQ(pieces(b), 8u);
  expect_groups_right(b, t, broken);
}

TEST(CrackSplit, EveryNodeOfOneElementSplitsInOneCall) {
  Block b(3, 3, 3, 5);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  const std::size_t centre = 13;
  std::vector<std::uint8_t> broken(t.size(), 0);
  for (int f = 0; f < 6; ++f) broken[static_cast<std::size_t>(t.face_of[6 * centre + static_cast<std::size_t>(f)])] = 1;
  const auto before = b.conn;
  const Totals t0 = totals(b);
  const auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  ASSERT_EQ(r.size(), 8u);  // one per node of the centre element
  // The centre element shares no node with the others any more.
  std::set<std::int32_t> mine(b.conn.begin() + 8 * centre, b.conn.begin() + 8 * centre + 8), others;
  for (std::size_t q = 0; q < b.conn.size(); ++q)
    if (q / 8 != centre) others.insert(b.conn[q]);
  for (auto n : mine) EXPECT_FALSE(others.count(n)) << n;
  // Where the centre has the smallest id around a node (its corner 6: elements 13..26),
  // it keeps the node and the other seven take the copy; elsewhere the centre takes it.
  EXPECT_EQ(b.conn[8 * centre + 6], before[8 * centre + 6]);
  for (int a = 0; a < 8; ++a)
    if (a != 6) {
      EXPECT_GE(b.conn[8 * centre + static_cast<std::size_t>(a)], 64) << a;
    }
  for (std::size_t q = 0; q < b.conn.size(); ++q)
    if (q / 8 != centre && before[q] != before[8 * centre + 6]) {
      EXPECT_EQ(b.conn[q], before[q]);  // the others keep their nodes, but for that one
    }
  EXPECT_EQ(pieces(b), 2u);
  EXPECT_NEAR(totals(b).mass / t0.mass, 1.0, 1e-12);
  for (int a = 0; a < 8; ++a)
    if (a != 6) {
      EXPECT_EQ(b.m[static_cast<std::size_t>(b.conn[8 * centre + static_cast<std::size_t>(a)])], b.share[8 * centre]);
    }
  expect_groups_right(b, t, broken);
}

TEST(CrackSplit, ALoneBrokenFaceSplitsNothingAPlaneOfThemCutsTheBlock) {
  Block b(3, 3, 3, 2);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  std::vector<std::uint8_t> broken(t.size(), 0);
  broken[static_cast<std::size_t>(t.face_of[6 * 13 + 1])] = 1;  // the top face of the centre element
  auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
  EXPECT_EQ(r.size(), 0u);  // the crack front holds every node
  // The whole plane z = h between layers 0 and 1: the block comes apart in two.
  std::vector<std::int32_t> fresh;
  for (std::size_t e = 0; e < 9; ++e) {
    const std::int32_t i = t.face_of[6 * e + 1];
    if (!broken[static_cast<std::size_t>(i)]) fresh.push_back(i);
    broken[static_cast<std::size_t>(i)] = 1;
  }
  r = split_nodes(t, broken, fresh, b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  EXPECT_EQ(r.size(), 16u);  // the 4 x 4 nodes of the plane
  EXPECT_EQ(pieces(b), 2u);
  expect_groups_right(b, t, broken);
}

// An element that has left the mesh (converted, eroded) joins nothing: in a
// 2 x 2 x 1 block, with the two elements of one diagonal removed, the other
// two meet only along the central edge, and its two nodes split between
// them, though no face is broken; the removed elements' corners stay where
// they were, and mass (their corners give nothing) is conserved exactly.
// With one element removed the other three still hang together across two
// faces and nothing splits; without the flags (every element in the mesh)
// nothing splits either.
TEST(CrackSplit, AnElementThatLeftJoinsNothing) {
  for (const unsigned perm : {0u, 7u}) {
    const Block b0(2, 2, 1, 11, perm);
    auto slot = [&](std::int64_t gid) {
      return static_cast<std::size_t>(std::find(b0.elem_id.begin(), b0.elem_id.end(), gid) - b0.elem_id.begin());
    };
    const std::size_t e0 = slot(0), e1 = slot(1), e2 = slot(2), e3 = slot(3);  // (0,0) (1,0) (0,1) (1,1)
    const FaceTable t = build_face_table(b0.type, b0.conn, b0.elem_id);
    const std::vector<std::uint8_t> broken(t.size(), 0);
    auto faces_of = [&](std::initializer_list<std::size_t> es) {
      std::vector<std::int32_t> f;
      for (const std::size_t e : es)
        for (int k = 0; k < 6; ++k)
          if (const std::int32_t i = t.face_of[6 * e + static_cast<std::size_t>(k)]; i >= 0) f.push_back(i);
      return f;
    };
    auto shared = [](const Block& b, std::size_t a, std::size_t c) {
      std::set<std::int32_t> na(b.conn.begin() + static_cast<std::ptrdiff_t>(8 * a), b.conn.begin() + static_cast<std::ptrdiff_t>(8 * a + 8));
      std::size_t n = 0;
      for (std::size_t k = 0; k < 8; ++k) n += na.count(b.conn[8 * c + k]);
      return n;
    };
    {  // the diagonal e1, e2 removed
      Block b = b0;
      std::vector<std::uint8_t> removed(4, 0);
      removed[e1] = removed[e2] = 1;
      for (std::size_t e : {e1, e2})
        for (std::size_t k = 0; k < 8; ++k) b.share[8 * e + k] = 0;  // a removed element's corners give nothing
      // its corners' mass already went to the others (as conversion and erosion leave it)
      std::fill(b.m.begin(), b.m.end(), 0.0);
      for (std::size_t q = 0; q < b.conn.size(); ++q) b.m[static_cast<std::size_t>(b.conn[q])] += b.share[q];
      const Totals before = totals(b);
      const std::vector<std::int32_t> old_conn = b.conn;
      ASSERT_EQ(shared(b, e0, e3), 2u);  // the central edge
      const auto r = split_nodes(t, broken, faces_of({e1, e2}), b.conn, b.elem_id, b.nn(), b.id_base(), removed);
      apply(b, r);
      EXPECT_EQ(r.size(), 2u);
      EXPECT_EQ(shared(b, e0, e3), 0u);
      for (std::size_t e : {e1, e2})
        for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(b.conn[8 * e + k], old_conn[8 * e + k]);
      for (std::size_t j = 0; j < r.size(); ++j) EXPECT_GE(r.id[j], b.id_base());
      const Totals after = totals(b);
      EXPECT_NEAR(after.mass, before.mass, 1e-15 * before.mass);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(after.p[k], before.p[k], 1e-15 * before.pscale);
      EXPECT_NEAR(after.ke, before.ke, 1e-14 * before.ke);
      for (std::size_t n = 0; n < b.nn(); ++n) EXPECT_GE(b.m[n], -1e-18) << "node " << n;
    }
    {  // the same faces, nobody removed: the block is whole
      Block b = b0;
      EXPECT_EQ(split_nodes(t, broken, faces_of({e1, e2}), b.conn, b.elem_id, b.nn(), b.id_base()).size(), 0u);
    }
    {  // only e1 removed: e0 - e2 - e3 still joined across faces
      Block b = b0;
      std::vector<std::uint8_t> removed(4, 0);
      removed[e1] = 1;
      EXPECT_EQ(split_nodes(t, broken, faces_of({e1}), b.conn, b.elem_id, b.nn(), b.id_base(), removed).size(), 0u);
    }
  }
}

TEST(CrackSplit, IncrementalSplittingEqualsOneShot) {
  for (int nz : {3, 0}) {
    Block once(5, 4, nz, 9), inc(5, 4, nz, 9);
    const FaceTable t = build_face_table(once.type, once.conn, once.elem_id);
    const auto broken = random_broken(t, 0.5, 8);
    apply(once, split_nodes(t, broken, all_faces(broken), once.conn, once.elem_id, once.nn(), once.id_base()));
    // The same faces in five batches, in random order.
    auto order = all_faces(broken);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(4));
    std::vector<std::uint8_t> now(t.size(), 0);
    for (std::size_t s = 0; s < 5; ++s) {
      std::vector<std::int32_t> batch;
      for (std::size_t i = s; i < order.size(); i += 5) {
        batch.push_back(order[i]);
        now[static_cast<std::size_t>(order[i])] = 1;
      }
      apply(inc, split_nodes(t, now, batch, inc.conn, inc.elem_id, inc.nn(), inc.id_base()));
    }
    EXPECT_EQ(by_gid(once), by_gid(inc));
    const auto a = nodes_by_gid(once), c = nodes_by_gid(inc);
    ASSERT_EQ(a.size(), c.size());
    for (const auto& [id, val] : a) {
      ASSERT_TRUE(c.count(id)) << id;
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(val[static_cast<std::size_t>(k)], c.at(id)[static_cast<std::size_t>(k)], 1e-12 * std::abs(val[0]) + 1e-18) << id;
    }
    expect_groups_right(inc, t, broken);
  }
}

TEST(CrackSplit, IdsDoNotDependOnStorageOrder) {
  for (int nz : {3, 0}) {
    Block plain(4, 4, nz, 12), shuffled(4, 4, nz, 12, 99);
    const std::size_t n0 = plain.nn();
    const FaceTable ta = build_face_table(plain.type, plain.conn, plain.elem_id);
    const FaceTable tb = build_face_table(shuffled.type, shuffled.conn, shuffled.elem_id);
    EXPECT_EQ(ta.id, tb.id);  // face ids from global ids only
    const auto ba = random_broken(ta, 0.4, 5), bb = random_broken(tb, 0.4, 5);
    EXPECT_EQ(ba, bb);
    apply(plain, split_nodes(ta, ba, all_faces(ba), plain.conn, plain.elem_id, plain.nn(), plain.id_base()));
    apply(shuffled, split_nodes(tb, bb, all_faces(bb), shuffled.conn, shuffled.elem_id, shuffled.nn(), shuffled.id_base()));
    EXPECT_GT(plain.nn(), n0 + 5);  // something split
    EXPECT_EQ(by_gid(plain), by_gid(shuffled));
  }
}

TEST(CrackSplit, CracksMeetingASymmetryPlaneKeepTheCopiesOnIt) {
  Block b(3, 3, 3, 4);
  // The plane x = 0: nodes with i = 0 (a sorted node set, as the mesh stores it).
  std::vector<std::int64_t> plane;
  for (std::size_t n = 0; n < b.nn(); ++n)
    if (b.node_id[n] % 4 == 0) plane.push_back(static_cast<std::int64_t>(n));
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  // No face of the table lies on the plane: boundary faces cannot break.
  std::vector<std::int32_t> na(4);
  for (std::size_t i = 0; i < t.size(); ++i) {
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
    int on = 0;
    for (auto n : na) on += std::binary_search(plane.begin(), plane.end(), static_cast<std::int64_t>(n));
    EXPECT_LE(on, 2);
  }
  // A crack normal to y at y = h, running into the plane.
  std::vector<std::uint8_t> broken(t.size(), 0);
  for (std::size_t e = 0; e < b.ne(); ++e)
    if ((b.elem_id[e] / 3) % 3 == 0) broken[static_cast<std::size_t>(t.face_of[6 * e + 4])] = 1;  // face 4: eta = +1
  auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  extend_node_set(r, plane);
  EXPECT_EQ(r.size(), 16u);
  EXPECT_EQ(plane.size(), 16u + 4u);  // the 4 plane nodes on the crack got copies, in the set
  EXPECT_TRUE(std::is_sorted(plane.begin(), plane.end()));
  for (auto n : plane) EXPECT_NEAR(b.x[3 * static_cast<std::size_t>(n)], 0.0, 0.1 * b.h + 1e-15);  // all on x = 0
  EXPECT_EQ(pieces(b), 2u);
  // A crack parallel to the plane, one layer in (x = h): no node of the plane splits.
  std::vector<std::uint8_t> more = broken;
  std::vector<std::int32_t> fresh;
  for (std::size_t e = 0; e < b.ne(); ++e)
    if (b.elem_id[e] % 3 == 0) {
      const std::int32_t i = t.face_of[6 * e + 3];  // face 3: xi = +1
      if (!more[static_cast<std::size_t>(i)]) fresh.push_back(i);
      more[static_cast<std::size_t>(i)] = 1;
    }
  const std::size_t plane_before = plane.size();
  r = split_nodes(t, more, fresh, b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  extend_node_set(r, plane);
  EXPECT_EQ(plane.size(), plane_before);
  EXPECT_EQ(pieces(b), 4u);  // two layers along the plane, two beyond, on each side of y = h
  expect_groups_right(b, t, more);
}

TEST(CrackSplit, QuadsAroundANodeGetFourCopies) {
  Block b(2, 2, 0, 3);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  ASSERT_EQ(t.size(), 4u);
  std::vector<std::uint8_t> broken(t.size(), 1);
  const Totals before = totals(b);
  const auto r = split_nodes(t, broken, all_faces(broken), b.conn, b.elem_id, b.nn(), b.id_base());
  apply(b, r);
  EXPECT_EQ(b.nn(), 16u);
  EXPECT_EQ(pieces(b), 4u);
  EXPECT_EQ(r.size(), 3u + 4u);  // centre: 3 new; the four edge midpoints: 1 each
  EXPECT_NEAR(totals(b).mass / before.mass, 1.0, 1e-12);
  EXPECT_NEAR(totals(b).ke / before.ke, 1.0, 1e-14);
  expect_groups_right(b, t, broken);
}

// Unit normals of the table's faces on a block's mesh (3 per face).
static std::vector<double> face_normals(const Block& b, const FaceTable& t) {
  std::vector<double> normal(3 * t.size());
  std::vector<std::int32_t> na(4);
  for (std::size_t i = 0; i < t.size(); ++i) {
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
    std::vector<double> xf;
    for (auto n : na) xf.insert(xf.end(), {b.x[3 * static_cast<std::size_t>(n)], b.x[3 * static_cast<std::size_t>(n) + 1], b.x[3 * static_cast<std::size_t>(n) + 2]});
    const FaceGeometry g = face_geometry(b.type, MeshDomain::full3d, xf);
    for (int k = 0; k < 3; ++k) normal[3 * i + static_cast<std::size_t>(k)] = g.normal[k];
  }
  return normal;
}

TEST(CrackInsertion, UniaxialTensionBreaksTheFacesNormalToIt) {
  Block b(4, 4, 4, 6);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  const std::vector<double> normal = face_normals(b, t);
  std::vector<double> factor(t.size(), 1.0), damage(b.ne(), 1.2), stress(6 * b.ne(), 0.0);
  for (std::size_t e = 0; e < b.ne(); ++e) {
    stress[6 * e] = 1e9;      // sigma_xx, tension
    stress[6 * e + 1] = 2e8;  // a smaller sigma_yy
  }
  std::vector<std::uint8_t> broken(t.size(), 0), can(b.ne(), 1);
  InsertionParams p;
  auto out = select_faces_to_break(p, t, broken, normal, factor, damage, stress, can);
  ASSERT_FALSE(out.empty());
  for (const auto& f : out) {
    EXPECT_GT(std::abs(normal[3 * static_cast<std::size_t>(f.face)]), 0.9) << "face " << t.id[static_cast<std::size_t>(f.face)];
    EXPECT_GT(f.tn, 0.8e9);
  }
  // Each element opens at most its own choice: no more faces than elements.
  EXPECT_LE(out.size(), b.ne());
  // Without the one-face rule and the most-normal rule every face in enough
  // tension breaks: above 150 MPa the faces normal to x (1 GPa) and to y
  // (200 MPa), 48 each; not those normal to z.
  p.one_face_per_element = false;
  p.most_normal_only = false;
  p.min_normal_traction = 1.5e8;
  out = select_faces_to_break(p, t, broken, normal, factor, damage, stress, can);
  EXPECT_EQ(out.size(), 96u);
  for (const auto& f : out) EXPECT_LT(std::abs(normal[3 * static_cast<std::size_t>(f.face) + 2]), 0.5);
  // Broken faces do not break again.
  std::vector<std::uint8_t> all(t.size(), 1);
  EXPECT_TRUE(select_faces_to_break(p, t, all, normal, factor, damage, stress, can).empty());
  // Compression, too little damage, or a material that does not crack: nothing breaks.
  for (auto& s : stress) s = -s;
  EXPECT_TRUE(select_faces_to_break(p, t, broken, normal, factor, damage, stress, can).empty());
  for (auto& s : stress) s = -s;
  std::vector<double> low(b.ne(), 0.9);
  EXPECT_TRUE(select_faces_to_break(p, t, broken, normal, factor, low, stress, can).empty());
  std::vector<std::uint8_t> none(b.ne(), 0);
  EXPECT_TRUE(select_faces_to_break(p, t, broken, normal, factor, damage, stress, none).empty());
}

// The most-normal rule: the flaws decide when a face breaks, the stress which
// way. Uniaxial tension along x with strong flaws on the faces normal to x
// (factor 1.1) and weak ones elsewhere (0.6): at damage 1 the faces normal
// to y and z are past their factors and in some tension, those normal to x
// not yet. Without the rule the weak faces normal to y open; with it
// nothing opens until the damage passes 1.1, and then only faces normal to x.
TEST(CrackInsertion, FlawsDecideWhenNotWhichWay) {
  Block b(4, 4, 4, 6);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  const std::vector<double> normal = face_normals(b, t);
  std::vector<double> factor(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) factor[i] = std::abs(normal[3 * i]) > 0.9 ? 1.1 : 0.6;
  std::vector<double> stress(6 * b.ne(), 0.0);
  for (std::size_t e = 0; e < b.ne(); ++e) {
    stress[6 * e] = 1e9;      // sigma_xx
    stress[6 * e + 1] = 5e7;  // a little tension across y
  }
  std::vector<std::uint8_t> broken(t.size(), 0), can(b.ne(), 1);
  std::vector<double> d1(b.ne(), 1.0), d2(b.ne(), 1.15);
  InsertionParams p;
  p.most_normal_only = false;
  auto out = select_faces_to_break(p, t, broken, normal, factor, d1, stress, can);
  ASSERT_FALSE(out.empty());
  for (const auto& f : out) EXPECT_GT(std::abs(normal[3 * static_cast<std::size_t>(f.face) + 1]), 0.9);  // normal to y
  p.most_normal_only = true;
  EXPECT_TRUE(select_faces_to_break(p, t, broken, normal, factor, d1, stress, can).empty());
  out = select_faces_to_break(p, t, broken, normal, factor, d2, stress, can);
  ASSERT_FALSE(out.empty());
  for (const auto& f : out) EXPECT_GT(std::abs(normal[3 * static_cast<std::size_t>(f.face)]), 0.9);  // normal to x
}

// The flaw field (weibull_field_factors): each point has exactly the
// three-parameter Weibull distribution, points close together (0.05 ell)
// nearly the same factor, points more than 2 ell apart independent; the
// factor depends only on the position and the seed, not on the order.
TEST(CrackFlaws, FieldHasTheWeibullMarginalAndAPhysicalCorrelationLength) {
  WeibullParams w;  // k 4, lambda 0.5, f0 0.55
  const double ell = 2e-3;
  const std::size_t n = 4000;
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0, ell);
  // n points on a grid of pitch 3 ell (independent), each jittered in its cell;
  // a partner of each at 0.05 ell, and one at 2.5 ell.
  std::vector<double> p(3 * n), near(3 * n), far(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double base[3] = {3 * ell * static_cast<double>(i % 20), 3 * ell * static_cast<double>((i / 20) % 20),
                            3 * ell * static_cast<double>(i / 400)};
    for (int q = 0; q < 3; ++q) {
      p[3 * i + q] = base[q] + u(g) - 0.3;  // negative coordinates too
      near[3 * i + q] = p[3 * i + q] + (q == 0 ? 0.05 * ell : 0.0);
      far[3 * i + q] = p[3 * i + q] + (q == 1 ? 2.5 * ell : 0.0);
    }
  }
  std::vector<double> f(n), fn(n), ff(n);
  weibull_field_factors(w, 5, p, ell, f);
  weibull_field_factors(w, 5, near, ell, fn);
  weibull_field_factors(w, 5, far, ell, ff);
  // marginal: Kolmogorov-Smirnov distance to F below the 1% critical value 1.63 / sqrt(n)
  std::vector<double> sorted = f;
  std::sort(sorted.begin(), sorted.end());
  double D = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double F = weibull_cdf(w, sorted[i]);
    D = std::max({D, std::fabs(F - static_cast<double>(i) / n), std::fabs(F - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(D, 1.63 / std::sqrt(static_cast<double>(n)));
  for (double x : f) EXPECT_GE(x, w.cutoff);
  auto corr = [&](const std::vector<double>& a, const std::vector<double>& b) {
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < n; ++i) {
      sab += (a[i] - ma) * (b[i] - mb);
      saa += (a[i] - ma) * (a[i] - ma);
      sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
  };
  EXPECT_GT(corr(f, fn), 0.9);                 // one flaw over a tenth of its length
  EXPECT_LT(std::fabs(corr(f, ff)), 0.06);     // independent beyond 2 ell (3.8 standard errors at n = 4000)
  // order and repetition: a shuffled copy gives the same factor per point
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(3));
  std::vector<double> q(3 * n), fq(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) q[3 * i + c] = p[3 * perm[i] + c];
  weibull_field_factors(w, 5, q, ell, fq);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(fq[i], f[perm[i]]);
  // another seed, another field
  std::vector<double> f2(n);
  weibull_field_factors(w, 6, p, ell, f2);
  EXPECT_LT(std::fabs(corr(f, f2)), 0.06);
  // bad input names the key
  try {
    weibull_field_factors(w, 5, p, 0.0, f);
    ADD_FAILURE() << "no error";
  } catch (const frag::Error& e) {
    EXPECT_NE(std::string(e.what()).find("flaw_correlation_length"), std::string::npos);
  }
}

TEST(CrackFlaws, FaceFactorsFollowTheFaceIdNotTheStorageOrder) {
  FaceWeibullParams p;
  const std::size_t n = 5000;
  std::vector<std::int64_t> id(n);
  for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::int64_t>(3 * i + 1);  // sparse ids, as faces are
  std::vector<double> area(n, 4e-6), f(n), g(n);
  weibull_face_factors(p, 42, id, area, 3 * n + 1, f);
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(2));
  std::vector<std::int64_t> id2(n);
  for (std::size_t i = 0; i < n; ++i) id2[i] = id[perm[i]];
  weibull_face_factors(p, 42, id2, area, 3 * n + 1, g);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(g[i], f[perm[i]]);
  // A stream of their own: not the element factors of the same ids and seed.
  std::vector<double> el(n);
  weibull_factors(p.weibull, 42, id, area, 3 * n + 1, el);
  std::size_t same = 0;
  for (std::size_t i = 0; i < n; ++i) same += el[i] == f[i];
  EXPECT_LT(same, 5u);
}

TEST(CrackFlaws, AreaScalingIsTheWeakestLinkOfASurface) {
  FaceWeibullParams p;
  // A section of area A survives a factor level as often whether it is one face or n.
  const double A = 4e-6;
  for (int n : {2, 4, 16})
    for (double f : {0.7, 0.9, 1.1, 1.3}) {
      const double one = 1 - weibull_face_cdf(p, f, A), many = std::pow(1 - weibull_face_cdf(p, f, A / n), n);
      EXPECT_NEAR(one, many, 1e-12) << n << " " << f;
    }
  // Drawn factors: the scale above the cut-off grows as (A_ref / A)^(1/k) for smaller faces.
  const std::size_t m = 100000;
  std::vector<std::int64_t> id(m);
  std::iota(id.begin(), id.end(), 0);
  std::vector<double> small(m, A / 4), big(m, A), fs(m), fb(m);
  weibull_face_factors(p, 9, id, small, static_cast<std::int64_t>(m), fs);
  weibull_face_factors(p, 9, id, big, static_cast<std::int64_t>(m), fb);
  const double c = p.weibull.cutoff;
  const double ms = std::accumulate(fs.begin(), fs.end(), 0.0) / m - c, mb = std::accumulate(fb.begin(), fb.end(), 0.0) / m - c;
  EXPECT_NEAR(ms / mb, std::pow(4.0, 1 / p.weibull.shape), 1e-9);  // same draws, scaled
  EXPECT_GE(*std::min_element(fb.begin(), fb.end()), c);
}

// crack_eligibility and spend_damage (crack_insertion.h): an element that is
// not flowing plastically does not crack (release shielding), and once one
// of its faces has opened, another face of it needs damage accumulated since.
TEST(CrackInsertion, ShieldedOrSpentElementsDoNotCrackAgain) {
  Block b(3, 1, 1, 8);
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  ASSERT_EQ(t.size(), 2u);  // faces 0|1 and 1|2
  std::vector<double> normal(3 * t.size(), 0.0), factor(t.size(), 1.0), stress(6 * b.ne(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) normal[3 * i] = 1.0;  // both faces normal to x
  for (std::size_t e = 0; e < b.ne(); ++e) stress[6 * e] = 5e8;    // sigma_xx, tension
  std::vector<double> damage(b.ne(), 1.5), spent(b.ne(), 0.0), rate(b.ne(), 1e4), eff(b.ne());
  std::vector<std::uint8_t> broken(t.size(), 0), material(b.ne(), 1), can(b.ne());
  InsertionParams p;
  p.one_face_per_element = false;
  p.damage_per_crack = true;  // the rule under test (off by default)
  auto select = [&] {
    crack_eligibility(p, damage, spent, rate, material, eff, can);
    return select_faces_to_break(p, t, broken, normal, factor, eff, stress, can);
  };
  // All three flow and are past their factor: both faces break.
  EXPECT_EQ(select().size(), 2u);
  // The middle element has stopped flowing (unloaded): neither of its faces breaks.
  rate[1] = 0.0;
  EXPECT_TRUE(select().empty());
  p.require_plastic_flow = false;
  EXPECT_EQ(select().size(), 2u);
  p.require_plastic_flow = true;
  rate[1] = 1e4;
  // Face 0|1 opens; elements 0 and 1 have spent damage 1.5.
  auto first = select();
  ASSERT_EQ(first.size(), 2u);
  first.resize(1);
  broken[static_cast<std::size_t>(first[0].face)] = 1;
  spend_damage(t, first, damage, spent);
  EXPECT_EQ(spent[0], 1.5);
  EXPECT_EQ(spent[1], 1.5);
  EXPECT_EQ(spent[2], 0.0);
  // Face 1|2: element 1 has nothing left, element 2 has 1.5: mean 0.75 < 1.
  EXPECT_TRUE(select().empty());
  // Element 1 accumulates 0.5 more: mean (0.5 + 2.0) / 2 >= 1 with element 2 at 2.0.
  damage[1] = 2.0;
  damage[2] = 2.0;
  auto second = select();
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(t.elem[2 * static_cast<std::size_t>(second[0].face) + 1], 2);
  // Without the rule the face would have broken at once.
  damage[1] = 1.5;
  damage[2] = 1.5;
  EXPECT_TRUE(select().empty());
  p.damage_per_crack = false;
  EXPECT_EQ(select().size(), 1u);
}

// damage_per_direction: with damage_per_crack, the damage an element spent on
// a broken face counts against the faces parallel to it only. In a 2 x 2 x 1
// block under equal tension along x and y, all four elements at damage 1.5
// (factors 1), the face between elements 0 and 1 (normal x) broken: per
// element, only the face 2|3 (whose elements spent nothing) may break; per
// direction, so may the two faces normal to y that cross the crack (0|2,
// 1|3), on the same damage. In a row of three, the face parallel to the
// broken one (1|2) still needs new damage either way.
TEST(CrackInsertion, OneCrackPerDamagePerDirection) {
  for (const bool per_direction : {false, true}) {
    InsertionParams p;
    p.one_face_per_element = false;
    p.most_normal_only = false;
    p.damage_per_crack = true;  // off by default
    p.damage_per_direction = per_direction;
    const int nd = spent_per_element(p, ElementType::hex8);
    EXPECT_EQ(nd, per_direction ? 3 : 1);
    for (const int nx : {2, 3}) {
      Block b(nx, nx == 2 ? 2 : 1, 1, 12);
      const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
      std::vector<double> normal(3 * t.size(), 0.0), factor(t.size(), 1.0), stress(6 * b.ne(), 0.0);
      for (std::size_t i = 0; i < t.size(); ++i) {
        const int d = face_direction(t.type, t.local[2 * i]);  // 2: normal x, 1: y, 0: z
        normal[3 * i + static_cast<std::size_t>(d == 2 ? 0 : d == 1 ? 1 : 2)] = 1.0;
      }
      for (std::size_t e = 0; e < b.ne(); ++e) stress[6 * e] = stress[6 * e + 1] = 5e8;  // sigma_xx = sigma_yy
      std::vector<double> damage(b.ne(), 1.5), spent(static_cast<std::size_t>(nd) * b.ne(), 0.0), rate(b.ne(), 1e4);
      std::vector<double> eff(static_cast<std::size_t>(nd) * b.ne());
      std::vector<std::uint8_t> broken(t.size(), 0), material(b.ne(), 1), can(b.ne());
      auto face_between = [&](std::int64_t ga, std::int64_t gb) {
        for (std::size_t i = 0; i < t.size(); ++i) {
          const std::int64_t a = b.elem_id[static_cast<std::size_t>(t.elem[2 * i])], c = b.elem_id[static_cast<std::size_t>(t.elem[2 * i + 1])];
          if ((a == ga && c == gb) || (a == gb && c == ga)) return static_cast<std::int32_t>(i);
        }
        return std::int32_t{-1};
      };
      auto select = [&] {
        crack_eligibility(p, damage, spent, rate, material, eff, can);
        std::set<std::int32_t> out;
        for (const auto& f : select_faces_to_break(p, t, broken, normal, factor, eff, stress, can)) out.insert(f.face);
        return out;
      };
      EXPECT_EQ(select().size(), t.size());  // all past their factor
      BreakingFace first;
      first.face = face_between(0, 1);
      ASSERT_GE(first.face, 0);
      broken[static_cast<std::size_t>(first.face)] = 1;
      spend_damage(t, std::span<const BreakingFace>(&first, 1), damage, spent);
      const std::set<std::int32_t> now = select();
      if (nx == 2) {
        EXPECT_TRUE(now.count(face_between(2, 3))) << "per_direction " << per_direction;
        EXPECT_EQ(now.count(face_between(0, 2)), per_direction ? 1u : 0u);
        EXPECT_EQ(now.count(face_between(1, 3)), per_direction ? 1u : 0u);
      } else {
        EXPECT_TRUE(now.empty()) << "the parallel face 1|2, per_direction " << per_direction;
      }
    }
  }
}

// Rule (5), nucleation_spacing l: a bar of 40 hexahedra along x, two through y,
// in uniform tension sigma_xx with uniform damage, the flaws smallest at
// x0 = 20 h and growing linearly away from it, so that every face normal to x
// has reached its factor at once (a smooth flaw field under a uniform strain).
//  - Without the rule, faces break all along the bar.
//  - With it, only the weakest face of the bar starts a crack (of the two at
//    x0, one per layer, at equal drive: the smaller index).
//  - While that crack has not come apart, the face that shares its nodes (the
//    other layer's: the crack's growth) breaks and nothing else: no crack
//    starts within l of it, and the flowing faces beside it, weaker than
//    those just beyond l, hold those too.
//  - Once the crack's release has stopped the elements within l from flowing,
//    the weakest face beyond l on each side starts a crack (Mott's picture).
//  - Once the crack has come apart, a face within l may start one again.
TEST(CrackInsertion, ANewCrackIsTheWeakestFaceOfItsNeighbourhood) {
  Block b(40, 2, 1, 9);
  for (auto& v : b.x) v = std::round(v / b.h) * b.h;  // a regular bar: centroids on the lattice
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  const std::vector<double> normal = face_normals(b, t);
  const std::size_t nf = t.size(), npf = static_cast<std::size_t>(t.npf);
  std::vector<double> centroid(3 * nf, 0.0);
  std::vector<std::int32_t> fnode(npf * nf);
  std::vector<std::int32_t> na(4);
  for (std::size_t i = 0; i < nf; ++i) {
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
    for (std::size_t k = 0; k < npf; ++k) {
      fnode[npf * i + k] = na[k];
      for (int q = 0; q < 3; ++q) centroid[3 * i + static_cast<std::size_t>(q)] += b.x[3 * static_cast<std::size_t>(na[k]) + static_cast<std::size_t>(q)] / 4;
    }
  }
  const double x0 = 20 * b.h, ell = 3.5 * b.h;
  std::vector<double> factor(nf), stress(6 * b.ne(), 0.0), damage(b.ne(), 1.0);
  for (std::size_t i = 0; i < nf; ++i) factor[i] = 0.8 + 0.01 * std::fabs(centroid[3 * i] - x0) / b.h;
  for (std::size_t e = 0; e < b.ne(); ++e) stress[6 * e] = 5e8;
  std::vector<std::uint8_t> broken(nf, 0), can(b.ne(), 1), cohesive(nf, 0), on(b.nn(), 0);
  auto x_normal = [&](std::size_t i) { return std::fabs(normal[3 * i]) > 0.9; };
  auto dist = [&](const BreakingFace& f) { return std::fabs(centroid[3 * static_cast<std::size_t>(f.face)] - x0); };
  InsertionParams p;
  p.one_face_per_element = false;
  p.most_normal_only = false;
  const auto all = select_faces_to_break(p, t, broken, normal, factor, damage, stress, can);
  EXPECT_EQ(all.size(), 2u * 39u);  // every interior face normal to x, in both layers
  p.nucleation_spacing = ell;
  const FaceGrid grid = build_face_grid(centroid, ell);
  NucleationInput nu{&grid, centroid, fnode, on, cohesive};
  auto select = [&] {
    // the nodes of the broken faces
    std::fill(on.begin(), on.end(), 0);
    for (std::size_t i = 0; i < nf; ++i)
      if (broken[i])
        for (std::size_t k = 0; k < npf; ++k) on[static_cast<std::size_t>(fnode[npf * i + k])] = 1;
    return select_faces_to_break(p, t, broken, normal, factor, damage, stress, can, &nu);
  };
  // 1. One crack starts, at x0.
  auto first = select();
  ASSERT_EQ(first.size(), 1u);
  const auto f0 = static_cast<std::size_t>(first[0].face);
  EXPECT_TRUE(x_normal(f0));
  EXPECT_NEAR(dist(first[0]), 0.0, 1e-9);
  broken[f0] = 1;
  cohesive[f0] = 1;
  // 2. It grows into the other layer; nothing else breaks.
  auto second = select();
  ASSERT_EQ(second.size(), 1u);
  EXPECT_NEAR(dist(second[0]), 0.0, 1e-9);
  const auto f1 = static_cast<std::size_t>(second[0].face);
  broken[f1] = 1;
  cohesive[f1] = 1;
  // 3. The release has stopped the three elements on each side of the crack
  //    from flowing (centres within 2.5 h): the weakest face beyond l on
  //    each side starts a crack.
  for (std::size_t e = 0; e < b.ne(); ++e) {
    const double xc = b.h * (static_cast<double>(b.elem_id[e] % 40) + 0.5);
    can[e] = std::fabs(xc - x0) < 3 * b.h ? 0 : 1;
  }
  auto third = select();
  ASSERT_EQ(third.size(), 2u);
  for (const auto& f : third) {
    EXPECT_TRUE(x_normal(static_cast<std::size_t>(f.face)));
    EXPECT_GT(dist(f), ell);
    EXPECT_LT(dist(f), ell + b.h);
  }
  EXPECT_LT(centroid[3 * static_cast<std::size_t>(third[0].face)] - x0, 0.0);
  EXPECT_GT(centroid[3 * static_cast<std::size_t>(third[1].face)] - x0, 0.0);
  // 4. The crack has come apart and everything flows: a face within l starts one.
  std::fill(can.begin(), can.end(), 1);
  cohesive[f0] = cohesive[f1] = 0;
  auto fourth = select();
  ASSERT_EQ(fourth.size(), 1u);
  EXPECT_NEAR(dist(fourth[0]), b.h, 1e-9);
}

// Rule (3'), compressive_growth: a wall in tension on one side and in
// compression on the other (the inner layers of an expanding thick cylinder).
// A crack through the tensile layers stops at the compressive ones unless the
// rule is on; with it the crack runs on through the failed compressive layers
// one face per call from its front, and a compressive face that touches no
// crack never breaks.
TEST(CrackInsertion, CompressiveGrowthCarriesACrackOnButStartsNone) {
  Block b(8, 4, 1, 9);
  for (auto& v : b.x) v = std::round(v / b.h) * b.h;
  const FaceTable t = build_face_table(b.type, b.conn, b.elem_id);
  const std::vector<double> normal = face_normals(b, t);
  const std::size_t nf = t.size(), npf = static_cast<std::size_t>(t.npf);
  std::vector<std::int32_t> fnode(npf * nf);
  std::vector<double> cy(nf, 0.0), cx(nf, 0.0);
  std::vector<std::int32_t> na(4);
  for (std::size_t i = 0; i < nf; ++i) {
    face_nodes(t, b.conn, static_cast<std::int32_t>(i), 0, na);
    for (std::size_t k = 0; k < npf; ++k) {
      fnode[npf * i + k] = na[k];
      cx[i] += b.x[3 * static_cast<std::size_t>(na[k])] / 4;
      cy[i] += b.x[3 * static_cast<std::size_t>(na[k]) + 1] / 4;
    }
  }
  const double x0 = 4 * b.h;
  auto on_column = [&](std::size_t i) { return std::fabs(normal[3 * i]) > 0.9 && std::fabs(cx[i] - x0) < 1e-9; };
  // Flaws: only the column of faces normal to x at x0 can break (factor 0.8 < D = 1).
  std::vector<double> factor(nf, 2.0), damage(b.ne(), 1.0), stress(6 * b.ne(), 0.0);
  for (std::size_t i = 0; i < nf; ++i)
    if (on_column(i)) factor[i] = 0.8;
  for (std::size_t e = 0; e < b.ne(); ++e) {
    const std::int64_t j = (b.elem_id[e] / 8) % 4;  // layer in y
    if (j >= 2) {
      stress[6 * e] = 5e8;  // outer layers: hoop tension
    } else {
      stress[6 * e] = -1e8;  // inner layers: compression, least along x (the face normal to x is the most normal)
      stress[6 * e + 1] = stress[6 * e + 2] = -3e8;
    }
  }
  std::vector<std::uint8_t> broken(nf, 0), can(b.ne(), 1), on(b.nn(), 0), cohesive(nf, 0);
  NucleationInput nu{nullptr, {}, fnode, on, cohesive};
  auto select = [&](const InsertionParams& p) {
    std::fill(on.begin(), on.end(), 0);
    for (std::size_t i = 0; i < nf; ++i)
      if (broken[i])
        for (std::size_t k = 0; k < npf; ++k) on[static_cast<std::size_t>(fnode[npf * i + k])] = 1;
    return select_faces_to_break(p, t, broken, normal, factor, damage, stress, can, &nu);
  };
  InsertionParams off, cg;
  cg.compressive_growth = true;
  // 1. Nothing broken yet: only the two tensile faces break, with or without the rule.
  for (const auto* p : {&off, &cg}) {
    const auto first = select(*p);
    ASSERT_EQ(first.size(), 2u);
    for (const auto& f : first) {
      EXPECT_TRUE(on_column(static_cast<std::size_t>(f.face)));
      EXPECT_GT(cy[static_cast<std::size_t>(f.face)], 2 * b.h);
      EXPECT_FALSE(f.compressive);
    }
  }
  for (const auto& f : select(off)) broken[static_cast<std::size_t>(f.face)] = 1;
  // 2. Without the rule the crack stops at the compressive layers.
  EXPECT_TRUE(select(off).empty());
  // 3. With it, the crack runs on through them from its front, one layer per call.
  for (double y : {1.5 * b.h, 0.5 * b.h}) {
    const auto next = select(cg);
    ASSERT_EQ(next.size(), 1u);
    const auto f = static_cast<std::size_t>(next[0].face);
    EXPECT_TRUE(on_column(f));
    EXPECT_NEAR(cy[f], y, 1e-9);
    EXPECT_TRUE(next[0].compressive);
    EXPECT_LT(next[0].tn, 0.0);
    broken[f] = 2;
  }
  EXPECT_TRUE(select(cg).empty());
  // 4. A compressive column that touches no crack does not break.
  std::fill(broken.begin(), broken.end(), 0);
  for (std::size_t e = 0; e < b.ne(); ++e)
    if ((b.elem_id[e] / 8) % 4 >= 2) can[e] = 0;  // the tensile layers may not crack
  EXPECT_TRUE(select(cg).empty());
  // The rule needs the crack nodes.
  EXPECT_THROW(select_faces_to_break(cg, t, broken, normal, factor, damage, stress, can), frag::Error);
}
