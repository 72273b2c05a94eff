#pragma once
// The mass-aspect correlation of the Lagrangian fragments (paper section 2.3:
// "the aspect ratio of the Lagrangian solid element fragments correlates nicely
// with the mass"), as a straight line in log space. Pure functions.
#include <cstddef>
#include <span>

namespace frag::subgrid {

// ln(aspect) = c0 + c1 ln(m / 1 kg), ordinary least squares in log space.
struct LogLogFit {
  double c0 = 0;        // intercept [-]
  double c1 = 0;        // slope d ln(aspect) / d ln(m) [-]
  std::size_t n = 0;    // points used [count]; 0: no fit
  // exp(c0 + c1 ln m), not below 1 (an aspect ratio, longest over shortest);
  // NaN when there is no fit or m is not positive.
  double evaluate(double m) const;
};

// Fits over the pairs with x > 0, y >= 1 and both finite. Needs two distinct x;
// with one distinct x the line is flat (c1 = 0, c0 = mean ln y); with none, n = 0.
LogLogFit fit_log_log(std::span<const double> x, std::span<const double> y);

}  // namespace frag::subgrid
