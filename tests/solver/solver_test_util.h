#pragma once
// Helpers of the solver tests: structured box meshes built directly as
// frag::Mesh, set-ups from the built-in materials library, reference data
// from data/*.toml.
#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "frag/materials.h"
#include "frag/mesh.h"
#include "solver/simulation.h"

namespace solver_test {

// One part per material, named after it.
inline void add_parts(frag::Mesh& m, const std::vector<std::string>& materials) {
  m.materials = materials;
  for (const auto& name : materials) {
    frag::PartInfo p;
    p.name = name;
    p.material = name;
    m.parts.push_back(p);
  }
}

// A box [0,lx] x [0,ly] x [0,lz] of nx x ny x nz hexahedra, one part per
// material name; `material_of(cx, cy, cz)` picks each element's material
// (index into `materials`) from its centroid; densities from the library,
// or `density_of` when given. Node sets "xmin" ... "zmax" (kind symmetry,
// outward normals).
inline frag::Mesh make_box(int nx, int ny, int nz, double lx, double ly, double lz,
                           const std::vector<std::string>& materials,
                           std::function<int(double, double, double)> material_of = {},
                           std::function<double(double, double, double)> density_of = {}) {
  frag::Mesh m;
  m.type = frag::ElementType::hex8;
  m.domain = frag::MeshDomain::full3d;
  m.sector_angle = 2 * M_PI;
  const auto& lib = frag::MaterialLibrary::builtin();
  auto nid = [&](int i, int j, int k) { return (static_cast<long long>(k) * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        m.x.push_back(lx * i / nx);
        m.x.push_back(ly * j / ny);
        m.x.push_back(lz * k / nz);
        m.node_id.push_back(nid(i, j, k));
      }
  const double vol = (lx / nx) * (ly / ny) * (lz / nz);
  long long e = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++e) {
        const long long c[8] = {nid(i, j, k),     nid(i + 1, j, k),     nid(i + 1, j + 1, k),     nid(i, j + 1, k),
                                nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1), nid(i, j + 1, k + 1)};
        m.conn.insert(m.conn.end(), c, c + 8);
        m.elem_id.push_back(e);
        const double cx = lx * (i + 0.5) / nx, cy = ly * (j + 0.5) / ny, cz = lz * (k + 0.5) / nz;
        const int mat = material_of ? material_of(cx, cy, cz) : 0;
        m.material.push_back(mat);
        m.part.push_back(mat);
        m.volume.push_back(vol);
        const double rho = density_of ? density_of(cx, cy, cz) : lib.get(materials.at(mat)).density;
        m.mass.push_back(rho * vol);
        m.min_scaled_jacobian.push_back(1.0);
        m.aspect_ratio.push_back(1.0);
      }
  add_parts(m, materials);
  auto add_set = [&](const std::string& name, int axis, int value, std::array<double, 3> normal) {
    frag::NodeSet s;
    s.name = name;
    s.kind = "symmetry";
    s.normal = normal;
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
          const int ijk[3] = {i, j, k};
          if (ijk[axis] == value) s.nodes.push_back(nid(i, j, k));
        }
    m.nodesets.push_back(s);
  };
  add_set("xmin", 0, 0, {-1, 0, 0});
  add_set("xmax", 0, nx, {1, 0, 0});
  add_set("ymin", 1, 0, {0, -1, 0});
  add_set("ymax", 1, ny, {0, 1, 0});
  add_set("zmin", 2, 0, {0, 0, -1});
  add_set("zmax", 2, nz, {0, 0, 1});
  return m;
}

