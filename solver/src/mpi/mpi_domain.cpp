// The MPI session and Domain of a distributed run (solver/mpi_domain.h).
#include "solver/mpi_domain.h"

#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>
#include <type_traits>

#include "frag/error.h"
#include "frag/progress.h"
#include "solver/partition.h"

namespace frag::solver::mpi {

namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Error(ExitCode::internal, std::string("MPI: ") + what + " failed");
}

// mpirun's ranks (Open MPI: OMPI_COMM_WORLD_SIZE; MPICH's hydra: PMI_SIZE). Not
// PMIX_RANK alone: a process that initialised MPI as a singleton (ParaView's
// pvpython does) sets it, with OMPI_MCA_ess = singleton, for its children too.
bool launched_by_mpirun() {
  const char* ess = std::getenv("OMPI_MCA_ess");
  if (ess && std::string(ess) == "singleton") return false;
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE");
}

static_assert(std::is_trivially_copyable_v<frag::ExactSum>, "accumulators travel as bytes");

// The displacements of byte counts laid end to end, in rank order, and one
// more at the end: the total (what names the collective in the message when
// it passes 2 GB).
std::vector<int> displacements(const std::vector<int>& counts, const char* what) {
  std::vector<int> displs(counts.size() + 1, 0);
  std::size_t off = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    off += static_cast<std::size_t>(counts[r]);
    if (off > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(ExitCode::internal, std::string("MPI ") + what + ": more than 2 GB in all");
    displs[r + 1] = static_cast<int>(off);
  }
  return displs;
}

