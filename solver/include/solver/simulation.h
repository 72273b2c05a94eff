#pragma once
// The simulation: set-up from a frag::Mesh, one try of a cycle as a flat list
// of phase calls (phases.h), each written once, its commit with the energy
// balance, and checkpoints; the retry of a failed cycle with a smaller step
// is the driver's (driver.h advance_cycle). No file I/O besides the checkpoint group
// it is handed; the run file is written by the driver (driver.h, through frag/run_file.h).
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "frag/h5.h"
#include "frag/mesh.h"
#include "frag/run_file.h"
#include "solver/domain.h"
#include "solver/fields.h"
#include "solver/crack_phase.h"
#include "solver/conversion_phase.h"
#include "solver/particle_phase.h"
#include "solver/phases.h"
#include "solver/sph.h"
#include "solver/sph_particles.h"
#include "solver/state.h"
#include "solver/weibull.h"

namespace frag::solver {

struct SolverSetup {
  Params params;
  std::vector<MaterialModel> models;         // one per mesh material (same order as Mesh::materials)
  std::vector<BoundaryCondition> boundaries;  // resolved on the mesh's node indices
  std::vector<double> initial_energy;        // specific internal energy per element [J/kg] (empty: 0)
  std::vector<double> initial_velocity;      // velocity per node, 3 per node [m/s] (empty: each part's velocity)
  // Weibull variability of the fracture strain (used when params.fracture.enabled)
  bool weibull = false;                      // draw a factor per element (else 1)
  frag::fracture::WeibullParams weibull_params;
  std::uint64_t seed = 0;                    // the scene's seed [-]
  // A distributed run (domain.h; solver/README.md, "Distributed runs (MPI)"): this
  // rank's share of the mesh. The mesh given to the Simulation is then the
  // rank's local mesh (its owned and ghost elements and their nodes, in the
  // order of the whole mesh's rows; distributed.h local_mesh), and every sum,
  // minimum and failure is global. Null: one process.
  std::shared_ptr<const Domain> domain;
  // Distributed runs: per boundary condition, whether its node set has nodes
  // in the whole mesh and the position of its first one (a rigid wall's
  // plane point, the same on every rank). Empty: from the local nodes.
  // At rank 0 also the node set in the whole mesh's rows, in its order (what
  // a checkpoint holds, as one process writes it).
  struct BoundaryAnchor {
    bool any = false;
    std::array<double, 3> first{0, 0, 0};  // [m]
    std::vector<std::int32_t> rows;        // rank 0 only [index]
  };
  std::vector<BoundaryAnchor> boundary_anchors;
};

// A material model from a library entry and the solver's options.
MaterialModel make_material_model(const frag::Material& m, const Params& prm);

// Wall time spent in each phase (seconds, accumulated over cycles).
struct PhaseTimes {
  double forces = 0, assemble = 0, nodes = 0, kinematics = 0, materials = 0, particles = 0, conversion = 0, dt = 0,
         energy = 0;
  double cracks = 0;  // faces mode: cohesive and closing forces, insertion and splitting
  double halo = 0;    // distributed runs: the halo exchange of each try and the failure's reduction
  double total() const {
    return forces + assemble + nodes + kinematics + materials + particles + conversion + dt + energy + cracks + halo;
  }
};

class Simulation {
 public:
  Simulation(const frag::Mesh& mesh, SolverSetup setup);
  // The same from a mesh the caller gives up: its arrays are moved into the
  // solver's state (or freed once converted) before the solver's own arrays
  // are allocated, so that the input mesh does not add to the peak memory.
  // `mesh` is left with its small parts only (parts, materials, node sets).
  Simulation(frag::Mesh&& mesh, SolverSetup setup);

  // Advances one accepted cycle (driver.h advance_cycle: the step clamped to
  // land on `t_stop`, a failed cycle retried with half the step up to
  // Params::max_retries times, then frag::Error(numerical)).
  void step(double t_stop);
  // Cycles until time() >= t_stop.
  void run_to(double t_stop);

  double time() const { return t_; }
  long long cycle() const { return cycle_; }
  double dt_last() const { return dt_prev_; }     // step just taken [s]
  double dt_next() const { return dt_next_; }     // next step before clamping [s]
  std::int64_t dt_element() const { return dt_elem_; }  // element that sets the next step
  int retries() const { return retries_; }        // cycles repeated with a smaller step so far
  const Energy& energy() const { return energy_; }
  const PhaseTimes& phase_times() const { return times_; }
  void reset_phase_times() { times_ = {}; }

