// SPH phases and the leapfrog step (see sph.h for the equations).
#include "solver/sph.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "frag/error.h"
#include "frag/exact_sum.h"
#include "solver/sph_kernel.h"
#include "solver/tensor6.h"
#include "solver/viscosity.h"

namespace frag::sph {

namespace {

using Idx = std::int64_t;

// Passes of make_ghosts over the planes: a sector of 180/m degrees closes in
// about m passes (45 degrees: 4); 16 is room to spare, and a set still
// growing after them is an error (planes whose reflections do not close).
constexpr int kMaxGhostPasses = 16;

double max_h(const Particles& p, std::size_t count) {
  double hm = 0;
  for (std::size_t i = 0; i < count; ++i) hm = std::max(hm, p.h[i]);
  return hm;
}

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Symmetric 6-vector (tensor6.h order) times a 3-vector.
void sym_times(const double* m, const double* g, double* out) {
  out[0] = m[0] * g[0] + m[3] * g[1] + m[5] * g[2];
  out[1] = m[3] * g[0] + m[1] * g[1] + m[4] * g[2];
  out[2] = m[5] * g[0] + m[4] * g[1] + m[2] * g[2];
}

// Entry g of the ghosts takes the mirror image of entry `parent` across plane pl.
void set_ghost(Particles& p, std::size_t g, std::size_t parent, const SymmetryPlane& pl) {
  const double* n = pl.normal.data();
  const double* x = &p.position[3 * parent];
  double r[3] = {x[0] - pl.point[0], x[1] - pl.point[1], x[2] - pl.point[2]};
  const double d = dot3(r, n);
  const double* v = &p.velocity[3 * parent];
  const double vn = dot3(v, n);
  for (int k = 0; k < 3; ++k) {
    p.position[3 * g + k] = x[k] - 2.0 * d * n[k];
    p.velocity[3 * g + k] = v[k] - 2.0 * vn * n[k];
  }
  // s' = P s P, P = I - 2 n n^T.
  double P[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) P[a][b] = (a == b ? 1.0 : 0.0) - 2.0 * n[a] * n[b];
  double* o = &p.stress_dev[6 * g];
  for (int k = 0; k < 6; ++k) o[k] = p.stress_dev[6 * parent + k];
  frag::mat::transform6(P, o);
  p.mass[g] = p.mass[parent];
  p.density[g] = p.density[parent];
  p.pressure[g] = p.pressure[parent];
  p.sound_speed[g] = p.sound_speed[parent];
  p.h[g] = p.h[parent];
  p.material[g] = p.material[parent];
}

// grad_i W_ij = (dW/dr / r)(x_i - x_j).
inline void pair_gradient(double dwr, const double* xi, const double* xj, double* g) {
  for (int a = 0; a < 3; ++a) g[a] = dwr * (xi[a] - xj[a]);
}

// grad_i W_ij at the mid-step positions x - v dt/2 (back_dt = dt; 0: the
// present positions, the cached dW/dr / r of the list).
inline void pair_gradient_mid(const Particles& p, int dim, std::size_t i, std::size_t j, double dwr, double back_dt,
                              double* g) {
  const double* xi = &p.position[3 * i];
  const double* xj = &p.position[3 * j];
  if (back_dt == 0.0) return pair_gradient(dwr, xi, xj, g);
  const double* vi = &p.velocity[3 * i];
  const double* vj = &p.velocity[3 * j];
  double d[3], r2 = 0;
  for (int a = 0; a < 3; ++a) {
    d[a] = (xi[a] - xj[a]) - 0.5 * back_dt * (vi[a] - vj[a]);
    if (a < dim) r2 += d[a] * d[a];
  }
  const double r = std::sqrt(r2), hb = 0.5 * (p.h[i] + p.h[j]);
  const double dw = r > 0.0 ? kernel_dwdr(r, hb, dim) / r : 0.0;
  for (int a = 0; a < 3; ++a) g[a] = dw * d[a];
}

// (m / rho)^(1/dim): the spacing of particles of volume m / rho.
double spacing(int dim, double m, double rho) {
  const double v = m / rho;
  return dim == 1 ? v : dim == 2 ? std::sqrt(v) : std::cbrt(v);
}

// The reference density of particle i's material (0: none).
double reference_density(const Params& prm, const Particles& p, std::size_t i) {
  return prm.materials.empty() ? 0.0 : prm.materials[p.material[i]].eos.rho0;
}

double smoothing_length(const Params& prm, const Particles& p, std::size_t i) {
  return smoothing_length(prm, p.mass[i], p.density[i], reference_density(prm, p, i));
}

// x back in front of plane pl, v mirrored, when x is behind it.
void mirror_back(const SymmetryPlane& pl, double* x, double* v) {
  const double* nn = pl.normal.data();
  const double r[3] = {x[0] - pl.point[0], x[1] - pl.point[1], x[2] - pl.point[2]};
  const double d = dot3(r, nn);
  if (d < 0.0) {
    const double vn = dot3(v, nn);
    for (int k = 0; k < 3; ++k) {
      x[k] -= 2.0 * d * nn[k];
      v[k] -= 2.0 * vn * nn[k];
    }
  }
}

// The energy a JWL particle's pressure sees beyond e: the unreleased part
// (1 - F) E0/rho0 of a partly burnt element (0 for the other EOS).
double unreleased_energy(const frag::mat::EosParams& eos, double F) {
  return eos.kind == frag::EosKind::jwl && F < 1.0 ? (1.0 - F) * eos.E0 / eos.rho0 : 0.0;
}

// A failed point: no deviatoric stress, no tension.
void fail_point(double* s, double& pressure) {
  for (int c = 0; c < 6; ++c) s[c] = 0.0;
  pressure = std::max(pressure, 0.0);
}

}  // namespace

double smoothing_length(const Params& prm, double mass, double density, double density_ref) {
  double h = prm.h_factor * spacing(prm.dim, mass, density);
  if (density_ref > 0 && (prm.h_min_ratio > 0 || prm.h_max_ratio > 0)) {
    const double h_ref = prm.h_factor * spacing(prm.dim, mass, density_ref);
    if (prm.h_max_ratio > 0) h = std::min(h, prm.h_max_ratio * h_ref);
    if (prm.h_min_ratio > 0) h = std::max(h, prm.h_min_ratio * h_ref);
  }
  return h;
}

void update_smoothing_length(const Params& prm, Particles& p) {
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) p.h[i] = smoothing_length(prm, p, static_cast<std::size_t>(i));
}

