// Keys of the scene's [fragfind] section (owned by fragfind). The command line
// overrides each of them (fragfind --help).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_fragfind() {
  return {"fragfind", "Fragments as connected components of the remaining elements.", false,
          {
              {"connectivity", KeyKind::string, Dim::none, "\"face\"", "elements in one fragment share a face, an edge or a node",
               false, {"face", "edge", "node"}},
              {"damage_threshold", KeyKind::number, Dim::none, "1.0",
               "an element with damage at or above this counts as broken (below 1: the snapshot must hold the damage field)", Range::closed(0.0, 1.0)},
              {"crack_open", KeyKind::number, Dim::none, "1.0",
               "faces mode: a broken face holds its two elements in one fragment until every node pair of it has "
               "opened to d_max / delta_c >= this (1: the cohesive traction is zero; above 1 means nothing, since a pair past "
               "delta_c carries no traction, and the solver stops updating the ratio of a spent pair)",
               Range::positive(1.0)},
              {"lump_below", KeyKind::number, Dim::mass, "0",
               "fragments lighter than this are lumped into one class, reported apart (0: none)", Range::non_negative(1.0e6)},
              {"obb", KeyKind::string, Dim::none, "\"none\"",
               "CGAL optimal oriented box: \"none\", \"all\" or \"above:N\" (fragments of at least N elements)"},
              {"parts", KeyKind::string_list, Dim::none, "", "debris selection by part name (default: the parts flagged debris)",
               true},
              {"materials", KeyKind::string_list, Dim::none, "", "debris selection by material name", true},
          }};
}
}  // namespace frag::detail
