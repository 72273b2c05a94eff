// Particle-face penalty contact (solver/sph_contact.h): one particle striking
// a quadrilateral face obliquely. Facts: the particle never passes through the
// face (its centre stays on the outer side, penetration of its radius well
// below the radius); the contact is frictionless and elastic (tangential
// velocity kept exactly, normal speed restored to second order in the step:
// within 1 m/s of 100 against a fixed face or segment (measured 100.49),
// 1.5 m/s of the 60 m/s a free face of 4 m sends it back at (58.6, 59.2));
// particle and mesh
// exchange equal and opposite impulses (momentum to round-off), for a fixed
// face and for a free face whose nodes move.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdint>
#include <random>
#include <utility>
#include <cstring>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "solver/sph_contact.h"

using namespace frag::sph;

namespace {
// One particle's spring state carried between evaluations (sph_contact.h
// ContactParticles), given to the contact with the particle's velocity u.
struct Spring {
  double g0 = std::nan(""), last_gap = 0, k = 0, side = 1;
  void attach(ContactParticles& cp, std::span<const double> u) {
    cp.velocity = u;
    cp.gap_offset = {&g0, 1};
    cp.last_gap = {&last_gap, 1};
    cp.stiffness = {&k, 1};
    cp.side = {&side, 1};
  }
};

struct Result {
  double min_d = 1e30;    // smallest signed distance of the centre from the face plane [m]
  double vz_after = 0, vx_after = 0;
  double momentum_error = 0;  // |total momentum change| / (m |v0|)
  double vmag = 0;
};

// segment: the 2D form (nodes_per_face 2), an edge of the (x, y) plane from
// (a, 0) to (-a, 0), outward normal +y (the tangent turned clockwise), struck
// along -y; the face's figures are then along y (n = 1) instead of z.
// changing: the face list is reported changed at every evaluation (as in a
// run where elements convert somewhere every step), with the springs' state
// and the motion since the last evaluation given (sph_contact.h); motion_dt
// 0 re-bases every loaded spring, as before.
Result strike(bool fixed, bool segment = false, bool changing = false, bool motion = true) {
  const double a = 1e-3, r = 0.25e-3, m = 1e-3, v = 100.0, vx = 30.0, dt = 2e-8;
  const int npf = segment ? 2 : 4, n = segment ? 1 : 2;  // nodes per face; the normal's axis
  std::vector<double> X = segment ? std::vector<double>{a, 0, 0, -a, 0, 0}
                                  : std::vector<double>{-a, -a, 0, a, -a, 0, a, a, 0, -a, a, 0};  // normal +z
  std::vector<double> V(3 * npf, 0.0);
  const std::vector<std::int64_t> faces = segment ? std::vector<std::int64_t>{0, 1} : std::vector<std::int64_t>{0, 1, 2, 3};
  // 0: fixed; the free segment's nodes carry the face's 4 m (the same collision)
  std::vector<double> M(npf, fixed ? 0.0 : 4.0 * m / npf);
  double x[3] = {0.2 * a, -0.1 * a, r + 3 * v * dt}, u[3] = {vx, 0, -v};
  if (segment) {
    x[1] = r + 3 * v * dt, x[2] = 0;
    u[1] = -v, u[2] = 0;
  }
  double mass = m, rad = r;
  const double P0[3] = {m * u[0], m * u[1], m * u[2]};
  double node_impulse[3] = {0, 0, 0};
  ContactParams prm;
  ContactState st;
  Result res;
  bool touched = false;
  Spring spring;
  for (int s = 0; s < 2000; ++s) {
    std::vector<double> fp(3, 0.0), fn(3 * npf, 0.0);
    ContactParticles cp{x, {&mass, 1}, {&rad, 1}};
    if (changing) spring.attach(cp, u);
    ContactFaces cf{faces, X, V, M};
    cf.nodes_per_face = npf;
    cf.changed = changing && s > 0;
    cf.motion_dt = motion ? dt : 0.0;
    particle_face_contact(prm, cp, cf, dt, st, fp, fn);
    touched = touched || st.contacts > 0;
    for (int c = 0; c < 3; ++c) {
      u[c] += fp[c] / m * dt;
      for (int nd = 0; nd < npf; ++nd) {
        node_impulse[c] += fn[3 * nd + c] * dt;
        if (!fixed) V[3 * nd + c] += fn[3 * nd + c] / M[nd] * dt;
      }
    }
    for (int c = 0; c < 3; ++c) x[c] += u[c] * dt;
    if (!fixed)
      for (int k = 0; k < 3 * npf; ++k) X[k] += V[k] * dt;
    double zc = 0;
    for (int nd = 0; nd < npf; ++nd) zc += X[3 * nd + n] / npf;
    res.min_d = std::min(res.min_d, x[n] - zc);
    if (touched && st.contacts == 0 && u[n] > 0) break;
  }
  EXPECT_TRUE(touched);
  double dP = 0;
  for (int c = 0; c < 3; ++c) {
    // particle's momentum change plus the impulse given to the nodes
    double e = m * u[c] - P0[c] + node_impulse[c];
    if (!fixed) {  // and the nodes' own momentum equals that impulse
      double pn = 0;
      for (int nd = 0; nd < npf; ++nd) pn += M[nd] * V[3 * nd + c];
      EXPECT_NEAR(pn, node_impulse[c], 1e-12 * m * v);
    }
    dP = std::max(dP, std::abs(e));
  }
  res.momentum_error = dP / (m * v);
  res.vz_after = u[n];
  res.vx_after = u[0];
  return res;
}
}  // namespace