  const Params& params() const { return setup_.params; }
  const Nodes& nodes() const { return nodes_; }
  const Elements& elements() const { return el_; }
  const ElementState& state() const { return cur_; }
  const std::vector<MaterialModel>& models() const { return setup_.models; }
  const std::vector<std::string>& part_names() const { return part_names_; }
  const ParticleContact& contact() const { return contact_; }
  // This rank's share of a distributed run (domain.h), null for one process.
  const Domain* domain() const { return dom_; }
  // SPH particles made from converted elements; how they move and touch the
  // mesh: particle_phase.h ([fracture] particle_motion, particle_contact).
  const frag::sph::Particles& particles() const { return particles_; }
  std::size_t conversions() const { return particles_.n; }

  // The pieces of one cycle, for the driver's retry loop (driver.h advance_cycle):
  // The step towards t_stop (clamped to land on it, no sliver before it); 0 when there.
  double plan_step(double t_stop) const;
  // Tries the cycle with step dt: forces at x^n (once per cycle: a smaller
  // step reuses them), then nodes, kinematics and materials at t^n + dt; the
  // trial state is left in place. Returns the first failure, if any.
  FailureInfo try_cycle(double dt);
  // Back to x^n, v^(n-1/2) after a failed try.
  void reject_cycle();
  // After a Jacobian failure, at the try's x^(n+1): the tangled elements that a
  // distortion criterion of their material catches (empty when none or when off).
  std::vector<std::int32_t> tangled_to_convert(double dt) const;
  // Whether `any` holds on some rank (a collective in a distributed run): the
  // driver converts tangled elements when some rank has them.
  bool on_any_rank(bool any) const { return dom_ ? dom_->max(any ? 1 : 0) != 0 : any; }
  // Converts them at the start-of-cycle state (after reject_cycle); the next
  // try recomputes the gradients and forces at x^n.
  void convert_tangled(const std::vector<std::int32_t>& tangled);
  void count_retry() { ++retries_; }
  // Commits the last successful try: particles, cracks, conversion, t^(n+1),
  // the next stable step and the energy balance (fails on a collapsed step,
  // the dt floor or a lost energy balance). `retried`: the first failure
  // that a halved step got past (none if the cycle was not retried).
  void finish_cycle(double t_stop, double dt, double dt_planned, const FailureInfo& retried);
  // frag::Error(numerical) naming the element (global id), its part, the time and the reason.
  [[noreturn]] void fail(const FailureInfo& f, double t) const;

  // Converts the listed elements (local indices) at the current state with
  // criterion c, as the conversion phase does, and refreshes the energy terms
  // that are states (kinetic, internal, particle terms). For tests and tools.
  void convert_now(const std::vector<std::int32_t>& elements, frag::Criterion c);

  // Cracks along faces ([fracture] mode = "faces"; crack_phase.h): the face
  // table, broken flags, cohesive states and energies.
  const CrackPhase& crack() const { return crack_; }
  // Breaks the listed faces (indices into crack().table) at the current
  // state, as the cycle does, and refreshes the energy terms. For tests.
  void crack_now(const std::vector<std::int32_t>& faces);

  // Checkpoint: everything the next cycle reads, stored exactly (a restart
  // continues bit for bit): the fields of the tables of fields.h whose level
  // is current or half_step, the scalars of scalar_fields() and the energy
  // terms. Written into / read from the group given.
  // Distributed (domain.h): write_checkpoint is a collective that gathers
  // the state to rank 0 in the whole mesh's rows, so that the checkpoint is
  // the one a single process writes (g is used on rank 0 only, null on the
  // others); read_checkpoint takes every rank's rows from such a checkpoint,
  // whatever the number of ranks that wrote it (one process included).
  void write_checkpoint(const h5::Group* g) const;
  void write_checkpoint(const h5::Group& g) const { write_checkpoint(&g); }
  void read_checkpoint(const h5::Group& g);

