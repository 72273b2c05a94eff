#pragma once
// Internal: each scene section's key declarations live in their own file,
// scene_spec_<section>.cpp, owned by the stage that reads the section.
#include "frag/scene.h"

namespace frag::detail {
using units::Dim;
SectionSpec spec_scene();
SectionSpec spec_part();
SectionSpec spec_explosive();
SectionSpec spec_mesh();
SectionSpec spec_domain();
SectionSpec spec_boundary();
SectionSpec spec_probe();
SectionSpec spec_solver();
SectionSpec spec_fracture();
SectionSpec spec_fragfind();
SectionSpec spec_subgrid();
SectionSpec spec_stats();
}  // namespace frag::detail
