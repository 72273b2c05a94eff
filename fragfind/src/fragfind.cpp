// fragfind's computation for one snapshot: selection, broken elements,
// components, numbering, lumping, properties, particles. See fragfind.h.
#include "fragfind/fragfind.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "frag/error.h"
#include "frag/units.h"
#include "solver/crack_topology.h"

namespace frag::fragfind {
namespace {

// Faces mode: a broken face whose node pairs have not all opened to
// `open` (d_max / delta_c) still binds its two elements, since its cohesive
// traction is not zero; they stay adjacent although the split nodes no
// longer join them. The snapshot lists the separated pairs of each broken
// face by the face id of the solver's face table over the conforming mesh
// (fpe x global id of side a + local face; solver/crack_topology.h), so a
// face with fewer listed pairs than nodes still shares nodes and is joined
// through them anyway.
Csr join_across_holding_cracks(const Csr& adj, const Mesh& conforming, const Snapshot& snap, double open,
                               const std::string& file) {
  namespace fr = frag::fracture;
  const std::vector<std::int32_t> conn32(conforming.conn.begin(), conforming.conn.end());
  const fr::FaceTable t = fr::build_face_table(conforming.type, conn32, conforming.elem_id);
  std::map<std::int64_t, std::pair<int, bool>> faces;  // face id -> (pairs listed, all opened to `open`)
  for (std::size_t i = 0; i < snap.crack_face.size(); ++i) {
    auto [it, fresh] = faces.try_emplace(snap.crack_face[i], 0, true);
    ++it->second.first;
    it->second.second = it->second.second && snap.crack_opening[i] >= open;
  }
  std::vector<std::vector<std::int64_t>> extra(adj.rows());
  for (const auto& [id, st] : faces) {
    if (st.first >= t.npf && st.second) continue;  // separated for good
    const auto it = std::lower_bound(t.id.begin(), t.id.end(), id);
    if (it == t.id.end() || *it != id)
      throw input_error("file '" + file + "', snapshot at t = " + std::to_string(snap.time) + ": cracks/face: " +
                        std::to_string(id) + " is not an interior face of the mesh");
    const auto k = static_cast<std::size_t>(it - t.id.begin());
    const auto a = static_cast<std::size_t>(t.elem[2 * k]), b = static_cast<std::size_t>(t.elem[2 * k + 1]);
    extra[a].push_back(static_cast<std::int64_t>(b));
    extra[b].push_back(static_cast<std::int64_t>(a));
  }
  Csr out;
  out.offset.assign(adj.rows() + 1, 0);
  for (std::size_t i = 0; i < adj.rows(); ++i) {
    std::vector<std::int64_t> row(adj.row(i).begin(), adj.row(i).end());
    row.insert(row.end(), extra[i].begin(), extra[i].end());
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    out.items.insert(out.items.end(), row.begin(), row.end());
    out.offset[i + 1] = static_cast<std::int64_t>(out.items.size());
  }
  return out;
}
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}
int index_of(const std::vector<std::string>& v, const std::string& name) {
  auto it = std::find(v.begin(), v.end(), name);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}
}  // namespace

