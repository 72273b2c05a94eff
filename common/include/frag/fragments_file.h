#pragma once
// The fragments file (fragments.h5, schema frag.fragments): the fragments found
// by fragfind at one output time of a run, one row per fragment sorted by
// decreasing mass, the SPH particles carried through one to a row, the
// materials' reference density and sound speed, and the element-to-fragment
// map (docs/formats.md, "Fragments"). fragfind writes it; subgrid and stats
// read it.
//
//   auto f = frag::h5::File::open_read(path);
//   frag::FragmentSet s = frag::read_fragments(f);   // checks schema and shapes
//   s.fragments.mass[0];                             // heaviest fragment [kg]
//   s.particles.conversion_strain_rate;              // 6 per particle [1/s]
//   s.materials.density[s.particles.material[i]];    // rho0 [kg/m^3]
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "frag/h5.h"
#include "frag/run_file.h"

namespace frag {

inline constexpr const char* fragments_schema = "frag.fragments";
inline constexpr int fragments_schema_version = 1;

// Element-to-fragment codes besides fragment ids (>= 0).
inline constexpr std::int64_t kNotDebris = -1;   // element not selected, or broken (converted / damaged)
inline constexpr std::int64_t kLumped = -2;      // element of a fragment lumped into the small class

// One row per fragment, sorted by decreasing mass (row = id; ties by the
// smallest global element id). Vectors 3 per row, symmetric tensors 6 per row
// (xx yy zz xy yz zx), 3x3 matrices 9 per row (row-major, row i = axis i).
struct Fragments {
  std::vector<std::int64_t> id;                 // fragment id = row, 0 the heaviest [index]
  std::vector<std::int64_t> n_elements;         // number of elements [count]
  std::vector<std::int64_t> first_element;      // smallest global element id in the fragment (tie-break key) [index]
  std::vector<double> mass;                     // mass [kg]
  std::vector<double> center;                   // centre of mass, 3 per row [m]
  std::vector<double> velocity;                 // velocity of the centre of mass, 3 per row [m/s]
  std::vector<double> kinetic_energy;           // kinetic energy, sum over lumped nodal masses [J]
  std::vector<double> angular_momentum;         // about the centre of mass, 3 per row [kg m^2/s]
  std::vector<double> inertia;                  // inertia tensor about the centre of mass, 6 per row [kg m^2]
  std::vector<double> principal_moments;        // eigenvalues of the inertia tensor, descending, 3 per row [kg m^2]
  std::vector<double> principal_axes;           // unit eigenvectors, 9 per row (row i goes with moment i) [1]
  std::vector<double> polar_angle;              // angle of the velocity from +z, in [0, pi] [rad]
  std::vector<double> azimuthal_angle;          // angle of the velocity about z from +x, in (-pi, pi] [rad]
  std::vector<double> hull_volume;              // volume of the convex hull of its nodes [m^3] (NaN in 2D)
  std::vector<double> hull_area;                // surface area of that hull [m^2] (NaN in 2D)
  std::vector<double> presented_area;           // mean presented area = hull_area / 4 (Cauchy) [m^2]
  std::vector<double> box_lengths;              // edge lengths of the box along the principal axes, descending, 3 per row [m]
  std::vector<double> box_axes;                 // unit edge directions of that box, 9 per row, in the order of box_lengths [1]
  std::vector<double> aspect_ratio;             // box: longest over shortest edge [1] (2D: longest over middle)
  std::vector<double> aspect_ratio_middle;      // box: longest over middle edge [1]
  std::vector<double> obb_lengths;              // CGAL optimal oriented box edge lengths, descending, 3 per row [m] (NaN if not computed)
  std::vector<std::uint32_t> symmetry_planes;   // bit i set: touches symmetry plane i of /symmetry_planes [flag]
  std::vector<double> mirrored_mass;            // mass x 2^(planes touched): the whole fragment it stands for [kg]
  std::vector<std::int32_t> part;               // part with the largest share of the mass [index into /mesh parts]
  std::vector<std::int32_t> material;           // material with the largest share of the mass [index into /materials]