void kick_velocities(Particles& p, std::span<const double> accel, double dt_kick) {
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    if (p.prescribed[i]) continue;
    for (int k = 0; k < 3; ++k) p.velocity[3 * i + k] += accel[3 * i + k] * dt_kick;
  }
}

void drift_positions(const Params& prm, Particles& p, double dt) {
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    double* x = &p.position[3 * i];
    double* v = &p.velocity[3 * i];
    for (int k = 0; k < 3; ++k) x[k] += v[k] * dt;
    for (const SymmetryPlane& pl : prm.planes) mirror_back(pl, x, v);
    for (const SymmetryPlane& pl : prm.walls) mirror_back(pl, x, v);
  }
}

void make_ghosts(const Params& prm, Particles& p) {
  p.drop_ghosts();
  if (prm.planes.empty() || p.n == 0) return;
  const double range = 2.0 * max_h(p, p.n);
  const std::size_t np = prm.planes.size();
  // Each plane mirrors every entry (real or ghost) within range in front of
  // it. Planes that are not orthogonal (a sector's two planes through the
  // axis) need the images of images in any order: a particle near the axis
  // of a 45 degree sector has 8 images, and a pair (i, ghost of j) is
  // balanced by (j, ghost of i) only if the set is closed under the
  // reflections (else the pair forces near the axis do not conserve
  // energy). So the planes are passed over again, each mirroring the entries
  // made since it last looked, until none adds an image; an image that the
  // same real particle already has (the same place: for orthogonal planes
  // the reflections commute) is not added again. For orthogonal planes the
  // first pass is the whole set, as it was.
  // Scratch kept between calls (make_ghosts runs outside parallel regions).
  static thread_local std::vector<std::size_t> scanned;     // entries each plane has seen
  static thread_local std::vector<std::size_t> candidates;  // entries to mirror (passes after the first)
  static thread_local std::vector<std::int32_t> first, next;  // ghosts of each real particle (linked)
  scanned.assign(np, 0);
  auto distance = [&](const SymmetryPlane& pl, std::size_t e) {
    const double* x = &p.position[3 * e];
    const double r[3] = {x[0] - pl.point[0], x[1] - pl.point[1], x[2] - pl.point[2]};
    return dot3(r, pl.normal.data());
  };
  auto add = [&](std::size_t g, std::size_t e, std::size_t k) {
    p.ghost_parent[g] = static_cast<std::int32_t>(e);
    p.ghost_plane[g] = static_cast<std::int32_t>(k);
    p.ghost_source[g] = e < p.n ? static_cast<std::int32_t>(e) : p.ghost_source[e - p.n];
    set_ghost(p, p.n + g, e, prm.planes[k]);
  };
  const double tol2 = 1e-18 * range * range;
  for (int pass = 0; pass < kMaxGhostPasses; ++pass) {
    bool added = false;
    if (pass == 1) {  // index the ghosts by their real particle
      first.assign(p.n, -1);
      next.clear();
    }
    for (std::size_t k = 0; k < np; ++k) {
      const SymmetryPlane& pl = prm.planes[k];
      const std::size_t tot = p.total(), old = p.n_ghost;
      auto near = [&](std::size_t e) {
        const double d = distance(pl, e);
        return d >= 0.0 && d < range;
      };
      if (pass == 0) {
        std::size_t count = 0;
        for (std::size_t e = 0; e < tot; ++e) count += near(e) ? 1 : 0;
        p.resize_ghosts(old + count);
        std::size_t g = old;
        for (std::size_t e = 0; e < tot; ++e)
          if (near(e)) add(g++, e, k);
      } else {
        for (std::size_t g = next.size(); g < old; ++g) {  // link the ghosts made since
          const auto src = static_cast<std::size_t>(p.ghost_source[g]);
          next.push_back(first[src]);
          first[src] = static_cast<std::int32_t>(g);
        }
        candidates.clear();
        for (std::size_t e = scanned[k]; e < tot; ++e) {
          if (!near(e)) continue;
          const double d = distance(pl, e);
          const double* x = &p.position[3 * e];
          double y[3];
          for (int c = 0; c < 3; ++c) y[c] = x[c] - 2.0 * d * pl.normal[static_cast<std::size_t>(c)];
          const auto src = static_cast<std::size_t>(e < p.n ? static_cast<std::int32_t>(e) : p.ghost_source[e - p.n]);
          bool known = false;
          for (std::int32_t g = first[src]; g >= 0 && !known; g = next[static_cast<std::size_t>(g)]) {
            const double* z = &p.position[3 * (p.n + static_cast<std::size_t>(g))];
            const double dz[3] = {z[0] - y[0], z[1] - y[1], z[2] - y[2]};
            known = dot3(dz, dz) <= tol2;
          }
          if (!known) candidates.push_back(e);
        }
        p.resize_ghosts(old + candidates.size());
        std::size_t g = old;
        for (const std::size_t e : candidates) add(g++, e, k);
      }
      scanned[k] = tot;
      added = added || p.n_ghost > old;
    }
    if (!added) return;
  }
  throw frag::Error(frag::ExitCode::internal,
                    "sph: the ghost images of the symmetry planes do not close in " + std::to_string(kMaxGhostPasses) +
                        " passes (planes at an angle that is not 180/m degrees?)");
}