Selection select_debris(const Mesh& mesh, const Params& p, const std::string& file) {
  Selection s;
  const std::size_t np = mesh.parts.size(), nm = mesh.materials.size(), ne = mesh.num_elements();
  std::vector<std::string> part_names;
  for (const auto& pi : mesh.parts) part_names.push_back(pi.name);
  std::vector<std::uint8_t> part_ok(np, 1), mat_ok(nm, 1);
  s.by_part = !p.parts.empty();
  s.by_material = !p.materials.empty();
  if (s.by_part) {
    std::fill(part_ok.begin(), part_ok.end(), 0);
    for (const auto& n : p.parts) {
      int i = index_of(part_names, n);
      if (i < 0) throw usage_error("--parts: no part '" + n + "' in file '" + file + "'; its parts are " + join(part_names));
      part_ok[static_cast<std::size_t>(i)] = 1;
    }
  }
  if (s.by_material) {
    std::fill(mat_ok.begin(), mat_ok.end(), 0);
    for (const auto& n : p.materials) {
      int i = index_of(mesh.materials, n);
      if (i < 0)
        throw usage_error("--materials: no material '" + n + "' in file '" + file + "'; its materials are " +
                          join(mesh.materials));
      mat_ok[static_cast<std::size_t>(i)] = 1;
    }
  }
  if (!s.by_part && !s.by_material)
    for (std::size_t i = 0; i < np; ++i) part_ok[i] = mesh.parts[i].debris ? 1 : 0;

  s.element.assign(ne, 0);
  s.part.assign(np, 0);
  s.material.assign(nm, 0);
  std::size_t count = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const auto pa = static_cast<std::size_t>(mesh.part[e]), ma = static_cast<std::size_t>(mesh.material[e]);
    if (part_ok[pa] && mat_ok[ma]) {
      s.element[e] = 1;
      s.part[pa] = 1;
      s.material[ma] = 1;
      ++count;
    }
  }
  if (count == 0) {
    std::string what = s.by_part || s.by_material
                           ? std::string("the selection") + (s.by_part ? " --parts " + join(p.parts) : "") +
                                 (s.by_material ? " --materials " + join(p.materials) : "")
                           : std::string("the parts flagged debris in /mesh/parts/debris");
    throw input_error("file '" + file + "': " + what + " selects no element");
  }
  for (std::size_t i = 0; i < np; ++i)
    if (s.part[i]) s.part_names.push_back(mesh.parts[i].name);
  return s;
}

bool particle_selected(const Selection& s, const Mesh& mesh, const Particles& pp, std::size_t i) {
  const auto src = pp.source_element[i];
  if (src >= 0 && static_cast<std::size_t>(src) < s.element.size()) return s.element[static_cast<std::size_t>(src)] != 0;
  const auto m = pp.material[i];
  return m >= 0 && static_cast<std::size_t>(m) < s.material.size() && s.material[static_cast<std::size_t>(m)] != 0;
}

MaterialTable material_table(const Mesh& mesh, const MaterialLibrary& lib) {
  MaterialTable t;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& name : mesh.materials) {
    t.name.push_back(name);
    if (!lib.has(name)) {
      t.density.push_back(nan);
      t.sound_speed.push_back(nan);
      continue;
    }
    const auto& m = lib.get(name);
    t.density.push_back(m.density > 0 ? m.density : nan);
    t.sound_speed.push_back(std::isfinite(m.c0) && m.c0 > 0 ? m.c0 : nan);
  }
  return t;
}

std::vector<SymmetryPlane> symmetry_planes(const Mesh& mesh) {
  std::vector<SymmetryPlane> out;
  for (const auto& ns : mesh.nodesets) {
    if (ns.kind != "symmetry") continue;
    SymmetryPlane p;
    p.name = ns.name;
    for (int c = 0; c < 3; ++c) {
      p.point[c] = ns.point[c];
      p.normal[c] = ns.normal[c];
    }
    out.push_back(p);
  }
  if (out.size() > 32) throw input_error("mesh: more than 32 symmetry planes (" + std::to_string(out.size()) + ")");
  return out;
}

std::vector<std::uint32_t> node_plane_masks(const Mesh& mesh) {
  std::vector<std::uint32_t> mask(mesh.num_nodes(), 0);
  int bit = 0;
  for (const auto& ns : mesh.nodesets) {
    if (ns.kind != "symmetry") continue;
    for (auto n : ns.nodes)
      if (n >= 0 && static_cast<std::size_t>(n) < mask.size()) mask[static_cast<std::size_t>(n)] |= (1u << bit);
    ++bit;
  }
  return mask;
}