  std::size_t size() const { return mass.size(); }
  void resize(std::size_t n);                   // every field to n rows (zero-filled)
};

// Materials of the run, with what subgrid needs (reference density and bulk sound speed).
struct MaterialTable {
  std::vector<std::string> name;                // material names (index = Particles::material, Fragments::material)
  std::vector<double> density;                  // reference density rho0 [kg/m^3]
  std::vector<double> sound_speed;              // bulk sound speed c0 [m/s] (NaN where the EOS has none)
};

// Fragments below the lumping mass (fragfind --lump-below), summed into one class.
struct LumpedClass {
  double mass_limit = 0;                        // fragments lighter than this were lumped [kg]; 0 = no lumping
  long long count = 0;                          // number of fragments lumped [count]
  long long n_elements = 0;                     // their elements [count]
  double mass = 0;                              // their total mass [kg]
  double momentum[3] = {0, 0, 0};               // their total momentum [kg m/s]
  double kinetic_energy = 0;                    // their total kinetic energy [J]
};

// A symmetry plane of the mesh (from its node sets of kind "symmetry").
struct SymmetryPlane {
  std::string name;                             // node set name
  double point[3] = {0, 0, 0};                  // a point of the plane [m]
  double normal[3] = {0, 0, 0};                 // outward unit normal [1]
};

// Everything a fragments file holds about one output time.
// The material table, symmetry planes and lumped class as groups /materials,
// /symmetry_planes and /lumped of `g` (shared by fragments.h5 and debris.h5).
void write_material_table(const h5::Group& g, const MaterialTable& t);
MaterialTable read_material_table(const h5::Group& g);
void write_symmetry_planes(const h5::Group& g, const std::vector<SymmetryPlane>& planes);
std::vector<SymmetryPlane> read_symmetry_planes(const h5::Group& g);
void write_lumped(const h5::Group& g, const LumpedClass& l);
LumpedClass read_lumped(const h5::Group& g);

struct FragmentSet {
  double time = 0;                              // output time of the run [s]
  long long cycle = 0;                          // its solver cycle
  std::size_t snapshot = 0;                     // k of /snapshots/<k> in the run
  std::string connectivity = "face";            // "face" | "edge" | "node"
  std::string criterion = "status";             // broken when: "status" (converted) or "damage>=X"
  double initial_debris_mass = 0;               // initial mass of the selected debris elements [kg]
  double broken_element_mass = 0;               // selected elements counted broken by the damage threshold but not converted [kg]
  std::vector<std::string> selection;           // selected parts (names)
  Fragments fragments;
  Particles particles;                          // carried through (selected debris particles only)
  MaterialTable materials;
  std::vector<SymmetryPlane> symmetry_planes;
  LumpedClass lumped;
  std::vector<std::int64_t> element_fragment;   // per element of the run's mesh: fragment id, kNotDebris or kLumped [index]
};

// Writes the set into group `g`: attributes, /fragments, /particles,
// /materials, /symmetry_planes, /lumped, /element_fragment. Does not set the
// schema (write_fragments_file does, for the root).
void write_fragment_set(const h5::Group& g, const FragmentSet& s);
// Reads it back, checking shapes, units and index ranges (bad_input naming the
// file and dataset).
FragmentSet read_fragment_set(const h5::Group& g);

// The root: schema, then the set. Several output times in one file: the last
// is at the root and every one (the last included) also under /times/<i>
// (`%06d`), each fragment there with its `parent` (dataset /times/<i>/parent:
// the fragment of time i-1 holding most of its elements, -1 if none).
void write_fragments_schema(const h5::File& f);
void check_fragments_schema(const h5::File& f);
FragmentSet read_fragments(const h5::File& f);  // checks the schema, reads the root set

}  // namespace frag
