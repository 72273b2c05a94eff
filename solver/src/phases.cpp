// The phases of a solver cycle (see solver/phases.h for the order and the
// time centring).
// Lanes4 kernels are always inlined: no AVX vector crosses a call (lanes.h).
#pragma GCC diagnostic ignored "-Wpsabi"
#include "solver/phases.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "frag/error.h"
#include "frag/exact_sum.h"

#include "solver/hex8.h"
#include "solver/lanes.h"
#include "solver/materials.h"
#include "solver/quad4.h"
#include "solver/tensor6.h"

namespace frag::solver {

const char* to_string(Failure f) {
  switch (f) {
    case Failure::none: return "none";
    case Failure::jacobian: return "non-positive Jacobian (tangled or inverted element)";
    case Failure::non_finite: return "non-finite value";
    case Failure::dt_floor: return "stable time step below the floor";
    case Failure::energy: return "energy balance error above max_energy_error (element: the largest internal energy)";
    case Failure::step_collapse:
      return "time step collapsed: the element needs a shorter step every cycle (its Jacobian approaching zero: a tangle or inversion); "
             "the step is below 1e-3 of the stable step";
  }
  return "?";
}

namespace {

using I64 = std::int64_t;

inline bool finite6(const double* a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]) && std::isfinite(a[3]) &&
         std::isfinite(a[4]) && std::isfinite(a[5]);
}

// Gathers a nodal vector field (positions nodes.x or velocities nodes.v) at element e's nodes.
inline void gather_field(const std::vector<double>& f, const std::int32_t* cn, double* x, double* y, double* z) {
  for (int a = 0; a < 8; ++a) {
    const double* p = &f[3 * static_cast<std::size_t>(cn[a])];
    x[a] = p[0];
    y[a] = p[1];
    z[a] = p[2];
  }
}
inline void gather(const Nodes& nodes, const std::int32_t* cn, double* x, double* y, double* z) {
  gather_field(nodes.x, cn, x, y, z);
}
inline void gather_v(const Nodes& nodes, const std::int32_t* cn, double* x, double* y, double* z) {
  gather_field(nodes.v, cn, x, y, z);
}

// The earliest failure (lowest element index) of a loop, kept per thread and
// combined with a min: independent of the thread count.
struct FirstFailure {
  I64 element = std::numeric_limits<I64>::max();
  Failure reason = Failure::none;
  void add(I64 e, Failure r) {
    if (e < element) {
      element = e;
      reason = r;
    }
  }
  FailureInfo info() const {
    FailureInfo fi;
    if (element != std::numeric_limits<I64>::max()) {
      fi.element = element;
      fi.reason = reason;
    }
    return fi;
  }
};

// ---------------------------------------------------------------------------
// quad4 (plane strain and axisymmetric): the kernels that differ from hex8.
constexpr double kTwoPi = 6.283185307179586;

inline void gather2(const std::vector<double>& f, const std::int32_t* cn, double* x, double* y) {
  for (int a = 0; a < 4; ++a) {
    const double* p = &f[3 * static_cast<std::size_t>(cn[a])];
    x[a] = p[0];
    y[a] = p[1];
  }
}

// Corner forces of the quadrilaterals. Plane strain: f_a = -sigma b_a with
// b_a = dA/dx_a x 1 m [N per metre]. Axisymmetric (area-weighted HEMP, Benson
// 1992 eq. 2.6.11): the planar forces plus the hoop terms at the element's
// centroid radius r_c,
//   f_r,a = -(s_rr b_r,a + s_rz b_z,a) + (A/4) (s_rr - s_thth) / r_c,
//   f_z,a = -(s_rz b_r,a + s_zz b_z,a) + (A/4) s_rz / r_c      [N/m],
// with the element's area mass rho A / 4 into el.amass for the nodal
// accelerations. The hourglass power (el.hg_power) of an axisymmetric
// element is that of its ring (x 2 pi r_c) so that the energy balance is in
// joules.
void quad4_element_forces(const Params& prm, const Nodes& nodes, Elements& el, const ElementState& cur,
                          ElementState& next, double dt_prev) {
  const I64 ne = static_cast<I64>(el.size());
  const bool stiffness = prm.hourglass_form == HourglassForm::stiffness;
  const bool axi = el.kind == ElementKind::quad_axisymmetric;
  const double chg = prm.hourglass;
#pragma omp parallel for schedule(static) if (ne > kParallelMin)
  for (I64 e = 0; e < ne; ++e) {
    double* fc = &el.fcorner[12 * e];
    if (el.status[e]) {  // converted: no longer part of the mesh
      for (int k = 0; k < 12; ++k) fc[k] = 0.0;
      el.hg_power[e] = 0;
      if (axi) el.amass[e] = 0;
      continue;
    }
    const std::int32_t* cn = &el.conn[4 * e];
    double x[4], y[4], bx[4], by[4];
    gather2(nodes.x, cn, x, y);
    const double area = quad4::gradients(x, y, bx, by);
    const double* s = &cur.s[6 * e];
    const double pq = cur.p[e] + cur.q[e];
    const double sxx = s[0] - pq, syy = s[1] - pq, szz = s[2] - pq, sxy = s[3];
    for (int a = 0; a < 4; ++a) {
      fc[3 * a + 0] = -(sxx * bx[a] + sxy * by[a]);
      fc[3 * a + 1] = -(sxy * bx[a] + syy * by[a]);
      fc[3 * a + 2] = 0.0;
    }
    const double rho = el.mass[e] / cur.vol[e];
    double ring = 1.0;  // energy per unit of the kernel's force x velocity
    if (axi) {
      const double rc = quad4::first_moment(x, y) / area;
      const double hr = 0.25 * area * (sxx - szz) / rc, hz = 0.25 * area * sxy / rc;
      for (int a = 0; a < 4; ++a) {
        fc[3 * a + 0] += hr;
        fc[3 * a + 1] += hz;
      }
      el.amass[e] = 0.25 * rho * area;
      ring = kTwoPi * rc;
    }
    if (chg <= 0) {
      el.hg_power[e] = 0;
      continue;
    }
    // Flanagan-Belytschko hourglass control, one mode: qh = sum_a v_a gamma_a,
    // forces -Q gamma_a.
    double gam[4];
    quad4::hourglass_shape(x, y, bx, by, area, gam);
    double vx[4], vy[4];
    gather2(nodes.v, cn, vx, vy);
    double qx = 0, qy = 0;
    for (int a = 0; a < 4; ++a) {
      qx += vx[a] * gam[a];
      qy += vy[a] * gam[a];
    }
    const double c = cur.c[e];
    double Qx, Qy, px, py;  // px, py: what the hourglass power takes (hex8_corner_forces)
    if (!stiffness) {
      // Viscous form: Q = C rho c sqrt(A) / 4 qh (x 1 m in plane strain).
      const double coef = 0.25 * chg * rho * c * std::sqrt(area);
      Qx = px = coef * qx;
      Qy = py = coef * qy;
    } else {
      // Stiffness form: Q^n = Q^(n-1) + k dt qh, k = C rho c^2 / 4 (x 1 m in plane strain).
      const double k_hg = 0.25 * chg * rho * c * c;
      const double* qo = &cur.hg[12 * e];
      double* qn = &next.hg[12 * e];
      Qx = qo[0] + k_hg * dt_prev * qx;
      Qy = qo[1] + k_hg * dt_prev * qy;
      qn[0] = Qx;
      qn[1] = Qy;
      px = 0.5 * (qo[0] + Qx);  // the springs' energy change
      py = 0.5 * (qo[1] + Qy);
    }
    for (int a = 0; a < 4; ++a) {
      fc[3 * a + 0] -= Qx * gam[a];
      fc[3 * a + 1] -= Qy * gam[a];
    }
    el.hg_power[e] = ring * (px * qx + py * qy);
  }
}