// A 2D rectangle [x0, x0 + lx] x [0, ly] of nx x ny quadrilaterals, in plane
// strain (per metre: volume = area x 1 m) or axisymmetric ((x, y) = (r, z),
// volume 2 pi r_c A by Pappus); materials and densities as make_box. Node
// sets "xmin" ... "ymax" (kind symmetry, outward normals), and "axis" (the
// nodes at x = 0, kind axis) when x0 = 0.
inline frag::Mesh make_quad_box(frag::MeshDomain domain, int nx, int ny, double x0, double lx, double ly,
                                const std::vector<std::string>& materials,
                                std::function<int(double, double)> material_of = {},
                                std::function<double(double, double)> density_of = {}) {
  frag::Mesh m;
  m.type = frag::ElementType::quad4;
  m.domain = domain;
  m.sector_angle = 2 * M_PI;
  const auto& lib = frag::MaterialLibrary::builtin();
  auto nid = [&](int i, int j) { return static_cast<long long>(j) * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.x.push_back(x0 + lx * i / nx);
      m.x.push_back(ly * j / ny);
      m.x.push_back(0.0);
      m.node_id.push_back(nid(i, j));
    }
  long long e = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i, ++e) {
      const long long c[4] = {nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)};
      m.conn.insert(m.conn.end(), c, c + 4);
      m.elem_id.push_back(e);
      const double cx = x0 + lx * (i + 0.5) / nx, cy = ly * (j + 0.5) / ny;
      const int mat = material_of ? material_of(cx, cy) : 0;
      m.material.push_back(mat);
      m.part.push_back(mat);
      double xyz[12];
      for (int a = 0; a < 4; ++a)
        for (int k = 0; k < 3; ++k) xyz[3 * a + k] = m.x[3 * static_cast<std::size_t>(c[a]) + k];
      const double vol = frag::element_volume(m.type, domain, xyz);
      m.volume.push_back(vol);
      const double rho = density_of ? density_of(cx, cy) : lib.get(materials.at(mat)).density;
      m.mass.push_back(rho * vol);
      m.min_scaled_jacobian.push_back(1.0);
      m.aspect_ratio.push_back(1.0);
    }
  add_parts(m, materials);
  auto add_set = [&](const std::string& name, const std::string& kind, int axis, int value,
                     std::array<double, 3> normal) {
    frag::NodeSet s;
    s.name = name;
    s.kind = kind;
    s.normal = normal;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        if ((axis == 0 ? i : j) == value) s.nodes.push_back(nid(i, j));
    m.nodesets.push_back(s);
  };
  add_set("xmin", "symmetry", 0, 0, {-1, 0, 0});
  add_set("xmax", "symmetry", 0, nx, {1, 0, 0});
  add_set("ymin", "symmetry", 1, 0, {0, -1, 0});
  add_set("ymax", "symmetry", 1, ny, {0, 1, 0});
  if (x0 == 0.0) add_set("axis", "axis", 0, 0, {-1, 0, 0});
  return m;
}

// The mesh with the nodes of the plane x_axis = cut duplicated for the
// elements on its low side (centroid below cut): two blocks touching at the
// plane that share no node (the node sets get the copies too). Any element
// type (make_box, make_quad_box).
inline frag::Mesh split_at(frag::Mesh m, int axis, double cut) {
  const std::size_t nn = m.num_nodes(), npe = static_cast<std::size_t>(m.npe());
  std::vector<long long> copy(nn, -1);  // node on the plane -> its copy
  for (std::size_t i = 0; i < nn; ++i)
    if (std::abs(m.x[3 * i + static_cast<std::size_t>(axis)] - cut) < 1e-12) {
      copy[i] = static_cast<long long>(m.num_nodes());
      for (int k = 0; k < 3; ++k) m.x.push_back(m.x[3 * i + static_cast<std::size_t>(k)]);
      m.node_id.push_back(copy[i]);
    }
  for (std::size_t e = 0; e < m.num_elements(); ++e) {
    double c = 0;
    for (std::size_t a = 0; a < npe; ++a)
      c += m.x[3 * static_cast<std::size_t>(m.conn[npe * e + a]) + static_cast<std::size_t>(axis)] / static_cast<double>(npe);
    if (c > cut) continue;
    for (std::size_t a = 0; a < npe; ++a) {
      const auto i = static_cast<std::size_t>(m.conn[npe * e + a]);
      if (i < nn && copy[i] >= 0) m.conn[npe * e + a] = copy[i];
    }
  }
  for (auto& s : m.nodesets) {
    const std::size_t n0 = s.nodes.size();
    for (std::size_t k = 0; k < n0; ++k) {
      const auto i = static_cast<std::size_t>(s.nodes[k]);
      if (i < nn && copy[i] >= 0) s.nodes.push_back(copy[i]);
    }
  }
  return m;
}

// A boundary condition on one of the mesh's node sets.
inline frag::solver::BoundaryCondition bc(const frag::Mesh& m, const std::string& set,
                                          frag::solver::BcKind kind = frag::solver::BcKind::symmetry,
                                          std::array<double, 3> velocity = {0, 0, 0}) {
  const frag::NodeSet* s = m.find_nodeset(set);
  frag::solver::BoundaryCondition b;
  b.name = set;
  b.kind = kind;
  b.normal = s->normal;
  b.velocity = velocity;
  for (auto i : s->nodes) b.nodes.push_back(static_cast<std::int32_t>(i));
  return b;
}

