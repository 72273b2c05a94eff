// Penalty contact of particles with quadrilateral faces or, in 2D, segments (see sph_contact.h).
#include "solver/sph_contact.h"

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "frag/exact_sum.h"

namespace frag::sph {

// (sph_contact.h)
void sort_cell_face_pairs(std::vector<std::pair<std::int64_t, std::int64_t>>& v,
                          std::vector<std::pair<std::int64_t, std::int64_t>>& tmp, std::int64_t max_key) {
  if (v.size() < 4096 || max_key < 0) {
    std::sort(v.begin(), v.end());
    return;
  }
  constexpr int kBits = 16;
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  // kept from call to call (512 kB: allocated and freed each time, it was
  // mapped and unmapped by malloc, page faults every cycle)
  static thread_local std::vector<std::size_t> count(kBuckets);
  tmp.resize(v.size());
  for (int shift = 0; shift < 64 && (max_key >> shift) > 0; shift += kBits) {
    std::fill(count.begin(), count.end(), 0);
    for (const auto& x : v) ++count[static_cast<std::size_t>(x.first >> shift) & (kBuckets - 1)];
    std::size_t sum = 0;
    for (auto& c : count) {
      const std::size_t n = c;
      c = sum;
      sum += n;
    }
    for (const auto& x : v) tmp[count[static_cast<std::size_t>(x.first >> shift) & (kBuckets - 1)]++] = x;
    v.swap(tmp);
  }
}

namespace {

struct FaceHit {
  double dist2 = std::numeric_limits<double>::infinity();  // squared distance to the closest point [m^2]
  double s = 0;                 // signed distance (negative behind the closest triangle) [m]
  double w[4] = {0, 0, 0, 0};   // weights of the closest point on the face's nodes (sum 1) [-]
  double n[3] = {0, 0, 0};      // unit vector from the closest point to the centre (on the surface: the normal) [-]
};

double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5): its barycentric weights (u, v, w) of a, b, c.
void closest_on_triangle(const double* p, const double* a, const double* b, const double* c, double bw[3]) {
  double ab[3], ac[3], ap[3];
  for (int k = 0; k < 3; ++k) {
    ab[k] = b[k] - a[k];
    ac[k] = c[k] - a[k];
    ap[k] = p[k] - a[k];
  }
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto set = [&](double u, double v, double w) { bw[0] = u, bw[1] = v, bw[2] = w; };
  if (d1 <= 0 && d2 <= 0) return set(1, 0, 0);
  double bp[3], cp[3];
  for (int k = 0; k < 3; ++k) {
    bp[k] = p[k] - b[k];
    cp[k] = p[k] - c[k];
  }
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return set(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return set(1 - v, v, 0);
  }
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return set(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return set(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return set(0, 1 - w, w);
  }
  const double den = 1.0 / (va + vb + vc);
  const double v = vb * den, w = vc * den;
  set(1 - v - w, v, w);
}

// The closest point of face (x0..x3) to x: the face as the four triangles
// (centroid, x_a, x_a+1), which cover it without gaps; the sign from the
// closest triangle's outward normal.
FaceHit closest(const double* X[4], const double* x) {
  FaceHit h;
  double c[3];
  for (int k = 0; k < 3; ++k) c[k] = 0.25 * (X[0][k] + X[1][k] + X[2][k] + X[3][k]);
  for (int a = 0; a < 4; ++a) {
    const double* A = X[a];
    const double* B = X[(a + 1) % 4];
    double bw[3];
    closest_on_triangle(x, c, A, B, bw);
    double q[3], dx[3];
    for (int k = 0; k < 3; ++k) {
      q[k] = bw[0] * c[k] + bw[1] * A[k] + bw[2] * B[k];
      dx[k] = x[k] - q[k];
    }
    const double d2 = dot(dx, dx);
    if (!(d2 < h.dist2)) continue;
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = A[k] - c[k];
      e2[k] = B[k] - c[k];
    }
    double nt[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double nn = std::sqrt(dot(nt, nt));
    if (!(nn > 0)) continue;
    h.dist2 = d2;
    const double dist = std::sqrt(d2), side = dot(dx, nt);
    const bool on = !(dist > 1e-9 * std::sqrt(nn));
    h.s = side < 0 && !on ? -dist : dist;
    for (int k = 0; k < 3; ++k) h.n[k] = on ? nt[k] / nn : dx[k] / dist;
    for (int b = 0; b < 4; ++b) h.w[b] = 0.25 * bw[0];
    h.w[a] += bw[1];
    h.w[(a + 1) % 4] += bw[2];
  }
  return h;
}

// The closest point of the segment (x0, x1) of the (x, y) plane to x (2D
// meshes: a boundary edge of a quadrilateral, nodes in its counter-clockwise
// order, so that the outward normal is the tangent turned clockwise,
// (dy, -dx)); the sign from that normal.
FaceHit closest_on_segment(const double* X[2], const double* x) {
  FaceHit h;
  const double* A = X[0];
  const double* B = X[1];
  const double ab[2] = {B[0] - A[0], B[1] - A[1]};
  const double l2 = ab[0] * ab[0] + ab[1] * ab[1];
  if (!(l2 > 0)) return h;  // a collapsed edge: no closest point (dist2 stays +inf)
  const double t = std::clamp(((x[0] - A[0]) * ab[0] + (x[1] - A[1]) * ab[1]) / l2, 0.0, 1.0);
  const double dx[3] = {x[0] - (A[0] + t * ab[0]), x[1] - (A[1] + t * ab[1]), 0.0};
  const double len = std::sqrt(l2);
  const double nt[3] = {ab[1] / len, -ab[0] / len, 0.0};
  h.dist2 = dot(dx, dx);
  const double dist = std::sqrt(h.dist2), side = dot(dx, nt);
  const bool on = !(dist > 1e-9 * len);
  h.s = side < 0 && !on ? -dist : dist;
  for (int k = 0; k < 3; ++k) h.n[k] = on ? nt[k] : dx[k] / dist;
  h.w[0] = 1.0 - t;
  h.w[1] = t;
  return h;
}

}  // namespace

void particle_face_contact(const ContactParams& prm, const ContactParticles& p, const ContactFaces& f, double dt,
                           ContactState& st, std::span<double> particle_force, std::span<double> node_force) {
  const std::int64_t np = static_cast<std::int64_t>(p.mass.size());
  const int npf = f.nodes_per_face;
  if (npf != 2 && npf != 4)
    throw std::invalid_argument("particle_face_contact: nodes_per_face is " + std::to_string(npf) + ", expected 2 or 4");
  const std::int64_t nf = static_cast<std::int64_t>(f.face_nodes.size()) / npf;
  st.gap.resize(np);
  // 0. faces binned in a uniform grid, each in the cells its box grown by
  //    rbin overlaps; (cell, face) pairs sorted: the faces of a cell in
  //    increasing index. rbin is the median particle radius: a particle of
  //    radius r <= rbin finds every face whose box grown by r holds its
  //    centre in its own cell; the larger ones (converted charge reaches ten
  //    times the median radius) scan the cells within r - rbin of it.
  //    Growing every box by the largest radius instead made the cells hold a
  //    large share of all faces (87% of a late Test 2 cycle in this
  //    function); by the 99th percentile radius, the particles and contact
  //    phase of the full Test 2 from 300 to 310 us took 32.1 s against 28.0 s
  //    with the median (the 3 mm sector to 400 us: 7% less), the same results.
  //    Any rbin gives the same result (it sets the cells, not what is
  //    found), so the median is taken again only when particles were added
  //    or every 64th evaluation (radii follow h): the selection over every
  //    radius in every evaluation was 2% of a run (the 3 mm sector).
  if (np > 0 && (static_cast<std::size_t>(np) != st.rbin_count || ++st.rbin_age >= 64)) {
    std::vector<double> rs(p.radius.begin(), p.radius.end());
    const auto q = rs.begin() + static_cast<std::ptrdiff_t>((rs.size() - 1) / 2);
    std::nth_element(rs.begin(), q, rs.end());
    st.rbin = *q;
    st.rbin_count = static_cast<std::size_t>(np);
    st.rbin_age = 0;
  }
  const double rbin = np > 0 ? st.rbin : 0.0;
  // The bounds of each face's nodes, once per evaluation (the grid below
  // grows them by rbin; each particle's box test grows them by its radius).
  st.box.resize(6 * static_cast<std::size_t>(nf));
  for (std::int64_t e = 0; e < nf; ++e) {
    double* b = &st.box[6 * static_cast<std::size_t>(e)];
    for (int k = 0; k < 3; ++k) {
      double lo_ = f.node_position[3 * f.face_nodes[npf * e] + k], hi_ = lo_;
      for (int a = 1; a < npf; ++a) {
        const double x = f.node_position[3 * f.face_nodes[npf * e + a] + k];
        lo_ = std::min(lo_, x);
        hi_ = std::max(hi_, x);
      }
      b[k] = lo_;
      b[3 + k] = hi_;
    }
  }
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, edge = 0;
  auto face_box = [&](std::int64_t e, double* blo, double* bhi) {
    const double* b = &st.box[6 * static_cast<std::size_t>(e)];
    for (int k = 0; k < 3; ++k) {
      blo[k] = b[k] - rbin;
      bhi[k] = b[3 + k] + rbin;
    }
  };
  // The faces searched here (ContactFaces::searched: a partition's own; all without).
  const bool all_searched = f.searched.empty();
  auto searched = [&](std::int64_t e) { return all_searched || f.searched[static_cast<std::size_t>(e)] != 0; };
  st.extent.clear();
  for (std::int64_t e = 0; e < nf; ++e) {
    if (!searched(e)) continue;
    double blo[3], bhi[3];
    face_box(e, blo, bhi);
    double ext = 0;
    const bool first = st.extent.empty();
    for (int k = 0; k < 3; ++k) {
      lo[k] = first ? blo[k] : std::min(lo[k], blo[k]);
      hi[k] = first ? bhi[k] : std::max(hi[k], bhi[k]);
      ext = std::max(ext, bhi[k] - blo[k]);
    }
    st.extent.push_back(ext);
  }
  const auto ns = static_cast<std::int64_t>(st.extent.size());  // faces searched
  // A hierarchical grid: level l has cubic cells of edge cell 4^l, cell the
  // median grown face box's largest side. A face goes to the lowest level
  // whose edge is at least half its grown box's largest side, and into every
  // cell of that level its grown box overlaps (at most 4 a side), so that
  // each particle still finds every face within reach in its own cell of
  // each level. (One level, every face binned in every cell of the median's
  // size it overlaps: once the charge's products had stretched their
  // elements to tens of cells, the default scene spent 96% of its cycles in
  // the contact, most of it binning and sorting (cell, face) pairs; cells of
  // the largest face, before that, put hundreds of faces in a cell: Test 2 in
  // a sector spent 0.7 s a cycle here.)
  if (ns > 0) {
    const auto mid = st.extent.begin() + ns / 2;
    std::nth_element(st.extent.begin(), mid, st.extent.end());
    edge = *mid;
  }
  const double cell = edge > 0 ? edge : 1.0;
  constexpr int kMaxLevels = 16;
  double ledge[kMaxLevels];  // edge of each level's cells [m]
  std::int64_t nc[kMaxLevels][3], base[kMaxLevels + 1];
  int levels = 1;
  {
    double emax = 0;
    for (double x : st.extent) emax = std::max(emax, x);
    ledge[0] = cell;
    while (levels < kMaxLevels && emax > 2.0 * ledge[levels - 1]) {
      ledge[levels] = 4.0 * ledge[levels - 1];
      ++levels;
    }
  }
  base[0] = 0;
  for (int l = 0; l < levels; ++l) {
    for (int k = 0; k < 3; ++k)
      nc[l][k] = ns > 0 ? static_cast<std::int64_t>(std::floor((hi[k] - lo[k]) / ledge[l])) + 1 : 1;
    base[l + 1] = base[l] + nc[l][0] * nc[l][1] * nc[l][2];
  }
  auto cell_at = [&](double x, int k, int l) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - lo[k]) / ledge[l])), 0, nc[l][k] - 1);
  };
  auto key = [&](int l, std::int64_t a, std::int64_t b, std::int64_t c) {
    return base[l] + a + nc[l][0] * (b + nc[l][1] * c);
  };
  bool used[kMaxLevels] = {};  // levels that hold a face
  st.bins.clear();
  for (std::int64_t e = 0; e < nf; ++e) {
    if (!searched(e)) continue;
    double blo[3], bhi[3];
    face_box(e, blo, bhi);
    double ext = 0;
    for (int k = 0; k < 3; ++k) ext = std::max(ext, bhi[k] - blo[k]);
    int l = 0;
    while (l + 1 < levels && ext > 2.0 * ledge[l]) ++l;
    used[l] = true;
    std::int64_t c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
      c0[k] = cell_at(blo[k], k, l);
      c1[k] = cell_at(bhi[k], k, l);
    }
    for (std::int64_t c = c0[2]; c <= c1[2]; ++c)
      for (std::int64_t b = c0[1]; b <= c1[1]; ++b)
        for (std::int64_t a = c0[0]; a <= c1[0]; ++a) st.bins.push_back({key(l, a, b, c), e});
  }
  sort_cell_face_pairs(st.bins, st.bins_scratch, base[levels] - 1);
  // The occupied cells, increasing, and where each one's faces start in bins
  // (one search per cell a particle looks at, instead of two over all entries).
  st.cell_key.clear();
  st.cell_start.clear();
  for (std::size_t q = 0; q < st.bins.size(); ++q)
    if (q == 0 || st.bins[q].first != st.bins[q - 1].first) {
      st.cell_key.push_back(st.bins[q].first);
      st.cell_start.push_back(q);
    }
  st.cell_start.push_back(st.bins.size());
  // 1. each particle: the face it penetrates most (ties: the lower index), and its force.
  //    The particles are visited cell by cell (their storage order is that
  //    of their conversion, scattered in space), so that the faces of a cell
  //    are read once for all its particles; each particle's result is its
  //    own, so the order changes nothing.
  st.order.resize(static_cast<std::size_t>(np));
  for (std::int64_t i = 0; i < np; ++i) {
    const double* x = &p.position[3 * i];
    st.order[static_cast<std::size_t>(i)] = {
        ns > 0 ? key(0, cell_at(x[0], 0, 0), cell_at(x[1], 1, 0), cell_at(x[2], 2, 0)) : 0, i};
  }
  sort_cell_face_pairs(st.order, st.bins_scratch, base[1] - 1);
  // Their centres and radii gathered in that order: a loop of independent
  // loads (the misses overlap), where the search's own loads of them, one
  // particle at a time at the head of a long iteration, stalled on each
  // (34% of the search's samples on the late full Test 2).
  st.order_hits.resize(static_cast<std::size_t>(np));
  st.order_x.resize(3 * static_cast<std::size_t>(np));
  st.order_r.resize(static_cast<std::size_t>(np));
  for (std::int64_t j = 0; j < np; ++j) {
    const std::int64_t i = st.order[static_cast<std::size_t>(j)].second;
    for (int k = 0; k < 3; ++k) st.order_x[3 * static_cast<std::size_t>(j) + k] = p.position[3 * i + k];
    st.order_r[static_cast<std::size_t>(j)] = p.radius[i];
  }
  // Dynamic chunks: in cell order the work per particle varies along the
  // list (dense cells together), and static halves left one thread waiting.
