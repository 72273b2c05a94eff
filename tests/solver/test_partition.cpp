// The layouts of a distributed run's ranks (solver/partition.h) and the
// local meshes made from them (solver/distributed.h), checked against their
// definitions by brute force on a box: each element owned once, the ghosts
// exactly the other parts' elements that share a node with an owned one,
// halo nodes those on no owned element, each node owned once by the lowest
// part among its elements (issue #18).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "solver/distributed.h"
#include "solver/partition.h"
#include "solver_test_util.h"

namespace {

using frag::solver::RankLayout;

frag::Mesh box() { return solver_test::make_box(7, 5, 4, 0.07, 0.05, 0.04, {"armco_iron"}); }

// A domain without communication: the layout's rows and flags only.
struct LayoutDomain final : frag::solver::Domain {
  explicit LayoutDomain(const frag::Mesh& m, const RankLayout& L) {
    global_nodes = static_cast<std::int64_t>(m.num_nodes());
    global_elements = static_cast<std::int64_t>(m.num_elements());
    element_row = L.elements;
    element_owned = L.element_owned;
    node_row = L.nodes;
    node_owned = L.node_owned;
  }
  void exchange_halo(std::span<std::vector<double>* const>, int) const override {}
  void sum(std::span<frag::ExactSum>) const override {}
  void min_loc(double&, std::int64_t&) const override {}
  void max_loc(double&, std::int64_t&) const override {}
  std::int64_t min(std::int64_t v) const override { return v; }
  std::int64_t max(std::int64_t v) const override { return v; }
  std::vector<unsigned char> gather(const void*, std::size_t, bool) const override { return {}; }
  std::vector<unsigned char> gather_concat(const void*, std::size_t) const override { return {}; }
  std::vector<unsigned char> all_gather_concat(const void*, std::size_t) const override { return {}; }
};

void check_layouts(const frag::Mesh& m, int nparts) {
  const auto part = frag::solver::partition_elements(m, nparts);
  ASSERT_EQ(part.size(), m.num_elements());
  EXPECT_EQ(part, frag::solver::partition_elements(m, nparts)) << "the same parts on every call";
  const auto L = frag::solver::rank_layouts(m, part, nparts);
  ASSERT_EQ(L.size(), static_cast<std::size_t>(nparts));
  const std::size_t ne = m.num_elements(), nn = m.num_nodes(), npe = 8;
  std::vector<std::set<int>> parts_at(nn);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) parts_at[static_cast<std::size_t>(m.conn[npe * e + a])].insert(part[e]);
  std::vector<int> owned_elements(ne, 0), owned_nodes(nn, 0);
  for (int r = 0; r < nparts; ++r) {
    const RankLayout& R = L[static_cast<std::size_t>(r)];
    EXPECT_TRUE(std::is_sorted(R.elements.begin(), R.elements.end()));
    EXPECT_TRUE(std::is_sorted(R.nodes.begin(), R.nodes.end()));
    // Elements: owned = the part's; ghost = another part's with a node where r has an element.
    std::vector<std::int64_t> want;
    for (std::size_t e = 0; e < ne; ++e) {
      bool touches = false;
      for (std::size_t a = 0; a < npe; ++a) touches |= parts_at[static_cast<std::size_t>(m.conn[npe * e + a])].count(r) > 0;
      if (part[e] == r || touches) want.push_back(static_cast<std::int64_t>(e));
    }
    EXPECT_EQ(R.elements, want) << "part " << r;
    for (std::size_t k = 0; k < R.elements.size(); ++k) {
      const auto e = static_cast<std::size_t>(R.elements[k]);
      EXPECT_EQ(R.element_owned[k], part[e] == r ? 1 : 0);
      owned_elements[e] += R.element_owned[k];
    }
    // Nodes: those of the local elements; halo = on no owned element; owner = lowest part.
    std::set<std::int64_t> nodes;
    for (auto e : R.elements)
      for (std::size_t a = 0; a < npe; ++a) nodes.insert(m.conn[npe * static_cast<std::size_t>(e) + a]);
    EXPECT_EQ(R.nodes, std::vector<std::int64_t>(nodes.begin(), nodes.end()));
    std::int64_t halo = 0;
    for (std::size_t k = 0; k < R.nodes.size(); ++k) {
      const auto& at = parts_at[static_cast<std::size_t>(R.nodes[k])];
      const int owner = *at.begin();
      EXPECT_EQ(R.node_owned[k], owner == r ? 1 : 0);
      EXPECT_EQ(R.halo_owner[k], at.count(r) ? -1 : owner);
      owned_nodes[static_cast<std::size_t>(R.nodes[k])] += R.node_owned[k];
      halo += at.count(r) ? 0 : 1;
    }
    EXPECT_EQ(R.halo, halo);
    EXPECT_EQ(R.owned + R.ghost, static_cast<std::int64_t>(R.elements.size()));
    if (nparts > 1) {
      EXPECT_GT(R.ghost, 0) << "part " << r;
      EXPECT_GT(R.halo, 0) << "part " << r;
    }

    // The local mesh: the same elements (node positions, masses, ids) under local indices.
    const LayoutDomain d(m, R);
    const frag::Mesh l = frag::solver::local_mesh(m, d);
    ASSERT_EQ(l.num_elements(), R.elements.size());
    ASSERT_EQ(l.num_nodes(), R.nodes.size());
    for (std::size_t k = 0; k < R.elements.size(); ++k) {
      const auto e = static_cast<std::size_t>(R.elements[k]);
      EXPECT_EQ(l.elem_id[k], m.elem_id[e]);
      EXPECT_EQ(l.mass[k], m.mass[e]);
      for (std::size_t a = 0; a < npe; ++a) {
        const auto li = static_cast<std::size_t>(l.conn[npe * k + a]);
        const auto gi = static_cast<std::size_t>(m.conn[npe * e + a]);
        EXPECT_EQ(R.nodes[li], static_cast<std::int64_t>(gi));
        EXPECT_EQ(l.node_id[li], m.node_id[gi]);
        for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(l.x[3 * li + c], m.x[3 * gi + c]);
      }
    }
    for (std::size_t s = 0; s < m.nodesets.size(); ++s) {
      std::size_t present = 0;
      for (auto n : m.nodesets[s].nodes) present += nodes.count(n);
      EXPECT_EQ(l.nodesets[s].nodes.size(), present) << m.nodesets[s].name;
    }
  }
  for (std::size_t e = 0; e < ne; ++e) EXPECT_EQ(owned_elements[e], 1) << "element " << e;
  for (std::size_t n = 0; n < nn; ++n) EXPECT_EQ(owned_nodes[n], 1) << "node " << n;
}

