#pragma once
// METIS partitions of a mesh's element graph and the layout of each part as
// one rank of a distributed run holds it (issue #18): the library
// solver_partition (METIS, libmetis-dev), used by the MPI solver
// (solver/src/mpi/mpi_domain.cpp) and by bench_partition, which prints the
// figures of these layouts.
//
// A rank holds its owned elements (its part) and ONE layer of ghost
// elements: the elements of other parts that share a node with an owned
// element. Every node of an owned element then gathers its force from all of
// its elements, in the order of one process (the local elements keep the
// order of the mesh's rows), so that no force sum travels: ghost elements are
// computed again on every rank that holds them. Halo nodes are the nodes of
// ghost elements on no owned element: their positions and velocities come
// each cycle from their owner, the lowest part among the node's elements
// (which holds all of the node's elements). Nodes on no element (none in the
// mesher's meshes) belong to part 0.
#include <cstdint>
#include <vector>

#include "frag/mesh.h"

namespace frag::solver {

struct PartitionInfo {
  double seconds = 0;         // METIS's time [s]
  std::int64_t edge_cut = 0;  // faces between parts (METIS's objective) [count]
};

// The part of every element: METIS k-way on the dual graph (elements sharing
// a face: 4 nodes for hexahedra, 2 for quadrilaterals), METIS's defaults,
// seed 1 (the same parts on every call). nparts = 1: all 0.
std::vector<std::int32_t> partition_elements(const frag::Mesh& m, int nparts, PartitionInfo* info = nullptr);

// One part as a rank holds it. Rows are those of the mesh (/elements, /nodes).
struct RankLayout {
  std::vector<std::int64_t> elements;       // rows of the local elements, owned and ghost, increasing [index]
  std::vector<std::uint8_t> element_owned;  // per local element: 1 owned, 0 ghost [flag]
  std::vector<std::int64_t> nodes;          // rows of the local nodes (those of the local elements), increasing [index]
  std::vector<std::uint8_t> node_owned;     // per local node: 1 if this part is its owner [flag]
  std::vector<std::int32_t> halo_owner;     // per local node: the owner part of a halo node, -1 for a node on an owned element [index]
  std::int64_t owned = 0, ghost = 0, halo = 0;  // counts of owned and ghost elements, halo nodes
};

// The layouts of all parts (only >= 0: that part's alone, the others left
// empty), from the part of every element.
std::vector<RankLayout> rank_layouts(const frag::Mesh& m, const std::vector<std::int32_t>& part, int nparts,
                                     int only = -1);

}  // namespace frag::solver
