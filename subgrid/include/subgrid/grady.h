#pragma once
// Grady's characteristic fragment size, equation (7) of the paper
// (Algoso, Richardson & Woods 2013, section 2.3), and the stretching rate it is
// evaluated at. Pure functions, no I/O.
#include <span>
#include <string>

namespace frag::subgrid {

// Which scalar of the strain-rate tensor D (rate of deformation, 1/s, stored
// xx, yy, zz, xy, yz, zx with tensor shear components D_xy, not engineering
// shear 2 D_xy) is the stretching rate of (7).
enum class RateMeasure {
  max_principal,  // largest eigenvalue of D (Eigen's SelfAdjointEigenSolver): the
                  // fastest stretching direction; negative when D compresses in
                  // every direction. The default (paper: "principal stretching rates").
  volumetric,     // tr D = D_xx + D_yy + D_zz: the rate of volume growth (dilatation).
  deviator_norm,  // |D'| = sqrt(D':D'), the Frobenius norm of the deviator
                  // D' = D - (tr D / 3) I: the rate of shape change (never negative).
  equivalent,     // sqrt(2/3 D':D'), the von Mises equivalent strain rate (equals the
                  // axial rate of an incompressible uniaxial stretch).
};

// "max_principal", "volumetric", "deviator_norm", "equivalent".
const char* rate_measure_name(RateMeasure m);
// Inverse of rate_measure_name; throws frag::Error(usage) naming `what` and the choices.
RateMeasure parse_rate_measure(const std::string& name, const std::string& what);

// The stretching rate [1/s] of one symmetric tensor d[6] = xx, yy, zz, xy, yz, zx [1/s].
// Non-finite input gives a non-finite result (the caller counts it).
double stretching_rate(std::span<const double, 6> d, RateMeasure m);

// Parameters of (7) that do not depend on the particle.
struct GradyParams {
  double fracture_toughness = 100e6;        // K_f [Pa m^1/2] (an assumption: the paper gives none)
  double alpha = 3.4641016151377544;        // constant of (7): sqrt(12) as in the paper [-]
  double shape_factor = 1.0;                // k in m0 = k rho x0^3 [-]
};

// Grady size (7): x0 = (alpha K_f / (rho c rate))^(2/3) [m].
// rho [kg/m^3], c [m/s], rate [1/s]. Returns NaN unless rho, c, rate are positive and
// finite (x0 would be infinite or meaningless).
double grady_size(const GradyParams& p, double rho, double c, double rate);

// Mean (and, by the bounds of the truncated power law, median) mass
// m0 = k rho x0^3 [kg] for a Grady size x0 [m].
double grady_mass(const GradyParams& p, double rho, double x0);

}  // namespace frag::subgrid
