// The solver's driver: set-up, the cycle, retries, energy balance, checkpoints.
#include "solver/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <limits>
#include <map>
#include <unordered_map>
#include <sstream>
#include <type_traits>
#include <utility>
#include <variant>

#include "frag/error.h"
#include "solver/conversion.h"
#include "solver/conversion_phase.h"
#include "solver/driver.h"
#include "solver/materials.h"

namespace frag::solver {

namespace {

template <class T>
void resize_all(std::size_t n, std::initializer_list<std::vector<T>*> v) {
  for (auto* p : v) p->assign(n, T{});
}

std::string fmt_time(double t) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g us", t * 1e6);
  return b;
}

}  // namespace

void ElementState::resize(std::size_t n, bool stiffness_hourglass) {
  resize_all<double>(n, {&vol, &p, &q, &e, &c, &len});
  s.assign(6 * n, 0.0);
  d.assign(6 * n, 0.0);
  hg.assign(stiffness_hourglass ? 12 * n : 0, 0.0);
  hist.resize(n, 294.0);
}

MaterialModel make_material_model(const frag::Material& m, const Params& prm) {
  MaterialModel mm;
  mm.mat = m;
  frag::mat::StrengthOptions opt;
  opt.heating = prm.heating;
  opt.rate_floor = prm.rate_floor;
  opt.rate_argument = prm.rate_argument;
  mm.strength = frag::mat::strength_params(m, opt);
  mm.has_strength = prm.strength && mm.strength.shear_modulus > 0;
  mm.eos = frag::mat::eos_params(m);
  mm.damage = frag::mat::damage_params(m, prm.rate_floor);
  mm.explosive = m.eos == frag::EosKind::jwl;
  if (mm.explosive) {
    const double xd[3] = {prm.initiation_point[0], prm.initiation_point[1], prm.initiation_point[2]};
    mm.burn = frag::mat::burn_params(m, xd, prm.initiation_time, prm.burn_form, prm.burn_compression_threshold);
    mm.unreleased_e = mm.eos.E0 / mm.eos.rho0;
  }
  return mm;
}

// A mesh the caller keeps: the solver works on its own copy.
Simulation::Simulation(const frag::Mesh& mesh, SolverSetup setup) : Simulation(frag::Mesh(mesh), std::move(setup)) {}

Simulation::Simulation(frag::Mesh&& mesh, SolverSetup setup) : setup_(std::move(setup)) {
  dom_ = setup_.domain.get();
  if (dom_ && (dom_->element_row.size() != mesh.num_elements() || dom_->node_row.size() != mesh.num_nodes() ||
               dom_->element_owned.size() != mesh.num_elements() || dom_->node_owned.size() != mesh.num_nodes()))
    throw Error(ExitCode::internal, "solver: the rank's domain does not fit its local mesh");
  build(mesh);
  initialize_state();
}

namespace {
template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}
}  // namespace