 private:
  void build(frag::Mesh& mesh);  // takes the mesh's arrays over
  void initialize_state();
  void lap(double& acc);  // adds the wall time since the last lap to acc
  struct Trial;
  // The energy terms at the current state; with a trial, its works and
  // sums accumulated (the cycle's commit), else only the states refreshed.
  void refresh_energy(double dt_avg, const Trial* trial);
  // Distributed runs (domain.h): null flags count everything (one process).
  const std::uint8_t* owned_nodes() const { return dom_ ? dom_->node_owned.data() : nullptr; }
  const std::uint8_t* owned_elements() const { return dom_ ? dom_->element_owned.data() : nullptr; }
  // The stable step over all ranks: compute_stable_dt, then the global
  // minimum with the element of lowest mesh row (its local index, -1 when
  // this rank does not hold it).
  StableDt stable_dt(double t, double horizon) const;
  // The first failure of a try over all ranks: the lowest phase (kinematics
  // 0, materials 1), then the lowest mesh row, as one process finds it.
  FailureInfo global_failure(const FailureInfo& local, int phase) const;
  // After a conversion appended particles from `first` on: their sound
  // speeds from their elements; distributed, every rank's new particles to
  // every rank in one process's order (share_new_particles); with SPH the
  // accelerations of the present state. Returns the new particles of all
  // ranks (a collective in a distributed run).
  std::size_t new_particles(std::size_t first);
  std::size_t share_new_particles(std::size_t first);
  // convert_failed_elements of a list (this rank's elements) with the
  // particles kept of owned elements only, then new_particles; the contact's
  // face list is stale when any rank converted. In the faces mode the nodes
  // of the elements that left split where they held their neighbours
  // together (crack_release; dt: the step, for the closing penalty). Returns
  // the particles made.
  std::size_t convert_list(const ConversionList& cl, ElementState& st, ElementState& other, double time, double dt);
  // The step of the last cycle, or the next one's before the first: the step
  // that a split between cycles (convert_now, crack_now, a tangle's
  // conversion) gives the new pairs' closing penalty [s].
  double last_step() const { return dt_prev_ > 0 ? dt_prev_ : dt_next_; }
  void contact_forces(double dt);  // particle-mesh contact at x^n into nodes_.f and contact_ (particle_phase.h)
  // A numerical failure of particle i: a non-finite state, or (energy) the energy
  // balance gone with the particle holding more energy than any element.
  [[noreturn]] void fail_particle(std::int64_t i, double t, bool energy = false) const;
  // The scalars carried from one cycle to the next (the checkpoint's attributes):
  // one list for the writer and the reader.
  std::vector<ScalarField> scalar_fields();

  SolverSetup setup_;
  Nodes nodes_;
  Elements el_;
  ElementState cur_, next_;
  NodeConstraints bc_;           // symmetry planes and prescribed velocities, per node
  std::vector<RigidWall> walls_;  // rigid walls: unilateral contact with friction on every node
  MaterialGroups groups_;
  std::vector<std::string> part_names_;
  std::vector<std::array<double, 3>> part_velocity_;  // initial velocity of each part [m/s]
  double energy_floor_ = 0;      // smallest scale of the energy error: 1e-6 of the run's energy budget [J]
  Energy energy_;
  PhaseTimes times_;
  double t_ = 0;
  long long cycle_ = 0;
  double dt_prev_ = 0;           // step from t^(n-1) to t^n [s]
  double dt_next_ = 0;           // stable step for the next cycle (safety factor applied) [s]
  static constexpr std::size_t kStepWindow = 8;
  std::array<double, kStepWindow> dt_window_{};  // the stable estimates (safety factor applied) of the last cycles, newest first [s]
  std::int64_t dt_elem_ = -1;
  int retries_ = 0;
  // The cycle in progress (try_cycle .. finish_cycle): not carried between
  // cycles, so not in the checkpoint.
  struct Trial {
    double dt_avg = 0;            // mid-step of the last try [s]
    frag::ExactSum bc_work;       // work of the constraints (this rank's owned nodes; merged at the commit) [J]
    frag::ExactSum axis_work;     // axisymmetric: work of the axis constraint (likewise) [J]
    frag::ExactSum wall_normal, wall_friction;  // work of the walls' normal and friction reactions (likewise) [J]
  };
  Trial trial_;
  bool forces_current_ = false;   // nodes_.f and the element forces are those of x^n for this cycle
  bool gradients_stale_ = false;  // el_ gradients are not those of x^n (a try's kinematics overwrote them)
  double lap_t0_ = 0;             // PhaseTimes: the last lap [s]
  frag::sph::Particles particles_;          // converted elements
  frag::sph::Params sph_params_;            // SPH parameters: materials, symmetry planes and walls acting on the particles
  frag::sph::axi::AxiWork sph_work_;        // SPH scratch and the accelerations carried between steps (the
                                            // axisymmetric step's meridional density too; planar: unused)
  double sph_dt_ = 0;                       // stable step of the particles (cfl applied) [s]; inf without particles
  std::vector<std::int32_t> active_per_node_;  // active elements at each node [count]
  ParticleContact contact_;                 // particle-mesh contact (empty when off)
  CrackPhase crack_;                        // cracks along faces (off unless [fracture] mode = "faces")
  const Domain* dom_ = nullptr;             // setup_.domain: this rank's share of a distributed run, null alone
};

}  // namespace frag::solver
