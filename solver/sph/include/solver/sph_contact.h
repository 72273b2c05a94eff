#pragma once
// Contact of SPH particles with the quadrilateral faces of the remaining hex
// mesh, or in 2D with the boundary edges of the remaining quadrilaterals: a
// frictionless penalty contact over plain arrays (the solver passes its
// boundary faces, nodal positions, velocities and masses).
//
// 2D (ContactFaces::nodes_per_face = 2; plane strain in (x, y), axisymmetry in
// (r, z) stored as (x, y), third components 0): each face is a segment
// (x_0, x_1) in the plane, nodes in the counter-clockwise order of its
// quadrilateral, so that the outward normal is the tangent turned clockwise,
// (y_1 - y_0, -(x_1 - x_0)); s is the distance to the closest point of the
// segment, negative behind it; the weights of the closest point are
// (1 - t, t). The union of segments is the boundary curve, continuous across
// its nodes (rounded there), so everything below holds as for the faces.
// Units are those of the caller: per metre in plane strain (masses kg/m,
// forces N/m); in axisymmetry the particles' and nodes' masses are ring
// masses, and the forces those on the rings (the solver turns the nodal
// reactions into its area-weighted measure, particle_phase.h).
//
// Each particle is a sphere of radius r_i (half its spacing: h_i / (2 h_factor)).
// Its gap g = s - r, s the signed distance of its centre from the surface
// that the faces make: each quadrilateral face as the four triangles
// (centroid, x_a, x_a+1) (the centroid's share goes to the four nodes
// equally), which cover it and join their neighbours' without gaps; s is the
// distance to the closest point of the closest triangle (Ericson 2005,
// 5.1.5; ties: the lower face index), negative when the centre is behind
// that triangle (its normal (x_a - c) x (x_a+1 - c) points out of the mesh:
// the face's nodes are ordered so that (x2 - x0) x (x3 - x1) does). In
// contact while g < 0 and the centre is no more than r behind the surface
// (s >= -r): the search finds every face within r of the centre, not all the
// farther ones, so the distance it gives beyond r can jump from one step to
// the next. A centre deeper than that has passed through; a spring still
// loaded then lets go, and the energy it held at the depth r (or, when its
// face went away, at the last evaluation) heats the particle
// (ContactState::heat). The energy of the contact,
//   Phi_i = 1/2 k (g - g0)^2  for g < g0 <= 0,
// is then a continuous function of the particle's and the nodes' positions:
// the distance to a union of triangles is continuous across their edges
// and corners (rounded there), so a particle sliding from one face onto
// the next keeps its spring. The force is its exact gradient (the closest
// point of a triangle is a stationary point of the distance):
//   F = k (g0 - g) n on the particle, n the unit vector from the closest
//   point to the centre (outwards), and -F w_a on node a, w_a the weights of
//   the closest point (sum 1);
// particle and mesh exchange equal and opposite impulses: momentum is
// conserved to round-off, and the work of the pair is -dPhi (the leapfrog
// keeps it to second order in the step).
// Stiffness k = scale m* / tau^2, m* = m_i m_f / (m_i + m_f), m_f the sum of
// the closest face's nodal masses (m* = m_i against a fixed face: node mass
// 0 or +inf), tau the step dt, or the particle's own time scale tau_i when
// given (ContactParticles::time_scale; the solver passes h_i / c_i, so that
// k does not follow the step). With the state arrays (gap_offset,
// stiffness) k is fixed when the spring is first compressed and kept while
// the particle stays in contact: a stiffness that changed under a
// compressed spring would change its energy with no work done. Stable while
// k dt^2 / m* < 4 (default scale 0.1 with tau = dt).
//
// Threads: each particle finds its face on its own (a parallel loop); the
// nodal reactions are then added in particle order, so the result is the same
// on any thread count. Face search: a hierarchical grid, cells of edge
// c 4^l at level l, c the median face box grown by the median radius; each
// face is binned at the lowest level whose edge is at least half its grown
// box, in the cells that box overlaps (at most 4 a side); each particle
// tests the faces of its own cell of each level, and the cells within reach
// when its radius is above the median (a bounding-box test, then the closest
// point). The result is the closest face of all, whatever the grid.
//
// Use in the solver's cycle: after sph::step (which leaves the particles'
// accelerations of t_{n+1} in Work::accel) and the mesh's force evaluation at
// the same positions, call particle_face_contact; add particle_force / m to
// Work::accel and node_force to the nodal forces, before the next kick.
#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