// From x^(n+1) and v^(n+1/2): D and W at the mid-step (uniform strain in the
// plane; axisymmetric D_thth = mean v_r / mean r at the mid-step, into the
// third component; plane strain D_zz = 0), V^(n+1) (ring volume 2 pi int r dA,
// or area x 1 m), the length area / longest edge, and the Jacobian check.
FailureInfo quad4_kinematics(const Nodes& nodes, Elements& el, ElementState& next, double dt) {
  const I64 ne = static_cast<I64>(el.size());
  const bool axi = el.kind == ElementKind::quad_axisymmetric;
  FirstFailure first;
#pragma omp parallel if (ne > kParallelMin)
  {
    FirstFailure ff;
#pragma omp for schedule(static)
    for (I64 e = 0; e < ne; ++e) {
      if (el.status[e]) continue;  // converted
      const std::int32_t* cn = &el.conn[4 * e];
      double x[4], y[4], vx[4], vy[4], xm[4], ym[4], bx[4], by[4];
      gather2(nodes.x, cn, x, y);
      gather2(nodes.v, cn, vx, vy);
      for (int a = 0; a < 4; ++a) {
        xm[a] = x[a] - 0.5 * dt * vx[a];
        ym[a] = y[a] - 0.5 * dt * vy[a];
      }
      const double amid = quad4::gradients(xm, ym, bx, by);
      double lxx = 0, lxy = 0, lyx = 0, lyy = 0, svr = 0, sr = 0;
      for (int a = 0; a < 4; ++a) {
        lxx += vx[a] * bx[a];
        lxy += vx[a] * by[a];
        lyx += vy[a] * bx[a];
        lyy += vy[a] * by[a];
        svr += vx[a];
        sr += xm[a];
      }
      const double inv = 1.0 / amid;
      double* d = &next.d[6 * e];
      d[0] = lxx * inv;
      d[1] = lyy * inv;
      d[2] = axi ? svr / sr : 0.0;
      d[3] = 0.5 * (lxy + lyx) * inv;
      d[4] = 0.0;
      d[5] = 0.0;
      double* w = &el.w[3 * e];
      w[0] = 0.5 * (lxy - lyx) * inv;
      w[1] = 0.0;
      w[2] = 0.0;
      const double area = quad4::gradients(x, y, bx, by);
      const double vol = axi ? kTwoPi * quad4::first_moment(x, y) : area;
      next.vol[e] = vol;
      next.len[e] = area / quad4::max_edge(x, y);
      const double jmin = quad4::min_corner_jacobian(x, y);
      if (!(jmin > 0) || !(vol > 0) || !(amid > 0))
        ff.add(e, Failure::jacobian);
      else if (!finite6(d) || !std::isfinite(w[0]) || !std::isfinite(next.len[e]))
        ff.add(e, Failure::non_finite);
    }
#pragma omp critical(solver_kinematics_failure)
    first.add(ff.element, ff.reason);
  }
  return first.info();
}

}  // namespace

// ---------------------------------------------------------------------------
ElementKind element_kind(frag::ElementType type, frag::MeshDomain domain) {
  const bool flat = domain == frag::MeshDomain::axisymmetric || domain == frag::MeshDomain::plane_strain;
  if (type == frag::ElementType::hex8 && !flat) return ElementKind::hex8;
  if (type == frag::ElementType::quad4 && flat)
    return domain == frag::MeshDomain::axisymmetric ? ElementKind::quad_axisymmetric : ElementKind::quad_plane_strain;
  throw input_error(std::string("solver: a mesh of ") + frag::to_string(type) + " elements in the " +
                    frag::to_string(domain) + " domain is not supported (hex8 in 3D, quad4 in 2D)");
}

ElementGeometry element_geometry(const Nodes& nodes, const Elements& el, std::size_t e) {
  ElementGeometry g;
  if (el.kind == ElementKind::hex8) {
    double x[8], y[8], z[8], bx[8], by[8], bz[8];
    gather(nodes, &el.conn[8 * e], x, y, z);
    g.vol = hex8::gradients(x, y, z, bx, by, bz);
    g.len = g.vol / hex8::max_face_area(x, y, z);
    g.min_jacobian = hex8::min_corner_jacobian(x, y, z);
  } else {
    double x[4], y[4], bx[4], by[4];
    gather2(nodes.x, &el.conn[4 * e], x, y);
    const double area = quad4::gradients(x, y, bx, by);
    g.vol = el.kind == ElementKind::quad_axisymmetric ? kTwoPi * quad4::first_moment(x, y) : area;
    g.len = area / quad4::max_edge(x, y);
    g.min_jacobian = quad4::min_corner_jacobian(x, y);
  }
  return g;
}

void build_node_element_map(Nodes& nodes, const Elements& el) {
  const std::size_t nn = nodes.size(), nc = el.conn.size();
  std::vector<std::int32_t> count(nn, 0);
  for (std::size_t k = 0; k < nc; ++k) ++count[static_cast<std::size_t>(el.conn[k])];
  nodes.elem_offset.assign(nn + 1, 0);
  for (std::size_t i = 0; i < nn; ++i) nodes.elem_offset[i + 1] = nodes.elem_offset[i] + count[i];
  nodes.elem_corner.resize(nc);
  std::vector<std::int32_t> pos(nodes.elem_offset.begin(), nodes.elem_offset.end() - 1);
  for (std::size_t k = 0; k < nc; ++k)
    nodes.elem_corner[static_cast<std::size_t>(pos[static_cast<std::size_t>(el.conn[k])]++)] = static_cast<std::int32_t>(k);
}

void compute_gradients(const Nodes& nodes, Elements& el) {
  if (el.kind != ElementKind::hex8) return;  // quad4 recomputes its gradients in the force kernel
  const I64 ne = static_cast<I64>(el.size());
#pragma omp parallel for schedule(static) if (ne > kParallelMin)
  for (I64 e = 0; e < ne; ++e) {
    double x[8], y[8], z[8];
    gather(nodes, &el.conn[8 * e], x, y, z);
    double* b = &el.fcorner[24 * e];
    hex8::gradients(x, y, z, b, b + 8, b + 16);
  }
}