TEST(SphContact, ParticleBouncesOffAFixedFace) {
  const Result r = strike(true);
  std::printf("fixed face: min centre distance %.4g m (radius 2.5e-4), vz after %.5g, vx after %.5g, momentum error %.3g\n",
              r.min_d, r.vz_after, r.vx_after, r.momentum_error);
  EXPECT_GT(r.min_d, 0.5 * 0.25e-3);       // less than half the radius pressed in
  EXPECT_NEAR(r.vz_after, 100.0, 1.0);     // elastic rebound
  EXPECT_NEAR(r.vx_after, 30.0, 1e-9);     // frictionless: the force along the normal, +z to round-off
  EXPECT_LT(r.momentum_error, 1e-12);
}

// Faces reported changed at every step (conversions elsewhere) while the
// particle is in contact: the surface under it did not jump, so its spring
// works on and the rebound stays elastic (normal speed within 1 m/s of 100).
// Re-basing the spring at every change (motion_dt 0) froze its compression
// at that of the step before: here the spring never loaded and the particle
// went through the face (measured: vz -100 m/s after); in the default scene's
// run to 135 us, loaded springs pushed at constant force and pumped in 23% of
// the released energy.
TEST(SphContact, SpringWorksOnWhileOtherFacesChange) {
  const Result r = strike(true, false, true, true);
  std::printf("faces changing every step: vz after %.5g\n", r.vz_after);
  EXPECT_GT(r.min_d, 0.5 * 0.25e-3);
  EXPECT_NEAR(r.vz_after, 100.0, 1.0);
  EXPECT_NEAR(r.vx_after, 30.0, 1e-9);
}

TEST(SphContact, ParticleAndFreeFaceConserveMomentum) {
  const Result r = strike(false);
  std::printf("free face: min centre distance %.4g m, vz after %.5g, momentum error %.3g\n", r.min_d, r.vz_after,
              r.momentum_error);
  EXPECT_GT(r.min_d, 0.5 * 0.25e-3);
  EXPECT_LT(r.momentum_error, 1e-12);
  // equal masses (particle m, face 4 m): elastic 1D collision gives the particle
  // (m - 4m)/(m + 4m) v = -0.6 v, i.e. it rebounds at 60 m/s
  EXPECT_NEAR(r.vz_after, 60.0, 1.5);
}

