// Keys of the scene's [stats] section (owned by stats).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_stats() {
  return {"stats", "Cumulative distributions, fits, reference data, plots.", false,
          {
              {"reference_data", KeyKind::string, Dim::none, "\"\"", "CSV of experimental fragment masses to overlay (empty = none)"},
              {"lower_mass", KeyKind::number, Dim::mass, "6.479891e-5", "lower truncation of the fits (1 grain, the experiments' recovery limit)"},
          }};
}
}  // namespace frag::detail