// ---------------------------------------------------------------------------
void Simulation::build(frag::Mesh& mesh) {
  el_.kind = element_kind(mesh.type, mesh.domain);
  el_.npe = mesh.npe();
  const std::size_t npe = static_cast<std::size_t>(el_.npe);
  const std::size_t nn = mesh.num_nodes(), ne = mesh.num_elements();
  if (nn > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 8) ||
      ne > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 8))
    throw input_error("solver: mesh too large for 32-bit local indices");
  if (setup_.models.size() != mesh.materials.size())
    throw Error(ExitCode::internal, "solver: " + std::to_string(setup_.models.size()) + " material models for " +
                                        std::to_string(mesh.materials.size()) + " mesh materials");
  for (const auto& p : mesh.parts) {
    part_names_.push_back(p.name);
    part_velocity_.push_back(p.velocity);
    if (el_.kind != ElementKind::hex8) part_velocity_.back()[2] = 0.0;  // 2D: the third component is held at 0
  }
  for (auto p : mesh.part)
    if (p < 0 || static_cast<std::size_t>(p) >= mesh.parts.size())
      throw input_error("solver: '/elements/part': an element has part index " + std::to_string(p) + ", expected 0.." +
                        std::to_string(static_cast<long long>(mesh.parts.size()) - 1));

  // Nodes.
  // Inputs first (moved out of the mesh, whose int64 connectivity and
  // quality arrays are freed here), the solver's own arrays after them.
  if (mesh.node_id.size() == nn) {
    nodes_.id = std::move(mesh.node_id);
  } else {
    nodes_.id.resize(nn);
    for (std::size_t i = 0; i < nn; ++i) nodes_.id[i] = static_cast<std::int64_t>(i);
  }
  nodes_.x = std::move(mesh.x);
  el_.id = std::move(mesh.elem_id);
  el_.part = std::move(mesh.part);
  el_.material = std::move(mesh.material);
  el_.mass = std::move(mesh.mass);
  el_.conn.resize(npe * ne);
  for (std::size_t k = 0; k < npe * ne; ++k) {
    const auto c = mesh.conn[k];
    if (c < 0 || static_cast<std::size_t>(c) >= nn)
      throw input_error("solver: '/elements/connectivity': element " + std::to_string(k / npe) + " refers to node " + std::to_string(c) +
                        ", expected 0.." + std::to_string(nn - 1));
    el_.conn[k] = static_cast<std::int32_t>(c);
  }
  release(mesh.conn);
  release(mesh.volume);
  release(mesh.min_scaled_jacobian);
  release(mesh.aspect_ratio);
  resize_all<double>(3 * nn, {&nodes_.v, &nodes_.f, &nodes_.x_prev, &nodes_.v_prev});
  nodes_.mass.assign(nn, 0.0);

  // Elements.
  el_.vol0.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const ElementGeometry g = element_geometry(nodes_, el_, e);
    el_.vol0[e] = g.vol;
    if (!(g.min_jacobian > 0))
      throw input_error("solver: '/nodes/position' with '/elements/connectivity': element " +
                        std::to_string(el_.id[e]) + " (row " + std::to_string(e) + ", part '" +
                        part_names_.at(static_cast<std::size_t>(el_.part[e])) +
                        "') has a non-positive corner Jacobian in the initial mesh");
    if (!(el_.mass[e] > 0))
      throw input_error("solver: '/elements/mass': element " + std::to_string(el_.id[e]) + " (row " +
                        std::to_string(e) + ") has non-positive mass");
  }
  el_.status.assign(ne, 0);
  el_.criterion.assign(ne, 0);
  if (const FractureParams& fp = setup_.params.fracture;
      el_.kind == ElementKind::hex8 && fp.min_scaled_jacobian > 0 && (fp.convert_distorted || fp.convert_products)) {
    el_.skew_thr2 = fp.min_scaled_jacobian * fp.min_scaled_jacobian * (1.0 + 1e-12);  // hex8::min_scaled_jacobian_at_least's
    el_.skew_unscreened.assign(ne, 1);
  }
  if (setup_.params.fracture.erode_distorted_solids) {
    if (el_.kind == ElementKind::quad_axisymmetric)
      throw input_error("solver: [fracture] distorted_solids = \"erode\" needs hexahedra or plane-strain "
                        "quadrilaterals (this mesh is axisymmetric)");
    el_.carried.assign(npe * ne, 0.0);
  }
  resize_all<double>(3 * npe * ne, {&el_.fcorner});
  if (el_.kind == ElementKind::quad_axisymmetric) {
    el_.amass.assign(ne, 0.0);
    nodes_.amass.assign(nn, 0.0);
  }
  resize_all<double>(3 * ne, {&el_.w});
  resize_all<double>(ne, {&el_.hg_power, &el_.release, &el_.qwork});

  // Lumped masses (serial: a fixed summation order) and the node-to-element map.
  const double share = 1.0 / static_cast<double>(npe);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < npe; ++a) nodes_.mass[static_cast<std::size_t>(el_.conn[npe * e + a])] += share * el_.mass[e];
  // Distributed: a halo node has only some of its elements here; its owner has them all.
  if (dom_) {
    std::vector<double>* m[] = {&nodes_.mass};
    dom_->exchange_halo(m, 1);
  }
  build_node_element_map(nodes_, el_);

  // Material groups.
  groups_.elems.assign(setup_.models.size(), {});
  for (std::size_t e = 0; e < ne; ++e) {
    const auto m = el_.material[e];
    if (m < 0 || static_cast<std::size_t>(m) >= setup_.models.size())
      throw input_error("solver: element " + std::to_string(el_.id[e]) + " has material index " +
                        std::to_string(m));
    groups_.elems[static_cast<std::size_t>(m)].push_back(static_cast<std::int32_t>(e));
  }

  // Boundary conditions per node: prescribed velocity wins; planes are
  // orthonormalised (a node on two symmetry planes moves along their line).
  // Rigid walls are not among them: they are unilateral contacts on every
  // node (apply_wall_contact), the normal turned out of the body.
  std::map<std::int32_t, std::vector<const BoundaryCondition*>> by_node;
  // The centre of the body (which side of a wall it lies on): exact sums
  // over the (owned) nodes, the same on every rank of a distributed run.
  double centre[3] = {0, 0, 0};
  {
    std::array<frag::ExactSum, 3> cs;
    for (std::size_t i = 0; i < nn; ++i)
      if (!dom_ || dom_->node_owned[i])
        for (int c = 0; c < 3; ++c) cs[static_cast<std::size_t>(c)].add(nodes_.x[3 * i + c]);
    if (dom_) dom_->sum(cs);
    const double all = dom_ ? static_cast<double>(dom_->global_nodes) : static_cast<double>(nn);
    for (int c = 0; c < 3; ++c) centre[c] = all > 0 ? cs[static_cast<std::size_t>(c)].value() / all : 0.0;
  }
  const auto& anchors = setup_.boundary_anchors;
  if (!anchors.empty() && anchors.size() != setup_.boundaries.size())
    throw Error(ExitCode::internal, "solver: boundary anchors for another list of boundaries");
  for (std::size_t k = 0; k < setup_.boundaries.size(); ++k) {
    const BoundaryCondition& b = setup_.boundaries[k];
    for (auto i : b.nodes)
      if (i < 0 || static_cast<std::size_t>(i) >= nn)
        throw input_error("solver: boundary '" + b.name + "' refers to node " + std::to_string(i));
    if (b.kind != BcKind::rigid_wall) {
      for (auto i : b.nodes) by_node[i].push_back(&b);
      continue;
    }
    if (anchors.empty() ? b.nodes.empty() : !anchors[k].any) continue;
    RigidWall w;
    const double len = std::sqrt(b.normal[0] * b.normal[0] + b.normal[1] * b.normal[1] + b.normal[2] * b.normal[2]);
    const double* x0 = anchors.empty() ? &nodes_.x[3 * static_cast<std::size_t>(b.nodes.front())] : anchors[k].first.data();
    double side = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      w.point[c] = x0[c];
      w.normal[c] = b.normal[c] / len;
      side += (centre[c] - x0[c]) * w.normal[c];
    }
    if (side > 0)
      for (auto& c : w.normal) c = -c;
    // The body lies on one side: a wall through it would throw the nodes
    // beyond it onto the plane in the first step.
    double extent = 0, beyond = 0;
    for (std::size_t k = 0; k < 3 * nn; ++k) extent = std::max(extent, std::fabs(nodes_.x[k] - centre[k % 3]));
    std::int64_t unused = -1;
    if (dom_) dom_->max_loc(extent, unused);
    std::size_t n_beyond = 0;
    for (std::size_t i = 0; i < nn; ++i) {
      double g = 0;
      for (std::size_t c = 0; c < 3; ++c) g += (nodes_.x[3 * i + c] - w.point[c]) * w.normal[c];
      beyond = std::max(beyond, g);
      if (g > 1e-6 * extent && (!dom_ || dom_->node_owned[i])) ++n_beyond;
    }
    if (dom_) {  // over the ranks: the largest distance, the count of the owned nodes beyond
      dom_->max_loc(beyond, unused);
      std::array<frag::ExactSum, 1> count;
      count[0].add(static_cast<double>(n_beyond));
      dom_->sum(count);
      n_beyond = static_cast<std::size_t>(count[0].value());
    }
    if (n_beyond > 0)
      throw input_error("solver: boundary '" + b.name + "' (rigid_wall): " + std::to_string(n_beyond) +
                        " nodes lie beyond the wall, up to " + std::to_string(beyond) +
                        " m; a rigid wall bounds the body, which must lie on one side of it (a plane through it is a "
                        "symmetry plane, kind = \"symmetry\")");
    w.friction = b.friction;
    w.nodes = b.nodes;
    walls_.push_back(std::move(w));
  }
  for (const auto& [i, list] : by_node) {
    bc_.node.push_back(i);
    const BoundaryCondition* vel = nullptr;
    for (auto* b : list)
      if (b->kind == BcKind::velocity) vel = b;
    std::array<double, 9> dirs{};
    int nd = 0;
    if (!vel) {
      for (auto* b : list) {
        double u[3] = {b->normal[0], b->normal[1], b->normal[2]};
        for (int k = 0; k < nd; ++k) {
          const double dot = u[0] * dirs[3 * k] + u[1] * dirs[3 * k + 1] + u[2] * dirs[3 * k + 2];
          for (int c = 0; c < 3; ++c) u[c] -= dot * dirs[3 * k + c];
        }
        const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (len > 1e-8 && nd < 3) {
          for (int c = 0; c < 3; ++c) dirs[3 * nd + c] = u[c] / len;
          ++nd;
        }
      }
    }
    bc_.nplanes.push_back(static_cast<std::uint8_t>(nd));
    bc_.dir.insert(bc_.dir.end(), dirs.begin(), dirs.end());
    bc_.prescribed.push_back(vel ? 1 : 0);
    for (int c = 0; c < 3; ++c) bc_.vpres.push_back(vel ? vel->velocity[c] : 0.0);
  }

  // Particles: every symmetry plane and rigid wall acts on them (a particle
  // that crosses one is mirrored back, and ghosts mirror the particles near
  // it), the normal pointing into the mesh. Axisymmetric: only the planes
  // z = const have ghosts (sph_axi.h); the axis and the planes r = const are
  // walls that reflect only (particle_phase.h), the axis always.
  const bool axi = el_.kind == ElementKind::quad_axisymmetric;
  {
    // A plane's point is the first node of its set in the whole mesh and its
    // side that of the body's centre (above), so that every rank of a
    // distributed run, which holds every particle, has the same planes.
    for (std::size_t k = 0; k < setup_.boundaries.size(); ++k) {
      const BoundaryCondition& b = setup_.boundaries[k];
      if (b.kind == BcKind::velocity || (anchors.empty() ? b.nodes.empty() : !anchors[k].any)) continue;
      frag::sph::SymmetryPlane pl;
      const double* x0 = anchors.empty() ? &nodes_.x[3 * static_cast<std::size_t>(b.nodes.front())] : anchors[k].first.data();
      double len = 0, side = 0;
      for (int c = 0; c < 3; ++c) len += b.normal[c] * b.normal[c];
      len = std::sqrt(len);
      for (int c = 0; c < 3; ++c) {
        pl.point[static_cast<std::size_t>(c)] = x0[c];
        pl.normal[static_cast<std::size_t>(c)] = b.normal[c] / len;
        side += (centre[c] - x0[c]) * pl.normal[static_cast<std::size_t>(c)];
      }
      if (side < 0)
        for (auto& c : pl.normal) c = -c;
      const bool on_axis = axi && pl.normal[1] == 0.0 && pl.point[0] == 0.0;
      if (axi && pl.normal[1] != 1.0 && pl.normal[1] != -1.0) {
        if (!on_axis) sph_params_.walls.push_back(pl);
      } else {
        sph_params_.planes.push_back(pl);
      }
    }
    if (axi) {
      frag::sph::SymmetryPlane axis;  // r >= 0
      axis.point = {0, 0, 0};
      axis.normal = {1, 0, 0};
      sph_params_.walls.insert(sph_params_.walls.begin(), axis);
    }
  }
  for (const auto& mm : setup_.models) {
    frag::sph::MaterialLaws laws;
    laws.eos = mm.eos;
    laws.strength = mm.strength;
    if (!mm.has_strength) laws.strength.shear_modulus = 0;
    laws.damage = mm.damage;
    if (!setup_.params.fracture.enabled) laws.damage.enabled = false;
    sph_params_.materials.push_back(laws);
  }
  sph_params_.dim = el_.kind == ElementKind::hex8 ? 3 : 2;  // the SPH step by element kind (particle_phase.h)
  sph_params_.h_factor = setup_.params.fracture.particle_h_factor;
  sph_params_.density = frag::sph::DensityForm::continuity_floor;
  sph_params_.h_min_ratio = kHMinRatio;
  sph_params_.h_max_ratio = kHMaxRatio;
  if (axi) frag::sph::axi::check(sph_params_, frag::sph::Particles{});  // the planes of the set-up
  if (setup_.params.fracture.converts() && setup_.params.fracture.particle_contact) {
    build_particle_contact(el_, nn, setup_.boundaries, contact_);
    contact_.prm.penalty_scale = kContactScale;
  }
  sph_dt_ = std::numeric_limits<double>::infinity();
  active_per_node_.assign(nn, 0);
  for (std::size_t k = 0; k < npe * ne; ++k) ++active_per_node_[static_cast<std::size_t>(el_.conn[k])];
}

