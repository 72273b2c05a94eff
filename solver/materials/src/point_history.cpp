// Per-point material history: see solver/point_history.h.
#include "solver/point_history.h"

#include <limits>

namespace frag::mat {

void PointHistory::resize(std::size_t n, double room_temperature) {
  eps_p.assign(n, 0.0);
  eps_p_rate.assign(n, 0.0);
  temperature.assign(n, room_temperature);
  damage.assign(n, 0.0);
  fracture_factor.assign(n, 1.0);
  burn_fraction.assign(n, 0.0);
  lighting_time.assign(n, std::numeric_limits<double>::infinity());
}

HistorySpan PointHistory::span(std::size_t first, std::size_t count) {
  return HistorySpan{std::span<double>(eps_p).subspan(first, count),
                     std::span<double>(eps_p_rate).subspan(first, count),
                     std::span<double>(temperature).subspan(first, count),
                     std::span<double>(damage).subspan(first, count),
                     std::span<double>(fracture_factor).subspan(first, count),
                     std::span<double>(burn_fraction).subspan(first, count),
                     std::span<double>(lighting_time).subspan(first, count)};
}

}  // namespace frag::mat