void refresh_ghosts(const Params& prm, Particles& p) {
  // In creation order: a ghost's parent is refreshed before it.
  for (std::size_t g = 0; g < p.n_ghost; ++g)
    set_ghost(p, p.n + g, static_cast<std::size_t>(p.ghost_parent[g]), prm.planes[p.ghost_plane[g]]);
}

void find_neighbours(const Params& prm, const Particles& p, NeighbourList& nl) {
  const std::size_t N = p.total();
  const Idx n = static_cast<Idx>(p.n);
  const int dim = prm.dim;
  nl.offset.assign(p.n + 1, 0);
  nl.index.clear();
  nl.w.clear();
  nl.dwr.clear();
  if (p.n == 0) return;
  // Cells of edge h_max: a pair's support 2 hbar <= 2 h_max spans two cells,
  // so the candidates of a particle are in the 5^dim cells around its own.
  const double cell = max_h(p, N);
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < dim; ++k) {
    lo[k] = hi[k] = p.position[k];
    for (std::size_t e = 0; e < N; ++e) {
      lo[k] = std::min(lo[k], p.position[3 * e + k]);
      hi[k] = std::max(hi[k], p.position[3 * e + k]);
    }
  }
  Idx nc[3] = {1, 1, 1};
  for (int k = 0; k < dim; ++k) nc[k] = static_cast<Idx>(std::floor((hi[k] - lo[k]) / cell)) + 1;
  auto cell_of = [&](std::size_t e, Idx* c) {
    for (int k = 0; k < 3; ++k) c[k] = 0;
    for (int k = 0; k < dim; ++k)
      c[k] = std::clamp<Idx>(static_cast<Idx>(std::floor((p.position[3 * e + k] - lo[k]) / cell)), 0, nc[k] - 1);
  };
  auto key_of = [&](const Idx* c) { return c[0] + nc[0] * (c[1] + nc[1] * c[2]); };
  nl.cell_key.resize(N);
  nl.sorted.resize(N);
  for (std::size_t e = 0; e < N; ++e) {
    Idx c[3];
    cell_of(e, c);
    nl.cell_key[e] = key_of(c);
  }
  // Entries ordered by (cell, index). A compact set (cells at most 8 per
  // entry) gets a dense table of where each cell starts (counting sort, O(N));
  // a sparse one (particles flying apart) a sort and binary searches. Both
  // give the same order, so the same lists.
  const Idx ncells = nc[0] * nc[1] * nc[2];
  const bool dense = ncells <= 8 * static_cast<Idx>(N) + 1024;
  if (dense) {
    nl.cell_start.assign(ncells + 1, 0);
    for (std::size_t e = 0; e < N; ++e) ++nl.cell_start[nl.cell_key[e] + 1];
    for (Idx c = 0; c < ncells; ++c) nl.cell_start[c + 1] += nl.cell_start[c];
    nl.count.assign(std::max<Idx>(ncells, n), 0);  // fill cursor per cell (reused below as counts)
    for (std::size_t e = 0; e < N; ++e) {
      const Idx key = nl.cell_key[e];
      nl.sorted[nl.cell_start[key] + nl.count[key]++] = {key, static_cast<std::int32_t>(e)};
    }
  } else {
    for (std::size_t e = 0; e < N; ++e) nl.sorted[e] = {nl.cell_key[e], static_cast<std::int32_t>(e)};
    std::sort(nl.sorted.begin(), nl.sorted.end());
  }
  // Entries of the cells with keys [ka, kb] (consecutive along x) in nl.sorted.
  auto row = [&](Idx ka, Idx kb) {
    if (dense) return std::pair<Idx, Idx>{nl.cell_start[ka], nl.cell_start[kb + 1]};
    const auto b = nl.sorted.begin();
    const auto it = std::lower_bound(b, nl.sorted.end(), std::pair<Idx, std::int32_t>{ka, -1});
    const auto last = std::lower_bound(it, nl.sorted.end(), std::pair<Idx, std::int32_t>{kb + 1, -1});
    return std::pair<Idx, Idx>{it - b, last - b};
  };
  const Idx ry = dim >= 2 ? 2 : 0, rz = dim >= 3 ? 2 : 0;
  const double sigma = kernel_sigma(dim);

  // Visits the candidates of real particle i in a fixed order: rows of cells
  // (z, y offsets), along a row the cells in x (consecutive keys: one range of
  // the sorted entries), within a cell increasing entry index.
  auto visit = [&](Idx i, auto&& fn) {
    Idx c[3];
    cell_of(static_cast<std::size_t>(i), c);
    const double* xi = &p.position[3 * i];
    const double hi_ = p.h[i];
    const Idx x0 = std::max<Idx>(c[0] - 2, 0), x1 = std::min<Idx>(c[0] + 2, nc[0] - 1);
    for (Idx dz = -rz; dz <= rz; ++dz)
      for (Idx dy = -ry; dy <= ry; ++dy) {
        const Idx cy = c[1] + dy, cz = c[2] + dz;
        if (cy < 0 || cy >= nc[1] || cz < 0 || cz >= nc[2]) continue;
        const Idx a[3] = {x0, cy, cz}, b[3] = {x1, cy, cz};
        const auto [first_e, last_e] = row(key_of(a), key_of(b));
        for (Idx q = first_e; q < last_e; ++q) {
          const std::int32_t j = nl.sorted[q].second;
          if (j == i) continue;
          const double* xj = &p.position[3 * j];
          const double r[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
          const double r2 = dot3(r, r);
          const double hb = 0.5 * (hi_ + p.h[j]);
          if (r2 < 4.0 * hb * hb) fn(j, r, r2, hb);
        }
      }
  };

  // One search: each thread lists a contiguous block of particles into its
  // own buffers; the blocks are then joined in particle order (the lists are
  // the same whatever the blocks are).
  nl.count.resize(p.n);
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  if (static_cast<int>(nl.t_index.size()) < threads) {
    nl.t_index.resize(threads);
    nl.t_w.resize(threads);
    nl.t_grad.resize(threads);
  }
  std::vector<Idx>& first = nl.t_first;
  first.assign(threads + 1, n);
#pragma omp parallel num_threads(threads)
  {
    int t = 0, nt = 1;
#ifdef _OPENMP
    t = omp_get_thread_num();
    nt = omp_get_num_threads();
#endif
    const Idx i0 = n * t / nt, i1 = n * (t + 1) / nt;
    first[t] = i0;
    auto& ti = nl.t_index[t];
    auto& tw = nl.t_w[t];
    auto& tg = nl.t_grad[t];
    ti.clear();
    tw.clear();
    tg.clear();
    for (Idx i = i0; i < i1; ++i) {
      const std::size_t before = ti.size();
      visit(i, [&](std::int32_t j, const double*, double r2, double hb) {
        // W and dW/dr of sph_kernel.h with the shared factors computed once
        const double rr = std::sqrt(r2), ih = 1.0 / hb, q = rr * ih;
        const double norm = sigma * (dim == 1 ? ih : dim == 2 ? ih * ih : ih * ih * ih);
        ti.push_back(j);
        tw.push_back(norm * kernel_shape(q));
        tg.push_back(rr > 0.0 ? norm * ih * kernel_shape_derivative(q) / rr : 0.0);
      });
      nl.count[i] = static_cast<std::int32_t>(ti.size() - before);
    }
#pragma omp barrier
#pragma omp single
    {
      for (Idx i = 0; i < n; ++i) nl.offset[i + 1] = nl.offset[i] + nl.count[i];
      const std::size_t pairs = static_cast<std::size_t>(nl.offset[p.n]);
      nl.index.resize(pairs);
      nl.w.resize(pairs);
      nl.dwr.resize(pairs);
    }
    if (i1 > i0) {
      const Idx k0 = nl.offset[i0];
      std::copy(ti.begin(), ti.end(), nl.index.begin() + k0);
      std::copy(tw.begin(), tw.end(), nl.w.begin() + k0);
      std::copy(tg.begin(), tg.end(), nl.dwr.begin() + k0);
    }
  }
}