// A snapshot of a run whose mesh split along crack faces ([fracture] mode =
// "faces") carries its own nodes and connectivity: the mesh as it is at that
// time, each new node in the node sets of the original node whose element
// corners it took over (a copy stays on its parent's planes).
Mesh split_mesh(const Mesh& mesh, const Snapshot& snap) {
  Mesh m = mesh;
  const std::size_t nn0 = mesh.num_nodes(), nns = snap.node_id.size();
  std::vector<std::int64_t> origin(nns, -1);
  for (std::size_t k = 0; k < snap.conn.size() && k < mesh.conn.size(); ++k) {
    const auto c = static_cast<std::size_t>(snap.conn[k]);
    if (c < nns && origin[c] < 0) origin[c] = mesh.conn[k];
  }
  m.conn = snap.conn;
  m.node_id = snap.node_id;
  m.x = snap.x;
  for (auto& ns : m.nodesets) {
    std::vector<std::uint8_t> in(nn0, 0);
    for (auto n : ns.nodes)
      if (n >= 0 && static_cast<std::size_t>(n) < nn0) in[static_cast<std::size_t>(n)] = 1;
    for (std::size_t i = nn0; i < nns; ++i)
      if (origin[i] >= 0 && in[static_cast<std::size_t>(origin[i])]) ns.nodes.push_back(static_cast<std::int64_t>(i));
  }
  return m;
}

FragmentSet find_fragments(const Mesh& mesh_in, const Snapshot& snap, const Selection& sel, const Params& p,
                           const MaterialTable& materials, const std::string& file) {
  const Mesh split = snap.conn.empty() ? Mesh{} : split_mesh(mesh_in, snap);
  const Mesh& mesh = snap.conn.empty() ? mesh_in : split;
  const std::size_t ne = mesh.num_elements(), nn = mesh.num_nodes();
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw input_error("file '" + file + "', snapshot at t = " + std::to_string(snap.time) + ": " + what);
  };
  need(snap.x.size() == 3 * nn, "nodes/position missing or of the wrong length");
  need(snap.v.size() == 3 * nn, "nodes/velocity missing or of the wrong length");
  need(snap.status.size() == ne, "elements/status missing or of the wrong length");
  const bool use_damage = !snap.damage.empty() && std::isfinite(p.damage_threshold);  // infinite: faces mode
  need(use_damage || !p.damage_required,
       "dataset 'elements/damage' missing, needed for the damage threshold " + std::to_string(p.damage_threshold));

  FragmentSet out;
  out.time = snap.time;
  out.cycle = snap.cycle;
  out.connectivity = to_string(p.connectivity);
  if (use_damage) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "damage>=%.10g", p.damage_threshold);
    out.criterion = buf;
  } else {
    out.criterion = "status";
  }
  out.selection = sel.part_names;
  out.materials = materials;
  out.symmetry_planes = symmetry_planes(mesh);

  // 1. Alive elements: selected, not converted, not damaged past the threshold.
  std::vector<std::uint8_t> alive(ne, 0);
  for (std::size_t e = 0; e < ne; ++e) {
    if (!sel.element[e]) continue;
    out.initial_debris_mass += mesh.mass[e];
    if (snap.status[e] != 0) continue;
    if (use_damage && snap.damage[e] >= p.damage_threshold) {
      out.broken_element_mass += mesh.mass[e];
      continue;
    }
    alive[e] = 1;
  }

  // Positions and velocities of the nodes of remaining elements must be finite.
  const int npe = mesh.npe();
  for (std::size_t e = 0; e < ne; ++e) {
    if (!alive[e]) continue;
    for (int k = 0; k < npe; ++k) {
      const auto n = static_cast<std::size_t>(mesh.conn[e * npe + k]);
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(snap.x[3 * n + c]) || !std::isfinite(snap.v[3 * n + c]))
          need(false, std::string(std::isfinite(snap.x[3 * n + c]) ? "nodes/velocity" : "nodes/position") +
                          ": node " + std::to_string(n) + " (of element " + std::to_string(e) +
                          ") has a non-finite value");
    }
  }

  // 2. Components and numbering.
  Csr adj = element_adjacency(mesh.type, mesh.conn, nn, p.connectivity);
  if (!snap.crack_face.empty()) adj = join_across_holding_cracks(adj, mesh_in, snap, p.crack_open, file);
  const auto root = components(adj, alive);
  // An eroding run's snapshot has the mass each element carries now (its own
  // and what eroded neighbours left at its corners): the fragments' masses.
  const std::vector<double>& emass = snap.mass.empty() ? mesh.mass : snap.mass;
  Numbering num = number_fragments(root, emass, mesh.elem_id);

  // 3. Lumping and properties.
  const auto planes = node_plane_masks(mesh);
  FragmentInputs in;
  in.type = mesh.type;
  in.conn = mesh.conn;
  in.x = snap.x;
  in.v = snap.v;
  in.elem_mass = emass;
  in.elem_part = mesh.part;
  in.elem_material = mesh.material;
  in.node_planes = planes;
  in.num_parts = static_cast<int>(mesh.parts.size());
  in.num_materials = static_cast<int>(mesh.materials.size());
  if (p.lump_below > 0) out.lumped = lump_below(in, num, p.lump_below);
  PropertyParams pp;
  pp.hulls = p.hulls;
  pp.obb_min_elements = p.obb_min_elements;
  fragment_properties(in, num, pp, out.fragments);
  out.element_fragment = std::move(num.element_fragment);

  // 4. Particles of the debris, one to a row, in file order.
  for (std::size_t i = 0; i < snap.particles.size(); ++i)
    if (particle_selected(sel, mesh, snap.particles, i)) out.particles.push_back_from(snap.particles, i);
  return out;
}

