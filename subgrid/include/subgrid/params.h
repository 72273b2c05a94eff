#pragma once
// subgrid's parameters from the scene's [subgrid] section with command-line
// overrides. The keys, units, defaults and help are declared once, in
// common/src/scene_spec_subgrid.cpp; the command line offers each key as
// --<key> (underscores as dashes), the value written as in the scene
// ("80 MPa m^1/2", "7.9 g/cm^3" where a unit applies, or a plain SI number).
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "frag/scene.h"
#include "subgrid/subgrid.h"

namespace frag::subgrid {

// "--fracture-toughness" for "fracture_toughness".
std::string cli_flag(const std::string& key);

// Resolves every [subgrid] key: the override (key -> text) when given, else the
// scene's value (or its default; optional keys may stay absent). The seed falls
// back to `scene_seed`. `resolved` receives "key = value" pairs for the run
// record, in declaration order. Bad values: usage error naming the option.
Params resolve_params(const Section& section, long long scene_seed,
                      const std::map<std::string, std::string>& overrides,
                      std::vector<std::pair<std::string, std::string>>* resolved = nullptr);

}  // namespace frag::subgrid
