// The only translation unit that includes CGAL (about 13 s and 1 GB to
// compile): the convex hull of a fragment's nodes and CGAL's optimal oriented
// bounding box. Linked privately into fragfind_lib.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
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
using DT = CGAL::Delaunay_triangulation_3<K>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The distinct points, sorted (a fixed insertion order: the same hull terms on any thread).
std::vector<Point> to_points(std::span<const double> pts) {
  std::vector<Point> p;
  p.reserve(pts.size() / 3);
  for (std::size_t i = 0; i + 2 < pts.size(); i += 3) p.emplace_back(pts[i], pts[i + 1], pts[i + 2]);
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  return p;
}

double tet_volume(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double u[3] = {b.x() - a.x(), b.y() - a.y(), b.z() - a.z()};
  const double v[3] = {c.x() - a.x(), c.y() - a.y(), c.z() - a.z()};
  const double w[3] = {d.x() - a.x(), d.y() - a.y(), d.z() - a.z()};
  return std::abs(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                  u[2] * (v[0] * w[1] - v[1] * w[0])) / 6.0;
}

double triangle_area(const Point& a, const Point& b, const Point& c) {
  const double u[3] = {b.x() - a.x(), b.y() - a.y(), b.z() - a.z()};
  const double v[3] = {c.x() - a.x(), c.y() - a.y(), c.z() - a.z()};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

double sorted_sum(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

// The hull from a Delaunay triangulation (exact predicates): its finite cells fill
// the hull, the facets facing the infinite vertex are the hull's surface. CGAL
// 5.5's quickhull (convex_hull_3) reads out of bounds on some inputs (CGAL issue
// #6543; it crashed here on a real run and on a sorted regular block), so it is
// not used. Terms are summed in sorted order, so the result does not depend on
// CGAL's internal cell order.
HullResult convex_hull(std::span<const double> pts) {
  HullResult r{kNaN, kNaN};
  auto p = to_points(pts);
  if (p.size() < 4) return r;
  DT dt(p.begin(), p.end());
  if (dt.dimension() < 3) return r;  // flat or degenerate set
  std::vector<double> vols, areas;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
    vols.push_back(tet_volume(c->vertex(0)->point(), c->vertex(1)->point(), c->vertex(2)->point(),
                              c->vertex(3)->point()));
  std::vector<DT::Cell_handle> outside;
  dt.incident_cells(dt.infinite_vertex(), std::back_inserter(outside));
  for (auto c : outside) {
    const int i = c->index(dt.infinite_vertex());
    areas.push_back(triangle_area(c->vertex((i + 1) % 4)->point(), c->vertex((i + 2) % 4)->point(),
                                  c->vertex((i + 3) % 4)->point()));
  }
  r.volume = sorted_sum(vols);
  r.area = sorted_sum(areas);
  return r;
}

std::array<double, 3> optimal_box(std::span<const double> pts) {
  std::array<double, 3> len{kNaN, kNaN, kNaN};
  auto p = to_points(pts);
  if (p.size() < 4) return len;
  // The box of the hull's vertices is the box of the points; they come from the
  // Delaunay triangulation, not CGAL's quickhull (see convex_hull above).
  DT dt(p.begin(), p.end());
  if (dt.dimension() < 3) return len;
  std::vector<DT::Vertex_handle> hv;
  dt.adjacent_vertices(dt.infinite_vertex(), std::back_inserter(hv));
  std::vector<Point> hull;
  for (auto v : hv) hull.push_back(v->point());
  std::sort(hull.begin(), hull.end());
  std::array<Point, 8> c;
  CGAL::oriented_bounding_box(hull, c, CGAL::parameters::use_convex_hull(false).random_seed(0));  // fixed seed: same box every run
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
