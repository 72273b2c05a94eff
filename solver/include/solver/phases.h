#pragma once
// The phases of one solver cycle, each a free function over the structures of
// arrays in state.h and a const Params&. No I/O, no globals, no allocation:
// every array they write was sized at set-up. OpenMP parallel over elements
// or nodes in fixed blocks; every sum that ends in output (the energy terms,
// the works of the constraints) is exact (frag/exact_sum.h), so the results
// depend neither on the thread count nor on how the elements and nodes are
// split (blocks, threads, or the ranks of a partition).
//
// One cycle (Simulation::try_cycle and finish_cycle; the retry of a failed
// try: driver.h advance_cycle), with the points where the MPI domain
// decomposition (domain.h) exchanges:
//   compute_element_forces     corner forces from sigma^n, x^n (+ hourglass)
//   assemble_nodal_forces      gather corners -> nodes      [halo: none, the ghost layer completes every owned node]
//   update_velocities          v^(n+1/2) = v^(n-1/2) + dt_avg f / m
//   apply_boundary_conditions  symmetry planes, walls, prescribed velocity
//   update_positions           x^(n+1) = x^n + dt v^(n+1/2)   [halo: x, v of the halo nodes]
//   apply_axis_contact         axisymmetric: no node crosses r = 0
//   update_kinematics          D, W at the mid-step, V^(n+1), Jacobian check
//   update_materials           viscosity, burn, stress, equation of state, energy
//   compute_stable_dt          next step                    [halo: global min of dt]
//   sum_energies               energy balance               [halo: global exact sums]
#include <cstddef>
#include <cstdint>
#include <vector>

#include "frag/exact_sum.h"
#include "frag/vocabulary.h"
#include "solver/state.h"

