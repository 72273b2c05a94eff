#pragma once
// The reference data of tests/solver_materials/data/reference.toml and the
// materials built from it (independent of the materials library).
#include <string>

#include <toml++/toml.h>

#include "frag/materials.h"

namespace ref {

const toml::table& data();                  // the whole file, parsed once
double num(const toml::node_view<const toml::node> v, const std::string& what);  // a number or a test failure
double tol(const std::string& key);         // [tolerances] key
frag::Material armco_iron();                // [armco_iron], modified damage set
frag::Material composition_b();             // [composition_b]
frag::Material ideal_gas();                 // [ideal_gas]

}  // namespace ref