// ---------------------------------------------------------------------------
void Simulation::initialize_state() {
  const Params& prm = setup_.params;
  const std::size_t ne = el_.size(), nn = nodes_.size();
  cur_.resize(ne, prm.hourglass_form == HourglassForm::stiffness);
  const std::size_t npe = static_cast<std::size_t>(el_.npe);
  const double share = 1.0 / static_cast<double>(npe);
  for (std::size_t e = 0; e < ne; ++e) {
    const MaterialModel& mm = setup_.models[static_cast<std::size_t>(el_.material[e])];
    const frag::Material& mat = mm.mat;
    cur_.hist.temperature[e] = mat.room_temperature;
    double cx = 0, cy = 0, cz = 0;
    for (std::size_t a = 0; a < npe; ++a) {
      const double* p = &nodes_.x[3 * static_cast<std::size_t>(el_.conn[npe * e + a])];
      cx += share * p[0];
      cy += share * p[1];
      cz += share * p[2];
    }
    if (mm.explosive) {
      // Lighting time by line of sight from the initiation point (exact for a convex charge).
      const double xc[3] = {cx, cy, cz};
      cur_.hist.lighting_time[e] = frag::mat::lighting_time(mm.burn, xc);
    }
    cur_.vol[e] = el_.vol0[e];
    cur_.len[e] = element_geometry(nodes_, el_, e).len;
    cur_.e[e] = setup_.initial_energy.empty() ? 0.0 : setup_.initial_energy.at(e);
    const double rho = el_.mass[e] / el_.vol0[e];
    const double unrel = mm.explosive ? mm.unreleased_e : 0.0;
    cur_.p[e] = frag::mat::eos_pressure(mm.eos, rho, cur_.e[e] + unrel, 0.0);
    const double G = mm.has_strength ? mm.strength.shear_modulus : 0.0;
    cur_.c[e] = std::sqrt(
        frag::mat::longitudinal_sound_speed2(frag::mat::eos_sound_speed2(mm.eos, rho, cur_.e[e] + unrel, 0.0), G, rho));
  }
  // Weibull factors on the fracture strain, by global element id (weibull.h).
  if (prm.fracture.enabled && setup_.weibull && ne > 0 && prm.fracture.mode == FractureMode::conversion) {
    std::int64_t max_id = static_cast<std::int64_t>(ne);
    for (auto id : el_.id) max_id = std::max(max_id, id + 1);
    frag::fracture::weibull_factors(setup_.weibull_params, setup_.seed, el_.id, el_.vol0, max_id,
                                    cur_.hist.fracture_factor);
  }
  next_ = cur_;
  compute_gradients(nodes_, el_);

  // Initial velocities: each part's velocity, mass-weighted at nodes shared by parts.
  std::vector<double> mv(3 * nn, 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const auto& vp = part_velocity_.at(static_cast<std::size_t>(el_.part[e]));
    for (std::size_t a = 0; a < npe; ++a) {
      const auto i = static_cast<std::size_t>(el_.conn[npe * e + a]);
      for (int c = 0; c < 3; ++c) mv[3 * i + c] += share * el_.mass[e] * vp[c];
    }
  }
  for (std::size_t i = 0; i < nn; ++i)
    for (int c = 0; c < 3; ++c) nodes_.v[3 * i + c] = nodes_.mass[i] > 0 ? mv[3 * i + c] / nodes_.mass[i] : 0.0;
  if (!setup_.initial_velocity.empty()) {
    if (setup_.initial_velocity.size() != 3 * nn)
      throw Error(ExitCode::internal, "solver: initial_velocity has " + std::to_string(setup_.initial_velocity.size()) +
                                          " values for " + std::to_string(nn) + " nodes");
    nodes_.v = setup_.initial_velocity;
    if (el_.kind != ElementKind::hex8)
      for (std::size_t i = 0; i < nn; ++i) nodes_.v[3 * i + 2] = 0.0;
  }
  if (dom_) {  // the halo nodes' mass-weighted mean is their owner's
    std::vector<double>* v[] = {&nodes_.v};
    dom_->exchange_halo(v, 3);
  }
  nodes_.v_prev = nodes_.v;
  // The constraints remove the initial velocity they forbid (a body that
  // starts on a rigid wall): that kinetic energy is boundary work, not lost.
  // The walls' and constraints' works and the energies: each rank's owned
  // nodes and elements, the accumulators merged over the ranks (one process: all).
  std::array<frag::ExactSum, 9> acc;
  apply_wall_contact(nodes_, walls_, 0.0, acc[7], acc[8], owned_nodes());
  apply_boundary_conditions(nodes_, bc_, acc[5], owned_nodes());
  {
    CycleAccumulators a = energy_accumulators(nodes_, el_, cur_, owned_nodes(), owned_elements());
    acc[0] = a.internal;
    acc[1] = a.hourglass;
    acc[2] = a.viscous;
    acc[3] = a.released;
    acc[4] = a.kinetic;
  }
  // The run's energy budget: the initial kinetic energy and the chemical
  // energy of its explosive, E0 V0; a millionth of it floors the error's scale.
  for (std::size_t e = 0; e < ne; ++e) {
    const MaterialModel& mm = setup_.models[static_cast<std::size_t>(el_.material[e])];
    if (mm.explosive && (!dom_ || dom_->element_owned[e])) acc[6].add(mm.eos.E0 * el_.vol0[e]);
  }
  if (dom_) dom_->sum(acc);
  const double wb0 = acc[5].value() + acc[7].value();
  nodes_.v_prev = nodes_.v;

  // First step and the initial energies.
  const StableDt sd = stable_dt(t_, 0.0);
  dt_next_ = prm.dt_factor * sd.dt;
  dt_window_.fill(dt_next_);
  if (prm.dt_initial > 0) dt_next_ = std::min(dt_next_, prm.dt_initial);
  dt_elem_ = sd.element;
  const CycleSums s = cycle_sums({acc[0], acc[1], acc[2], acc[3], acc[4]}, 0.0);
  energy_ = Energy{};
  energy_.kinetic = s.kinetic;
  energy_.internal = s.internal;
  energy_.boundary_work = wb0;
  energy_.friction_work = acc[8].value();
  energy_.initial_total = energy_.total() - energy_.external_work();  // E(0) before the constraints acted
  acc[6].add(s.kinetic - energy_.external_work());
  energy_floor_ = 1e-6 * acc[6].value();
  if (prm.fracture.enabled && prm.fracture.mode == FractureMode::faces)
    crack_setup(crack_, prm.fracture, setup_.models, nodes_, el_, setup_.seed, prm.dt_factor);
}

