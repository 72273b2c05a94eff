#pragma once
// Cubic-spline (M4) smoothing kernel of Monaghan & Lattanzio (1985), in 1, 2
// and 3 dimensions, with its radial derivative.
//   q = r / h,  support r < 2h,
//   W(r, h) = sigma_d / h^d * { 1 - 3/2 q^2 + 3/4 q^3    0 <= q < 1
//                             { 1/4 (2 - q)^3            1 <= q < 2
//                             { 0                        q >= 2
//   sigma_1 = 2/3, sigma_2 = 10 / (7 pi), sigma_3 = 1 / pi  (so that the
//   integral of W over space is 1).
//   dW/dr = sigma_d / h^(d+1) * { -3 q + 9/4 q^2   0 <= q < 1
//                               { -3/4 (2 - q)^2   1 <= q < 2
// The gradient with respect to particle i of W(|x_i - x_j|, h) is
//   grad_i W = dW/dr (x_i - x_j) / r.
#include <numbers>

namespace frag::sph {

// Normalisation sigma_d of the cubic spline in dim = 1, 2, 3 dimensions [-].
inline double kernel_sigma(int dim) {
  return dim == 1 ? 2.0 / 3.0 : dim == 2 ? 10.0 / (7.0 * std::numbers::pi) : 1.0 / std::numbers::pi;
}

// h^-d [m^-d].
inline double inv_h_pow(double h, int dim) {
  const double ih = 1.0 / h;
  return dim == 1 ? ih : dim == 2 ? ih * ih : ih * ih * ih;
}

// Dimensionless shape f(q) with W = sigma_d h^-d f(q) [-].
inline double kernel_shape(double q) {
  if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
  if (q < 2.0) {
    const double t = 2.0 - q;
    return 0.25 * t * t * t;
  }
  return 0.0;
}

// Dimensionless derivative df/dq [-].
inline double kernel_shape_derivative(double q) {
  if (q < 1.0) return -3.0 * q + 2.25 * q * q;
  if (q < 2.0) {
    const double t = 2.0 - q;
    return -0.75 * t * t;
  }
  return 0.0;
}

// W(r, h) [m^-dim]: r distance [m], h smoothing length [m].
inline double kernel_w(double r, double h, int dim) {
  return kernel_sigma(dim) * inv_h_pow(h, dim) * kernel_shape(r / h);
}

// dW/dr (r, h) [m^-(dim+1)].
inline double kernel_dwdr(double r, double h, int dim) {
  return kernel_sigma(dim) * inv_h_pow(h, dim) / h * kernel_shape_derivative(r / h);
}

}  // namespace frag::sph
