// Keys of the scene's [stats] section (owned by stats; docs/stats.md says
// what each output is).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_stats() {
  return {"stats", "Cumulative distributions, fits, reference data, spray and plots (stats; docs/stats.md).", false,
          {
              {"reference_data", KeyKind::string, Dim::none, "\"\"",
               "CSV of measured fragment masses to overlay and compare with (format in docs/stats.md), or "
               "another run's fragments.h5 or debris.h5 (e.g. the same scene on a finer mesh; its full "
               "cylinder by its own embedded scene); a relative path is taken from the scene file's folder (the current folder for an embedded scene); "
               "empty = none",
               false, {}},
              {"reference_label", KeyKind::string, Dim::none, "\"reference\"",
               "name of the reference data in legends and the summary (e.g. \"Test 2\")", false, {}},
              {"lower_mass", KeyKind::number, Dim::mass, "\"1 grain\"",
               "kg; lower truncation of the Mott and power-law fits, of the KS distance and of the recovered "
               "mass above it (1 grain = 6.479891e-5 kg, the experiments' recovery limit)",
               false, {}, Range::positive(1.0e6)},
              {"top_n", KeyKind::integer, Dim::none, "50",
               "count; fragments by mass against rank (the paper's Fig. 9) and the top-N mass ratio to the "
               "reference",
               false, {}, Range::closed(1, 1.0e9)},
              {"element_mass", KeyKind::number, Dim::mass, "",
               "kg; element mass marked on the plots and used for the pile-up; absent: the median mass of the "
               "input's particles (converted elements), else of mass per element of its fragments",
               true, {}, Range::positive(1.0e6)},
              {"full_cylinder", KeyKind::boolean, Dim::none, "true",
               "turn a sector run into full-cylinder figures (mirroring at the symmetry planes, docs/physics.md); "
               "false: count the modelled pieces as they are",
               false, {}},
              {"grid_points", KeyKind::integer, Dim::none, "120",
               "count; points of the common logarithmic mass grid of the ensemble median and band", false, {}, Range::closed(2, 1.0e6)},
              {"polar_zone_width", KeyKind::number, Dim::angle, "\"10 deg\"",
               "rad; width of the polar-angle zones of the spray (angle of the velocity from +z); must divide "
               "180 deg",
               false, {}, Range::positive(units::pi)},
              {"velocity_bins_per_decade", KeyKind::integer, Dim::none, "4",
               "count; logarithmic mass bins per decade of the speed-against-mass table", false, {}, Range::closed(1, 1000)},
              {"fit_min_count", KeyKind::integer, Dim::none, "10",
               "count; fewest pieces above the lower bound chosen by KS for the power-law fit and the pile-up",
               false, {}, Range::closed(1, 1.0e9)},
              {"fit_lower", KeyKind::string, Dim::none, "\"above_pile_up\"",
               "lower bound of the Mott and power-law fits of the summary and plots: above_pile_up (the larger of "
               "lower_mass and pile_up_factor times the element mass: the pile of element-sized pieces left out), "
               "ks (each fit's bound chosen by the smallest KS distance above lower_mass, Clauset, Shalizi and "
               "Newman 2009) or lower_mass",
               false, {"above_pile_up", "ks", "lower_mass"}},
              {"pile_up_factor", KeyKind::number, Dim::none, "1.5",
               "with fit_lower = above_pile_up: pieces up to this many element masses are left out of the fits", false,
               {}, Range::closed(1, 1e3)},
              {"fit_bootstrap", KeyKind::integer, Dim::none, "100",
               "count; synthetic samples of the parametric bootstrap that gives each fit's KS p-value (0, or more "
               "than 20,000 pieces: the asymptotic Kolmogorov p-value, which overstates p for a fitted law)",
               false, {}, Range::closed(0, 100000)},
              {"mass_unit", KeyKind::string, Dim::none, "\"grain\"", "unit of the mass axes of the plots and CSV files",
               false, {"grain", "g", "kg"}},
              {"plot_formats", KeyKind::string_list, Dim::none, "[\"png\", \"svg\"]",
               "plot files to write (any of \"png\", \"svg\"); [] = no plots (gnuplot is then not needed)", false,
               {}},
          }};
}
}  // namespace frag::detail