TEST(Partition, OnePartHoldsEverythingWithoutGhosts) {
  const frag::Mesh m = box();
  const auto L = frag::solver::rank_layouts(m, frag::solver::partition_elements(m, 1), 1);
  EXPECT_EQ(L[0].owned, static_cast<std::int64_t>(m.num_elements()));
  EXPECT_EQ(L[0].ghost, 0);
  EXPECT_EQ(L[0].halo, 0);
  EXPECT_EQ(L[0].nodes.size(), m.num_nodes());
}

TEST(Partition, LayoutsOfTwoThreeAndFiveParts) {
  const frag::Mesh m = box();
  for (int n : {2, 3, 5}) {
    SCOPED_TRACE(n);
    check_layouts(m, n);
  }
}

TEST(Partition, OnlyOneLayoutWhenAsked) {
  const frag::Mesh m = box();
  const auto part = frag::solver::partition_elements(m, 3);
  const auto all = frag::solver::rank_layouts(m, part, 3);
  const auto one = frag::solver::rank_layouts(m, part, 3, 1);
  EXPECT_TRUE(one[0].elements.empty() && one[2].elements.empty());
  EXPECT_EQ(one[1].elements, all[1].elements);
  EXPECT_EQ(one[1].element_owned, all[1].element_owned);
  EXPECT_EQ(one[1].nodes, all[1].nodes);
  EXPECT_EQ(one[1].node_owned, all[1].node_owned);
  EXPECT_EQ(one[1].halo_owner, all[1].halo_owner);
}

}  // namespace
