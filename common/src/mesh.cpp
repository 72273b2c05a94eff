// The mesh: IO, element geometry, XDMF. See frag/mesh.h.
#include "frag/mesh.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "frag/error.h"

namespace frag {

const NodeSet* Mesh::find_nodeset(const std::string& name) const {
  for (auto& s : nodesets)
    if (s.name == name) return &s;
  return nullptr;
}

// ---- Element geometry

namespace {
// Natural coordinates of the VTK hexahedron's corners.
constexpr int kHexXi[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                              {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
int hex_node(int xi, int eta, int zeta) {
  for (int i = 0; i < 8; ++i)
    if (kHexXi[i][0] == xi && kHexXi[i][1] == eta && kHexXi[i][2] == zeta) return i;
  return -1;
}
constexpr int kQuadXi[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
int quad_node(int xi, int eta) {
  for (int i = 0; i < 4; ++i)
    if (kQuadXi[i][0] == xi && kQuadXi[i][1] == eta) return i;
  return -1;
}
double det3(const double a[3], const double b[3], const double c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}
double norm3(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// The edge vectors along xi, eta, zeta at hex corner c (twice the Jacobian columns).
void hex_corner_edges(const double* x, int c, double e[3][3]) {
  const int* n = kHexXi[c];
  int a0 = hex_node(-1, n[1], n[2]), a1 = hex_node(1, n[1], n[2]);
  int b0 = hex_node(n[0], -1, n[2]), b1 = hex_node(n[0], 1, n[2]);
  int c0 = hex_node(n[0], n[1], -1), c1 = hex_node(n[0], n[1], 1);
  for (int k = 0; k < 3; ++k) {
    e[0][k] = x[3 * a1 + k] - x[3 * a0 + k];
    e[1][k] = x[3 * b1 + k] - x[3 * b0 + k];
    e[2][k] = x[3 * c1 + k] - x[3 * c0 + k];
  }
}
void quad_corner_edges(const double* x, int c, double e[2][2]) {
  const int* n = kQuadXi[c];
  int a0 = quad_node(-1, n[1]), a1 = quad_node(1, n[1]);
  int b0 = quad_node(n[0], -1), b1 = quad_node(n[0], 1);
  for (int k = 0; k < 2; ++k) {
    e[0][k] = x[3 * a1 + k] - x[3 * a0 + k];
    e[1][k] = x[3 * b1 + k] - x[3 * b0 + k];
  }
}
constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
}  // namespace

void corner_jacobians(ElementType t, const double* x, double* det) {
  if (t == ElementType::hex8) {
    for (int c = 0; c < 8; ++c) {
      double e[3][3];
      hex_corner_edges(x, c, e);
      det[c] = det3(e[0], e[1], e[2]) / 8.0;
    }
  } else {
    for (int c = 0; c < 4; ++c) {
      double e[2][2];
      quad_corner_edges(x, c, e);
      det[c] = (e[0][0] * e[1][1] - e[0][1] * e[1][0]) / 4.0;
    }
  }
}

double element_volume(ElementType t, MeshDomain d, const double* x) {
  if (t == ElementType::hex8) {
    // 2x2x2 Gauss quadrature of det J: exact for the trilinear hexahedron.
    const double g = 1.0 / std::sqrt(3.0);
    double vol = 0;
    for (int i = 0; i < 8; ++i) {
      double xi = kHexXi[i][0] * g, eta = kHexXi[i][1] * g, zeta = kHexXi[i][2] * g;
      double J[3][3] = {};
      for (int n = 0; n < 8; ++n) {
        double sx = kHexXi[n][0], sy = kHexXi[n][1], sz = kHexXi[n][2];
        double dN[3] = {sx * (1 + sy * eta) * (1 + sz * zeta) / 8, sy * (1 + sx * xi) * (1 + sz * zeta) / 8,
                        sz * (1 + sx * xi) * (1 + sy * eta) / 8};
        for (int a = 0; a < 3; ++a)
          for (int k = 0; k < 3; ++k) J[a][k] += dN[a] * x[3 * n + k];
      }
      vol += det3(J[0], J[1], J[2]);
    }
    return vol;
  }
  // Quadrilateral: shoelace area and centroid.
  double a = 0, cx = 0;
  for (int i = 0; i < 4; ++i) {
    int j = (i + 1) % 4;
    double cr = x[3 * i] * x[3 * j + 1] - x[3 * j] * x[3 * i + 1];
    a += cr;
    cx += (x[3 * i] + x[3 * j]) * cr;
  }
  a *= 0.5;
  if (d == MeshDomain::axisymmetric) {
    double rbar = a != 0 ? cx / (6 * a) : 0;
    return 2 * 3.14159265358979323846 * rbar * a;  // Pappus: ring volume
  }
  return a;  // plane strain: area x 1 m
}

void element_quality(ElementType t, const double* x, double& min_scaled, double& aspect) {
  min_scaled = 1e300;
  double lmin = 1e300, lmax = 0;
  if (t == ElementType::hex8) {
    for (int c = 0; c < 8; ++c) {
      double e[3][3];
      hex_corner_edges(x, c, e);
      double l = norm3(e[0]) * norm3(e[1]) * norm3(e[2]);
      min_scaled = std::min(min_scaled, l > 0 ? det3(e[0], e[1], e[2]) / l : -1.0);
    }
    for (auto& ed : kHexEdges) {
      double d[3] = {x[3 * ed[1]] - x[3 * ed[0]], x[3 * ed[1] + 1] - x[3 * ed[0] + 1], x[3 * ed[1] + 2] - x[3 * ed[0] + 2]};
      double l = norm3(d);
      lmin = std::min(lmin, l);
      lmax = std::max(lmax, l);
    }
  } else {
    for (int c = 0; c < 4; ++c) {
      double e[2][2];
      quad_corner_edges(x, c, e);
      double l = std::hypot(e[0][0], e[0][1]) * std::hypot(e[1][0], e[1][1]);
      min_scaled = std::min(min_scaled, l > 0 ? (e[0][0] * e[1][1] - e[0][1] * e[1][0]) / l : -1.0);
    }
    for (int i = 0; i < 4; ++i) {
      int j = (i + 1) % 4;
      double l = std::hypot(x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1]);
      lmin = std::min(lmin, l);
      lmax = std::max(lmax, l);
    }
  }
  aspect = lmin > 0 ? lmax / lmin : 1e300;
}

// ---- IO

void write_mesh(const h5::Group& g, const Mesh& m) {
  g.set_attr("element_type", to_string(m.type));
  g.set_attr("domain", to_string(m.domain));
  g.set_attr("sector_angle", m.sector_angle);
  const std::size_t npe = static_cast<std::size_t>(m.npe());
  auto nodes = g.create_group("nodes");
  nodes.write_rows("position", m.x, 3, "m");
  nodes.write("id", m.node_id, "index");
  auto el = g.create_group("elements");
  el.write_rows("connectivity", m.conn, npe, "index");
  el.write("id", m.elem_id, "index");
  el.write("part", m.part, "index");
  el.write("material", m.material, "index");
  el.write("volume", m.volume, "m^3");
  el.write("mass", m.mass, "kg");
  auto q = el.create_group("quality");
  q.write("min_scaled_jacobian", m.min_scaled_jacobian, "1");
  q.write("aspect_ratio", m.aspect_ratio, "1");
  auto parts = g.create_group("parts");
  std::vector<std::string> pn, pm;
  std::vector<double> pv, geo;
  std::vector<std::uint8_t> deb;
  for (auto& p : m.parts) {
    pn.push_back(p.name);
    pm.push_back(p.material);
    pv.insert(pv.end(), p.velocity.begin(), p.velocity.end());
    geo.insert(geo.end(), {p.inner_radius, p.outer_radius, p.z_min, p.z_max});
    deb.push_back(p.debris ? 1 : 0);
  }
  parts.write_strings("name", pn);
  parts.write_strings("material", pm);
  parts.write_rows("velocity", pv, 3, "m/s");
  parts.write_rows("geometry", geo, 4, "m");
  parts.write("debris", deb, "flag");
  auto mats = g.create_group("materials");
  mats.write_strings("name", m.materials);
  auto ns = g.create_group("nodesets");
  for (auto& s : m.nodesets) {
    auto sg = ns.create_group(s.name);
    sg.write("nodes", s.nodes, "index");
    sg.set_attr("kind", s.kind);
    sg.set_attr("point", std::vector<double>(s.point.begin(), s.point.end()));
    sg.set_attr("normal", std::vector<double>(s.normal.begin(), s.normal.end()));
    sg.set_attr("value", s.value);
  }
}

Mesh read_mesh(const h5::Group& g) {
  Mesh m;
  auto bad = [&](const std::string& what) { return input_error(g.where("") + ": " + what); };
  std::string et = g.attr_string("element_type");
  if (et == "hex8") m.type = ElementType::hex8;
  else if (et == "quad4") m.type = ElementType::quad4;
  else throw bad("attribute 'element_type' is '" + et + "', expected hex8 or quad4");
  std::string dm = g.attr_string("domain");
  if (dm == "full3d") m.domain = MeshDomain::full3d;
  else if (dm == "sector3d") m.domain = MeshDomain::sector3d;
  else if (dm == "axisymmetric") m.domain = MeshDomain::axisymmetric;
  else if (dm == "plane_strain") m.domain = MeshDomain::plane_strain;
  else throw bad("attribute 'domain' is '" + dm + "', expected full3d, sector3d, axisymmetric or plane_strain");
  m.sector_angle = g.attr_double("sector_angle");
  Range::non_negative(2 * 3.14159265358979323846 * (1 + 1e-12))
      .check(m.sector_angle, g.where("") + " attribute 'sector_angle' (rad)");
  const long long npe = m.npe();
  auto nodes = g.open_group("nodes");
  m.x = nodes.read<double>("position", {{-1, 3}, "m", Range::finite()});
  const long long nn = static_cast<long long>(m.x.size() / 3);
  m.node_id = nodes.read<std::int64_t>("id", {{nn}, ""});
  auto el = g.open_group("elements");
  m.conn = el.read<std::int64_t>("connectivity", {{-1, npe}, ""});
  const long long ne = static_cast<long long>(m.conn.size()) / npe;
  m.elem_id = el.read<std::int64_t>("id", {{ne}, ""});
  m.part = el.read<std::int32_t>("part", {{ne}, ""});
  m.material = el.read<std::int32_t>("material", {{ne}, ""});
  m.volume = el.read<double>("volume", {{ne}, "m^3", Range::positive()});
  m.mass = el.read<double>("mass", {{ne}, "kg", Range::positive()});
  auto q = el.open_group("quality");
  m.min_scaled_jacobian = q.read<double>("min_scaled_jacobian", {{ne}, ""});
  m.aspect_ratio = q.read<double>("aspect_ratio", {{ne}, ""});
  auto parts = g.open_group("parts");
  auto pn = parts.read_strings("name");
  auto pm = parts.read_strings("material");
  const long long np = static_cast<long long>(pn.size());
  auto pv = parts.read<double>("velocity", {{np, 3}, "m/s", Range::finite()});
  auto geo = parts.read<double>("geometry", {{np, 4}, "m", Range::finite()});
  auto deb = parts.read<std::uint8_t>("debris", {{np}, ""});
  if (static_cast<long long>(pm.size()) != np) throw bad("/parts/material has " + std::to_string(pm.size()) + " rows, expected " + std::to_string(np));
  for (long long i = 0; i < np; ++i) {
    PartInfo p;
    p.name = pn[i];
    p.material = pm[i];
    p.velocity = {pv[3 * i], pv[3 * i + 1], pv[3 * i + 2]};
    p.inner_radius = geo[4 * i];
    p.outer_radius = geo[4 * i + 1];
    p.z_min = geo[4 * i + 2];
    p.z_max = geo[4 * i + 3];
    p.debris = deb[i] != 0;
    m.parts.push_back(p);
  }
  m.materials = g.open_group("materials").read_strings("name");
  for (auto c : m.conn)
    if (c < 0 || c >= nn) throw bad("/elements/connectivity holds node index " + std::to_string(c) + " outside [0, " + std::to_string(nn) + ")");
  for (auto p : m.part)
    if (p < 0 || p >= np) throw bad("/elements/part holds " + std::to_string(p) + " outside [0, " + std::to_string(np) + ")");
  for (auto p : m.material)
    if (p < 0 || p >= static_cast<long long>(m.materials.size()))
      throw bad("/elements/material holds " + std::to_string(p) + " outside the /materials table");
  if (g.has("nodesets")) {
    auto ns = g.open_group("nodesets");
    for (auto& name : ns.children()) {
      auto sg = ns.open_group(name);
      NodeSet s;
      s.name = name;
      s.kind = sg.attr_string("kind");
      s.nodes = sg.read<std::int64_t>("nodes", {{-1}, ""});
      auto p = sg.attr_doubles("point");
      auto n = sg.attr_doubles("normal");
      if (p.size() != 3 || n.size() != 3) throw bad("/nodesets/" + name + ": point and normal need 3 values");
      s.point = {p[0], p[1], p[2]};
      s.normal = {n[0], n[1], n[2]};
      s.value = sg.attr_double("value");
      for (auto k : s.nodes)
        if (k < 0 || k >= nn) throw bad("/nodesets/" + name + " holds node " + std::to_string(k) + " outside the mesh");
      m.nodesets.push_back(s);
    }
  }
  return m;
}

// ---- XDMF

namespace {
void xdmf_grid(std::ostringstream& x, const std::string& h5, const XdmfGrid& g, bool with_time) {
  x << "<Grid Name=\"" << g.name << "\" GridType=\"Uniform\">\n";
  if (with_time && g.time >= 0) x << "  <Time Value=\"" << g.time << "\"/>\n";
  if (g.points) {
    x << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << g.num_elements << "\" NodesPerElement=\"1\"/>\n";
  } else {
    int npe = nodes_per_element(g.type);
    x << "  <Topology TopologyType=\"" << (g.type == ElementType::hex8 ? "Hexahedron" : "Quadrilateral")
      << "\" NumberOfElements=\"" << g.num_elements << "\">\n"
      << "    <DataItem Dimensions=\"" << g.num_elements << " " << npe
      << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g.topology_path
      << "</DataItem>\n  </Topology>\n";
  }
  x << "  <Geometry GeometryType=\"XYZ\">\n    <DataItem Dimensions=\"" << g.num_nodes
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g.geometry_path
    << "</DataItem>\n  </Geometry>\n";
  for (auto& f : g.fields) {
    std::size_t n = f.on_nodes || g.points ? g.num_nodes : g.num_elements;
    const char* type = f.components == 1 ? "Scalar" : f.components == 3 ? "Vector" : f.components == 6 ? "Tensor6" : "Matrix";
    x << "  <Attribute Name=\"" << f.name << "\" AttributeType=\"" << type << "\" Center=\""
      << (f.on_nodes || g.points ? "Node" : "Cell") << "\">\n    <DataItem Dimensions=\"" << n;
    if (f.components > 1) x << " " << f.components;
    x << "\" NumberType=\"" << f.number_type << "\" Precision=\"" << f.precision << "\" Format=\"HDF\">" << h5
      << ":" << f.h5_path << "</DataItem>\n  </Attribute>\n";
  }
  x << "</Grid>\n";
}
}  // namespace

std::string xdmf_text(const std::string& h5, const std::vector<XdmfGrid>& grids) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n<Domain>\n";
  bool series = grids.size() > 1 || (grids.size() == 1 && grids[0].time >= 0);
  if (series) x << "<Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (auto& g : grids) {
    if (g.beside.empty()) {
      xdmf_grid(x, h5, g, true);
      continue;
    }
    x << "<Grid Name=\"" << g.name << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    if (g.time >= 0) x << "  <Time Value=\"" << g.time << "\"/>\n";
    xdmf_grid(x, h5, g, false);
    for (const auto& b : g.beside) xdmf_grid(x, h5, b, false);
    x << "</Grid>\n";
  }
  if (series) x << "</Grid>\n";
  x << "</Domain>\n</Xdmf>\n";
  return x.str();
}

}  // namespace frag