// `bytes` bytes from every rank, concatenated in rank order at rank 0 (empty
// elsewhere); counts, if given, gets each rank's byte count at rank 0.
std::vector<unsigned char> gather_bytes(const void* local, std::size_t bytes, std::vector<int>* counts = nullptr) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error(ExitCode::internal, "MPI gather: more than 2 GB from one rank");
  const int mine = static_cast<int>(bytes);
  std::vector<int> n(rank == 0 ? static_cast<std::size_t>(ranks) : 0);
  check(MPI_Gather(&mine, 1, MPI_INT, n.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  const std::vector<int> displs = displacements(n, "gather");
  std::vector<unsigned char> all;
  if (rank == 0) all.resize(static_cast<std::size_t>(displs.back()));
  check(MPI_Gatherv(local, mine, MPI_BYTE, all.data(), n.data(), displs.data(), MPI_BYTE, 0, MPI_COMM_WORLD),
        "MPI_Gatherv");
  if (counts) *counts = std::move(n);
  return all;
}

// The reduction of Domain::sum: inout[i] += in[i], exactly.
void merge_sums(void* in, void* inout, int* len, MPI_Datatype*) {
  const auto* a = static_cast<const frag::ExactSum*>(in);
  auto* b = static_cast<frag::ExactSum*>(inout);
  for (int i = 0; i < *len; ++i) b[i].merge(a[i]);
}

class MpiDomain final : public Domain {
 public:
  struct Link {
    int rank = 0;                      // the neighbour
    std::vector<std::int32_t> nodes;   // local nodes, in increasing mesh row (the same order on both sides)
  };
  std::vector<Link> recv, send;        // halo nodes from their owner; owned nodes to the ranks that have them as halo
  // Rank 0: the rows each rank owns, by rank (for gather).
  std::vector<int> owned_nodes_of, owned_elements_of;
  std::vector<std::int64_t> node_rows_of, element_rows_of;

  void exchange_halo(std::span<std::vector<double>* const> arrays, int comps) const override {
    const std::size_t per = arrays.size() * static_cast<std::size_t>(comps);
    std::size_t ns = 0, nr = 0;
    for (const auto& l : send) ns += l.nodes.size();
    for (const auto& l : recv) nr += l.nodes.size();
    sbuf_.resize(ns * per);
    rbuf_.resize(nr * per);
    std::vector<MPI_Request> req;
    req.reserve(send.size() + recv.size());
    std::size_t off = 0;
    for (const auto& l : recv) {
      req.emplace_back();
      check(MPI_Irecv(rbuf_.data() + off, static_cast<int>(l.nodes.size() * per), MPI_DOUBLE, l.rank, kTag,
                      MPI_COMM_WORLD, &req.back()),
            "MPI_Irecv");
      off += l.nodes.size() * per;
    }
    off = 0;
    for (const auto& l : send) {
      double* b = sbuf_.data() + off;
      for (auto i : l.nodes)
        for (const auto* a : arrays)
          for (int c = 0; c < comps; ++c) *b++ = (*a)[static_cast<std::size_t>(comps) * static_cast<std::size_t>(i) + c];
      req.emplace_back();
      check(MPI_Isend(sbuf_.data() + off, static_cast<int>(l.nodes.size() * per), MPI_DOUBLE, l.rank, kTag,
                      MPI_COMM_WORLD, &req.back()),
            "MPI_Isend");
      off += l.nodes.size() * per;
    }
    check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    const double* b = rbuf_.data();
    for (const auto& l : recv)
      for (auto i : l.nodes)
        for (auto* a : arrays)
          for (int c = 0; c < comps; ++c) (*a)[static_cast<std::size_t>(comps) * static_cast<std::size_t>(i) + c] = *b++;
  }

  void sum(std::span<frag::ExactSum> acc) const override {
    // The accumulators' states merged by a reduction whose operation is
    // ExactSum::merge (exact: any order and grouping of the ranks gives the
    // same sums), so that each rank sends and receives about log2(ranks)
    // times the states, not every rank's (an all-gather: ranks x 552 B per
    // accumulator).
    static const MPI_Datatype type = [] {
      MPI_Datatype t;
      check(MPI_Type_contiguous(static_cast<int>(sizeof(frag::ExactSum)), MPI_BYTE, &t), "MPI_Type_contiguous");
      check(MPI_Type_commit(&t), "MPI_Type_commit");
      return t;
    }();
    static const MPI_Op op = [] {
      MPI_Op o;
      check(MPI_Op_create(&merge_sums, 1, &o), "MPI_Op_create");
      return o;
    }();
    check(MPI_Allreduce(MPI_IN_PLACE, acc.data(), static_cast<int>(acc.size()), type, op, MPI_COMM_WORLD),
          "MPI_Allreduce");
  }

  void min_loc(double& value, std::int64_t& key) const override { extremum(value, key, MPI_MIN); }
  void max_loc(double& value, std::int64_t& key) const override { extremum(value, key, MPI_MAX); }

  std::int64_t min(std::int64_t v) const override { return reduce(v, MPI_MIN); }
  std::int64_t max(std::int64_t v) const override { return reduce(v, MPI_MAX); }

  std::vector<unsigned char> gather(const void* local, std::size_t row_bytes, bool nodes) const override {
    const auto& own = nodes ? node_owned : element_owned;
    std::size_t mine = 0;
    for (auto o : own) mine += o;
    if (mine * row_bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(ExitCode::internal, "MPI gather: more than 2 GB from one rank");
    std::vector<int> counts, displs;
    std::vector<unsigned char> all;
    const auto& of = nodes ? owned_nodes_of : owned_elements_of;
    if (root()) {
      for (int c : of) {
        if (static_cast<std::size_t>(c) * row_bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
          throw Error(ExitCode::internal, "MPI gather: more than 2 GB from one rank");
        counts.push_back(static_cast<int>(static_cast<std::size_t>(c) * row_bytes));
      }
      displs = displacements(counts, "gather");
      all.resize(static_cast<std::size_t>(displs.back()));
    }
    check(MPI_Gatherv(local, static_cast<int>(mine * row_bytes), MPI_BYTE, all.data(), counts.data(), displs.data(),
                      MPI_BYTE, 0, MPI_COMM_WORLD),
          "MPI_Gatherv");
    if (!root()) return {};
    const auto& rows = nodes ? node_rows_of : element_rows_of;
    const auto n = static_cast<std::size_t>(nodes ? global_nodes : global_elements);
    std::vector<unsigned char> out(n * row_bytes);
    for (std::size_t k = 0; k < rows.size(); ++k)
      std::memcpy(out.data() + static_cast<std::size_t>(rows[k]) * row_bytes, all.data() + k * row_bytes, row_bytes);
    return out;
  }

  std::vector<unsigned char> gather_concat(const void* local, std::size_t bytes) const override {
    return gather_bytes(local, bytes);
  }

  std::vector<unsigned char> all_gather_concat(const void* local, std::size_t bytes) const override {
    if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(ExitCode::internal, "MPI all-gather: more than 2 GB from one rank");
    const int mine = static_cast<int>(bytes);
    std::vector<int> n(static_cast<std::size_t>(ranks));
    check(MPI_Allgather(&mine, 1, MPI_INT, n.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
    const std::vector<int> displs = displacements(n, "all-gather");
    const auto off = static_cast<std::size_t>(displs.back());
    std::vector<unsigned char> all(off);
    if (off == 0) return all;
    check(MPI_Allgatherv(local, mine, MPI_BYTE, all.data(), n.data(), displs.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgatherv");
    return all;
  }

 private:
  static constexpr int kTag = 18;
  mutable std::vector<double> sbuf_, rbuf_;

  void extremum(double& value, std::int64_t& key, MPI_Op op) const {
    double g = value;
    check(MPI_Allreduce(&value, &g, 1, MPI_DOUBLE, op, MPI_COMM_WORLD), "MPI_Allreduce");
    constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
    const std::int64_t k = reduce(value == g && key >= 0 ? key : kNone, MPI_MIN);
    value = g;
    key = k == kNone ? -1 : k;
  }
  static std::int64_t reduce(std::int64_t v, MPI_Op op) {
    std::int64_t g = v;
    check(MPI_Allreduce(&v, &g, 1, MPI_INT64_T, op, MPI_COMM_WORLD), "MPI_Allreduce");
    return g;
  }
};

}  // namespace

Session::Session(int& argc, char**& argv) {
  if (!launched_by_mpirun()) return;
  int provided = 0;
  // Threads (OpenMP) inside a rank, MPI called outside parallel regions only.
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "solver: error: MPI_Init failed\n");
    std::exit(static_cast<int>(ExitCode::internal));
  }
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (rank_ != 0) frag::set_quiet(true);  // rank 0 speaks for the run
}

Session::~Session() {
  if (active_ && !finished_) MPI_Finalize();
}

void Session::pause_before_error() const {
  if (active_ && rank_ != 0) std::this_thread::sleep_for(std::chrono::seconds(3));
}

int Session::finish(int code) {
  if (!active_ || finished_) return code;
  finished_ = true;
  if (code != 0) MPI_Abort(MPI_COMM_WORLD, code);
  MPI_Finalize();
  return code;
}

std::shared_ptr<const Domain> make_domain(const frag::Mesh& mesh) {
  auto d = std::make_shared<MpiDomain>();
  MPI_Comm_rank(MPI_COMM_WORLD, &d->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &d->ranks);
  const std::size_t ne = mesh.num_elements(), nn = mesh.num_nodes();
  d->global_elements = static_cast<std::int64_t>(ne);
  d->global_nodes = static_cast<std::int64_t>(nn);
  if (ne > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw input_error("solver: a distributed run of more than 2^31 elements");
  // The parts: rank 0's METIS partition, broadcast (one partition for all).
  std::vector<std::int32_t> part(ne, 0);
  if (d->root()) {
    PartitionInfo info;
    part = partition_elements(mesh, d->ranks, &info);
    char line[160];
    std::snprintf(line, sizeof line, "solver: %d ranks, METIS partition of %zu elements in %.3f s, edge cut %lld",
                  d->ranks, ne, info.seconds, static_cast<long long>(info.edge_cut));
    frag::info(line);
  }
  check(MPI_Bcast(part.data(), static_cast<int>(ne), MPI_INT32_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
  RankLayout L = std::move(rank_layouts(mesh, part, d->ranks, d->rank)[static_cast<std::size_t>(d->rank)]);
  d->element_row = std::move(L.elements);
  d->element_owned = std::move(L.element_owned);
  d->node_row = std::move(L.nodes);
  d->node_owned = std::move(L.node_owned);

  // Halo messages: my halo nodes grouped by owner (increasing row within
  // each); the owners learn which of their nodes to send (all-to-all).
  const auto P = static_cast<std::size_t>(d->ranks);
  std::vector<std::vector<std::int64_t>> want(P);
  for (std::size_t i = 0; i < d->node_row.size(); ++i)
    if (L.halo_owner[i] >= 0) {
      const auto o = static_cast<std::size_t>(L.halo_owner[i]);
      if (o == static_cast<std::size_t>(d->rank)) throw Error(ExitCode::internal, "MPI domain: a halo node of its own");
      want[o].push_back(d->node_row[i]);
    }
  for (std::size_t o = 0; o < P; ++o) {
    if (want[o].empty()) continue;
    MpiDomain::Link l;
    l.rank = static_cast<int>(o);
    for (auto row : want[o]) l.nodes.push_back(static_cast<std::int32_t>(d->local_node(row)));
    d->recv.push_back(std::move(l));
  }
  std::vector<int> scount(P), rcount(P), sdispl(P), rdispl(P);
  for (std::size_t o = 0; o < P; ++o) scount[o] = static_cast<int>(want[o].size());
  check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Alltoall");
  std::vector<std::int64_t> sflat, rflat;
  for (std::size_t o = 0; o < P; ++o) {
    sdispl[o] = static_cast<int>(sflat.size());
    sflat.insert(sflat.end(), want[o].begin(), want[o].end());
  }
  int total = 0;
  for (std::size_t r = 0; r < P; ++r) {
    rdispl[r] = total;
    total += rcount[r];
  }
  rflat.resize(static_cast<std::size_t>(total));
  check(MPI_Alltoallv(sflat.data(), scount.data(), sdispl.data(), MPI_INT64_T, rflat.data(), rcount.data(),
                      rdispl.data(), MPI_INT64_T, MPI_COMM_WORLD),
        "MPI_Alltoallv");
  for (std::size_t r = 0; r < P; ++r) {
    if (rcount[r] == 0) continue;
    MpiDomain::Link l;
    l.rank = static_cast<int>(r);
    for (int k = 0; k < rcount[r]; ++k) {
      const std::int64_t row = rflat[static_cast<std::size_t>(rdispl[r] + k)];
      const std::int64_t i = d->local_node(row);
      if (i < 0 || !d->node_owned[static_cast<std::size_t>(i)])
        throw Error(ExitCode::internal, "MPI domain: rank " + std::to_string(r) + " asks for node row " +
                                            std::to_string(row) + ", which rank " + std::to_string(d->rank) +
                                            " does not own");
      l.nodes.push_back(static_cast<std::int32_t>(i));
    }
    d->send.push_back(std::move(l));
  }

  // Rank 0: the rows every rank owns, each node and element exactly once.
  auto gather_rows = [&](const std::vector<std::int64_t>& rows, const std::vector<std::uint8_t>& owned,
                         std::vector<int>& of, std::vector<std::int64_t>& all, std::size_t n, const char* what) {
    std::vector<std::int64_t> mine;
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (owned[k]) mine.push_back(rows[k]);
    std::vector<int> bytes;
    const std::vector<unsigned char> b = gather_bytes(mine.data(), mine.size() * sizeof(std::int64_t), &bytes);
    of.clear();
    for (int c : bytes) of.push_back(c / static_cast<int>(sizeof(std::int64_t)));
    all.resize(b.size() / sizeof(std::int64_t));
    if (!b.empty()) std::memcpy(all.data(), b.data(), b.size());
    if (!d->root()) return;
    std::vector<std::uint8_t> seen(n, 0);
    for (auto r : all)
      if (r < 0 || static_cast<std::size_t>(r) >= n || seen[static_cast<std::size_t>(r)]++)
        throw Error(ExitCode::internal, std::string("MPI domain: a ") + what + " row owned twice or out of range");
    if (all.size() != n) throw Error(ExitCode::internal, std::string("MPI domain: a ") + what + " without an owner");
  };
  gather_rows(d->node_row, d->node_owned, d->owned_nodes_of, d->node_rows_of, nn, "node");
  gather_rows(d->element_row, d->element_owned, d->owned_elements_of, d->element_rows_of, ne, "element");
  return d;
}

}  // namespace frag::solver::mpi
