// Per-fragment properties: mass, centre, momentum, energy, angular momentum,
// inertia, principal axes, the principal-axis box, symmetry planes, part and
// material; the CGAL hull and optimal box through geometry_cgal.cpp.
#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "frag/error.h"
#include "fragfind/kernels.h"

namespace frag::fragfind {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Natural coordinates of the nodes, VTK order.
constexpr double kHexXi[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                 {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
constexpr double kQuadXi[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
}  // namespace

void add_element_inertia(ElementType type, const double* xyz, double mass, const double c[3], double I[6]) {
  const double g = 1.0 / std::sqrt(3.0);
  // Gauss points: positions and weights x det J; first the volume, then the moments.
  double px[8][3], w[8];
  int nq = 0;
  double vol = 0;
  if (type == ElementType::hex8) {
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) {
          const double q[3] = {a ? g : -g, b ? g : -g, d ? g : -g};
          double J[3][3] = {}, x[3] = {};
          for (int n = 0; n < 8; ++n) {
            const double* xi = kHexXi[n];
            const double s0 = 1 + xi[0] * q[0], s1 = 1 + xi[1] * q[1], s2 = 1 + xi[2] * q[2];
            const double N = s0 * s1 * s2 / 8;
            const double dN[3] = {xi[0] * s1 * s2 / 8, s0 * xi[1] * s2 / 8, s0 * s1 * xi[2] / 8};
            for (int i = 0; i < 3; ++i) {
              x[i] += N * xyz[3 * n + i];
              for (int j = 0; j < 3; ++j) J[i][j] += xyz[3 * n + i] * dN[j];
            }
          }
          const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                             J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                             J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
          for (int i = 0; i < 3; ++i) px[nq][i] = x[i];
          w[nq++] = det;
          vol += det;
        }
  } else {
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const double q[2] = {a ? g : -g, b ? g : -g};
        double J[2][2] = {}, x[3] = {};
        for (int n = 0; n < 4; ++n) {
          const double* xi = kQuadXi[n];
          const double s0 = 1 + xi[0] * q[0], s1 = 1 + xi[1] * q[1];
          const double N = s0 * s1 / 4;
          const double dN[2] = {xi[0] * s1 / 4, s0 * xi[1] / 4};
          for (int i = 0; i < 3; ++i) x[i] += N * xyz[3 * n + i];
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) J[i][j] += xyz[3 * n + i] * dN[j];
        }
        const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
        for (int i = 0; i < 3; ++i) px[nq][i] = x[i];
        w[nq++] = det;
        vol += det;
      }
  }
  if (!(vol != 0) || !std::isfinite(vol)) return;  // collapsed element: no contribution
  const double rho = mass / vol;
  for (int k = 0; k < nq; ++k) {
    const double dm = rho * w[k];
    const double r[3] = {px[k][0] - c[0], px[k][1] - c[1], px[k][2] - c[2]};
    const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    I[0] += dm * (r2 - r[0] * r[0]);
    I[1] += dm * (r2 - r[1] * r[1]);
    I[2] += dm * (r2 - r[2] * r[2]);
    I[3] -= dm * r[0] * r[1];
    I[4] -= dm * r[1] * r[2];
    I[5] -= dm * r[2] * r[0];
  }
}

void principal_axes(const double I[6], double values[3], double axes[9]) {
  Eigen::Matrix3d M;
  M << I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  // Eigen sorts ascending; we store descending.
  for (int i = 0; i < 3; ++i) {
    values[i] = es.eigenvalues()(2 - i);
    for (int j = 0; j < 3; ++j) axes[3 * i + j] = es.eigenvectors()(j, 2 - i);
  }
}

void axis_box(std::span<const double> pts, const double axes_in[9], double lengths[3], double axes_out[9]) {
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
  const std::size_t np = pts.size() / 3;
  for (std::size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) {
      const double s = pts[3 * p] * axes_in[3 * a] + pts[3 * p + 1] * axes_in[3 * a + 1] +
                       pts[3 * p + 2] * axes_in[3 * a + 2];
      lo[a] = std::min(lo[a], s);
      hi[a] = std::max(hi[a], s);
    }
  int idx[3] = {0, 1, 2};
  double len[3];
  for (int a = 0; a < 3; ++a) len[a] = np ? hi[a] - lo[a] : 0.0;
  std::stable_sort(idx, idx + 3, [&](int a, int b) { return len[a] > len[b]; });
  for (int i = 0; i < 3; ++i) {
    lengths[i] = len[idx[i]];
    for (int j = 0; j < 3; ++j) axes_out[3 * i + j] = axes_in[3 * idx[i] + j];
  }
}

