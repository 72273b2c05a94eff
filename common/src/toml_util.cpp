// TOML helpers shared by the materials library and the scenes (toml_util.h).
#include "toml_util.h"

#include <cstdint>
#include <sstream>

#include "frag/error.h"
#include "frag/units.h"

namespace frag {

namespace detail {

std::string toml_error_text(const toml::parse_error& e) {
  std::ostringstream s;
  s << "line " << e.source().begin.line << ", column " << e.source().begin.column << ": " << e.description();
  return s.str();
}

double toml_number(const toml::node& v, units::Dim d, const std::string& where, bool allow_units) {
  if (auto x = v.value_exact<double>()) return *x;
  if (auto i = v.value_exact<int64_t>()) return static_cast<double>(*i);
  if (allow_units) {
    if (auto s = v.value_exact<std::string>()) return units::parse_quantity(*s, d, where);
    throw input_error(where + ": expected a number (" + units::si_unit(d) + ") or a string with a unit, e.g. \"1 " +
                      units::si_unit(d) + "\"");
  }
  throw input_error(where + ": expected a number");
}

}  // namespace detail

}  // namespace frag