namespace {

// The hex8 corner forces of one element (T = double) or of one element per
// lane (T = Lanes2, Lanes4), the same operations in the same order on every lane:
// f_a = -sigma b_a (b at x^n, vol = sum x_a bx_a) minus the Flanagan-
// Belytschko hourglass forces; returns the hourglass power. s: the deviatoric
// stress (6), pq = p + q; v, c, qo, qn are read (written) only when chg > 0
// (qo, qn: the stiffness form's generalised forces, 12 values).
template <class T>
FRAG_LANES_INLINE void hex8_corner_forces(const T* x, const T* y, const T* z, const T* bx, const T* by, const T* bz,
                                          const T* s, const T& pq, const T& mass, const T& c, const T* vx, const T* vy,
                                          const T* vz, double chg, bool stiffness, const T* qo, T* qn, double dt_prev,
                                          T* fc, T& power) {
  T vol{};
  for (int a = 0; a < 8; ++a) vol += x[a] * bx[a];
  // Cauchy stress sigma = s - (p + q) I.
  const T sxx = s[0] - pq, syy = s[1] - pq, szz = s[2] - pq, sxy = s[3], syz = s[4], szx = s[5];
  for (int a = 0; a < 8; ++a) {
    fc[3 * a + 0] = -(sxx * bx[a] + sxy * by[a] + szx * bz[a]);
    fc[3 * a + 1] = -(sxy * bx[a] + syy * by[a] + syz * bz[a]);
    fc[3 * a + 2] = -(szx * bx[a] + syz * by[a] + szz * bz[a]);
  }
  power = T{};
  if (chg <= 0) return;
  // Flanagan-Belytschko hourglass control: generalised hourglass rates
  // qh_alpha = sum_a v_a gamma_alpha,a and forces -sum_alpha Q_alpha gamma_alpha,a.
  T gam[4][8];
  hex8::hourglass_shapes(x, y, z, bx, by, bz, vol, gam);
  const T rho = mass / vol;
  const T h = lanes::cbrt(vol);
  // generalised hourglass rates qh_alpha = sum_a v_a gamma_alpha,a
  T qh[4][3];
  for (int k = 0; k < 4; ++k) {
    T qx{}, qy{}, qz{};
    for (int a = 0; a < 8; ++a) {
      qx += vx[a] * gam[k][a];
      qy += vy[a] * gam[k][a];
      qz += vz[a] * gam[k][a];
    }
    qh[k][0] = qx;
    qh[k][1] = qy;
    qh[k][2] = qz;
  }
  T Q[4][3];
  if (!stiffness) {
    // Viscous form: Q = C rho c V^(2/3) / 4 qh.
    const T coef = 0.25 * chg * rho * c * h * h;
    for (int k = 0; k < 4; ++k)
      for (int q = 0; q < 3; ++q) Q[k][q] = coef * qh[k][q];
    for (int k = 0; k < 4; ++k) power += Q[k][0] * qh[k][0] + Q[k][1] * qh[k][1] + Q[k][2] * qh[k][2];
  } else {
    // Stiffness form: Q^n = Q^(n-1) + k dt qh, k = C rho c^2 V^(1/3) / 4.
    // Its work over the step is the change of the springs' energy,
    // (Q^(n-1) + Q^n)/2 . qh dt: Q^n . qh alone books (Q^n - Q^(n-1))/2 . qh dt
    // = k (qh dt)^2 / 2 > 0 too much at every step, a drift that grows
    // without bound while a mode vibrates (docs/physics.md, "Hourglass control").
    const T k_hg = 0.25 * chg * rho * c * c * h;
    for (int k = 0; k < 4; ++k)
      for (int q = 0; q < 3; ++q) {
        Q[k][q] = qo[3 * k + q] + k_hg * dt_prev * qh[k][q];
        qn[3 * k + q] = Q[k][q];
        power += 0.5 * (qo[3 * k + q] + Q[k][q]) * qh[k][q];
      }
  }
  for (int a = 0; a < 8; ++a) {
    T fx{}, fy{}, fz{};
    for (int k = 0; k < 4; ++k) {
      fx += Q[k][0] * gam[k][a];
      fy += Q[k][1] * gam[k][a];
      fz += Q[k][2] * gam[k][a];
    }
    fc[3 * a + 0] -= fx;
    fc[3 * a + 1] -= fy;
    fc[3 * a + 2] -= fz;
  }
}

// The lanes {p[0][k], p[1][k], ...}: one value of each of W = lanes::width<V>
// records, built in registers.
template <class V>
FRAG_LANES_INLINE V make_lanes(const double* const* p, std::size_t k) {
  if constexpr (lanes::width<V> == 2)
    return V{p[0][k], p[1][k]};
  else
    return V{p[0][k], p[1][k], p[2][k], p[3][k]};
}
// Gathers a nodal vector field at the nodes of the W consecutive elements
// from e0, one per lane.
template <class V>
FRAG_LANES_INLINE void gather_lanes(const std::vector<double>& f, const std::int32_t* conn, std::size_t e0, V* x,
                                    V* y, V* z) {
  constexpr int W = lanes::width<V>;
  for (int a = 0; a < 8; ++a) {
    const double* p[W];
    for (int l = 0; l < W; ++l)
      p[l] = &f[3 * static_cast<std::size_t>(conn[8 * (e0 + static_cast<std::size_t>(l)) + static_cast<std::size_t>(a)])];
    x[a] = make_lanes<V>(p, 0);
    y[a] = make_lanes<V>(p, 1);
    z[a] = make_lanes<V>(p, 2);
  }
}
// n values per element of a record of n per element, for the W elements from e0, and back.
template <class V>
FRAG_LANES_INLINE void load_lanes(const double* rec, int n, std::size_t e0, V* out) {
  constexpr int W = lanes::width<V>;
  const double* p[W];
  for (int l = 0; l < W; ++l) p[l] = rec + static_cast<std::size_t>(n) * (e0 + static_cast<std::size_t>(l));
  for (int k = 0; k < n; ++k) out[k] = make_lanes<V>(p, static_cast<std::size_t>(k));
}
template <class V>
FRAG_LANES_INLINE void store_lanes(const V* in, int n, std::size_t e0, double* rec) {
  for (int l = 0; l < lanes::width<V>; ++l) {
    double* p = rec + static_cast<std::size_t>(n) * (e0 + static_cast<std::size_t>(l));
    for (int k = 0; k < n; ++k) p[k] = in[k][l];
  }
}
// W consecutive values from e0 (an unaligned load).
template <class V>
FRAG_LANES_INLINE V load1(const std::vector<double>& a, std::size_t e0) {
  V v;
  std::memcpy(&v, &a[e0], sizeof v);
  return v;
}
// Elements from e0 on, one per lane of V: all there and active (else the
// caller takes them one at a time).
template <class V>
FRAG_LANES_INLINE bool lanes_active(const Elements& el, std::size_t e0, std::size_t ne) {
  if (e0 + lanes::width<V> > ne) return false;
  bool ok = true;
  for (int l = 0; l < lanes::width<V>; ++l) ok = ok && el.status[e0 + static_cast<std::size_t>(l)] == 0;
  return ok;
}

// The elements' groups of lanes are taken in blocks of this many groups.
constexpr I64 kGroupBlock = 32;

// One active hex8 element's corner forces (the double form of the kernel).
inline void hex8_element_forces(const Nodes& nodes, Elements& el, const ElementState& cur, ElementState& next,
                                double chg, bool stiffness, double dt_prev, std::size_t e) {
  double* fc = &el.fcorner[24 * e];
  const std::int32_t* cn = &el.conn[8 * e];
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  gather(nodes, cn, x, y, z);
  gather_v(nodes, cn, vx, vy, vz);  // (used only with chg > 0)
  double b[24];
  for (int k = 0; k < 24; ++k) b[k] = fc[k];
  hex8_corner_forces<double>(x, y, z, b, b + 8, b + 16, &cur.s[6 * e], cur.p[e] + cur.q[e], el.mass[e], cur.c[e], vx,
                             vy, vz, chg, stiffness, stiffness ? &cur.hg[12 * e] : nullptr,
                             stiffness ? &next.hg[12 * e] : nullptr, dt_prev, fc, el.hg_power[e]);
}

}  // namespace

namespace {

struct ForcesArgs {
  const Nodes& nodes;
  Elements& el;
  const ElementState& cur;
  ElementState& next;
  double chg, dt_prev;
  bool stiffness;
};

// Groups g0 .. g1 of lanes::width<V> elements: one element per lane where the
// group's elements are all active, else one at a time.
template <class V>
FRAG_LANES_INLINE void hex8_forces_groups(const ForcesArgs& a, I64 g0, I64 g1) {
  constexpr int W = lanes::width<V>;
  const Nodes& nodes = a.nodes;
  Elements& el = a.el;
  const ElementState& cur = a.cur;
  const std::size_t ne = el.size();
  for (I64 g = g0; g < g1; ++g) {
    const std::size_t e0 = static_cast<std::size_t>(g) * W;
    if (!lanes_active<V>(el, e0, ne)) {
      for (std::size_t e = e0; e < std::min(ne, e0 + W); ++e) {
        if (el.status[e]) {  // converted: no longer part of the mesh
          double* fc = &el.fcorner[24 * e];
          for (int k = 0; k < 24; ++k) fc[k] = 0.0;
          el.hg_power[e] = 0;
          continue;
        }
        hex8_element_forces(nodes, el, cur, a.next, a.chg, a.stiffness, a.dt_prev, e);
      }
      continue;
    }
    V x[8], y[8], z[8], vx[8], vy[8], vz[8], b[24], s[6], qo[12], f[24], power;
    V qn[12]{};  // written by the stiffness form only
    gather_lanes(nodes.x, el.conn.data(), e0, x, y, z);
    gather_lanes(nodes.v, el.conn.data(), e0, vx, vy, vz);  // (used only with chg > 0)
    load_lanes(el.fcorner.data(), 24, e0, b);
    load_lanes(cur.s.data(), 6, e0, s);
    if (a.stiffness) load_lanes(cur.hg.data(), 12, e0, qo);
    const V pq = load1<V>(cur.p, e0) + load1<V>(cur.q, e0), mass = load1<V>(el.mass, e0), c = load1<V>(cur.c, e0);
    hex8_corner_forces<V>(x, y, z, b, b + 8, b + 16, s, pq, mass, c, vx, vy, vz, a.chg, a.stiffness, qo, qn, a.dt_prev,
                          f, power);
    store_lanes(f, 24, e0, el.fcorner.data());
    if (a.stiffness) store_lanes(qn, 12, e0, a.next.hg.data());
    for (int l = 0; l < W; ++l) el.hg_power[e0 + l] = power[l];
  }
}
void hex8_forces_groups2(const ForcesArgs& a, I64 g0, I64 g1) { hex8_forces_groups<Lanes2>(a, g0, g1); }
#if FRAG_HAVE_AVX2_KERNELS
FRAG_TARGET_AVX2 void hex8_forces_groups4(const ForcesArgs& a, I64 g0, I64 g1) {
  hex8_forces_groups<Lanes4>(a, g0, g1);
}
#endif

}  // namespace