// A particle driven through the surface from behind (its spring loaded from
// the inside of a slab between a top face at z = 0 and a tilted bottom face,
// r = 0.25 mm, 3 km/s inwards): once its centre is more than r behind the
// surface the search no longer sees every face (here the top face drops out
// of the box test and the bottom one, 1.8 r to 2.1 r away, is found instead),
// so the particle must be out of contact there, its loaded spring released
// into heat. Before, the distance jumped to the bottom face's with the
// spring's rest length kept: KE + spring energy rose by 66% and the particle
// left at 3,763 m/s (Test 2 in a sector: a spring took 3 kJ in one step).
// Facts: KE + spring energy + heat keeps its initial value to 2% over the
// whole passage (measured 0.086%), and no force acts once the centre is
// deeper than r.
TEST(SphContact, ParticleThroughTheSurfaceLetsGoOfItsSpring) {
  const double a = 1e-3, r = 0.25e-3, m = 1e-3, v = 3000.0, dt = 5e-9, tau = 10 * dt;  // tau: as h / c in the solver
  // top face (outward +z) and bottom face z = -4r + x (outward down: reversed order)
  const std::vector<double> X = {-a, -a, 0, a, -a, 0, a, a, 0, -a, a, 0,
                                 -a, -a, -4 * r - a, -a, a, -4 * r - a, a, a, -4 * r + a, a, -a, -4 * r + a};
  const std::vector<double> V(X.size(), 0.0), M(X.size() / 3, 0.0);
  const std::vector<std::int64_t> faces = {0, 1, 2, 3, 4, 5, 6, 7};
  double x[3] = {0, 0, -0.5 * r}, u[3] = {0, 0, -v}, mass = m, rad = r, time_scale = tau;
  Spring spring;
  double heat = 0;
  ContactParams prm;
  ContactState st;
  const double e0 = 0.5 * m * v * v;
  double worst = 0, released_at = 0;
  bool loaded = false, released = false;
  for (int s = 0; s < 400; ++s) {
    std::vector<double> fp(3, 0.0), fn(X.size(), 0.0);
    ContactParticles cp{x, {&mass, 1}, {&rad, 1}, {&time_scale, 1}};
    spring.attach(cp, u);
    ContactFaces cf{faces, X, V, M};
    cf.motion_dt = dt;
    particle_face_contact(prm, cp, cf, dt, st, fp, fn);
    heat += st.heat[0];
    loaded = loaded || st.energy > 0;
    if (loaded && st.contacts == 0 && !released) released = true, released_at = -x[2];
    if (-x[2] > r * (1 + 1e-9)) {  // deeper than r behind the top face, nearer it than the bottom one
      EXPECT_EQ(st.contacts, 0u) << "step " << s << ", depth " << -x[2] / r << " r";
      EXPECT_EQ(fp[2], 0.0);
    }
    // energy at t^n: the kinetic energy at the mid-steps around it
    const double u_prev = u[2];
    for (int c = 0; c < 3; ++c) u[c] += fp[c] / m * dt;
    const double ke = 0.25 * m * (u_prev * u_prev + u[2] * u[2]);
    if (s > 0) worst = std::max(worst, std::abs(ke + st.energy + heat - e0) / e0);
    for (int c = 0; c < 3; ++c) x[c] += u[c] * dt;
    if (x[2] < -3 * r) break;
  }
  std::printf("through the surface: released at depth %.3g r, heat %.3g of KE0 %.3g J, worst energy change %.3g, vz after %.5g\n",
              released_at / r, heat, e0, worst, u[2]);
  EXPECT_TRUE(loaded);
  EXPECT_TRUE(released);
  EXPECT_GT(heat, 0.0);
  EXPECT_LT(worst, 0.02);
}

// The same in 2D, against a segment (sph_contact.h nodes_per_face = 2): the
// centre stays outside, the rebound is elastic and frictionless, momentum is
// exchanged to round-off, and a free segment of mass 4m sends the particle
// back at (m - 4m)/(m + 4m) v.
TEST(SphContact, ParticleBouncesOffAFixedSegment) {
  const Result r = strike(true, true);
  std::printf("fixed segment: min centre distance %.4g m (radius 2.5e-4), vy after %.5g, vx after %.5g, momentum error %.3g\n",
              r.min_d, r.vz_after, r.vx_after, r.momentum_error);
  EXPECT_GT(r.min_d, 0.5 * 0.25e-3);
  EXPECT_NEAR(r.vz_after, 100.0, 1.0);
  EXPECT_NEAR(r.vx_after, 30.0, 1e-9);
  EXPECT_LT(r.momentum_error, 1e-12);
}

