#pragma once
// The runs stats reads: fragments.h5 (fragfind) or debris.h5 (subgrid),
// through the readers that own those schemas (frag/fragments_file.h,
// frag/debris_file.h), turned into the populations the figures count.
#include <cstdint>
#include <string>
#include <vector>

#include "frag/scene.h"
#include "stats/distribution.h"

namespace frag::stats {

// One run, as the full cylinder (or as modelled, when full_cylinder is off).
// Every population carries velocities (3 per piece).
struct RunPieces {
  std::string path;                // input file
  std::string schema;              // "frag.fragments" or "frag.debris"
  double time = 0;                 // output time of the run [s] (fragments files; 0 for debris)
  Population fragments;            // Lagrangian fragments (mirrored)
  std::vector<std::uint32_t> fragment_planes;    // per fragment: symmetry-plane bits as in the file [flag]
  std::vector<double> fragment_presented_area;   // per fragment: hull area / 4 of the modelled piece [m^2] (NaN unknown)
  Population particles;            // SPH particles as whole pieces (debris: split ones put back together)
  Population subgrid;              // after sub-grid: fragments, whole particles and children (debris only)
  bool has_subgrid = false;        // the input is a debris file
  double initial_mass = 0;         // mass of the selected debris parts at the start, full cylinder [kg]; 0 unknown
  double lumped_mass = 0;          // fragments lumped below lump_limit by fragfind (not in the populations) [kg]
  double lump_limit = 0;           // [kg]; 0 = no lumping
  double element_mass = 0;         // estimate of the element mass m_e [kg] (see [stats] element_mass)
  std::string element_mass_source; // how it was estimated
  MirrorSummary mirror;            // how the full-cylinder figures were made
  std::string domain_note;         // e.g. plane strain: masses per metre
  std::string subgrid_note;        // debris: the sub-grid parameters the result depends on (K_f above all)
  // The fragments with the whole particles (the figures' "fragments + particles").
  Population with_particles() const {
    Population p = fragments;
    p.append(particles);
    return p;
  }
};

// Reads one input (schema decides which reader), the scene giving the domain.
// `made_from`: for a debris file, the fragments file it was made from when
// known (its initial mass is used when the debris file records none).
// bad_input errors name the file and what was expected.
RunPieces load_run(const std::string& path, const Scene& scene, bool full_cylinder,
                   const std::string& made_from = "");

// Inputs that are one run each: a fragments file that a debris file among the
// inputs was made from (its /provenance/inputs records the fragments file's
// SHA-256) is dropped, since the debris file holds its fragments and
// particles too. `notes` gets one line per input dropped.
struct RunInput {
  std::string path;       // the file read for the run
  std::string made_from;  // debris: the fragments input it was made from ("" if not among the inputs)
};
std::vector<RunInput> distinct_runs(const std::vector<std::string>& inputs, std::vector<std::string>* notes);

// Symmetry planes of a file -> mirroring geometry: planes with a normal
// perpendicular to z are sector sides, normal to the axis axial; any other
// orientation is a bad_input error naming the plane.
struct PlaneInfo {
  std::string name;
  double normal[3];
};
MirrorGeometry mirror_geometry(const std::vector<PlaneInfo>& planes, const Scene& scene, const std::string& file);

}  // namespace frag::stats