namespace frag::sph {

// One particle's closest face as the search found it: what the force and the
// reactions need of it, so that in a distributed run (the solver's MPI
// domain) the faces searched on one rank can act on a particle that every
// rank holds (ContactFaces::merge). Plain data, trivially copyable.
struct ContactHit {
  double dist2 = 0;            // squared distance of the centre to the closest point; +inf none [m^2]
  std::int64_t key = -1;       // the face's key (ContactFaces::face_key), -1 none [-]
  double gap = 0;              // signed distance minus the radius, s - r [m]
  double w[4] = {0, 0, 0, 0};  // weights of the closest point on the face's nodes [-]
  double n[3] = {0, 0, 0};     // unit vector from the closest point to the centre [-]
  double face_mass = 0;        // sum of the face's nodal masses; +inf when a node is fixed (mass 0 or +inf) [kg]
  double face_speed = 0;       // largest speed of the face's nodes [m/s]
};

struct ContactParams {
  double penalty_scale = 0.1;  // k = scale m* / dt^2 [-]
};

// The faces of the mesh, as the contact sees them.
struct ContactFaces {
  std::span<const std::int64_t> face_nodes;  // nodes_per_face node indices per face: 4, normal (x2-x0)x(x3-x1)
                                             // outwards; 2 (an edge in the (x, y) plane), normal (dy, -dx) outwards [-]
  std::span<const double> node_position;     // 3 per node [m]
  std::span<const double> node_velocity;     // 3 per node [m/s] (unused by the penalty force; kept for damping)
  std::span<const double> node_mass;         // per node [kg]; 0 = fixed (infinite mass)
  bool changed = false;  // the face list changed since the last evaluation (see particle_face_contact)
  double motion_dt = 0;  // time since the last evaluation, over which positions moved with the velocities
                         // given [s]; 0: every loaded spring is re-based when the faces changed
  int nodes_per_face = 4;  // 4: quadrilaterals (3D), 2: segments of the (x, y) plane (2D) [-]
  // A partition of the faces (a distributed run; all three empty: none). The
  // search visits the faces with `searched` 1 only; each particle's hit
  // (the lowest (dist2, key) of them, ties at equal distance to the lower
  // key) goes through `merge`, which makes it the lowest over every rank's
  // hits; the reactions then go to the faces of this list with the merged
  // key (found by face_key, increasing), the others' nodes being another
  // rank's. With one list of all faces and key = index this is the search
  // without a partition, bit for bit.
  std::span<const std::int64_t> face_key = {};   // per face, increasing: its key across the partition [-]
  std::span<const std::uint8_t> searched = {};   // per face: 1 searched here, 0 reactions only [flag]
  std::function<void(std::span<ContactHit>)> merge;  // the hits of every particle, merged in place
};

// The particles, as the contact sees them.
struct ContactParticles {
  std::span<const double> position;  // 3 per particle [m]
  std::span<const double> mass;      // [kg]
  std::span<const double> radius;    // contact radius [m]
  std::span<const double> time_scale = {};  // tau_i of the stiffness [s]; empty: the step dt
  std::span<const double> velocity = {};    // 3 per particle [m/s]: with ContactFaces::motion_dt, tells a
                                            // surface that jumped from one that moved (particle_face_contact)
  // State carried between evaluations (all empty: none; see particle_face_contact):
  std::span<double> gap_offset = {};  // penetration forgiven, g0 <= 0 (NaN: not in contact) [m]
  std::span<double> last_gap = {};    // the gap g of the last evaluation [m]
  std::span<double> stiffness = {};   // k of the loaded spring (0: relaxed or none) [N/m]
  std::span<double> side = {};        // +1 / -1: the side of the surface the spring was loaded from [-]
};

// Scratch and result of one evaluation (one entry per particle; only grows).
struct ContactState {
  std::vector<std::int64_t> face;    // key of the face of the closest point (ContactFaces::face_key; its index without), -1 none within reach [-]
  std::vector<double> gap;           // the gap g = s - r (< 0 in contact) [m]
  std::size_t contacts = 0;          // particles in contact [count]
  double energy = 0;                 // energy stored in the springs, sum 1/2 k (g - g0)^2 over the contacts [J]
  std::vector<double> heat;          // spring energy released this evaluation, per particle, to be added to its
                                     // internal energy by the caller (a re-based spring loaded from behind the
                                     // surface, a loaded spring whose surface was lost; particle_face_contact) [J]
  std::vector<std::pair<std::int64_t, std::int64_t>> bins;  // (grid cell, face), sorted: the face grid [-]
  std::vector<std::pair<std::int64_t, std::int64_t>> bins_scratch;  // scratch of the sort [-]
  std::vector<double> extent;        // scratch: the largest sides of the faces' grown boxes, unordered after use [m]
  std::vector<double> box;           // scratch: per face the bounds of its nodes, lo x y z then hi x y z [m]
  std::vector<std::int64_t> cell_key;    // scratch: the occupied cells of bins, increasing [-]
  std::vector<std::size_t> cell_start;   // scratch: per occupied cell its first entry in bins, one more at the end [-]
  std::vector<std::pair<std::int64_t, std::int64_t>> order;  // scratch: (grid cell, particle), sorted: the search's visiting order [-]
  std::vector<double> order_x;       // scratch: the particles' centres in the search's order, 3 each [m]
  std::vector<double> order_r;       // scratch: their radii in that order [m]
  std::vector<ContactHit> order_hits;  // scratch: the search's hits in its order [-]
  double rbin = 0;                   // the median radius the grid was last sized with [m]
  std::size_t rbin_count = 0;        // particles then [count]
  int rbin_age = 0;                  // evaluations since [count]
  std::vector<ContactHit> hits;      // per particle its hit where face >= 0 (weights, normal, the face's mass
                                     // and speed; the others unset, except with ContactFaces::merge) [-]
};

// Initial penetration (gap_offset given): a particle that enters the reach of
// the surface already inside it (made there by an element that converted
// crushed, its centroid nearer a face than its radius) would be pushed out by
// a spring already compressed: energy out of nothing. So the gap a particle
// has when it comes into contact (NaN in gap_offset: not in contact at the
// last evaluation) is forgiven: the force acts on g - g0, g0 = min(0, g); g0
// then follows g up to 0 as the particle moves out (never down; the spring is
// then relaxed, so this costs no energy). Coming in from outside, the
// forgiven gap is one step's approach. When the faces changed (ContactFaces::
// changed: elements converted, faces appeared or went), the surface under a
// particle in contact may have jumped; the spring is kept: g0 is re-based so
// that g - g0 is that of the last evaluation (last_gap given). Only where it
// jumped: with ContactParticles::velocity and ContactFaces::motion_dt given,
// a gap that changed by no more than the motion allows (the distance to the
// faces is 1-Lipschitz in the particle's and the nodes' positions, so
// |g - g_last| <= (|v_i| + max |v_a|) motion_dt for a surface that only
// moved; a margin of 1.5) is the same surface, and its spring works on. A
// re-based spring is frozen for that evaluation: re-basing every spring at
// every conversion somewhere in the mesh (every step, late in a run) held
// their forces constant while the particles moved, and pumped energy in
// (the default scene to 135 us gained 23% of the released energy so).
//
// Adds the contact forces to particle_force (3 per particle) and node_force
// (3 per node), for a step dt [s] (the penalty stiffness depends on it).
void particle_face_contact(const ContactParams& prm, const ContactParticles& p, const ContactFaces& f, double dt,
                           ContactState& st, std::span<double> particle_force, std::span<double> node_force);

// Sorts (cell, face) pairs pushed in increasing face order, with cells in
// [0, max_key], into std::sort's order of the pairs: a stable
// least-significant-digit radix sort on the cell, 16 bits a pass, which
// leaves equal cells in face order, in linear time (the contact's face grid
// is rebuilt every cycle; std::sort was 6% of a faces-mode Test 2 cycle at
// 3 mm). Below 4096 pairs, or max_key < 0, std::sort itself. tmp: scratch.
void sort_cell_face_pairs(std::vector<std::pair<std::int64_t, std::int64_t>>& v,
                          std::vector<std::pair<std::int64_t, std::int64_t>>& tmp, std::int64_t max_key);

}  // namespace frag::sph
