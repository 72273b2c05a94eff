#pragma once
// The run file (run.h5, schema frag.run): the mesh in its initial state under
// /mesh, the run record under /provenance, and one group per output time under
// /snapshots (docs/formats.md, "Run"). The solver writes through this module;
// fragfind and the tests read (and the tests write synthetic runs) through it.
//
// Writing:
//   auto f = frag::h5::File::create(out.temp_path());
//   frag::write_run_header(f, mesh, &record);     // schema, /mesh, /provenance, /snapshots
//   frag::append_snapshot(f, snap);                // /snapshots/000000, count = 1
//   frag::write_run_history(f, columns);           // /history (optional)
//
// Reading:
//   auto f = frag::h5::File::open_read(path);
//   frag::check_run_schema(f);
//   frag::Mesh mesh = frag::read_mesh(f.open_group("mesh"));
//   auto list = frag::list_snapshots(f);           // times and cycles
//   std::size_t k = frag::find_snapshot(list, t, path);
//   frag::Snapshot s = frag::read_snapshot(f, k, mesh, {{"nodes/position", "elements/status"}});
//
// Element fields are optional in a snapshot (the scene chooses what is
// written): an empty vector is not written, and a field absent from the file
// is read as an empty vector, unless it is requested, in which case the read
// fails naming the file and the dataset. Particles are all-or-nothing: when
// the group /snapshots/<k>/particles exists it holds every particle dataset
// (with 0 rows when there are no particles).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "frag/h5.h"
#include "frag/mesh.h"
#include "frag/vocabulary.h"

namespace frag {

struct RunRecord;

inline constexpr const char* run_schema = "frag.run";
inline constexpr int run_schema_version = 1;

// Criterion, ElementStatus (the codes of elements/criterion, elements/status): frag/vocabulary.h.

// SPH particles made from converted elements, one entry per particle.
struct Particles {
  std::vector<double> x;                        // position, 3 per particle [m]
  std::vector<double> v;                        // velocity, 3 per particle [m/s]
  std::vector<double> mass;                     // mass [kg]
  std::vector<double> volume;                   // volume [m^3]
  std::vector<std::int32_t> material;           // row of /mesh/materials/name [index]
  std::vector<double> internal_energy;          // total internal energy [J]
  std::vector<double> stress;                   // Cauchy stress, 6 per particle (xx yy zz xy yz zx) [Pa]
  std::vector<double> damage;                   // Johnson-Cook damage D at conversion [-]
  std::vector<double> conversion_time;          // time of conversion [s]
  std::vector<double> conversion_strain_rate;   // rate of deformation D at conversion, 6 per particle [1/s]
  std::vector<std::int64_t> source_element;     // row of /mesh/elements it was made from [index]
  std::vector<double> relative_kinetic_energy;  // kinetic energy of the element's nodes relative to its mean motion, kept as internal energy [J]
  std::vector<std::uint8_t> criterion;          // Criterion that fired [flag]