// Symmetry planes on the four sides of a column along z.
inline std::vector<frag::solver::BoundaryCondition> column_sides(const frag::Mesh& m) {
  return {bc(m, "xmin"), bc(m, "xmax"), bc(m, "ymin"), bc(m, "ymax")};
}

inline frag::solver::SolverSetup setup_for(const frag::Mesh& m, const frag::solver::Params& prm) {
  frag::solver::SolverSetup s;
  s.params = prm;
  for (const auto& name : m.materials)
    s.models.push_back(frag::solver::make_material_model(frag::MaterialLibrary::builtin().get(name), prm));
  return s;
}

inline toml::table load_data(const std::string& name) {
  return toml::parse_file(std::string(SOLVER_TEST_DATA) + "/" + name);
}
inline double num(const toml::table& t, const std::string& path) {
  auto v = t.at_path(path).value<double>();
  if (!v) throw std::runtime_error("test data: missing number " + path);
  return *v;
}

// Centroid component k (0 x, 1 y, 2 z) of element e: the mean of its nodes' current positions.
inline double centroid(const frag::solver::Simulation& s, std::size_t e, int k) {
  const std::size_t npe = static_cast<std::size_t>(s.elements().npe);
  double c = 0;
  for (std::size_t a = 0; a < npe; ++a) c += s.nodes().x[3 * static_cast<std::size_t>(s.elements().conn[npe * e + a]) + k];
  return c / static_cast<double>(npe);
}
inline double centroid_z(const frag::solver::Simulation& s, std::size_t e) { return centroid(s, e, 2); }

// Mean of component k of element e's nodal velocities.
inline double mean_velocity(const frag::solver::Simulation& s, std::size_t e, int k) {
  const std::size_t npe = static_cast<std::size_t>(s.elements().npe);
  double c = 0;
  for (std::size_t a = 0; a < npe; ++a) c += s.nodes().v[3 * static_cast<std::size_t>(s.elements().conn[npe * e + a]) + k];
  return c / static_cast<double>(npe);
}

// Mass, momentum, sum of m |v| and kinetic energy of the mesh nodes and the
// particles, summed by the test (the conservation checks' own accounting).
struct Totals {
  double mass = 0, mom[3] = {0, 0, 0}, abs_mom = 0, kinetic = 0;
  double energy = 0;  // the solver's total energy (Energy::total) [J]
};
inline Totals totals(const frag::solver::Simulation& s) {
  Totals t;
  auto add = [&t](double m, const double* v) {
    t.mass += m;
    for (int k = 0; k < 3; ++k) t.mom[k] += m * v[k];
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    t.abs_mom += m * std::sqrt(v2);
    t.kinetic += 0.5 * m * v2;
  };
  const auto& n = s.nodes();
  for (std::size_t i = 0; i < n.size(); ++i) add(n.mass[i], &n.v[3 * i]);
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.n; ++i) add(p.mass[i], &p.velocity[3 * i]);
  t.energy = s.energy().total();
  return t;
}

// A box of iron on Composition B (the charge below z = z_charge), the plate
// and charge parts named so; symmetry at x = 0 and y = 0, the other faces free.
inline frag::Mesh plate_on_charge(int nx, int ny, int nz, double lx, double ly, double lz, double z_charge) {
  frag::Mesh m = make_box(nx, ny, nz, lx, ly, lz, {"armco_iron", "composition_b"},
                          [z_charge](double, double, double z) { return z < z_charge ? 1 : 0; });
  m.parts[0].name = "plate";
  m.parts[1].name = "charge";
  for (auto& ns : m.nodesets)
    if (ns.name != "xmin" && ns.name != "ymin") ns.kind = "surface";
  return m;
}

// The faces of a 2D mesh's crack table whose two nodes both lie on the line
// coordinate `axis` (0: x or r, 1: y or z) = `value` (faces mode).
inline std::vector<std::int32_t> faces_on_line(const frag::solver::Simulation& sim, int axis, double value) {
  std::vector<std::int32_t> row;
  const auto& t = sim.crack().table;
  std::int32_t ids[2];
  auto on = [&](std::int32_t n) {
    return std::fabs(sim.nodes().x[3 * static_cast<std::size_t>(n) + static_cast<std::size_t>(axis)] - value) < 1e-12;
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    frag::fracture::face_nodes(t, sim.elements().conn, static_cast<std::int32_t>(i), 0, ids);
    if (on(ids[0]) && on(ids[1])) row.push_back(static_cast<std::int32_t>(i));
  }
  return row;
}

}  // namespace solver_test
