#pragma once
// The solver tool's work between its command line and its files: the set-up
// from a scene and a mesh, the output plan, snapshots, time histories,
// checkpoints, and the run file (through frag/run_file.h) with its XDMF.
//
// Files of a run with output OUT (run.h5):
//   OUT                       the run file, written at the end (temp + rename)
//   OUT minus .h5 + ".xmf"    XDMF time series of the snapshots (ParaView)
//   OUT.work/                 work folder while the run goes on, removed at the end:
//     snapshot_<k>.h5           each snapshot as written (a small run file of its own, atomic)
//     checkpoint.h5             the last checkpoint (atomic: a killed run leaves it readable)
// --restart resumes from OUT.work/checkpoint.h5 and gives the same run file
// as a run that was never stopped (the provenance's date and command line aside).
// The checkpoint keeps the scene the run was made with; the scene of the
// restart may differ from it only in restart_changeable_keys() (docs/tools.md),
// any other difference is a bad_input error naming the keys.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "frag/mesh.h"
#include "frag/record.h"
#include "frag/run_file.h"
#include "frag/scene.h"
#include "solver/simulation.h"

namespace frag::solver {

// Numerical parameters, materials and boundary conditions from the scene's
// [solver] section, its materials (with overrides) and the mesh's node sets:
// kind symmetry is a bilateral plane, rigid_wall a unilateral contact with the
// friction of the scene's i-th [[boundary]] (node set boundary_<i>), and
// velocity node sets take that boundary's velocity.
SolverSetup setup_from_scene(const frag::Scene& scene, const frag::Mesh& mesh);

// The scene keys that may change on --restart (scene_differences names):
// [solver] end_time (later than the checkpoint's time), output_times (those
// up to the checkpoint's time unchanged: their snapshots are written) and
// checkpoint_interval. Anything else (history_interval included: the rows
// before and after would be at different intervals, which no scene
// describes) is refused. The thread count (--threads) is not in the scene:
// results do not depend on it.
const std::vector<std::string>& restart_changeable_keys();

struct OutputPlan {
  double end_time = 0;                 // [s]
  std::vector<double> times;           // snapshot times, increasing, the end time last [s]
  std::vector<std::string> fields;     // element fields of each snapshot (run_file.h names)
  double checkpoint_interval = 0;      // [s], 0 = none
  long long history_interval = 1;      // cycles between rows of the time histories
};
OutputPlan output_plan(const frag::Scene& scene);

// A probe ring: the mesh's node set probe_<name>.
struct ProbeRing {
  std::string name;                    // node set name, "probe_<name>"
  std::vector<std::int32_t> nodes;
  bool axisymmetric = false;           // radius = x (the mesh's (x, y) are (r, z)), else hypot(x, y)
};
std::vector<ProbeRing> probe_rings(const frag::Mesh& mesh);

// Time histories, one row per recorded cycle (docs/formats.md, /history).
// A distributed run (domain given; the probes' nodes are rows of the whole
// mesh): each rank sums its owned probe nodes, the sums merged exactly; the
// same rows on every rank.
class History {
 public:
  explicit History(std::vector<ProbeRing> probes, const Domain* domain = nullptr);
  void record(const Simulation& sim);
  long long last_cycle() const { return last_cycle_; }
  std::vector<frag::HistoryColumn> columns() const;
  void restore(const std::vector<frag::HistoryColumn>& cols);  // from a checkpoint

 private:
  std::vector<ProbeRing> probes_;
  std::vector<std::size_t> probe_count_;  // nodes of each probe ring in the whole mesh [count]
  const Domain* domain_ = nullptr;
  std::vector<frag::HistoryColumn> cols_;
  long long last_cycle_ = -1;
};

// The snapshot of the current state with the chosen element fields.
frag::Snapshot make_snapshot(const Simulation& sim, const std::vector<std::string>& fields);

struct RunOptions {
  std::string input;                   // mesh.h5 (for messages and the output check)
  std::string output;                  // run.h5
  bool force = false;
  bool restart = false;
  bool quiet = false;
  double stop_after = -1;              // stop (as if killed) at the first cycle ending at or after this simulated
                                       // time [s]: the work folder stays, no output; < 0 never
  bool checkpoint_at_stop = false;     // write a checkpoint there first (--stop-at: a run split into jobs)
  std::string keep_checkpoints;        // test hook: after the k-th checkpoint (k = 0, 1, ...) the work folder is
                                       // copied to keep_checkpoints/<k> (a run killed just then); "" never
  // A distributed run (MPI, solver/README.md, "Distributed runs (MPI)"): makes this
  // rank's Domain from the whole mesh (a collective: partition, halos). The
  // scene is checked first (distributed.h check_distributable); rank 0 does
  // all file output. Empty: one process.
  std::function<std::shared_ptr<const Domain>(const frag::Mesh&)> distribute;
};

struct RunSummary {
  long long cycles = 0;
  double time = 0;                     // [s]
  std::size_t snapshots = 0;
  double energy_error = 0;
  double wall_seconds = 0;
  double cycle_seconds = 0;            // wall time in the cycles (advance_cycle), set-up and output aside [s]
  long long cycles_timed = 0;          // the cycles of cycle_seconds (this run's: not those before a restart)
  bool stopped = false;                // stopped by stop_after (no output written)
};

// Advances one cycle; the step is clamped so that sim.time() lands exactly on
// `t_stop` (nothing when it is there already). A cycle that fails is
// repeated from the same state with half the step, up to
// Params::max_retries times, then frag::Error(numerical) naming the element
// (global id), its part, the time and the reason; elements found tangled
// that a distortion criterion catches are converted first and the cycle is
// repeated with the same step. The retry policy lives here, the phases in
// Simulation::try_cycle (each written once). Simulation::step calls this.
void advance_cycle(Simulation& sim, double t_stop);

// Runs the scene's solver stage on the mesh and writes the run file.
// The mesh is taken over by the solver (give it with std::move to keep the
// peak memory to the solver's own state; a copy is made otherwise).
RunSummary run(frag::Mesh mesh, const frag::Scene& scene, const frag::RunRecord& rec, const RunOptions& opt);

}  // namespace frag::solver