  std::size_t size() const { return mass.size(); }
  void resize(std::size_t n);                   // every field to n rows (zero-filled)
  // Appends row i of `o` (used to select particles).
  void push_back_from(const Particles& o, std::size_t i);
};

// One output time of a run. Node arrays have 3 entries per node, element
// arrays one (6 for strain_rate) per element of /mesh, in mesh order. An empty
// optional field is absent from the file.
struct Snapshot {
  double time = 0;                              // simulated time [s]
  long long cycle = 0;                          // solver cycle number [count]
  // Nodes (required)
  std::vector<double> x;                        // current positions, 3 per node [m]
  std::vector<double> v;                        // velocities, 3 per node [m/s]
  // Elements: status (required) ...
  std::vector<std::uint8_t> status;             // ElementStatus: 0 active, 1 converted, 2 eroded [flag]
  // ... and optional fields
  std::vector<std::uint8_t> criterion;          // Criterion that fired (0 none) [flag]
  std::vector<double> damage;                   // Johnson-Cook damage D [-]
  std::vector<double> fracture_factor;          // Weibull factor on the fracture strain [-]
  std::vector<double> density;                  // current density [kg/m^3]
  std::vector<double> pressure;                 // pressure [Pa]
  std::vector<double> von_mises;                // von Mises equivalent stress [Pa]
  std::vector<double> eps_p;                    // equivalent plastic strain [-]
  std::vector<double> eps_p_rate;               // equivalent plastic strain rate [1/s]
  std::vector<double> temperature;              // temperature [K]
  std::vector<double> burn_fraction;            // explosive burn fraction [-]
  std::vector<double> internal_energy;          // specific internal energy [J/kg]
  std::vector<double> strain_rate;              // rate of deformation D, 6 per element [1/s]
  std::vector<double> mass;                     // the mass the element carries now: its own and what eroded
                                                // neighbours left at its corners (distorted_solids = "erode";
                                                // empty otherwise: /mesh/elements/mass) [kg]
  // Split mesh ([fracture] mode = "faces", once a crack has split nodes;
  // empty otherwise): the snapshot's own nodes (x, v above then have one row
  // per entry of node_id, not per node of /mesh) and its connectivity.
  std::vector<std::int64_t> node_id;            // global node id of each of the snapshot's nodes [id]
  std::vector<std::int64_t> conn;               // npe per element of /mesh, into the snapshot's nodes [index]
  // Open crack faces (faces mode; empty otherwise): one row per node pair
  // of a broken face whose nodes have separated.
  std::vector<std::int64_t> crack_face;         // global face id, fpe gid_a + local face of a (fpe = 6 or 4) [id]
  std::vector<double> crack_opening;            // largest effective opening / critical opening, d_max / delta_c [-]
  // Particles existing at this time
  Particles particles;
  bool has_particles = true;                    // false: the file has no particles group here
};

// Names of the snapshot's datasets, relative to /snapshots/<k>, for requests
// and messages: "nodes/position", "nodes/velocity", "elements/status",
// "elements/damage", ..., and "particles" (the whole particles group).
const std::vector<std::string>& snapshot_field_names();

struct SnapshotRequest {
  std::vector<std::string> required;  // fields that must be present (error naming the dataset if not)
  std::vector<std::string> optional;  // fields read when present
  bool read_all_present = true;       // also read every other field that is present; false: only `required` and `optional`
};

struct SnapshotInfo {
  std::size_t index = 0;  // k in /snapshots/<k>
  double time = 0;        // [s]
  long long cycle = 0;
};

// ---- writing --------------------------------------------------------------
// Root attributes schema/version, /mesh (write_mesh), /provenance (if rec is
// given) and an empty /snapshots with count = 0.
void write_run_header(const h5::File& f, const Mesh& mesh, const RunRecord* rec);
// The same with /mesh copied from another run file's header (`source`, e.g.
// one written by the overload above), for a writer that no longer holds the mesh.
void write_run_header(const h5::File& f, const h5::File& source, const RunRecord* rec);
// Writes `s` as the next snapshot (/snapshots/<count>) and increments count.
// Checks every array's length against /mesh (internal error if wrong). Returns k.
std::size_t append_snapshot(const h5::File& f, const Snapshot& s);
// One column of the time history (/history/<name>), one row per recorded cycle.
struct HistoryColumn {
  std::string name;     // "time", "dt", "kinetic", "probe_mid_radius", ...
  std::string units;    // "s", "J", "m", ...
  std::vector<double> values;
};
void write_run_history(const h5::File& f, const std::vector<HistoryColumn>& columns);

// ---- reading --------------------------------------------------------------
// Checks schema frag.run version 1 (bad_input naming the file otherwise).
void check_run_schema(const h5::File& f);
// Times and cycles of every snapshot, in file order (bad_input if /snapshots
// is missing or its count disagrees with the groups).
std::vector<SnapshotInfo> list_snapshots(const h5::Group& root);
// The snapshot whose time is `time`: the nearest one, if it lies within 1% of
// the smallest spacing between snapshots (a solver may stop a cycle past the
// asked time), or 1e-6 relative with a single snapshot; otherwise bad_input
// naming the file and listing the times there.
std::size_t find_snapshot(const std::vector<SnapshotInfo>& list, double time, const std::string& file);
// Reads /snapshots/<k>, checking shapes against `mesh` and units; a requested
// field that is absent is a bad_input error naming the file and dataset.
Snapshot read_snapshot(const h5::Group& root, std::size_t k, const Mesh& mesh, const SnapshotRequest& req = {});
std::vector<HistoryColumn> read_run_history(const h5::Group& root);  // empty if /history is absent

// ---- particles as a table (shared with fragments.h5) -----------------------
// Writes every particle field as datasets of `g` (0 rows allowed).
void write_particles(const h5::Group& g, const Particles& p);
// Reads them back, checking shapes and units; `num_materials` and
// `num_elements` bound the index fields (no check when < 0).
Particles read_particles(const h5::Group& g, long long num_materials = -1, long long num_elements = -1);

}  // namespace frag
