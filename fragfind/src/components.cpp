// Adjacency, union-find, numbering and lumping of fragments. See kernels.h.
#include <algorithm>
#include <numeric>
#include <string>

#include "frag/error.h"
#include "fragfind/kernels.h"

namespace frag::fragfind {

const char* to_string(Connectivity c) {
  switch (c) {
    case Connectivity::face: return "face";
    case Connectivity::edge: return "edge";
    case Connectivity::node: return "node";
  }
  return "?";
}

Connectivity connectivity_from_string(const std::string& s) {
  if (s == "face") return Connectivity::face;
  if (s == "edge") return Connectivity::edge;
  if (s == "node") return Connectivity::node;
  throw usage_error("connectivity '" + s + "': expected face, edge or node");
}

namespace {
// Local node numbers of the faces and edges, VTK order (mesh.h).
constexpr int kHexFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
constexpr int kQuadEdges[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};

bool contains(const std::int64_t* nodes, int npe, std::int64_t n) {
  for (int i = 0; i < npe; ++i)
    if (nodes[i] == n) return true;
  return false;
}
}  // namespace

Csr node_elements(std::span<const std::int64_t> conn, int npe, std::size_t num_nodes) {
  Csr out;
  const std::size_t ne = conn.size() / static_cast<std::size_t>(npe);
  out.offset.assign(num_nodes + 1, 0);
  for (auto n : conn) ++out.offset[static_cast<std::size_t>(n) + 1];
  std::partial_sum(out.offset.begin(), out.offset.end(), out.offset.begin());
  out.items.resize(conn.size());
  std::vector<std::int64_t> fill(out.offset.begin(), out.offset.end() - 1);
  // Elements visited in ascending order, so each row is ascending; an element
  // listing a node twice (a collapsed hex) appears twice, harmless here.
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < npe; ++k) {
      const auto n = static_cast<std::size_t>(conn[e * npe + k]);
      out.items[static_cast<std::size_t>(fill[n]++)] = static_cast<std::int64_t>(e);
    }
  return out;
}

Csr element_adjacency(ElementType type, std::span<const std::int64_t> conn, std::size_t num_nodes, Connectivity c) {
  const int npe = nodes_per_element(type);
  const std::size_t ne = conn.size() / static_cast<std::size_t>(npe);
  for (auto n : conn)
    if (n < 0 || static_cast<std::size_t>(n) >= num_nodes)
      throw Error(ExitCode::internal, "element_adjacency: node index " + std::to_string(n) + " out of range");
  const Csr ne_of = node_elements(conn, npe, num_nodes);

  // Features (node tuples) whose sharing makes two elements adjacent.
  int feat[12][4], fsize = 0, nfeat = 0;
  auto add = [&](std::initializer_list<int> f) {
    int k = 0;
    for (int x : f) feat[nfeat][k++] = x;
    fsize = k;
    ++nfeat;
  };
  if (c == Connectivity::node) {
    for (int k = 0; k < npe; ++k) add({k});
  } else if (type == ElementType::quad4) {
    for (auto& e : kQuadEdges) add({e[0], e[1]});
  } else if (c == Connectivity::face) {
    for (auto& f : kHexFaces) add({f[0], f[1], f[2], f[3]});
  } else {
    for (auto& e : kHexEdges) add({e[0], e[1]});
  }

  // Per element: candidates are the elements of the feature's first node; a
  // candidate that holds every node of the feature is a neighbour. Two passes
  // (count, then fill) over the same candidates, with one scratch list per thread.
  auto neighbours = [&](std::size_t e, std::vector<std::int64_t>& l) {
    l.clear();
    const std::int64_t* en = conn.data() + e * npe;
    for (int fi = 0; fi < nfeat; ++fi) {
      const int* f = feat[fi];
      for (std::int64_t cand : ne_of.row(static_cast<std::size_t>(en[f[0]]))) {
        if (cand == static_cast<std::int64_t>(e)) continue;
        const std::int64_t* cn = conn.data() + static_cast<std::size_t>(cand) * npe;
        bool all = true;
        for (int k = 1; k < fsize && all; ++k) all = contains(cn, npe, en[f[k]]);
        if (all) l.push_back(cand);
      }
    }
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  };
  Csr out;
  out.offset.assign(ne + 1, 0);
#pragma omp parallel
  {
    std::vector<std::int64_t> l;
#pragma omp for schedule(static)
    for (std::ptrdiff_t ei = 0; ei < static_cast<std::ptrdiff_t>(ne); ++ei) {
      neighbours(static_cast<std::size_t>(ei), l);
      out.offset[static_cast<std::size_t>(ei) + 1] = static_cast<std::int64_t>(l.size());
    }
  }
  std::partial_sum(out.offset.begin(), out.offset.end(), out.offset.begin());
  out.items.resize(static_cast<std::size_t>(out.offset.back()));
#pragma omp parallel
  {
    std::vector<std::int64_t> l;
#pragma omp for schedule(static)
    for (std::ptrdiff_t ei = 0; ei < static_cast<std::ptrdiff_t>(ne); ++ei) {
      const auto e = static_cast<std::size_t>(ei);
      neighbours(e, l);
      std::copy(l.begin(), l.end(), out.items.begin() + out.offset[e]);
    }
  }
  return out;
}

UnionFind::UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

std::int64_t UnionFind::find(std::int64_t a) {
  while (parent_[static_cast<std::size_t>(a)] != a) {
    auto& p = parent_[static_cast<std::size_t>(a)];
    p = parent_[static_cast<std::size_t>(p)];  // path halving
    a = p;
  }
  return a;
}