std::vector<std::int64_t> parents(const FragmentSet& prev, const FragmentSet& cur) {
  const std::size_t nf = cur.fragments.size();
  std::vector<std::map<std::int64_t, std::int64_t>> votes(nf);
  const std::size_t ne = std::min(prev.element_fragment.size(), cur.element_fragment.size());
  for (std::size_t e = 0; e < ne; ++e) {
    const auto c = cur.element_fragment[e], q = prev.element_fragment[e];
    if (c >= 0 && q >= 0) ++votes[static_cast<std::size_t>(c)][q];
  }
  std::vector<std::int64_t> out(nf, -1);
  for (std::size_t f = 0; f < nf; ++f) {
    std::int64_t best = 0;
    for (auto [q, n] : votes[f])  // ascending q: ties keep the smaller id
      if (n > best) {
        best = n;
        out[f] = q;
      }
  }
  return out;
}

std::string csv_text(const FragmentSet& s) {
  const auto& f = s.fragments;
  std::ostringstream o;
  o.precision(17);
  o << "id,n_elements,mass_kg,center_x_m,center_y_m,center_z_m,velocity_x_m_s,velocity_y_m_s,velocity_z_m_s,"
       "kinetic_energy_J,angular_momentum_x,angular_momentum_y,angular_momentum_z,"
       "inertia_xx,inertia_yy,inertia_zz,inertia_xy,inertia_yz,inertia_zx,principal_1,principal_2,principal_3,"
       "polar_angle_rad,azimuthal_angle_rad,hull_volume_m3,hull_area_m2,presented_area_m2,"
       "box_1_m,box_2_m,box_3_m,aspect_ratio,aspect_ratio_middle,obb_1_m,obb_2_m,obb_3_m,"
       "symmetry_planes,mirrored_mass_kg,part,material\n";
  for (std::size_t i = 0; i < f.size(); ++i) {
    o << f.id[i] << ',' << f.n_elements[i] << ',' << f.mass[i];
    for (int c = 0; c < 3; ++c) o << ',' << f.center[3 * i + c];
    for (int c = 0; c < 3; ++c) o << ',' << f.velocity[3 * i + c];
    o << ',' << f.kinetic_energy[i];
    for (int c = 0; c < 3; ++c) o << ',' << f.angular_momentum[3 * i + c];
    for (int c = 0; c < 6; ++c) o << ',' << f.inertia[6 * i + c];
    for (int c = 0; c < 3; ++c) o << ',' << f.principal_moments[3 * i + c];
    o << ',' << f.polar_angle[i] << ',' << f.azimuthal_angle[i] << ',' << f.hull_volume[i] << ','
      << f.hull_area[i] << ',' << f.presented_area[i];
    for (int c = 0; c < 3; ++c) o << ',' << f.box_lengths[3 * i + c];
    o << ',' << f.aspect_ratio[i] << ',' << f.aspect_ratio_middle[i];
    for (int c = 0; c < 3; ++c) o << ',' << f.obb_lengths[3 * i + c];
    o << ',' << f.symmetry_planes[i] << ',' << f.mirrored_mass[i] << ',' << f.part[i] << ',' << f.material[i]
      << '\n';
  }
  return o.str();
}