int simd_lanes() {
  static const int w = [] {
    const char* env = std::getenv("FRAG_LANES");
    if (env && std::string(env) == "2") return 2;
#if FRAG_HAVE_AVX2_KERNELS
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) return 4;
#endif
    return 2;
  }();
  return w;
}

void compute_element_forces(const Params& prm, const Nodes& nodes, Elements& el, const ElementState& cur,
                            ElementState& next, double dt_prev) {
  if (el.kind != ElementKind::hex8) return quad4_element_forces(prm, nodes, el, cur, next, dt_prev);
  const I64 ne = static_cast<I64>(el.size());
  const ForcesArgs args{nodes, el, cur, next, prm.hourglass, dt_prev, prm.hourglass_form == HourglassForm::stiffness};
  // W elements at a time, one per lane (a group with a converted element, and
  // the last elements of the mesh, one at a time).
  const I64 W = simd_lanes();
  const I64 ngroups = (ne + W - 1) / W, nblocks = (ngroups + kGroupBlock - 1) / kGroupBlock;
#pragma omp parallel for schedule(static) if (ne > kParallelMin)
  for (I64 blk = 0; blk < nblocks; ++blk) {
    const I64 g0 = blk * kGroupBlock, g1 = std::min(ngroups, g0 + kGroupBlock);
#if FRAG_HAVE_AVX2_KERNELS
    if (W == 4) {
      hex8_forces_groups4(args, g0, g1);
      continue;
    }
#endif
    hex8_forces_groups2(args, g0, g1);
  }
}

// ---------------------------------------------------------------------------
void assemble_nodal_forces(Nodes& nodes, const Elements& el) {
  const I64 nn = static_cast<I64>(nodes.size());
  const double* fc = el.fcorner.data();
  if (!nodes.amass.empty()) {
    // Axisymmetric: the area masses are gathered with the forces.
    const std::int32_t npe = el.npe;
#pragma omp parallel for schedule(static) if (nn > kParallelMin)
    for (I64 i = 0; i < nn; ++i) {
      double fx = 0, fy = 0, am = 0;
      for (std::int32_t k = nodes.elem_offset[i]; k < nodes.elem_offset[i + 1]; ++k) {
        const std::size_t c = 3 * static_cast<std::size_t>(nodes.elem_corner[k]);
        fx += fc[c];
        fy += fc[c + 1];
        am += el.amass[static_cast<std::size_t>(nodes.elem_corner[k] / npe)];
      }
      nodes.f[3 * i] = fx;
      nodes.f[3 * i + 1] = fy;
      nodes.f[3 * i + 2] = 0.0;
      nodes.amass[i] = am;
    }
    return;  // [halo] MPI: as below, with the area masses
  }
#pragma omp parallel for schedule(static) if (nn > kParallelMin)
  for (I64 i = 0; i < nn; ++i) {
    double fx = 0, fy = 0, fz = 0;
    for (std::int32_t k = nodes.elem_offset[i]; k < nodes.elem_offset[i + 1]; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(nodes.elem_corner[k]);
      fx += fc[c];
      fy += fc[c + 1];
      fz += fc[c + 2];
    }
    nodes.f[3 * i] = fx;
    nodes.f[3 * i + 1] = fy;
    nodes.f[3 * i + 2] = fz;
  }
  // [halo] MPI: no sum over ranks: with one layer of ghost elements every node of an owned
  // element has all its elements here, in the order of one process (solver/domain.h).
}

void update_velocities(Nodes& nodes, double dt_avg) {
  const I64 nn = static_cast<I64>(nodes.size());
  // Axisymmetric: the accelerations of the area-weighted forces use the area masses.
  const std::vector<double>& mass = nodes.amass.empty() ? nodes.mass : nodes.amass;
#pragma omp parallel for schedule(static) if (nn > kParallelMin)
  for (I64 i = 0; i < nn; ++i) {
    const double m = mass[i];
    const double s = m > 0 ? dt_avg / m : 0.0;
    for (int k = 0; k < 3; ++k) nodes.v[3 * i + k] = nodes.v_prev[3 * i + k] + s * nodes.f[3 * i + k];
  }
}

double apply_boundary_conditions(Nodes& nodes, const NodeConstraints& bc) {
  frag::ExactSum total;
  apply_boundary_conditions(nodes, bc, total, nullptr);
  return total.value();
}

void apply_boundary_conditions(Nodes& nodes, const NodeConstraints& bc, frag::ExactSum& total,
                               const std::uint8_t* counted) {
  const std::size_t n = bc.node.size();
  const I64 nb = static_cast<I64>(num_blocks(n));
#pragma omp parallel if (n > kParallelMin)
  {
    frag::ExactSum work;
#pragma omp for schedule(static) nowait
    for (I64 b = 0; b < nb; ++b) {
    const std::size_t hi = std::min(n, static_cast<std::size_t>(b + 1) * kBlock);
    for (std::size_t j = static_cast<std::size_t>(b) * kBlock; j < hi; ++j) {
      const std::size_t i = static_cast<std::size_t>(bc.node[j]);
      double* v = &nodes.v[3 * i];
      const double vf[3] = {v[0], v[1], v[2]};
      if (bc.prescribed[j]) {
        for (int k = 0; k < 3; ++k) v[k] = bc.vpres[3 * j + k];
      } else {
        for (int p = 0; p < bc.nplanes[j]; ++p) {
          const double* nrm = &bc.dir[9 * j + 3 * p];
          const double vn = v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2];
          for (int k = 0; k < 3; ++k) v[k] -= vn * nrm[k];
        }
      }
      const double* vp = &nodes.v_prev[3 * i];
      double w = 0;
      for (int k = 0; k < 3; ++k) w += (v[k] - vf[k]) * 0.5 * (v[k] + vp[k]);
      if (!counted || counted[i]) work.add(nodes.mass[i] * w);
    }
    }
#pragma omp critical(solver_exact_sums)
    total += work;
  }
}

double apply_axis_contact(Nodes& nodes, double dt) {
  frag::ExactSum total;
  apply_axis_contact(nodes, dt, total, nullptr);
  return total.value();
}

void apply_axis_contact(Nodes& nodes, double dt, frag::ExactSum& total, const std::uint8_t* counted) {
  const std::size_t n = nodes.size();
  const I64 nb = static_cast<I64>(num_blocks(n));
#pragma omp parallel if (n > kParallelMin)
  {
    frag::ExactSum work;
#pragma omp for schedule(static) nowait
    for (I64 b = 0; b < nb; ++b) {
    const std::size_t hi = std::min(n, static_cast<std::size_t>(b + 1) * kBlock);
    for (std::size_t i = static_cast<std::size_t>(b) * kBlock; i < hi; ++i) {
      const double r0 = nodes.x_prev[3 * i];
      if (r0 > 0 && !(nodes.x[3 * i] < 0)) continue;
      double& vr = nodes.v[3 * i];
      const double vf = vr;
      vr = r0 > 0 ? -r0 / dt : 0.0;
      nodes.x[3 * i] = 0.0;
      if (!counted || counted[i]) work.add(nodes.mass[i] * (vr - vf) * 0.5 * (vr + nodes.v_prev[3 * i]));
    }
    }
#pragma omp critical(solver_exact_sums)
    total += work;
  }
}

