// The mesher: see mesher/mesher.h.
#include "mesher/mesher.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "frag/error.h"
#include "frag/progress.h"

namespace frag::mesher {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The radial and axial cuts of the scene's parts.
struct Layout {
  bool has_core = false;
  std::vector<double> radii;     // band boundaries, increasing; radii[0] = 0 when has_core
  std::vector<int> band_div;     // radial divisions of each band (core band: unused, see Plan)
  std::vector<double> zs;        // segment boundaries, increasing
  std::vector<int> seg_layers;   // layers of each segment
  std::vector<std::vector<int>> owner;  // owner[band][segment] = part index or -1
  int sub_sectors = 1;
  double phi = 0;                // angle of one sub-sector [rad]
  int n_c = 1;                   // divisions along each half sub-sector arc
  int n_r = 1;                   // radial divisions of the O-grid's outer blocks
  int n_core_axi = 1;            // radial divisions of the core in r-z
  double a = 0, b = 0;           // O-grid kite: half-width along the sub-sector edges, radius of its far corner
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// A number of divisions, from a length over an element size: refused above 10^6 (before it
// could wrap around an int), naming the [mesh] key that sets the size.
int divisions(double n, const std::string& W, const char* key, double size) {
  if (!(n <= 1e6))
    throw input_error(W + ", [mesh] key '" + key + "': " + fmt(size) + " m gives " + fmt(n) +
                      " divisions along one direction (at most 1e6); use a larger element size");
  return static_cast<int>(std::lround(n));
}

Layout make_layout(const Scene& sc, const Options& o) {
  const std::string W = "scene '" + sc.source() + "'";
  if (!(o.size > 0)) throw input_error(W + ", [mesh] key 'size': must be positive");
  if (!(o.axial_size > 0)) throw input_error(W + ", [mesh] key 'axial_size': must be positive");
  if (o.wall_elements < 1) throw input_error(W + ", [mesh] key 'wall_elements': must be at least 1");
  if (!(o.core_ratio >= 0.2 && o.core_ratio <= 0.8))
    throw input_error(W + ", [mesh] key 'core_ratio': " + fmt(o.core_ratio) + " is outside [0.2, 0.8]");
  Layout L;
  const double tol = 1e-9;
  const auto& parts = sc.parts();
  double core_r = -1;
  std::set<double> rs, zs;
  for (auto& p : parts) {
    if (p.inner_radius <= tol) {
      if (core_r > 0 && std::fabs(core_r - p.outer_radius) > tol)
        throw input_error(W + ": solid parts of different radii (" + fmt(core_r) + " m and " + fmt(p.outer_radius) +
                          " m, part '" + p.name + "') are not supported; model the larger as a solid of the smaller "
                          "radius plus a hollow part around it");
      core_r = p.outer_radius;
    } else {
      rs.insert(p.inner_radius);
    }
    rs.insert(p.outer_radius);
    zs.insert(p.z_min);
    zs.insert(p.z_max);
  }
  L.has_core = core_r > 0;
  if (L.has_core) rs.insert(0.0);
  // Merge radii closer than tol.
  for (double r : rs)
    if (L.radii.empty() || r - L.radii.back() > tol) L.radii.push_back(r);
  for (double z : zs)
    if (L.zs.empty() || z - L.zs.back() > tol) L.zs.push_back(z);
  const std::size_t nb = L.radii.size() - 1, ns = L.zs.size() - 1;
  L.owner.assign(nb, std::vector<int>(ns, -1));
  L.band_div.assign(nb, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    double r0 = L.radii[b], r1 = L.radii[b + 1];
    bool covered = false;
    for (std::size_t s = 0; s < ns; ++s) {
      double z0 = L.zs[s], z1 = L.zs[s + 1];
      for (std::size_t p = 0; p < parts.size(); ++p) {
        const Part& P = parts[p];
        if (P.inner_radius <= r0 + tol && r1 <= P.outer_radius + tol && P.z_min <= z0 + tol && z1 <= P.z_max + tol) {
          L.owner[b][s] = static_cast<int>(p);
          covered = true;
          if (P.inner_radius > tol) {
            int n = divisions(o.wall_elements * (r1 - r0) / (P.outer_radius - P.inner_radius), W, "wall_elements", o.size);
            L.band_div[b] = std::max({L.band_div[b], n, 1});
          }
        }
      }
    }
    if (!covered)
      throw input_error(W + ": no part fills the radial band " + fmt(r0) + " m to " + fmt(r1) +
                        " m at any z (parts must be radially contiguous)");
  }
  L.seg_layers.resize(ns);
  for (std::size_t s = 0; s < ns; ++s)
    L.seg_layers[s] = std::max(1, divisions((L.zs[s + 1] - L.zs[s]) / o.axial_size, W, o.axial_size == o.size ? "size" : "axial_size", o.axial_size));

  // Sub-sectors of at most 90 degrees.
  double theta = sc.sector_angle();
  L.sub_sectors = std::max(1, static_cast<int>(std::ceil(theta / (kPi / 2) - 1e-9)));
  L.phi = theta / L.sub_sectors;
  // Divisions around: the target size at the innermost hollow radius (the bore, where a
  // casing meets its fill), else at the core radius. For the paper's cylinder at 2 mm this
  // gives 120 around and about 410,000 (Test 2) and 660,000 (Test 5) elements, the
  // paper's counts; the wall elements are 2 mm around at the bore and 3 mm outside.
  double r_ref = 0;
  for (auto& p : parts)
    if (p.inner_radius > tol && (r_ref == 0 || p.inner_radius < r_ref)) r_ref = p.inner_radius;
  if (r_ref == 0) r_ref = core_r;
  L.n_c = std::max(1, divisions(r_ref * (L.phi / 2) / o.size, W, "size", o.size));
  if (L.has_core) {
    double rc = L.radii[1];
    L.a = o.core_ratio * rc;
    L.b = L.a * 0.5 * (1 + 1 / std::cos(L.phi / 2));  // the kite's far corner, between a and a / cos(phi/2)
    double gap = rc - 0.5 * (L.a + L.b);
    L.n_r = std::max(1, divisions(gap / o.size, W, "size", o.size));
    L.n_core_axi = std::max(1, divisions(rc / o.size, W, "size", o.size));
  }
  return L;
}

// Quadrilaterals of one radial band in the cross-section.
std::size_t quads_in_band(const Layout& L, std::size_t b) {
  std::size_t S = static_cast<std::size_t>(L.sub_sectors), nc = static_cast<std::size_t>(L.n_c);
  if (b == 0 && L.has_core) return S * (nc * nc + 2 * nc * static_cast<std::size_t>(L.n_r));
  return 2 * S * nc * static_cast<std::size_t>(L.band_div[b]);
}

std::size_t quads_per_section(const Layout& L) {
  std::size_t q = 0;
  for (std::size_t b = 0; b + 1 < L.radii.size(); ++b) q += quads_in_band(L, b);
  return q;
}

// ---- gmsh geometry helpers

namespace geo = gmsh::model::geo;

class Builder {
 public:
  int point(double x, double y, double z) { return geo::addPoint(x, y, z); }
  // A curve between two points with n divisions: a line, or an arc about `centre` when centre > 0.
  int curve(int a, int b, int n, int centre = 0) {
    auto it = curves_.find({a, b});
    if (it != curves_.end()) return it->second;
    auto jt = curves_.find({b, a});
    if (jt != curves_.end()) return -jt->second;
    int c = centre > 0 ? geo::addCircleArc(a, centre, b) : geo::addLine(a, b);
    geo::mesh::setTransfiniteCurve(c, n + 1);
    curves_[{a, b}] = c;
    return c;
  }
  // A transfinite, recombined quadrilateral surface p0-p1-p2-p3 (counter-clockwise),
  // with the given curve divisions and arc centres per side.
  int quad(const std::array<int, 4>& p, const std::array<int, 4>& n, const std::array<int, 4>& centre) {
    std::vector<int> loop;
    for (int i = 0; i < 4; ++i) loop.push_back(curve(p[i], p[(i + 1) % 4], n[i], centre[i]));
    int cl = geo::addCurveLoop(loop);
    int s = geo::addPlaneSurface({cl});
    geo::mesh::setTransfiniteSurface(s, "Left", {p[0], p[1], p[2], p[3]});
    geo::mesh::setRecombine(2, s);
    return s;
  }

