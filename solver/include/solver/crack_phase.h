#pragma once
// Cracks along element faces in the cycle ([fracture] mode = "faces"; issue
// #14; solver/fracture/README.md, "Cracks along faces"; docs/physics.md,
// "Cracks along faces"). The kernels of solver_fracture (face table, node
// splitting, insertion, cohesive law, per-face flaws) wired into the solver's
// arrays. Simulation calls three functions:
//
//   crack_setup        once, on the conforming mesh: face table, per-face
//                      flaw factors, cohesive parameters, new-id base.
//   crack_forces       each cycle after the nodal forces at x^n are
//                      assembled (and the particle contact added), before the
//                      velocity update: cohesive tractions and the closing
//                      penalty on the node pairs of the broken faces, equal
//                      and opposite; the cohesive energy at x^n.
//   crack_insert       each cycle after the materials (damage and stress at
//                      t^(n+1)): select_faces_to_break, split_nodes, every
//                      per-node array grown, node maps and constraints
//                      rebuilt, cohesive states started.
//
// Hexahedra (3D) and quadrilaterals in plane strain (faces are edges, areas
// per metre); the set-up refuses axisymmetric meshes with an input error
// (their nodal forces are in the area-weighted measure).
// Deterministic: the face selection is order-free, the splitting serial; the
// pairs' states and forces face by face in parallel, their energies exact
// sums, the forces added to the nodes serially in pair order.
#include <cstdint>
#include <span>
#include <vector>

#include "frag/exact_sum.h"
#include "solver/cohesive.h"
#include "solver/crack_insertion.h"
#include "solver/crack_topology.h"
#include "solver/state.h"

