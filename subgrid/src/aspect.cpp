#include "subgrid/aspect.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frag::subgrid {

double LogLogFit::evaluate(double m) const {
  if (n == 0 || !(m > 0)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(1.0, std::exp(c0 + c1 * std::log(m)));
}

LogLogFit fit_log_log(std::span<const double> x, std::span<const double> y) {
  LogLogFit f;
  const std::size_t n = std::min(x.size(), y.size());
  // Two passes (means, then centred sums) for accuracy.
  double sx = 0, sy = 0;
  std::size_t k = 0;
  auto ok = [&](std::size_t i) { return std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] > 0 && y[i] >= 1; };
  for (std::size_t i = 0; i < n; ++i)
    if (ok(i)) sx += std::log(x[i]), sy += std::log(y[i]), ++k;
  if (k == 0) return f;
  const double mx = sx / k, my = sy / k;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (ok(i)) {
      const double dx = std::log(x[i]) - mx, dy = std::log(y[i]) - my;
      sxx += dx * dx, sxy += dx * dy;
    }
  f.n = k;
  f.c1 = sxx > 0 ? sxy / sxx : 0.0;
  f.c0 = my - f.c1 * mx;
  return f;
}

}  // namespace frag::subgrid
