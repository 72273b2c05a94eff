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
// With --run RUN.h5 (a run file of the same body, any mesh size, a sector
// or the whole of it), the load of each partition over that run: every
// element of the partitioned mesh takes the status, at each snapshot of
// the run, of the run's element whose reference centroid is nearest to its
// own (folded into the run's sector by the sector's mirror planes at 0 and
// its angle). An active element costs 1 on every rank that computes it
// (owned and ghost); a converted one is a particle that stays on the rank
// that owned its element (no migration: the particles of a distributed run
// are not designed yet) and costs --particle-weight. Printed and written
// (--run-csv) per partition and snapshot: the active and converted
// fractions and max / mean over the ranks of the element work and of the
// whole load.
//
// Usage: bench_partition mesh.h5 N [N ...] [--per-rank] [--csv file.csv]
//                        [--run run.h5 --particle-weight W --run-csv file.csv]
// Not a test: prints figures (docs/performance/).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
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
#include "frag/run_file.h"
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
Summary partition(const frag::Mesh& m, int nparts, std::vector<frag::solver::RankLayout>* keep = nullptr) {
  Summary s;
  s.parts = nparts;
  frag::solver::PartitionInfo info;
  const std::vector<std::int32_t> part = frag::solver::partition_elements(m, nparts, &info);
  s.seconds = info.seconds;
  s.edge_cut = info.edge_cut;
  auto layouts = frag::solver::rank_layouts(m, part, nparts);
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
  if (keep) *keep = std::move(layouts);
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

// The reference centroid of every element.
std::vector<std::array<double, 3>> centroids(const frag::Mesh& m) {
  const auto npe = static_cast<std::size_t>(m.npe());
  std::vector<std::array<double, 3>> c(m.num_elements(), {0, 0, 0});
  for (std::size_t e = 0; e < c.size(); ++e) {
    for (std::size_t a = 0; a < npe; ++a)
      for (std::size_t k = 0; k < 3; ++k) c[e][k] += m.x[3 * static_cast<std::size_t>(m.conn[npe * e + a]) + k];
    for (auto& v : c[e]) v /= static_cast<double>(npe);
  }
  return c;
}

// For each point, the nearest of `to` (a uniform grid of cells about two
// points wide, searched in growing shells until the nearest is certain).
std::vector<std::int32_t> nearest(const std::vector<std::array<double, 3>>& from,
                                  const std::vector<std::array<double, 3>>& to) {
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& p : to)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  double vol = 1;
  for (int k = 0; k < 3; ++k) vol *= std::max(hi[k] - lo[k], 1e-9);
  const double h = 2 * std::cbrt(vol / static_cast<double>(to.size()));
  std::array<long, 3> n{};
  for (int k = 0; k < 3; ++k) n[k] = std::max(1L, static_cast<long>((hi[k] - lo[k]) / h) + 1);
  auto cell = [&](const std::array<double, 3>& p, int k) {
    return std::clamp(static_cast<long>(std::floor((p[k] - lo[k]) / h)), 0L, n[k] - 1);
  };
  std::vector<std::int64_t> start(static_cast<std::size_t>(n[0] * n[1] * n[2]) + 1, 0);
  std::vector<std::int32_t> items(to.size());
  auto index = [&](long i, long j, long k) { return static_cast<std::size_t>((i * n[1] + j) * n[2] + k); };
  for (const auto& p : to) ++start[index(cell(p, 0), cell(p, 1), cell(p, 2)) + 1];
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < to.size(); ++t)
      items[static_cast<std::size_t>(fill[index(cell(to[t], 0), cell(to[t], 1), cell(to[t], 2))]++)] =
          static_cast<std::int32_t>(t);
  }
  std::vector<std::int32_t> out(from.size(), -1);
#pragma omp parallel for schedule(dynamic, 4096)
  for (std::size_t q = 0; q < from.size(); ++q) {
    const auto& p = from[q];
    const long ci = cell(p, 0), cj = cell(p, 1), ck = cell(p, 2);
    double best = std::numeric_limits<double>::infinity();
    std::int32_t arg = -1;
    for (long r = 0;; ++r) {  // shell r: the cells at Chebyshev distance r
      for (long i = ci - r; i <= ci + r; ++i)
        for (long j = cj - r; j <= cj + r; ++j)
          for (long k = ck - r; k <= ck + r; ++k) {
            if (std::max({std::labs(i - ci), std::labs(j - cj), std::labs(k - ck)}) != r) continue;
            if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) continue;
            const std::size_t c = index(i, j, k);
            for (auto t = start[c]; t < start[c + 1]; ++t) {
              const auto& b = to[static_cast<std::size_t>(items[static_cast<std::size_t>(t)])];
              const double d = (p[0] - b[0]) * (p[0] - b[0]) + (p[1] - b[1]) * (p[1] - b[1]) + (p[2] - b[2]) * (p[2] - b[2]);
              if (d < best || (d == best && items[static_cast<std::size_t>(t)] < arg)) {
                best = d;
                arg = items[static_cast<std::size_t>(t)];
              }
            }
          }
      // Every point of a shell beyond r is farther than r h from p.
      if (arg >= 0 && std::sqrt(best) <= static_cast<double>(r) * h) break;
      if (r > std::max({n[0], n[1], n[2]})) break;
    }
    out[q] = arg;
  }
  return out;
}

