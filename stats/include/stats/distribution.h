#pragma once
// Fragment-mass distributions: the pieces of one run as counted for a figure,
// the cumulative number above mass, top-N by rank, the sector-to-full-cylinder
// mirroring and the ensemble band. Kernels: free functions, no I/O.
//
// Conventions (docs/stats.md):
//   - N(>m) is the total weight of the pieces of mass strictly above m;
//   - the step curve lists each distinct mass m_i (decreasing) with
//     N(>=m_i), the number of pieces of mass m_i or more: the value N(>m)
//     takes just below m_i; the heaviest piece is at N = its weight.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "frag/units.h"

namespace frag::stats {

inline double to_grains(double kg) { return kg / units::grain; }
inline double from_grains(double grains) { return grains * units::grain; }

// The pieces of debris a figure counts, as a structure of arrays.
struct Population {
  std::vector<double> mass;    // mass of each piece [kg]
  std::vector<double> weight;  // pieces of the full cylinder it stands for [count] (1 for a full run)

  std::size_t size() const { return mass.size(); }
  void add(double m, double w) {
    mass.push_back(m);
    weight.push_back(w);
  }
  void append(const Population& o);
  double total_weight() const;
  double total_mass() const;  // sum of weight x mass [kg]
};

// Every piece with weight 1.
Population unit_population(std::span<const double> mass);

// The step curve of the cumulative number: distinct masses, decreasing.
struct Cumulative {
  std::vector<double> mass;   // distinct piece masses, decreasing [kg]
  std::vector<double> n_ge;   // N(>=m): weight of the pieces of at least this mass [count]
};
Cumulative cumulative(const Population& p);

// N(>m), strictly above m [count].
double count_above(const Population& p, double m);
// N(>=m) at each mass of `grid` [count] (any order of grid).
std::vector<double> count_at_least_on_grid(const Population& p, std::span<const double> grid);

// The top-N pieces by mass against rank (the paper's Fig. 9). A piece of
// weight w occupies w consecutive ranks: rank r (1-based) holds the piece
// whose cumulative weight range (C_{i-1}, C_i] contains r.
struct RankCurve {
  std::vector<double> rank;  // 1, 2, ..., up to n or the total weight [-]
  std::vector<double> mass;  // mass of the piece at that rank [kg]
};
RankCurve top_n(const Population& p, int n);

// ---- sector to full cylinder (physics.md, stats) ----
//
// A 3D sector of angle theta = 2 pi / k between two symmetry planes stands
// for the whole cylinder. Plane bits (same convention as fragments.h5's
// /fragments/symmetry_planes): bit 0 the plane at the start of the sector,
// bit 1 the plane at its end; other bits are ignored.
//   - touching no plane: a piece of mass m, counted k times;
//   - touching one plane: half of a piece of mass 2m (mirrored once across
//     that plane); the k sectors hold k halves, so it counts k/2 times;
//   - touching both planes: mirrored across each plane, and the images
//     across theirs, the piece closes into a ring through all k sectors:
//     one piece of mass k m. (For k = 4 this is also what mirroring once per
//     plane gives, 4m counted once; for k != 4 it is the only consistent
//     count, and the total mass k m is kept in every case.)
// A full 3D run (k = 1) must have no plane bits set. The total mass of the
// result is always k times the input's.
enum PlaneBits : std::uint8_t { plane_start = 1, plane_end = 2 };

struct MirrorSummary {
  double k = 1;                  // sectors in the full cylinder, 2 pi / theta [-]
  std::size_t interior = 0;      // pieces touching no plane
  std::size_t one_plane = 0;     // pieces touching one plane
  std::size_t two_planes = 0;    // pieces touching both planes (rings)
  std::string how() const;       // one sentence for the summary and the files
};

// k from the sector angle; bad_input unless 2 pi / theta is an integer (to 1e-6).
double sectors_in_cylinder(double sector_angle);
// Pieces of the sector -> pieces of the full cylinder. `planes` may be empty (no bits).
Population mirror_to_full(std::span<const double> mass, std::span<const std::uint8_t> planes,
                          double sector_angle, MirrorSummary* summary = nullptr);
// Pieces that cannot touch a plane in a way that joins them to their image
// (particles, sub-grid children): each counts k times.
Population replicate_to_full(std::span<const double> mass, double sector_angle);

// ---- ensembles ----

// n masses spaced evenly in log from lo to hi (both > 0, lo < hi, n >= 2).
std::vector<double> log_grid(double lo, double hi, int n);

// N(>=m) of several runs on a common grid: median (mean of the two middle
// values for an even count) and min-max band.
struct Band {
  std::vector<double> mass;    // grid [kg]
  std::vector<double> median;  // [count]
  std::vector<double> min;     // [count]
  std::vector<double> max;     // [count]
};
Band ensemble_band(std::span<const Population> runs, std::span<const double> grid);

}  // namespace frag::stats