void UnionFind::unite(std::int64_t a, std::int64_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (b < a) std::swap(a, b);
  parent_[static_cast<std::size_t>(b)] = a;
}

std::vector<std::int64_t> components(const Csr& adj, std::span<const std::uint8_t> alive) {
  const std::size_t ne = adj.rows();
  if (alive.size() != ne) throw Error(ExitCode::internal, "components: alive mask length differs from adjacency");
  UnionFind uf(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    if (!alive[e]) continue;
    for (auto n : adj.row(e))
      if (n > static_cast<std::int64_t>(e) && alive[static_cast<std::size_t>(n)])
        uf.unite(static_cast<std::int64_t>(e), n);
  }
  std::vector<std::int64_t> root(ne, -1);
  for (std::size_t e = 0; e < ne; ++e)
    if (alive[e]) root[e] = uf.find(static_cast<std::int64_t>(e));
  return root;
}

Numbering number_fragments(std::span<const std::int64_t> root, std::span<const double> elem_mass,
                           std::span<const std::int64_t> elem_gid) {
  const std::size_t ne = root.size();
  if (elem_mass.size() != ne || elem_gid.size() != ne)
    throw Error(ExitCode::internal, "number_fragments: array lengths differ");
  // Elements in ascending global id: every sum below runs in this order.
  std::vector<std::int64_t> order(ne);
  std::iota(order.begin(), order.end(), 0);
  if (!std::is_sorted(elem_gid.begin(), elem_gid.end()))
    std::sort(order.begin(), order.end(), [&](auto a, auto b) {
      return elem_gid[static_cast<std::size_t>(a)] < elem_gid[static_cast<std::size_t>(b)];
    });

  // Provisional fragments in order of their first (smallest-id) element.
  std::vector<std::int64_t> prov_of_root(ne, -1), prov(ne, -1);
  std::vector<double> pmass;
  std::vector<std::int64_t> pfirst, pcount;
  for (auto e : order) {
    const auto r = root[static_cast<std::size_t>(e)];
    if (r < 0) continue;
    auto& p = prov_of_root[static_cast<std::size_t>(r)];
    if (p < 0) {
      p = static_cast<std::int64_t>(pmass.size());
      pmass.push_back(0);
      pfirst.push_back(elem_gid[static_cast<std::size_t>(e)]);
      pcount.push_back(0);
    }
    prov[static_cast<std::size_t>(e)] = p;
    pmass[static_cast<std::size_t>(p)] += elem_mass[static_cast<std::size_t>(e)];
    ++pcount[static_cast<std::size_t>(p)];
  }
  const std::size_t nf = pmass.size();
  std::vector<std::int64_t> rank(nf);
  std::iota(rank.begin(), rank.end(), 0);
  std::sort(rank.begin(), rank.end(), [&](auto a, auto b) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    if (pmass[ua] != pmass[ub]) return pmass[ua] > pmass[ub];
    return pfirst[ua] < pfirst[ub];
  });
  std::vector<std::int64_t> final_of(nf);
  for (std::size_t i = 0; i < nf; ++i) final_of[static_cast<std::size_t>(rank[i])] = static_cast<std::int64_t>(i);

  Numbering out;
  out.mass.resize(nf);
  out.first_element.resize(nf);
  out.elements.offset.assign(nf + 1, 0);
  for (std::size_t p = 0; p < nf; ++p) {
    const auto f = static_cast<std::size_t>(final_of[p]);
    out.mass[f] = pmass[p];
    out.first_element[f] = pfirst[p];
    out.elements.offset[f + 1] = pcount[p];
  }
  std::partial_sum(out.elements.offset.begin(), out.elements.offset.end(), out.elements.offset.begin());
  out.elements.items.resize(static_cast<std::size_t>(out.elements.offset.back()));
  std::vector<std::int64_t> fill(out.elements.offset.begin(), out.elements.offset.end() - 1);
  out.element_fragment.assign(ne, kNotDebris);
  for (auto e : order) {
    const auto p = prov[static_cast<std::size_t>(e)];
    if (p < 0) continue;
    const auto f = final_of[static_cast<std::size_t>(p)];
    out.element_fragment[static_cast<std::size_t>(e)] = f;
    out.elements.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(f)]++)] = e;
  }
  return out;
}

LumpedClass lump_below(const FragmentInputs& in, Numbering& num, double mass_limit) {
  LumpedClass out;
  out.mass_limit = mass_limit;
  const std::size_t nf = num.mass.size();
  const int npe = nodes_per_element(in.type);
  // Sorted by decreasing mass: the kept ones are a prefix.
  std::size_t keep = 0;
  while (keep < nf && num.mass[keep] >= mass_limit) ++keep;
  for (std::size_t f = keep; f < nf; ++f) {
    ++out.count;
    for (auto e : num.elements.row(f)) {
      const auto ue = static_cast<std::size_t>(e);
      num.element_fragment[ue] = kLumped;
      ++out.n_elements;
      out.mass += in.elem_mass[ue];
      const double mn = in.elem_mass[ue] / npe;
      for (int k = 0; k < npe; ++k) {
        const double* v = in.v.data() + 3 * static_cast<std::size_t>(in.conn[ue * npe + k]);
        for (int c = 0; c < 3; ++c) out.momentum[c] += mn * v[c];
        out.kinetic_energy += 0.5 * mn * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      }
    }
  }
  num.mass.resize(keep);
  num.first_element.resize(keep);
  num.elements.offset.resize(keep + 1);
  num.elements.items.resize(static_cast<std::size_t>(num.elements.offset.back()));
  return out;
}

}  // namespace frag::fragfind
