// Penalty contact of particles with quadrilateral faces (see sph_contact.h).
#include "solver/sph_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frag::sph {

namespace {

struct FaceHit {
  double gap = 0;
  double xi = 0, eta = 0;
  double n[3] = {0, 0, 0};
  bool on = false;
};

// Projection of x on face (x0..x3) and its bilinear coordinates.
FaceHit project(const double* X[4], const double* x, double r) {
  FaceHit h;
  double c[3], d1[3], d2[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = 0.25 * (X[0][k] + X[1][k] + X[2][k] + X[3][k]);
    d1[k] = X[2][k] - X[0][k];
    d2[k] = X[3][k] - X[1][k];
  }
  double n[3] = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
  const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(nn > 0)) return h;
  for (double& v : n) v /= nn;
  const double d = (x[0] - c[0]) * n[0] + (x[1] - c[1]) * n[1] + (x[2] - c[2]) * n[2];
  if (d < -r || d >= r) return h;
  const double p[3] = {x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2]};
  // Newton on x(xi, eta) = sum N_a X_a, least squares in the plane.
  static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  double xi = 0, eta = 0;
  for (int it = 0; it < 8; ++it) {
    double res[3] = {-p[0], -p[1], -p[2]}, gx[3] = {0, 0, 0}, gy[3] = {0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      const double N = 0.25 * (1 + sx[a] * xi) * (1 + sy[a] * eta);
      const double Nx = 0.25 * sx[a] * (1 + sy[a] * eta), Ny = 0.25 * sy[a] * (1 + sx[a] * xi);
      for (int k = 0; k < 3; ++k) {
        res[k] += N * X[a][k];
        gx[k] += Nx * X[a][k];
        gy[k] += Ny * X[a][k];
      }
    }
    const double a11 = gx[0] * gx[0] + gx[1] * gx[1] + gx[2] * gx[2];
    const double a12 = gx[0] * gy[0] + gx[1] * gy[1] + gx[2] * gy[2];
    const double a22 = gy[0] * gy[0] + gy[1] * gy[1] + gy[2] * gy[2];
    const double b1 = gx[0] * res[0] + gx[1] * res[1] + gx[2] * res[2];
    const double b2 = gy[0] * res[0] + gy[1] * res[1] + gy[2] * res[2];
    const double det = a11 * a22 - a12 * a12;
    if (!(det > 0)) return h;
    const double dxi = (a22 * b1 - a12 * b2) / det, deta = (a11 * b2 - a12 * b1) / det;
    xi -= dxi;
    eta -= deta;
    if (std::abs(dxi) + std::abs(deta) < 1e-13) break;
  }
  if (std::abs(xi) > 1.0 || std::abs(eta) > 1.0) return h;
  h.on = true;
  h.gap = d - r;
  h.xi = xi;
  h.eta = eta;
  for (int k = 0; k < 3; ++k) h.n[k] = n[k];
  return h;
}

}  // namespace

void particle_face_contact(const ContactParams& prm, const ContactParticles& p, const ContactFaces& f, double dt,
                           ContactState& st, std::span<double> particle_force, std::span<double> node_force) {
  const std::int64_t np = static_cast<std::int64_t>(p.mass.size());
  const std::int64_t nf = static_cast<std::int64_t>(f.face_nodes.size() / 4);
  st.face.resize(np);
  st.gap.resize(np);
  st.weights.resize(4 * np);
  st.normal.resize(3 * np);
  static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  // 1. each particle: the face it penetrates most, and its force
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < np; ++i) {
    const double* x = &p.position[3 * i];
    const double r = p.radius[i];
    std::int64_t best = -1;
    FaceHit hb;
    for (std::int64_t e = 0; e < nf; ++e) {
      const double* X[4];
      bool in_box = true;
      for (int a = 0; a < 4; ++a) X[a] = &f.node_position[3 * f.face_nodes[4 * e + a]];
      for (int k = 0; k < 3 && in_box; ++k) {
        const double lo = std::min({X[0][k], X[1][k], X[2][k], X[3][k]}) - r;
        const double hi = std::max({X[0][k], X[1][k], X[2][k], X[3][k]}) + r;
        in_box = x[k] >= lo && x[k] <= hi;
      }
      if (!in_box) continue;
      const FaceHit h = project(X, x, r);
      if (h.on && h.gap < 0.0 && (best < 0 || h.gap < hb.gap)) {
        best = e;
        hb = h;
      }
    }
    st.face[i] = best;
    st.gap[i] = best >= 0 ? hb.gap : 0.0;
    for (int a = 0; a < 4; ++a)
      st.weights[4 * i + a] = best >= 0 ? 0.25 * (1 + sx[a] * hb.xi) * (1 + sy[a] * hb.eta) : 0.0;
    for (int k = 0; k < 3; ++k) st.normal[3 * i + k] = hb.n[k];
  }
  // 2. forces, reactions added in particle order (thread-count independent)
  st.contacts = 0;
  for (std::int64_t i = 0; i < np; ++i) {
    const std::int64_t e = st.face[i];
    if (e < 0) continue;
    ++st.contacts;
    double mf = 0;
    bool fixed = false;
    for (int a = 0; a < 4; ++a) {
      const double m = f.node_mass[f.face_nodes[4 * e + a]];
      fixed = fixed || !(m > 0) || std::isinf(m);
      mf += m;
    }
    const double mi = p.mass[i];
    const double mstar = fixed ? mi : mi * mf / (mi + mf);
    const double k = prm.penalty_scale * mstar / (dt * dt);
    const double fmag = -k * st.gap[i];
    for (int c = 0; c < 3; ++c) {
      const double F = fmag * st.normal[3 * i + c];
      particle_force[3 * i + c] += F;
      for (int a = 0; a < 4; ++a) node_force[3 * f.face_nodes[4 * e + a] + c] -= F * st.weights[4 * i + a];
    }
  }
}

}  // namespace frag::sph