namespace {
// One node against one wall: the normal velocity change dvn (> 0, into the
// body) and Coulomb friction with it; v is updated, the works are added.
inline void wall_contact_node(double* v, const double* vp, double m, const RigidWall& w, double dvn,
                              frag::ExactSum& wn, frag::ExactSum& wf) {
  const double* n = w.normal.data();
  double va[3];
  for (int k = 0; k < 3; ++k) va[k] = v[k] - dvn * n[k];
  double vt[3];
  const double van = va[0] * n[0] + va[1] * n[1] + va[2] * n[2];
  for (int k = 0; k < 3; ++k) vt[k] = va[k] - van * n[k];
  const double st = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
  const double limit = w.friction * dvn;
  const double cut = st <= limit ? 1.0 : (st > 0 ? limit / st : 0.0);  // 1: sticks
  double vf[3];
  for (int k = 0; k < 3; ++k) vf[k] = va[k] - cut * vt[k];
  // Works over the step with the final velocity (their sum is the whole
  // reaction's m (v_final - v_free) . (v_final + v_prev) / 2).
  for (int k = 0; k < 3; ++k) {
    wn.add(m * (va[k] - v[k]) * 0.5 * (vf[k] + vp[k]));
    wf.add(m * (vf[k] - va[k]) * 0.5 * (vf[k] + vp[k]));
  }
  for (int k = 0; k < 3; ++k) v[k] = vf[k];
}
}  // namespace

WallWork apply_wall_contact(Nodes& nodes, const std::vector<RigidWall>& walls, double dt) {
  WallWork total;
  if (walls.empty()) return total;
  frag::ExactSum normal, friction;
  apply_wall_contact(nodes, walls, dt, normal, friction, nullptr);
  total.normal = normal.value();
  total.friction = friction.value();
  return total;
}

void apply_wall_contact(Nodes& nodes, const std::vector<RigidWall>& walls, double dt, frag::ExactSum& normal,
                        frag::ExactSum& friction, const std::uint8_t* counted) {
  if (walls.empty()) return;
  if (dt == 0) {
    // Set-up: the wall's nodes that move into it.
    frag::ExactSum skip_n, skip_f;  // the works of the nodes another rank counts
    for (const auto& w : walls)
      for (auto i : w.nodes) {
        const auto k = static_cast<std::size_t>(i);
        double* v = &nodes.v[3 * k];
        const double vn = v[0] * w.normal[0] + v[1] * w.normal[1] + v[2] * w.normal[2];
        const bool mine = !counted || counted[k];
        if (vn > 0)
          wall_contact_node(v, &nodes.v_prev[3 * k], nodes.mass[k], w, vn, mine ? normal : skip_n,
                            mine ? friction : skip_f);
      }
    return;
  }
  const std::size_t n = nodes.size();
  const I64 nb = static_cast<I64>(num_blocks(n));
#pragma omp parallel if (n > kParallelMin)
  {
    frag::ExactSum wn, wf, skip_n, skip_f;
#pragma omp for schedule(static) nowait
    for (I64 b = 0; b < nb; ++b) {
    const std::size_t hi = std::min(n, static_cast<std::size_t>(b + 1) * kBlock);
    for (std::size_t i = static_cast<std::size_t>(b) * kBlock; i < hi; ++i) {
      if (!(nodes.mass[i] > 0)) continue;  // a node with no element left
      double* v = &nodes.v[3 * i];
      const double* x = &nodes.x_prev[3 * i];
      const bool mine = !counted || counted[i];
      for (const auto& w : walls) {
        const double* nrm = w.normal.data();
        double g = 0;
        for (int k = 0; k < 3; ++k) g += (x[k] + dt * v[k] - w.point[static_cast<std::size_t>(k)]) * nrm[k];
        if (g > 0)
          wall_contact_node(v, &nodes.v_prev[3 * i], nodes.mass[i], w, g / dt, mine ? wn : skip_n, mine ? wf : skip_f);
      }
    }
    }
#pragma omp critical(solver_exact_sums)
    {
      normal += wn;
      friction += wf;
    }
  }
}

void update_positions(Nodes& nodes, double dt) {
  const I64 n3 = static_cast<I64>(3 * nodes.size());
#pragma omp parallel for schedule(static) if (n3 > 3 * kParallelMin)
  for (I64 k = 0; k < n3; ++k) nodes.x[k] = nodes.x_prev[k] + dt * nodes.v[k];
  // [halo] MPI: x and v of the halo nodes from their owners here, before the element phases (Simulation::try_cycle).
}