std::string summary_text(const FragmentSet& s, std::size_t top_n) {
  const auto& f = s.fragments;
  double mf = 0, mp = 0;
  for (double m : f.mass) mf += m;
  for (double m : s.particles.mass) mp += m;
  const double m0 = s.initial_debris_mass;
  auto pct = [&](double m) { return m0 > 0 ? 100.0 * m / m0 : 0.0; };
  char line[256];
  std::ostringstream o;
  std::snprintf(line, sizeof line, "time %.6g s (cycle %lld), connectivity %s, broken when %s\n", s.time, s.cycle,
                s.connectivity.c_str(), s.criterion == "status" ? "converted" : ("converted or " + s.criterion).c_str());
  o << line;
  std::snprintf(line, sizeof line, "initial debris mass %.6g kg (parts: %s)\n", m0, join(s.selection).c_str());
  o << line;
  std::snprintf(line, sizeof line, "  %-28s %10s %14s %9s\n", "class", "count", "mass [kg]", "% initial");
  o << line;
  std::snprintf(line, sizeof line, "  %-28s %10zu %14.6g %9.4f\n", "fragments", f.size(), mf, pct(mf));
  o << line;
  if (s.lumped.mass_limit > 0) {
    char name[64];
    std::snprintf(name, sizeof name, "lumped (< %.4g kg)", s.lumped.mass_limit);
    std::snprintf(line, sizeof line, "  %-28s %10lld %14.6g %9.4f\n", name, s.lumped.count, s.lumped.mass,
                  pct(s.lumped.mass));
    o << line;
  }
  std::snprintf(line, sizeof line, "  %-28s %10zu %14.6g %9.4f\n", "particles", s.particles.size(), mp, pct(mp));
  o << line;
  if (s.broken_element_mass > 0) {
    std::snprintf(line, sizeof line, "  %-28s %10s %14.6g %9.4f\n", "damaged, not converted", "", s.broken_element_mass,
                  pct(s.broken_element_mass));
    o << line;
  }
  const double tot = mf + mp + s.lumped.mass + s.broken_element_mass;
  std::snprintf(line, sizeof line, "  %-28s %10s %14.6g %9.4f\n", "total", "", tot, pct(tot));
  o << line;
  const std::size_t n = std::min(top_n, f.size());
  if (n) {
    o << "largest fragments:\n";
    std::snprintf(line, sizeof line, "  %6s %9s %12s %12s %10s %10s %8s %6s\n", "id", "elements", "mass [g]",
                  "mass [grain]", "|v| [m/s]", "polar[deg]", "aspect", "planes");
    o << line;
    for (std::size_t i = 0; i < n; ++i) {
      const double sp = std::sqrt(f.velocity[3 * i] * f.velocity[3 * i] + f.velocity[3 * i + 1] * f.velocity[3 * i + 1] +
                                  f.velocity[3 * i + 2] * f.velocity[3 * i + 2]);
      std::snprintf(line, sizeof line, "  %6lld %9lld %12.5g %12.5g %10.4g %10.3f %8.3g %6u\n",
                    static_cast<long long>(f.id[i]), static_cast<long long>(f.n_elements[i]), f.mass[i] * 1e3,
                    f.mass[i] / units::grain, sp, f.polar_angle[i] * 180 / units::pi, f.aspect_ratio[i],
                    f.symmetry_planes[i]);
      o << line;
    }
  }
  return o.str();
}

}  // namespace frag::fragfind
