#pragma once
// The particles in the solver's cycle (issue #4): how the particles that
// converted elements become move, and their contact with the remaining mesh.
//
// Motion ([fracture] particle_motion):
//   sph        solver_sph's leapfrog (sph.h): pair forces with the particles'
//              own materials, artificial viscosity and stress, ghosts at the
//              symmetry planes and rigid walls; continuity density in its
//              logarithmic form, floored by the summation density (positive
//              however fast the products expand; sph.h continuity_floor);
//              h bounded to [kHMinRatio, kHMaxRatio] times the particle's
//              smoothing length at its material's reference density.
//   ballistic  x += v dt (mirrored at the planes); only the contact acts.
//
// The SPH step by element kind (one path, move_particles and
// particle_accelerations): hex8 the 3D step (sph.h, dim 3); plane strain the
// same with dim 2 (positions (x, y, 0), masses per metre, h = h_factor
// sqrt(A) at conversion); axisymmetric the sph_axi.h step (dim 2, ring masses,
// meridional density, hoop terms). In axisymmetry the planes z = const are
// ghost planes; the axis and planes r = const (which sph_axi cannot mirror)
// are walls: a particle that crosses one is mirrored back, without ghosts
// (at the axis r -> -r, v_r -> -v_r: the same ring). A particle exactly on
// the axis stops the run with sph_axi's numerical-failure message.
//
// Contact ([fracture] particle_contact): each particle, a sphere of radius
// h / (2 h_factor) (half its spacing), with the penalty stiffness
// k = kContactScale m* (c/h)^2 (c the particle's longitudinal sound speed: a
// stiffness of the order of the material's, K h, fixed by the particle rather
// than by the step, so that it does not pump energy when the step changes;
// k dt^2 / m* = kContactScale (c dt / h)^2 < 4 is stable: the SPH step has
// c dt / h < 0.3, the mesh's about 0.5), against the boundary faces of the
// active elements (solver_sph particle_face_contact: frictionless penalty
// on the signed distance to the closest point of the surface, each face as
// four triangles round its centroid, so the potential is continuous across
// faces and a particle sliding from face to face keeps its spring; the
// reaction to the face's four nodes with the closest point's weights, so the
// momentum of particles and nodes together is conserved to round-off). The
// boundary faces are the faces of active elements with no active element
// across them, less those on a symmetry plane or rigid wall (the planes act
// on the particles through their ghosts). Time centring: the forces are
// evaluated at x^n (nodes and particles) with the cycle's planned step, added
// to the nodal forces before the velocity update and to the particles'
// accelerations before their kick. A particle that comes into contact already
// within its radius of a face (a crushed element's) is not pushed out: that
// penetration is forgiven (sph_contact.h, gap_offset). While a spring is
// loaded it keeps its stiffness, the particle's radius and the side of the
// surface it was loaded from (a spring whose k or rest length changed under
// load would change its energy with no work done); after conversions the
// surface may jump under a loaded spring, which is then kept as it was.
//
// 2D (quadrilaterals): the contact surface is the boundary curve of the
// active quads, their edges (k from node k to k + 1, outward normal the
// tangent turned clockwise) with no active element across them, less those
// on a symmetry plane, rigid wall or the axis; each particle a disc of radius
// h / (2 h_factor); the same penalty, springs, forgiveness and reactions
// (sph_contact.h, nodes_per_face 2). In axisymmetry the particles' masses and
// nodes.mass are ring masses, so the stiffness, the spring energy (J) and
// the reactions R (on the rings) are in the ring measure; the nodes move by
// f / amass with the area-weighted masses (phases.h), so evaluate_contact
// stores f = R amass / mass: each node's ring momentum changes by R dt,
// and the axial momentum sum m v_z of particles and nodes is exchanged
// exactly (to round-off), the work of the pair being -dPhi in joules.
//
// Energy: the penalty springs store 1/2 k (g - g0)^2 while in contact, a term of the
// balance (Energy::contact; without it a run whose particles stay pressed on
// the mesh shows an apparent loss of 2-15%, see tests/solver/test_particles).
//
// Memory: the face adjacency (6 per hexahedron, 4 per quad) and the list of
// boundary faces (reserved for all of them) are sized at set-up, the nodal reaction array
// (3 per node) too; the list is rebuilt in place after cycles that converted
// elements. Particle-sized scratch grows with the particles only.
#include <cstdint>
#include <span>
#include <vector>

#include "solver/domain.h"
#include "solver/sph.h"
#include "solver/sph_axi.h"
#include "solver/sph_contact.h"
#include "solver/state.h"

