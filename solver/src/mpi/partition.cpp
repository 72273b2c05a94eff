// METIS partitions and the layouts of their parts (solver/partition.h).
#include "solver/partition.h"

#include <metis.h>
#include <omp.h>

#include <algorithm>
#include <numeric>

#include "frag/error.h"

namespace frag::solver {

std::vector<std::int32_t> partition_elements(const frag::Mesh& m, int nparts, PartitionInfo* info) {
  if (nparts < 1) throw Error(ExitCode::internal, "partition_elements: " + std::to_string(nparts) + " parts");
  const auto ne = static_cast<idx_t>(m.num_elements()), nn = static_cast<idx_t>(m.num_nodes());
  const int npe = m.npe();
  const double t0 = omp_get_wtime();
  std::vector<std::int32_t> part(static_cast<std::size_t>(ne), 0);
  PartitionInfo pi;
  if (nparts > 1 && ne > 0) {
    std::vector<idx_t> eptr(static_cast<std::size_t>(ne) + 1), eind(m.conn.size());
    for (idx_t e = 0; e <= ne; ++e) eptr[static_cast<std::size_t>(e)] = e * npe;
    for (std::size_t k = 0; k < m.conn.size(); ++k) eind[k] = static_cast<idx_t>(m.conn[k]);
    idx_t ncommon = m.type == frag::ElementType::hex8 ? 4 : 2, numflag = 0;
    idx_t *xadj = nullptr, *adjncy = nullptr;
    if (METIS_MeshToDual(const_cast<idx_t*>(&ne), const_cast<idx_t*>(&nn), eptr.data(), eind.data(), &ncommon,
                         &numflag, &xadj, &adjncy) != METIS_OK)
      throw frag::Error(frag::ExitCode::internal, "METIS_MeshToDual failed");
    idx_t ncon = 1, np = nparts, objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;
    idx_t nv = ne;
    std::vector<idx_t> p(static_cast<std::size_t>(ne), 0);
    const int rc = METIS_PartGraphKway(&nv, &ncon, xadj, adjncy, nullptr, nullptr, nullptr, &np, nullptr, nullptr,
                                       options, &objval, p.data());
    METIS_Free(xadj);
    METIS_Free(adjncy);
    if (rc != METIS_OK) throw frag::Error(frag::ExitCode::internal, "METIS_PartGraphKway failed");
    pi.edge_cut = objval;
    for (std::size_t e = 0; e < p.size(); ++e) part[e] = static_cast<std::int32_t>(p[e]);
  }
  pi.seconds = omp_get_wtime() - t0;
  if (info) *info = pi;
  return part;
}

std::vector<RankLayout> rank_layouts(const frag::Mesh& m, const std::vector<std::int32_t>& part, int nparts,
                                     int only) {
  const std::size_t ne = m.num_elements(), nn = m.num_nodes();
  const auto npe = static_cast<std::size_t>(m.npe());
  if (part.size() != ne) throw Error(ExitCode::internal, "rank_layouts: a part for each element expected");
  for (auto p : part)
    if (p < 0 || p >= nparts) throw Error(ExitCode::internal, "rank_layouts: part out of range");
  auto wanted = [&](std::int32_t r) { return only < 0 || r == only; };

  // The parts at each node (sorted, distinct), CSR.
  std::vector<std::int64_t> nptr(nn + 1, 0);
  for (auto c : m.conn) ++nptr[static_cast<std::size_t>(c) + 1];
  std::partial_sum(nptr.begin(), nptr.end(), nptr.begin());
  std::vector<std::int32_t> at(static_cast<std::size_t>(nptr.back()));
  {
    std::vector<std::int64_t> fill(nptr.begin(), nptr.end() - 1);
    for (std::size_t e = 0; e < ne; ++e)
      for (std::size_t a = 0; a < npe; ++a) {
        const auto n = static_cast<std::size_t>(m.conn[e * npe + a]);
        at[static_cast<std::size_t>(fill[n]++)] = part[e];
      }
  }
  std::vector<std::int64_t> pptr(nn + 1, 0);  // distinct parts per node, compacted
  std::vector<std::int32_t> pat;
  pat.reserve(at.size());
  for (std::size_t n = 0; n < nn; ++n) {
    auto b = at.begin() + nptr[n], e = at.begin() + nptr[n + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    pat.insert(pat.end(), b, e);
    pptr[n + 1] = static_cast<std::int64_t>(pat.size());
  }
  std::vector<std::int32_t>().swap(at);
  auto touches = [&](std::size_t n, std::int32_t r) {
    return std::binary_search(pat.begin() + pptr[n], pat.begin() + pptr[n + 1], r);
  };
  // The owner: the lowest part at the node (part 0 for a node on no element).
  auto owner = [&](std::size_t n) { return pptr[n] < pptr[n + 1] ? pat[static_cast<std::size_t>(pptr[n])] : 0; };

  std::vector<RankLayout> L(static_cast<std::size_t>(nparts));
  // Elements: each is owned by its part and a ghost of the other parts at its
  // nodes; visited in row order, so each list is increasing.
  std::vector<std::int32_t> others;
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t pe = part[e];
    others.clear();
    for (std::size_t a = 0; a < npe; ++a) {
      const auto n = static_cast<std::size_t>(m.conn[e * npe + a]);
      for (auto k = pptr[n]; k < pptr[n + 1]; ++k)
        if (pat[static_cast<std::size_t>(k)] != pe && wanted(pat[static_cast<std::size_t>(k)]))
          others.push_back(pat[static_cast<std::size_t>(k)]);
    }
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    // Rows in increasing order: each part's list gets e once.
    if (wanted(pe)) {
      L[static_cast<std::size_t>(pe)].elements.push_back(static_cast<std::int64_t>(e));
      L[static_cast<std::size_t>(pe)].element_owned.push_back(1);
    }
    for (std::int32_t r : others) {
      L[static_cast<std::size_t>(r)].elements.push_back(static_cast<std::int64_t>(e));
      L[static_cast<std::size_t>(r)].element_owned.push_back(0);
    }
  }
  // Nodes: those of the local elements; halo nodes are those this part does not touch.
  std::vector<std::uint8_t> mark(nn, 0);
  for (int r = 0; r < nparts; ++r) {
    if (!wanted(r)) continue;
    RankLayout& R = L[static_cast<std::size_t>(r)];
    for (std::size_t k = 0; k < R.elements.size(); ++k) {
      R.owned += R.element_owned[k];
      const auto e = static_cast<std::size_t>(R.elements[k]);
      for (std::size_t a = 0; a < npe; ++a) mark[static_cast<std::size_t>(m.conn[e * npe + a])] = 1;
    }
    R.ghost = static_cast<std::int64_t>(R.elements.size()) - R.owned;
    for (std::size_t n = 0; n < nn; ++n) {
      const bool orphan = pptr[n] == pptr[n + 1];
      if (!mark[n] && !(orphan && r == 0)) continue;
      mark[n] = 0;
      R.nodes.push_back(static_cast<std::int64_t>(n));
      const std::int32_t o = owner(n);
      R.node_owned.push_back(o == r ? 1 : 0);
      const bool halo = !orphan && !touches(n, r);
      R.halo_owner.push_back(halo ? o : -1);
      R.halo += halo ? 1 : 0;
    }
  }
  return L;
}

}  // namespace frag::solver