void compute_velocity_gradient(const Params& prm, const Particles& p, const NeighbourList& nl,
                               std::span<double> out, double mid_dt) {
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    double L[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    const double* vi = &p.velocity[3 * i];
    for (Idx k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::int32_t j = nl.index[k];
      const double* vj = &p.velocity[3 * j];
      double g[3];
      pair_gradient_mid(p, prm.dim, static_cast<std::size_t>(i), static_cast<std::size_t>(j), nl.dwr[k], mid_dt, g);
      for (int a = 0; a < 3; ++a) {
        const double dv = p.mass[j] * (vj[a] - vi[a]);
        for (int b = 0; b < 3; ++b) L[3 * a + b] += dv * g[b];
      }
    }
    const double irho = 1.0 / p.density[i];
    for (int c = 0; c < 9; ++c) out[9 * i + c] = L[c] * irho;
  }
}

void update_density(const Params& prm, Particles& p, const NeighbourList& nl, double dt, double mid_dt,
                    std::span<double> rho_kin) {
  const Idx n = static_cast<Idx>(p.n);
  const bool summation = prm.density == DensityForm::summation;
  const bool continuity = !summation;
  const bool floor = prm.density == DensityForm::continuity_floor;
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    const double* vi = &p.velocity[3 * i];
    double sum = summation ? p.mass[i] * kernel_w(0.0, p.h[i], prm.dim) : 0.0, rate = 0;
    for (Idx k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::int32_t j = nl.index[k];
      if (summation) sum += p.mass[j] * nl.w[k];
      if (continuity) {
        const double* vj = &p.velocity[3 * j];
        const double vij[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
        double g[3];
        pair_gradient_mid(p, prm.dim, static_cast<std::size_t>(i), static_cast<std::size_t>(j), nl.dwr[k], mid_dt, g);
        rate += p.mass[j] * dot3(vij, g);
      }
    }
    const double rho_c = continuity ? p.density[i] * std::exp(dt * rate / p.density[i]) : 0.0;
    p.density[i] = summation ? sum : floor ? std::max(rho_c, p.mass[i] * kernel_w(0.0, p.h[i], prm.dim)) : rho_c;
    p.volume[i] = p.mass[i] / p.density[i];
    if (!rho_kin.empty()) rho_kin[i] = continuity ? rho_c : p.density[i];
  }
}

