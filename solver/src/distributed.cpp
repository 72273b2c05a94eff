// A distributed run on the driver's side (solver/distributed.h).
#include "solver/distributed.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "frag/error.h"
#include "solver/driver.h"

namespace frag::solver {

void check_distributable(const frag::Scene& scene, const frag::Mesh& mesh) {
  const std::string not_yet = " distributed yet (issue #18; solver/README.md, \"Distributed runs (MPI)\")";
  const SolverSetup su = setup_from_scene(scene, mesh);
  const FractureParams& fp = su.params.fracture;
  const frag::Section& f = scene.section("fracture");
  // Damage, the conversions into particles and the particles themselves
  // (every rank holds them all) are distributed; cracks along faces are not.
  if (fp.enabled && fp.mode == FractureMode::faces)
    throw input_error(f.where() + ", key mode: cracks along faces are not" + not_yet +
                      "; use mode = \"conversion\" (the paper's method: failed elements become particles) under "
                      "mpirun, or run without mpirun");
  if (fp.erode_distorted_solids)
    throw input_error(f.where() + ", key distorted_solids: \"erode\" is not" + not_yet +
                      "; use \"particles\" under mpirun, or run without mpirun");
}

frag::Mesh local_mesh(const frag::Mesh& m, const Domain& d) {
  const std::size_t nn = m.num_nodes(), ne = m.num_elements();
  const auto npe = static_cast<std::size_t>(m.npe());
  if (d.global_nodes != static_cast<std::int64_t>(nn) || d.global_elements != static_cast<std::int64_t>(ne))
    throw Error(ExitCode::internal, "local_mesh: the domain is for another mesh");
  frag::Mesh l;
  l.type = m.type;
  l.domain = m.domain;
  l.sector_angle = m.sector_angle;
  l.parts = m.parts;
  l.materials = m.materials;
  std::vector<std::int64_t> local(nn, -1);  // mesh row -> local node
  const std::size_t ln = d.node_row.size(), le = d.element_row.size();
  l.x.resize(3 * ln);
  if (m.node_id.size() == nn) l.node_id.resize(ln);
  for (std::size_t i = 0; i < ln; ++i) {
    const auto r = static_cast<std::size_t>(d.node_row[i]);
    local[r] = static_cast<std::int64_t>(i);
    for (std::size_t c = 0; c < 3; ++c) l.x[3 * i + c] = m.x[3 * r + c];
    if (!l.node_id.empty()) l.node_id[i] = m.node_id[r];
  }
  if (l.node_id.empty()) l.node_id.assign(d.node_row.begin(), d.node_row.end());  // the ids are the rows
  auto pick = [&](const auto& from, auto& to) {
    if (from.size() != ne) return;
    to.resize(le);
    for (std::size_t k = 0; k < le; ++k) to[k] = from[static_cast<std::size_t>(d.element_row[k])];
  };
  pick(m.elem_id, l.elem_id);
  pick(m.part, l.part);
  pick(m.material, l.material);
  pick(m.volume, l.volume);
  pick(m.mass, l.mass);
  pick(m.min_scaled_jacobian, l.min_scaled_jacobian);
  pick(m.aspect_ratio, l.aspect_ratio);
  l.conn.resize(npe * le);
  for (std::size_t k = 0; k < le; ++k)
    for (std::size_t a = 0; a < npe; ++a) {
      const std::int64_t i = local[static_cast<std::size_t>(m.conn[npe * static_cast<std::size_t>(d.element_row[k]) + a])];
      if (i < 0) throw Error(ExitCode::internal, "local_mesh: an element's node is not local");
      l.conn[npe * k + a] = i;
    }
  for (const auto& ns : m.nodesets) {
    frag::NodeSet s = ns;
    s.nodes.clear();
    for (auto n : ns.nodes)
      if (n >= 0 && static_cast<std::size_t>(n) < nn && local[static_cast<std::size_t>(n)] >= 0)
        s.nodes.push_back(local[static_cast<std::size_t>(n)]);
    l.nodesets.push_back(std::move(s));
  }
  return l;
}

frag::Snapshot gather_snapshot(const frag::Snapshot& s, const Domain& d) {
  if (!s.node_id.empty() || !s.conn.empty() || !s.crack_face.empty())
    throw Error(ExitCode::internal, "gather_snapshot: split nodes or cracks are not distributed");
  frag::Snapshot g;
  g.time = s.time;
  g.cycle = s.cycle;
  g.has_particles = s.has_particles;
  // Every rank holds every particle; the row of each one's element is known
  // where that element is held (-1 elsewhere): the largest over the ranks.
  const auto& src = s.particles.source_element;
  const std::vector<unsigned char> rows = d.gather_concat(src.data(), src.size() * sizeof(std::int64_t));
  if (d.root()) {
    g.particles = s.particles;
    const std::size_t n = src.size();
    for (std::size_t k = 0; n > 0 && k < rows.size() / (n * sizeof(std::int64_t)); ++k)
      for (std::size_t i = 0; i < n; ++i) {
        std::int64_t r;
        std::memcpy(&r, rows.data() + (k * n + i) * sizeof r, sizeof r);
        g.particles.source_element[i] = std::max(g.particles.source_element[i], r);
      }
  }
  g.x = d.gather_rows(s.x, 3, true);
  g.v = d.gather_rows(s.v, 3, true);
  // Every element field, each where some rank has it (all ranks write the same list).
  auto elements = [&](const auto& from, auto& to, std::size_t comps) {
    if (d.max(from.empty() ? 0 : 1) == 0) return;
    to = d.gather_rows(from, comps, false);
  };
  elements(s.status, g.status, 1);
  elements(s.criterion, g.criterion, 1);
  elements(s.damage, g.damage, 1);
  elements(s.fracture_factor, g.fracture_factor, 1);
  elements(s.density, g.density, 1);
  elements(s.pressure, g.pressure, 1);
  elements(s.von_mises, g.von_mises, 1);
  elements(s.eps_p, g.eps_p, 1);
  elements(s.eps_p_rate, g.eps_p_rate, 1);
  elements(s.temperature, g.temperature, 1);
  elements(s.burn_fraction, g.burn_fraction, 1);
  elements(s.internal_energy, g.internal_energy, 1);
  elements(s.strain_rate, g.strain_rate, 6);
  return g;
}

}  // namespace frag::solver