 private:
  std::map<std::pair<int, int>, int> curves_;
};

// The cross-section at z = z0: surfaces with their radial band.
struct Section2D {
  std::vector<int> surfaces;
  std::vector<int> band;
};

Section2D build_cross_section(Builder& B, const Layout& L, double z0, bool full) {
  Section2D out;
  const int S = L.sub_sectors;
  const int nk = 2 * S;  // half sub-sector angles
  auto angle = [&](int k) { return k * L.phi / 2; };
  int centre = B.point(0, 0, z0);
  // Ring points at each band radius (skip r = 0).
  std::map<std::size_t, std::vector<int>> ring;
  for (std::size_t i = 0; i < L.radii.size(); ++i) {
    double r = L.radii[i];
    if (r <= 0) continue;
    auto& v = ring[i];
    for (int k = 0; k <= nk; ++k) {
      if (full && k == nk) {
        v.push_back(v[0]);
        break;
      }
      v.push_back(B.point(r * std::cos(angle(k)), r * std::sin(angle(k)), z0));
    }
  }
  for (std::size_t b = 0; b + 1 < L.radii.size(); ++b) {
    if (b == 0 && L.has_core) {
      // O-grid: kite + two outer blocks per sub-sector.
      std::vector<int> p1, p2;
      for (int j = 0; j <= S; ++j) {
        if (full && j == S) {
          p1.push_back(p1[0]);
          break;
        }
        double al = j * L.phi;
        p1.push_back(B.point(L.a * std::cos(al), L.a * std::sin(al), z0));
      }
      for (int j = 0; j < S; ++j) {
        double be = (j + 0.5) * L.phi;
        p2.push_back(B.point(L.b * std::cos(be), L.b * std::sin(be), z0));
      }
      const auto& q = ring[1];
      for (int j = 0; j < S; ++j) {
        int nc = L.n_c, nr = L.n_r;
        out.surfaces.push_back(B.quad({centre, p1[j], p2[j], p1[j + 1]}, {nc, nc, nc, nc}, {0, 0, 0, 0}));
        out.band.push_back(0);
        out.surfaces.push_back(B.quad({p1[j], q[2 * j], q[2 * j + 1], p2[j]}, {nr, nc, nr, nc}, {0, centre, 0, 0}));
        out.band.push_back(0);
        out.surfaces.push_back(
            B.quad({p2[j], q[2 * j + 1], q[2 * j + 2], p1[j + 1]}, {nr, nc, nr, nc}, {0, centre, 0, 0}));
        out.band.push_back(0);
      }
    } else {
      const auto& in = ring[b];
      const auto& ou = ring[b + 1];
      int nr = L.band_div[b];
      for (int k = 0; k < nk; ++k) {
        out.surfaces.push_back(B.quad({in[k], ou[k], ou[k + 1], in[k + 1]}, {nr, L.n_c, nr, L.n_c}, {0, centre, 0, centre}));
        out.band.push_back(static_cast<int>(b));
      }
    }
  }
  return out;
}

// Node tag -> coordinates, for all nodes of the model.
struct NodeTable {
  std::vector<double> xyz;       // by tag
  std::vector<char> has;
  void load() {
    std::vector<std::size_t> tags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
    std::size_t maxtag = 0;
    for (auto t : tags) maxtag = std::max(maxtag, t);
    xyz.assign(3 * (maxtag + 1), 0.0);
    has.assign(maxtag + 1, 0);
    for (std::size_t i = 0; i < tags.size(); ++i) {
      for (int d = 0; d < 3; ++d) xyz[3 * tags[i] + d] = coord[3 * i + d];
      has[tags[i]] = 1;
    }
  }
};

// RAII for gmsh's global state (one model at a time; never from two threads).
struct GmshSession {
  GmshSession() {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
    gmsh::model::add("scene");
  }
  ~GmshSession() { gmsh::finalize(); }
};

}  // namespace

Options options_from_scene(const Scene& sc) {
  const Section& m = sc.section("mesh");
  Options o;
  o.size = m.number("size");
  o.axial_size = m.has("axial_size") ? m.number("axial_size") : o.size;
  o.wall_elements = static_cast<int>(m.integer("wall_elements"));
  o.core_ratio = m.number("core_ratio");
  o.max_memory = m.number("max_memory");
  return o;
}

Plan plan(const Scene& sc, const Options& o) {
  Layout L = make_layout(sc, o);
  Plan p;
  p.sub_sectors = L.sub_sectors;
  p.around_per_half = L.n_c;
  p.core_radial = L.has_core ? L.n_r : 0;
  p.elements_around = 2 * L.sub_sectors * L.n_c;
  const std::size_t nb = L.radii.size() - 1, ns = L.zs.size() - 1;
  if (sc.domain() == MeshDomain::axisymmetric) {
    for (std::size_t b = 0; b < nb; ++b) {
      int nr = (b == 0 && L.has_core) ? L.n_core_axi : L.band_div[b];
      for (std::size_t s = 0; s < ns; ++s) {
        std::size_t n = static_cast<std::size_t>(nr) * static_cast<std::size_t>(L.seg_layers[s]);
        p.elements += n;
        if (L.owner[b][s] >= 0) p.elements_kept += n;
      }
    }
  } else {
    for (std::size_t b = 0; b < nb; ++b) {
      std::size_t q = quads_in_band(L, b);
      if (sc.domain() == MeshDomain::plane_strain) {
        p.elements += q;
        bool kept = false;
        for (std::size_t s = 0; s < ns; ++s)
          if (L.owner[b][s] >= 0 && L.zs[s] <= sc.section_z() && sc.section_z() <= L.zs[s + 1]) kept = true;
        if (kept) p.elements_kept += q;
        continue;
      }
      for (std::size_t s = 0; s < ns; ++s) {
        std::size_t n = q * static_cast<std::size_t>(L.seg_layers[s]);
        p.elements += n;
        if (L.owner[b][s] >= 0) p.elements_kept += n;
      }
    }
  }
  p.nodes_estimate = p.elements + quads_per_section(L) + 64;
  // Peak memory. Measured on the Test 2 mesh at 2 mm (655,576 hexahedra): 386 MB peak,
  // i.e. about 500 B per hexahedron all told (gmsh's model and mesh, our copy, the
  // writing). The estimate takes 400 B per meshed element for gmsh and 2 x 160 B per
  // kept element for our arrays (connectivity, element data, nodes), so it errs high.
  double per_elem = 400.0;
  p.memory_estimate = 60e6 + per_elem * static_cast<double>(p.elements) + 2 * 160.0 * static_cast<double>(p.elements_kept);
  return p;
}

Mesh build_mesh(const Scene& sc, const Options& o, Plan* plan_out) {
  Plan P = plan(sc, o);
  if (plan_out) *plan_out = P;
  if (P.memory_estimate > o.max_memory)
    throw input_error("scene '" + sc.source() + "', [mesh]: the mesh would have " + std::to_string(P.elements_kept) +
                      " elements (" + std::to_string(P.elements) + " meshed) and needs an estimated " +
                      fmt(P.memory_estimate / 1e9) + " GB, over the limit max_memory = " + fmt(o.max_memory / 1e9) +
                      " GB; coarsen 'size' or raise 'max_memory'");
  Layout L = make_layout(sc, o);
  const bool is2d = is_2d(sc.domain());
  const bool full = std::fabs(sc.sector_angle() - 2 * kPi) < 1e-12;
  const std::size_t nb = L.radii.size() - 1, ns = L.zs.size() - 1;

  GmshSession session;
  Builder B;
  // Each kept block: its gmsh entity (dim, tag) and its part.
  std::vector<std::tuple<int, int, int>> blocks;
  if (sc.domain() == MeshDomain::axisymmetric) {
    // r-z rectangles on a grid of points (r_i, z_j); x = r, y = z.
    std::vector<std::vector<int>> pt(nb + 1, std::vector<int>(ns + 1));
    for (std::size_t i = 0; i <= nb; ++i)
      for (std::size_t j = 0; j <= ns; ++j) pt[i][j] = B.point(L.radii[i], L.zs[j], 0);
    for (std::size_t b = 0; b < nb; ++b) {
      int nr = (b == 0 && L.has_core) ? L.n_core_axi : L.band_div[b];
      for (std::size_t s = 0; s < ns; ++s) {
        if (L.owner[b][s] < 0) continue;
        int nz = L.seg_layers[s];
        int surf = B.quad({pt[b][s], pt[b + 1][s], pt[b + 1][s + 1], pt[b][s + 1]}, {nr, nz, nr, nz}, {0, 0, 0, 0});
        blocks.emplace_back(2, surf, L.owner[b][s]);
      }
    }
    geo::synchronize();
    gmsh::model::mesh::generate(2);
  } else if (sc.domain() == MeshDomain::plane_strain) {
    Section2D xs = build_cross_section(B, L, 0.0, std::fabs(sc.sector_angle() - 2 * kPi) < 1e-12);
    for (std::size_t i = 0; i < xs.surfaces.size(); ++i) {
      int owner = -1;
      for (std::size_t s = 0; s < ns; ++s)
        if (L.owner[xs.band[i]][s] >= 0 && L.zs[s] <= sc.section_z() && sc.section_z() <= L.zs[s + 1])
          owner = L.owner[xs.band[i]][s];
      if (owner >= 0) blocks.emplace_back(2, xs.surfaces[i], owner);
    }
    if (blocks.empty())
      throw input_error("scene '" + sc.source() + "', [domain] section_z = " + fmt(sc.section_z()) +
                        " m: no part is there");
    geo::synchronize();
    gmsh::model::mesh::generate(2);
  } else {
    Section2D xs = build_cross_section(B, L, L.zs[0], full);
    std::vector<int> current = xs.surfaces;
    for (std::size_t s = 0; s < ns; ++s) {
      gmsh::vectorpair in, out;
      for (int t : current) in.emplace_back(2, t);
      geo::extrude(in, 0, 0, L.zs[s + 1] - L.zs[s], out, {L.seg_layers[s]}, {}, true);
      std::vector<int> tops, vols;
      for (std::size_t k = 0; k < out.size(); ++k)
        if (out[k].first == 3) {
          vols.push_back(out[k].second);
          tops.push_back(out[k - 1].second);
        }
      if (vols.size() != current.size())
        throw Error(ExitCode::internal, "gmsh extrusion returned " + std::to_string(vols.size()) + " volumes for " +
                                            std::to_string(current.size()) + " surfaces");
      for (std::size_t i = 0; i < vols.size(); ++i) {
        int owner = L.owner[xs.band[i]][s];
        if (owner >= 0) blocks.emplace_back(3, vols[i], owner);
      }
      current = tops;
    }
    geo::synchronize();
    gmsh::model::mesh::generate(3);
  }

  // Collect the kept elements and renumber their nodes.
  NodeTable nt;
  nt.load();
  Mesh m;
  m.type = is2d ? ElementType::quad4 : ElementType::hex8;
  m.domain = sc.domain();
  m.sector_angle = sc.domain() == MeshDomain::axisymmetric ? 2 * kPi : sc.sector_angle();
  const int npe = m.npe();
  const int gmsh_type = is2d ? 3 : 5;  // 4-node quadrangle, 8-node hexahedron
  std::vector<std::size_t> tags_conn;
  std::vector<int> elem_part;
  for (auto& [dim, tag, owner] : blocks) {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> etags, ntags;
    gmsh::model::mesh::getElements(types, etags, ntags, dim, tag);
    for (std::size_t t = 0; t < types.size(); ++t) {
      if (types[t] != gmsh_type)
        throw Error(ExitCode::internal, "gmsh produced elements of type " + std::to_string(types[t]) +
                                            " in a structured block (expected only " + (is2d ? "quadrangles" : "hexahedra") + ")");
      tags_conn.insert(tags_conn.end(), ntags[t].begin(), ntags[t].end());
      elem_part.insert(elem_part.end(), etags[t].size(), owner);
    }
  }
  std::vector<std::int64_t> index(nt.has.size(), -1);
  for (auto t : tags_conn) index[t] = 0;
  std::int64_t nn = 0;
  for (std::size_t t = 0; t < index.size(); ++t)
    if (index[t] == 0) index[t] = nn++;
  m.x.resize(3 * static_cast<std::size_t>(nn));
  for (std::size_t t = 0; t < index.size(); ++t)
    if (index[t] >= 0)
      for (int d = 0; d < 3; ++d) m.x[3 * index[t] + d] = nt.xyz[3 * t + d];
  m.node_id.resize(static_cast<std::size_t>(nn));
  for (std::int64_t i = 0; i < nn; ++i) m.node_id[i] = i;

  const std::size_t ne = elem_part.size();
  m.conn.resize(ne * npe);
  for (std::size_t i = 0; i < tags_conn.size(); ++i) m.conn[i] = index[tags_conn[i]];

  // Parts and materials.
  std::map<std::string, int> mat_index;
  for (auto& p : sc.parts()) {
    PartInfo pi;
    pi.name = p.name;
    pi.material = p.material;
    pi.velocity = p.velocity;
    pi.debris = p.debris;
    pi.inner_radius = p.inner_radius;
    pi.outer_radius = p.outer_radius;
    pi.z_min = p.z_min;
    pi.z_max = p.z_max;
    m.parts.push_back(pi);
    if (!mat_index.count(p.material)) {
      mat_index[p.material] = static_cast<int>(m.materials.size());
      m.materials.push_back(p.material);
    }
  }
  m.elem_id.resize(ne);
  m.part.resize(ne);
  m.material.resize(ne);
  m.volume.resize(ne);
  m.mass.resize(ne);
  m.min_scaled_jacobian.resize(ne);
  m.aspect_ratio.resize(ne);
  std::size_t flipped = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    std::int64_t* c = &m.conn[e * npe];
    double xyz[24], det[8];
    auto gather = [&] {
      for (int k = 0; k < npe; ++k)
        for (int d = 0; d < 3; ++d) xyz[3 * k + d] = m.x[3 * c[k] + d];
    };
    gather();
    corner_jacobians(m.type, xyz, det);
    int neg = 0;
    for (int k = 0; k < npe; ++k) neg += det[k] <= 0 ? 1 : 0;
    if (neg == npe) {
      // Mirror-ordered element: swap the faces (hex) or reverse (quad).
      if (npe == 8) {
        for (int k = 0; k < 4; ++k) std::swap(c[k], c[k + 4]);
      } else {
        std::swap(c[1], c[3]);
      }
      ++flipped;
      gather();
      corner_jacobians(m.type, xyz, det);
      neg = 0;
      for (int k = 0; k < npe; ++k) neg += det[k] <= 0 ? 1 : 0;
    }
    if (neg > 0)
      throw Error(ExitCode::internal, "element " + std::to_string(e) + " of part '" + m.parts[elem_part[e]].name +
                                          "' has " + std::to_string(neg) + " non-positive corner Jacobians");
    m.elem_id[e] = static_cast<std::int64_t>(e);
    m.part[e] = elem_part[e];
    m.material[e] = mat_index[m.parts[elem_part[e]].material];
    m.volume[e] = element_volume(m.type, m.domain, xyz);
    m.mass[e] = m.volume[e] * sc.materials().get(m.parts[elem_part[e]].material).density;
    element_quality(m.type, xyz, m.min_scaled_jacobian[e], m.aspect_ratio[e]);
  }
  (void)flipped;

