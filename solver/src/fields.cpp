// The field tables of the solver's structures of arrays, and the checkpoint
// I/O that iterates them (see solver/fields.h).
#include "solver/fields.h"

#include <array>
#include <cstddef>
#include <cstring>
#include <algorithm>
#include <type_traits>

#include "frag/error.h"

namespace frag::solver {

const char* to_string(Level l) {
  switch (l) {
    case Level::current: return "current";
    case Level::half_step: return "half_step";
    case Level::derived: return "derived";
    case Level::constant: return "constant";
    case Level::scratch: return "scratch";
  }
  return "?";
}

const char* storage_name(const FieldRef& r) {
  static const char* names[] = {"f64", "i32", "i64", "u8", "f64"};
  return names[r.index()];
}

namespace {

using frag::sph::Particles;
using frag::sph::axi::AxiWork;
constexpr Level CUR = Level::current, HALF = Level::half_step, DER = Level::derived, CONST = Level::constant,
                SCR = Level::scratch;
constexpr unsigned HALO = kHalo, MIG = kMigrates, PAIR = kPair;

// F(S, "name", member, components, unit, level, flags): a field of S.
#define F(S, name, member, ...) \
  Field<S> { name, [](S& s) -> FieldRef { return &s.member; }, __VA_ARGS__ }
// The same, written to the run file's snapshots as elements/<snap>.
#define FS(S, name, member, comps, unit, level, flags, snap)                                             \
  Field<S> {                                                                                              \
    name, [](S& s) -> FieldRef { return &s.member; }, comps, unit, level, flags, #snap,                   \
        [](frag::Snapshot& o) -> SnapshotRef { return &o.snap; }                                          \
  }

// Components < 0: -k times the element's nodes (npe).
constexpr int kPerNode = -1, k3PerNode = -3;

constexpr std::array kNodeFields{
    F(Nodes, "id", id, 1, "index", CUR, HALO),          // faces mode: the copies of split nodes appended
    F(Nodes, "x", x, 3, "m", CUR, HALO),                // x^n (ghost positions)
    F(Nodes, "v", v, 3, "m/s", HALF, HALO),             // v^(n-1/2) (ghost velocities)
    F(Nodes, "f", f, 3, "N", SCR, HALO),                // force sums on shared nodes
    F(Nodes, "mass", mass, 1, "kg", CUR, HALO),         // conversions take their shares off
    F(Nodes, "amass", amass, 1, "kg/m", SCR, HALO),     // axisymmetric area masses, gathered with the forces
    F(Nodes, "x_prev", x_prev, 3, "m", SCR, 0),
    F(Nodes, "v_prev", v_prev, 3, "m/s", SCR, 0),
    F(Nodes, "elem_offset", elem_offset, 1, "index", DER, 0),  // from the connectivity (build_node_element_map)
    F(Nodes, "elem_corner", elem_corner, 1, "index", DER, 0),
};
static_assert(sizeof(Nodes) == kNodeFields.size() * sizeof(std::vector<double>),
              "a member of Nodes is missing from its field table (fields.cpp)");

constexpr std::array kElementFields{
    F(Elements, "id", id, 1, "index", CONST, HALO),
    F(Elements, "conn", conn, kPerNode, "index", CUR, HALO),  // faces mode: rewritten as cracks split nodes
    F(Elements, "part", part, 1, "index", CONST, HALO),
    F(Elements, "material", material, 1, "index", CONST, HALO),
    F(Elements, "mass", mass, 1, "kg", CONST, HALO),
    F(Elements, "vol0", vol0, 1, "m^3", CONST, HALO),
    FS(Elements, "status", status, 1, "flag", CUR, HALO, status),  // the contact's faces look across
    FS(Elements, "criterion", criterion, 1, "flag", CUR, HALO, criterion),
    F(Elements, "carried", carried, kPerNode, "kg", CUR, HALO),  // distorted_solids = "erode" only (else empty)
    F(Elements, "fcorner", fcorner, k3PerNode, "N", DER, 0),  // hex8: gradients b(x^n), from x
    F(Elements, "amass", amass, 1, "kg/m", SCR, 0),
    F(Elements, "w", w, 3, "1/s", SCR, 0),
    F(Elements, "hg_power", hg_power, 1, "W", SCR, 0),
    F(Elements, "release", release, 1, "J", SCR, 0),
    F(Elements, "qwork", qwork, 1, "J", SCR, 0),
    F(Elements, "skew_unscreened", skew_unscreened, 1, "flag", SCR, 0),  // from the kinematics, every cycle
};
// kind and npe come first (the formulation, from the mesh).
static_assert(sizeof(Elements) == offsetof(Elements, id) + kElementFields.size() * sizeof(std::vector<double>),
              "a member of Elements is missing from its field table (fields.cpp)");

constexpr std::array kElementStateFields{
    F(ElementState, "vol", vol, 1, "m^3", CUR, 0),
    F(ElementState, "s", s, 6, "Pa", CUR, 0),
    FS(ElementState, "p", p, 1, "Pa", CUR, 0, pressure),
    F(ElementState, "q", q, 1, "Pa", CUR, 0),
    FS(ElementState, "e", e, 1, "J/kg", CUR, 0, internal_energy),
    F(ElementState, "c", c, 1, "m/s", CUR, 0),
    F(ElementState, "len", len, 1, "m", CUR, 0),
    FS(ElementState, "d", d, 6, "1/s", HALF, 0, strain_rate),
    F(ElementState, "hg", hg, 12, "N", CUR, 0),  // stiffness hourglass only (else empty)
    FS(ElementState, "eps_p", hist.eps_p, 1, "1", CUR, 0, eps_p),
    FS(ElementState, "eps_p_rate", hist.eps_p_rate, 1, "1/s", CUR, 0, eps_p_rate),
    FS(ElementState, "temperature", hist.temperature, 1, "K", CUR, 0, temperature),
    FS(ElementState, "damage", hist.damage, 1, "1", CUR, 0, damage),
    FS(ElementState, "fracture_factor", hist.fracture_factor, 1, "1", CUR, 0, fracture_factor),
    FS(ElementState, "burn_fraction", hist.burn_fraction, 1, "1", CUR, 0, burn_fraction),
    F(ElementState, "lighting_time", hist.lighting_time, 1, "s", CUR, 0),
};
static_assert(sizeof(frag::mat::PointHistory) == 7 * sizeof(std::vector<double>),
              "a member of PointHistory is missing from the element state and particle tables (fields.cpp)");
static_assert(sizeof(ElementState) == kElementStateFields.size() * sizeof(std::vector<double>),
              "a member of ElementState is missing from its field table (fields.cpp)");

constexpr std::array kParticleFields{
    F(Particles, "position", position, 3, "m", CUR, HALO | MIG | PAIR),
    F(Particles, "velocity", velocity, 3, "m/s", HALF, HALO | MIG | PAIR),
    F(Particles, "mass", mass, 1, "kg", CUR, HALO | MIG | PAIR),
    F(Particles, "density", density, 1, "kg/m^3", CUR, HALO | MIG | PAIR),
    F(Particles, "pressure", pressure, 1, "Pa", CUR, HALO | MIG | PAIR),
    F(Particles, "sound_speed", sound_speed, 1, "m/s", CUR, HALO | MIG | PAIR),
    F(Particles, "h", h, 1, "m", CUR, HALO | MIG | PAIR),
    F(Particles, "stress_dev", stress_dev, 6, "Pa", CUR, HALO | MIG | PAIR),
    F(Particles, "material", material, 1, "index", CUR, HALO | MIG | PAIR),
    F(Particles, "volume", volume, 1, "m^3", CUR, MIG),
    F(Particles, "internal_energy", internal_energy, 1, "J/kg", CUR, MIG),
    F(Particles, "sound_speed2", sound_speed2, 1, "m^2/s^2", CUR, MIG),
    F(Particles, "eps_p", history.eps_p, 1, "1", CUR, MIG),
    F(Particles, "eps_p_rate", history.eps_p_rate, 1, "1/s", CUR, MIG),
    F(Particles, "temperature", history.temperature, 1, "K", CUR, MIG),
    F(Particles, "damage", history.damage, 1, "1", CUR, MIG),
    F(Particles, "fracture_factor", history.fracture_factor, 1, "1", CUR, MIG),
    F(Particles, "burn_fraction", history.burn_fraction, 1, "1", CUR, MIG),
    F(Particles, "lighting_time", history.lighting_time, 1, "s", CUR, MIG),
    F(Particles, "prescribed", prescribed, 1, "flag", CUR, MIG),
    F(Particles, "conversion_time", conversion_time, 1, "s", CUR, MIG),
    F(Particles, "conversion_strain_rate", conversion_strain_rate, 6, "1/s", CUR, MIG),
    F(Particles, "source_element", source_element, 1, "index", CUR, MIG),
    F(Particles, "criterion", criterion, 1, "flag", CUR, MIG),
    F(Particles, "relative_kinetic_energy", relative_kinetic_energy, 1, "J", CUR, MIG),
    F(Particles, "ghost_parent", ghost_parent, 1, "index", SCR, 0),  // ghosts: rebuilt every step
    F(Particles, "ghost_plane", ghost_plane, 1, "index", SCR, 0),
    F(Particles, "ghost_source", ghost_source, 1, "index", SCR, 0),
};
// n and n_ghost come first (the counts: the checkpoint's num_particles).
static_assert(sizeof(Particles) == offsetof(Particles, position) + kParticleFields.size() * sizeof(std::vector<double>),
              "a member of frag::sph::Particles is missing from its field table (fields.cpp)");

constexpr std::array kContactSpringFields{
    F(ContactSprings, "radius", radius, 1, "m", CUR, MIG),
    F(ContactSprings, "gap_offset", gap_offset, 1, "m", CUR, MIG),
    F(ContactSprings, "last_gap", last_gap, 1, "m", CUR, MIG),
    F(ContactSprings, "stiffness", stiffness, 1, "N/m", CUR, MIG),
    F(ContactSprings, "side", side, 1, "1", CUR, MIG),
};
static_assert(sizeof(ContactSprings) == kContactSpringFields.size() * sizeof(std::vector<double>),
              "a member of ContactSprings is missing from its field table (fields.cpp)");

// The SPH step's arrays (sph.h Work, sph_axi.h AxiWork); its scalars are
// Simulation::scalar_fields, the neighbour list is scratch.
constexpr std::array kSphWorkFields{
    F(AxiWork, "accel", accel, 3, "m/s^2", CUR, MIG),   // a^n, the next kick's
    F(AxiWork, "de_visc", de_visc, 1, "W/kg", CUR, MIG),  // viscous heating of the last step, the next update's
    F(AxiWork, "vel_grad", vel_grad, 9, "1/s", SCR, 0),
    F(AxiWork, "rho_old", rho_old, 1, "kg/m^3", SCR, 0),
    F(AxiWork, "rho_kin", rho_kin, 1, "kg/m^3", SCR, 0),
    F(AxiWork, "sig_rho2", sig_rho2, 6, "Pa m^6/kg^2", SCR, 0),
    F(AxiWork, "art_stress", art_stress, 6, "Pa m^6/kg^2", SCR, 0),
    F(AxiWork, "mu_max", mu_max, 1, "m/s", SCR, 0),
    F(AxiWork, "eta", eta, 1, "kg/m^2", CUR, MIG),      // axisymmetric: the evolved meridional density
};
static_assert(sizeof(frag::sph::Work) == sizeof(frag::sph::NeighbourList) +
                                             (kSphWorkFields.size() - 1) * sizeof(std::vector<double>) +
                                             3 * sizeof(double),
              "a member of sph::Work is missing from its field table (fields.cpp) or its scalars");
static_assert(sizeof(AxiWork) == sizeof(frag::sph::Work) + sizeof(std::vector<double>) + sizeof(std::size_t),
              "a member of sph::axi::AxiWork is missing from its field table (fields.cpp) or its scalars");

// Resolved boundary conditions (state.h); cracks append the split nodes' copies.
constexpr std::array kConstraintFields{
    F(NodeConstraints, "node", node, 1, "index", CUR, HALO),
    F(NodeConstraints, "nplanes", nplanes, 1, "count", CUR, HALO),
    F(NodeConstraints, "dir", dir, 9, "1", CUR, HALO),
    F(NodeConstraints, "prescribed", prescribed, 1, "flag", CUR, HALO),
    F(NodeConstraints, "vpres", vpres, 3, "m/s", CUR, HALO),
};
static_assert(sizeof(NodeConstraints) == kConstraintFields.size() * sizeof(std::vector<double>),
              "a member of NodeConstraints is missing from its field table (fields.cpp)");

// The node set of a boundary condition (name, kind, normal, velocity, friction: the scene's).
constexpr std::array kBoundaryFields{
    F(BoundaryCondition, "nodes", nodes, 1, "index", CUR, HALO),
};
static_assert(sizeof(BoundaryCondition) == offsetof(BoundaryCondition, nodes) + kBoundaryFields.size() *
                                               sizeof(std::vector<double>) + 2 * sizeof(std::array<double, 3>) +
                                               sizeof(double),  // friction: the scene's, like normal and velocity
              "a member of BoundaryCondition is missing from its field table (fields.cpp)");

// Cracks along faces (crack_phase.h). Per face of the table, then per node
// pair of the broken faces (npf per face, in the order of breaking), then the
// pairs not yet open.
using frag::fracture::CohesiveState;
static_assert(std::is_trivially_copyable_v<CohesiveState> && sizeof(CohesiveState) == 8 * sizeof(double),
              "CohesiveState is checkpointed as 8 doubles (fields.h): a member added needs its column");
constexpr std::array kCrackFields{
    F(CrackPhase, "broken", broken, 1, "flag", CUR, HALO),
    F(CrackPhase, "damage_spent", damage_spent, 1, "1", CUR, HALO),  // per element
    F(CrackPhase, "factor", factor, 1, "1", CONST, HALO),          // crack_setup: per-face flaws from the seed
    F(CrackPhase, "normal", normal, 3, "1", SCR, 0),               // written by the screen before it is read
    F(CrackPhase, "traction", traction, 3, "Pa", CUR, HALO),
    F(CrackPhase, "area0", area0, 1, "m^2", CONST, HALO),
    F(CrackPhase, "element_length", element_length, 1, "m", CONST, HALO),
    F(CrackPhase, "pair_face", pair_face, 1, "index", CUR, HALO),
    F(CrackPhase, "pair_k", pair_k, 1, "index", CUR, HALO),
    F(CrackPhase, "pair_na", pair_na, 1, "index", CUR, HALO),
    F(CrackPhase, "pair_nb", pair_nb, 1, "index", CUR, HALO),
    F(CrackPhase, "pair_open", pair_open, 1, "flag", CUR, HALO),
    F(CrackPhase, "pair_area", pair_area, 1, "m^2", CUR, HALO),
    F(CrackPhase, "pair_t0", pair_t0, 3, "Pa", CUR, HALO),
    F(CrackPhase, "pair_stiffness", pair_stiffness, 1, "N/m", CUR, HALO),
    F(CrackPhase, "pair_state", pair_state, 8, "1", CUR, HALO),  // sigma_c Pa, delta_c m, delta_max m, dissipated J/m^2, t0 Pa (3), k_max Pa/m
    F(CrackPhase, "pair_dissipated", pair_dissipated, 1, "J", CUR, HALO),
    F(CrackPhase, "waiting", waiting, 1, "index", CUR, HALO),
};

constexpr std::array kCrackScalars{
    CrackScalar{"crack_stored", &CrackPhase::stored, "J"},
    CrackScalar{"crack_dissipated", &CrackPhase::dissipated, "J"},
    CrackScalar{"crack_penalty", &CrackPhase::penalty, "J"},
    CrackScalar{"crack_max_penetration", &CrackPhase::max_penetration, "1"},
    CrackScalar{"crack_max_unloading_ratio", &CrackPhase::max_unloading_ratio, "1"},
    CrackScalar{"crack_first_sigma_c", &CrackPhase::first_sigma_c, "Pa"},
    CrackScalar{"crack_faces_broken", &CrackPhase::faces_broken, "count"},
    CrackScalar{"crack_nodes_added", &CrackPhase::nodes_added, "count"},
    CrackScalar{"crack_pairs_open", &CrackPhase::pairs_open, "count"},
};
// The set-up's members come before `broken`; the table's vectors, then the scalars, after it.
static_assert(sizeof(CrackPhase) == offsetof(CrackPhase, broken) + kCrackFields.size() * sizeof(std::vector<double>) +
                                        kCrackScalars.size() * sizeof(double),
              "a member of CrackPhase is missing from crack_fields or crack_scalars (fields.cpp)");

#undef F
#undef FS

constexpr std::array kEnergyTerms{
    EnergyTerm{"kinetic", &Energy::kinetic, "J", "kinetic", false},
    EnergyTerm{"internal", &Energy::internal, "J", "internal", false},
    EnergyTerm{"hourglass", &Energy::hourglass, "J", "hourglass", true},
    EnergyTerm{"viscous_work", &Energy::viscous_work, "J", "viscous_work", true},
    EnergyTerm{"released", &Energy::released, "J", "released", true},
    EnergyTerm{"boundary_work", &Energy::boundary_work, "J", "boundary_work", true},
    EnergyTerm{"friction_work", &Energy::friction_work, "J", "friction_work", true},
    EnergyTerm{"particle_kinetic", &Energy::particle_kinetic, "J", "particle_kinetic", false},
    EnergyTerm{"particle_internal", &Energy::particle_internal, "J", "particle_internal", false},
    EnergyTerm{"contact", &Energy::contact, "J", "contact_energy", false},
    EnergyTerm{"initial_total", &Energy::initial_total, "J", nullptr, false},
    EnergyTerm{"cohesive", &Energy::cohesive, "J", "cohesive_energy", false},
    EnergyTerm{"cohesive_dissipated", &Energy::cohesive_dissipated, "J", "cohesive_dissipated", false},
    EnergyTerm{"eroded", &Energy::eroded, "J", "eroded_energy", true},
    EnergyTerm{"scale", &Energy::scale, "J", nullptr, false},
    EnergyTerm{"error", &Energy::error, "1", "energy_error", false},
};
static_assert(sizeof(Energy) == kEnergyTerms.size() * sizeof(double),
              "a member of Energy is missing from energy_terms (fields.cpp)");

}  // namespace

std::span<const Field<Nodes>> node_fields() { return kNodeFields; }
std::span<const Field<Elements>> element_fields() { return kElementFields; }
std::span<const Field<ElementState>> element_state_fields() { return kElementStateFields; }
std::span<const Field<frag::sph::Particles>> particle_fields() { return kParticleFields; }
std::span<const Field<ContactSprings>> contact_spring_fields() { return kContactSpringFields; }
std::span<const Field<frag::sph::axi::AxiWork>> sph_work_fields() { return kSphWorkFields; }
std::span<const Field<NodeConstraints>> constraint_fields() { return kConstraintFields; }
std::span<const Field<BoundaryCondition>> boundary_fields() { return kBoundaryFields; }
std::span<const Field<CrackPhase>> crack_fields() { return kCrackFields; }
std::span<const CrackScalar> crack_scalars() { return kCrackScalars; }
std::span<const EnergyTerm> energy_terms() { return kEnergyTerms; }

// ---------------------------------------------------------------------------
namespace {

// Values per row of field f of s: its components, or (< 0) -k per element node.
template <class S>
std::size_t columns(const Field<S>& f, const S& s) {
  if (f.components > 0) return static_cast<std::size_t>(f.components);
  if constexpr (requires { s.npe; }) {
    return static_cast<std::size_t>(-f.components * s.npe);
  } else {
    throw Error(ExitCode::internal, std::string("checkpoint: field '") + f.name + "' has per-node components");
  }
}

// The type a vector's values are stored as, and how many per entry (the
// cohesive states: 7 doubles).
template <class T>
struct Stored {
  using type = T;
  static constexpr std::size_t width = 1;
};
template <>
struct Stored<CohesiveState> {
  using type = double;
  static constexpr std::size_t width = sizeof(CohesiveState) / sizeof(double);
};

}  // namespace

template <class S>
void write_fields(const h5::Group& g, std::span<const Field<S>> table, const S& s, long long rows) {
  const h5::WriteOptions raw{false};
  for (const auto& f : table) {
    if (!checkpointed(f.level)) continue;
    const std::size_t cols = columns(f, s);
    std::visit(
        [&](auto* v) {
          using T = typename std::remove_pointer_t<decltype(v)>::value_type;
          using U = typename Stored<T>::type;
          const std::size_t values = v->size() * Stored<T>::width;
          const std::size_t n = rows < 0 ? values / cols : static_cast<std::size_t>(rows);
          if (n * cols > values)
            throw Error(ExitCode::internal, std::string("checkpoint: field '") + f.name + "' has " +
                                                std::to_string(values) + " values, fewer than " +
                                                std::to_string(n) + " rows of " + std::to_string(cols));
          std::vector<U> packed;
          std::span<const U> data;
          if constexpr (std::is_same_v<T, U>) {
            data = std::span<const U>(v->data(), n * cols);
          } else {
            packed.resize(values);
            if (values > 0) std::memcpy(packed.data(), v->data(), values * sizeof(U));
            data = std::span<const U>(packed.data(), n * cols);
          }
          if (cols == 1) g.write<U>(f.name, data, {n}, f.unit, raw);
          else g.write<U>(f.name, data, {n, cols}, f.unit, raw);
        },
        f.ref(const_cast<S&>(s)));
  }
}

template <class S>
void read_fields(const h5::Group& g, std::span<const Field<S>> table, S& s, long long rows) {
  for (const auto& f : table) {
    if (!checkpointed(f.level)) continue;
    const auto cols = static_cast<long long>(columns(f, s));
    std::visit(
        [&](auto* v) {
          using T = typename std::remove_pointer_t<decltype(v)>::value_type;
          using U = typename Stored<T>::type;
          const auto width = static_cast<long long>(Stored<T>::width);
          const long long values = static_cast<long long>(v->size()) * width;
          const long long want = rows >= 0 ? rows : rows == kKeepSize ? values / cols : -1;
          h5::Expect e{cols == 1 ? std::vector<long long>{want} : std::vector<long long>{want, cols}, f.unit};
          auto data = g.read<U>(f.name, e);
          if (rows == kKeepSize && static_cast<long long>(data.size()) != values)
            throw input_error(g.where(f.name) + ": has " + std::to_string(data.size()) + " values, expected " +
                              std::to_string(values));
          if constexpr (std::is_same_v<T, U>) {
            *v = std::move(data);
          } else {
            if (data.size() % Stored<T>::width != 0)
              throw input_error(g.where(f.name) + ": " + std::to_string(data.size()) + " values are not whole entries of " +
                                std::to_string(Stored<T>::width));
            v->resize(data.size() / Stored<T>::width);
            if (!data.empty()) std::memcpy(static_cast<void*>(v->data()), data.data(), data.size() * sizeof(U));
          }
        },
        f.ref(s));
  }
}

// For each checkpointed field of the table, fn(f, cols, a's vector, b's
// vector of the same field), cols the field's values per row (from a).
template <class S, class A, class Fn>
void for_each_field_pair(std::span<const Field<S>> table, A& a, S& b, Fn fn) {
  for (const auto& f : table) {
    if (!checkpointed(f.level)) continue;
    const std::size_t cols = columns(f, a);
    const FieldRef to = f.ref(b);
    std::visit([&](auto* v) { fn(f, cols, *v, *std::get<std::remove_pointer_t<decltype(v)>*>(to)); },
               f.ref(const_cast<S&>(a)));
  }
}

// An empty S with the formulation of s (Elements: kind and npe).
template <class S>
S like(const S& s) {
  S out;
  if constexpr (requires { s.npe; }) {
    out.kind = s.kind;
    out.npe = s.npe;
  }
  return out;
}

template <class S>
S gather_fields(std::span<const Field<S>> table, const S& s, const Domain& d, bool nodes) {
  S out = like(s);
  for_each_field_pair(table, s, out, [&](const Field<S>& f, std::size_t cols, const auto& v, auto& to) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    if (d.max(v.empty() ? 0 : 1) == 0) return;  // empty everywhere (the same call on every rank)
    if constexpr (std::is_same_v<T, CohesiveState>)
      throw Error(ExitCode::internal, std::string("checkpoint: field '") + f.name + "' is not distributed");
    else
      to = d.gather_rows(v, cols, nodes);
  });
  return out;
}

