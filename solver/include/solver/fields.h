#pragma once
// One table of fields per structure of arrays of the solver's state (issue
// #16): the checkpoint writer and reader, the element fields of the
// snapshots, the energy terms of the checkpoint and the rows of the time
// history all iterate these tables, so that a field cannot be written in one
// place and missing from another (a field missed by the checkpoint was a
// silent restart error: the contact's `changed` flag, before this table).
//
// Each table lists every member of its structure (a static_assert in
// fields.cpp compares the table's length with the structure's size: a member
// added to the structure and not to its table does not compile), with
//   name        the dataset's name in the checkpoint (and in messages)
//   ref         the member (a std::vector of double, int32, int64 or uint8, or
//               of the cohesive states, written as their 7 doubles)
//   components  values per entity (3 for a vector, 6 for a symmetric tensor;
//               negative: -k per element node, k npe per element)
//   unit        SI unit ("1" dimensionless, "index", "flag", "count")
//   level       the time level of its values, which says what a restart
//               needs of it (Level below)
//   flags       where it travels with an MPI decomposition (halo: exchanged
//               with neighbouring ranks; migrates: moves with a particle that
//               changes rank) and, for particles, whether ghosts have it (pair)
//   snapshot    the run file's element field it is written as (elements/<name>,
//               docs/formats.md), nullptr if none
//
// The layout of the checkpoint (OUTPUT.work/checkpoint.h5, group /checkpoint;
// docs/formats.md "Checkpoint") is these tables: one group per structure,
// one dataset per field of level current or half_step, at its own type,
// rows x components; the scalars of the cycle (Simulation::scalar_fields) and
// the energy terms (energy_terms) as attributes.
//
// Faces mode ([fracture] mode = "faces", crack_phase.h): cracks split nodes,
// so the node count, the node ids, the connectivity, the constraints and the
// boundary node sets change during a run. They are fields of level current
// (in the conversion mode they keep their set-up values, and the checkpoint
// stores those), each per-node array at its current size, and the crack
// state (crack_fields, crack_scalars) is a table like the others.
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "frag/h5.h"
#include "frag/run_file.h"
#include "solver/cohesive.h"
#include "solver/crack_phase.h"
#include "solver/domain.h"
#include "solver/particle_phase.h"
#include "solver/sph.h"
#include "solver/sph_axi.h"
#include "solver/sph_particles.h"
#include "solver/state.h"