  // Node sets.
  const double tol = 1e-6 * std::max(L.radii.back(), L.zs.back() - L.zs.front());
  auto radius = [&](std::size_t i) {
    return is2d && m.domain == MeshDomain::axisymmetric ? m.x[3 * i] : std::hypot(m.x[3 * i], m.x[3 * i + 1]);
  };
  auto add_plane_set = [&](const std::string& name, const std::string& kind, std::array<double, 3> pnt,
                           std::array<double, 3> nrm, std::array<double, 3> along) {
    NodeSet s;
    s.name = name;
    s.kind = kind;
    s.point = pnt;
    s.normal = nrm;
    for (std::size_t i = 0; i < m.num_nodes(); ++i) {
      double d = 0, a = 0;
      for (int k = 0; k < 3; ++k) {
        d += (m.x[3 * i + k] - pnt[k]) * nrm[k];
        a += (m.x[3 * i + k] - pnt[k]) * along[k];
      }
      if (std::fabs(d) < tol && a >= -tol) s.nodes.push_back(static_cast<std::int64_t>(i));
    }
    m.nodesets.push_back(s);
  };
  const bool sector = (m.domain == MeshDomain::sector3d || m.domain == MeshDomain::plane_strain) &&
                      std::fabs(sc.sector_angle() - 2 * kPi) > 1e-12;
  if (sector) {
    double th = sc.sector_angle();
    add_plane_set("symmetry_start", "symmetry", {0, 0, 0}, {0, -1, 0}, {1, 0, 0});
    add_plane_set("symmetry_end", "symmetry", {0, 0, 0}, {-std::sin(th), std::cos(th), 0}, {std::cos(th), std::sin(th), 0});
  }
  {
    NodeSet axis;
    axis.name = "axis";
    axis.kind = "axis";
    axis.normal = m.domain == MeshDomain::axisymmetric ? std::array<double, 3>{-1, 0, 0} : std::array<double, 3>{0, 0, 0};
    for (std::size_t i = 0; i < m.num_nodes(); ++i)
      if (radius(i) < tol) axis.nodes.push_back(static_cast<std::int64_t>(i));
    m.nodesets.push_back(axis);
  }
  double rmax = L.radii.back();
  NodeSet outer;
  outer.name = "outer_surface";
  outer.kind = "surface";
  outer.value = rmax;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    if (std::fabs(radius(i) - rmax) < tol) outer.nodes.push_back(static_cast<std::int64_t>(i));
  m.nodesets.push_back(outer);
  for (auto& pr : sc.probes()) {
    NodeSet s;
    s.name = "probe_" + pr.name;
    s.kind = "probe";
    if (m.domain == MeshDomain::plane_strain) {
      s.nodes = outer.nodes;
      s.value = sc.section_z();
    } else {
      const int zc = m.domain == MeshDomain::axisymmetric ? 1 : 2;
      double best = 1e300;
      for (auto i : outer.nodes) best = std::min(best, std::fabs(m.x[3 * i + zc] - pr.z));
      for (auto i : outer.nodes)
        if (std::fabs(std::fabs(m.x[3 * i + zc] - pr.z) - best) < tol) {
          s.nodes.push_back(i);
          s.value = m.x[3 * i + zc];
        }
      if (s.nodes.empty())
        throw input_error("scene '" + sc.source() + "', [[probe]] '" + pr.name + "': no outer-surface node");
    }
    m.nodesets.push_back(s);
  }
  for (std::size_t b = 0; b < sc.boundaries().size(); ++b) {
    const Boundary& bd = sc.boundaries()[b];
    NodeSet s;
    s.name = "boundary_" + std::to_string(b);
    s.kind = bd.kind;
    s.point = bd.point;
    s.normal = bd.normal;
    for (std::size_t i = 0; i < m.num_nodes(); ++i) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += (m.x[3 * i + k] - bd.point[k]) * bd.normal[k];
      if (std::fabs(d) < tol) s.nodes.push_back(static_cast<std::int64_t>(i));
    }
    if (s.nodes.empty())
      throw input_error("scene '" + sc.source() + "', [[boundary]] #" + std::to_string(b + 1) +
                        ": no node lies in the plane");
    m.nodesets.push_back(s);
  }
  return m;
}

}  // namespace frag::mesher