template <class S>
void read_fields_rows(const h5::Group& g, std::span<const Field<S>> table, S& local, std::size_t whole_rows,
                      std::span<const std::int64_t> rows) {
  // The whole tables, sized as one process's set-up sizes them, read as one process reads them.
  S whole = like(local);
  for_each_field_pair(table, local, whole, [&](const Field<S>&, std::size_t cols, const auto& v, auto& to) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    if (!v.empty()) to.resize(whole_rows * cols / Stored<T>::width);
  });
  read_fields(g, table, whole, kKeepSize);
  // This rank's rows of them.
  for_each_field_pair(table, whole, local, [&](const Field<S>& f, std::size_t cols, const auto& v, auto& out) {
    out.clear();
    if (v.empty()) return;
    out.resize(rows.size() * cols);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto r = static_cast<std::size_t>(rows[i]);
      if ((r + 1) * cols > v.size())
        throw Error(ExitCode::internal, std::string("checkpoint: field '") + f.name + "' has no row " +
                                            std::to_string(r));
      std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(r * cols), cols,
                  out.begin() + static_cast<std::ptrdiff_t>(i * cols));
    }
  });
}

// The fields that migrate (kMigrates), each fn(f, cols, vector).
template <class S, class Fn>
void for_each_migrating(std::span<const Field<S>> table, S& s, Fn fn) {
  for (const auto& f : table) {
    if (!(f.flags & kMigrates)) continue;
    const std::size_t cols = columns(f, s);
    std::visit([&](auto* v) { fn(f, cols, *v); }, f.ref(s));
  }
}

