// bench_partition: what a distributed-memory run (issue #18) would exchange.
// Reads a mesh file of the mesher (or a run file's /mesh), builds the element dual graph (elements
// sharing a face: 4 nodes for hexahedra, 2 for quadrilaterals), partitions
// it with METIS into N parts (k-way, METIS's defaults, seed 1), and prints
// for each rank, and the max and mean over ranks:
//   owned      elements of the part
//   ghost      one layer of ghost elements: elements of other parts sharing a
//              node with an owned element (each node of an owned element then
//              gathers its force from all its elements, as one process does;
//              ghost elements are computed again, so no element state travels)
//   halo       halo nodes: nodes of ghost elements that are on no owned
//              element; their positions and velocities arrive each cycle from
//              their owner (the lowest part among their elements)
//   recv_bytes, send_bytes  halo bytes per cycle: 6 doubles (x, v) per halo node
//   recv_msgs, send_msgs    messages per cycle: the neighbouring ranks
// plus, for every rank, the collectives of a cycle: the global minimum of the
// step (with the element's global id, 16 B) and the exact energy sums (frag/exact_sum.h:
// kEnergyTerms accumulators of sizeof(ExactSum) bytes, reduced with ExactSum::merge).
//
// The partition and the layouts are the distributed solver's own
// (solver/partition.h, library solver_partition: partition_elements,
// rank_layouts), so these are the figures of a run under mpirun.
//
// Usage: bench_partition mesh.h5 N [N ...] [--per-rank] [--csv file.csv]
// Not a test: prints figures (docs/performance/).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <string>
#include <utility>
#include <vector>

#include "frag/cli.h"
#include "frag/error.h"
#include "frag/exact_sum.h"
#include "frag/h5.h"
#include "frag/mesh.h"
#include "solver/partition.h"

