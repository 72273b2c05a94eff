#pragma once
// The whole stats computation over several runs, and its outputs: CSV and
// HDF5 of every curve, PNG/SVG plots through gnuplot, a one-screen summary.
// docs/stats.md lists every file and column.
#include <optional>
#include <string>
#include <vector>

#include "frag/record.h"
#include "frag/scene.h"
#include "stats/distribution.h"
#include "stats/fits.h"
#include "stats/inputs.h"
#include "stats/spray.h"

namespace frag::stats {

// The [stats] section, resolved (SI).
struct StatsOptions {
  std::string reference_path;           // "" = none
  std::string reference_label = "reference";
  double lower_mass = units::grain;     // [kg]
  int top_n = 50;                       // [count]
  std::optional<double> element_mass;   // [kg]; absent: estimated from the input
  bool full_cylinder = true;
  int grid_points = 120;                // [count]
  double zone_width_deg = 10;           // [deg]
  int bins_per_decade = 4;              // [count]
  std::size_t fit_min_count = 10;       // [count]
  std::string fit_lower = "above_pile_up";  // above_pile_up | ks | lower_mass
  double pile_up_factor = 1.5;          // [-]
  int fit_bootstrap = 100;              // [count]
  // The fits' lower bound for a population whose element mass is m_e [kg]
  // (above_pile_up: max(lower_mass, pile_up_factor m_e); else lower_mass).
  double fit_lower_mass(double m_e) const;
  std::string mass_unit = "grain";      // grain | g | kg
  std::vector<std::string> plot_formats{"png", "svg"};
  double mass_scale() const;            // kg -> mass_unit
};
// Reads and checks the section; `scene_dir` resolves a relative reference path.
StatsOptions stats_options(const Section& s, const std::string& scene_dir);

// Reference data: CSV of mass and count (docs/stats.md). Header names the
// mass unit (mass_grain, mass_g or mass_kg) and the count column: `count`
// (pieces of that mass) or `n_ge` (cumulative: pieces of at least that mass).
// bad_input errors name the file, the line and the field.
Population read_reference_csv(const std::string& path);
// Reference data from a CSV (above) or from another run: a fragments.h5 or
// debris.h5 (an HDF5 file: H5Fis_hdf5), read with the scene embedded
// in that file and counted as its full cylinder when full_cylinder is on
// (a sector's pieces mirrored, with their weights); the population compared
// is the run's pieces after sub-grid (a debris file) or its fragments with
// whole particles (a fragments file). E.g. the same scene on a finer mesh.
Population read_reference(const std::string& path, bool full_cylinder);

// The populations a figure shows, in order: fragments alone, fragments with
// whole particles, after sub-grid (when the inputs are debris files).
inline constexpr int n_populations = 3;
const char* population_key(int k);    // "fragments", "with_particles", "subgrid"
const char* population_title(int k);  // "fragments", "fragments + particles", "after sub-grid"

struct PopulationResult {
  bool present = false;
  Cumulative curve;
  RankCurve top;
  double fit_lower = 0;       // the lower bound of mott and power_law (StatsOptions::fit_lower) [kg]
  MottFit mott;               // above fit_lower (fit_lower = ks: its own bound by KS)
  GoodnessOfFit mott_gof;     // its KS distance and p-value
  PowerLawFit power_law;      // above fit_lower (fit_lower = ks: power_law_csn's)
  GoodnessOfFit power_law_gof;
  PowerLawFit power_law_csn;  // m_lo by KS
  PileUp pileup;
  Spray spray;
  VelocityByMass velocity;
  KsResult ks;                // to the reference (when given)
  TopRatio top_ratio;         // to the reference
};

struct RunResult {
  std::string path;
  RunPieces pieces;
  Population population[n_populations];  // the pieces each figure counts (empty when absent)
  PopulationResult pop[n_populations];
  MassBalance balance;
  double element_mass = 0;  // m_e used [kg]
};

struct Analysis {
  std::vector<RunResult> runs;
  bool ensemble = false;                 // more than one run
  Band band[n_populations];              // ensemble median and band (when ensemble)
  bool band_present[n_populations] = {};
  bool has_reference = false;
  Population reference;
  Cumulative reference_curve;
  RankCurve reference_top;
  MottFit reference_mott;
  std::vector<std::string> notes;        // assumptions and warnings for the summary
};

Analysis analyse(std::vector<RunPieces> runs, const StatsOptions& o, const Population* reference);

// Names of every file write_outputs makes in the folder (for the up-front check).
std::vector<std::string> output_names(const Analysis& a, const StatsOptions& o);
// Writes the folder `dir` as a whole (frag::FolderOutput): every file into a
// temporary folder beside it, which replaces `dir` only when everything,
// the plots included, is written; refuses a folder holding these files
// without force, and carries over whatever else it holds.
void write_outputs(const std::string& dir, const Analysis& a, const StatsOptions& o, const RunRecord& rec,
                   bool force, const std::vector<std::string>& inputs);
// The one-screen summary (also written as summary.txt).
std::string summary_text(const Analysis& a, const StatsOptions& o);

// Runs gnuplot (GNUPLOT environment variable, else "gnuplot" on the PATH) on
// `script` with the working folder `dir`; output_error with gnuplot's
// messages when it cannot start or exits non-zero.
void run_gnuplot(const std::string& dir, const std::string& script_path);

}  // namespace frag::stats