void fragment_properties(const FragmentInputs& in, const Numbering& num, const PropertyParams& p, Fragments& out) {
  const std::size_t nf = num.mass.size();
  const int npe = nodes_per_element(in.type);
  const bool three_d = in.type == ElementType::hex8;
  out.resize(nf);
  std::fill(out.obb_lengths.begin(), out.obb_lengths.end(), kNaN);
  std::fill(out.hull_volume.begin(), out.hull_volume.end(), kNaN);
  std::fill(out.hull_area.begin(), out.hull_area.end(), kNaN);
  std::fill(out.presented_area.begin(), out.presented_area.end(), kNaN);

  // Fragments are independent; each one's sums run in the order of its element
  // list, so the thread count changes nothing. Dynamic schedule: sizes vary a lot.
#pragma omp parallel
  {
    std::vector<std::int64_t> nodes;
    std::vector<double> pts, part_mass(static_cast<std::size_t>(std::max(in.num_parts, 1))),
        mat_mass(static_cast<std::size_t>(std::max(in.num_materials, 1)));
    double exyz[24];
#pragma omp for schedule(dynamic, 16)
    for (std::ptrdiff_t fi = 0; fi < static_cast<std::ptrdiff_t>(nf); ++fi) {
      const auto f = static_cast<std::size_t>(fi);
      const auto elems = num.elements.row(f);
      double M = 0, mx[3] = {0, 0, 0}, mv[3] = {0, 0, 0}, ke = 0;
      std::fill(part_mass.begin(), part_mass.end(), 0.0);
      std::fill(mat_mass.begin(), mat_mass.end(), 0.0);
      for (auto e : elems) {
        const auto ue = static_cast<std::size_t>(e);
        const double me = in.elem_mass[ue], mn = me / npe;
        M += me;
        if (!in.elem_part.empty()) part_mass[static_cast<std::size_t>(in.elem_part[ue])] += me;
        if (!in.elem_material.empty()) mat_mass[static_cast<std::size_t>(in.elem_material[ue])] += me;
        for (int k = 0; k < npe; ++k) {
          const auto n = static_cast<std::size_t>(in.conn[ue * npe + k]);
          const double* x = in.x.data() + 3 * n;
          const double* v = in.v.data() + 3 * n;
          for (int c = 0; c < 3; ++c) {
            mx[c] += mn * x[c];
            mv[c] += mn * v[c];
          }
          ke += 0.5 * mn * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
      }
      const double C[3] = {mx[0] / M, mx[1] / M, mx[2] / M};
      const double V[3] = {mv[0] / M, mv[1] / M, mv[2] / M};
      double L[3] = {0, 0, 0}, I[6] = {0, 0, 0, 0, 0, 0};
      nodes.clear();
      for (auto e : elems) {
        const auto ue = static_cast<std::size_t>(e);
        const double mn = in.elem_mass[ue] / npe;
        for (int k = 0; k < npe; ++k) {
          const auto n = static_cast<std::size_t>(in.conn[ue * npe + k]);
          nodes.push_back(static_cast<std::int64_t>(n));
          const double* x = in.x.data() + 3 * n;
          const double* v = in.v.data() + 3 * n;
          const double r[3] = {x[0] - C[0], x[1] - C[1], x[2] - C[2]};
          L[0] += mn * (r[1] * v[2] - r[2] * v[1]);
          L[1] += mn * (r[2] * v[0] - r[0] * v[2]);
          L[2] += mn * (r[0] * v[1] - r[1] * v[0]);
          for (int c = 0; c < 3; ++c) exyz[3 * k + c] = x[c];
        }
        add_element_inertia(in.type, exyz, in.elem_mass[ue], C, I);
      }
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      pts.resize(3 * nodes.size());
      std::uint32_t planes = 0;
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        const auto n = static_cast<std::size_t>(nodes[i]);
        for (int c = 0; c < 3; ++c) pts[3 * i + c] = in.x[3 * n + c];
        if (!in.node_planes.empty()) planes |= in.node_planes[n];
      }

      out.id[f] = static_cast<std::int64_t>(f);
      out.n_elements[f] = static_cast<std::int64_t>(elems.size());
      out.first_element[f] = num.first_element[f];
      out.mass[f] = M;
      for (int c = 0; c < 3; ++c) {
        out.center[3 * f + c] = C[c];
        out.velocity[3 * f + c] = V[c];
        out.angular_momentum[3 * f + c] = L[c];
      }
      out.kinetic_energy[f] = ke;
      for (int c = 0; c < 6; ++c) out.inertia[6 * f + c] = I[c];
      double vals[3], axes[9], len[3], baxes[9];
      principal_axes(I, vals, axes);
      for (int c = 0; c < 3; ++c) out.principal_moments[3 * f + c] = vals[c];
      for (int c = 0; c < 9; ++c) out.principal_axes[9 * f + c] = axes[c];
      axis_box(pts, axes, len, baxes);
      for (int c = 0; c < 3; ++c) out.box_lengths[3 * f + c] = len[c];
      for (int c = 0; c < 9; ++c) out.box_axes[9 * f + c] = baxes[c];
      out.aspect_ratio[f] = three_d ? len[0] / len[2] : len[0] / len[1];
      out.aspect_ratio_middle[f] = len[0] / len[1];
      out.polar_angle[f] = std::atan2(std::hypot(V[0], V[1]), V[2]);
      out.azimuthal_angle[f] = std::atan2(V[1], V[0]);
      out.symmetry_planes[f] = planes;
      out.mirrored_mass[f] = std::ldexp(M, std::popcount(planes));
      out.part[f] = static_cast<std::int32_t>(std::max_element(part_mass.begin(), part_mass.end()) - part_mass.begin());
      out.material[f] = static_cast<std::int32_t>(std::max_element(mat_mass.begin(), mat_mass.end()) - mat_mass.begin());
      if (three_d && p.hulls) {
        const auto h = convex_hull(pts);
        out.hull_volume[f] = h.volume;
        out.hull_area[f] = h.area;
        out.presented_area[f] = h.area / 4;
      }
      if (three_d && p.obb_min_elements >= 0 && static_cast<long long>(elems.size()) >= p.obb_min_elements) {
        const auto b = optimal_box(pts);
        for (int c = 0; c < 3; ++c) out.obb_lengths[3 * f + c] = b[c];
      }
    }
  }
}

}  // namespace frag::fragfind
