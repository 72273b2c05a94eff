// Topology checks of a mesh: counts of vertices, edges, faces and cells (Euler
// characteristic), orphan and duplicate nodes, faces shared by too many cells.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

#include "mesher/mesher.h"

namespace frag::mesher {
namespace {

constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

struct KeyHash {
  std::size_t operator()(const std::array<std::int64_t, 4>& k) const {
    std::size_t h = 1469598103934665603ull;
    for (auto v : k) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    return h;
  }
};

// Each face (sorted node tuple) with the number of elements that use it and one of its orientations.
std::unordered_map<std::array<std::int64_t, 4>, std::pair<int, std::array<std::int64_t, 4>>, KeyHash>
face_counts(const Mesh& m) {
  std::unordered_map<std::array<std::int64_t, 4>, std::pair<int, std::array<std::int64_t, 4>>, KeyHash> f;
  const int npe = m.npe();
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    const std::int64_t* c = &m.conn[e * npe];
    if (m.type == ElementType::hex8) {
      for (auto& fc : kHexFaces) {
        std::array<std::int64_t, 4> o = {c[fc[0]], c[fc[1]], c[fc[2]], c[fc[3]]}, k = o;
        std::sort(k.begin(), k.end());
        auto& slot = f[k];
        if (slot.first++ == 0) slot.second = o;
      }
    } else {
      for (int i = 0; i < 4; ++i) {
        std::array<std::int64_t, 4> o = {c[i], c[(i + 1) % 4], -1, -1}, k = o;
        std::sort(k.begin(), k.begin() + 2);
        auto& slot = f[k];
        if (slot.first++ == 0) slot.second = o;
      }
    }
  }
  return f;
}

}  // namespace

long long Topology::euler() const {
  return static_cast<long long>(nodes) - static_cast<long long>(edges) + static_cast<long long>(faces) -
         static_cast<long long>(cells);
}

Topology topology(const Mesh& m, double tol) {
  Topology t;
  const int npe = m.npe();
  std::vector<char> used(m.num_nodes(), 0);
  for (auto c : m.conn) used[static_cast<std::size_t>(c)] = 1;
  for (char u : used) {
    t.orphan_nodes += u ? 0 : 1;
    t.nodes += u ? 1 : 0;
  }
  // Edges.
  std::unordered_map<std::array<std::int64_t, 4>, int, KeyHash> edges;
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    const std::int64_t* c = &m.conn[e * npe];
    if (m.type == ElementType::hex8) {
      for (auto& ed : kHexEdges) edges[{std::min(c[ed[0]], c[ed[1]]), std::max(c[ed[0]], c[ed[1]]), 0, 0}] = 1;
    } else {
      for (int i = 0; i < 4; ++i) edges[{std::min(c[i], c[(i + 1) % 4]), std::max(c[i], c[(i + 1) % 4]), 0, 0}] = 1;
    }
  }
  t.edges = edges.size();
  if (m.type == ElementType::hex8) {
    auto f = face_counts(m);
    t.faces = f.size();
    for (auto& [k, v] : f) t.overshared_faces += v.first > 2 ? 1 : 0;
    t.cells = m.num_elements();
  } else {
    auto f = face_counts(m);
    for (auto& [k, v] : f) t.overshared_faces += v.first > 2 ? 1 : 0;
    t.faces = m.num_elements();
    t.cells = 0;
  }
  // Duplicate nodes: bucket positions on a grid of cell `tol`, compare neighbours.
  std::map<std::array<long long, 3>, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    if (!used[i]) continue;
    std::array<long long, 3> k;
    for (int d = 0; d < 3; ++d) k[d] = static_cast<long long>(std::floor(m.x[3 * i + d] / tol));
    grid[k].push_back(i);
  }
  for (auto& [k, list] : grid) {
    for (std::size_t a : list) {
      for (long long dx = -1; dx <= 1; ++dx)
        for (long long dy = -1; dy <= 1; ++dy)
          for (long long dz = -1; dz <= 1; ++dz) {
            auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
            if (it == grid.end()) continue;
            for (std::size_t b : it->second) {
              if (b <= a) continue;
              double d2 = 0;
              for (int d = 0; d < 3; ++d) d2 += std::pow(m.x[3 * a + d] - m.x[3 * b + d], 2);
              if (d2 < tol * tol) ++t.duplicate_nodes;
            }
          }
    }
  }
  return t;
}

std::vector<std::vector<std::int64_t>> boundary_faces(const Mesh& m) {
  std::vector<std::vector<std::int64_t>> out;
  for (auto& [k, v] : face_counts(m)) {
    if (v.first != 1) continue;
    if (m.type == ElementType::hex8) out.push_back({v.second[0], v.second[1], v.second[2], v.second[3]});
    else out.push_back({v.second[0], v.second[1]});
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace frag::mesher
