#pragma once
// The solver's data: parameters, nodes, elements and the per-point material
// history, as structures of arrays (one line per field: meaning and unit).
//
// Time centring (leapfrog): at the start of cycle n the nodes hold x^n and
// v^(n-1/2); the element state holds stress, pressure, energy and history at
// t^n. A cycle writes the next state into a second ElementState (`next`) and
// swaps on success, so a cycle that fails (tangled element, non-finite value)
// is repeated from untouched data with a smaller step.
//
// Ids: every node and element keeps its global id (mesh.h5 /nodes/id,
// /elements/id) for the MPI domain decomposition to come; local indices are
// int32 inside the kernels.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "frag/materials.h"
#include "frag/vocabulary.h"
#include "solver/point_history.h"
#include "solver/burn.h"
#include "solver/damage.h"
#include "solver/eos.h"
#include "solver/strength.h"
#include "solver/weibull.h"

namespace frag::solver {

enum class HourglassForm { viscous, stiffness };

// The element formulation, from the mesh's element type and domain (one
// switch in the few kernels that differ: gradients, corner forces and
// hourglass, kinematics and the Jacobian check, the characteristic length).
//   hex8:              8-node hexahedra, 3D.
//   quad_plane_strain: 4-node quadrilaterals in (x, y), per metre of length
//                      (volume = area x 1 m, D_zz = 0).
//   quad_axisymmetric: 4-node quadrilaterals in (r, z) stored as (x, y); the
//                      area-weighted HEMP forces with the hoop terms, D_thth =
//                      v_r / r (element means) in the third component;
//                      element masses, volumes and energies are those of the
//                      full ring (2 pi r A).
// In 2D the nodes keep 3 components, the third (z, resp. theta) held at 0.
enum class ElementKind : std::uint8_t { hex8, quad_plane_strain, quad_axisymmetric };

// How the particles that converted elements become move ([fracture] particle_motion).
enum class ParticleMotion {
  sph,        // solver_sph's step: pair forces, ghosts at the planes (particle_phase.h)
  ballistic,  // x += v dt, mirrored at the planes; only the contact acts
};

// How damaged material comes apart ([fracture] mode).
enum class FractureMode {
  conversion,  // a failed element becomes an SPH particle (conversion_phase.h)
  faces,       // cracks open along element faces, with a cohesive law (crack_phase.h; hexahedra and quads, plane strain or axisymmetric)
};

// Cracks along faces ([fracture] mode = "faces"; crack_phase.h, solver/fracture/README.md).
struct CrackParams {
  double fracture_energy = 0;       // G_c [J/m^2]; 0: K_f^2 (1 - nu^2) / E from `toughness`
  double toughness = 100e6;         // K_f, the [subgrid] fracture_toughness [Pa m^1/2]
  double shear_weight = 1;          // beta of the effective opening [-]
  double min_normal_traction = 0;   // least normal traction for a face to break [Pa]
  bool one_face_per_element = true; // each element opens at most one face per cycle
  bool most_normal_only = true;     // only an element's face of largest normal traction may break
  bool require_plastic_flow = true; // a face opens only while both its elements flow plastically
  bool damage_per_crack = false;    // an element's damage opens one face; the next needs new damage
  bool damage_per_direction = false;  // with damage_per_crack: only the next face parallel to a broken one does
  double penalty_factor = 0.5;      // closing penalty k = factor m* / dt^2 per node pair [-] (stable below 4)
  bool face_weibull = true;         // per-face Weibull flaw factors (else 1)
  double flaw_correlation_length = 2e-3;  // > 0: the factors from a random field of this length [m]; 0: i.i.d. per face
  double nucleation_spacing = 2e-3; // > 0: a new crack is the weakest face within this distance, none beside an unopened crack [m]
  bool compressive_growth = false;  // a face that extends a crack breaks without tension (no cohesive zone)
  frag::fracture::FaceWeibullParams face_weibull_params;
};

// Fracture and element-to-particle conversion (scene [fracture]; docs/physics.md,
// "Damage, variability, conversion"). A criterion with value 0 is off.
// Three switches, each on its own (issue #15): `enabled` is damage (JC damage,
// its Weibull factors, conversion or cracks where D reaches 1, the failure
// pressure); `convert_distorted` and `convert_products` let the distortion
// criteria (volume ratio, aspect ratio, skew, time step; each 0 = off) convert
// elements of the solid parts and of the explosive, whether damage is on or not.
struct FractureParams {
  bool enabled = false;             // damage: accumulate JC damage and convert (or crack) where it fails
  FractureMode mode = FractureMode::conversion;  // conversion of failed elements or cracks along faces
  CrackParams crack;                // faces mode
  bool convert_on_damage = true;    // convert when D >= 1
  double max_volume_ratio = 0;      // convert when V/V0 > this [-]
  double min_volume_ratio = 0;      // convert when V/V0 < this [-]
  double max_aspect_ratio = 0;      // convert when longest / shortest edge > this [-]
  double min_scaled_jacobian = 0;   // convert when the smallest scaled corner Jacobian < this [-]
  double min_time_step = 0;         // convert when the element's stable step (no safety factor) < this [s]
  double failure_pressure = 0;      // convert when p < -failure_pressure (tension) [Pa]
  double particle_h_factor = 1.3;   // particle smoothing length h = factor * V^(1/3) [-]
  // Particle motion and particle-mesh contact (solver/particle_phase.h).
  // Ballistic by default: on the default scene its energy error is 0.091% at
  // 60 us (SPH: 0.22%, within the 2% of issue #4; solver/README.md).
  ParticleMotion particle_motion = ParticleMotion::ballistic;
  bool particle_contact = true;     // particles against the boundary faces of the active elements
  bool convert_distorted = true;    // the distortion criteria convert the solid parts' elements
  bool convert_products = true;     // the distortion criteria convert the explosive's (products') elements
  // [fracture] distorted_solids = "erode": a solid part's element that meets a
  // distortion criterion leaves the mesh without becoming a particle; its mass
  // stays on the mesh, handed to the elements still there (Elements::carried;
  // conversion_phase.h). Else ("particles") it converts like any other.
  bool erode_distorted_solids = false;
  // Whether an element of this kind of material that meets criterion c erodes.
  bool erodes(bool explosive, frag::Criterion c) const {
    return erode_distorted_solids && !explosive &&
           (c == frag::Criterion::volume_ratio || c == frag::Criterion::aspect_ratio || c == frag::Criterion::skew ||
            c == frag::Criterion::time_step);
  }
  // Any distortion criterion set (each 0 = off).
  bool distortion_criteria() const {
    return max_volume_ratio > 0 || min_volume_ratio > 0 || max_aspect_ratio > 0 || min_scaled_jacobian > 0 ||
           min_time_step > 0;
  }
  // Whether the distortion criteria convert an element of this kind of material.
  bool converts_distorted(bool explosive) const { return explosive ? convert_products : convert_distorted; }
  // Whether any element can become a particle: by damage, or by distortion.
  bool converts() const { return enabled || ((convert_distorted || convert_products) && distortion_criteria()); }
  // A tangled element (non-positive Jacobian) of a material the distortion
  // criteria convert is caught when min_scaled_jacobian or min_volume_ratio is on.
  bool catches_tangled(bool explosive) const {
    return converts_distorted(explosive) && (min_scaled_jacobian > 0 || min_volume_ratio > 0);
  }
  bool catches_tangled() const { return catches_tangled(false) || catches_tangled(true); }
};

// Numerical parameters (scene [solver] section), all SI.
struct Params {
  double end_time = 100e-6;         // time at which the run stops [s]
  double dt_factor = 0.67;          // safety factor on the stable time step [-]
  double dt_initial = 0;            // first step cap [s] (0 = stable step only)
  double dt_floor = 0;              // a stable step below this is a numerical failure [s] (0 = none)
  double dt_growth = 1.2;           // largest ratio of one step to the previous [-]
  double burn_step = 0.2;           // largest growth of a burning element's F1 in one step [-] (0 = no limit)
  HourglassForm hourglass_form = HourglassForm::viscous;
  double hourglass = 0.05;          // hourglass coefficient [-]
  double q_linear = 0.06;           // linear artificial viscosity coefficient c_l [-]
  double q_quadratic = 1.5;         // quadratic artificial viscosity coefficient c_q [-]
  double max_energy_error = 0;      // an energy error above this is a numerical failure [-] (0 = none; scene default 0.25)
  int max_retries = 4;              // halvings of the step before a failing cycle stops the run
  bool strength = true;             // deviatoric strength on (false: hydrodynamic only)
  bool heating = true;              // plastic work heats the metal (JC thermal terms)
  bool rate_floor = true;           // JC rate term uses max(rate*, 1)
  frag::mat::RateArgument rate_argument = frag::mat::RateArgument::plastic;  // JC rate term: plastic or total strain rate
  std::array<double, 3> initiation_point{0, 0, 0};  // detonation point [m]
  double initiation_time = 0;       // time of initiation [s]
  frag::mat::BurnForm burn_form = frag::mat::BurnForm::lighting_time;  // [explosive] burn (burn.h)
  double burn_compression_threshold = 0.01;  // [explosive] compression_threshold eta_0 [-]
  FractureParams fracture;          // damage and conversion
};

// Per-material data the kernels use (converted once from frag::Material).
struct MaterialModel {
  frag::Material mat;               // the library entry, with the scene's overrides
  frag::mat::StrengthParams strength;  // strength parameters (solver_materials: strength.h)
  frag::mat::EosParams eos;         // equation of state (eos.h)
  frag::mat::BurnParams burn;       // programmed burn (burn.h; explosives only)
  frag::mat::DamageParams damage;   // Johnson-Cook damage (damage.h; enabled when damage = johnson_cook)
  bool has_strength = false;        // deviatoric stress computed (G > 0 and strength on)
  bool explosive = false;           // JWL products with programmed burn
  double unreleased_e = 0;          // E0 / rho0, chemical energy per unit mass before burn [J/kg]
};

// Nodes: structure of arrays, 3 entries per node for vectors (x, y, z).
struct Nodes {
  std::vector<std::int64_t> id;     // global node id [index]
  std::vector<double> x;            // position x^n, 3 per node [m]
  std::vector<double> v;            // velocity v^(n-1/2), 3 per node [m/s]
  std::vector<double> f;            // assembled force at t^n, 3 per node [N]
  std::vector<double> mass;         // lumped mass (1/npe of each element's mass; axisymmetric: of the ring) [kg]
  // Axisymmetric only (else empty): the nodal "area" mass of the
  // area-weighted accelerations, sum of rho A / 4 over the elements around
  // the node, gathered every cycle with the forces [kg/m].
  std::vector<double> amass;
  std::vector<double> x_prev;       // position before the cycle (restored if it fails), 3 per node [m]
  std::vector<double> v_prev;       // velocity before the cycle, 3 per node [m/s]
  // Node-to-element map (CSR) for the deterministic gather of corner forces:
  // the corners touching node i are elem_corner[elem_offset[i] .. elem_offset[i+1]),
  // each stored as npe * element + corner, in increasing order.
  std::vector<std::int32_t> elem_offset;  // size n + 1 [index]
  std::vector<std::int32_t> elem_corner;  // npe * element + corner [index]
  std::size_t size() const { return mass.size(); }
};

// Element state at one time level (two copies: current and next).
struct ElementState {
  std::vector<double> vol;          // current volume [m^3]
  std::vector<double> s;            // deviatoric Cauchy stress, 6 per element (xx yy zz xy yz zx) [Pa]
  std::vector<double> p;            // pressure, compression positive [Pa]
  std::vector<double> q;            // artificial bulk viscosity (a pressure) [Pa]
  std::vector<double> e;            // specific internal energy (released chemical energy included) [J/kg]
  std::vector<double> c;            // longitudinal sound speed sqrt((K + 4G/3)/rho) [m/s]
  std::vector<double> len;          // characteristic length: volume over largest face area (hex8), area over longest edge (quad4) [m]
  std::vector<double> d;            // rate of deformation D at the mid-step, 6 per element [1/s]
  std::vector<double> hg;           // hourglass generalised forces, 12 per element (quad4: the first 2), stiffness form only (else empty) [N]
  frag::mat::PointHistory hist;     // per-point material history (solver_materials: point_history.h)
  void resize(std::size_t n, bool stiffness_hourglass);
};

// Constant element data, and the scratch arrays of a cycle (allocated once).
struct Elements {
  ElementKind kind = ElementKind::hex8;  // formulation (all elements alike)
  int npe = 8;                      // nodes per element: 8 (hex8) or 4 (quad4)
  // The skew criterion's screen in the hexahedral kinematics (hex8.h,
  // corners_pass_skew_screen): thr^2 (1 + 1e-12), thr = min_scaled_jacobian
  // where the solid or explosive elements convert on it (0: off).
  double skew_thr2 = 0;
  std::vector<std::int64_t> id;     // global element id [index]
  std::vector<std::int32_t> conn;   // node indices, npe per element, VTK order [index]
  std::vector<std::int32_t> part;   // part index [index]
  std::vector<std::int32_t> material;  // material index (into Model::materials) [index]
  std::vector<double> mass;         // mass (constant: Lagrangian; axisymmetric: the ring; plane strain: per metre) [kg]
  std::vector<double> vol0;         // initial volume (axisymmetric: of the ring; plane strain: area x 1 m) [m^3]
  std::vector<std::uint8_t> status;     // frag::ElementStatus: 0 active, 1 converted to a particle [flag]
  std::vector<std::uint8_t> criterion;  // frag::Criterion that converted it (0 none) [flag]
  // Mass that eroded elements left at each corner of this one, npe per element
  // (distorted_solids = "erode" only, else empty): the corner's lumped share is
  // mass/npe + carried, and a node's mass is the sum of its active elements'
  // corner shares [kg].
  std::vector<double> carried;
  // Scratch, rewritten every cycle
  // Corner forces of each element, 3 npe per element (npe corners x 3) [N], from
  // compute_element_forces to assemble_nodal_forces; hex8: from update_kinematics to
  // the next compute_element_forces the same memory holds the uniform-strain
  // gradients b(x^(n+1)) as bx[8] by[8] bz[8] [m^2] (computed once per cycle;
  // quad4 recomputes its gradients in the force kernel). Axisymmetric: area
  // forces per radian over r [N/m].
  std::vector<double> fcorner;
  std::vector<double> amass;        // axisymmetric only (else empty): rho A / 4 of the element at x^n [kg/m]
  std::vector<double> w;            // spin W at the mid-step, 3 per element (W_xy W_yz W_zx) [1/s]
  std::vector<double> hg_power;     // hourglass power of each element [W]
  std::vector<double> release;      // chemical energy released in this cycle [J]
  std::vector<double> qwork;        // work of the artificial viscosity in this cycle [J]
  // Per element, from update_kinematics at x^(n+1) (hexahedra, skew_thr2 > 0;
  // else empty): 0 where every corner passed the skew screen (the smallest
  // scaled Jacobian is at least the threshold), 1 where the criterion must
  // compute it [flag].
  std::vector<std::uint8_t> skew_unscreened;
  std::size_t size() const { return mass.size(); }
};

// Kinds of boundary condition on a node set (docs/formats.md node sets).
enum class BcKind { symmetry, rigid_wall, velocity };

// symmetry: a bilateral plane (the normal velocity of its nodes is always 0);
// rigid_wall: unilateral contact with Coulomb friction, acting on every node
// (RigidWall, apply_wall_contact); velocity: prescribed.
struct BoundaryCondition {
  std::string name;                 // node set name (messages)
  BcKind kind = BcKind::symmetry;
  std::vector<std::int32_t> nodes;  // node indices
  std::array<double, 3> normal{0, 0, 1};    // plane normal (symmetry, rigid wall) [-]
  std::array<double, 3> velocity{0, 0, 0};  // prescribed velocity (velocity kind) [m/s]
  double friction = 0;              // rigid wall: Coulomb coefficient mu [-]
};

// A rigid wall as the solver uses it: the plane through `point` with the unit
// normal pointing out of the body (into the wall), and the friction coefficient.
struct RigidWall {
  std::array<double, 3> point{0, 0, 0};   // a point of the plane [m]
  std::array<double, 3> normal{0, 0, 1};  // unit normal, out of the body [-]
  double friction = 0;                    // Coulomb coefficient mu [-]
  std::vector<std::int32_t> nodes;        // the nodes on the plane at set-up (t = 0 contact) [index]
};

// Boundary conditions resolved per node: for each constrained node, either a
// prescribed velocity or up to three orthonormal directions of zero velocity.
struct NodeConstraints {
  std::vector<std::int32_t> node;   // constrained node index, increasing [index]
  std::vector<std::uint8_t> nplanes;  // number of orthonormal constrained directions (0..3) [count]
  std::vector<double> dir;          // constrained directions, 9 per constrained node [-]
  std::vector<std::uint8_t> prescribed;  // 1: velocity fully prescribed [flag]
  std::vector<double> vpres;        // prescribed velocity, 3 per constrained node [m/s]
};

// Energy terms, each summed on its own (docs/physics.md, "Energy balance").
struct Energy {
  double kinetic = 0;               // sum 1/2 m v^2 at the mid-step [J]
  double internal = 0;              // sum m e (released energy included) [J]
  double hourglass = 0;             // accumulated work against hourglass forces [J]
  double viscous_work = 0;          // accumulated work of the artificial viscosity (part of internal) [J]
  double released = 0;              // accumulated chemical energy released by burn (part of internal) [J]
  double boundary_work = 0;         // accumulated work of boundary reaction forces (walls: the normal part) [J]
  double friction_work = 0;         // accumulated work of the rigid walls' friction forces (<= 0) [J]
  double particle_kinetic = 0;      // kinetic energy carried by particles (fracture issue) [J]
  double particle_internal = 0;     // internal energy carried by particles (fracture issue) [J]
  double contact = 0;               // energy in the particle-mesh contact springs, 1/2 k g^2 at t^n [J]
  double cohesive = 0;              // faces mode: work done on the crack faces, stored + dissipated + penalty at t^n [J]
  double cohesive_dissipated = 0;   // faces mode: the dissipated part, sum A G_c min(d_max/delta_c, 1) [J]
  double eroded = 0;                // accumulated: eroded elements' internal energy and their merges' kinetic loss (distorted_solids = "erode") [J]
  double initial_total = 0;         // E(0) = KE + IE + HG at the start [J]
  double scale = 0;                 // running maximum over the run of max(E_rel, KE) [J]
  double error = 0;                 // |E - E(0) - W_b - E_rel| / max(scale, floor) [-] (floor: Simulation)
  double total() const {
    return kinetic + internal + hourglass + particle_kinetic + particle_internal + contact + cohesive + eroded;
  }
  double external_work() const { return boundary_work + friction_work; }  // all work done on the body [J]
};

}  // namespace frag::solver
