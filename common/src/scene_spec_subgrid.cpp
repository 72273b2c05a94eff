// Keys of the scene's [subgrid] section (owned by subgrid).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_subgrid() {
  return {"subgrid", "Grady power-law subdivision of the SPH particles (paper section 2.3).", false,
          {
              {"fracture_toughness", KeyKind::number, Dim::toughness, "\"100 MPa m^1/2\"",
               "K_f of (7); an assumption (the paper gives none), reported with every result"},
              {"alpha", KeyKind::number, Dim::none, "3.4641016151377544", "constant of (7); sqrt(12) as in the paper"},
          }};
}
}  // namespace frag::detail