namespace {

// Energy terms summed over the mesh each cycle (sum_energies: internal,
// hourglass, viscous, released, kinetic; boundary, wall normal and friction work;
// particle kinetic and internal; contact; cohesive stored, dissipated, penalty).
constexpr int kEnergyTerms = 14;
constexpr std::size_t kBytesPerHaloNode = 6 * sizeof(double);

struct RankFigures {
  std::int64_t owned = 0, ghost = 0, halo = 0, recv_bytes = 0, send_bytes = 0, recv_msgs = 0, send_msgs = 0;
};

struct Summary {
  int parts = 0;
  double seconds = 0;
  std::int64_t edge_cut = 0;
  std::vector<RankFigures> ranks;
};

// The partition and the layouts of its parts (solver/partition.h, the MPI
// solver's own), and what each rank would exchange with them.
Summary partition(const frag::Mesh& m, int nparts) {
  Summary s;
  s.parts = nparts;
  frag::solver::PartitionInfo info;
  const std::vector<std::int32_t> part = frag::solver::partition_elements(m, nparts, &info);
  s.seconds = info.seconds;
  s.edge_cut = info.edge_cut;
  const auto layouts = frag::solver::rank_layouts(m, part, nparts);
  s.ranks.assign(static_cast<std::size_t>(nparts), {});
  // Messages: (receiver, owner) pairs.
  std::vector<std::pair<std::int32_t, std::int32_t>> links;
  for (int r = 0; r < nparts; ++r) {
    const auto& L = layouts[static_cast<std::size_t>(r)];
    auto& R = s.ranks[static_cast<std::size_t>(r)];
    R.owned = L.owned;
    R.ghost = L.ghost;
    R.halo = L.halo;
    for (auto owner : L.halo_owner) {
      if (owner < 0) continue;
      R.recv_bytes += kBytesPerHaloNode;
      s.ranks[static_cast<std::size_t>(owner)].send_bytes += kBytesPerHaloNode;
      links.emplace_back(r, owner);
    }
  }
  std::sort(links.begin(), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  for (const auto& [r, o] : links) {
    ++s.ranks[static_cast<std::size_t>(r)].recv_msgs;
    ++s.ranks[static_cast<std::size_t>(o)].send_msgs;
  }
  return s;
}

struct Stat {
  double max = 0, mean = 0;
};
template <class F>
Stat stat(const std::vector<RankFigures>& r, F f) {
  Stat s;
  for (const auto& x : r) {
    const double v = static_cast<double>(f(x));
    s.max = std::max(s.max, v);
    s.mean += v;
  }
  s.mean /= static_cast<double>(r.size());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return frag::run_tool("bench_partition", [&]() -> int {
    std::string path, csv;
    std::vector<int> counts;
    bool per_rank = false;
    CLI::App app{"bench_partition: what one cycle of a distributed run would exchange, from METIS partitions of a "
                 "mesh's element graph (a benchmark: it prints its figures, asserts nothing)"};
    app.add_option("mesh", path, "mesh file (the mesher's) or run file")->required();
    app.add_option("parts", counts, "part counts (ranks), each >= 1")->required()->check(CLI::PositiveNumber);
    app.add_flag("--per-rank", per_rank, "also print one line per rank");
    app.add_option("--csv", csv, "write the summary rows to this CSV file");
    frag::parse_command_line(app, argc, argv);
    // A mesh file (the mesher's: the mesh at the root) or a run file (under /mesh).
    const auto f = frag::h5::File::open_read(path);
    const frag::Mesh m = f.has("mesh") ? frag::read_mesh(f.open_group("mesh")) : frag::read_mesh(f);
    std::printf("mesh %s: %zu %s elements, %zu nodes\n", path.c_str(), m.num_elements(), frag::to_string(m.type),
                m.num_nodes());
    const std::size_t collective_bytes = 16 + kEnergyTerms * sizeof(frag::ExactSum);
    std::printf("collectives per cycle, every rank: 2 allreduce (dt min 16 B; %d exact energy sums %zu B)\n",
                kEnergyTerms, collective_bytes - 16);
    std::ofstream out;
    if (!csv.empty()) {
      out.open(csv);
      out << std::setprecision(10);
      out << "parts,elements,partition_s,edge_cut,owned_max,owned_mean,imbalance_owned,work_max,work_mean,"
             "imbalance_work,ghost_max,ghost_mean,halo_nodes_max,halo_nodes_mean,recv_bytes_max,recv_bytes_mean,"
             "send_bytes_max,send_bytes_mean,recv_msgs_max,recv_msgs_mean,send_msgs_max,send_msgs_mean,"
             "collective_bytes\n";
    }
    for (int np : counts) {
      const Summary s = partition(m, np);
      if (per_rank) {
        std::printf("rank,owned,ghost,halo_nodes,recv_bytes,send_bytes,recv_msgs,send_msgs\n");
        for (std::size_t r = 0; r < s.ranks.size(); ++r) {
          const auto& x = s.ranks[r];
          std::printf("%zu,%lld,%lld,%lld,%lld,%lld,%lld,%lld\n", r, (long long)x.owned, (long long)x.ghost,
                      (long long)x.halo, (long long)x.recv_bytes, (long long)x.send_bytes, (long long)x.recv_msgs,
                      (long long)x.send_msgs);
        }
      }
      const Stat owned = stat(s.ranks, [](auto& x) { return x.owned; });
      const Stat work = stat(s.ranks, [](auto& x) { return x.owned + x.ghost; });
      const Stat ghost = stat(s.ranks, [](auto& x) { return x.ghost; });
      const Stat halo = stat(s.ranks, [](auto& x) { return x.halo; });
      const Stat rb = stat(s.ranks, [](auto& x) { return x.recv_bytes; });
      const Stat sb = stat(s.ranks, [](auto& x) { return x.send_bytes; });
      const Stat rm = stat(s.ranks, [](auto& x) { return x.recv_msgs; });
      const Stat sm = stat(s.ranks, [](auto& x) { return x.send_msgs; });
      std::printf(
          "%d parts (METIS %.2f s, edge cut %lld): owned max %.0f mean %.1f (imbalance %.3f); owned+ghost max %.0f "
          "mean %.1f (%.3f); ghost max %.0f mean %.1f; halo nodes max %.0f mean %.1f; halo bytes/cycle recv max %.0f "
          "mean %.0f, send max %.0f mean %.0f; messages/cycle recv max %.0f mean %.2f, send max %.0f mean %.2f\n",
          np, s.seconds, (long long)s.edge_cut, owned.max, owned.mean, owned.max / owned.mean, work.max, work.mean,
          work.max / work.mean, ghost.max, ghost.mean, halo.max, halo.mean, rb.max, rb.mean, sb.max, sb.mean, rm.max,
          rm.mean, sm.max, sm.mean);
      if (out)
        out << np << ',' << m.num_elements() << ',' << s.seconds << ',' << s.edge_cut << ',' << owned.max << ','
            << owned.mean << ',' << owned.max / owned.mean << ',' << work.max << ',' << work.mean << ','
            << work.max / work.mean << ',' << ghost.max << ',' << ghost.mean << ',' << halo.max << ',' << halo.mean
            << ',' << rb.max << ',' << rb.mean << ',' << sb.max << ',' << sb.mean << ',' << rm.max << ',' << rm.mean
            << ',' << sm.max << ',' << sm.mean << ',' << collective_bytes << '\n';
    }
    return 0;
  });
}