// ---------------------------------------------------------------------------
namespace {

// The hex8 kinematics of one element (T = double) or of one element per lane
// (T = Lanes2, Lanes4), the same operations in the same order on every lane: from
// x^(n+1) and v^(n+1/2), D and W at the mid-step geometry (uniform strain),
// b(x^(n+1)) into b (bx[8] by[8] bz[8]), V^(n+1), the length, the smallest
// corner Jacobian and the mid-step volume.
template <class T>
struct Hex8Kinematics {
  T d[6], w[3], b[24];
  T vol, len, jmin, vmid;
};
template <class T>
FRAG_LANES_INLINE void hex8_kinematics(const T* x, const T* y, const T* z, const T* vx, const T* vy, const T* vz, double dt,
                            Hex8Kinematics<T>& k) {
  // Mid-step geometry x^(n+1/2) = x^(n+1) - dt/2 v^(n+1/2).
  T xm[8], ym[8], zm[8], bx[8], by[8], bz[8];
  for (int a = 0; a < 8; ++a) {
    xm[a] = x[a] - 0.5 * dt * vx[a];
    ym[a] = y[a] - 0.5 * dt * vy[a];
    zm[a] = z[a] - 0.5 * dt * vz[a];
  }
  k.vmid = hex8::gradients(xm, ym, zm, bx, by, bz);
  // Velocity gradient L_ij = (1/V) sum_a v_ai b_aj (uniform strain).
  T L[3][3] = {};
  for (int a = 0; a < 8; ++a) {
    L[0][0] += vx[a] * bx[a];
    L[0][1] += vx[a] * by[a];
    L[0][2] += vx[a] * bz[a];
    L[1][0] += vy[a] * bx[a];
    L[1][1] += vy[a] * by[a];
    L[1][2] += vy[a] * bz[a];
    L[2][0] += vz[a] * bx[a];
    L[2][1] += vz[a] * by[a];
    L[2][2] += vz[a] * bz[a];
  }
  const T inv = 1.0 / k.vmid;
  k.d[0] = L[0][0] * inv;
  k.d[1] = L[1][1] * inv;
  k.d[2] = L[2][2] * inv;
  k.d[3] = 0.5 * (L[0][1] + L[1][0]) * inv;
  k.d[4] = 0.5 * (L[1][2] + L[2][1]) * inv;
  k.d[5] = 0.5 * (L[2][0] + L[0][2]) * inv;
  k.w[0] = 0.5 * (L[0][1] - L[1][0]) * inv;
  k.w[1] = 0.5 * (L[1][2] - L[2][1]) * inv;
  k.w[2] = 0.5 * (L[2][0] - L[0][2]) * inv;
  // End-of-step volume and length; b(x^(n+1)) kept for the next cycle's forces.
  k.vol = hex8::gradients(x, y, z, k.b, k.b + 8, k.b + 16);
  k.len = k.vol / hex8::max_face_area(x, y, z);
  k.jmin = hex8::min_corner_jacobian(x, y, z);
}

// Whether every lane passes store_kinematics's checks (x - x == 0: x finite),
// so that the lanes can be stored without them.
template <class V>
FRAG_LANES_INLINE bool kinematics_valid(const Hex8Kinematics<V>& k) {
  const V ws = k.w[0] + k.w[1] + k.w[2];
  const auto m = (k.jmin > 0.0) & (k.vol > 0.0) & (k.vmid > 0.0) & ((k.d[0] - k.d[0]) == 0.0) &
                 ((k.d[1] - k.d[1]) == 0.0) & ((k.d[2] - k.d[2]) == 0.0) & ((k.d[3] - k.d[3]) == 0.0) &
                 ((k.d[4] - k.d[4]) == 0.0) & ((k.d[5] - k.d[5]) == 0.0) & ((ws - ws) == 0.0) &
                 ((k.len - k.len) == 0.0);
  bool ok = true;
  for (int l = 0; l < lanes::width<V>; ++l) ok = ok && m[l] != 0;
  return ok;
}

// Stores element e's kinematics (lane l of k, or k itself for T = double) and,
// with `check`, checks it.
template <class T, bool check = true>
FRAG_LANES_INLINE void store_kinematics(const Hex8Kinematics<T>& k, int l, std::size_t e, Elements& el,
                                        ElementState& next, FirstFailure& ff) {
  double* d = &next.d[6 * e];
  for (int j = 0; j < 6; ++j) d[j] = lanes::lane(k.d[j], l);
  double* w = &el.w[3 * e];
  for (int j = 0; j < 3; ++j) w[j] = lanes::lane(k.w[j], l);
  double* bn = &el.fcorner[24 * e];
  for (int j = 0; j < 24; ++j) bn[j] = lanes::lane(k.b[j], l);
  const double vol = lanes::lane(k.vol, l);
  next.vol[e] = vol;
  next.len[e] = lanes::lane(k.len, l);
  if (!check) return;
  if (!(lanes::lane(k.jmin, l) > 0) || !(vol > 0) || !(lanes::lane(k.vmid, l) > 0))
    ff.add(static_cast<I64>(e), Failure::jacobian);
  else if (!finite6(d) || !std::isfinite(w[0] + w[1] + w[2]) || !std::isfinite(next.len[e]))
    ff.add(static_cast<I64>(e), Failure::non_finite);
}

struct KinematicsArgs {
  const Nodes& nodes;
  Elements& el;
  ElementState& next;
  double dt;
};

// Groups g0 .. g1 of lanes::width<V> elements (as hex8_forces_groups).
template <class V>
FRAG_LANES_INLINE void hex8_kinematics_groups(const KinematicsArgs& a, I64 g0, I64 g1, FirstFailure& ff) {
  constexpr int W = lanes::width<V>;
  const Nodes& nodes = a.nodes;
  Elements& el = a.el;
  const std::size_t ne = el.size();
  for (I64 g = g0; g < g1; ++g) {
    const std::size_t e0 = static_cast<std::size_t>(g) * W;
    if (!lanes_active<V>(el, e0, ne)) {
      for (std::size_t e = e0; e < std::min(ne, e0 + W); ++e) {
        if (el.status[e]) continue;  // converted
        const std::int32_t* cn = &el.conn[8 * e];
        double x[8], y[8], z[8], vx[8], vy[8], vz[8];
        gather(nodes, cn, x, y, z);
        gather_v(nodes, cn, vx, vy, vz);
        Hex8Kinematics<double> k;
        hex8_kinematics(x, y, z, vx, vy, vz, a.dt, k);
        store_kinematics(k, 0, e, el, a.next, ff);
        if (el.skew_thr2 > 0) el.skew_unscreened[e] = hex8::corners_pass_skew_screen(x, y, z, el.skew_thr2) ? 0 : 1;
      }
      continue;
    }
    V x[8], y[8], z[8], vx[8], vy[8], vz[8];
    gather_lanes(nodes.x, el.conn.data(), e0, x, y, z);
    gather_lanes(nodes.v, el.conn.data(), e0, vx, vy, vz);
    Hex8Kinematics<V> k;
    hex8_kinematics(x, y, z, vx, vy, vz, a.dt, k);
    if (el.skew_thr2 > 0) {
      const auto ok = hex8::corners_pass_skew_screen(x, y, z, el.skew_thr2);
      for (int l = 0; l < W; ++l) el.skew_unscreened[e0 + static_cast<std::size_t>(l)] = lanes::lane_set(ok, l) ? 0 : 1;
    }
    if (kinematics_valid(k))
      for (int l = 0; l < W; ++l) store_kinematics<V, false>(k, l, e0 + l, el, a.next, ff);
    else
      for (int l = 0; l < W; ++l) store_kinematics(k, l, e0 + l, el, a.next, ff);
  }
}
void hex8_kinematics_groups2(const KinematicsArgs& a, I64 g0, I64 g1, FirstFailure& ff) {
  hex8_kinematics_groups<Lanes2>(a, g0, g1, ff);
}
#if FRAG_HAVE_AVX2_KERNELS
FRAG_TARGET_AVX2 void hex8_kinematics_groups4(const KinematicsArgs& a, I64 g0, I64 g1, FirstFailure& ff) {
  hex8_kinematics_groups<Lanes4>(a, g0, g1, ff);
}
#endif

}  // namespace

FailureInfo update_kinematics(const Nodes& nodes, Elements& el, ElementState& next, double dt) {
  if (el.kind != ElementKind::hex8) return quad4_kinematics(nodes, el, next, dt);
  const I64 ne = static_cast<I64>(el.size());
  const KinematicsArgs args{nodes, el, next, dt};
  const I64 W = simd_lanes();  // W elements at a time, one per lane (as compute_element_forces)
  const I64 ngroups = (ne + W - 1) / W, nblocks = (ngroups + kGroupBlock - 1) / kGroupBlock;
  FirstFailure first;  // over all threads
#pragma omp parallel if (ne > kParallelMin)
  {
    FirstFailure ff;
#pragma omp for schedule(static)
    for (I64 blk = 0; blk < nblocks; ++blk) {
      const I64 g0 = blk * kGroupBlock, g1 = std::min(ngroups, g0 + kGroupBlock);
#if FRAG_HAVE_AVX2_KERNELS
      if (W == 4) {
        hex8_kinematics_groups4(args, g0, g1, ff);
        continue;
      }
#endif
      hex8_kinematics_groups2(args, g0, g1, ff);
    }
#pragma omp critical(solver_kinematics_failure)
    first.add(ff.element, ff.reason);
  }
  return first.info();
}

