#pragma once
// Element math of the 8-node hexahedron with one-point quadrature.
//
// Node order is VTK's (frag/mesh.h): natural coordinates (xi, eta, zeta) of
// the nodes 0..7 are (-,-,-) (+,-,-) (+,+,-) (-,+,-) (-,-,+) (+,-,+) (+,+,+) (-,+,+).
//
// Preconditions: coordinates of the 8 nodes as three arrays x[8], y[8], z[8]
// (one element, gathered by the caller). No allocation, no state.
//
// The kernels the cycle runs for every element (gradients, hourglass shapes,
// corner Jacobians, face areas) are templates on the number type T: double
// for one element, or lanes.h's Lanes2 or Lanes4 (one element per lane; the same
// IEEE operations in the same order on each lane, so the results are those of
// the double version bit for bit).
//
// References: D.P. Flanagan, T. Belytschko, "A uniform strain hexahedron and
// quadrilateral with orthogonal hourglass control", IJNME 17 (1981) 679-706
// (FB below): the uniform-strain gradient B_aj = dV/dx_aj (their eq. 79), the
// volume V = (1/3) sum_a x_a . b_a, and the hourglass shape vectors gamma (eq. 55).
#include <cmath>

#include "solver/lanes.h"

namespace frag::solver::hex8 {

// Which node plays each role of node 0 in FB's formula for node k's gradient:
// the orientation-preserving symmetries of the cube that move node 0 to node k.
inline constexpr int kRole[8][8] = {
    {0, 1, 2, 3, 4, 5, 6, 7}, {1, 2, 3, 0, 5, 6, 7, 4}, {2, 3, 0, 1, 6, 7, 4, 5}, {3, 0, 1, 2, 7, 4, 5, 6},
    {4, 7, 6, 5, 0, 3, 2, 1}, {5, 4, 7, 6, 1, 0, 3, 2}, {6, 5, 4, 7, 2, 1, 0, 3}, {7, 6, 5, 4, 3, 2, 1, 0},
};

// FB eq. (79) for node 0 with role permutation r: dV/dx_0 from the y and z
// coordinates (the other components by cyclic exchange of x, y, z). The role
// table is a template argument so that every index is a constant.
template <int K, class T>
FRAG_LANES_INLINE T fb_term(const T* y, const T* z) {
  constexpr int r1 = kRole[K][1], r2 = kRole[K][2], r3 = kRole[K][3], r4 = kRole[K][4], r5 = kRole[K][5],
                r7 = kRole[K][7];
  const T y1 = y[r1], y2 = y[r2], y3 = y[r3], y4 = y[r4], y5 = y[r5], y7 = y[r7];
  const T z1 = z[r1], z2 = z[r2], z3 = z[r3], z4 = z[r4], z5 = z[r5], z7 = z[r7];
  return (y1 * ((z5 - z2) - (z3 - z4)) + y2 * (z1 - z3) + y3 * ((z2 - z7) - (z4 - z1)) +
          y4 * ((z7 - z5) - (z1 - z3)) + y5 * (z4 - z1) + y7 * (z3 - z4)) *
         (1.0 / 12.0);
}

template <int K, class T>
FRAG_LANES_INLINE void fb_node(const T* x, const T* y, const T* z, T* bx, T* by, T* bz) {
  bx[K] = fb_term<K>(y, z);
  by[K] = fb_term<K>(z, x);
  bz[K] = fb_term<K>(x, y);
}

// Uniform-strain gradients b_a = dV/dx_a (b = the integral of grad N_a over
// the element) and the exact volume of the trilinear hexahedron. Returns V.
// The coordinates are copied first, so that the outputs may alias nothing
// the compiler has to reload (they may be any memory, the inputs included).
template <class T>
FRAG_LANES_INLINE T gradients(const T* xi, const T* yi, const T* zi, T* bx, T* by, T* bz) {
  T x[8], y[8], z[8], gx[8], gy[8], gz[8];
  for (int k = 0; k < 8; ++k) {
    x[k] = xi[k];
    y[k] = yi[k];
    z[k] = zi[k];
  }
  fb_node<0>(x, y, z, gx, gy, gz);
  fb_node<1>(x, y, z, gx, gy, gz);
  fb_node<2>(x, y, z, gx, gy, gz);
  fb_node<3>(x, y, z, gx, gy, gz);
  fb_node<4>(x, y, z, gx, gy, gz);
  fb_node<5>(x, y, z, gx, gy, gz);
  fb_node<6>(x, y, z, gx, gy, gz);
  fb_node<7>(x, y, z, gx, gy, gz);
  T v{};  // V = sum_a x_a bx_a (V is homogeneous of degree one in the x coordinates)
  for (int k = 0; k < 8; ++k) v += x[k] * gx[k];
  for (int k = 0; k < 8; ++k) {
    bx[k] = gx[k];
    by[k] = gy[k];
    bz[k] = gz[k];
  }
  return v;
}

// Hourglass base vectors h_alpha at the nodes: eta zeta, zeta xi, xi eta, xi eta zeta.
inline constexpr double kHourglassBase[4][8] = {
    {1, 1, -1, -1, -1, -1, 1, 1},
    {1, -1, -1, 1, -1, 1, 1, -1},
    {1, -1, 1, -1, 1, -1, 1, -1},
    {-1, 1, -1, 1, 1, -1, 1, -1},
};

// FB hourglass shape vectors gamma_alpha = h_alpha - (1/V) sum_j (h_alpha . x_j) b_j:
// orthogonal to every linear velocity field, so the hourglass forces do no
// work on a uniform strain rate or a rigid motion.
template <class T>
FRAG_LANES_INLINE void hourglass_shapes(const T* x, const T* y, const T* z, const T* bx, const T* by, const T* bz, T vol,
                             T gamma[4][8]) {
  const T inv = 1.0 / vol;
  for (int a = 0; a < 4; ++a) {
    const double* h = kHourglassBase[a];
    T hx{}, hy{}, hz{};
    for (int k = 0; k < 8; ++k) {
      hx += h[k] * x[k];
      hy += h[k] * y[k];
      hz += h[k] * z[k];
    }
    hx *= inv;
    hy *= inv;
    hz *= inv;
    for (int k = 0; k < 8; ++k) gamma[a][k] = h[k] - (hx * bx[k] + hy * by[k] + hz * bz[k]);
  }
}

// Neighbours of each node along xi, eta, zeta, and the sign that turns the
// corner's triple product into the sign of det(J) there.
inline constexpr int kCornerNb[8][3] = {{1, 3, 4}, {0, 2, 5}, {3, 1, 6}, {2, 0, 7},
                                         {5, 7, 0}, {4, 6, 1}, {7, 5, 2}, {6, 4, 3}};
inline constexpr double kCornerSign[8] = {1, -1, 1, -1, -1, 1, -1, 1};

// The three edges at corner k (to its neighbours kCornerNb[k]) and their signed
// triple product, positive for a valid element [m^3].
template <class T = double>
struct CornerEdges {
  T a[3], b[3], c[3];
  T det;
};
template <class T>
FRAG_LANES_INLINE CornerEdges<T> corner_edges(const T* x, const T* y, const T* z, int k) {
  const int ia = kCornerNb[k][0], ib = kCornerNb[k][1], ic = kCornerNb[k][2];
  CornerEdges<T> e{{x[ia] - x[k], y[ia] - y[k], z[ia] - z[k]},
                   {x[ib] - x[k], y[ib] - y[k], z[ib] - z[k]},
                   {x[ic] - x[k], y[ic] - y[k], z[ic] - z[k]},
                   T{}};
  e.det = kCornerSign[k] * (e.a[0] * (e.b[1] * e.c[2] - e.b[2] * e.c[1]) - e.a[1] * (e.b[0] * e.c[2] - e.b[2] * e.c[0]) +
                            e.a[2] * (e.b[0] * e.c[1] - e.b[1] * e.c[0]));
  return e;
}

// Smallest corner Jacobian (in units of volume: the triple product of the
// three edges at the corner, positive for a valid element).
template <class T>
FRAG_LANES_INLINE T min_corner_jacobian(const T* x, const T* y, const T* z) {
  T m = lanes::splat<T>(INFINITY);
  for (int k = 0; k < 8; ++k) {
    const T j = corner_edges(x, y, z, k).det;
    m = lanes::select_less(j, m);  // j < m ? j : m
  }
  return m;
}

// A corner's product of its three squared edge lengths, and its scaled
// Jacobian from it: det / sqrt(product), -1 for a collapsed corner.
inline double corner_edge_product(const CornerEdges<double>& e) {
  auto n2 = [](const double* v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; };
  return n2(e.a) * n2(e.b) * n2(e.c);
}
inline double corner_scaled_jacobian(const CornerEdges<double>& e, double product) {
  const double l = std::sqrt(product);
  return l > 0 ? e.det / l : -1.0;
}

// Smallest scaled corner Jacobian (the corner's triple product over the
// product of its three edge lengths): 1 for a right-angled corner, 0 for a
// flat one, negative for an inverted one [-].
inline double min_scaled_jacobian(const double* x, const double* y, const double* z) {
  double m = INFINITY;
  for (int k = 0; k < 8; ++k) {
    const CornerEdges<double> e = corner_edges(x, y, z, k);
    const double j = corner_scaled_jacobian(e, corner_edge_product(e));
    m = j < m ? j : m;
  }
  return m;
}

// min_scaled_jacobian(x, y, z) >= thr, for thr > 0, without the square root
// and the division at corners that pass by a wide margin: a corner whose
// det > 0 and det^2 >= thr^2 (1 + 1e-12) |a|^2 |b|^2 |c|^2 has, in floating
// point, det / sqrt(|a|^2 |b|^2 |c|^2) >= thr (the margin covers the
// roundings of both forms, about 10 units in the last place, by 1e-12);
// every other corner is computed as min_scaled_jacobian computes it. The
// same answer in every case, NaN corners included (the minimum skips them).
inline bool min_scaled_jacobian_at_least(const double* x, const double* y, const double* z, double thr) {
  const double thr2 = thr * thr * (1.0 + 1e-12);
  for (int k = 0; k < 8; ++k) {
    const CornerEdges<double> e = corner_edges(x, y, z, k);
    const double p = corner_edge_product(e);
    if (e.det > 0 && p > 0 && e.det * e.det >= thr2 * p) continue;
    if (corner_scaled_jacobian(e, p) < thr) return false;
  }
  return true;
}

// Lane by lane: whether every corner passes min_scaled_jacobian_at_least's
// wide-margin test, det > 0, p > 0 and det^2 >= thr2 p, with the same
// operations (so the same bits) as the scalar test. Where it holds, the
// element's smallest scaled Jacobian is at least thr (thr2 = thr^2 (1 + 1e-12));
// where it does not, min_scaled_jacobian_at_least must decide.
template <class T>
FRAG_LANES_INLINE auto corners_pass_skew_screen(const T* x, const T* y, const T* z, double thr2) {
  namespace s = frag::mat::simd;
  const T t2 = s::splat<T>(thr2), zero = s::splat<T>(0.0);
  auto ok = zero <= zero;  // all set
  for (int k = 0; k < 8; ++k) {
    const CornerEdges<T> e = corner_edges(x, y, z, k);
    const T na = e.a[0] * e.a[0] + e.a[1] * e.a[1] + e.a[2] * e.a[2];
    const T nb = e.b[0] * e.b[0] + e.b[1] * e.b[1] + e.b[2] * e.b[2];
    const T nc = e.c[0] * e.c[0] + e.c[1] * e.c[1] + e.c[2] * e.c[2];
    const T p = na * nb * nc;  // corner_edge_product's order
    ok = s::mand(ok, s::mand(s::mand(e.det > zero, p > zero), e.det * e.det >= t2 * p));
  }
  return ok;
}

// Edge aspect ratio: longest of the 12 edges over the shortest [-] (inf for a collapsed edge).
inline double edge_aspect_ratio(const double* x, const double* y, const double* z) {
  double lo = INFINITY, hi = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 3; ++j) {
      const int a = kCornerNb[k][j];
      if (a < k) continue;  // each edge once
      const double dx = x[a] - x[k], dy = y[a] - y[k], dz = z[a] - z[k];
      const double l2 = dx * dx + dy * dy + dz * dz;
      lo = l2 < lo ? l2 : lo;
      hi = l2 > hi ? l2 : hi;
    }
  return lo > 0 ? std::sqrt(hi / lo) : INFINITY;
}

// The six faces (any winding; used for areas only).
inline constexpr int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                      {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// Largest face area (half the cross product of the face diagonals).
template <class T>
FRAG_LANES_INLINE T max_face_area(const T* x, const T* y, const T* z) {
  T m2{};
  for (const auto& f : kFaces) {
    const T ax = x[f[2]] - x[f[0]], ay = y[f[2]] - y[f[0]], az = z[f[2]] - z[f[0]];
    const T bx_ = x[f[3]] - x[f[1]], by_ = y[f[3]] - y[f[1]], bz_ = z[f[3]] - z[f[1]];
    const T cx = ay * bz_ - az * by_, cy = az * bx_ - ax * bz_, cz = ax * by_ - ay * bx_;
    const T a2 = cx * cx + cy * cy + cz * cz;
    m2 = lanes::select_greater(a2, m2);  // a2 > m2 ? a2 : m2
  }
  return 0.5 * lanes::sqrt(m2);
}

}  // namespace frag::solver::hex8