namespace frag::solver {

// What a restart needs of a field.
enum class Level : std::uint8_t {
  current,    // state at t^n carried into the next cycle: checkpointed
  half_step,  // state at t^(n-1/2) (leapfrog velocities, a mid-step rate): checkpointed
  derived,    // carried into the next cycle but a function of checkpointed fields, recomputed on restart
              // (Simulation::read_checkpoint says from what)
  constant,   // set up from the mesh and the scene, never changed afterwards: rebuilt on restart
  scratch,    // written in a cycle before it is read there: neither checkpointed nor rebuilt
};
inline bool checkpointed(Level l) { return l == Level::current || l == Level::half_step; }
const char* to_string(Level l);

// Where a field travels (an MPI decomposition is to come; these are the lists it will use).
enum FieldFlags : unsigned {
  kHalo = 1u,      // exchanged with neighbouring ranks (ghost nodes, elements, particles)
  kMigrates = 2u,  // moves with a particle to the rank that takes it over
  kPair = 4u,      // a particle field that ghost particles carry too (n + n_ghost rows in a step)
};

// The cohesive states (cohesive.h CohesiveState, one per node pair of a
// broken face) are stored as their 7 doubles in the order of the structure:
// sigma_c, delta_c, delta_max, dissipated, t0 (3).
using FieldRef = std::variant<std::vector<double>*, std::vector<std::int32_t>*, std::vector<std::int64_t>*,
                              std::vector<std::uint8_t>*, std::vector<frag::fracture::CohesiveState>*>;
using SnapshotRef = std::variant<std::vector<double>*, std::vector<std::uint8_t>*>;
const char* storage_name(const FieldRef& r);  // "f64", "i32", "i64", "u8", "f64" (cohesive states)

template <class S>
struct Field {
  const char* name;
  FieldRef (*ref)(S&);
  int components;
  const char* unit;
  Level level;
  unsigned flags;
  const char* snapshot = nullptr;                     // elements/<snapshot> of the run file, nullptr none
  SnapshotRef (*snapshot_ref)(frag::Snapshot&) = nullptr;  // its member of frag::Snapshot
};

// The tables (fields.cpp). Particle-sized arrays outside frag::sph::Particles
// (the contact's springs, the SPH step's carried accelerations) have tables
// of their own: they migrate with the particle too.
std::span<const Field<Nodes>> node_fields();
std::span<const Field<Elements>> element_fields();
std::span<const Field<ElementState>> element_state_fields();
std::span<const Field<frag::sph::Particles>> particle_fields();
std::span<const Field<ContactSprings>> contact_spring_fields();
std::span<const Field<frag::sph::axi::AxiWork>> sph_work_fields();
// Resolved boundary conditions: per constrained node (NodeConstraints) and
// the node set of each BoundaryCondition (its name, kind, normal and velocity
// are the scene's). Cracks append the copies of split nodes to both.
std::span<const Field<NodeConstraints>> constraint_fields();
std::span<const Field<BoundaryCondition>> boundary_fields();
// The crack state (crack_phase.h CrackPhase): per face of the table, per
// node pair of the broken faces, the pairs not yet open. The members before
// `broken` (face table, parameters) are set up from the mesh and the scene.
std::span<const Field<CrackPhase>> crack_fields();

// The energy terms (docs/physics.md, Solver): every member of Energy, its unit,
// and its column of the time history (/history/<history>; nullptr: not a column).
struct EnergyTerm {
  const char* name;
  double Energy::*member;
  const char* unit;
  const char* history;
  bool accumulated;  // summed over the cycles (else a state of t^n)
};
std::span<const EnergyTerm> energy_terms();

// A scalar of the cycle (Simulation::scalar_fields): the time, the steps,
// counters and flags carried from one cycle to the next.
struct ScalarField {
  const char* name;
  std::variant<double*, int*, long long*, std::int64_t*, std::size_t*, bool*> ref;  // (LP64: int64_t, size_t are long, unsigned long)
  const char* unit;
};

// The scalars of CrackPhase (energies of the last crack_forces, largest
// ratios, counters), appended to Simulation::scalar_fields.
struct CrackScalar {
  const char* name;
  std::variant<double CrackPhase::*, std::size_t CrackPhase::*> member;
  const char* unit;
};
std::span<const CrackScalar> crack_scalars();

// Every checkpointed field of `table` (Level current or half_step) of s as a
// dataset of g. rows < 0: the vector as it is (its size / components rows);
// else the first rows x components values (particles: the ghosts' entries of
// the pair fields are left out). Components per element node (< 0) need S
// to be Elements (its npe).
template <class S>
void write_fields(const h5::Group& g, std::span<const Field<S>> table, const S& s, long long rows = -1);

// Reads them back into s, each checked for its shape and unit. rows: the
// number of rows each must have; kKeepSize: the size the vector already has
// (set-up allocated it); kAnyRows: any.
inline constexpr long long kKeepSize = -1, kAnyRows = -2;
template <class S>
void read_fields(const h5::Group& g, std::span<const Field<S>> table, S& s, long long rows = kKeepSize);

// Distributed runs (domain.h): the checkpointed fields of a per-node
// (nodes = true) or per-element table of this rank's s, gathered to rank 0
// in the whole mesh's rows, each row from its owner (a collective; the
// other ranks get empty vectors). A field that is empty on every rank stays
// empty. Values are copied as they are: fields that hold local node indices
// (the connectivity) must be renumbered first.
template <class S>
S gather_fields(std::span<const Field<S>> table, const S& s, const Domain& d, bool nodes);

// The reverse on reading such a checkpoint: every checkpointed field of the
// table in g, in the whole mesh's whole_rows rows, of which `local` takes
// the rows `rows` (the whole mesh's rows of the local entities,
// Domain::node_row or element_row). A field that set-up left empty in
// `local` must be empty in g, any other must have whole_rows rows (as
// read_fields with kKeepSize checks one process's).
template <class S>
void read_fields_rows(const h5::Group& g, std::span<const Field<S>> table, S& local, std::size_t whole_rows,
                      std::span<const std::int64_t> rows);

// Rows of the fields that migrate (kMigrates) as bytes, row after row, each
// row its fields in the table's order (a particle as it travels between
// ranks): the bytes of a row; rows [first, last) of s packed; count packed
// rows appended to s's vectors; s's vectors cut to `rows` rows. The entity
// counts (Particles::n) are the caller's.
template <class S>
std::size_t migrating_row_bytes(std::span<const Field<S>> table);
template <class S>
std::vector<unsigned char> pack_migrating_rows(std::span<const Field<S>> table, const S& s, std::size_t first,
                                               std::size_t last);
template <class S>
void append_migrating_rows(std::span<const Field<S>> table, S& s, const unsigned char* rows, std::size_t count);
template <class S>
void truncate_migrating_rows(std::span<const Field<S>> table, S& s, std::size_t rows);

}  // namespace frag::solver