void update_materials(const Params& prm, Particles& p, double dt, std::span<const double> rho_old,
                      std::span<const double> vel_grad, std::span<const double> de_visc,
                      std::span<const double> rho_kin) {
  const Idx n = static_cast<Idx>(p.n);
  auto& hist = p.history;
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    const MaterialLaws& M = prm.materials[p.material[i]];
    const double* L = &vel_grad[9 * i];
    const double d[6] = {L[0], L[4], L[8], 0.5 * (L[1] + L[3]), 0.5 * (L[5] + L[7]), 0.5 * (L[6] + L[2])};
    const double w[3] = {0.5 * (L[1] - L[3]), 0.5 * (L[5] - L[7]), 0.5 * (L[6] - L[2])};
    const double rho = p.density[i];
    double* s = &p.stress_dev[6 * i];
    double dev_work = 0;
    // A particle failed at the start of the step carries no deviatoric stress
    // (fail_point): it takes no strength update. Else the elastic trial
    // stress of each step, zeroed again below, would put its work
    // s_trial : d dt / 2 into the energy though its forces never exerted it
    // (the struck rod of tests/solver gained 1.8% of its energy in 5 us so).
    const bool failed_before = prm.failed_no_tension && hist.damage[i] >= 1.0;
    if (M.strength.shear_modulus > 0 && !failed_before) {
      dev_work = frag::mat::update_deviatoric_point(M.strength, dt, d, w, rho, s, hist.eps_p[i], hist.eps_p_rate[i],
                                                    hist.temperature[i])
                     .dev_work;
    } else if (failed_before) {
      hist.eps_p_rate[i] = 0.0;  // no stress, no plastic flow computed
    }
    const double unrel = unreleased_energy(M.eos, hist.burn_fraction[i]);
    const double e_n = p.internal_energy[i] + de_visc[i] * dt + unrel;
    // A failed particle takes no tension: its energy equation sees the same
    // floored pressure as its forces (else the work of the tension it does not
    // exert would be stored as internal energy).
    frag::mat::EosParams eos_failed;
    if (failed_before) {
      eos_failed = M.eos;
      eos_failed.p_min = std::max(eos_failed.p_min, 0.0);
    }
    // The work p dV of the step is that of the continuity equation's volume
    // change (rho_kin), the one the pair forces do; the state (p, c) is at the
    // density the particle carries. They differ only where the density is
    // floored: a floored particle whose energy did not fall as it expanded
    // would do work for nothing (the default scene's products gained 4% so).
    const double rho_work = rho_kin.empty() ? rho : rho_kin[i];
    const auto es = frag::mat::update_energy_point(failed_before ? eos_failed : M.eos, e_n, p.pressure[i], rho_old[i],
                                                   rho_work, 0.0, dev_work, hist.burn_fraction[i], rho);
    p.internal_energy[i] = es.e - unrel;
    p.pressure[i] = es.p;
    p.sound_speed2[i] = es.c2;
    p.sound_speed[i] = std::sqrt(frag::mat::longitudinal_sound_speed2(es.c2, M.strength.shear_modulus, rho));
    if (M.damage.enabled && !failed_before) {
      const double seq = frag::mat::von_mises6(s);
      const double tri = frag::mat::jc_triaxiality(M.damage, es.p, seq);
      const double ef = frag::mat::jc_fracture_strain(M.damage, tri, hist.eps_p_rate[i], hist.temperature[i]);
      hist.damage[i] +=
          frag::mat::jc_damage_increment(M.damage, hist.eps_p_rate[i] * dt, hist.fracture_factor[i], ef);
    }
    if (prm.failed_no_tension && hist.damage[i] >= 1.0) fail_point(s, p.pressure[i]);
  }
}