TEST(SphContact, ParticleAndFreeSegmentConserveMomentum) {
  const Result r = strike(false, true);
  std::printf("free segment: min centre distance %.4g m, vy after %.5g, momentum error %.3g\n", r.min_d, r.vz_after,
              r.momentum_error);
  EXPECT_GT(r.min_d, 0.5 * 0.25e-3);
  EXPECT_LT(r.momentum_error, 1e-12);
  EXPECT_NEAR(r.vz_after, 60.0, 1.5);
}

namespace {

// The face grid against every face one by one, on a wavy surface of m x m
// faces whose node lines are at xs (in x and y); particles of radius r(k).
void check_grid_against_every_face(const std::vector<double>& xs, const std::function<double(int)>& radius) {
  const int m = static_cast<int>(xs.size()) - 1;
  const double a = 1e-3, span = xs.back();
  std::vector<double> X;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= m; ++i) {
      X.push_back(xs[static_cast<std::size_t>(i)]);
      X.push_back(xs[static_cast<std::size_t>(j)]);
      X.push_back(0.2 * a * std::sin(0.7 * i) * std::cos(0.5 * j));
    }
  std::vector<std::int64_t> faces;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const std::int64_t n0 = j * (m + 1) + i;
      faces.insert(faces.end(), {n0, n0 + 1, n0 + m + 2, n0 + m + 1});
    }
  std::vector<double> V(X.size(), 0.0), M(X.size() / 3, 1e-3);
  std::vector<double> px, pm, pr;
  unsigned s = 7u;
  auto rnd = [&] {
    s = s * 1664525u + 1013904223u;
    return (s >> 8) / 16777216.0;
  };
  for (int k = 0; k < 400; ++k) {
    const bool edge = k % 10 == 0;
    px.push_back(edge ? xs[static_cast<std::size_t>(1 + k % (m - 1))] : rnd() * span);
    px.push_back(rnd() * span);
    px.push_back((rnd() * 0.8 - 0.3) * a);
    pm.push_back(1e-4);
    pr.push_back(radius(k));
  }
  const std::size_t np = pm.size();
  ContactParams prm;
  ContactState st;
  std::vector<double> fp(3 * np, 0.0), fn(X.size(), 0.0);
  particle_face_contact(prm, {px, pm, pr}, {faces, X, V, M}, 1e-8, st, fp, fn);
  EXPECT_GT(st.contacts, 50u);
  for (int c = 0; c < 3; ++c) {
    double sum = 0, mag = 0;
    for (std::size_t i = 0; i < np; ++i) sum += fp[3 * i + c], mag += std::abs(fp[3 * i + c]);
    for (std::size_t n = 0; n < M.size(); ++n) sum += fn[3 * n + c];
    EXPECT_LE(std::abs(sum), 1e-12 * mag + 1e-300) << c;
  }
  ContactState one;
  std::vector<double> f1(3, 0.0), n1(X.size(), 0.0);  // forces of the one-face calls (not checked)
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);  // 160000 one-particle calls: no thread start-up each
  for (std::size_t i = 0; i < np; ++i) {
    std::int64_t best = -1;
    double gbest = 0;
    for (std::size_t e = 0; e < faces.size() / 4; ++e) {
      particle_face_contact(prm, {std::span<const double>(&px[3 * i], 3), {&pm[i], 1}, {&pr[i], 1}},
                            {std::span<const std::int64_t>(&faces[4 * e], 4), X, V, M}, 1e-8, one, f1, n1);
      if (one.face[0] >= 0 && (best < 0 || std::abs(one.gap[0] + pr[i]) < std::abs(gbest + pr[i]))) {
        best = static_cast<std::int64_t>(e);
        gbest = one.gap[0];
      }
    }
    EXPECT_EQ(st.face[i], best) << "particle " << i;
    if (best >= 0) {
      EXPECT_EQ(st.gap[i], gbest);
    }
  }
  omp_set_num_threads(threads);
}

}  // namespace