namespace frag::solver {

// Why a cycle failed (the first failing element in index order is reported).
enum class Failure : std::uint8_t { none = 0, jacobian = 1, non_finite = 2, dt_floor = 3, energy = 4, step_collapse = 5 };
const char* to_string(Failure f);

struct FailureInfo {
  Failure reason = Failure::none;
  std::int64_t element = -1;  // local element index [index]
  bool failed() const { return reason != Failure::none; }
};

// Fixed blocks for the deterministic parallel loops and sums.
inline constexpr std::size_t kBlock = 512;
inline std::size_t num_blocks(std::size_t n) { return (n + kBlock - 1) / kBlock; }
// Loops over fewer entities than this run on one thread (the fork costs more);
// the results are the same either way.
inline constexpr long long kParallelMin = 2048;

// Elements grouped by material, so that each material law runs over a batch
// with its parameters hoisted (no per-element dispatch). Built at set-up.
struct MaterialGroups {
  std::vector<std::vector<std::int32_t>> elems;  // element indices of each material, increasing [index]
};

// The formulation of a mesh (state.h ElementKind); an input error for a
// mesh the solver cannot run (quadrilaterals in a 3D domain, hexahedra in 2D).
ElementKind element_kind(frag::ElementType type, frag::MeshDomain domain);

// Volume (ring volume in axisymmetry, area x 1 m in plane strain),
// characteristic length and smallest corner Jacobian of element e at the
// positions nodes.x: what update_kinematics computes, for the set-up.
struct ElementGeometry {
  double vol = 0;           // [m^3]
  double len = 0;           // [m]
  double min_jacobian = 0;  // [m^3] (hex8) or [m^2] (quad4)
};
ElementGeometry element_geometry(const Nodes& nodes, const Elements& el, std::size_t e);

// The node-to-element map (Nodes::elem_offset, elem_corner: the corners at
// each node in increasing order) from el.conn, for nodes.size() nodes: at
// set-up, after cracks split nodes (crack_phase.h) and on restart.
void build_node_element_map(Nodes& nodes, const Elements& el);

// Stores the uniform-strain gradients b(x) of every element in el.fcorner
// (what update_kinematics leaves there): before the first cycle and after a
// restart.
void compute_gradients(const Nodes& nodes, Elements& el);

// Corner forces f_a = -sigma b_a (b: uniform-strain gradients at x^n, read
// from el.fcorner, which they then overwrite) plus
// the Flanagan-Belytschko hourglass forces, for every element. Writes
// el.fcorner, el.hg_power and (stiffness form) next.hg.
// dt_prev: the step from t^(n-1) to t^n (integrates the stiffness form) [s].
void compute_element_forces(const Params& prm, const Nodes& nodes, Elements& el, const ElementState& cur,
                            ElementState& next, double dt_prev);

// nodes.f[i] = sum of the corner forces of the elements around node i, in the
// fixed order of the node-to-element map (a gather: no race, same sums on any
// thread count).
void assemble_nodal_forces(Nodes& nodes, const Elements& el);

// v = v_prev + dt_avg f / m (nodes.v_prev holds v^(n-1/2)).
void update_velocities(Nodes& nodes, double dt_avg);

// Removes the constrained velocity components (symmetry, wall) or sets the
// prescribed velocity. Returns the work of the reaction forces over the
// step, sum m (v - v_free) . (v + v_prev)/2 [J], summed exactly.
double apply_boundary_conditions(Nodes& nodes, const NodeConstraints& bc);
// The same, adding the work of the nodes whose flag in `counted` is set (all
// when null) to `work`: a distributed run counts each node on its owner
// (domain.h) and merges the ranks' accumulators.
void apply_boundary_conditions(Nodes& nodes, const NodeConstraints& bc, frag::ExactSum& work,
                               const std::uint8_t* counted);

// Axisymmetric models, after update_positions: the axis r = 0 as a boundary
// of every node, not only of the mesh's axis set (the r < 0 half-plane is
// the mirror image of the material). A node whose step ends at r < 0 is put
// on the axis, x_r = 0 with v_r = -x_prev/dt (the velocity that takes it
// there), and a node that starts the step on the axis stays on it (v_r = 0,
// as the axis set: material on the axis leaves it only by opening a hole
// there). Without it a free node (one whose axis-side elements became
// particles, or a free surface turning round the charge's end) crosses the
// axis, and the ring volume 2 pi int r dA of its elements, with parts at
// r < 0, collapses while their area does not: the pressure and q of that
// volume put energy into the element that no force supplied. Stateless
// (the position says which nodes are on the axis). Returns the work of the
// constraint over the step as apply_boundary_conditions does,
// sum m (v - v_free) . (v + v_prev)/2 [J] (the kinetic energy of the
// arriving nodes, booked as boundary work), summed exactly.
double apply_axis_contact(Nodes& nodes, double dt);
// The same, adding the work of the nodes whose flag in `counted` is set (all
// when null) to `work` (a distributed run: each node on its owner).
void apply_axis_contact(Nodes& nodes, double dt, frag::ExactSum& work, const std::uint8_t* counted);

// Rigid walls, after apply_boundary_conditions and before update_positions:
// unilateral contact with Coulomb friction, on every node (not only the
// wall's node set at set-up: a node that leaves can come back, and a side
// that folds onto the wall meets it). With g = (x_prev + dt v - p) . n the
// gap the step would end at (n out of the body), a node with g > 0 has its
// normal velocity reduced by dv_n = g / dt, so that it ends on the plane:
// the wall holds a node only while it pushes it, and a node whose velocity
// points away from the wall (the force pulls it off) leaves it. Friction
// then takes min(|v_t|, mu dv_n) off the tangential velocity v_t (|v_t| <=
// mu dv_n: the node sticks), the impulse the normal one allows. dt = 0 (set-up):
// the wall's nodes moving into it (v . n > 0) lose v . n (a body that starts
// on a wall), with the same friction. Returns the work of the normal and of
// the friction reactions over the step, each sum m dv . (v + v_prev)/2 [J]
// (axisymmetric: ring masses, as apply_boundary_conditions), summed exactly.
struct WallWork {
  double normal = 0, friction = 0;
};
WallWork apply_wall_contact(Nodes& nodes, const std::vector<RigidWall>& walls, double dt);
// The same, adding the works of the nodes whose flag in `counted` is set
// (all when null) to `normal` and `friction` (a distributed run: each node on its owner).
void apply_wall_contact(Nodes& nodes, const std::vector<RigidWall>& walls, double dt, frag::ExactSum& normal,
                        frag::ExactSum& friction, const std::uint8_t* counted);

// x = x_prev + dt v.
void update_positions(Nodes& nodes, double dt);

// From x^(n+1) and v^(n+1/2): D and W at the mid-step geometry (uniform
// strain), V^(n+1), the characteristic length; checks that every corner
// Jacobian is positive and every value finite. Writes next.vol, next.d,
// next.len, el.w, and b(x^(n+1)) into el.fcorner for the next cycle's forces.
FailureInfo update_kinematics(const Nodes& nodes, Elements& el, ElementState& next, double dt);

// Material update of every element, batched by material: artificial
// viscosity, programmed burn, deviatoric stress (Jaumann, radial return,
// heating), equation of state with the energy equation solved implicitly in
// the pressure. Writes next.{s,p,q,e,c,hist}, el.release, el.qwork.
// t_new: time at the end of the step [s].
FailureInfo update_materials(const Params& prm, const std::vector<MaterialModel>& models,
                             const MaterialGroups& groups, Elements& el, const ElementState& cur,
                             ElementState& next, double t_new, double dt);

// Stable step of every element from the length and the
// longitudinal sound speed with the viscosity correction,
//   dt_e = l / (Q + sqrt(Q^2 + c^2)),  Q = c_l c + c_q^2 l |tr D| (compression),
// and the smallest, with its element (ties: lowest index). For explosive
// elements that are lit (or will be within `horizon` of t) and not fully
// burnt, also the burn limit dt_b = burn_step 1.5 l / (D dt_factor), so that
// F1 grows by at most burn_step per cycle (with the safety factor applied
// by the caller): the energy balance of programmed burn is a time-step
// error that this keeps small (about 1% at dF = 0.4 per cycle, 0.2% at 0.2).
struct StableDt {
  double dt = 0;            // smallest dt_e (no safety factor) [s]
  std::int64_t element = -1;  // element that sets it [index]
};
StableDt compute_stable_dt(const Params& prm, const std::vector<MaterialModel>& models, const Elements& el,
                           const ElementState& st, double t, double horizon);

// Sums over elements and nodes for the energy balance: kinetic (nodes.v),
// internal (st.e), and this cycle's hourglass work (el.hg_power * dt_avg),
// viscous work and release, each summed exactly (frag/exact_sum.h; the
// hourglass power summed, then times dt_avg).
struct CycleSums {
  double kinetic = 0, internal = 0, hourglass = 0, viscous = 0, released = 0;  // [J]
};
CycleSums sum_energies(const Nodes& nodes, const Elements& el, const ElementState& st, double dt_avg);
// The exact accumulators of these sums (the hourglass term as the summed
// power, not yet times dt_avg), over the nodes and elements whose flag is
// set (all when null): a distributed run counts each on its owner and merges
// the ranks' accumulators (domain.h) before rounding them with cycle_sums.
struct CycleAccumulators {
  frag::ExactSum internal, hourglass, viscous, released, kinetic;
};
CycleAccumulators energy_accumulators(const Nodes& nodes, const Elements& el, const ElementState& st,
                                      const std::uint8_t* nodes_counted = nullptr,
                                      const std::uint8_t* elements_counted = nullptr);
CycleSums cycle_sums(const CycleAccumulators& acc, double dt_avg);

}  // namespace frag::solver
