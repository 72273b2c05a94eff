// Keys of the scene's [fracture] section (owned by the solver's fracture part).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_fracture() {
  return {"fracture", "Damage, Weibull variability of the fracture strain, element-to-particle conversion.", false,
          {
              {"enabled", KeyKind::boolean, Dim::none, "false", "accumulate Johnson-Cook damage and convert failed elements"},
              {"weibull", KeyKind::boolean, Dim::none, "true", "multiply each element's fracture strain by a Weibull factor"},
              {"weibull_shape", KeyKind::number, Dim::none, "4.0", "Weibull shape k"},
              {"weibull_scale", KeyKind::number, Dim::none, "0.5", "Weibull scale lambda"},
              {"weibull_cutoff", KeyKind::number, Dim::none, "0.55", "Weibull location (cut-off) f0; mean = f0 + lambda Gamma(1 + 1/k)"},
          }};
}
}  // namespace frag::detail
