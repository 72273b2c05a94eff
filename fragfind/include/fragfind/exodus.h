#pragma once
// Exodus II results files (other hydrocodes' runs) in and out of fragfind
// (docs/formats.md, "Exodus II"; libexodusii, Debian's libexodusii-dev).
//
// Reading: the element blocks (HEX8, or QUAD4 read as plane strain; one
// element type per file) become the mesh, one part and one material per block
// (named by the block's name, else block_<id>); the nodal coordinates plus the
// displacements, the velocities, a failure (damage) variable and a removed
// (status) variable become a snapshot; element masses come from a MASS
// variable or from DENSITY x volume, at the first time step. find_fragments
// then runs on them unchanged.
//
//   frag::fragfind::ExodusReader r(path, names);
//   const Mesh& mesh = r.mesh();                  // masses from the first time step
//   Snapshot s = r.read_step(k);                  // k = 0 .. r.steps().size() - 1
//
// Writing: one snapshot of a run (run.h5) as an Exodus II file with one time
// step, one block per part (write_exodus).
#include <array>
#include <string>
#include <vector>

#include "frag/mesh.h"
#include "frag/record.h"
#include "frag/run_file.h"

namespace frag::fragfind {

// Is `path` named like an Exodus II file (.exo, .e, .ex2, .exoII, case-insensitive)?
bool is_exodus_path(const std::string& path);

// Names of the variables read (case-insensitive). A name given by the user
// (`*_given`) must be in the file; a default name is used when present.
struct ExodusNames {
  std::string damage = "DAMAGE";   // element: broken when >= the damage threshold
  std::string status = "STATUS";   // element: nonzero = removed (eroded, converted): broken
  std::string mass = "MASS";       // element mass [kg]
  std::string density = "DENSITY"; // element density [kg/m^3] (mass = density x volume)
  std::array<std::string, 3> velocity{"VELX", "VELY", "VELZ"};      // nodal [m/s], required
  std::array<std::string, 3> displacement{"DISPX", "DISPY", "DISPZ"};  // nodal [m], optional
  bool damage_given = false, status_given = false, mass_given = false, density_given = false,
       velocity_given = false, displacement_given = false;
};

class ExodusReader {
 public:
  // Opens the file and reads the mesh (bad_input naming the file and the
  // block or variable on anything missing or inconsistent).
  ExodusReader(const std::string& path, const ExodusNames& names);
  ~ExodusReader();
  ExodusReader(const ExodusReader&) = delete;
  ExodusReader& operator=(const ExodusReader&) = delete;

  const Mesh& mesh() const { return mesh_; }
  // One entry per time step: index k (0-based; Exodus step k + 1), time, cycle = k + 1.
  const std::vector<SnapshotInfo>& steps() const { return steps_; }
  // Positions (coordinates + displacements), velocities, status (from the
  // status variable, else 0) and damage (from the damage variable, else empty).
  Snapshot read_step(std::size_t k) const;
  // What was read, for the run record: "name = variable" lines.
  const std::vector<std::pair<std::string, std::string>>& used() const { return used_; }
  bool has_damage() const { return damage_ >= 0; }

 private:
  std::vector<double> element_var(int var, int step) const;  // 1-based var index and step, mesh order
  std::vector<double> nodal_var(int var, int step) const;
  std::string where(const std::string& what) const;

  std::string path_;
  int id_ = -1;
  int dim_ = 3;
  Mesh mesh_;
  std::vector<SnapshotInfo> steps_;
  std::vector<long long> block_ids_, block_sizes_;
  std::vector<std::string> nvar_names_, evar_names_;
  int damage_ = -1, status_ = -1, mass_ = -1, density_ = -1;
  std::array<int, 3> vel_{-1, -1, -1}, disp_{-1, -1, -1};
  std::vector<std::pair<std::string, std::string>> used_;
};

// Writes `snap` of a run (its mesh `mesh`) as an Exodus II file at `path`
// (written whole to the temporary name `path` is given, see AtomicOutput):
// coordinates = the initial positions of the snapshot's nodes (faces mode:
// a split node's copy at its original's), displacements DISPX/DISPY/DISPZ,
// velocities VELX/VELY/VELZ; one block per part with elements (block id =
// part row + 1, name = the part's name, property DEBRIS = its debris flag),
// element variables MASS, STATUS, DAMAGE and the snapshot's other scalar
// element fields (upper-case names; DENSITY = mass / current volume when the
// snapshot has none); node and element id maps = global ids + 1; the run
// record as QA and information records.
void write_exodus(const std::string& path, const Mesh& mesh, const Snapshot& snap, const RunRecord& rec);

}  // namespace frag::fragfind
