// Keys of the scene's [fragfind] section (owned by fragfind).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_fragfind() {
  return {"fragfind", "Fragments as connected components of the remaining elements.", false,
          {
              {"connectivity", KeyKind::string, Dim::none, "\"face\"", "elements in one fragment share a face, an edge or a node",
               false, {"face", "edge", "node"}},
              {"damage_threshold", KeyKind::number, Dim::none, "1.0", "an element with damage at or above this counts as broken"},
          }};
}
}  // namespace frag::detail
