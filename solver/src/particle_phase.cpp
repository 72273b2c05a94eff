// The particles in the solver's cycle: motion and particle-mesh contact
// (see solver/particle_phase.h).
#include "solver/particle_phase.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstring>
#include <limits>

namespace frag::solver {

namespace {

// The six faces of a hexahedron (VTK order), each wound so that the normal of
// its diagonals (x2 - x0) x (x3 - x1) points out of the element (sph_contact.h).
constexpr int kContactFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                     {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
// The four edges of a quadrilateral (nodes 0-1-2-3 counter-clockwise), edge k
// from node k to node k + 1: its outward normal is the tangent turned clockwise.
constexpr int kContactEdges[4][4] = {{0, 1, -1, -1}, {1, 2, -1, -1}, {2, 3, -1, -1}, {3, 0, -1, -1}};

// Node a of face f of element e (the element's corner of the face table).
std::int32_t face_node(const Elements& el, std::size_t e, int f, int a) {
  const int corner = el.kind == ElementKind::hex8 ? kContactFaces[f][a] : kContactEdges[f][a];
  return el.conn[static_cast<std::size_t>(el.npe) * e + static_cast<std::size_t>(corner)];
}

}  // namespace

void build_particle_contact(const Elements& el, std::size_t num_nodes,
                            const std::vector<BoundaryCondition>& boundaries, ParticleContact& c) {
  const std::size_t ne = el.size();
  const bool hex = el.kind == ElementKind::hex8;
  c.faces_per_element = hex ? 6 : 4;
  c.nodes_per_face = hex ? 4 : 2;
  const std::size_t fpe = static_cast<std::size_t>(c.faces_per_element);
  const int npf = c.nodes_per_face;
  // Faces keyed by their sorted nodes (unused entries -1); equal keys are the
  // two sides of one face.
  std::vector<std::pair<std::array<std::int32_t, 4>, std::int64_t>> keys(fpe * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t f = 0; f < fpe; ++f) {
      std::array<std::int32_t, 4> k{-1, -1, -1, -1};
      for (int a = 0; a < npf; ++a) k[static_cast<std::size_t>(a)] = face_node(el, e, static_cast<int>(f), a);
      std::sort(k.begin(), k.end());
      keys[fpe * e + f] = {k, static_cast<std::int64_t>(fpe * e + f)};
    }
  std::sort(keys.begin(), keys.end());
  c.across.assign(fpe * ne, -1);
  const auto owner = [&](std::int64_t face) { return static_cast<std::int32_t>(face / static_cast<std::int64_t>(fpe)); };
  for (std::size_t i = 0; i + 1 < keys.size(); ++i)
    if (keys[i].first == keys[i + 1].first) {
      c.across[static_cast<std::size_t>(keys[i].second)] = owner(keys[i + 1].second);
      c.across[static_cast<std::size_t>(keys[i + 1].second)] = owner(keys[i].second);
      ++i;
    }
  // Faces on a plane boundary: all four nodes in one symmetry or wall set.
  std::vector<std::uint64_t> mask(num_nodes, 0);
  std::size_t bit = 0;
  for (const auto& b : boundaries) {
    if (b.kind == BcKind::velocity) continue;
    if (bit < 64)
      for (auto i : b.nodes) mask[static_cast<std::size_t>(i)] |= std::uint64_t{1} << bit;
    ++bit;
  }
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t f = 0; f < fpe; ++f) {
      std::int32_t& a = c.across[fpe * e + f];
      if (a != -1) continue;
      std::uint64_t m = ~std::uint64_t{0};
      for (int k = 0; k < npf; ++k) m &= mask[static_cast<std::size_t>(face_node(el, e, static_cast<int>(f), k))];
      if (m != 0) a = -2;
    }
  c.face_nodes.clear();
  c.face_nodes.reserve(fpe * static_cast<std::size_t>(npf) * ne);
  c.node_force.assign(3 * num_nodes, 0.0);
  c.dirty = true;
}

void update_contact_faces(const Elements& el, ParticleContact& c, const Domain* dom) {
  c.face_nodes.clear();  // capacity kept: every face of every element reserved
  c.face_key.clear();
  c.face_searched.clear();
  const std::size_t ne = el.size();
  const std::size_t fpe = static_cast<std::size_t>(c.faces_per_element);
  for (std::size_t e = 0; e < ne; ++e) {
    if (el.status[e]) continue;
    for (std::size_t f = 0; f < fpe; ++f) {
      const std::int32_t a = c.across[fpe * e + f];
      if (a == -2 || (a >= 0 && !el.status[static_cast<std::size_t>(a)])) continue;
      for (int k = 0; k < c.nodes_per_face; ++k) c.face_nodes.push_back(face_node(el, e, static_cast<int>(f), k));
      if (dom) {
        // A ghost's face with no element across may have its neighbour on no
        // rank's list here (beyond the ghost layer): not searched, only
        // found by key, which a true boundary face alone can be.
        c.face_key.push_back(dom->element_row[e] * static_cast<std::int64_t>(fpe) + static_cast<std::int64_t>(f));
        c.face_searched.push_back(dom->element_owned[e]);
      }
    }
  }
  c.dirty = false;
}

std::size_t evaluate_contact(double h_factor, const frag::sph::Particles& p, const Nodes& nodes, double dt,
                             double motion_dt, ParticleContact& c, const Domain* dom) {
  const std::size_t n = p.n;
  ContactSprings& sp = c.springs;
  sp.radius.resize(n);
  c.particle_force.assign(3 * n, 0.0);
  {  // node-sized: parallel, as the cycle's other node loops
    const auto m = static_cast<std::int64_t>(c.node_force.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < m; ++k) c.node_force[static_cast<std::size_t>(k)] = 0.0;
  }
  // Distributed: no face on any rank is one process's empty list; a rank
  // with no face of its own while others have some takes part in the merge.
  bool no_faces = c.face_nodes.empty();
  if (dom && n > 0) {
    const bool mine = std::find(c.face_searched.begin(), c.face_searched.end(), 1) != c.face_searched.end();
    no_faces = dom->max(mine ? 1 : 0) == 0;
  }
  if (n == 0 || no_faces) {
    c.state.energy = 0;
    return c.state.contacts = 0;
  }
  c.time_scale.resize(n);
  sp.gap_offset.resize(n, std::numeric_limits<double>::quiet_NaN());
  sp.last_gap.resize(n, 0.0);
  sp.stiffness.resize(n, 0.0);
  sp.side.resize(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    // a particle in contact keeps its radius (its spring's rest length): a
    // radius that followed h would compress or relax the spring without work
    if (std::isnan(sp.gap_offset[i]) || !(sp.radius[i] > 0)) sp.radius[i] = p.h[i] / (2.0 * h_factor);
    c.time_scale[i] = p.h[i] / p.sound_speed[i];
  }
  const frag::sph::ContactParticles cp{std::span<const double>(p.position.data(), 3 * n),
                                       std::span<const double>(p.mass.data(), n), sp.radius, c.time_scale,
                                       std::span<const double>(p.velocity.data(), 3 * n), sp.gap_offset,
                                       sp.last_gap, sp.stiffness, sp.side};
  frag::sph::ContactFaces cf{c.face_nodes, nodes.x, nodes.v, nodes.mass};
  cf.changed = c.changed;
  cf.motion_dt = motion_dt;
  cf.nodes_per_face = c.nodes_per_face;
  if (dom) {
    cf.face_key = c.face_key;
    cf.searched = c.face_searched;
    // Only the particles with a face here travel (index and hit), to every
    // rank, which keeps the lowest (distance, key) of each: the exchange is
    // the particles near a surface, not all of them.
    cf.merge = [dom](std::span<frag::sph::ContactHit> hits) {
      struct Found {
        std::int64_t particle;
        frag::sph::ContactHit hit;
      };
      std::vector<Found> mine;
      for (std::size_t i = 0; i < hits.size(); ++i)
        if (hits[i].key >= 0) mine.push_back({static_cast<std::int64_t>(i), hits[i]});
      const std::vector<unsigned char> all = dom->all_gather_concat(mine.data(), mine.size() * sizeof(Found));
      for (std::size_t k = 0; k < all.size() / sizeof(Found); ++k) {
        Found f;
        std::memcpy(static_cast<void*>(&f), all.data() + k * sizeof(Found), sizeof(Found));
        frag::sph::ContactHit& h = hits[static_cast<std::size_t>(f.particle)];
        if (h.key < 0 || f.hit.dist2 < h.dist2 || (f.hit.dist2 == h.dist2 && f.hit.key < h.key)) h = f.hit;
      }
    };
  }
  c.changed = false;
  frag::sph::particle_face_contact(c.prm, cp, cf, dt, c.state, c.particle_force, c.node_force);
  if (!nodes.amass.empty() && c.state.contacts > 0) {
    // Axisymmetric: the reactions on the rings into the area-weighted measure
    // of the nodal forces (a = f / amass): f = R amass / mass, so that the
    // ring momentum mass dv = R dt of each node is the reaction's impulse.
    const auto nn = static_cast<std::int64_t>(nodes.size());
#pragma omp parallel for schedule(static)
    for (std::int64_t j = 0; j < nn; ++j) {
      const auto i = static_cast<std::size_t>(j);
      const double s = nodes.mass[i] > 0 ? nodes.amass[i] / nodes.mass[i] : 0.0;
      for (int k = 0; k < 3; ++k) c.node_force[3 * i + k] *= s;
    }
  }
  return c.state.contacts;
}

void add_contact_reactions(const ParticleContact& c, Nodes& nodes) {
  if (c.state.contacts == 0) return;
  const auto m = static_cast<std::int64_t>(nodes.f.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < m; ++k) nodes.f[static_cast<std::size_t>(k)] += c.node_force[static_cast<std::size_t>(k)];
}

double particle_accelerations(ElementKind kind, const frag::sph::Params& prm, frag::sph::Particles& p,
                              frag::sph::axi::AxiWork& w, std::size_t first) {
  return kind == ElementKind::quad_axisymmetric ? frag::sph::axi::accelerations(prm, p, w)
                                                : frag::sph::accelerations(prm, p, w, first);
}

double move_particles(ParticleMotion motion, ElementKind kind, const frag::sph::Params& prm,
                      frag::sph::Particles& p, frag::sph::axi::AxiWork& w, const ParticleContact* contact, double dt,
                      double dt_kick) {
  const std::size_t n = p.n;
  if (n == 0) return std::numeric_limits<double>::infinity();
  w.accel.resize(3 * n, 0.0);
  if (motion == ParticleMotion::ballistic) std::fill(w.accel.begin(), w.accel.end(), 0.0);
  if (contact && contact->state.contacts > 0)
    for (std::size_t i = 0; i < std::min(n, contact->particle_force.size() / 3); ++i)
      for (int k = 0; k < 3; ++k) w.accel[3 * i + k] += contact->particle_force[3 * i + k] / p.mass[i];
  frag::sph::kick_velocities(p, w.accel, dt_kick);
  frag::sph::drift_positions(prm, p, dt);
  if (motion == ParticleMotion::ballistic) return std::numeric_limits<double>::infinity();
  return kind == ElementKind::quad_axisymmetric ? frag::sph::axi::interact(prm, p, w, dt)
                                                : frag::sph::interact(prm, p, w, dt);
}

}  // namespace frag::solver