// ---------------------------------------------------------------------------
namespace {

// The material point physics of update_materials, written once for T =
// double (one point) and for T = Lanes2 / Lanes4 (one point per lane, the same
// IEEE operations: solver/simd.h): bulk viscosity, burn, the Jaumann rotation
// and elastic trial, the yield check, the energy equation with the EOS, the
// sound speed, and the checks; the radial return too (strength.h
// deviatoric_return: its iterations run while any lane's do; a group whose
// points cannot yield costs the check only). One lane at a time: the
// transcendentals, the damage of the points that flowed, and the whole update
// of a material without the trial (no G or no step).
struct PointArgs {
  const MaterialModel& mm;
  Elements& el;
  const ElementState& cur;
  ElementState& next;
  frag::mat::ViscosityParams vp;
  double t_new, dt, G;
  bool explosive, strength, trials, damage_on;
};

// The W = simd::width<T> elements e[0 .. W) of a group; `run`: they are
// consecutive (e[l] = e[0] + l), so that a field of one value per element is
// one (unaligned) load.
template <class T>
struct Group {
  std::size_t e[lanes::width<T>];
  bool run;
  FRAG_LANES_INLINE T get(const std::vector<double>& a) const {
    if constexpr (std::is_same_v<T, double>) {
      return a[e[0]];
    } else {
      T v;
      if (run) {
        std::memcpy(&v, &a[e[0]], sizeof v);
      } else {
        for (int l = 0; l < lanes::width<T>; ++l) v[l] = a[e[l]];
      }
      return v;
    }
  }
  FRAG_LANES_INLINE void put(std::vector<double>& a, T v) const {
    if constexpr (std::is_same_v<T, double>) {
      a[e[0]] = v;
    } else if (run) {
      std::memcpy(&a[e[0]], &v, sizeof v);
    } else {
      for (int l = 0; l < lanes::width<T>; ++l) a[e[l]] = v[l];
    }
  }
  // n values per element of a record of n per element (k = 0 .. n), and back.
  FRAG_LANES_INLINE void get(const std::vector<double>& rec, int n, T* out) const {
    const double* p[lanes::width<T>];
    for (int l = 0; l < lanes::width<T>; ++l) p[l] = &rec[static_cast<std::size_t>(n) * e[l]];
    for (int k = 0; k < n; ++k) {
      if constexpr (std::is_same_v<T, double>)
        out[k] = p[0][k];
      else
        out[k] = make_lanes<T>(p, static_cast<std::size_t>(k));
    }
  }
  FRAG_LANES_INLINE void put(std::vector<double>& rec, int n, const T* in) const {
    for (int l = 0; l < lanes::width<T>; ++l)
      for (int k = 0; k < n; ++k) rec[static_cast<std::size_t>(n) * e[l] + k] = lanes::lane(in[k], l);
  }
  static FRAG_LANES_INLINE void set(T& v, int l, double x) {
    if constexpr (std::is_same_v<T, double>)
      v = x;
    else
      v[l] = x;
  }
};

template <class T>
FRAG_LANES_INLINE auto finite(T x) {
  return x - x == 0.0;  // false for an infinity and a NaN
}

template <class T>
FRAG_LANES_INLINE void material_points(const PointArgs& a, const Group<T>& g, FirstFailure& ff) {
  constexpr int W = lanes::width<T>;
  using Grp = Group<T>;
  const MaterialModel& mm = a.mm;
  const Elements& el = a.el;
  const ElementState& cur = a.cur;
  ElementState& next = a.next;
  const T m = g.get(el.mass);
  const T vo = g.get(cur.vol), vn = g.get(next.vol);
  const T rho_o = m / vo, rho = m / vn;
  T d[6];
  g.get(next.d, 6, d);
  const T trd = d[0] + d[1] + d[2];
  const T len = g.get(next.len);
  // Artificial bulk viscosity (compression only), with the longitudinal speed of t^n.
  const T q = frag::mat::bulk_viscosity(a.vp, rho, len, g.get(cur.c), trd);
  // Programmed burn: F never decreases; the chemical energy of the newly
  // burnt fraction, (F - F_old) E0 V0, is released into e.
  T F = g.get(cur.hist.burn_fraction);
  T release{};
  if (a.explosive) {
    const T fo = F;
    const T fn = frag::mat::burn_fraction(mm.burn, a.t_new, g.get(cur.hist.lighting_time), len, mm.eos.rho0 / rho);
    F = lanes::max(fo, fn);
    release = (F - fo) * mm.eos.E0 * g.get(el.vol0);
  }
  g.put(next.hist.burn_fraction, F);
  // Deviatoric stress: Jaumann rotation, elastic trial, JC radial return, heating.
  T s[6];
  T eps_p = g.get(cur.hist.eps_p), rate{}, temp = g.get(cur.hist.temperature);
  T dev_work{};  // per unit volume [J/m^3]
  // Lane l of the point arrays as doubles, and back.
  auto lane_of = [&](const T* v, int n, int l, double* out) __attribute__((always_inline)) {
    for (int k = 0; k < n; ++k) out[k] = lanes::lane(v[k], l);
  };
  if (a.trials) {
    T w[3], s_rot[6];
    g.get(el.w, 3, w);
    g.get(cur.s, 6, s);
    frag::mat::deviatoric_trial(a.G, a.dt, d, w, s, s_rot);
    // Yield check and radial return, all lanes at once (lanes that cannot
    // yield cost the check only).
    dev_work = frag::mat::deviatoric_return(mm.strength, a.dt, d, rho, s_rot, s, eps_p, rate, temp).dev_work;
    frag::mat::deviatoric_rotate_last(w, a.dt, s);
  } else if (a.strength) {  // no shear modulus or no step: update_deviatoric_point, one point at a time
    g.get(cur.s, 6, s);
    for (int l = 0; l < W; ++l) {
      double dl[6], sl[6];
      lane_of(d, 6, l, dl);
      lane_of(s, 6, l, sl);
      double ep = lanes::lane(eps_p, l), rt = 0.0, tp = lanes::lane(temp, l);
      const double dw = frag::mat::update_deviatoric_point(mm.strength, a.dt, dl, &el.w[3 * g.e[l]], lanes::lane(rho, l),
                                                           sl, ep, rt, tp)
                            .dev_work;
      for (int k = 0; k < 6; ++k) Grp::set(s[k], l, sl[k]);
      Grp::set(eps_p, l, ep);
      Grp::set(rate, l, rt);
      Grp::set(temp, l, tp);
      Grp::set(dev_work, l, dw);
    }
  } else {
    for (int k = 0; k < 6; ++k) s[k] = T{};
  }
  g.put(next.s, 6, s);
  g.put(next.hist.eps_p, eps_p);
  g.put(next.hist.eps_p_rate, rate);
  g.put(next.hist.temperature, temp);
  // Energy equation with the pressure time-centred and implicit (eos.h).
  // For JWL the products' energy includes the not yet released part
  // (1 - F) E0/rho0, constant over the step, so that F P_JWL is
  // LS-DYNA's programmed-burn pressure while e holds released energy only.
  const T unrel = a.explosive ? (1.0 - F) * mm.unreleased_e : T{};
  const auto es = frag::mat::update_energy_lanes(mm.eos, g.get(cur.e) + release / m + unrel, g.get(cur.p), rho_o,
                                                 rho, q, dev_work, F, rho);
  const T en = es.e - unrel;
  g.put(next.e, en);
  g.put(next.p, es.p);
  g.put(next.q, q);
  g.put(a.el.release, release);
  g.put(a.el.qwork, -q * (vn - vo));
  const T c2 = frag::mat::longitudinal_sound_speed2(es.c2, a.G, rho);  // bulk c2 at (rho, e + unreleased)
  const T c = lanes::sqrt(c2);
  g.put(next.c, c);
  // Johnson-Cook damage (5) from this step's plastic increment, with the
  // fracture strain (4) at the end-of-step pressure and stress.
  T damage = g.get(cur.hist.damage);
  if (a.damage_on && lanes::any(rate > 0.0)) {
    for (int l = 0; l < W; ++l) {
      const double rt = lanes::lane(rate, l);
      if (!(rt > 0)) continue;
      double sl[6];
      lane_of(s, 6, l, sl);
      const double triax = frag::mat::jc_triaxiality(mm.damage, lanes::lane(es.p, l), frag::mat::von_mises6(sl));
      const double eps_f = frag::mat::jc_fracture_strain(mm.damage, triax, rt, lanes::lane(temp, l));
      Grp::set(damage, l,
             lanes::lane(damage, l) +
                 frag::mat::jc_damage_increment(mm.damage, rt * a.dt, cur.hist.fracture_factor[g.e[l]], eps_f));
    }
  }
  g.put(next.hist.damage, damage);
  auto ok = finite(es.p) & finite(en) & finite(q) & finite(c) & finite(eps_p) & finite(rate) & finite(temp);
  for (int k = 0; k < 6; ++k) ok = ok & finite(s[k]);
  for (int l = 0; l < W; ++l)
    if (!lanes::lane_set(ok, l)) ff.add(static_cast<I64>(g.e[l]), Failure::non_finite);
}

// One point of the material loop: a converted element is frozen at its
// conversion state.
FRAG_LANES_INLINE void material_point(const PointArgs& a, std::size_t e, FirstFailure& ff) {
  if (a.el.status[e]) {
    a.el.release[e] = 0;
    a.el.qwork[e] = 0;
    return;
  }
  material_points<double>(a, Group<double>{{e}, true}, ff);
}

// The points list[j] of the groups g0 .. g1 of lanes::width<V> points (of
// n): one per lane where a group's elements are all active, else one at a time.
template <class V>
FRAG_LANES_INLINE void material_groups(const PointArgs& a, const std::int32_t* list, I64 n, I64 g0, I64 g1,
                                       FirstFailure& ff) {
  constexpr int W = lanes::width<V>;
  for (I64 grp = g0; grp < g1; ++grp) {
    const I64 j0 = grp * W;
    Group<V> g;
    bool full = j0 + W <= n;
    for (int l = 0; l < W && full; ++l) {
      g.e[l] = static_cast<std::size_t>(list[j0 + l]);
      full = a.el.status[g.e[l]] == 0;
    }
    if (!full) {
      for (I64 j = j0; j < std::min(n, j0 + W); ++j) material_point(a, static_cast<std::size_t>(list[j]), ff);
      continue;
    }
    g.run = g.e[W - 1] == g.e[0] + (W - 1);
    for (int l = 1; l < W && g.run; ++l) g.run = g.e[l] == g.e[0] + static_cast<std::size_t>(l);
    material_points<V>(a, g, ff);
  }
}
void material_groups2(const PointArgs& a, const std::int32_t* list, I64 n, I64 g0, I64 g1, FirstFailure& ff) {
  material_groups<Lanes2>(a, list, n, g0, g1, ff);
}
#if FRAG_HAVE_AVX2_KERNELS
FRAG_TARGET_AVX2 void material_groups4(const PointArgs& a, const std::int32_t* list, I64 n, I64 g0, I64 g1,
                                       FirstFailure& ff) {
  material_groups<Lanes4>(a, list, n, g0, g1, ff);
}
#endif

// Groups of lanes per block of the material loop. The blocks go to the
// threads in turn (static, 1), so that the points that yield, which lie
// together in a material's list, are shared out.
constexpr I64 kMaterialBlock = 16;

}  // namespace