// ---------------------------------------------------------------------------
void Simulation::fail(const FailureInfo& f, double t) const {
  std::ostringstream m;
  const auto e = static_cast<std::size_t>(f.element);
  std::int64_t id = e < el_.size() ? el_.id[e] : -1, part = e < el_.size() ? el_.part[e] : -1;
  if (dom_) {  // a collective: the element is on some ranks (global_failure, stable_dt)
    id = dom_->max(id);
    part = dom_->max(part);
  }
  m << "numerical failure at t = " << fmt_time(t) << " (cycle " << cycle_ + 1 << "): element " << id << " (part '"
    << (part >= 0 && static_cast<std::size_t>(part) < part_names_.size() ? part_names_[static_cast<std::size_t>(part)]
                                                                         : "?")
    << "'): " << to_string(f.reason);
  if (f.reason == Failure::energy)
    m << "; energy error " << energy_.error << " > " << setup_.params.max_energy_error << " (kinetic "
      << energy_.kinetic << " J, internal " << energy_.internal << " J, hourglass " << energy_.hourglass
      << " J, released " << energy_.released << " J)";
  else if (f.reason == Failure::step_collapse)
    m << " (step " << dt_prev_ << " s)";
  else if (f.reason != Failure::dt_floor)
    m << "; the cycle was repeated " << setup_.params.max_retries << " times with a halved time step";
  // A tangle that no distortion criterion catches: say what to change (issue #15).
  std::int64_t material = e < el_.size() ? el_.material[e] : -1;
  if (dom_) material = dom_->max(material);
  if ((f.reason == Failure::jacobian || f.reason == Failure::step_collapse) && material >= 0) {
    const bool explosive = setup_.models[static_cast<std::size_t>(material)].explosive;
    const FractureParams& fp = setup_.params.fracture;
    if (!fp.catches_tangled(explosive)) {
      m << ". To run on, let the distortion criteria convert such elements into particles: [fracture] "
           "min_scaled_jacobian = 0.05";
      if (!fp.converts_distorted(explosive)) m << (explosive ? " with convert_products = true" : " with convert_distorted = true");
      m << " (damage may stay off, enabled = false; the default scenes use 0.05)";
    }
  }
  throw numerical_error(m.str());
}

StableDt Simulation::stable_dt(double t, double horizon) const {
  StableDt sd = compute_stable_dt(setup_.params, setup_.models, el_, cur_, t, horizon);
  if (dom_) {
    std::int64_t row = sd.element >= 0 ? dom_->element_row[static_cast<std::size_t>(sd.element)] : -1;
    dom_->min_loc(sd.dt, row);
    sd.element = row >= 0 ? dom_->local_element(row) : -1;
  }
  return sd;
}

FailureInfo Simulation::global_failure(const FailureInfo& local, int phase) const {
  // key: phase, mesh row, reason (the lowest wins, as one process finds it)
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::int64_t key = kNone;
  if (local.failed() && local.element >= 0)
    key = (static_cast<std::int64_t>(phase) << 40) +
          (dom_->element_row[static_cast<std::size_t>(local.element)] << 3) + static_cast<std::int64_t>(local.reason);
  else if (local.failed())
    throw Error(ExitCode::internal, "solver: a failure without its element");
  key = dom_->min(key);
  if (key == kNone) return {};
  FailureInfo g;
  g.reason = static_cast<Failure>(key & 7);
  g.element = dom_->local_element((key & ((std::int64_t{1} << 40) - 1)) >> 3);
  return g;
}

double Simulation::plan_step(double t_stop) const {
  if (!(t_stop > t_)) return 0.0;
  double dt = std::min(dt_next_, t_stop - t_);
  // Avoid a sliver of a step just before t_stop: split the remainder in two.
  if (t_stop - t_ - dt > 0 && t_stop - t_ - dt < 0.25 * dt) dt = 0.5 * (t_stop - t_);
  return dt;
}

void Simulation::lap(double& acc) {
  const double t1 = omp_get_wtime();
  acc += t1 - lap_t0_;
  lap_t0_ = t1;
}

FailureInfo Simulation::try_cycle(double dt) {
  const Params& prm = setup_.params;
  lap_t0_ = omp_get_wtime();
  // Forces at x^n: once per cycle. A try with a smaller step reuses them (the
  // contact and cohesive forces keep the step of the cycle's first try); a
  // conversion of tangled elements (convert_tangled) makes them stale.
  if (!forces_current_) {
    if (gradients_stale_) compute_gradients(nodes_, el_);  // the last try's kinematics were at its x^(n+1)
    gradients_stale_ = false;
    compute_element_forces(prm, nodes_, el_, cur_, next_, dt_prev_);
    lap(times_.forces);
    assemble_nodal_forces(nodes_, el_);
    lap(times_.assemble);
    contact_forces(dt);  // particles against the mesh at x^n
    lap(times_.particles);
    crack_forces(crack_, el_, nodes_, dt);  // cohesive tractions and closing penalty on the crack faces at x^n
    lap(times_.cracks);
    forces_current_ = true;
  }
  std::swap(nodes_.x, nodes_.x_prev);  // x_prev = x^n
  std::swap(nodes_.v, nodes_.v_prev);  // v_prev = v^(n-1/2)
  trial_ = Trial{};
  trial_.dt_avg = 0.5 * (dt_prev_ + dt);
  update_velocities(nodes_, trial_.dt_avg);
  apply_boundary_conditions(nodes_, bc_, trial_.bc_work, owned_nodes());
  apply_wall_contact(nodes_, walls_, dt, trial_.wall_normal, trial_.wall_friction, owned_nodes());
  update_positions(nodes_, dt);
  if (el_.kind == ElementKind::quad_axisymmetric) apply_axis_contact(nodes_, dt, trial_.axis_work, owned_nodes());
  lap(times_.nodes);
  if (dom_) {  // the halo nodes' x^(n+1), v^(n+1/2) from their owners, before the element phases
    std::vector<double>* xv[] = {&nodes_.x, &nodes_.v};
    dom_->exchange_halo(xv, 3);
    lap(times_.halo);
  }
  FailureInfo fi = update_kinematics(nodes_, el_, next_, dt);
  lap(times_.kinematics);
  int phase = 0;
  if (!fi.failed()) {
    fi = update_materials(prm, setup_.models, groups_, el_, cur_, next_, t_ + dt, dt);
    phase = 1;
    lap(times_.materials);
  }
  if (dom_) {
    fi = global_failure(fi, phase);
    lap(times_.halo);
  }
  return fi;
}

void Simulation::reject_cycle() {
  std::swap(nodes_.x, nodes_.x_prev);  // back to x^n, v^(n-1/2)
  std::swap(nodes_.v, nodes_.v_prev);
}

std::vector<std::int32_t> Simulation::tangled_to_convert(double dt) const {
  const Params& prm = setup_.params;
  if (!prm.fracture.catches_tangled()) return {};
  // Only those of a material whose distortion criteria are on (convert_distorted, convert_products).
  std::vector<std::int32_t> tangled = tangled_elements(nodes_, el_, dt);
  std::erase_if(tangled, [&](std::int32_t e) {
    return !prm.fracture.catches_tangled(setup_.models[static_cast<std::size_t>(el_.material[e])].explosive);
  });
  return tangled;
}

void Simulation::convert_tangled(const std::vector<std::int32_t>& tangled) {
  const Params& prm = setup_.params;
  lap_t0_ = omp_get_wtime();
  ConversionList cl;
  cl.element = tangled;
  cl.criterion.assign(tangled.size(), prm.fracture.min_scaled_jacobian > 0 ? frag::Criterion::skew
                                                                         : frag::Criterion::volume_ratio);
  convert_list(cl, cur_, next_, t_, last_step());  // some rank has a tangled element: particles made, the contact's faces stale
  forces_current_ = false;
  gradients_stale_ = true;
  lap(times_.conversion);
}