namespace frag::solver {

// Bounds of the particles' smoothing length, as ratios to h_ref (sph.h Params).
inline constexpr double kHMinRatio = 0.5;
inline constexpr double kHMaxRatio = 2.0;
// Penalty stiffness scale of the particle-mesh contact (see above).
inline constexpr double kContactScale = 4.0;

// The springs of the contact, one entry per particle: the state the contact
// carries from one evaluation to the next (sph_contact.h ContactParticles).
// The arrays grow to the particle count at each evaluation (particles
// appended since the last one get NaN, 0, 0, 0, +1: not in contact), so
// they may be shorter than the particles between a conversion and the next
// evaluation. Checkpointed as they are (fields.h contact_spring_fields).
struct ContactSprings {
  std::vector<double> radius;            // contact radius of each particle, kept while in contact [m]
  std::vector<double> gap_offset;        // initial penetration forgiven (sph_contact.h) [m]; NaN: not in contact
  std::vector<double> last_gap;          // gap of each particle at the last evaluation (sph_contact.h) [m]
  std::vector<double> stiffness;         // stiffness of each particle's loaded spring, 0 relaxed [N/m]
  std::vector<double> side;              // side of the surface each spring was loaded from, +-1 [-]
};

struct ParticleContact {
  // Per element face (faces_per_element per element: the hexahedron's faces,
  // or the quad's edges): the element across it, -1 none (a boundary of the
  // mesh), -2 on a symmetry plane or rigid wall (never a contact face).
  std::vector<std::int32_t> across;
  int faces_per_element = 6;             // 6 (hex8) or 4 (quad4 edges) [-]
  int nodes_per_face = 4;                // 4 (hex8 faces) or 2 (quad4 edges) [-]
  std::vector<std::int64_t> face_nodes;  // nodes_per_face nodes per current boundary face, outward normal [index]
  // A distributed run (Domain): per boundary face its key, mesh row x
  // faces_per_element + face (increasing, the order of one process's list),
  // and whether this rank searches it (a face of an owned element; the
  // ghosts' faces only take their share of the reactions). Empty otherwise.
  std::vector<std::int64_t> face_key;
  std::vector<std::uint8_t> face_searched;
  bool dirty = true;                     // rebuild face_nodes before the next evaluation (checkpointed; a
                                         // restart rebuilds the list anyway: a function of the element status)
  frag::sph::ContactParams prm;
  frag::sph::ContactState state;
  ContactSprings springs;                // per-particle state of the springs (checkpointed)
  std::vector<double> time_scale;        // h / c of each particle: the penalty stiffness scale m* (c/h)^2 [s] (scratch)
  // Elements converted since the last evaluation: the surface may have jumped
  // under a loaded spring (sph_contact.h ContactFaces::changed). Set by the
  // cycle that converts, read by the next evaluation: a cycle's state
  // (checkpointed; missing from the checkpoint, a restart from the end of a
  // cycle with conversions re-based no spring where the run never stopped did).
  bool changed = false;
  std::vector<double> particle_force;    // 3 per particle [N]
  std::vector<double> node_force;        // reactions, 3 per node, in the nodal forces' measure (axisymmetric:
                                         // area-weighted, see above) [N]
};

// Face adjacency of the hexahedra (faces) or quadrilaterals (edges) and the
// faces that lie on a plane boundary (all their nodes in the node set of one
// symmetry plane, rigid wall or the axis); sizes every array of c (set-up only).
void build_particle_contact(const Elements& el, std::size_t num_nodes,
                            const std::vector<BoundaryCondition>& boundaries, ParticleContact& c);

// The boundary faces of the active elements into c.face_nodes (no allocation);
// with a domain, their keys and search flags too (see ParticleContact).
void update_contact_faces(const Elements& el, ParticleContact& c, const Domain* dom = nullptr);

// Contact forces at the current positions (particles p, nodes) for a step dt:
// c.particle_force and c.node_force (zeroed first); returns the particles in
// contact. Nodes with zero mass are fixed for the contact (they carry no
// active element, so no boundary face touches them). motion_dt: the step since
// the last evaluation (positions moved with the velocities nodes.v and p's),
// which tells the springs whose surface jumped at a conversion from those
// whose surface only moved (sph_contact.h).
// Distributed (dom given): every rank holds every particle; each searches
// the faces of its owned elements and the hits are merged over the ranks
// (each rank's found faces to every rank, the lowest (distance, key) kept),
// so that every rank computes every particle's force
// as one process does and adds the reactions of the faces it holds.
std::size_t evaluate_contact(double h_factor, const frag::sph::Particles& p, const Nodes& nodes, double dt,
                             double motion_dt, ParticleContact& c, const Domain* dom = nullptr);

// nodes.f += c.node_force.
void add_contact_reactions(const ParticleContact& c, Nodes& nodes);

// Moves the particles from t^n to t^(n+1) over dt: accel (a_n, 3 per
// particle; the SPH accelerations or zero) plus the contact force / m kicks
// the velocities over dt_kick = (dt_prev + dt)/2, then the motion of `motion`
// with the SPH step of the element kind (see above). Returns the particles'
// next stable step (+inf for ballistic motion).
double move_particles(ParticleMotion motion, ElementKind kind, const frag::sph::Params& prm,
                      frag::sph::Particles& p, frag::sph::axi::AxiWork& w, const ParticleContact* contact, double dt,
                      double dt_kick);

// The SPH accelerations of the present state (new particles' pair forces
// included) with the step of the element kind; returns its stable step.
// first: the first particle appended by this cycle's conversion (3D and
// plane strain: those of products take at least the density round them,
// sph.h accelerations).
double particle_accelerations(ElementKind kind, const frag::sph::Params& prm, frag::sph::Particles& p,
                              frag::sph::axi::AxiWork& w, std::size_t first = SIZE_MAX);

}  // namespace frag::solver
