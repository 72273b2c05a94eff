// Value ranges: see frag/range.h.
#include "frag/range.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "frag/error.h"

namespace frag {

std::string range_number(double v) {
  std::ostringstream s;
  s.precision(std::fabs(v) >= 1e15 && std::fabs(v) < 1e19 && v == std::floor(v) ? 19 : 10);
  s << v;
  return s.str();
}

bool Range::allows(double v) const {
  if (!checked) return true;
  if (nan_allowed && std::isnan(v)) return true;
  if (inf_allowed && v == std::numeric_limits<double>::infinity()) return true;
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::text() const {
  if (!checked) return "any";
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  std::string t;
  if (lo) t += std::string(min_open ? "> " : ">= ") + range_number(min);
  if (hi) t += std::string(lo ? " and " : "") + (max_open ? "< " : "<= ") + range_number(max);
  if (!lo && !hi) t = "finite";
  if (nan_allowed) t += ", or NaN";
  if (inf_allowed) t += ", or +inf";
  return t;
}

void Range::check(double v, const std::string& where) const {
  if (allows(v)) return;
  if (!std::isfinite(v))
    throw input_error(where + ": " + range_number(v) + " is not a finite number (allowed: " + text() + ")");
  throw input_error(where + ": " + range_number(v) + " is out of range (allowed: " + text() + ")");
}

}  // namespace frag
