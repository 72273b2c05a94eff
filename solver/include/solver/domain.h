#pragma once
// One rank's share of a distributed-memory run (issue #18; solver/README.md,
// "Distributed runs (MPI)"): which of its elements and nodes it owns, and
// the few exchanges the cycle needs. The interface is MPI-free, so that
// solver_core and solver_lib build without MPI; the MPI implementation is
// solver/src/mpi/mpi_domain.cpp (library solver_mpi, built with FRAG_MPI).
//
// A rank holds the elements of its part of a METIS partition (owned) and one
// layer of ghost elements around them (solver/partition.h), in the order of
// the mesh's rows, so that every node of an owned element gathers its force
// from all its elements in the order of one process: the ghost elements are
// computed again where they are held, and no force or element state travels.
// What travels:
//   exchange_halo   after the position update: x and v of the halo nodes
//                   (the nodes of ghost elements on no owned element), from
//                   their owner; at set-up also their mass and v
//   sum             the exact energy sums and works: the states of the
//                   accumulators (frag/exact_sum.h), merged, not doubles
//   min_loc         the stable step: the global minimum, exact, the element
//                   of lowest mesh row among equal ones
//   min             the first failure of a try (lowest row), so that every
//                   rank retries or fails alike
//   gather          the snapshots' and checkpoints' rows to rank 0, in the
//                   mesh's order
//   gather_concat   lists of any length (the constrained nodes of a
//                   checkpoint) to rank 0, in rank order
//   all_gather_concat  the same to every rank (the particles a cycle's
//                   conversions made, which every rank holds; the contact
//                   faces each rank found for them)
// Every sum counts each element and node once, on its owner
// (element_owned, node_owned), so that the results are those of one process
// bit for bit.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "frag/exact_sum.h"

namespace frag::solver {

class Domain {
 public:
  virtual ~Domain() = default;

  int rank = 0;                              // this rank [index]
  int ranks = 1;                             // ranks of the run [count]
  std::int64_t global_nodes = 0;             // nodes of the whole mesh [count]
  std::int64_t global_elements = 0;          // elements of the whole mesh [count]
  std::vector<std::int64_t> element_row;     // mesh row of each local element, increasing [index]
  std::vector<std::uint8_t> element_owned;   // per local element: 1 owned, 0 ghost [flag]
  std::vector<std::int64_t> node_row;        // mesh row of each local node, increasing [index]
  std::vector<std::uint8_t> node_owned;      // per local node: 1 if this rank is its owner [flag]

  bool root() const { return rank == 0; }
  // The local index of a mesh row, -1 if this rank does not hold it.
  std::int64_t local_element(std::int64_t row) const { return find(element_row, row); }
  std::int64_t local_node(std::int64_t row) const { return find(node_row, row); }

  // Every halo node takes its owner's values of the given per-node arrays
  // (comps values per node each).
  virtual void exchange_halo(std::span<std::vector<double>* const> arrays, int comps) const = 0;
  // Each accumulator becomes the sum of that accumulator over the ranks.
  virtual void sum(std::span<frag::ExactSum> acc) const = 0;
  // The global minimum of value and, among the ranks with that minimum, the
  // lowest key (keys < 0 do not count; -1 when none).
  virtual void min_loc(double& value, std::int64_t& key) const = 0;
  // The same with the maximum (lowest key among equal maxima).
  virtual void max_loc(double& value, std::int64_t& key) const = 0;
  virtual std::int64_t min(std::int64_t v) const = 0;
  virtual std::int64_t max(std::int64_t v) const = 0;
  // Rows of row_bytes bytes, one per owned node (nodes = true) or owned
  // element of this rank, in local order: all ranks' at rank 0, in the
  // mesh's row order (global rows x row_bytes); empty on the other ranks.
  virtual std::vector<unsigned char> gather(const void* local, std::size_t row_bytes, bool nodes) const = 0;

  // bytes bytes from every rank, concatenated in rank order at rank 0 (empty
  // on the other ranks). A collective.
  virtual std::vector<unsigned char> gather_concat(const void* local, std::size_t bytes) const = 0;

  // The same, concatenated in rank order on every rank. A collective.
  virtual std::vector<unsigned char> all_gather_concat(const void* local, std::size_t bytes) const = 0;

  // gather() of a vector with `comps` values per row.
  template <class T>
  std::vector<T> gather_rows(const std::vector<T>& local, std::size_t comps, bool nodes) const {
    std::vector<T> owned;
    const auto& mask = nodes ? node_owned : element_owned;
    owned.reserve(local.size());
    for (std::size_t i = 0; i < mask.size(); ++i)
      if (mask[i])
        for (std::size_t k = 0; k < comps; ++k) owned.push_back(local[comps * i + k]);
    const std::vector<unsigned char> b = gather(owned.data(), comps * sizeof(T), nodes);
    std::vector<T> out(b.size() / sizeof(T));
    if (!b.empty()) std::memcpy(out.data(), b.data(), b.size());
    return out;
  }

 private:
  static std::int64_t find(const std::vector<std::int64_t>& rows, std::int64_t row) {
    const auto it = std::lower_bound(rows.begin(), rows.end(), row);
    return it != rows.end() && *it == row ? it - rows.begin() : -1;
  }
};

}  // namespace frag::solver
