#include "subgrid/grady.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "frag/error.h"

namespace frag::subgrid {

const char* rate_measure_name(RateMeasure m) {
  switch (m) {
    case RateMeasure::max_principal: return "max_principal";
    case RateMeasure::volumetric: return "volumetric";
    case RateMeasure::deviator_norm: return "deviator_norm";
    case RateMeasure::equivalent: return "equivalent";
  }
  return "?";
}

RateMeasure parse_rate_measure(const std::string& name, const std::string& what) {
  for (RateMeasure m : {RateMeasure::max_principal, RateMeasure::volumetric, RateMeasure::deviator_norm,
                        RateMeasure::equivalent})
    if (name == rate_measure_name(m)) return m;
  throw usage_error(what + ": unknown stretching rate '" + name +
                    "' (expected max_principal, volumetric, deviator_norm or equivalent)");
}

double stretching_rate(std::span<const double, 6> d, RateMeasure m) {
  const double xx = d[0], yy = d[1], zz = d[2], xy = d[3], yz = d[4], zx = d[5];
  for (double v : d)
    if (!std::isfinite(v)) return std::numeric_limits<double>::quiet_NaN();
  switch (m) {
    case RateMeasure::max_principal: {
      Eigen::Matrix3d a;
      a << xx, xy, zx, xy, yy, yz, zx, yz, zz;
      // computeDirect: closed-form eigenvalues of a 3x3 symmetric matrix (fast,
      // accurate to a few ulp of the largest entry), ascending order.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(a, Eigen::EigenvaluesOnly);
      return es.eigenvalues()(2);
    }
    case RateMeasure::volumetric: return xx + yy + zz;
    case RateMeasure::deviator_norm:
    case RateMeasure::equivalent: {
      const double t = (xx + yy + zz) / 3.0;
      const double a = xx - t, b = yy - t, c = zz - t;
      const double dd = a * a + b * b + c * c + 2.0 * (xy * xy + yz * yz + zx * zx);  // D':D'
      return m == RateMeasure::deviator_norm ? std::sqrt(dd) : std::sqrt(2.0 / 3.0 * dd);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double grady_size(const GradyParams& p, double rho, double c, double rate) {
  const double den = rho * c * rate;
  if (!(rho > 0) || !(c > 0) || !(rate > 0) || !std::isfinite(den) || !(den > 0))
    return std::numeric_limits<double>::quiet_NaN();
  return std::cbrt(std::pow(p.alpha * p.fracture_toughness / den, 2.0));
}

double grady_mass(const GradyParams& p, double rho, double x0) { return p.shape_factor * rho * x0 * x0 * x0; }

}  // namespace frag::subgrid