#pragma omp parallel for schedule(dynamic, 1024)
  for (std::int64_t j = 0; j < np; ++j) {
    const double* x = &st.order_x[3 * static_cast<std::size_t>(j)];
    const double r = st.order_r[static_cast<std::size_t>(j)];
    std::int64_t best = -1;
    FaceHit hb;
    // the cells within reach at each level: its own (r <= rbin), else those within r - rbin
    const double reach = r > rbin ? r - rbin : 0.0;
    bool inside = ns > 0;
    for (int k = 0; k < 3; ++k) inside = inside && x[k] + reach >= lo[k] && x[k] - reach <= hi[k];
    // face e, if the particle is within r of its nodes' bounds
    auto visit = [&](std::int64_t e) {
      const double* b = &st.box[6 * static_cast<std::size_t>(e)];
      bool in_box = true;
      for (int k = 0; k < 3 && in_box; ++k) in_box = x[k] >= b[k] - r && x[k] <= b[3 + k] + r;
      if (!in_box) return;
      const double* X[4];
      for (int a = 0; a < npf; ++a) X[a] = &f.node_position[3 * f.face_nodes[npf * e + a]];
      const FaceHit h = npf == 4 ? closest(X, x) : closest_on_segment(X, x);
      if (!(h.dist2 < std::numeric_limits<double>::infinity())) return;  // a degenerate face
      // ties: the lower index (a face binned in several cells is met more than once)
      if (best < 0 || h.dist2 < hb.dist2 || (h.dist2 == hb.dist2 && e < best)) {
        best = e;
        hb = h;
      }
    };
    for (int l = 0; inside && l < levels; ++l) {
      if (!used[l]) continue;
      std::int64_t q0[3], q1[3];
      for (int k = 0; k < 3; ++k) {
        q0[k] = cell_at(x[k] - reach, k, l);
        q1[k] = cell_at(x[k] + reach, k, l);
      }
      for (std::int64_t c = q0[2]; c <= q1[2]; ++c)
        for (std::int64_t b = q0[1]; b <= q1[1]; ++b)
          for (std::int64_t a = q0[0]; a <= q1[0]; ++a) {
            const std::int64_t kk = key(l, a, b, c);
            const auto ck = std::lower_bound(st.cell_key.begin(), st.cell_key.end(), kk);
            if (ck == st.cell_key.end() || *ck != kk) continue;
            const auto j = static_cast<std::size_t>(ck - st.cell_key.begin());
            for (std::size_t q = st.cell_start[j]; q < st.cell_start[j + 1]; ++q) visit(st.bins[q].second);
          }
    }
    // the hit in the search's order (stores in a row; those with a face
    // scattered to the particles below, the others only marked)
    ContactHit& h = st.order_hits[static_cast<std::size_t>(j)];
    h.key = -1;
    if (best < 0) continue;
    h.dist2 = hb.dist2;
    h.key = f.face_key.empty() ? best : f.face_key[static_cast<std::size_t>(best)];
    h.gap = hb.s - r;
    for (int a = 0; a < 4; ++a) h.w[a] = hb.w[a];
    for (int k = 0; k < 3; ++k) h.n[k] = hb.n[k];
    // what the force needs of the face: its nodes' mass (m*) and, when the
    // faces changed, their largest speed (jumped, below; read only then)
    double mf = 0, vmax = 0;
    bool fixed = false;
    for (int a = 0; a < npf; ++a) {
      const std::int64_t nd = f.face_nodes[npf * best + a];
      const double m = f.node_mass[nd];
      fixed = fixed || !(m > 0) || std::isinf(m);
      mf += m;
      if (f.changed && !f.node_velocity.empty()) {
        const double* u = &f.node_velocity[3 * nd];
        vmax = std::max(vmax, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
      }
    }
    h.face_mass = fixed ? std::numeric_limits<double>::infinity() : mf;
    h.face_speed = vmax;
  }
  // Each particle's hit: st.face[i] its face (-1 none), st.hits[i] the rest
  // where it has one (only those are scattered: most particles late in a
  // run are far from every surface). A partition: the hits of every rank's
  // faces merged first, every particle's record given (none: dist2 +inf,
  // key -1, the rest 0, the same on every rank).
  st.face.assign(static_cast<std::size_t>(np), -1);
  if (f.merge) {
    ContactHit none;
    none.dist2 = std::numeric_limits<double>::infinity();
    st.hits.assign(static_cast<std::size_t>(np), none);
  } else {
    st.hits.resize(static_cast<std::size_t>(np));
  }
  for (std::int64_t j = 0; j < np; ++j) {
    const ContactHit& h = st.order_hits[static_cast<std::size_t>(j)];
    if (h.key < 0) continue;
    const auto i = static_cast<std::size_t>(st.order[static_cast<std::size_t>(j)].second);
    st.hits[i] = h;
    st.face[i] = h.key;
  }
  if (f.merge) {
    f.merge(st.hits);
    for (std::int64_t i = 0; i < np; ++i) st.face[i] = st.hits[static_cast<std::size_t>(i)].key;
  }
  // The face of this list with key k (the reactions' nodes), -1 when it is another rank's.
  auto local_face = [&](std::int64_t k) -> std::int64_t {
    if (f.face_key.empty()) return k;
    const auto it = std::lower_bound(f.face_key.begin(), f.face_key.end(), k);
    return it != f.face_key.end() && *it == k ? it - f.face_key.begin() : -1;
  };
  // 2. forces, reactions added in particle order (thread-count independent)
  st.contacts = 0;
  frag::ExactSum energy;  // the springs' energy, the same in any particle order (frag/exact_sum.h)
  st.heat.assign(static_cast<std::size_t>(np), 0.0);
  const bool forgive = !p.gap_offset.empty();
  const bool springs = forgive && !p.stiffness.empty() && !p.side.empty();
  // Did the surface under particle i jump since the last evaluation (its gap
  // changed by more than the motion of the particle and of face e's nodes allows)?
  auto jumped = [&](std::int64_t i, double gap, double vmax) {
    if (!(f.motion_dt > 0) || p.velocity.empty()) return true;
    const double* v = &p.velocity[3 * i];
    const double reach = 1.5 * (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + vmax) * f.motion_dt;
    return std::abs(gap - p.last_gap[i]) > reach + 1e-9 * p.radius[i];
  };
  for (std::int64_t i = 0; i < np; ++i) {
    std::int64_t e = st.face[i];
    const ContactHit* hit = e >= 0 ? &st.hits[static_cast<std::size_t>(i)] : nullptr;
    double gap = 0, side_i = 1.0, normal[3] = {0, 0, 0};
    st.gap[i] = 0.0;
    const bool no_face = e < 0;  // no surface within reach
    bool through = false;        // the centre is more than r behind the surface (below)
    if (e >= 0) {
      // the side of the surface: that of the closest triangle, or, while the
      // spring is loaded, the side it was loaded from (a centre pushed onto
      // the surface is not flipped through it: the energy stays continuous)
      const double r = p.radius[i], raw = hit->gap + r, dist = std::abs(raw);
      const double side = springs && p.stiffness[i] > 0 ? p.side[i] : raw < 0 ? -1.0 : 1.0;
      gap = side * dist - r;
      side_i = side;
      st.gap[i] = gap;
      for (int k = 0; k < 3; ++k) normal[k] = hit->n[k] * side;
      if (springs) {
        // a relaxed spring that turns to the other side starts anew (its gap jumps by 2 dist)
        if (p.side[i] != side) p.gap_offset[i] = std::numeric_limits<double>::quiet_NaN();
        p.side[i] = side;
      }
      // Out of contact: in front of the surface, or more than r behind it. The
      // search finds every face within r of the centre (binned with rbin and the cells within r - rbin, box
      // test with r) but not all the farther ones, so beyond r the closest
      // face found can change from one step to the next with the distance
      // jumping by millimetres (Test 2 in a sector: a spring took 3 kJ in one
      // step so). A centre that deep has passed through the surface.
      through = gap < 0.0 && dist > r;
      if (!(gap < 0.0) || through) e = st.face[i] = -1;
    }
    if (forgive) {
      double& g0 = p.gap_offset[i];
      if (e < 0) {
        // A spring still loaded at the last evaluation whose surface is lost
        // lets go at once: the energy it holds heats the particle. It is
        // taken where the centre crossed the depth r (g = -2r) when it passed
        // through, else (its face gone) at the last evaluation's gap. (One
        // that leaves in front of the surface has relaxed on the way: g0 >= g.)
        if ((no_face || through) && springs && p.stiffness[i] > 0 && !std::isnan(g0) && !p.last_gap.empty()) {
          const double at = through ? -2.0 * p.radius[i] : p.last_gap[i];
          const double c = std::min(0.0, at - g0);
          st.heat[static_cast<std::size_t>(i)] = 0.5 * p.stiffness[i] * c * c;
        }
        g0 = std::numeric_limits<double>::quiet_NaN();
      } else {
        if (std::isnan(g0)) {
          g0 = std::min(0.0, gap);  // entering: the penetration it comes with is forgiven
        } else if (f.changed && !p.last_gap.empty() && jumped(i, gap, hit->face_speed)) {
          g0 = std::min(0.0, gap - std::min(0.0, p.last_gap[i] - g0));  // new surface: the spring kept
        }
        g0 = std::min(0.0, std::max(g0, gap));
        // A spring loaded from behind the surface (side -1: g = -dist - r
        // <= -r) must relax by the time the centre reaches the surface, else
        // it holds the particle in a double well about the surface whose cusp
        // (the force turns over as the centre crosses) the leapfrog does not
        // integrate: such a particle gained kilojoules. A re-based spring
        // (new surface) can have g0 > -r; it is released to g0 = -r and the
        // energy it loses becomes the particle's heat (ContactState::heat).
        if (springs && side_i < 0 && g0 > -p.radius[i]) {
          const double k_old = p.stiffness[i] > 0 ? p.stiffness[i] : 0.0;
          const double c_old = std::min(0.0, gap - g0), c_new = std::min(0.0, gap + p.radius[i]);
          st.heat[static_cast<std::size_t>(i)] = 0.5 * k_old * (c_old * c_old - c_new * c_new);
          g0 = -p.radius[i];
        }
      }
      if (!p.last_gap.empty()) p.last_gap[i] = gap;
      gap -= e < 0 ? 0.0 : g0;
      if (e < 0 || !(gap < 0.0)) {  // the spring is relaxed: it may take a new stiffness and side
        if (!p.stiffness.empty()) p.stiffness[i] = 0;
        continue;
      }
    }
    if (e < 0) continue;
    ++st.contacts;
    const double mf = hit->face_mass;
    const double mi = p.mass[i];
    const double mstar = std::isinf(mf) ? mi : mi * mf / (mi + mf);
    const double tau = p.time_scale.empty() ? dt : p.time_scale[i];
    double k = prm.penalty_scale * mstar / (tau * tau);
    if (!p.stiffness.empty()) {  // the spring of a contact keeps its stiffness
      if (p.stiffness[i] > 0) k = p.stiffness[i];
      p.stiffness[i] = k;
    }
    const double fmag = -k * gap;
    energy.add(0.5 * k * gap * gap);
    const std::int64_t le = local_face(e);  // -1: the face and its nodes are another rank's
    for (int c = 0; c < 3; ++c) {
      const double F = fmag * normal[c];
      particle_force[3 * i + c] += F;
      for (int a = 0; le >= 0 && a < npf; ++a) node_force[3 * f.face_nodes[npf * le + a] + c] -= F * hit->w[a];
    }
  }
  st.energy = energy.value();
}

}  // namespace frag::sph
