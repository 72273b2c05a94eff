// Crack topology: face table and node splitting. See solver/crack_topology.h.
#include "solver/crack_topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "frag/error.h"

namespace frag::fracture {

namespace {

int npe_of(ElementType t) { return nodes_per_element(t); }

std::size_t element_count(ElementType t, std::span<const std::int32_t> conn, std::span<const std::int64_t> elem_id,
                          const char* who) {
  const std::size_t npe = static_cast<std::size_t>(npe_of(t));
  if (conn.size() != npe * elem_id.size())
    throw Error(ExitCode::internal, std::string(who) + ": connectivity holds " + std::to_string(conn.size()) +
                                        " entries, expected " + std::to_string(npe) + " per element for " +
                                        std::to_string(elem_id.size()) + " elements");
  return elem_id.size();
}

// Union-find over a node's star (a few elements): path halving, union by the smaller index.
int uf_find(std::vector<int>& p, int i) {
  while (p[static_cast<std::size_t>(i)] != i) {
    p[static_cast<std::size_t>(i)] = p[static_cast<std::size_t>(p[static_cast<std::size_t>(i)])];
    i = p[static_cast<std::size_t>(i)];
  }
  return i;
}
void uf_union(std::vector<int>& p, int i, int j) {
  i = uf_find(p, i);
  j = uf_find(p, j);
  if (i == j) return;
  if (i < j) std::swap(i, j);
  p[static_cast<std::size_t>(i)] = j;
}

}  // namespace

FaceTable build_face_table(ElementType type, std::span<const std::int32_t> conn, std::span<const std::int64_t> elem_id) {
  const std::size_t ne = element_count(type, conn, elem_id, "build_face_table");
  FaceTable t;
  t.type = type;
  t.fpe = faces_per_element(type);
  t.npf = nodes_per_face(type);
  const std::size_t fpe = static_cast<std::size_t>(t.fpe), npe = static_cast<std::size_t>(npe_of(type));
  const int npf = t.npf;
  auto node = [&](std::size_t e, int f, int k) {
    return conn[npe * e + static_cast<std::size_t>(face_corner(type, f, k))];
  };
  // Each (element, local face) keyed by its sorted nodes; equal keys are the two sides of one face.
  std::vector<std::pair<std::array<std::int32_t, 4>, std::int64_t>> keys(fpe * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t f = 0; f < fpe; ++f) {
      std::array<std::int32_t, 4> k{-1, -1, -1, -1};
      for (int a = 0; a < npf; ++a) k[static_cast<std::size_t>(a)] = node(e, static_cast<int>(f), a);
      std::sort(k.begin(), k.end());  // unused entries (-1) first
      keys[fpe * e + f] = {k, static_cast<std::int64_t>(fpe * e + f)};
    }
  std::sort(keys.begin(), keys.end());
  struct Pair {
    std::int64_t id;
    std::int32_t ea, eb;
    std::int8_t fa, fb;
  };
  std::vector<Pair> pairs;
  pairs.reserve(keys.size() / 2);
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    if (keys[i].first != keys[i + 1].first) continue;
    if (i + 2 < keys.size() && keys[i + 2].first == keys[i].first)
      throw input_error("[cracks] a face is shared by more than two elements (element " +
                        std::to_string(elem_id[static_cast<std::size_t>(keys[i].second) / fpe]) + ")");
    std::size_t e1 = static_cast<std::size_t>(keys[i].second) / fpe, e2 = static_cast<std::size_t>(keys[i + 1].second) / fpe;
    int f1 = static_cast<int>(static_cast<std::size_t>(keys[i].second) % fpe);
    int f2 = static_cast<int>(static_cast<std::size_t>(keys[i + 1].second) % fpe);
    if (elem_id[e1] == elem_id[e2])
      throw input_error("[cracks] two faces of element " + std::to_string(elem_id[e1]) +
                        " have the same nodes, or two elements have one global id");
    if (elem_id[e2] < elem_id[e1]) {
      std::swap(e1, e2);
      std::swap(f1, f2);
    }
    pairs.push_back({static_cast<std::int64_t>(fpe) * elem_id[e1] + f1, static_cast<std::int32_t>(e1),
                     static_cast<std::int32_t>(e2), static_cast<std::int8_t>(f1), static_cast<std::int8_t>(f2)});
    ++i;
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.id < y.id; });
  const std::size_t nf = pairs.size();
  t.id.resize(nf);
  t.elem.resize(2 * nf);
  t.local.resize(2 * nf);
  t.match.resize(static_cast<std::size_t>(npf) * nf);
  t.face_of.assign(fpe * ne, -1);
  for (std::size_t i = 0; i < nf; ++i) {
    const Pair& p = pairs[i];
    if (i > 0 && p.id == pairs[i - 1].id)
      throw input_error("[cracks] global element ids are not unique (face id " + std::to_string(p.id) + ")");
    t.id[i] = p.id;
    t.elem[2 * i] = p.ea;
    t.elem[2 * i + 1] = p.eb;
    t.local[2 * i] = p.fa;
    t.local[2 * i + 1] = p.fb;
    for (int k = 0; k < npf; ++k) {
      const std::int32_t n = node(static_cast<std::size_t>(p.ea), p.fa, k);
      int j = 0;
      while (j < npf && node(static_cast<std::size_t>(p.eb), p.fb, j) != n) ++j;
      t.match[static_cast<std::size_t>(npf) * i + static_cast<std::size_t>(k)] = static_cast<std::int8_t>(j);
    }
    t.face_of[fpe * static_cast<std::size_t>(p.ea) + static_cast<std::size_t>(p.fa)] = static_cast<std::int32_t>(i);
    t.face_of[fpe * static_cast<std::size_t>(p.eb) + static_cast<std::size_t>(p.fb)] = static_cast<std::int32_t>(i);
  }
  return t;
}