template <class S>
std::size_t migrating_row_bytes(std::span<const Field<S>> table) {
  S s;
  std::size_t b = 0;
  for_each_migrating(table, s, [&](const Field<S>&, std::size_t cols, auto& v) {
    b += cols * sizeof(typename std::remove_cvref_t<decltype(v)>::value_type);
  });
  return b;
}

template <class S>
std::vector<unsigned char> pack_migrating_rows(std::span<const Field<S>> table, const S& s, std::size_t first,
                                               std::size_t last) {
  const std::size_t rb = migrating_row_bytes(table);
  std::vector<unsigned char> out(rb * (last - first));
  std::size_t off = 0;  // each field's place in a row
  for_each_migrating(table, const_cast<S&>(s), [&](const Field<S>& f, std::size_t cols, auto& v) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    if (v.size() < last * cols)
      throw Error(ExitCode::internal, std::string("migrating rows: field '") + f.name + "' has too few rows");
    for (std::size_t i = first; i < last; ++i)
      std::memcpy(out.data() + (i - first) * rb + off, v.data() + i * cols, cols * sizeof(T));
    off += cols * sizeof(T);
  });
  return out;
}

template <class S>
void append_migrating_rows(std::span<const Field<S>> table, S& s, const unsigned char* rows, std::size_t count) {
  const std::size_t rb = migrating_row_bytes(table);
  std::size_t off = 0;
  for_each_migrating(table, s, [&](const Field<S>&, std::size_t cols, auto& v) {
    using T = typename std::remove_cvref_t<decltype(v)>::value_type;
    const std::size_t at = v.size();
    v.resize(at + count * cols);
    for (std::size_t i = 0; i < count; ++i) std::memcpy(v.data() + at + i * cols, rows + i * rb + off, cols * sizeof(T));
    off += cols * sizeof(T);
  });
}