namespace {
// Pressure, sound speeds and volume of particle i from its density and energy.
void evaluate_point(const Params& prm, Particles& p, std::size_t i) {
  const MaterialLaws& M = prm.materials[p.material[i]];
  const double rho = p.density[i], e = p.internal_energy[i] + unreleased_energy(M.eos, p.history.burn_fraction[i]);
  p.pressure[i] = frag::mat::eos_pressure(M.eos, rho, e, p.history.burn_fraction[i]);
  p.sound_speed2[i] = frag::mat::eos_sound_speed2(M.eos, rho, e, p.history.burn_fraction[i]);
  p.sound_speed[i] = std::sqrt(frag::mat::longitudinal_sound_speed2(p.sound_speed2[i], M.strength.shear_modulus, rho));
  p.volume[i] = p.mass[i] / rho;
  if (prm.failed_no_tension && p.history.damage[i] >= 1.0) fail_point(&p.stress_dev[6 * i], p.pressure[i]);
}

// Particles first .. n-1 of a JWL material below half the summation density
// at their place take it (sph.h, accelerations), with the neighbours of nl;
// returns how many did.
std::size_t lift_new_products_density(const Params& prm, Particles& p, const NeighbourList& nl, std::size_t first) {
  std::size_t lifted = 0;
  for (std::size_t i = first; i < p.n; ++i) {
    if (prm.materials.empty() || prm.materials[p.material[i]].eos.kind != frag::EosKind::jwl) continue;
    double sum = p.mass[i] * kernel_w(0.0, p.h[i], prm.dim);
    for (Idx k = nl.offset[i]; k < nl.offset[i + 1]; ++k) sum += p.mass[nl.index[k]] * nl.w[k];
    if (!(0.5 * sum > p.density[i])) continue;
    p.density[i] = sum;
    p.h[i] = smoothing_length(prm, p, i);
    evaluate_point(prm, p, i);
    ++lifted;
  }
  return lifted;
}
}  // namespace

void evaluate_state(const Params& prm, Particles& p) {
  const Idx n = static_cast<Idx>(p.n);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) evaluate_point(prm, p, static_cast<std::size_t>(i));
}