void face_nodes(const FaceTable& t, std::span<const std::int32_t> conn, std::int32_t face, int side,
                std::span<std::int32_t> nodes) {
  const std::size_t f = static_cast<std::size_t>(face), npe = static_cast<std::size_t>(npe_of(t.type));
  const std::size_t e = static_cast<std::size_t>(t.elem[2 * f + static_cast<std::size_t>(side)]);
  const int lf = t.local[2 * f + static_cast<std::size_t>(side)];
  for (int k = 0; k < t.npf; ++k) {
    const int j = side == 0 ? k : t.match[static_cast<std::size_t>(t.npf) * f + static_cast<std::size_t>(k)];
    nodes[static_cast<std::size_t>(k)] = conn[npe * e + static_cast<std::size_t>(face_corner(t.type, lf, j))];
  }
}

SplitResult split_nodes(const FaceTable& t, std::span<const std::uint8_t> broken, std::span<const std::int32_t> faces,
                        std::span<std::int32_t> conn, std::span<const std::int64_t> elem_id, std::size_t num_nodes,
                        std::int64_t new_id_base, std::span<const std::uint8_t> removed) {
  const std::size_t ne = element_count(t.type, conn, elem_id, "split_nodes");
  if (!removed.empty() && removed.size() != ne)
    throw Error(ExitCode::internal, "split_nodes: one removed flag per element expected");
  auto out = [&](std::size_t e) { return !removed.empty() && removed[e] != 0; };
  const std::size_t npe = static_cast<std::size_t>(npe_of(t.type)), fpe = static_cast<std::size_t>(t.fpe);
  if (broken.size() != t.size())
    throw Error(ExitCode::internal, "split_nodes: one broken flag per face of the table expected");
  if (t.face_of.size() != fpe * ne)
    throw Error(ExitCode::internal, "split_nodes: the face table was built for another element count");
  SplitResult r;
  r.first_new = num_nodes;
  r.corner_offset.assign(1, 0);

  // 1. The nodes to examine: those of the given faces (the current nodes of side a).
  std::vector<std::int32_t> cand(num_nodes, -1);  // node -> index among the candidates
  std::vector<std::int32_t> cnodes;
  std::array<std::int32_t, 4> fn{};
  for (const std::int32_t f : faces) {
    if (f < 0 || static_cast<std::size_t>(f) >= t.size())
      throw Error(ExitCode::internal, "split_nodes: face index " + std::to_string(f) + " out of range");
    face_nodes(t, conn, f, 0, std::span<std::int32_t>(fn.data(), static_cast<std::size_t>(t.npf)));
    for (int k = 0; k < t.npf; ++k) {
      const std::int32_t n = fn[static_cast<std::size_t>(k)];
      if (n < 0 || static_cast<std::size_t>(n) >= num_nodes)
        throw Error(ExitCode::internal, "split_nodes: node index " + std::to_string(n) + " out of range");
      if (cand[static_cast<std::size_t>(n)] < 0) {
        cand[static_cast<std::size_t>(n)] = static_cast<std::int32_t>(cnodes.size());
        cnodes.push_back(n);
      }
    }
  }
  if (cnodes.empty()) return r;

  // 2. Their stars: the element corners at each candidate (CSR, corners in increasing order).
  std::vector<std::int32_t> off(cnodes.size() + 1, 0), star;
  for (std::size_t q = 0; q < npe * ne; ++q) {
    const std::int32_t n = conn[q];
    if (n >= 0 && static_cast<std::size_t>(n) < num_nodes && cand[static_cast<std::size_t>(n)] >= 0)
      ++off[static_cast<std::size_t>(cand[static_cast<std::size_t>(n)]) + 1];
  }
  for (std::size_t i = 0; i < cnodes.size(); ++i) off[i + 1] += off[i];
  star.resize(static_cast<std::size_t>(off.back()));
  {
    std::vector<std::int32_t> fill(off.begin(), off.end() - 1);
    for (std::size_t q = 0; q < npe * ne; ++q) {
      const std::int32_t n = conn[q];
      if (n >= 0 && static_cast<std::size_t>(n) < num_nodes && cand[static_cast<std::size_t>(n)] >= 0)
        star[static_cast<std::size_t>(fill[static_cast<std::size_t>(cand[static_cast<std::size_t>(n)])]++)] =
            static_cast<std::int32_t>(q);
    }
  }

  // 3. Groups at each candidate; every group but the one with the smallest global element id becomes a new node.
  struct NewNode {
    std::int64_t id;
    std::int32_t parent;
    std::vector<std::int32_t> corners;
  };
  std::vector<NewNode> made;
  std::vector<int> uf, root_group;
  std::vector<std::int64_t> gmin;    // per group: smallest global element id
  std::vector<std::int32_t> gcorner; // per group: the corner (npe e + c) of that element
  for (std::size_t i = 0; i < cnodes.size(); ++i) {
    const std::int32_t P = cnodes[i];
    const std::int32_t* s = star.data() + off[i];
    const int m = off[i + 1] - off[i];
    uf.resize(static_cast<std::size_t>(m));
    for (int a = 0; a < m; ++a) uf[static_cast<std::size_t>(a)] = a;
    auto where = [&](std::int32_t e) {  // first entry of element e in the star, -1 if absent
      for (int b = 0; b < m; ++b)
        if (static_cast<std::size_t>(s[b]) / npe == static_cast<std::size_t>(e)) return b;
      return -1;
    };
    for (int a = 0; a < m; ++a) {
      const std::size_t e = static_cast<std::size_t>(s[a]) / npe;
      if (out(e)) continue;  // out of the mesh: joins nothing
      const int c = static_cast<int>(static_cast<std::size_t>(s[a]) % npe);
      const int same = where(static_cast<std::int32_t>(e));  // a degenerate element holding P twice
      if (same != a) uf_union(uf, a, same);
      for (int f = 0; f < t.fpe; ++f) {
        bool has = false;
        for (int k = 0; k < t.npf; ++k) has = has || face_corner(t.type, f, k) == c;
        if (!has) continue;
        const std::int32_t face = t.face_of[fpe * e + static_cast<std::size_t>(f)];
        if (face < 0 || broken[static_cast<std::size_t>(face)]) continue;
        const std::size_t fi = static_cast<std::size_t>(face);
        const std::int32_t other = t.elem[2 * fi] == static_cast<std::int32_t>(e) ? t.elem[2 * fi + 1] : t.elem[2 * fi];
        if (out(static_cast<std::size_t>(other))) continue;
        const int b = where(other);
        if (b < 0)
          throw Error(ExitCode::internal,
                      "split_nodes: unbroken face " + std::to_string(t.id[fi]) +
                          " joins elements that do not share a node: the connectivity does not match the face table "
                          "and broken flags (build the table on the conforming mesh; never clear a broken flag)");
        uf_union(uf, a, b);
      }
    }
    // Groups, by root: smallest global element id and its corner.
    root_group.assign(static_cast<std::size_t>(m), -1);
    gmin.clear();
    gcorner.clear();
    for (int a = 0; a < m; ++a) {
      if (out(static_cast<std::size_t>(s[a]) / npe)) continue;  // in no group: stays on P
      const int rt = uf_find(uf, a);
      int& g = root_group[static_cast<std::size_t>(rt)];
      if (g < 0) {
        g = static_cast<int>(gmin.size());
        gmin.push_back(INT64_MAX);
        gcorner.push_back(-1);
      }
      const std::int64_t gid = elem_id[static_cast<std::size_t>(s[a]) / npe];
      if (gid < gmin[static_cast<std::size_t>(g)]) {
        gmin[static_cast<std::size_t>(g)] = gid;
        gcorner[static_cast<std::size_t>(g)] = s[a];
      }
    }
    if (gmin.size() < 2) continue;
    const std::size_t keep = static_cast<std::size_t>(std::min_element(gmin.begin(), gmin.end()) - gmin.begin());
    const std::size_t first = made.size();
    for (std::size_t g = 0; g < gmin.size(); ++g) {
      if (g == keep) continue;
      const std::int64_t corner = gcorner[g] % static_cast<std::int32_t>(npe);
      made.push_back({new_id_base + static_cast<std::int64_t>(npe) * gmin[g] + corner, P, {}});
    }
    for (int a = 0; a < m; ++a) {
      if (out(static_cast<std::size_t>(s[a]) / npe)) continue;
      const std::size_t g = static_cast<std::size_t>(root_group[static_cast<std::size_t>(uf_find(uf, a))]);
      if (g == keep) continue;
      made[first + g - (g > keep ? 1 : 0)].corners.push_back(s[a]);
    }
  }

  // 4. Number the new nodes in increasing global id and rewrite the connectivity.
  std::sort(made.begin(), made.end(), [](const NewNode& x, const NewNode& y) { return x.id < y.id; });
  r.parent.reserve(made.size());
  r.id.reserve(made.size());
  r.corner_offset.reserve(made.size() + 1);
  for (std::size_t j = 0; j < made.size(); ++j) {
    if (j > 0 && made[j].id == made[j - 1].id)
      throw Error(ExitCode::internal, "split_nodes: two new nodes with global id " + std::to_string(made[j].id) +
                                          " (global element ids not unique?)");
    r.parent.push_back(made[j].parent);
    r.id.push_back(made[j].id);
    for (const std::int32_t q : made[j].corners) {
      conn[static_cast<std::size_t>(q)] = static_cast<std::int32_t>(num_nodes + j);
      r.corner.push_back(q);
    }
    r.corner_offset.push_back(static_cast<std::int32_t>(r.corner.size()));
  }
  return r;
}