void Simulation::finish_cycle(double t_stop, double dt, double dt_planned, const FailureInfo& retried) {
  const Params& prm = setup_.params;
  lap_t0_ = omp_get_wtime();
  const double dt_avg = trial_.dt_avg;
  forces_current_ = false;
  // Particles move from t^n to t^(n+1) (particle_phase.h: SPH or ballistic,
  // with the contact forces of t^n); then the elements that meet a conversion
  // criterion at t^(n+1) become particles.
  sph_dt_ = move_particles(prm.fracture.particle_motion, el_.kind, sph_params_, particles_, sph_work_,
                           contact_.across.empty() ? nullptr : &contact_, dt, dt_avg);
  if (const std::int64_t bad = frag::sph::first_non_finite(particles_); bad >= 0) fail_particle(bad, t_ + dt);
  lap(times_.particles);
  // Faces mode: faces that break at t^(n+1) split their nodes (crack_phase.h).
  if (crack_.on)
    crack_insert(crack_, setup_.models, nodes_, el_, next_, bc_, setup_.boundaries, active_per_node_, contact_, dt);
  lap(times_.cracks);
  if (prm.fracture.converts()) {
    const ConversionList cl = find_failed_elements(prm, setup_.models, nodes_, el_, next_);
    if (cl.size() > 0 || dom_) convert_list(cl, next_, cur_, t_ + dt, dt);  // distributed: a collective
  }
  lap(times_.conversion);

  // Commit.
  std::swap(cur_, next_);
  t_ = (dt == t_stop - t_) ? t_stop : t_ + dt;
  ++cycle_;
  dt_prev_ = dt;
  const StableDt sd = stable_dt(t_, prm.dt_growth * dt);
  const double base = dt < dt_planned ? dt : std::max(dt, dt_next_);
  // The step is the smallest stable estimate of the last kStepWindow cycles
  // (docs/physics.md, "Time step"): an estimate that follows an element's
  // own oscillation (the viscosity's term is on in compression only, so it
  // switches at every half period of a vibrating element) would modulate the
  // step at that period and pump energy into it; a drop still acts at once.
  std::copy_backward(dt_window_.begin(), dt_window_.end() - 1, dt_window_.end());
  dt_window_[0] = prm.dt_factor * sd.dt;
  const double est = *std::min_element(dt_window_.begin(), dt_window_.end());
  dt_next_ = std::min(est, prm.dt_growth * base);
  if (particles_.n > 0) dt_next_ = std::min(dt_next_, sph_dt_);
  dt_elem_ = sd.element;
  lap(times_.dt);
  if (prm.dt_floor > 0 && prm.dt_factor * sd.dt < prm.dt_floor) fail({Failure::dt_floor, sd.element}, t_);
  // A step that the retries cut to a thousandth of the stable one: an element
  // on the way to inverting lets each cycle through only with a smaller step
  // than the last, and the run would creep towards a time it never reaches.
  if (retried.failed() && (dt < 1e-3 * prm.dt_factor * sd.dt || (prm.dt_floor > 0 && dt < prm.dt_floor)))
    fail({Failure::step_collapse, retried.element}, t_);

  refresh_energy(dt_avg, &trial_);
  lap(times_.energy);
  if (prm.max_energy_error > 0 && energy_.error > prm.max_energy_error) {
    // a run whose energy balance has gone (a growing instability) stops
    // rather than writing numbers that mean nothing
    std::int64_t worst = -1;
    double emax = -1;
    for (std::size_t e = 0; e < el_.size(); ++e)
      if (el_.status[e] == 0 && std::fabs(el_.mass[e] * cur_.e[e]) > emax) {
        emax = std::fabs(el_.mass[e] * cur_.e[e]);
        worst = static_cast<std::int64_t>(e);
      }
    if (dom_) {  // the largest over the ranks, the lowest mesh row among equals
      std::int64_t row = worst >= 0 ? dom_->element_row[static_cast<std::size_t>(worst)] : -1;
      dom_->max_loc(emax, row);
      worst = row >= 0 ? dom_->local_element(row) : -1;
    }
    // A particle that holds more energy than any element (SPH pair forces
    // that threw it off) is named instead, with what to change.
    std::int64_t pworst = -1;
    double pmax = -1;
    for (std::size_t i = 0; i < particles_.n; ++i) {
      const double* v = &particles_.velocity[3 * i];
      const double en = particles_.mass[i] * (std::fabs(particles_.internal_energy[i]) +
                                              0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      if (!(en <= pmax)) pmax = en, pworst = static_cast<std::int64_t>(i);
    }
    if (pworst >= 0 && !(pmax <= emax)) fail_particle(pworst, t_, true);
    fail({Failure::energy, worst}, t_);
  }
}

void Simulation::step(double t_stop) { advance_cycle(*this, t_stop); }

void Simulation::contact_forces(double dt) {
  if (contact_.across.empty() || particles_.n == 0) return;
  if (contact_.dirty) update_contact_faces(el_, contact_, dom_);
  evaluate_contact(sph_params_.h_factor, particles_, nodes_, dt, dt_prev_, contact_, dom_);
  add_contact_reactions(contact_, nodes_);
  // springs released by the contact (sph_contact.h ContactState::heat) heat their particle
  const auto& heat = contact_.state.heat;
  for (std::size_t i = 0; i < std::min(heat.size(), particles_.n); ++i)
    if (heat[i] != 0.0) particles_.internal_energy[i] += heat[i] / particles_.mass[i];
}

void Simulation::fail_particle(std::int64_t i, double t, bool energy) const {
  std::ostringstream m;
  const auto k = static_cast<std::size_t>(i);
  m << "numerical failure at t = " << fmt_time(t) << " (cycle " << cycle_ + 1 << "): particle " << i
    << " (from element " << particles_.source_element[k] << ", material '"
    << setup_.models.at(static_cast<std::size_t>(particles_.material[k])).mat.name << "'): ";
  if (energy)
    m << "energy balance error above max_energy_error (energy error " << energy_.error << " > "
      << setup_.params.max_energy_error << "), this particle holding more energy than any element";
  else
    m << "non-finite state";
  m << " (density " << particles_.density[k] << " kg/m^3, pressure " << particles_.pressure[k]
    << " Pa, sound speed " << particles_.sound_speed[k] << " m/s, energy " << particles_.internal_energy[k]
    << " J/kg, h " << particles_.h[k] << " m, velocity " << particles_.velocity[3 * k] << ", "
    << particles_.velocity[3 * k + 1] << ", " << particles_.velocity[3 * k + 2] << " m/s)";
  // Its element's expansion when it converted (the state that element kept;
  // unknown when another rank holds it).
  double ratio = 0;
  for (std::size_t e = 0; e < el_.size(); ++e)
    if (el_.id[e] == particles_.source_element[k]) {
      if (el_.status[e] && el_.vol0[e] > 0) ratio = cur_.vol[e] / el_.vol0[e];
      break;
    }
  if (ratio > 0) m << "; its element had V/V0 = " << ratio << " when it converted";
  // An element of products converted that far expanded becomes a particle
  // far lighter than the particles round it, whose pair forces throw it off
  // in one step under SPH motion (solver/README.md, "The default scene with
  // SPH motion: light products particles"; sph.h accelerations now lifts
  // those below half the density round them).
  if (ratio > 100 && setup_.params.fracture.particle_motion == ParticleMotion::sph)
    m << ": an element converted that far expanded becomes a particle far less dense than those round it, "
         "whose SPH pair forces throw it off; convert the products earlier with [fracture] max_volume_ratio "
         "(e.g. 50, as scenes/mock_holt_test2.toml does) or move the particles with particle_motion = \"ballistic\"";
  throw numerical_error(m.str());
}

void Simulation::refresh_energy(double dt_avg, const Trial* trial) {
  // Each rank's owned nodes and elements; the accumulators (and the
  // constraints' work of the try) merged over the ranks, then rounded.
  CycleAccumulators a = energy_accumulators(nodes_, el_, cur_, owned_nodes(), owned_elements());
  frag::ExactSum bc_work = trial ? trial->bc_work : frag::ExactSum{};
  frag::ExactSum axis_work = trial ? trial->axis_work : frag::ExactSum{};
  frag::ExactSum wall_normal = trial ? trial->wall_normal : frag::ExactSum{};
  frag::ExactSum wall_friction = trial ? trial->wall_friction : frag::ExactSum{};
  if (dom_) {
    std::array<frag::ExactSum, 9> acc{a.internal, a.hourglass, a.viscous, a.released,   a.kinetic,
                                      bc_work,    axis_work,   wall_normal, wall_friction};
    dom_->sum(acc);
    a = {acc[0], acc[1], acc[2], acc[3], acc[4]};
    bc_work = acc[5];
    axis_work = acc[6];
    wall_normal = acc[7];
    wall_friction = acc[8];
  }
  const CycleSums s = cycle_sums(a, dt_avg);
  energy_.kinetic = s.kinetic;
  energy_.internal = s.internal;
  if (trial) {
    double wb = bc_work.value();  // constraints, then the walls' normal reactions, then the axis
    wb += wall_normal.value();
    if (el_.kind == ElementKind::quad_axisymmetric) wb += axis_work.value();
    energy_.hourglass += s.hourglass;
    energy_.viscous_work += s.viscous;
    energy_.released += s.released;
    energy_.boundary_work += wb;
    energy_.friction_work += wall_friction.value();
  }
  const frag::sph::Totals pt = frag::sph::totals(particles_, true);
  energy_.particle_kinetic = pt.kinetic;
  energy_.particle_internal = pt.internal;
  energy_.contact = contact_.state.energy;
  energy_.cohesive = crack_.energy();
  energy_.cohesive_dissipated = crack_.dissipated;
  // The error's scale is the largest energy the run has moved so far (the
  // running maximum, so that a body that comes to rest in an impact does not
  // make the error grow without bound), and never below energy_floor_, a
  // millionth of the energy the run has to spend (so that round-off in the
  // first cycles, before anything has burnt, is not an error of order one).
  energy_.scale = std::max(energy_.scale, std::max(energy_.released, energy_.kinetic));
  const double den = std::max(energy_.scale, energy_floor_);
  const double num = std::fabs(energy_.total() - energy_.initial_total - energy_.external_work() - energy_.released);
  energy_.error = den > 0 ? num / den : 0.0;
}

// New particles take the longitudinal sound speed of their element; with SPH
// motion every particle gets the accelerations of the present state, and
// the particles' next step is bounded by its stable step.
std::size_t Simulation::new_particles(std::size_t first) {
  if (particles_.n > first) {
    std::unordered_map<std::int64_t, std::size_t> row;
    for (std::size_t e = 0; e < el_.size(); ++e)
      if (el_.status[e]) row.emplace(el_.id[e], e);
    for (std::size_t i = first; i < particles_.n; ++i) {
      const auto it = row.find(particles_.source_element[i]);
      if (it != row.end()) particles_.sound_speed[i] = cur_.c[it->second];
    }
  }
  const std::size_t made = dom_ ? share_new_particles(first) : particles_.n - first;
  if (made == 0) return 0;
  // The accelerations of the present state, the new particles' pair forces
  // included (sph.h accelerations: else their first kick misses them).
  // New products particles no less dense than the particles round them
  // (sph.h, accelerations; the ring SPH of axisymmetric runs keeps its
  // element's density).
  if (setup_.params.fracture.particle_motion == ParticleMotion::sph)
    sph_dt_ = std::min(sph_dt_, particle_accelerations(el_.kind, sph_params_, particles_, sph_work_, particles_.n - made));
  return made;
}

// Every rank holds every particle (solver/README.md, "Distributed runs
// (MPI)"): the particles of each rank's owned elements, converted this
// cycle, go to every rank, and each appends them all in increasing source
// element id, the order in which one process converts them. Each particle
// travels as its migrating fields (fields.h kMigrates).
std::size_t Simulation::share_new_particles(std::size_t first) {
  const auto table = particle_fields();
  const std::vector<unsigned char> mine = pack_migrating_rows(table, particles_, first, particles_.n);
  const std::vector<unsigned char> all = dom_->all_gather_concat(mine.data(), mine.size());
  const std::size_t rb = migrating_row_bytes(table), count = all.size() / rb;
  if (count == 0) return 0;
  frag::sph::Particles made;  // every rank's, to read their source elements
  append_migrating_rows(table, made, all.data(), count);
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return made.source_element[a] < made.source_element[b]; });
  std::vector<unsigned char> sorted(all.size());
  for (std::size_t k = 0; k < count; ++k) std::memcpy(sorted.data() + k * rb, all.data() + order[k] * rb, rb);
  // append() drops the ghosts' entries of the pair fields first: so here
  particles_.drop_ghosts();
  truncate_migrating_rows(table, particles_, first);
  append_migrating_rows(table, particles_, sorted.data(), count);
  particles_.n = first + count;
  return count;
}