namespace frag::solver {

struct CrackPhase {
  bool on = false;
  frag::ElementType type = frag::ElementType::hex8;   // hex8, or quad4 in plane strain
  frag::MeshDomain domain = frag::MeshDomain::full3d;  // full3d or plane_strain
  frag::fracture::FaceTable table;
  frag::fracture::CohesiveParams cohesive;    // G_c, beta
  frag::fracture::InsertionParams insertion;  // least normal traction, one face per element, flow, damage per crack
  frag::fracture::ElasticConstants elastic;   // of the first cracking material (for the zone length)
  double penalty_factor = 0.5;                // closing penalty k = factor m* / dt^2 [-]
  // Largest sum of a node's pair ratios k dt^2 / m*: the room the elements'
  // own stiffness leaves under the stable limit 4, halved, 2 (1 - C^2) with
  // C the safety factor on the stable step (crack_forces) [-].
  double penalty_cap = 2.0;
  std::int64_t new_id_base = 0;               // largest global node id of the conforming mesh + 1 [id]
  // Set-up on the conforming mesh, not checkpointed (crack_setup rebuilds them):
  std::vector<double> centroid0;              // per face: centroid on the conforming mesh, 3 per face [m]
  std::vector<std::int32_t> face_node0;       // per face: its npf nodes on the conforming mesh [index]
  std::size_t nodes0 = 0;                     // nodes of the conforming mesh [count]
  frag::fracture::FaceGrid grid;              // faces by conforming centroid (insertion rule 5; empty when off)
  // Scratch of crack_insert, kept from call to call so that a cycle's work
  // follows the candidate faces, not the table (not checkpointed: after a
  // restart it starts empty and is rebuilt from the checkpointed state).
  struct InsertScratch {
    std::vector<std::int32_t> normal_set;     // faces whose `normal` the last call wrote (zeroed first) [index]
    std::vector<std::uint8_t> pass;           // per face: passed the screen in this call [flag]
    std::vector<double> stress;               // per element: Cauchy stress, 6 (only the ranked faces' elements) [Pa]
    std::vector<double> damage;               // per element: the damage that may open a face [-]
    std::vector<std::uint8_t> can, material_can;  // per element [flag]
    std::vector<std::uint8_t> on_crack;       // per conforming node: a node of a broken face [flag]
    std::size_t pairs_seen = 0;               // pairs already marked in on_crack [count]
    std::vector<std::uint8_t> cohesive;       // per face: broken and not yet apart (insertion rule 5 (a)) [flag]
    std::vector<std::int32_t> cohesive_faces;  // the broken faces still flagged in `cohesive`, increasing [index]
    std::size_t faces_seen = 0;               // broken faces (in pair order) already in cohesive_faces [count]
  } scratch;
  // crack_forces' bookkeeping, derived from the state (not checkpointed:
  // after a restart it starts empty and the first call rebuilds it). A
  // broken face is frozen once all its pairs are spent or one of its
  // elements has left the mesh; neither ever comes back, and a frozen face
  // exerts nothing and dissipates no more.
  struct ForceScratch {
    std::vector<std::int32_t> live;           // broken faces (pair groups j: pairs npf j ..) not frozen, increasing [index]
    std::size_t seen = 0;                     // pair groups examined [count]
    // What the frozen faces' pairs dissipated [J]: one accumulator, held in a
    // vector (an ExactSum aligns to 16 bytes, which would pad CrackPhase; fields.cpp).
    std::vector<frag::ExactSum> frozen_dissipated = std::vector<frag::ExactSum>(1);
    std::vector<double> ratio_sum;            // per node: the sum of its pairs' k dt^2 / m* (zero between calls) [-]
    std::vector<std::int32_t> touched;        // the nodes whose ratio_sum the call set [index]
    std::vector<std::int32_t> eval;           // the live faces the call evaluates, increasing [index]
    // Per pair group: whether its last evaluation left every pair spent (open,
    // past delta_c, penalty off): 0 no, 1 yes, 2 not known (joined since, or
    // a fresh scratch after a restart: read from the pairs' states) [flag]
    std::vector<std::uint8_t> spent;
    std::vector<double> pair_force;           // per pair: the force on side a's node, 3 per pair [N]
  } force_scratch;
  std::vector<std::uint8_t> broken;           // per face: 1 broken [flag]
  std::vector<double> damage_spent;           // per element: its damage when one of its faces last broke [-]
  std::vector<double> factor;                 // per face: flaw factor [-]
  std::vector<double> normal;                 // per face: unit normal at x^(n+1), 3 per face (scratch) [-]
  std::vector<double> traction;               // per face: sigma_f n when it broke, 3 per face (global) [Pa]
  std::vector<double> area0;                  // per face: area on the conforming mesh [m^2]
  std::vector<double> element_length;         // per face: cube root of the smaller element volume (initial) [m]
  // Node pairs of the broken faces: npf per broken face, in the order of breaking.
  std::vector<std::int32_t> pair_face;        // face index [index]
  std::vector<std::uint8_t> pair_k;           // node k of the face (side a's winding) [0, npf)
  std::vector<std::int32_t> pair_na, pair_nb;  // current node on side a, side b (refreshed after each split) [index]
  std::vector<std::uint8_t> pair_open;        // 1 once its two nodes are distinct (state started) [flag]
  std::vector<double> pair_area;              // nodal area of the pair, at insertion (its unloading bound k_max) [m^2]
  std::vector<double> pair_t0;                // traction at insertion, global, 3 per pair [Pa]
  std::vector<double> pair_stiffness;         // closing penalty stiffness, fixed at insertion; 0 once the pair has come apart (crack_forces) [N/m]
  std::vector<frag::fracture::CohesiveState> pair_state;
  std::vector<double> pair_dissipated;        // energy the pair's law has dissipated, on its area as it was at each step [J]
  std::vector<std::int32_t> waiting;          // pairs not yet open [index]
  // Energies at the last crack_forces (x^n) [J].
  double stored = 0, dissipated = 0, penalty = 0;
  double max_penetration = 0;                 // largest -dn / element length over the run [-]
  double max_unloading_ratio = 0;             // largest dt^2 A k_s (1/m_a + 1/m_b) on the unloading branch (stable < 4) [-]
  double first_sigma_c = 0;                   // effective traction of the first opened pair [Pa]
  std::size_t faces_broken = 0, nodes_added = 0, pairs_open = 0;
  double energy() const { return stored + dissipated + penalty; }
};

// Set-up on the conforming mesh. Throws an input error naming [fracture]
// mode when the mesh is axisymmetric. `weibull_seed`: the scene's seed;
// `dt_factor`: the safety factor C on the stable step (the penalty's node cap).
void crack_setup(CrackPhase& c, const FractureParams& fp, const std::vector<MaterialModel>& models,
                 const Nodes& nodes, const Elements& el, std::uint64_t weibull_seed, double dt_factor);

// Adds the cohesive and penalty forces at x^n (nodes.x) to nodes.f; updates
// the cohesive states and the energies. dt: the step about to be taken
// (bounds the penalty stiffness) [s]. Faces with a converted element carry nothing.
void crack_forces(CrackPhase& c, const Elements& el, Nodes& nodes, double dt);

// After the materials: breaks the faces that meet the criterion at state
// `st` (t^(n+1)) and positions nodes.x, splits their nodes, grows every
// per-node array (nodes, the constraints, the boundary node sets, the
// active-element counts, the contact's node forces, the scratch `partial`)
// and starts the cohesive states of the pairs that opened. dt: the step just
// taken [s]. `faces` (optional): break these faces instead of selecting
// (tests). Returns the number of nodes added.
struct ParticleContact;
std::size_t crack_insert(CrackPhase& c, const std::vector<MaterialModel>& models, Nodes& nodes, Elements& el,
                         const ElementState& st, NodeConstraints& bc, std::vector<BoundaryCondition>& boundaries,
                         std::vector<std::int32_t>& active_per_node, ParticleContact& contact,
                         double dt, const std::vector<std::int32_t>* faces = nullptr);

// After elements have left the mesh (converted to particles, eroded): the
// nodes of those in `left` (element indices; those still active are skipped)
// on a face with a side of a material that cracks split where the elements
// still in the mesh round a node no longer hang together across unbroken
// faces (crack_topology.h, split_nodes with the removed flags), the per-node
// arrays grow as in crack_insert, and the broken faces whose pairs so come
// apart start their cohesive states at `st`. dt: the step (the closing
// penalty's stiffness) [s]. Returns the number of nodes added.
std::size_t crack_release(CrackPhase& c, const std::vector<MaterialModel>& models, Nodes& nodes, Elements& el,
                          const ElementState& st, NodeConstraints& bc, std::vector<BoundaryCondition>& boundaries,
                          std::vector<std::int32_t>& active_per_node, ParticleContact& contact, double dt,
                          std::span<const std::int32_t> left);

// The Cauchy stress of element e at state st, tension positive (deviator
// minus p + q), 6 components (xx yy zz xy yz zx) [Pa].
void cauchy_stress(const ElementState& st, std::size_t e, double out[6]);

}  // namespace frag::solver
