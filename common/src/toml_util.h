#pragma once
// Internal helpers for reading TOML values with units (toml++).
#include <string>
#include <toml++/toml.h>

#include "frag/materials.h"
#include "frag/units.h"

namespace frag::detail {
// A number: a TOML integer or float (SI), or when allow_units a string "value unit".
double toml_number(const toml::node& v, units::Dim d, const std::string& where, bool allow_units = true);
std::string toml_error_text(const toml::parse_error& e);
void apply_material_overrides(MaterialLibrary& lib, const std::string& name, const toml::table& t,
                              const std::string& where);
}  // namespace frag::detail