template <class S>
void truncate_migrating_rows(std::span<const Field<S>> table, S& s, std::size_t rows) {
  for_each_migrating(table, s, [&](const Field<S>&, std::size_t cols, auto& v) {
    if (v.size() > rows * cols) v.resize(rows * cols);
  });
}

template std::size_t migrating_row_bytes<frag::sph::Particles>(std::span<const Field<frag::sph::Particles>>);
template std::vector<unsigned char> pack_migrating_rows<frag::sph::Particles>(
    std::span<const Field<frag::sph::Particles>>, const frag::sph::Particles&, std::size_t, std::size_t);
template void append_migrating_rows<frag::sph::Particles>(std::span<const Field<frag::sph::Particles>>,
                                                          frag::sph::Particles&, const unsigned char*, std::size_t);
template void truncate_migrating_rows<frag::sph::Particles>(std::span<const Field<frag::sph::Particles>>,
                                                            frag::sph::Particles&, std::size_t);

#define FRAG_FIELD_SCATTER(S)                                                                     \
  template S gather_fields<S>(std::span<const Field<S>>, const S&, const Domain&, bool);         \
  template void read_fields_rows<S>(const h5::Group&, std::span<const Field<S>>, S&, std::size_t,                 \
                                     std::span<const std::int64_t>);
FRAG_FIELD_SCATTER(Nodes)
FRAG_FIELD_SCATTER(Elements)
FRAG_FIELD_SCATTER(ElementState)
#undef FRAG_FIELD_SCATTER

#define FRAG_FIELD_IO(S)                                                                                 \
  template void write_fields<S>(const h5::Group&, std::span<const Field<S>>, const S&, long long); \
  template void read_fields<S>(const h5::Group&, std::span<const Field<S>>, S&, long long);
FRAG_FIELD_IO(Nodes)
FRAG_FIELD_IO(Elements)
FRAG_FIELD_IO(ElementState)
FRAG_FIELD_IO(frag::sph::Particles)
FRAG_FIELD_IO(ContactSprings)
FRAG_FIELD_IO(frag::sph::axi::AxiWork)
FRAG_FIELD_IO(NodeConstraints)
FRAG_FIELD_IO(BoundaryCondition)
FRAG_FIELD_IO(CrackPhase)
#undef FRAG_FIELD_IO

}  // namespace frag::solver
