#pragma once
// The fragfind program as a function (main.cpp parses the command line into
// Options and calls run_fragfind), so the tests can drive it whole.
#include <optional>
#include <string>
#include <vector>

#include "frag/record.h"
#include "fragfind/exodus.h"

namespace frag::fragfind {

// Everything the command line can say; empty / unset = the scene's value, else the default.
struct Options {
  std::string input;                       // run.h5
  std::string output;                      // fragments.h5
  std::string scene;                       // scene file; empty: the one recorded in the run (if any)
  std::vector<std::string> times;          // output times ("20 us", "2e-5"); empty: the last snapshot
  std::string connectivity;                // face | edge | node
  std::optional<double> damage_threshold;  // [-]
  std::optional<double> crack_open;        // [-]
  std::string lump_below;                  // mass ("1 grain", "0.5e-4"); empty: the scene's
  std::string obb;                         // none | all | above:N
  std::vector<std::string> parts, materials;  // debris selection
  std::string csv;                         // CSV export of the fragment table; empty: none
  bool no_hulls = false;                   // skip the convex hulls
  bool force = false;                      // overwrite the output
  // Exodus II input (`input` named .exo, .e, .ex2 or .exoII): the variables read.
  ExodusNames exodus;
  std::vector<long long> steps;            // Exodus time steps, 1-based (instead of times); empty: as `times`
  // Export instead of finding fragments: the snapshot (one --time, default the
  // last) of the run written to this Exodus II file; `output` unused.
  std::string export_exodus;
};

// Runs fragfind: reads the run, finds the fragments at each time, writes the
// output (atomically; nothing is written on error), its XDMF file beside it
// (<output minus .h5>.xdmf, and <...>_particles.xdmf) and the CSV if asked;
// prints the summary on stdout. Returns the exit code (0); errors are thrown
// as frag::Error. `rec` comes filled with program, command line and threads.
// With an Exodus II input, the same from the file's blocks and variables
// (exodus.h); with export_exodus, writes that file instead (no fragments).
int run_fragfind(const Options& o, RunRecord rec);

}  // namespace frag::fragfind