std::size_t Simulation::convert_list(const ConversionList& cl, ElementState& st, ElementState& other, double time,
                                     double dt) {
  const std::size_t first = particles_.n;
  const std::span<const std::uint8_t> keep = dom_ ? std::span<const std::uint8_t>(dom_->element_owned)
                                                  : std::span<const std::uint8_t>();
  const ConversionOutcome o = convert_failed_elements(setup_.params, setup_.models, cl, nodes_, el_, st, other,
                                                     active_per_node_, particles_, time, keep);
  energy_.eroded += o.eroded_energy;
  if (o.eroded > 0) contact_.dirty = contact_.changed = true;  // the boundary faces have changed
  // Faces mode: the elements that left may have held their neighbours together at their nodes.
  if (crack_.on && o.converted + o.eroded > 0)
    crack_release(crack_, setup_.models, nodes_, el_, st, bc_, setup_.boundaries, active_per_node_, contact_, dt, cl.element);
  const std::size_t made = new_particles(first);
  if (made > 0) contact_.dirty = contact_.changed = true;
  return made;
}

void Simulation::convert_now(const std::vector<std::int32_t>& elements, frag::Criterion c) {
  ConversionList cl;
  for (auto e : elements) {
    if (e < 0 || static_cast<std::size_t>(e) >= el_.size())
      throw Error(ExitCode::internal, "convert_now: element index " + std::to_string(e) + " out of range");
    cl.element.push_back(e);
    cl.criterion.push_back(c);
  }
  convert_list(cl, cur_, next_, t_, last_step());
  dt_next_ = std::min(dt_next_, sph_dt_);
  refresh_energy(0.0, nullptr);
}

void Simulation::crack_now(const std::vector<std::int32_t>& faces) {
  crack_insert(crack_, setup_.models, nodes_, el_, cur_, bc_, setup_.boundaries, active_per_node_, contact_,
               last_step(), &faces);
  refresh_energy(0.0, nullptr);
}

void Simulation::run_to(double t_stop) {
  while (t_ < t_stop) advance_cycle(*this, t_stop);
}

// ---------------------------------------------------------------------------
std::vector<ScalarField> Simulation::scalar_fields() {
  std::vector<ScalarField> out{
      {"time", &t_, "s"},
      {"cycle", &cycle_, "count"},
      {"dt_prev", &dt_prev_, "s"},
      {"dt_next", &dt_next_, "s"},
      {"dt_element", &dt_elem_, "index"},
      {"retries", &retries_, "count"},
      {"sph_dt", &sph_dt_, "s"},
      {"sph_dt_prev", &sph_work_.dt_prev, "s"},
      {"sph_time", &sph_work_.time, "s"},
      {"sph_steps", &sph_work_.steps, "count"},
      {"sph_eta_real", &sph_work_.eta_real, "count"},
      {"contact_changed", &contact_.changed, "flag"},
  };
  static_assert(kStepWindow == 8, "one checkpoint name per entry of the step's window");
  static constexpr const char* kWindowNames[kStepWindow] = {"dt_window_0", "dt_window_1", "dt_window_2", "dt_window_3",
                                                             "dt_window_4", "dt_window_5", "dt_window_6", "dt_window_7"};
  for (std::size_t k = 0; k < kStepWindow; ++k) out.push_back({kWindowNames[k], &dt_window_[k], "s"});
  for (const auto& c : crack_scalars())
    out.push_back({c.name, std::visit([&](auto m) -> decltype(ScalarField::ref) { return &(crack_.*m); }, c.member),
                   c.unit});
  return out;
}

