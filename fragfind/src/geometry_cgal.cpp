// The only translation unit that includes CGAL (about 13 s and 1 GB to
// compile): the convex hull of a fragment's nodes and CGAL's optimal oriented
// bounding box. Linked privately into fragfind_lib.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/optimal_bounding_box.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "fragfind/kernels.h"

namespace frag::fragfind {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The distinct points. CGAL 5.5's quickhull reads past its buffers when a point
// repeats (CGAL issue #6543: it erases the same list iterator twice); nodes of a
// crushed element can coincide exactly, so duplicates are removed first.
std::vector<Point> to_points(std::span<const double> pts) {
  std::vector<Point> p;
  p.reserve(pts.size() / 3);
  for (std::size_t i = 0; i + 2 < pts.size(); i += 3) p.emplace_back(pts[i], pts[i + 1], pts[i + 2]);
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  return p;
}
}  // namespace

HullResult convex_hull(std::span<const double> pts) {
  HullResult r{kNaN, kNaN};
  auto p = to_points(pts);
  if (p.size() < 4) return r;
  // Triangle soup output (cheaper than a Surface_mesh): hull vertices and
  // triangles as index triples, outward oriented.
  std::vector<Point> hv;
  std::vector<std::array<std::size_t, 3>> tri;
  CGAL::convex_hull_3(p.begin(), p.end(), hv, tri);
  if (tri.size() < 4 || hv.size() < 4) return r;  // flat or degenerate set
  // Volume and area from the triangles. CGAL's face order depends on memory
  // addresses (it differs between threads), so the terms are made canonical
  // before summing: each triangle rotated to start at its smallest vertex,
  // and the terms summed in ascending order. Volume about the lowest vertex.
  Point o = hv[0];
  for (const auto& v : hv)
    if (v < o) o = v;
  std::vector<double> areas, vols;
  areas.reserve(tri.size());
  vols.reserve(tri.size());
  for (const auto& t0 : tri) {
    std::array<std::size_t, 3> t = t0;
    int m = 0;
    for (int i = 1; i < 3; ++i)
      if (hv[t[i]] < hv[t[m]]) m = i;
    std::rotate(t.begin(), t.begin() + m, t.end());
    const Point &a = hv[t[0]], &b = hv[t[1]], &c = hv[t[2]];
    const double ab[3] = {b.x() - a.x(), b.y() - a.y(), b.z() - a.z()};
    const double ac[3] = {c.x() - a.x(), c.y() - a.y(), c.z() - a.z()};
    const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
    areas.push_back(0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
    const double oa[3] = {a.x() - o.x(), a.y() - o.y(), a.z() - o.z()};
    vols.push_back((oa[0] * n[0] + oa[1] * n[1] + oa[2] * n[2]) / 6.0);
  }
  std::sort(areas.begin(), areas.end());
  std::sort(vols.begin(), vols.end());
  double vol = 0, area = 0;
  for (double x : areas) area += x;
  for (double x : vols) vol += x;
  r.volume = std::abs(vol);
  r.area = area;
  return r;
}

std::array<double, 3> optimal_box(std::span<const double> pts) {
  std::array<double, 3> len{kNaN, kNaN, kNaN};
  auto p = to_points(pts);
  if (p.size() < 4) return len;
  std::array<Point, 8> c;
  CGAL::oriented_bounding_box(p, c, CGAL::parameters::use_convex_hull(true).random_seed(0));  // fixed seed: same box every run
  // The three edges at corner 0: of the 7 vectors from it, the mutually
  // orthogonal triple (independent of CGAL's corner order).
  double d[7][3], n[7];
  for (int i = 0; i < 7; ++i) {
    d[i][0] = c[i + 1].x() - c[0].x();
    d[i][1] = c[i + 1].y() - c[0].y();
    d[i][2] = c[i + 1].z() - c[0].z();
    n[i] = std::sqrt(d[i][0] * d[i][0] + d[i][1] * d[i][1] + d[i][2] * d[i][2]);
  }
  auto cosine = [&](int a, int b) {
    if (n[a] == 0 || n[b] == 0) return 0.0;
    return std::abs(d[a][0] * d[b][0] + d[a][1] * d[b][1] + d[a][2] * d[b][2]) / (n[a] * n[b]);
  };
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 7; ++a)
    for (int b = a + 1; b < 7; ++b)
      for (int e = b + 1; e < 7; ++e) {
        // The edges are the orthogonal triple whose lengths sum in squares to the space diagonal.
        const double s = cosine(a, b) + cosine(a, e) + cosine(b, e);
        if (s < best) {
          best = s;
          len = {n[a], n[b], n[e]};
        }
      }
  std::sort(len.begin(), len.end(), [](double x, double y) { return x > y; });
  return len;
}

}  // namespace frag::fragfind
