#pragma once
// Units. Everything inside the code and the files is SI (m, kg, s, Pa, J, K).
// Scenes may write a quantity as a plain number (SI) or as a string with a
// unit, "38.1 mm", "7.98 km/s", "29.5 GPa", "10 us", checked against the
// quantity's dimension.
#include <string>

namespace frag::units {

inline constexpr double grain = 6.479891e-5;  // kg
inline constexpr double mm = 1e-3;            // m
inline constexpr double us = 1e-6;            // s
inline constexpr double km_per_s = 1e3;       // m/s
inline constexpr double GPa = 1e9;            // Pa
inline constexpr double MPa = 1e6;            // Pa
inline constexpr double pi = 3.14159265358979323846;

// Dimensions a scene key can have.
enum class Dim {
  none,            // dimensionless
  length,          // m
  area,            // m^2
  volume,          // m^3
  time,            // s
  mass,            // kg
  velocity,        // m/s
  density,         // kg/m^3
  pressure,        // Pa
  energy,          // J
  energy_density,  // J/m^3
  specific_energy, // J/kg
  specific_heat,   // J/(kg K)
  temperature,     // K
  rate,            // 1/s
  angle,           // rad (scene may write "45 deg")
  toughness,       // Pa m^1/2
  bytes,           // B (memory limits: "2 GB")
};

const char* si_unit(Dim d);   // "m", "kg/m^3", ...
const char* dim_name(Dim d);  // "length", ...

// Parses "38.1 mm" as a quantity of dimension d and returns its SI value.
// Throws frag::Error(bad_input) whose message says what was expected; `what`
// names the key for the message (e.g. "scene 'a.toml', key part[0].outer_radius").
double parse_quantity(const std::string& text, Dim d, const std::string& what);

}  // namespace frag::units