void distribute_corner_shares(const SplitResult& r, std::span<const double> corner_share, std::vector<double>& nodal) {
  if (nodal.size() != r.first_new)
    throw Error(ExitCode::internal, "distribute_corner_shares: the nodal array does not have one entry per node");
  nodal.resize(r.first_new + r.size());
  for (std::size_t j = 0; j < r.size(); ++j) {
    double s = 0;
    for (std::int32_t k = r.corner_offset[j]; k < r.corner_offset[j + 1]; ++k)
      s += corner_share[static_cast<std::size_t>(r.corner[static_cast<std::size_t>(k)])];
    nodal[r.first_new + j] = s;
    nodal[static_cast<std::size_t>(r.parent[j])] -= s;
  }
}

FaceGeometry face_geometry(ElementType type, MeshDomain domain, std::span<const double> x) {
  FaceGeometry g;
  if (type == ElementType::hex8) {
    const double a[3] = {x[6] - x[0], x[7] - x[1], x[8] - x[2]};     // x2 - x0
    const double b[3] = {x[9] - x[3], x[10] - x[4], x[11] - x[5]};   // x3 - x1
    const double c[3] = {0.5 * (a[1] * b[2] - a[2] * b[1]), 0.5 * (a[2] * b[0] - a[0] * b[2]),
                         0.5 * (a[0] * b[1] - a[1] * b[0])};
    g.area = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    for (int k = 0; k < 3; ++k) {
      g.normal[k] = g.area > 0 ? c[k] / g.area : 0;
      g.centroid[k] = 0.25 * (x[k] + x[3 + k] + x[6 + k] + x[9 + k]);
    }
    return g;
  }
  const double tx = x[3] - x[0], ty = x[4] - x[1];
  const double len = std::hypot(tx, ty);
  if (len > 0) {
    g.normal[0] = ty / len;
    g.normal[1] = -tx / len;
  }
  g.centroid[0] = 0.5 * (x[0] + x[3]);
  g.centroid[1] = 0.5 * (x[1] + x[4]);
  if (domain == MeshDomain::axisymmetric) g.area = 2 * std::numbers::pi * len * g.centroid[0];
  else if (domain == MeshDomain::plane_strain) g.area = len;
  else throw input_error("[cracks] quadrilateral faces need an axisymmetric or plane-strain domain");
  return g;
}