FailureInfo update_materials(const Params& prm, const std::vector<MaterialModel>& models,
                             const MaterialGroups& groups, Elements& el, const ElementState& cur,
                             ElementState& next, double t_new, double dt) {
  FirstFailure first;  // over all threads
  const int W = simd_lanes();
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const MaterialModel& mm = models[mi];
    const std::vector<std::int32_t>& list = groups.elems[mi];
    const I64 n = static_cast<I64>(list.size());
    const bool strength = mm.has_strength && prm.strength;
    const double G = strength ? mm.strength.shear_modulus : 0.0;
    const PointArgs args{mm,
                         el,
                         cur,
                         next,
                         frag::mat::ViscosityParams{prm.q_linear, prm.q_quadratic},
                         t_new,
                         dt,
                         G,
                         mm.explosive,
                         strength,
                         strength && G > 0.0 && dt > 0.0,
                         prm.fracture.enabled && mm.damage.enabled && strength};
    const I64 ngroups = (n + W - 1) / W;
    const I64 nblocks = (ngroups + kMaterialBlock - 1) / kMaterialBlock;
#pragma omp parallel if (n > kParallelMin)
    {
      FirstFailure ff;
      // Contiguous halves of the blocks, not blocks dealt in turn: each thread streams its own
      // range (box, 2 threads: materials 66 -> 54 ns per element-cycle; same result, bit for bit).
#pragma omp for schedule(static)
      for (I64 b = 0; b < nblocks; ++b) {
        const I64 g0 = b * kMaterialBlock, g1 = std::min(ngroups, g0 + kMaterialBlock);
#if FRAG_HAVE_AVX2_KERNELS
        if (W == 4)
          material_groups4(args, list.data(), n, g0, g1, ff);
        else
#endif
          material_groups2(args, list.data(), n, g0, g1, ff);
      }
#pragma omp critical(solver_materials_failure)
      first.add(ff.element, ff.reason);
    }
  }
  return first.info();
}

// ---------------------------------------------------------------------------
StableDt compute_stable_dt(const Params& prm, const std::vector<MaterialModel>& models, const Elements& el,
                           const ElementState& st, double t, double horizon) {
  const std::size_t ne = el.size();
  const I64 nb = static_cast<I64>(num_blocks(ne));
  const frag::mat::ViscosityParams vp{prm.q_linear, prm.q_quadratic};
  StableDt best{std::numeric_limits<double>::infinity(), -1};
#pragma omp parallel if (ne > kParallelMin)
  {
    StableDt mine{std::numeric_limits<double>::infinity(), -1};
#pragma omp for schedule(static)
    for (I64 b = 0; b < nb; ++b) {
      const std::size_t hi = std::min(ne, static_cast<std::size_t>(b + 1) * kBlock);
      for (std::size_t e = static_cast<std::size_t>(b) * kBlock; e < hi; ++e) {
        if (el.status[e]) continue;  // converted
        const double* d = &st.d[6 * e];
        const double trd = d[0] + d[1] + d[2];
        const double l = st.len[e], c = st.c[e];
        double dte = l / frag::mat::effective_wave_speed(vp, c, l, trd);
        const MaterialModel& mm = models[static_cast<std::size_t>(el.material[e])];
        if (mm.explosive && prm.burn_step > 0 && st.hist.burn_fraction[e] < 1.0 &&
            st.hist.lighting_time[e] < t + horizon)
          dte = std::min(dte, prm.burn_step * mm.burn.spread * l / (mm.burn.D * prm.dt_factor));
        if (dte < mine.dt || (dte == mine.dt && static_cast<I64>(e) < mine.element)) {
          mine.dt = dte;
          mine.element = static_cast<I64>(e);
        }
      }
    }
#pragma omp critical(solver_stable_dt)
    if (mine.dt < best.dt || (mine.dt == best.dt && mine.element < best.element && mine.element >= 0)) best = mine;
  }
  // [halo] MPI: the global minimum of dt, with the element of lowest mesh row (Simulation::stable_dt).
  return best;
}

// ---------------------------------------------------------------------------
CycleAccumulators energy_accumulators(const Nodes& nodes, const Elements& el, const ElementState& st,
                                      const std::uint8_t* nodes_counted, const std::uint8_t* elements_counted) {
  // Each term exactly (frag/exact_sum.h): the same for any thread count,
  // block size or partition of the elements and nodes.
  frag::ExactSum internal, hourglass, viscous, released, kinetic;
  const std::size_t ne = el.size(), nn = nodes.size();
  const I64 ne64 = static_cast<I64>(ne), nn64 = static_cast<I64>(nn);
#pragma omp parallel if (ne + nn > kParallelMin)
  {
    frag::ExactSum ie, hg, qw, rel, ke;
#pragma omp for schedule(static) nowait
    for (I64 e = 0; e < ne64; ++e) {
      if (elements_counted && !elements_counted[e]) continue;  // a ghost: its owner counts it
      if (!el.status[e]) ie.add(el.mass[e] * st.e[e]);  // a converted element's energy is its particle's
      hg.add(el.hg_power[e]);
      qw.add(el.qwork[e]);
      rel.add(el.release[e]);
    }
#pragma omp for schedule(static) nowait
    for (I64 i = 0; i < nn64; ++i) {
      if (nodes_counted && !nodes_counted[i]) continue;
      const double* v = &nodes.v[3 * i];
      ke.add(0.5 * nodes.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
#pragma omp critical(solver_exact_sums)
    {
      internal += ie;
      hourglass += hg;
      viscous += qw;
      released += rel;
      kinetic += ke;
    }
  }
  return {internal, hourglass, viscous, released, kinetic};
}

CycleSums cycle_sums(const CycleAccumulators& a, double dt_avg) {
  CycleSums out;
  out.internal = a.internal.value();
  out.hourglass = a.hourglass.value() * dt_avg;
  out.viscous = a.viscous.value();
  out.released = a.released.value();
  out.kinetic = a.kinetic.value();
  return out;
}

CycleSums sum_energies(const Nodes& nodes, const Elements& el, const ElementState& st, double dt_avg) {
  // A distributed run merges the ranks' accumulators before cycle_sums (Simulation::refresh_energy).
  return cycle_sums(energy_accumulators(nodes, el, st), dt_avg);
}

}  // namespace frag::solver