// The face grid finds, for every particle, the same face as testing every
// face one by one (the closest of those in reach; a wavy surface of 20 x 20 faces, 400 particles at
// heights across the contact range, some on shared edges), and the forces
// on particles and nodes sum to zero (momentum to round-off).
TEST(SphContact, FaceGridSameAsEveryFace) {
  std::vector<double> xs;
  for (int i = 0; i <= 20; ++i) xs.push_back(i * 1e-3);
  check_grid_against_every_face(xs, [](int) { return 0.25e-3; });
}

// The same with faces of very different sizes (node lines 1 mm apart, and
// every fifth gap 40 mm: faces 1-40 mm a side and 40 x 40 mm, in three levels
// of the hierarchical grid) and radii from 0.1 to 2.5 mm (some above the
// median, which scan the cells within reach).
TEST(SphContact, FaceGridSameAsEveryFaceWithStretchedFaces) {
  std::vector<double> xs{0.0};
  for (int i = 1; i <= 20; ++i) xs.push_back(xs.back() + (i % 5 == 0 ? 40e-3 : 1e-3));
  check_grid_against_every_face(xs, [](int k) { return k % 7 == 0 ? 2.5e-3 : k % 3 == 0 ? 0.1e-3 : 0.25e-3; });
}

// The contact gives the same bits on 1 and 2 threads (each particle finds its
// face alone; reactions added in particle order).
TEST(SphContact, SameBitsOnOneAndTwoThreads) {
  const int m = 12;
  const double a = 1e-3;
  std::vector<double> X;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= m; ++i) X.insert(X.end(), {i * a, j * a, 0.1 * a * std::sin(1.3 * i + 0.4 * j)});
  std::vector<std::int64_t> faces;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const std::int64_t n0 = j * (m + 1) + i;
      faces.insert(faces.end(), {n0, n0 + 1, n0 + m + 2, n0 + m + 1});
    }
  std::vector<double> V(X.size(), 0.0), M(X.size() / 3, 2e-3), px, pm, pr;
  for (int k = 0; k < 2000; ++k) {
    px.insert(px.end(), {(k % 47) * 0.255 * a, (k % 43) * 0.27 * a, ((k % 13) / 13.0 - 0.4) * 0.6 * a});
    pm.push_back(1e-4);
    pr.push_back(0.25e-3);
  }
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    ContactState st;
    std::vector<double> fp(px.size(), 0.0), fn(X.size(), 0.0);
    particle_face_contact({}, {px, pm, pr}, {faces, X, V, M}, 1e-8, st, fp, fn);
    fp.insert(fp.end(), fn.begin(), fn.end());
    return fp;
  };
  const int threads = omp_get_max_threads();
  const std::vector<double> a1 = run(1), a2 = run(2);
  omp_set_num_threads(threads);
  ASSERT_EQ(a1.size(), a2.size());
  EXPECT_EQ(0, std::memcmp(a1.data(), a2.data(), a1.size() * sizeof(double)));
  double nonzero = 0;
  for (const double v : a1) nonzero += v != 0.0;
  EXPECT_GT(nonzero, 100);
}

// The face grid's sort (sort_cell_face_pairs): pairs pushed face by face,
// several cells per face, cells spread over 40 bits (three radix passes),
// come out exactly as std::sort orders them; so too a few pairs and a
// single cell.
TEST(SphContact, FaceGridSortIsStdSortsOrder) {
  std::mt19937_64 rng(7);
  for (const std::int64_t max_key : {std::int64_t{0}, std::int64_t{1000}, (std::int64_t{1} << 40) - 1}) {
    for (const std::size_t faces : {std::size_t{10}, std::size_t{20000}}) {
      std::uniform_int_distribution<std::int64_t> cell(0, max_key);
      std::vector<std::pair<std::int64_t, std::int64_t>> v, tmp;
      for (std::size_t f = 0; f < faces; ++f)
        for (int k = 0; k < 1 + static_cast<int>(f % 3); ++k) v.push_back({cell(rng), static_cast<std::int64_t>(f)});
      auto want = v;
      std::sort(want.begin(), want.end());
      frag::sph::sort_cell_face_pairs(v, tmp, max_key);
      EXPECT_EQ(v, want) << "max_key " << max_key << ", " << faces << " faces";
    }
  }
}
