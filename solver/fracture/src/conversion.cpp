// Element-to-particle conversion: see solver/conversion.h.
#include "solver/conversion.h"

#include "frag/error.h"

namespace frag::fracture {

ConvertedParticle convert_element(std::int64_t global_id, std::span<const std::int64_t> nodes,
                                  std::span<const double> share, double internal_energy, const NodeView& nv) {
  ConvertedParticle p;
  p.source_element = global_id;
  double mom[3] = {0, 0, 0}, mx[3] = {0, 0, 0};
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    const std::size_t n = static_cast<std::size_t>(nodes[a]);
    p.mass += share[a];
    for (int k = 0; k < 3; ++k) {
      mom[k] += share[a] * nv.velocity[3 * n + k];
      mx[k] += share[a] * nv.position[3 * n + k];
    }
  }
  if (!(p.mass > 0)) throw Error(ExitCode::internal, "convert_element: element " + std::to_string(global_id) + " has no mass");
  for (int k = 0; k < 3; ++k) {
    p.velocity[k] = mom[k] / p.mass;
    p.position[k] = mx[k] / p.mass;
  }
  double krel = 0;
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    const std::size_t n = static_cast<std::size_t>(nodes[a]);
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      double d = nv.velocity[3 * n + k] - p.velocity[k];
      d2 += d * d;
    }
    krel += 0.5 * share[a] * d2;
  }
  p.relative_kinetic_energy = krel;
  p.internal_energy = internal_energy + krel;
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    const std::size_t n = static_cast<std::size_t>(nodes[a]);
    if (--nv.active_elements[n] == 0) nv.mass[n] = 0.0;  // leaves the integration
    else nv.mass[n] -= share[a];
  }
  return p;
}

std::vector<std::int32_t> active_elements_per_node(std::size_t num_nodes, int npe, std::span<const std::int64_t> conn,
                                                   std::span<const std::uint8_t> active) {
  std::vector<std::int32_t> count(num_nodes, 0);
  const std::size_t ne = conn.size() / static_cast<std::size_t>(npe);
  for (std::size_t e = 0; e < ne; ++e)
    if (active[e])
      for (int a = 0; a < npe; ++a) ++count[static_cast<std::size_t>(conn[e * npe + a])];
  return count;
}

}  // namespace frag::fracture
