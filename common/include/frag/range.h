#pragma once
// The values a number accepts: finite, and within [min, max] (an open end
// excludes its bound). Declared once where a value comes in: each scene key's
// KeySpec (frag/scene.h), each command-line option (frag/cli.h), each
// dataset a reader checks (frag/h5.h Expect). The check names the value and
// the allowed range.
#include <limits>
#include <string>

namespace frag {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  bool checked = true;       // false: no check at all
  bool nan_allowed = false;  // NaN passes (it marks "none" in some datasets); infinities do not
  bool inf_allowed = false;  // +inf passes (e.g. d_max / delta_c of a face with no cohesive zone)

  bool allows(double v) const;
  // "finite", "> 0", ">= 0 and <= 1", "> 0 and <= 100"; for integers the bounds as integers.
  std::string text() const;
  // Throws a bad_input Error "<where>: <value> is not finite / outside <range>" unless allowed.
  void check(double v, const std::string& where) const;

  Range or_nan() const { Range r = *this; r.nan_allowed = true; return r; }
  Range or_inf() const { Range r = *this; r.inf_allowed = true; return r; }
  static Range finite() { return {}; }
  static Range any() { Range r; r.checked = false; return r; }
  static Range at_least(double a, double b = std::numeric_limits<double>::infinity()) { return {a, b, false, false}; }
  static Range above(double a, double b = std::numeric_limits<double>::infinity()) { return {a, b, true, false}; }
  static Range positive(double b = std::numeric_limits<double>::infinity()) { return above(0, b); }
  static Range non_negative(double b = std::numeric_limits<double>::infinity()) { return at_least(0, b); }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }  // [a, b)
  static Range magnitude(double b) { return {-b, b, false, false}; }         // |v| <= b
};

// Formats a number for messages (17 significant digits, trailing zeros dropped).
std::string range_number(double v);

}  // namespace frag