// The run's element that stands for each element of m (see the file's comment).
std::vector<std::int32_t> run_elements_for(const frag::Mesh& m, const frag::Mesh& run) {
  auto from = centroids(m);
  const auto to = centroids(run);
  if (run.domain == frag::MeshDomain::sector3d) {
    const double a = run.sector_angle;
    for (auto& p : from) {
      const double r = std::hypot(p[0], p[1]);
      double t = std::atan2(p[1], p[0]);
      if (t < 0) t += 2 * M_PI;
      t = std::fmod(t, 2 * a);
      if (t > a) t = 2 * a - t;
      p[0] = r * std::cos(t);
      p[1] = r * std::sin(t);
    }
  }
  return nearest(from, to);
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
    std::string run_path, run_csv;
    double particle_weight = 1;
    app.add_option("--run", run_path, "a run file of the same body: the partitions' load at its snapshots");
    app.add_option("--particle-weight", particle_weight,
                   "cost of a particle per cycle, in element cycles (with --run)");
    app.add_option("--run-csv", run_csv, "write the load per partition and snapshot to this CSV file (with --run)");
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
    // The run's statuses, mapped onto this mesh's elements.
    std::vector<double> times;
    std::vector<std::vector<std::uint8_t>> active;  // per snapshot, per element of m: 1 active
    if (!run_path.empty()) {
      const auto rf = frag::h5::File::open_read(run_path);
      frag::check_run_schema(rf);
      const frag::Mesh rm = frag::read_mesh(rf.open_group("mesh"));
      const auto map = run_elements_for(m, rm);
      const frag::SnapshotRequest req{{"elements/status"}, {}, false};
      for (const auto& si : frag::list_snapshots(rf)) {
        const frag::Snapshot snap = frag::read_snapshot(rf, si.index, rm, req);
        std::vector<std::uint8_t> a(m.num_elements());
        for (std::size_t e = 0; e < a.size(); ++e) a[e] = snap.status[static_cast<std::size_t>(map[e])] == 0;
        times.push_back(si.time);
        active.push_back(std::move(a));
      }
      std::printf("run %s: %zu %s elements, %zu snapshots (%.6g to %.6g us) mapped onto the mesh's elements; "
                  "a particle costs %.3g element cycles\n",
                  run_path.c_str(), rm.num_elements(), frag::to_string(rm.type), times.size(),
                  times.empty() ? 0.0 : times.front() * 1e6, times.empty() ? 0.0 : times.back() * 1e6,
                  particle_weight);
    }
    std::ofstream rout;
    if (!run_csv.empty()) {
      rout.open(run_csv);
      rout << std::setprecision(8);
      rout << "parts,time_us,active_fraction,converted_fraction,element_work_max,element_work_mean,"
              "imbalance_elements,load_max,load_mean,imbalance_load\n";
    }
    for (int np : counts) {
      std::vector<frag::solver::RankLayout> layouts;
      const Summary s = partition(m, np, active.empty() ? nullptr : &layouts);
      if (!active.empty()) {
        for (std::size_t k = 0; k < active.size(); ++k) {
          const auto& a = active[k];
          std::vector<double> work(static_cast<std::size_t>(np), 0.0), load(static_cast<std::size_t>(np), 0.0);
          for (int r = 0; r < np; ++r) {
            const auto& L = layouts[static_cast<std::size_t>(r)];
            double w = 0, p = 0;
            for (std::size_t i = 0; i < L.elements.size(); ++i) {
              const auto e = static_cast<std::size_t>(L.elements[i]);
              if (a[e]) w += 1;
              else if (L.element_owned[i]) p += 1;
            }
            work[static_cast<std::size_t>(r)] = w;
            load[static_cast<std::size_t>(r)] = w + particle_weight * p;
          }
          std::size_t na = 0;
          for (auto x : a) na += x;
          auto mx = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
          auto mean = [](const std::vector<double>& v) {
            double t = 0;
            for (double x : v) t += x;
            return t / static_cast<double>(v.size());
          };
          const double fa = static_cast<double>(na) / static_cast<double>(a.size());
          const double wm = mean(work), lm = mean(load);
          std::printf("%d parts, t = %.6g us: active %.3f, converted %.3f; element work max/mean %.3f, load "
                      "max/mean %.3f\n",
                      np, times[k] * 1e6, fa, 1 - fa, wm > 0 ? mx(work) / wm : 0.0, lm > 0 ? mx(load) / lm : 0.0);
          if (rout)
            rout << np << ',' << times[k] * 1e6 << ',' << fa << ',' << 1 - fa << ',' << mx(work) << ',' << wm << ','
                 << (wm > 0 ? mx(work) / wm : 0.0) << ',' << mx(load) << ',' << lm << ','
                 << (lm > 0 ? mx(load) / lm : 0.0) << '\n';
        }
      }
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
