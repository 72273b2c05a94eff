// Units and quantity parsing: see frag/units.h.
#include "frag/units.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <vector>

#include "frag/error.h"

namespace frag::units {

const char* si_unit(Dim d) {
  switch (d) {
    case Dim::none: return "1";
    case Dim::length: return "m";
    case Dim::area: return "m^2";
    case Dim::volume: return "m^3";
    case Dim::time: return "s";
    case Dim::mass: return "kg";
    case Dim::velocity: return "m/s";
    case Dim::density: return "kg/m^3";
    case Dim::pressure: return "Pa";
    case Dim::energy: return "J";
    case Dim::energy_density: return "J/m^3";
    case Dim::specific_energy: return "J/kg";
    case Dim::specific_heat: return "J/(kg K)";
    case Dim::temperature: return "K";
    case Dim::rate: return "1/s";
    case Dim::angle: return "rad";
    case Dim::toughness: return "Pa m^1/2";
    case Dim::bytes: return "B";
  }
  return "?";
}

const char* dim_name(Dim d) {
  switch (d) {
    case Dim::none: return "dimensionless";
    case Dim::length: return "length";
    case Dim::area: return "area";
    case Dim::volume: return "volume";
    case Dim::time: return "time";
    case Dim::mass: return "mass";
    case Dim::velocity: return "velocity";
    case Dim::density: return "density";
    case Dim::pressure: return "pressure";
    case Dim::energy: return "energy";
    case Dim::energy_density: return "energy density";
    case Dim::specific_energy: return "specific energy";
    case Dim::specific_heat: return "specific heat";
    case Dim::temperature: return "temperature";
    case Dim::rate: return "rate";
    case Dim::angle: return "angle";
    case Dim::toughness: return "fracture toughness";
    case Dim::bytes: return "memory";
  }
  return "?";
}

namespace {
struct UnitDef {
  Dim dim;
  double factor;
};
const std::map<std::string, UnitDef>& table() {
  static const std::map<std::string, UnitDef> t = {
      {"1", {Dim::none, 1}}, {"", {Dim::none, 1}}, {"%", {Dim::none, 0.01}},
      {"m", {Dim::length, 1}}, {"cm", {Dim::length, 1e-2}}, {"mm", {Dim::length, 1e-3}},
      {"um", {Dim::length, 1e-6}}, {"in", {Dim::length, 0.0254}}, {"km", {Dim::length, 1e3}},
      {"m^2", {Dim::area, 1}}, {"mm^2", {Dim::area, 1e-6}}, {"cm^2", {Dim::area, 1e-4}},
      {"m^3", {Dim::volume, 1}}, {"mm^3", {Dim::volume, 1e-9}}, {"cm^3", {Dim::volume, 1e-6}},
      {"s", {Dim::time, 1}}, {"ms", {Dim::time, 1e-3}}, {"us", {Dim::time, 1e-6}}, {"ns", {Dim::time, 1e-9}},
      {"kg", {Dim::mass, 1}}, {"g", {Dim::mass, 1e-3}}, {"grain", {Dim::mass, grain}}, {"gr", {Dim::mass, grain}},
      {"m/s", {Dim::velocity, 1}}, {"km/s", {Dim::velocity, 1e3}}, {"mm/us", {Dim::velocity, 1e3}},
      {"cm/us", {Dim::velocity, 1e4}},
      {"kg/m^3", {Dim::density, 1}}, {"g/cm^3", {Dim::density, 1e3}}, {"g/cc", {Dim::density, 1e3}},
      {"Pa", {Dim::pressure, 1}}, {"kPa", {Dim::pressure, 1e3}}, {"MPa", {Dim::pressure, 1e6}},
      {"GPa", {Dim::pressure, 1e9}}, {"Mbar", {Dim::pressure, 1e11}}, {"kbar", {Dim::pressure, 1e8}},
      {"bar", {Dim::pressure, 1e5}},
      {"J", {Dim::energy, 1}}, {"kJ", {Dim::energy, 1e3}}, {"MJ", {Dim::energy, 1e6}},
      {"J/m^3", {Dim::energy_density, 1}}, {"GJ/m^3", {Dim::energy_density, 1e9}},
      {"MJ/m^3", {Dim::energy_density, 1e6}}, {"kJ/cm^3", {Dim::energy_density, 1e9}},
      {"J/kg", {Dim::specific_energy, 1}}, {"kJ/kg", {Dim::specific_energy, 1e3}},
      {"MJ/kg", {Dim::specific_energy, 1e6}},
      {"J/(kg K)", {Dim::specific_heat, 1}}, {"J/kg/K", {Dim::specific_heat, 1}},
      {"K", {Dim::temperature, 1}},
      {"1/s", {Dim::rate, 1}}, {"/s", {Dim::rate, 1}},
      {"rad", {Dim::angle, 1}}, {"deg", {Dim::angle, pi / 180}},
      {"Pa m^1/2", {Dim::toughness, 1}}, {"MPa m^1/2", {Dim::toughness, 1e6}},
      {"MPa sqrt(m)", {Dim::toughness, 1e6}},
      {"B", {Dim::bytes, 1}}, {"kB", {Dim::bytes, 1e3}}, {"MB", {Dim::bytes, 1e6}}, {"GB", {Dim::bytes, 1e9}},
  };
  return t;
}
}  // namespace

double parse_quantity(const std::string& text, Dim d, const std::string& what) {
  const char* s = text.c_str();
  char* end = nullptr;
  double v = std::strtod(s, &end);
  if (end == s)
    throw input_error(what + ": '" + text + "' is not a number with a unit (expected a " + dim_name(d) +
                      ", e.g. \"1.5 " + si_unit(d) + "\")");
  std::string unit(end);
  auto a = unit.find_first_not_of(' ');
  unit = a == std::string::npos ? "" : unit.substr(a);
  auto b = unit.find_last_not_of(' ');
  if (b != std::string::npos) unit = unit.substr(0, b + 1);
  auto it = table().find(unit);
  if (it == table().end())
    throw input_error(what + ": unknown unit '" + unit + "' in '" + text + "' (expected a " + dim_name(d) +
                      " in " + si_unit(d) + " or a multiple of it)");
  if (it->second.dim != d)
    throw input_error(what + ": '" + text + "' is a " + dim_name(it->second.dim) + ", expected a " +
                      dim_name(d) + " (" + si_unit(d) + ")");
  if (!std::isfinite(v)) throw input_error(what + ": '" + text + "' is not finite");
  return v * it->second.factor;
}

}  // namespace frag::units