void face_node_areas(ElementType type, MeshDomain domain, std::span<const double> x, std::span<double> area) {
  if (type == ElementType::hex8) {
    // Face nodes 0..3 at (xi, eta) = (-,-) (+,-) (+,+) (-,+).
    static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    const double g = 1 / std::sqrt(3.0);
    for (int k = 0; k < 4; ++k) area[static_cast<std::size_t>(k)] = 0;
    for (int q = 0; q < 4; ++q) {
      const double xi = g * sx[q], eta = g * sy[q];
      double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};  // dx/dxi, dx/deta
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c) {
          a[c] += 0.25 * sx[k] * (1 + sy[k] * eta) * x[static_cast<std::size_t>(3 * k + c)];
          b[c] += 0.25 * sy[k] * (1 + sx[k] * xi) * x[static_cast<std::size_t>(3 * k + c)];
        }
      const double j = std::sqrt(std::pow(a[1] * b[2] - a[2] * b[1], 2) + std::pow(a[2] * b[0] - a[0] * b[2], 2) +
                                 std::pow(a[0] * b[1] - a[1] * b[0], 2));
      for (int k = 0; k < 4; ++k)
        area[static_cast<std::size_t>(k)] += 0.25 * (1 + sx[k] * xi) * (1 + sy[k] * eta) * j;  // Gauss weight 1
    }
    return;
  }
  const double len = std::hypot(x[3] - x[0], x[4] - x[1]);
  if (domain == MeshDomain::axisymmetric) {
    area[0] = 2 * std::numbers::pi * len * (2 * x[0] + x[3]) / 6;
    area[1] = 2 * std::numbers::pi * len * (2 * x[3] + x[0]) / 6;
  } else if (domain == MeshDomain::plane_strain) {
    area[0] = area[1] = 0.5 * len;
  } else {
    throw input_error("[cracks] quadrilateral faces need an axisymmetric or plane-strain domain");
  }
}

}  // namespace frag::fracture
