#pragma once
// Where the debris goes and how fast: polar-zone spray, velocity against
// mass, and the mass balance. Kernels: free functions, no I/O.
#include <span>
#include <vector>

#include "stats/distribution.h"

namespace frag::stats {

// Polar angle of each velocity from the +z axis (the cylinder's axis), in
// degrees, 0..180; a zero velocity gets 90 (it goes nowhere; counted at the waist).
std::vector<double> polar_angles_deg(std::span<const double> velocity3);
// Speed |v| of each velocity [m/s].
std::vector<double> speeds(std::span<const double> velocity3);

// Number and mass per polar zone [k w, (k+1) w) degrees, w = zone width.
struct Spray {
  std::vector<double> lo_deg;  // zone start [deg]
  std::vector<double> hi_deg;  // zone end [deg]
  std::vector<double> number;  // pieces in the zone [count]
  std::vector<double> mass;    // mass in the zone [kg]
};
// polar_deg and p in the same order; width must divide 180 (to 1e-9).
Spray spray_zones(std::span<const double> polar_deg, const Population& p, double width_deg = 10.0);

// Speed against mass: weighted mean and range of the speed per log-mass bin.
struct VelocityByMass {
  std::vector<double> mass_lo, mass_hi;  // bin edges [kg]
  std::vector<double> number;            // pieces [count]
  std::vector<double> mean_speed;        // weighted mean speed [m/s]
  std::vector<double> min_speed, max_speed;  // [m/s]
};
VelocityByMass velocity_by_mass(const Population& p, std::span<const double> speed, int bins_per_decade = 4);

// Recovered against initial mass.
struct MassBalance {
  double initial = 0;         // mass of the debris parts at the start [kg] (full cylinder)
  double fragments = 0;       // in fragments [kg]
  double particles = 0;       // in whole particles (or their sub-grid children) [kg]
  double lumped = 0;          // in fragments fragfind lumped into its small class [kg]
  double recovered = 0;       // fragments + particles + lumped [kg]
  double above_lower = 0;     // recovered in pieces of at least the lower mass [kg]
  double ratio = 0;           // recovered / initial [-] (0 when initial unknown)
  double ratio_above_lower = 0;  // above_lower / initial [-]
};
// Lumped fragments are lighter than fragfind's lump limit: they count in
// above_lower only when that limit is not above `lower` (then none is).
MassBalance mass_balance(double initial, const Population& fragments, const Population& particles, double lower,
                         double lumped = 0);

}  // namespace frag::stats