// The checkpoint is the field tables (fields.h): their fields of level
// current and half_step, one group per structure, the cycle's scalars and
// the energy terms as attributes. What is not in it is rebuilt below
// (read_checkpoint) from what is, or is constant or scratch.
//
// Distributed: the node, element and element-state tables gathered to rank 0
// in the whole mesh's rows (each row from its owner; the connectivity
// renumbered to the whole mesh's nodes), the constrained nodes likewise, the
// boundary node sets as the whole mesh has them (a distributed run changes
// neither: no cracks, check_distributable), and the element that sets the
// step as its mesh row. The particle, contact and SPH tables are written as
// rank 0 has them: every rank holds every particle, and every rank reads
// them all back; the crack tables are empty (nothing cracks).
void Simulation::write_checkpoint(const h5::Group* g) const {
  auto& self = const_cast<Simulation&>(*this);
  const Nodes* nodes = &nodes_;
  const Elements* el = &el_;
  const ElementState* st = &cur_;
  const NodeConstraints* bc = &bc_;
  std::int64_t dt_element = dt_elem_;
  Nodes g_nodes;
  Elements g_el;
  ElementState g_st;
  NodeConstraints g_bc;
  if (dom_) {
    if (crack_.on || !crack_.pair_face.empty())
      throw Error(ExitCode::internal, "checkpoint: cracks in a distributed run");
    g_nodes = gather_fields(node_fields(), nodes_, *dom_, true);
    {
      Elements whole_conn = el_;  // the connectivity in the whole mesh's node rows
      for (auto& c : whole_conn.conn) c = static_cast<std::int32_t>(dom_->node_row[static_cast<std::size_t>(c)]);
      g_el = gather_fields(element_fields(), whole_conn, *dom_, false);
    }
    g_st = gather_fields(element_state_fields(), cur_, *dom_, false);
    {
      // The owned constrained nodes, by mesh row (the order of one process: increasing node).
      struct Row {
        std::int64_t row;
        std::uint8_t nplanes, prescribed;
        double dir[9], vpres[3];
      };
      std::vector<Row> mine;
      for (std::size_t k = 0; k < bc_.node.size(); ++k) {
        const auto i = static_cast<std::size_t>(bc_.node[k]);
        if (!dom_->node_owned[i]) continue;
        Row r{dom_->node_row[i], bc_.nplanes[k], bc_.prescribed[k], {}, {}};
        std::copy_n(bc_.dir.begin() + static_cast<std::ptrdiff_t>(9 * k), 9, r.dir);
        std::copy_n(bc_.vpres.begin() + static_cast<std::ptrdiff_t>(3 * k), 3, r.vpres);
        mine.push_back(r);
      }
      const auto bytes = dom_->gather_concat(mine.data(), mine.size() * sizeof(Row));
      std::vector<Row> all(bytes.size() / sizeof(Row));
      if (!bytes.empty()) std::memcpy(static_cast<void*>(all.data()), bytes.data(), bytes.size());
      std::sort(all.begin(), all.end(), [](const Row& a, const Row& b) { return a.row < b.row; });
      for (const Row& r : all) {
        g_bc.node.push_back(static_cast<std::int32_t>(r.row));
        g_bc.nplanes.push_back(r.nplanes);
        g_bc.prescribed.push_back(r.prescribed);
        g_bc.dir.insert(g_bc.dir.end(), r.dir, r.dir + 9);
        g_bc.vpres.insert(g_bc.vpres.end(), r.vpres, r.vpres + 3);
      }
    }
    double unused = 0;
    dt_element = dt_elem_ >= 0 ? dom_->element_row[static_cast<std::size_t>(dt_elem_)] : -1;
    dom_->max_loc(unused, dt_element);  // the same element on every rank that holds it
    nodes = &g_nodes;
    el = &g_el;
    st = &g_st;
    bc = &g_bc;
    if (!dom_->root()) return;
  }
  if (!g) throw Error(ExitCode::internal, "checkpoint: no group to write into");
  for (const auto& f : self.scalar_fields())
    std::visit(
        [&](auto* v) {
          using T = std::remove_pointer_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) {
            g->set_attr(f.name, *v);
          } else {
            auto x = static_cast<long long>(*v);
            if constexpr (std::is_same_v<T, std::int64_t>)
              if (v == &self.dt_elem_) x = static_cast<long long>(dt_element);
            g->set_attr(f.name, x);
          }
        },
        f.ref);
  g->set_attr("num_nodes", dom_ ? static_cast<long long>(dom_->global_nodes) : static_cast<long long>(nodes_.size()));
  g->set_attr("num_elements",
              dom_ ? static_cast<long long>(dom_->global_elements) : static_cast<long long>(el_.size()));
  g->set_attr("num_particles", static_cast<long long>(particles_.n));
  {
    const auto eg = g->create_group("energy");
    for (const auto& t : energy_terms()) eg.set_attr(t.name, energy_.*t.member);
  }
  write_fields(g->create_group("nodes"), node_fields(), *nodes);
  write_fields(g->create_group("elements"), element_fields(), *el);
  write_fields(g->create_group("element_state"), element_state_fields(), *st);
  // Particles: the real ones (the pair fields' ghost entries are rebuilt every step).
  write_fields(g->create_group("particles"), particle_fields(), particles_, static_cast<long long>(particles_.n));
  // The particle-sized arrays of the contact and the SPH step as they are
  // (shorter than the particles when particles were appended since the last
  // evaluation or step: those entries are started there).
  write_fields(g->create_group("contact"), contact_spring_fields(), contact_.springs);
  write_fields(g->create_group("sph"), sph_work_fields(), sph_work_);
  // The resolved boundary conditions and node sets (cracks append the copies
  // of split nodes), and the crack state (empty unless faces mode).
  write_fields(g->create_group("constraints"), constraint_fields(), *bc);
  {
    const auto bg = g->create_group("boundaries");
    bg.set_attr("count", static_cast<long long>(setup_.boundaries.size()));
    for (std::size_t k = 0; k < setup_.boundaries.size(); ++k) {
      const auto b = bg.create_group(std::to_string(k));
      b.set_attr("name", setup_.boundaries[k].name);
      if (!dom_) {
        write_fields(b, boundary_fields(), setup_.boundaries[k]);
        continue;
      }
      BoundaryCondition whole = setup_.boundaries[k];
      whole.nodes = setup_.boundary_anchors.at(k).rows;
      write_fields(b, boundary_fields(), whole);
    }
  }
  write_fields(g->create_group("crack"), crack_fields(), crack_);
}