void compute_pair_stresses(const Params& prm, const Particles& p, Work& w) {
  const Idx N = static_cast<Idx>(p.total());
  w.sig_rho2.resize(6 * p.total());
  w.art_stress.resize(6 * p.total());
  const bool art = prm.artificial_stress;
  const double eps = prm.art_stress_eps;
#pragma omp parallel for schedule(static)
  for (Idx e = 0; e < N; ++e) {
    const double* s = &p.stress_dev[6 * e];
    const double ir2 = 1.0 / (p.density[e] * p.density[e]);
    const double sig[6] = {s[0] - p.pressure[e], s[1] - p.pressure[e], s[2] - p.pressure[e], s[3], s[4], s[5]};
    for (int c = 0; c < 6; ++c) w.sig_rho2[6 * e + c] = sig[c] * ir2;
    double* R = &w.art_stress[6 * e];
    for (int c = 0; c < 6; ++c) R[c] = 0.0;
    if (!art) continue;
    Eigen::Matrix3d S;
    S << sig[0], sig[3], sig[5], sig[3], sig[1], sig[4], sig[5], sig[4], sig[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(S);
    const Eigen::Vector3d lam = es.eigenvalues();
    if (lam.maxCoeff() <= 0.0) continue;
    // R = Q diag(r) Q^T, Q the principal directions (tensor6.h transform6)
    for (int a = 0; a < 3; ++a) R[a] = lam[a] > 0.0 ? -eps * lam[a] * ir2 : 0.0;
    const Eigen::Matrix3d& V = es.eigenvectors();
    double Q[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Q[i][j] = V(i, j);
    frag::mat::transform6(Q, R);
  }
}

void compute_accelerations(const Params& prm, const Particles& p, const NeighbourList& nl,
                           std::span<const double> sig_rho2, std::span<const double> art_stress,
                           std::span<double> accel, std::span<double> de_visc, std::span<double> mu_max) {
  const Idx n = static_cast<Idx>(p.n);
  const bool art = prm.artificial_stress;
  const double alpha = prm.visc_alpha, beta = prm.visc_beta, veps = prm.visc_eps;
  // W(dp, hbar) = sigma hbar^-dim f(1/h_factor): f_ij = W_ij / W(dp) = W_ij hbar^dim / (sigma f(1/h_factor)).
  const double wdp_shape = kernel_sigma(prm.dim) * kernel_shape(1.0 / prm.h_factor);
#pragma omp parallel for schedule(static)
  for (Idx i = 0; i < n; ++i) {
    double a[3] = {0, 0, 0};
    double heat = 0, mum = 0;
    const double* Ai = &sig_rho2[6 * i];
    const double* Ri = &art_stress[6 * i];
    const double* xi = &p.position[3 * i];
    const double* vi = &p.velocity[3 * i];
    for (Idx k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::int32_t j = nl.index[k];
      const double* Aj = &sig_rho2[6 * j];
      double M[6];
      for (int c = 0; c < 6; ++c) M[c] = Ai[c] + Aj[c];
      const double hb = 0.5 * (p.h[i] + p.h[j]);
      const double* xj = &p.position[3 * j];
      const double* vj = &p.velocity[3 * j];
      const double xij[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      const double vij[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      const double dwr = nl.dwr[k];
      const double g[3] = {dwr * xij[0], dwr * xij[1], dwr * xij[2]};
      if (art) {
        // The artificial stress is a pair force like the viscosity: its work
        // on the pair's relative motion goes to (or comes from) the pair's
        // internal energy, half to each, so that the total is conserved
        // (without it the struck rod of tests/solver gained 0.45% of its
        // energy in 3 us of tension at its mushroom's rim).
        const double* Rj = &art_stress[6 * j];
        const double f = nl.w[k] / (wdp_shape * inv_h_pow(hb, prm.dim));
        const double f2 = f * f;
        const double fn = prm.art_stress_n == 4 ? f2 * f2 : std::pow(f, prm.art_stress_n);
        double Ra[6], fa[3];
        for (int c = 0; c < 6; ++c) {
          Ra[c] = fn * (Ri[c] + Rj[c]);
          M[c] += Ra[c];
        }
        sym_times(Ra, g, fa);
        heat -= 0.5 * p.mass[j] * dot3(vij, fa);
      }
      const double vx = dot3(vij, xij);
      double Pi = 0;
      if (vx < 0.0) {
        const double mu = hb * vx / (dot3(xij, xij) + veps * hb * hb);
        const double cb = 0.5 * (p.sound_speed[i] + p.sound_speed[j]);
        const double rb = 0.5 * (p.density[i] + p.density[j]);
        Pi = (-alpha * cb * mu + beta * mu * mu) / rb;
        mum = std::max(mum, -mu);
      }
      M[0] -= Pi;
      M[1] -= Pi;
      M[2] -= Pi;
      double f3[3];
      sym_times(M, g, f3);
      for (int c = 0; c < 3; ++c) a[c] += p.mass[j] * f3[c];
      heat += 0.5 * p.mass[j] * Pi * dot3(vij, g);
    }
    for (int c = 0; c < 3; ++c) accel[3 * i + c] = p.prescribed[i] || c >= prm.dim ? 0.0 : a[c];
    de_visc[i] = heat;
    mu_max[i] = mum;
  }
}

double compute_stable_dt(const Params& prm, const Particles& p, std::span<const double> mu_max) {
  const Idx n = static_cast<Idx>(p.n);
  double dt = std::numeric_limits<double>::infinity();
#pragma omp parallel for schedule(static) reduction(min : dt)
  for (Idx i = 0; i < n; ++i) {
    const double* v = &p.velocity[3 * i];
    const double c = p.sound_speed[i];
    const double s = c + std::sqrt(dot3(v, v)) + 1.2 * (prm.visc_alpha * c + prm.visc_beta * mu_max[i]);
    dt = std::min(dt, p.h[i] / s);
  }
  return prm.cfl * dt;
}

void size_work(const Particles& p, Work& w) {
  w.accel.resize(3 * p.n);
  w.de_visc.resize(p.n);
  w.vel_grad.resize(9 * p.n);
  w.rho_old.resize(p.n);
  w.rho_kin.resize(p.n);
  w.mu_max.resize(p.n);
}

double initialise(const Params& prm, Particles& p, Work& w, double time) {
  w.time = time;
  w.dt_prev = 0;
  w.steps = 0;
  p.drop_ghosts();
  size_work(p, w);
  for (std::size_t i = 0; i < p.n; ++i)
    if (!(p.h[i] > 0)) p.h[i] = smoothing_length(prm, p, i);
  evaluate_state(prm, p);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  if (prm.density == DensityForm::summation) {
    update_density(prm, p, w.nl, 0.0);
    evaluate_state(prm, p);
    refresh_ghosts(prm, p);
  }
  return accelerations(prm, p, w);
}

void kick_and_drift(const Params& prm, Particles& p, Work& w, double dt) {
  size_work(p, w);
  kick_velocities(p, w.accel, 0.5 * (w.dt_prev + dt));
  drift_positions(prm, p, dt);
}

double step(const Params& prm, Particles& p, Work& w, double dt) {
  kick_and_drift(prm, p, w, dt);
  return interact(prm, p, w, dt);
}

double interact(const Params& prm, Particles& p, Work& w, double dt) {
  size_work(p, w);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  // the rates of the step at its mid-point, x - v dt/2 (v the step's
  // velocity): then the work p dV they give the internal energy is the work
  // the pair forces take from the motion (at x_{n+1} a compressing and an
  // expanding pair both over-heat: a pile of particles oscillating at a wall
  // gained 3 J/us of 500 J)
  compute_velocity_gradient(prm, p, w.nl, w.vel_grad, dt);
  std::copy(p.density.begin(), p.density.begin() + static_cast<std::ptrdiff_t>(p.n), w.rho_old.begin());
  update_density(prm, p, w.nl, dt, dt, w.rho_kin);
  update_materials(prm, p, dt, w.rho_old, w.vel_grad, w.de_visc, w.rho_kin);
  refresh_ghosts(prm, p);
  compute_pair_stresses(prm, p, w);
  compute_accelerations(prm, p, w.nl, w.sig_rho2, w.art_stress, w.accel, w.de_visc, w.mu_max);
  const double dt_next = compute_stable_dt(prm, p, w.mu_max);
  if (prm.variable_h) update_smoothing_length(prm, p);
  w.dt_prev = dt;
  w.time += dt;
  ++w.steps;
  return dt_next;
}

double accelerations(const Params& prm, Particles& p, Work& w, std::size_t first) {
  size_work(p, w);
  make_ghosts(prm, p);
  find_neighbours(prm, p, w.nl);
  if (first < p.n && lift_new_products_density(prm, p, w.nl, first) > 0) {  // their h changed: new neighbours
    make_ghosts(prm, p);
    find_neighbours(prm, p, w.nl);
  }
  compute_pair_stresses(prm, p, w);
  compute_accelerations(prm, p, w.nl, w.sig_rho2, w.art_stress, w.accel, w.de_visc, w.mu_max);
  return compute_stable_dt(prm, p, w.mu_max);
}

Totals totals(const Particles& p, bool energies_only) {
  // Each sum exactly (frag/exact_sum.h): the same in any particle order, so
  // the threads' partial sums merge into the same totals on any thread count.
  frag::ExactSum mass, momentum[3], abs_momentum, kinetic, internal;
  const auto n = static_cast<std::int64_t>(p.n);
#pragma omp parallel if (n > 8192)
  {
    frag::ExactSum pm, pq[3], pa, pk, pi;
#pragma omp for schedule(static) nowait
    for (std::int64_t j = 0; j < n; ++j) {
      const auto i = static_cast<std::size_t>(j);
      const double m = p.mass[i];
      const double* v = &p.velocity[3 * i];
      const double v2 = dot3(v, v);
      pk.add(0.5 * m * v2);
      pi.add(m * p.internal_energy[i]);
      if (energies_only) continue;
      pm.add(m);
      for (int k = 0; k < 3; ++k) pq[k].add(m * v[k]);
      pa.add(m * std::sqrt(v2));
    }
#pragma omp critical(frag_sph_totals)
    {
      mass.merge(pm);
      for (int k = 0; k < 3; ++k) momentum[k].merge(pq[k]);
      abs_momentum.merge(pa);
      kinetic.merge(pk);
      internal.merge(pi);
    }
  }
  Totals t;
  t.mass = mass.value();
  for (int k = 0; k < 3; ++k) t.momentum[k] = momentum[k].value();
  t.abs_momentum = abs_momentum.value();
  t.kinetic = kinetic.value();
  t.internal = internal.value();
  return t;
}

std::int64_t first_non_finite(const Particles& p) {
  for (std::size_t i = 0; i < p.n; ++i) {
    bool ok = std::isfinite(p.density[i]) && std::isfinite(p.pressure[i]) && std::isfinite(p.sound_speed[i]) &&
              std::isfinite(p.internal_energy[i]) && std::isfinite(p.h[i]);
    for (int k = 0; k < 3; ++k) ok = ok && std::isfinite(p.position[3 * i + k]) && std::isfinite(p.velocity[3 * i + k]);
    for (int k = 0; k < 6; ++k) ok = ok && std::isfinite(p.stress_dev[6 * i + k]);
    if (!ok) return static_cast<std::int64_t>(i);
  }
  return -1;
}

double nearest_neighbour_cov(const Particles& p, const NeighbourList& nl, std::span<const std::int32_t> which,
                             int dim) {
  double sum = 0, sum2 = 0;
  std::size_t cnt = 0;
  for (const std::int32_t i : which) {
    double dmin = std::numeric_limits<double>::infinity();
    const double* xi = &p.position[3 * i];
    for (Idx k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const double* xj = &p.position[3 * nl.index[k]];
      const double r[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      dmin = std::min(dmin, std::sqrt(dot3(r, r)));
    }
    if (!std::isfinite(dmin)) continue;
    sum += dmin;
    sum2 += dmin * dmin;
    ++cnt;
  }
  if (cnt == 0) return 0.0;
  const double mean = sum / cnt;
  const double var = std::max(0.0, sum2 / cnt - mean * mean);
  return std::sqrt(var) / mean;
}

}  // namespace frag::sph
