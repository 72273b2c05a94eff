#pragma once
// A distributed run on the driver's side (issue #18; solver/README.md,
// "Distributed runs (MPI)"): what it refuses, the mesh a rank holds, and the
// snapshots gathered to rank 0, which writes the one run file (the layout
// of one process's, so that fragfind, subgrid and stats read it unchanged).
// MPI-free: the communication is the Domain's (domain.h).
#include "frag/mesh.h"
#include "frag/run_file.h"
#include "frag/scene.h"
#include "solver/domain.h"

namespace frag::solver {

// What a distributed run does not do yet is refused before any work, with
// an input error naming the scene key: cracks along faces ([fracture] mode =
// "faces"). Burn, strength, damage, the conversions into particles (damage,
// spall, distortion, tangled elements), the particles (every rank holds
// them all: SPH or ballistic, their contact with the mesh), symmetry
// planes, rigid walls, prescribed velocities, probes, the 2D models (the
// axis constraint included), checkpoints and restarts (on any number of
// ranks, one process included: the checkpoint is in the whole mesh's rows)
// are distributed.
void check_distributable(const frag::Scene& scene, const frag::Mesh& mesh);

// The rank's local mesh: its elements and nodes (Domain::element_row,
// node_row) in the whole mesh's row order, connectivity renumbered, the node
// sets restricted to its nodes; ids, parts and materials kept.
frag::Mesh local_mesh(const frag::Mesh& mesh, const Domain& d);

// The snapshot of the whole mesh at rank 0 from every rank's local one
// (make_snapshot): each node and element row from its owner, the particles
// as rank 0 holds them (every rank holds them all). A collective; the other
// ranks get an empty snapshot.
frag::Snapshot gather_snapshot(const frag::Snapshot& local, const Domain& d);

}  // namespace frag::solver
