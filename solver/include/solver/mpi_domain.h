#pragma once
// The MPI side of a distributed run (issue #18; library solver_mpi, built
// with FRAG_MPI): the session of the solver process and the Domain
// (domain.h) of its rank, from a METIS partition (partition.h).
//
//   mpirun -np N build/solver/solver mesh.h5 --scene s.toml -o run.h5
//
// One part per rank; rank 0 partitions the mesh, every rank reads the mesh
// file itself and keeps its local part (distributed.h local_mesh).
#include <memory>

#include "frag/mesh.h"
#include "solver/domain.h"

namespace frag::solver::mpi {

// MPI_Init when the process was started by an MPI launcher (mpirun sets
// OMPI_COMM_WORLD_SIZE, MPICH's PMI_SIZE), else nothing: a solver run
// without mpirun (also one started by a process that initialised MPI alone,
// such as ParaView's pvpython) is the one-process solver, untouched.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  // The end of the tool with its exit code: 0 finalizes MPI; another code
  // ends every rank (MPI_Abort with that code, which mpirun returns). Rank 0
  // aborts at once; another rank first waits a few seconds, so that an error
  // every rank met (a refused scene, a numerical failure) is printed once,
  // by rank 0, whose abort ends the others.
  int finish(int code);
  // Before a non-root rank reports an error: the pause above (nothing on rank 0).
  void pause_before_error() const;

 private:
  bool active_ = false, finished_ = false;
  int rank_ = 0, size_ = 1;
};

// This rank's Domain for the whole mesh (a collective over MPI_COMM_WORLD):
// rank 0 partitions it into one part per rank (partition_elements) and
// broadcasts the parts; each rank builds its layout (rank_layouts), its halo
// messages (which nodes it sends to and receives from each neighbour) and,
// at rank 0, the rows every rank owns (for gather).
std::shared_ptr<const Domain> make_domain(const frag::Mesh& mesh);

}  // namespace frag::solver::mpi