void Simulation::read_checkpoint(const h5::Group& g) {
  // Faces mode: cracks may have added nodes to the mesh's (the copies follow them).
  // Distributed: the checkpoint is in the whole mesh's rows (write_checkpoint).
  const long long nn = g.attr_int("num_nodes"), nn0 = dom_ ? dom_->global_nodes : static_cast<long long>(nodes_.size());
  const long long ne0 = dom_ ? dom_->global_elements : static_cast<long long>(el_.size());
  if ((crack_.on ? nn < nn0 || nn > std::numeric_limits<std::int32_t>::max() / 8 : nn != nn0) ||
      g.attr_int("num_elements") != ne0)
    throw input_error(g.where("") + ": checkpoint is for another mesh (node or element count differs)");
  for (const auto& f : scalar_fields())
    std::visit(
        [&](auto* v) {
          using T = std::remove_pointer_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) *v = g.attr_double(f.name);
          else if constexpr (std::is_same_v<T, bool>) *v = g.attr_int(f.name) != 0;
          else *v = static_cast<T>(g.attr_int(f.name));
        },
        f.ref);
  if (dom_) {
    if (dt_elem_ < -1 || dt_elem_ >= ne0) throw input_error(g.where("") + ": dt_element is out of range");
    dt_elem_ = dt_elem_ >= 0 ? dom_->local_element(dt_elem_) : -1;
  }
  {
    const auto eg = g.open_group("energy");
    for (const auto& t : energy_terms()) energy_.*t.member = eg.attr_double(t.name);
  }
  const long long np = g.attr_int("num_particles");
  if (np < 0) throw input_error(g.where("") + ": num_particles is negative");
  if (!dom_) {
    read_fields(g.open_group("nodes"), node_fields(), nodes_, nn);
    read_fields(g.open_group("elements"), element_fields(), el_);
  } else {
    // Every rank reads the whole tables and keeps its rows.
    read_fields_rows(g.open_group("nodes"), node_fields(), nodes_, static_cast<std::size_t>(nn), dom_->node_row);
    read_fields_rows(g.open_group("elements"), element_fields(), el_, static_cast<std::size_t>(ne0),
                     dom_->element_row);
    for (auto& c : el_.conn) {
      const std::int64_t i = dom_->local_node(c);
      if (i < 0)
        throw input_error(g.where("elements/conn") + ": node " + std::to_string(c) +
                          " is not a node of this rank's elements (the connectivity differs from the mesh's)");
      c = static_cast<std::int32_t>(i);
    }
  }
  const long long nl = static_cast<long long>(nodes_.size());  // this process's nodes
  for (auto c : el_.conn)
    if (c < 0 || c >= nl) throw input_error(g.where("elements/conn") + ": node " + std::to_string(c) + " out of range");
  {
    read_fields(g.open_group("constraints"), constraint_fields(), bc_, kAnyRows);
    const std::size_t m = bc_.node.size();
    if (bc_.nplanes.size() != m || bc_.dir.size() != 9 * m || bc_.prescribed.size() != m || bc_.vpres.size() != 3 * m)
      throw input_error(g.where("constraints") + ": its fields have different row counts");
    for (std::size_t k = 0; k < m; ++k)
      if (bc_.node[k] < 0 || bc_.node[k] >= nn || bc_.nplanes[k] > 3)
        throw input_error(g.where("constraints") + ": row " + std::to_string(k) + " is out of range");
    if (dom_) {  // this rank's constrained nodes, in the same (increasing) order
      NodeConstraints mine;
      for (std::size_t k = 0; k < m; ++k) {
        const std::int64_t i = dom_->local_node(bc_.node[k]);
        if (i < 0) continue;
        mine.node.push_back(static_cast<std::int32_t>(i));
        mine.nplanes.push_back(bc_.nplanes[k]);
        mine.prescribed.push_back(bc_.prescribed[k]);
        mine.dir.insert(mine.dir.end(), bc_.dir.begin() + static_cast<std::ptrdiff_t>(9 * k),
                        bc_.dir.begin() + static_cast<std::ptrdiff_t>(9 * k + 9));
        mine.vpres.insert(mine.vpres.end(), bc_.vpres.begin() + static_cast<std::ptrdiff_t>(3 * k),
                          bc_.vpres.begin() + static_cast<std::ptrdiff_t>(3 * k + 3));
      }
      bc_ = std::move(mine);
    }
    const auto bg = g.open_group("boundaries");
    if (bg.attr_int("count") != static_cast<long long>(setup_.boundaries.size()))
      throw input_error(g.where("boundaries") + ": another number of boundary conditions than the mesh's");
    for (std::size_t k = 0; k < setup_.boundaries.size(); ++k) {
      const auto b = bg.open_group(std::to_string(k));
      BoundaryCondition& bcond = setup_.boundaries[k];
      if (b.attr_string("name") != bcond.name)
        throw input_error(b.where("") + ": is boundary '" + b.attr_string("name") + "', expected '" + bcond.name + "'");
      read_fields(b, boundary_fields(), bcond, kAnyRows);
      for (auto i : bcond.nodes)
        if (i < 0 || i >= nn) throw input_error(b.where("nodes") + ": node " + std::to_string(i) + " out of range");
      if (dom_) {  // this rank's nodes of the set, in the set's order
        std::vector<std::int32_t> mine;
        for (auto row : bcond.nodes) {
          const std::int64_t i = dom_->local_node(row);
          if (i >= 0) mine.push_back(static_cast<std::int32_t>(i));
        }
        bcond.nodes = std::move(mine);
      }
    }
  }
  {
    // The crack state (the face table and the per-face constants are crack_setup's, from the mesh and the scene).
    read_fields(g.open_group("crack"), crack_fields(), crack_, kAnyRows);
    CrackPhase& c = crack_;
    c.scratch = {};  // both rebuilt from the state read (crack_phase.h)
    c.force_scratch = {};
    const std::size_t nf = c.on ? c.table.size() : 0, npf = static_cast<std::size_t>(c.table.npf);
    const std::size_t P = c.pair_face.size();
    const std::size_t nd = c.on ? static_cast<std::size_t>(frag::fracture::spent_per_element(c.insertion, c.type)) : 0;
    bool ok = c.broken.size() == nf && c.damage_spent.size() == nd * el_.size() &&
              c.traction.size() == 3 * nf && P % npf == 0 && c.pair_k.size() == P &&
              c.pair_na.size() == P && c.pair_nb.size() == P && c.pair_open.size() == P && c.pair_area.size() == P &&
              c.pair_t0.size() == 3 * P && c.pair_stiffness.size() == P && c.pair_state.size() == P && c.pair_dissipated.size() == P &&
              c.waiting.size() <= P;
    for (std::size_t k = 0; ok && k < P; ++k)
      ok = c.pair_face[k] >= 0 && static_cast<std::size_t>(c.pair_face[k]) < nf &&
           c.broken[static_cast<std::size_t>(c.pair_face[k])] && c.pair_k[k] < npf && c.pair_na[k] >= 0 &&
           c.pair_na[k] < nn && c.pair_nb[k] >= 0 && c.pair_nb[k] < nn;
    for (std::size_t k = 0; ok && k < c.waiting.size(); ++k)
      ok = c.waiting[k] >= 0 && static_cast<std::size_t>(c.waiting[k]) < P;
    if (!ok) throw input_error(g.where("crack") + ": the crack state does not fit the mesh's face table or nodes");
  }
  if (!dom_) {
    read_fields(g.open_group("element_state"), element_state_fields(), cur_);
  } else {
    read_fields_rows(g.open_group("element_state"), element_state_fields(), cur_, static_cast<std::size_t>(ne0),
                     dom_->element_row);
  }
  particles_ = frag::sph::Particles{};
  read_fields(g.open_group("particles"), particle_fields(), particles_, np);
  particles_.n = static_cast<std::size_t>(np);
  contact_.springs = ContactSprings{};
  read_fields(g.open_group("contact"), contact_spring_fields(), contact_.springs, kAnyRows);
  {
    // the scalars of the step were read above; its arrays now
    frag::sph::axi::AxiWork w;
    read_fields(g.open_group("sph"), sph_work_fields(), w, kAnyRows);
    w.dt_prev = sph_work_.dt_prev;
    w.time = sph_work_.time;
    w.steps = sph_work_.steps;
    w.eta_real = sph_work_.eta_real;
    sph_work_ = std::move(w);
  }
  for (const auto& s : {&contact_.springs.radius, &contact_.springs.gap_offset, &contact_.springs.last_gap,
                        &contact_.springs.stiffness, &contact_.springs.side})
    if (s->size() > particles_.n) throw input_error(g.where("contact") + ": more springs than particles");

  // Derived state (fields.h Level::derived): the other time level, the
  // gradients at x^n, the active elements at each node and the contact's
  // face list (from the element status), the spring energy of the last evaluation.
  // The node-sized scratch and derived arrays at the checkpoint's node count.
  {
    const auto n = static_cast<std::size_t>(nl);
    nodes_.f.assign(3 * n, 0.0);
    if (!nodes_.amass.empty()) nodes_.amass.assign(n, 0.0);
    build_node_element_map(nodes_, el_);
    if (!contact_.node_force.empty()) contact_.node_force.assign(3 * n, 0.0);
  }
  contact_.state.energy = energy_.contact;
  contact_.dirty = true;
  {
    std::vector<std::int64_t> conn(el_.conn.begin(), el_.conn.end());
    std::vector<std::uint8_t> active(el_.size());
    for (std::size_t e = 0; e < el_.size(); ++e) active[e] = el_.status[e] ? 0 : 1;
    active_per_node_ = frag::fracture::active_elements_per_node(nodes_.size(), el_.npe, conn, active);
  }
  next_ = cur_;
  compute_gradients(nodes_, el_);
  nodes_.x_prev = nodes_.x;
  nodes_.v_prev = nodes_.v;
}

}  // namespace frag::solver
