// The element-to-particle conversion phase (see solver/conversion_phase.h).
#include "solver/conversion_phase.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "frag/error.h"
#include "solver/conversion.h"
#include "solver/hex8.h"
#include "solver/phases.h"
#include "solver/quad4.h"
#include "solver/viscosity.h"

namespace frag::solver {

namespace {

// Positions of element e's npe nodes, minus dt/2 times their velocities
// (dt = 0: the positions nodes.x).
void gather_x(const Nodes& nodes, const Elements& el, std::size_t e, double* x, double* y, double* z,
              double dt = 0.0) {
  const std::size_t npe = static_cast<std::size_t>(el.npe);
  for (std::size_t a = 0; a < npe; ++a) {
    const std::size_t i = static_cast<std::size_t>(el.conn[npe * e + a]);
    const double* p = &nodes.x[3 * i];
    const double* v = &nodes.v[3 * i];
    x[a] = p[0] - 0.5 * dt * v[0];
    y[a] = p[1] - 0.5 * dt * v[1];
    z[a] = p[2] - 0.5 * dt * v[2];
  }
}

// Copies element e's state from one time level to the other.
void copy_element(const ElementState& a, ElementState& b, std::size_t e) {
  b.vol[e] = a.vol[e];
  b.p[e] = a.p[e];
  b.q[e] = a.q[e];
  b.e[e] = a.e[e];
  b.c[e] = a.c[e];
  b.len[e] = a.len[e];
  for (int k = 0; k < 6; ++k) {
    b.s[6 * e + k] = a.s[6 * e + k];
    b.d[6 * e + k] = a.d[6 * e + k];
  }
  if (!a.hg.empty())
    for (int k = 0; k < 12; ++k) b.hg[12 * e + k] = a.hg[12 * e + k];
  b.hist.eps_p[e] = a.hist.eps_p[e];
  b.hist.eps_p_rate[e] = a.hist.eps_p_rate[e];
  b.hist.temperature[e] = a.hist.temperature[e];
  b.hist.damage[e] = a.hist.damage[e];
  b.hist.fracture_factor[e] = a.hist.fracture_factor[e];
  b.hist.burn_fraction[e] = a.hist.burn_fraction[e];
  b.hist.lighting_time[e] = a.hist.lighting_time[e];
}

}  // namespace

frag::Criterion element_criterion(const Params& prm, const MaterialModel& mm, const Nodes& nodes,
                                  const Elements& el, const ElementState& st, std::size_t e) {
  using frag::Criterion;
  const FractureParams& f = prm.fracture;
  if (el.status[e]) return Criterion::none;
  if (f.enabled && f.convert_on_damage && f.mode == FractureMode::conversion && mm.damage.enabled &&
      st.hist.damage[e] >= 1.0)
    return Criterion::damage;
  // The distortion criteria, by material: the solid parts (convert_distorted)
  // and the explosive's products (convert_products), damage on or off.
  if (f.converts_distorted(mm.explosive)) {
    const double r = st.vol[e] / el.vol0[e];
    if ((f.max_volume_ratio > 0 && r > f.max_volume_ratio) || (f.min_volume_ratio > 0 && r < f.min_volume_ratio))
      return Criterion::volume_ratio;
    const bool hex = el.kind == ElementKind::hex8;
    // The kinematics' screen at these positions cleared the skew criterion
    // (Elements::skew_unscreened): the same answer without the gather.
    const bool skew = f.min_scaled_jacobian > 0 && !(hex && !el.skew_unscreened.empty() && !el.skew_unscreened[e]);
    if (f.max_aspect_ratio > 0 || skew) {
      double x[8], y[8], z[8];
      gather_x(nodes, el, e, x, y, z);
      if (f.max_aspect_ratio > 0 &&
          !((hex ? hex8::edge_aspect_ratio(x, y, z) : quad4::edge_aspect_ratio(x, y)) <= f.max_aspect_ratio))
        return Criterion::aspect_ratio;
      if (skew && !(hex ? hex8::min_scaled_jacobian_at_least(x, y, z, f.min_scaled_jacobian)
                        : quad4::min_scaled_jacobian(x, y) >= f.min_scaled_jacobian))
        return Criterion::skew;
    }
    if (f.min_time_step > 0) {
      const frag::mat::ViscosityParams vp{prm.q_linear, prm.q_quadratic};
      const double* d = &st.d[6 * e];
      const double l = st.len[e];
      const double dte = l / frag::mat::effective_wave_speed(vp, st.c[e], l, d[0] + d[1] + d[2]);
      if (!(dte >= f.min_time_step)) return Criterion::time_step;
    }
  }
  // Spall in tension is fracture: with damage on.
  if (f.enabled && f.failure_pressure > 0 && st.p[e] < -f.failure_pressure) return Criterion::failure_pressure;
  return Criterion::none;
}

ConversionList find_failed_elements(const Params& prm, const std::vector<MaterialModel>& models,
                                    const Nodes& nodes, const Elements& el, const ElementState& st) {
  ConversionList out;
  if (!prm.fracture.converts()) return out;
  const std::int64_t ne = static_cast<std::int64_t>(el.size());
  std::vector<std::uint8_t> crit(el.size(), 0);
#pragma omp parallel for schedule(static) if (ne > kParallelMin)
  for (std::int64_t e = 0; e < ne; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    crit[ue] = static_cast<std::uint8_t>(
        element_criterion(prm, models[static_cast<std::size_t>(el.material[ue])], nodes, el, st, ue));
  }
  for (std::size_t e = 0; e < el.size(); ++e)
    if (crit[e]) {
      out.element.push_back(static_cast<std::int32_t>(e));
      out.criterion.push_back(static_cast<frag::Criterion>(crit[e]));
    }
  return out;
}

std::vector<std::int32_t> tangled_elements(const Nodes& nodes, const Elements& el, double dt) {
  std::vector<std::int32_t> out;
  for (std::size_t e = 0; e < el.size(); ++e) {
    if (el.status[e]) continue;
    double x[8], y[8], z[8], xm[8], ym[8], zm[8], bx[8], by[8], bz[8];
    gather_x(nodes, el, e, x, y, z);
    gather_x(nodes, el, e, xm, ym, zm, dt);
    bool ok;
    if (el.kind == ElementKind::hex8) {
      ok = hex8::min_corner_jacobian(x, y, z) > 0 && hex8::gradients(x, y, z, bx, by, bz) > 0 &&
           hex8::gradients(xm, ym, zm, bx, by, bz) > 0;
    } else {
      ok = quad4::min_corner_jacobian(x, y) > 0 && quad4::gradients(x, y, bx, by) > 0 &&
           quad4::gradients(xm, ym, bx, by) > 0 &&
           (el.kind != ElementKind::quad_axisymmetric || quad4::first_moment(x, y) > 0);
    }
    if (!ok) out.push_back(static_cast<std::int32_t>(e));
  }
  return out;
}

ConversionOutcome convert_failed_elements(const Params& prm, const std::vector<MaterialModel>& models,
                                          const ConversionList& list, Nodes& nodes, Elements& el, ElementState& st,
                                          ElementState& other, std::span<std::int32_t> active_per_node,
                                          frag::sph::Particles& particles, double time,
                                          std::span<const std::uint8_t> keep) {
  // Serial, in increasing global element id.
  std::vector<std::size_t> order(list.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return el.id[static_cast<std::size_t>(list.element[a])] < el.id[static_cast<std::size_t>(list.element[b])];
  });
  const frag::fracture::NodeView nv{std::span<double>(nodes.mass), std::span<const double>(nodes.x),
                                    std::span<const double>(nodes.v), active_per_node};
  const bool carried = !el.carried.empty();
  ConversionOutcome out;
  for (std::size_t k : order) {
    const auto e = static_cast<std::size_t>(list.element[k]);
    if (el.status[e]) continue;
    const std::size_t npe = static_cast<std::size_t>(el.npe);
    const bool erode =
        prm.fracture.erodes(models[static_cast<std::size_t>(el.material[e])].explosive, list.criterion[k]);
    if (erode && !carried)
      throw Error(ExitCode::internal, "convert_failed_elements: erosion without the carried-mass array");
    std::int64_t cn[8];
    double share[8];
    for (std::size_t a = 0; a < npe; ++a) {
      cn[a] = el.conn[npe * e + a];
      share[a] = el.mass[e] / static_cast<double>(npe) + (carried ? el.carried[npe * e + a] : 0.0);
    }
    const double internal = el.mass[e] * st.e[e];
    // The other active elements of e's part at node n: f(corner index npe f + c).
    auto for_each_other = [&](std::size_t n, auto&& f) {
      for (std::int32_t j = nodes.elem_offset[n]; j < nodes.elem_offset[n + 1]; ++j) {
        const auto fc = static_cast<std::size_t>(nodes.elem_corner[static_cast<std::size_t>(j)]);
        const std::size_t g = fc / npe;
        if (g != e && !el.status[g] && el.part[g] == el.part[e]) f(fc);
      }
    };
    double w[8];  // per corner: the mass of those elements
    std::size_t kept = 0;
    if (erode) {
      for (std::size_t a = 0; a < npe; ++a) {
        w[a] = 0;
        for_each_other(static_cast<std::size_t>(cn[a]), [&](std::size_t fc) { w[a] += el.mass[fc / npe]; });
        kept += w[a] > 0 ? 1 : 0;
      }
    }
    // An element with none at any corner is a piece of one element in free
    // flight: it converts, as any other, taking the whole mass of each node it
    // is the last element of (carried shares are spread in proportions, so a
    // node's mass is its corners' sum only to round-off).
    if (erode && kept == 0)
      for (std::size_t a = 0; a < npe; ++a)
        if (active_per_node[static_cast<std::size_t>(cn[a])] == 1) share[a] = nodes.mass[static_cast<std::size_t>(cn[a])];
    if (kept > 0) {
      ++out.eroded;
      el.status[e] = static_cast<std::uint8_t>(frag::ElementStatus::eroded);
      el.criterion[e] = static_cast<std::uint8_t>(list.criterion[k]);
      copy_element(st, other, e);
      // The orphaned corners (no other element of the part at the node)
      // merge into the kept corners' nodes, in equal parts, perfectly
      // inelastic: mass and momentum conserved, the kinetic energy lost booked
      // as eroded. A node with no active element left leaves the integration;
      // an element of another part there (the charge under a casing) keeps its own share.
      double mo = 0, po[3] = {0, 0, 0}, lost = 0;
      for (std::size_t a = 0; a < npe; ++a) {
        if (w[a] > 0) continue;
        const auto n = static_cast<std::size_t>(cn[a]);
        const bool last = --active_per_node[n] == 0;
        const double m = last ? nodes.mass[n] : share[a], *v = &nodes.v[3 * n];
        mo += m;
        for (int q = 0; q < 3; ++q) po[q] += m * v[q];
        lost += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        nodes.mass[n] = last ? 0.0 : nodes.mass[n] - m;
      }
      const double part = 1.0 / static_cast<double>(kept);
      for (std::size_t a = 0; a < npe; ++a) {
        if (!(w[a] > 0)) continue;
        const auto n = static_cast<std::size_t>(cn[a]);
        double* v = &nodes.v[3 * n];
        const double m = nodes.mass[n], dm = mo * part;
        if (dm > 0) {
          lost += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
          for (int q = 0; q < 3; ++q) v[q] = (m * v[q] + po[q] * part) / (m + dm);
          nodes.mass[n] = m + dm;
          lost -= 0.5 * (m + dm) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
        // This corner's share and its part of the orphans' mass go to the
        // corners of the other elements at the node, by their masses.
        const double give = share[a] + dm;
        for_each_other(n, [&](std::size_t fc) { el.carried[fc] += give * (el.mass[fc / npe] / w[a]); });
        --active_per_node[n];
      }
      for (std::size_t a = 0; a < npe; ++a) el.carried[npe * e + a] = 0;
      out.eroded_energy += internal + lost;
      continue;
    }
    const frag::fracture::ConvertedParticle c = frag::fracture::convert_element(
        el.id[e], std::span<const std::int64_t>(cn, npe), std::span<const double>(share, npe), internal, nv);
    const double density = el.mass[e] / st.vol[e];
    frag::sph::NewParticle np = frag::sph::from_conversion(
        c, el.material[e], density, &st.s[6 * e], st.hist, e, time, &st.d[6 * e],
        static_cast<std::int32_t>(list.criterion[k]), prm.fracture.particle_h_factor);
    np.pressure = st.p[e];
    if (el.kind != ElementKind::hex8) {
      // 2D: the smoothing length from the element's area (the volume is
      // that of the ring in axisymmetry, area x 1 m in plane strain).
      double x[8], y[8], z[8], bx[4], by[4];
      gather_x(nodes, el, e, x, y, z);
      np.h = prm.fracture.particle_h_factor * std::sqrt(quad4::gradients(x, y, bx, by));
    }
    if (keep.empty() || keep[e]) frag::sph::append(particles, np);
    el.status[e] = static_cast<std::uint8_t>(frag::ElementStatus::converted);
    el.criterion[e] = static_cast<std::uint8_t>(list.criterion[k]);
    if (carried)
      for (std::size_t a = 0; a < npe; ++a) el.carried[npe * e + a] = 0;
    copy_element(st, other, e);
    ++out.converted;
  }
  return out;
}

}  // namespace frag::solver
