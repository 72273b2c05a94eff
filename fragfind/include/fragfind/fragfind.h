#pragma once
// fragfind: the fragments of one output time of a run, as connected components
// of the remaining elements (docs/formats.md, "Fragments"; docs/physics.md, "fragfind").
//
//   frag::fragfind::Params p;                       // connectivity, criterion, selection, ...
//   auto sel  = select_debris(mesh, p, file);       // which elements and particles count as debris
//   auto set  = find_fragments(mesh, snap, sel, p, materials);
//
// The kernels (adjacency, union-find, numbering, properties, CGAL geometry)
// are in kernels.h.
#include <string>
#include <vector>

#include "frag/fragments_file.h"
#include "frag/materials.h"
#include "frag/mesh.h"
#include "frag/run_file.h"
#include "fragfind/kernels.h"

namespace frag::fragfind {

struct Params {
  Connectivity connectivity = Connectivity::face;  // what two elements of one fragment share
  double damage_threshold = 1.0;     // an element with damage >= this counts as broken [-]
  double crack_open = 1.0;           // faces mode: a broken face joins its elements until all its pairs reach d_max/delta_c >= this [-]
  bool damage_required = false;      // the damage field must be in the snapshot (threshold chosen below 1 or given)
  double lump_below = 0;             // fragments lighter than this go to the lumped class [kg]; 0 none
  long long obb_min_elements = -1;   // CGAL optimal box for fragments of at least this many elements; -1 none
  bool hulls = true;                 // convex hulls (3D)
  std::vector<std::string> parts;    // debris selection by part name (empty: not by part)
  std::vector<std::string> materials;  // debris selection by material name (empty: not by material)
};

// Which elements and particles are debris.
struct Selection {
  std::vector<std::uint8_t> element;   // per mesh element: 1 selected [flag]
  std::vector<std::uint8_t> part;      // per part: 1 when any of its elements is selected [flag]
  std::vector<std::uint8_t> material;  // per material: 1 when selected by material, or a material of a selected part [flag]
  bool by_material = false, by_part = false;
  std::vector<std::string> part_names; // names of the selected parts (for the record)
};

// Default (no names): the parts flagged debris (everything but explosive
// products). With names: elements whose part is among `parts` and whose
// material is among `materials` (either list empty: no condition). An unknown
// name is a usage error listing the names in `file`; a selection without
// elements is a bad_input error.
Selection select_debris(const Mesh& mesh, const Params& p, const std::string& file);

// Is particle i debris? By the source element's part and the particle's material.
bool particle_selected(const Selection& s, const Mesh& mesh, const Particles& parts, std::size_t i);

// The materials table of the fragments file, from a materials library (rho0, c0).
MaterialTable material_table(const Mesh& mesh, const MaterialLibrary& lib);

// The symmetry planes of the mesh (node sets of kind "symmetry", in mesh
// order) and, per node, the bit mask of the planes it lies on.
std::vector<SymmetryPlane> symmetry_planes(const Mesh& mesh);
std::vector<std::uint32_t> node_plane_masks(const Mesh& mesh);

// The whole computation for one snapshot. `file` names the run in messages.
FragmentSet find_fragments(const Mesh& mesh, const Snapshot& snap, const Selection& sel, const Params& p,
                           const MaterialTable& materials, const std::string& file);

// For each fragment of `cur`, the fragment of `prev` holding most of its
// elements (ties: the smaller id), -1 if none.
std::vector<std::int64_t> parents(const FragmentSet& prev, const FragmentSet& cur);

// The fragment table as CSV (one header line, SI units in the names).
std::string csv_text(const FragmentSet& s);

// The summary printed on stdout: counts, masses of each class against the
// initial debris mass, the largest fragments.
std::string summary_text(const FragmentSet& s, std::size_t top_n = 10);

}  // namespace frag::fragfind
