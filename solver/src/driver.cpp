// The solver tool's work: set-up from the scene, the run loop with snapshots,
// histories and checkpoints, and the run file. See solver/driver.h.
#include "solver/driver.h"

#include <hdf5.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <map>
#include <optional>
#include <type_traits>
#include <unordered_map>
#include <variant>

#include "frag/error.h"
#include "frag/exact_sum.h"
#include "frag/h5.h"
#include "frag/output.h"
#include "frag/progress.h"
#include "solver/distributed.h"
#include "solver/tensor6.h"

namespace fs = std::filesystem;

namespace frag::solver {

// ---------------------------------------------------------------------------
// One accepted cycle, as Laghos's time loop takes it: the simulation tries
// the cycle with a step and says whether it failed; on a failure the driver
// rewinds it to the start of the cycle and either converts the tangled
// elements that a distortion criterion catches (the same step again, not
// counted as a retry: a tangle stops the run only where no criterion catches
// it) or halves the step, up to Params::max_retries times.
void advance_cycle(Simulation& sim, double t_stop) {
  const double dt_planned = sim.plan_step(t_stop);
  if (!(dt_planned > 0)) return;
  double dt = dt_planned;
  FailureInfo retried;  // the first failure of this cycle that a halved step got past
  for (int attempt = 0;;) {
    const FailureInfo fi = sim.try_cycle(dt);
    if (!fi.failed()) break;
    if (fi.reason == Failure::jacobian) {
      // Tangled elements that the geometric criteria catch become particles
      // at the start-of-cycle state (found at the try's x^(n+1)).
      // (distributed: each rank its own; every rank converts when some rank has one)
      const std::vector<std::int32_t> tangled = sim.tangled_to_convert(dt);
      if (sim.on_any_rank(!tangled.empty())) {
        sim.reject_cycle();
        sim.convert_tangled(tangled);
        continue;
      }
    }
    sim.reject_cycle();
    if (attempt >= sim.params().max_retries) sim.fail(fi, sim.time() + dt);
    if (!retried.failed()) retried = fi;
    dt *= 0.5;
    ++attempt;
    sim.count_retry();
  }
  sim.finish_cycle(t_stop, dt, dt_planned, retried);
}

// ---------------------------------------------------------------------------
SolverSetup setup_from_scene(const frag::Scene& scene, const frag::Mesh& mesh) {
  const frag::Section& s = scene.section("solver");
  SolverSetup su;
  Params& p = su.params;
  p.end_time = s.number("end_time");
  p.dt_factor = s.number("dt_factor");
  p.dt_growth = s.number("dt_growth");
  p.dt_floor = s.number("dt_floor");
  p.max_energy_error = s.number("max_energy_error");
  p.burn_step = s.number("burn_step");
  p.max_retries = static_cast<int>(s.integer("max_retries"));
  p.hourglass = s.number("hourglass");
  p.hourglass_form = s.string("hourglass_form") == "stiffness" ? HourglassForm::stiffness : HourglassForm::viscous;
  p.q_linear = s.number("q_linear");
  p.q_quadratic = s.number("q_quadratic");
  p.strength = s.boolean("strength");
  p.heating = s.boolean("heating");
  p.rate_floor = s.boolean("rate_floor");
  p.rate_argument = frag::mat::rate_argument_from(s.string("rate_argument"), s.where() + ", key rate_argument");
  p.initiation_point = scene.initiation_point();  // in the mesh's coordinates (2D: (r, z) or (x, y); docs/scene.md)
  p.initiation_time = s.number("initiation_time");
  {
    const frag::Section& ex = scene.section("explosive");
    p.burn_form = frag::mat::burn_form_from(ex.string("burn"), ex.where() + ", key burn");
    p.burn_compression_threshold = ex.number("compression_threshold");
  }

  // [fracture]: damage, Weibull factors, conversion criteria.
  {
    const frag::Section& f = scene.section("fracture");
    FractureParams& fp = p.fracture;
    fp.enabled = f.boolean("enabled");
    fp.convert_on_damage = f.boolean("convert_on_damage");
    fp.max_volume_ratio = f.number("max_volume_ratio");
    fp.min_volume_ratio = f.number("min_volume_ratio");
    fp.max_aspect_ratio = f.number("max_aspect_ratio");
    fp.min_scaled_jacobian = f.number("min_scaled_jacobian");
    fp.min_time_step = f.number("min_time_step");
    fp.failure_pressure = f.number("failure_pressure");
    fp.particle_contact = f.boolean("particle_contact");
    fp.convert_distorted = f.boolean("convert_distorted");
    fp.convert_products = f.boolean("convert_products");
    auto badf = [&](const std::string& key, const std::string& what) {
      return input_error(f.where() + ", key " + key + ": " + what);
    };
    if (fp.max_volume_ratio > 0 && fp.max_volume_ratio <= 1) throw badf("max_volume_ratio", "must be > 1 (or 0: off)");
    if (fp.max_aspect_ratio > 0 && fp.max_aspect_ratio <= 1) throw badf("max_aspect_ratio", "must be > 1 (or 0: off)");
    const std::string& motion = f.string("particle_motion");
    if (motion == "sph") fp.particle_motion = ParticleMotion::sph;
    else if (motion == "ballistic") fp.particle_motion = ParticleMotion::ballistic;
    else throw badf("particle_motion", "is \"" + motion + "\", expected \"sph\" or \"ballistic\"");
    const std::string& distorted = f.string("distorted_solids");
    if (distorted == "erode") fp.erode_distorted_solids = true;
    else if (distorted != "particles")
      throw badf("distorted_solids", "is \"" + distorted + "\", expected \"particles\" or \"erode\"");
    if (fp.erode_distorted_solids && mesh.domain == frag::MeshDomain::axisymmetric)
      throw badf("distorted_solids", "\"erode\" needs hexahedra or plane-strain quadrilaterals (an axisymmetric "
                                     "node's inertia is its elements' area masses, which an eroded element no "
                                     "longer has); use \"particles\"");
    su.weibull = f.boolean("weibull");
    su.weibull_params.shape = f.number("weibull_shape");
    su.weibull_params.scale = f.number("weibull_scale");
    su.weibull_params.cutoff = f.number("weibull_cutoff");
    su.weibull_params.volume_scaling = f.boolean("weibull_volume_scaling");
    su.weibull_params.reference_volume = f.number("weibull_reference_volume");
    su.seed = static_cast<std::uint64_t>(scene.seed());
    // Cracks along faces: the flaws are on the faces, the element factors are 1.
    const std::string& mode = f.string("mode");
    if (mode == "faces") fp.mode = FractureMode::faces;
    else if (mode != "conversion") throw badf("mode", "is \"" + mode + "\", expected \"conversion\" or \"faces\"");
    if (fp.mode == FractureMode::faces) {
      CrackParams& cp = fp.crack;
      cp.fracture_energy = f.number("fracture_energy");
      cp.toughness = scene.section("subgrid").number("fracture_toughness");
      cp.shear_weight = f.number("shear_weight");
      cp.min_normal_traction = f.number("min_normal_traction");
      cp.one_face_per_element = f.boolean("one_face_per_element");
      cp.most_normal_only = f.boolean("most_normal_only");
      cp.require_plastic_flow = f.boolean("require_plastic_flow");
      cp.damage_per_crack = f.boolean("damage_per_crack");
      cp.damage_per_direction = f.boolean("damage_per_direction");
      cp.penalty_factor = f.number("closing_penalty");
      cp.face_weibull = su.weibull;
      cp.face_weibull_params.weibull = su.weibull_params;
      cp.face_weibull_params.reference_area = f.number("face_reference_area");
      cp.flaw_correlation_length = f.number("flaw_correlation_length");
      cp.nucleation_spacing = f.number("nucleation_spacing");
      cp.compressive_growth = f.boolean("compressive_growth");
      su.weibull = false;
      if (!(cp.fracture_energy >= 0)) throw badf("fracture_energy", "must be >= 0 (0: from the fracture toughness)");
      if (!(cp.shear_weight >= 0)) throw badf("shear_weight", "must be >= 0");
      if (!(cp.min_normal_traction >= 0)) throw badf("min_normal_traction", "must be >= 0");
      if (!(cp.penalty_factor >= 0 && cp.penalty_factor <= 2)) throw badf("closing_penalty", "must lie in [0, 2]");
      if (!(cp.face_weibull_params.reference_area > 0)) throw badf("face_reference_area", "must be > 0");
      if (!(cp.toughness > 0) && !(cp.fracture_energy > 0))
        throw input_error(scene.section("subgrid").where() + ", key fracture_toughness: must be > 0 for G_c");
    }
  }

  for (const auto& name : mesh.materials) {
    if (!scene.materials().has(name))
      throw input_error("mesh material '" + name + "' is not in the scene's materials library (" +
                        scene.materials().source() + ")");
    su.models.push_back(make_material_model(scene.materials().get(name), p));
  }

  // boundary_<i>: the scene's i-th [[boundary]], which holds a wall's friction and a prescribed velocity.
  auto scene_boundary = [&](const frag::NodeSet& ns) -> const frag::Boundary& {
    const auto& list = scene.boundaries();
    std::size_t i = list.size();
    if (ns.name.rfind("boundary_", 0) == 0) i = static_cast<std::size_t>(std::atoll(ns.name.c_str() + 9));
    if (i >= list.size() || list[i].kind != ns.kind)
      throw input_error("mesh node set '" + ns.name + "' (kind " + ns.kind + ") matches no [[boundary]] of kind " +
                        ns.kind + " in " + scene.source());
    return list[i];
  };
  for (const auto& ns : mesh.nodesets) {
    BoundaryCondition b;
    b.name = ns.name;
    if (ns.kind == "symmetry" || ns.kind == "rigid_wall") {
      b.kind = ns.kind == "symmetry" ? BcKind::symmetry : BcKind::rigid_wall;
      b.normal = ns.normal;
      const double n2 = b.normal[0] * b.normal[0] + b.normal[1] * b.normal[1] + b.normal[2] * b.normal[2];
      if (!(n2 > 0.5 && n2 < 1.5))
        throw input_error("mesh node set '" + ns.name + "' (kind " + ns.kind + ") has no unit normal");
      if (b.kind == BcKind::rigid_wall) b.friction = scene_boundary(ns).friction;
    } else if (ns.kind == "velocity") {
      b.kind = BcKind::velocity;
      b.velocity = scene_boundary(ns).velocity;
    } else if (ns.kind == "axis" && mesh.domain == frag::MeshDomain::axisymmetric) {
      b.kind = BcKind::symmetry;  // nodes on the axis: radial velocity 0 (and particles mirrored there)
      b.normal = {-1, 0, 0};
    } else {
      continue;  // surface, probe, (plane strain) axis: no constraint
    }
    for (auto i : ns.nodes) b.nodes.push_back(static_cast<std::int32_t>(i));
    su.boundaries.push_back(std::move(b));
  }
  return su;
}

OutputPlan output_plan(const frag::Scene& scene) {
  const frag::Section& s = scene.section("solver");
  OutputPlan o;
  o.end_time = s.number("end_time");
  for (double t : s.number_list("output_times")) {
    if (!(t >= 0) || t > o.end_time)
      throw input_error(s.where() + ", key output_times: " + std::to_string(t) + " s is not within [0, end_time]");
    if (t < o.end_time) o.times.push_back(t);
  }
  std::sort(o.times.begin(), o.times.end());
  o.times.erase(std::unique(o.times.begin(), o.times.end()), o.times.end());
  o.times.push_back(o.end_time);
  // The element fields a snapshot can have: those of the field tables
  // (fields.h) and the two derived from the state (density, von_mises).
  std::vector<std::string> known{"density", "von_mises"};
  for (const auto& f : element_fields())
    if (f.snapshot && std::string(f.snapshot) != "status") known.push_back(f.snapshot);
  for (const auto& f : element_state_fields())
    if (f.snapshot) known.push_back(f.snapshot);
  for (const auto& f : s.string_list("output_fields")) {
    if (std::find(known.begin(), known.end(), f) == known.end()) {
      std::string all;
      for (const auto& k : known) all += (all.empty() ? "" : ", ") + k;
      throw input_error(s.where() + ", key output_fields: unknown field '" + f + "' (expected one of " + all + ")");
    }
    o.fields.push_back(f);
  }
  // With fracture on, every snapshot has the element criterion, damage and
  // fracture-strain factor (issue #4), also shown in the XDMF.
  if (scene.section("fracture").boolean("enabled"))
    for (const char* f : {"criterion", "damage", "fracture_factor"})
      if (std::find(o.fields.begin(), o.fields.end(), f) == o.fields.end()) o.fields.push_back(f);
  o.checkpoint_interval = s.number("checkpoint_interval");
  o.history_interval = s.integer("history_interval");
  return o;
}

std::vector<ProbeRing> probe_rings(const frag::Mesh& mesh) {
  std::vector<ProbeRing> r;
  for (const auto& ns : mesh.nodesets)
    if (ns.kind == "probe") {
      ProbeRing p;
      p.name = ns.name;
      p.axisymmetric = mesh.domain == frag::MeshDomain::axisymmetric;
      for (auto i : ns.nodes) p.nodes.push_back(static_cast<std::int32_t>(i));
      r.push_back(std::move(p));
    }
  return r;
}

// ---------------------------------------------------------------------------
// Columns: time, dt, cycle, the energy terms that have a history column
// (fields.h energy_terms, in its order), then the probes.
History::History(std::vector<ProbeRing> probes, const Domain* domain) : probes_(std::move(probes)), domain_(domain) {
  for (auto& p : probes_) {
    probe_count_.push_back(p.nodes.size());
    if (!domain_) continue;
    std::vector<std::int32_t> mine;  // this rank's owned nodes of the ring, local indices
    for (auto row : p.nodes) {
      const std::int64_t i = domain_->local_node(row);
      if (i >= 0 && domain_->node_owned[static_cast<std::size_t>(i)]) mine.push_back(static_cast<std::int32_t>(i));
    }
    p.nodes = std::move(mine);
  }
  for (const auto& [n, u] : {std::pair{"time", "s"}, {"dt", "s"}, {"cycle", "count"}}) cols_.push_back({n, u, {}});
  for (const auto& t : energy_terms())
    if (t.history) cols_.push_back({t.history, t.unit, {}});
  for (const auto& p : probes_) {
    cols_.push_back({p.name + "_radius", "m", {}});
    cols_.push_back({p.name + "_velocity", "m/s", {}});
  }
}

void History::record(const Simulation& sim) {
  const Energy& e = sim.energy();
  std::size_t c = 0;
  for (double v : {sim.time(), sim.dt_last(), static_cast<double>(sim.cycle())}) cols_[c++].values.push_back(v);
  for (const auto& t : energy_terms())
    if (t.history) cols_[c++].values.push_back(e.*t.member);
  const auto& x = sim.nodes().x;
  const auto& v = sim.nodes().v;
  std::vector<frag::ExactSum> sums(2 * probes_.size());  // radius and radial velocity of each ring
  for (std::size_t k = 0; k < probes_.size(); ++k) {
    const ProbeRing& p = probes_[k];
    frag::ExactSum &r = sums[2 * k], &vr = sums[2 * k + 1];  // the same in any node order (frag/exact_sum.h)
    for (auto i : p.nodes) {
      const double px = x[3 * i], py = p.axisymmetric ? 0.0 : x[3 * i + 1];  // axisymmetric: x is r
      const double ri = std::sqrt(px * px + py * py);
      r.add(ri);
      vr.add(ri > 0 ? (px * v[3 * i] + py * v[3 * i + 1]) / ri : 0.0);
    }
  }
  if (domain_ && !sums.empty()) domain_->sum(sums);
  for (std::size_t k = 0; k < probes_.size(); ++k) {
    const double n = probe_count_[k] == 0 ? 1.0 : static_cast<double>(probe_count_[k]);
    cols_[c++].values.push_back(sums[2 * k].value() / n);
    cols_[c++].values.push_back(sums[2 * k + 1].value() / n);
  }
  last_cycle_ = sim.cycle();
}

std::vector<frag::HistoryColumn> History::columns() const { return cols_; }

void History::restore(const std::vector<frag::HistoryColumn>& cols) {
  for (auto& mine : cols_) {
    auto it = std::find_if(cols.begin(), cols.end(), [&](const auto& c) { return c.name == mine.name; });
    if (it == cols.end()) throw input_error("checkpoint: time history column '" + mine.name + "' missing");
    mine.values = it->values;
  }
  const auto& cyc = cols_[2].values;
  last_cycle_ = cyc.empty() ? -1 : static_cast<long long>(cyc.back());
}

// ---------------------------------------------------------------------------
frag::Snapshot make_snapshot(const Simulation& sim, const std::vector<std::string>& fields) {
  frag::Snapshot s;
  s.time = sim.time();
  s.cycle = sim.cycle();
  s.x = sim.nodes().x;
  s.v = sim.nodes().v;  // v^(n+1/2), the velocity of the last half step
  const std::size_t ne = sim.elements().size();
  const ElementState& st = sim.state();
  // The fields written as they are (fields.h, the tables' snapshot column);
  // with fracture on, criterion, damage and factors are always written.
  auto wanted = [&](const char* name) {
    const std::string n(name);
    if (n == "status") return true;
    if (sim.params().fracture.enabled && (n == "criterion" || n == "damage" || n == "fracture_factor")) return true;
    if (sim.params().fracture.converts() && n == "criterion") return true;
    return std::find(fields.begin(), fields.end(), n) != fields.end();
  };
  auto copy = [&](const auto& table, const auto& from) {
    for (const auto& f : table) {
      if (!f.snapshot || !wanted(f.snapshot)) continue;
      std::visit(
          [&](auto* dst, auto* src) {
            if constexpr (std::is_same_v<decltype(*dst), decltype(*src)>) *dst = *src;
            else throw Error(ExitCode::internal, std::string("snapshot field '") + f.snapshot + "': type differs");
          },
          f.snapshot_ref(s), f.ref(const_cast<std::remove_cvref_t<decltype(from)>&>(from)));
    }
  };
  copy(element_fields(), sim.elements());
  copy(element_state_fields(), st);
  // ... and those derived from the state.
  for (const auto& f : fields) {
    if (f == "density") {
      s.density.resize(ne);
      for (std::size_t e = 0; e < ne; ++e) s.density[e] = sim.elements().mass[e] / st.vol[e];
    }
    if (f == "von_mises") {
      s.von_mises.resize(ne);
      for (std::size_t e = 0; e < ne; ++e) s.von_mises[e] = frag::mat::von_mises6(&st.s[6 * e]);
    }
  }
  // Erosion: the mass each element carries now (its own and its corners'
  // carried shares), for fragfind's fragment masses.
  if (const auto& cm = sim.elements().carried; !cm.empty()) {
    const std::size_t npe = static_cast<std::size_t>(sim.elements().npe);
    s.mass.resize(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      double m = sim.elements().mass[e];
      for (std::size_t a = 0; a < npe; ++a) m += cm[npe * e + a];
      s.mass[e] = m;
    }
  }
  // Particles: the converted elements (positions and velocities at t^(n+1)).
  const frag::sph::Particles& pp = sim.particles();
  // global element id -> row of /mesh/elements (distributed: of this rank's
  // elements; gather_snapshot takes each particle's row from the rank that has it)
  std::unordered_map<std::int64_t, std::int64_t> row;
  const Domain* dom = sim.domain();
  if (pp.n > 0)
    for (std::size_t e = 0; e < ne; ++e)
      row.emplace(sim.elements().id[e], dom ? dom->element_row[e] : static_cast<std::int64_t>(e));
  frag::Particles& P = s.particles;
  P.resize(pp.n);
  for (std::size_t i = 0; i < pp.n; ++i) {
    for (int k = 0; k < 3; ++k) {
      P.x[3 * i + k] = pp.position[3 * i + k];
      P.v[3 * i + k] = pp.velocity[3 * i + k];
    }
    P.mass[i] = pp.mass[i];
    P.volume[i] = pp.volume[i];
    P.material[i] = pp.material[i];
    P.internal_energy[i] = pp.mass[i] * pp.internal_energy[i];
    for (int k = 0; k < 6; ++k) P.stress[6 * i + k] = pp.stress_dev[6 * i + k] - (k < 3 ? pp.pressure[i] : 0.0);
    P.damage[i] = pp.history.damage[i];
    P.conversion_time[i] = pp.conversion_time[i];
    for (int k = 0; k < 6; ++k) P.conversion_strain_rate[6 * i + k] = pp.conversion_strain_rate[6 * i + k];
    const auto it = row.find(pp.source_element[i]);
    P.source_element[i] = it == row.end() ? -1 : it->second;
    P.relative_kinetic_energy[i] = pp.relative_kinetic_energy[i];
    P.criterion[i] = static_cast<std::uint8_t>(pp.criterion[i] < 0 ? 0 : pp.criterion[i]);
  }
  s.has_particles = true;
  // Faces mode: once cracks have split nodes, the snapshot carries its own
  // node ids and connectivity (docs/formats.md), and the open crack faces.
  const CrackPhase& cr = sim.crack();
  if (cr.on && cr.nodes_added > 0) {
    s.node_id = sim.nodes().id;
    s.conn.assign(sim.elements().conn.begin(), sim.elements().conn.end());
  }
  if (cr.on)
    for (std::size_t k = 0; k < cr.pair_face.size(); ++k)
      if (cr.pair_open[k]) {
        s.crack_face.push_back(cr.table.id[static_cast<std::size_t>(cr.pair_face[k])]);
        s.crack_opening.push_back(frag::fracture::cohesive_opening_ratio(cr.pair_state[k]));
      }
  return s;
}

// ---------------------------------------------------------------------------
namespace {

// The checkpoint file (docs/formats.md, Checkpoint). Version 2: the field
// tables of fields.h (version 1 packed the particles in one table of doubles).
// Version 3: the node ids, the connectivity, the constraints, the boundary
// node sets and the crack state too (faces mode: cracks change them).
// Version 4: the cohesive state's k_max. Version 5: each pair's dissipated
// energy (the law acts on the crack's current area). Version 6: the stable
// estimates of the last cycles (dt_window_0 .. dt_window_7), which set the step.
// Version 7: the eroded elements' energy (energy term eroded) and the mass they
// left at their neighbours' corners (elements/carried; distorted_solids = "erode").
constexpr const char* kCheckpointSchema = "frag.solver_checkpoint";
constexpr int kCheckpointVersion = 7;

std::string snapshot_part(const std::string& work, std::size_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "snapshot_%06zu.h5", k);
  return (fs::path(work) / b).string();
}

std::string xdmf_path(const std::string& output) {
  return frag::side_file_path(output, "", ".xmf");
}

// Distributed: a collective (the state gathered to rank 0, which writes the
// file as one process would); io is rank 0.
void write_checkpoint_file(const std::string& path, const Simulation& sim, const History& hist,
                           std::size_t next_snapshot, double next_checkpoint, const std::string& input_sha,
                           const frag::Scene& scene, bool io) {
  if (!io) {
    sim.write_checkpoint(nullptr);
    return;
  }
  frag::AtomicOutput out(path, true, {}, frag::AtomicOutput::Lock::no);  // the work folder is locked with the output
  {
    auto f = frag::h5::File::create(out.temp_path());
    f.set_schema(kCheckpointSchema, kCheckpointVersion);
    f.set_attr("next_snapshot", static_cast<long long>(next_snapshot));
    f.set_attr("next_checkpoint", next_checkpoint);
    f.set_attr("input_sha256", input_sha);
    f.set_attr("scene_text", scene.text());
    f.set_attr("scene_source", scene.source());
    sim.write_checkpoint(f.create_group("checkpoint"));
    frag::write_run_history(f, hist.columns());
    f.close();
  }
  out.commit();
}

// The work folder's header.h5: /mesh, written once before the solver takes
// the mesh over; the snapshot parts and the run file copy it from there.
std::string header_part(const std::string& work) { return (fs::path(work) / "header.h5").string(); }

void write_header_part(const std::string& path, const frag::Mesh& mesh) {
  frag::AtomicOutput out(path, true, {}, frag::AtomicOutput::Lock::no);
  {
    auto f = frag::h5::File::create(out.temp_path());
    frag::write_run_header(f, mesh, nullptr);
    f.close();
  }
  out.commit();
}

void write_snapshot_part(const std::string& path, const std::string& header, const frag::Snapshot& s) {
  frag::AtomicOutput out(path, true, {}, frag::AtomicOutput::Lock::no);
  {
    auto f = frag::h5::File::create(out.temp_path());
    frag::write_run_header(f, frag::h5::File::open_read(header), nullptr);
    frag::append_snapshot(f, s);
    f.close();
  }
  out.commit();
}

// What the XDMF text needs of the mesh (the solver holds the rest).
struct MeshShape {
  std::size_t num_nodes = 0, num_elements = 0;
  frag::ElementType type = frag::ElementType::hex8;
};

// The XDMF of a run: per snapshot the mesh with its fields and, where the
// snapshot has particles (num_particles[k] > 0), the particles as a point set
// beside it (one spatial collection per time).
std::string xdmf_for(const std::string& h5_name, const MeshShape& mesh, const std::vector<frag::SnapshotInfo>& snaps,
                     const std::vector<std::string>& fields, const std::vector<long long>& num_particles,
                     const std::vector<long long>& split_nodes = {}) {
  std::vector<frag::XdmfGrid> grids;
  for (const auto& si : snaps) {
    char k[32];
    std::snprintf(k, sizeof k, "%06zu", si.index);
    const std::string base = std::string("/snapshots/") + k;
    frag::XdmfGrid g;
    char name[64];
    std::snprintf(name, sizeof name, "t = %.6g us", si.time * 1e6);
    g.name = name;
    g.time = si.time;
    g.geometry_path = base + "/nodes/position";
    g.topology_path = "/mesh/elements/connectivity";
    g.num_nodes = mesh.num_nodes;
    if (si.index < split_nodes.size() && split_nodes[si.index] > 0) {  // faces mode: the snapshot's own mesh
      g.topology_path = base + "/elements/connectivity";
      g.num_nodes = static_cast<std::size_t>(split_nodes[si.index]);
    }
    g.num_elements = mesh.num_elements;
    g.type = mesh.type;
    g.fields.push_back({"velocity", base + "/nodes/velocity", true, 3, "Float", 8});
    g.fields.push_back({"part", "/mesh/elements/part", false, 1, "Int", 4});
    g.fields.push_back({"status", base + "/elements/status", false, 1, "UChar", 1});
    for (const auto& f : fields) {
      if (f == "criterion") {
        g.fields.push_back({f, base + "/elements/" + f, false, 1, "UChar", 1});
        continue;
      }
      g.fields.push_back({f, base + "/elements/" + f, false, f == "strain_rate" ? 6u : 1u, "Float", 8});
    }
    const long long np = si.index < num_particles.size() ? num_particles[si.index] : 0;
    if (np > 0) {
      frag::XdmfGrid pg;
      pg.name = "particles";
      pg.time = si.time;
      pg.points = true;
      const std::string pb = base + "/particles/";
      pg.geometry_path = pb + "position";
      pg.num_nodes = pg.num_elements = static_cast<std::size_t>(np);
      pg.fields = {{"velocity", pb + "velocity", true, 3, "Float", 8},
                   {"mass", pb + "mass", true, 1, "Float", 8},
                   {"volume", pb + "volume", true, 1, "Float", 8},
                   {"material", pb + "material", true, 1, "Int", 4},
                   {"internal_energy", pb + "internal_energy", true, 1, "Float", 8},
                   {"stress", pb + "stress", true, 6, "Float", 8},
                   {"damage", pb + "damage", true, 1, "Float", 8},
                   {"conversion_time", pb + "conversion_time", true, 1, "Float", 8},
                   {"criterion", pb + "criterion", true, 1, "UChar", 1}};
      g.beside.push_back(std::move(pg));
    }
    grids.push_back(std::move(g));
  }
  return frag::xdmf_text(h5_name, grids);
}

// The scene of a restart against the checkpoint's (restart_changeable_keys).
void check_restart_scene(const frag::h5::File& f, const std::string& ckpt, const frag::Scene& scene) {
  const frag::Scene was = frag::Scene::parse(f.attr_string("scene_text"), f.attr_string("scene_source"));
  const auto& ok = restart_changeable_keys();
  std::string refused;
  for (const auto& k : frag::scene_differences(was, scene))
    if (std::find(ok.begin(), ok.end(), k) == ok.end()) refused += (refused.empty() ? "" : ", ") + k;
  const std::string W = "--restart: scene '" + scene.source() + "'";
  if (!refused.empty()) {
    std::string allowed;
    for (const auto& k : ok) allowed += (allowed.empty() ? "" : ", ") + k;
    throw input_error(W + " differs from the scene of checkpoint '" + ckpt + "' ('" + was.source() + "') in " +
                      refused + "; a restart may change only " + allowed + " (docs/tools.md)");
  }
  const double t = f.open_group("checkpoint").attr_double("time");
  const auto done = static_cast<std::size_t>(f.attr_int("next_snapshot"));
  const OutputPlan before = output_plan(was), now = output_plan(scene);
  char at[64], end[64];
  std::snprintf(at, sizeof at, "%.9g us", t * 1e6);
  std::snprintf(end, sizeof end, "%.9g us", now.end_time * 1e6);
  if (!(now.end_time > t))
    throw input_error(W + ", [solver] end_time: " + end + " is not after the time of checkpoint '" + ckpt + "' (" +
                      at + ")");
  bool same = now.times.size() > done && now.times[done] > t;
  for (std::size_t k = 0; same && k < done; ++k) same = now.times[k] == before.times.at(k);
  if (!same)
    throw input_error(W + ", [solver] output_times: the output times up to the time of checkpoint '" + ckpt + "' (" +
                      at + ") must stay as they were (" + std::to_string(done) + " snapshots are written)");
}

}  // namespace

const std::vector<std::string>& restart_changeable_keys() {
  static const std::vector<std::string> k{"[solver] end_time", "[solver] output_times", "[solver] checkpoint_interval"};
  return k;
}

RunSummary run(frag::Mesh mesh, const frag::Scene& scene, const frag::RunRecord& rec, const RunOptions& opt) {
  const double wall0 = omp_get_wtime();
  const OutputPlan plan = output_plan(scene);
  // A distributed run refuses what it does not do yet before any work.
  if (opt.distribute) check_distributable(scene, mesh);
  // 1. The output is checked now (exists without --force, is the input) so
  //    that a long run does not end in a refusal. Distributed: rank 0 does
  //    all file output, after the partition (a refusal there ends the run,
  //    solver/main.cpp); the others only compute.
  std::shared_ptr<const Domain> dom;
  if (opt.distribute) dom = opt.distribute(mesh);
  const bool io = !dom || dom->root();
  std::optional<frag::AtomicOutput> out;
  if (io) {
    out.emplace(opt.output, opt.force, std::vector<std::string>{opt.input});
    frag::check_side_file(xdmf_path(opt.output), opt.output, opt.force || opt.restart, {opt.input});
  }
  const std::string work = frag::beside_path(opt.output, ".work");
  const std::string ckpt = (fs::path(work) / "checkpoint.h5").string();
  const std::string input_sha = opt.input.empty() || !io ? std::string() : frag::sha256_file(opt.input);

  // 2. Set-up (the mesh's header kept in the work folder, the mesh then handed
  //    to the solver), or the state of the last checkpoint. Distributed: the
  //    solver gets the rank's local mesh (distributed.h); the header and the
  //    probes are the whole mesh's.
  frag::Mesh local;
  if (dom) local = local_mesh(mesh, *dom);
  SolverSetup setup = setup_from_scene(scene, dom ? local : mesh);
  setup.domain = dom;
  if (dom) {  // the boundaries' first nodes in the whole mesh (a rigid wall's point), the same on every rank
    const SolverSetup whole = setup_from_scene(scene, mesh);
    if (whole.boundaries.size() != setup.boundaries.size())
      throw Error(ExitCode::internal, "solver: the local mesh has other boundary conditions than the whole mesh");
    for (const auto& b : whole.boundaries) {
      SolverSetup::BoundaryAnchor a;
      a.any = !b.nodes.empty();
      if (a.any)
        for (std::size_t c = 0; c < 3; ++c) a.first[c] = mesh.x[3 * static_cast<std::size_t>(b.nodes.front()) + c];
      if (dom->root()) a.rows = b.nodes;  // the checkpoint's node set (Simulation::write_checkpoint)
      setup.boundary_anchors.push_back(std::move(a));
    }
  }
  History hist(probe_rings(mesh), dom.get());
  const MeshShape shape{mesh.num_nodes(), mesh.num_elements(), mesh.type};
  const std::string header = header_part(work);
  std::error_code ec;
  if (io && opt.restart) {
    if (!fs::exists(ckpt, ec))
      throw input_error("--restart: no checkpoint '" + ckpt + "' (the scene's checkpoint_interval must be > 0)");
    auto f = frag::h5::File::open_read(ckpt);
    f.check_schema(kCheckpointSchema, kCheckpointVersion);
    check_restart_scene(f, ckpt, scene);  // before the set-up: a refused restart costs nothing
  } else if (io) {
    if (fs::exists(work, ec)) {
      if (!opt.force) {
        std::string how;
        if (fs::exists(ckpt, ec)) {
          std::string at;
          try {
            char b[64];
            std::snprintf(b, sizeof b, " (t = %.6g us)",
                          frag::h5::File::open_read(ckpt).open_group("checkpoint").attr_double("time") * 1e6);
            at = b;
          } catch (const frag::Error&) {
          }
          how = "to go on from its last checkpoint '" + ckpt + "'" + at +
                ", run the same command with --restart; to start over, run it with --force (which removes the folder)";
        } else {
          how = "it holds no checkpoint, so it cannot be resumed ([solver] checkpoint_interval makes them); to start "
                "over, run the same command with --force (which removes the folder)";
        }
        throw output_error("work folder '" + work + "' exists (an interrupted run? one killed, or ended by an "
                           "error such as a numerical failure): " + how);
      }
      fs::remove_all(work, ec);
    }
    fs::create_directories(work, ec);
    if (ec) throw output_error("cannot create the work folder '" + work + "': " + ec.message());
  }
  if (io) write_header_part(header, mesh);
  if (dom) mesh = frag::Mesh{};  // the whole mesh is not needed any more
  // A mesh the solver refuses leaves no work folder behind (a fresh run only).
  const auto sim_ptr = [&] {
    try {
      return std::make_unique<Simulation>(dom ? std::move(local) : std::move(mesh), std::move(setup));
    } catch (...) {
      if (io && !opt.restart) fs::remove_all(work, ec);
      throw;
    }
  }();
  Simulation& sim = *sim_ptr;
  // A snapshot part: distributed, gathered to rank 0 (a collective), which writes it.
  auto write_snapshot = [&](std::size_t k) {
    if (!dom) {
      write_snapshot_part(snapshot_part(work, k), header, make_snapshot(sim, plan.fields));
      return;
    }
    const frag::Snapshot s = gather_snapshot(make_snapshot(sim, plan.fields), *dom);
    if (io) write_snapshot_part(snapshot_part(work, k), header, s);
  };
  if (sim.crack().on) {
    const CrackPhase& cr = sim.crack();
    char line[512];
    double A = 0;
    for (const auto& mm : sim.models())
      if (mm.damage.enabled && mm.mat.shear_modulus > 0) {
        A = mm.mat.jc_A;
        break;
      }
    const double Gc = cr.cohesive.fracture_energy;
    std::snprintf(line, sizeof line,
                  "solver: cracks along faces: %zu interior faces, G_c = %.4g J/m^2, E' = %.4g GPa; cohesive zone "
                  "length (pi/8) E' G_c / sigma_c^2 = %.3g mm at sigma_c = jc_A = %.4g MPa",
                  cr.table.size(), Gc, cr.elastic.plane_strain_young() * 1e-9,
                  A > 0 && cr.elastic.young > 0 ? 1e3 * frag::fracture::cohesive_zone_length(cr.elastic, Gc, A) : 0.0,
                  A * 1e-6);
    frag::info(line);
  }
  std::size_t next_snap = 0;
  double next_ckpt = plan.checkpoint_interval > 0 ? plan.checkpoint_interval : std::numeric_limits<double>::infinity();
  if (opt.restart) {
    auto f = frag::h5::File::open_read(ckpt);
    f.check_schema(kCheckpointSchema, kCheckpointVersion);
    if (io && f.attr_string("input_sha256") != input_sha)
      throw input_error("--restart: checkpoint '" + ckpt + "' was made from another input than '" + opt.input + "'");
    sim.read_checkpoint(f.open_group("checkpoint"));
    hist.restore(frag::read_run_history(f));
    next_snap = static_cast<std::size_t>(f.attr_int("next_snapshot"));
    next_ckpt = f.attr_double("next_checkpoint");
    // A changed checkpoint_interval (restart_changeable_keys): its first
    // multiple after the checkpoint's time, as the run would have it.
    if (plan.checkpoint_interval !=
        output_plan(frag::Scene::parse(f.attr_string("scene_text"), f.attr_string("scene_source"))).checkpoint_interval) {
      next_ckpt = std::numeric_limits<double>::infinity();
      if (plan.checkpoint_interval > 0)
        for (next_ckpt = plan.checkpoint_interval; next_ckpt <= sim.time();) next_ckpt += plan.checkpoint_interval;
    }
    for (std::size_t k = 0; io && k < next_snap; ++k)
      if (!fs::exists(snapshot_part(work, k), ec))
        throw input_error("--restart: snapshot '" + snapshot_part(work, k) + "' of the checkpoint is missing");
    frag::info("solver: resumed from '" + ckpt + "' at t = " + std::to_string(sim.time() * 1e6) + " us, cycle " +
               std::to_string(sim.cycle()));
  } else {
    hist.record(sim);
    while (next_snap < plan.times.size() && plan.times[next_snap] <= sim.time()) {
      write_snapshot(next_snap);
      ++next_snap;
    }
  }

  // Where the cycles' wall time went (printed also with --quiet, like the
  // summary), at the end and where --stop-at stops the run.
  auto print_phases = [&] {
    const PhaseTimes& ph = sim.phase_times();
    const double T = ph.total() > 0 ? ph.total() : 1.0;
    std::printf("solver: phases [s wall, %% of %.1f s]: forces %.1f (%.0f), assembly %.1f (%.0f), nodes %.1f (%.0f), "
                "kinematics %.1f (%.0f), materials %.1f (%.0f), particles and contact %.1f (%.0f), conversion %.1f "
                "(%.0f), step %.1f (%.0f), energy %.1f (%.0f), cracks %.1f (%.0f)\n",
                ph.total(), ph.forces, 100 * ph.forces / T, ph.assemble, 100 * ph.assemble / T, ph.nodes,
                100 * ph.nodes / T, ph.kinematics, 100 * ph.kinematics / T, ph.materials, 100 * ph.materials / T,
                ph.particles, 100 * ph.particles / T, ph.conversion, 100 * ph.conversion / T, ph.dt, 100 * ph.dt / T,
                ph.energy, 100 * ph.energy / T, ph.cracks, 100 * ph.cracks / T);
  };
  // 3. The run.
  RunSummary sum;
  frag::Progress progress("solver", plan.end_time, opt.quiet || !io);
  std::size_t kept_checkpoints = 0;  // RunOptions::keep_checkpoints
  while (sim.time() < plan.end_time) {
    const double target = next_snap < plan.times.size() ? plan.times[next_snap] : plan.end_time;
    try {
      const double c0 = omp_get_wtime();
      advance_cycle(sim, target);
      sum.cycle_seconds += omp_get_wtime() - c0;
      ++sum.cycles_timed;
    } catch (const frag::Error& e) {
      if (e.code() != frag::ExitCode::numerical) throw;
      throw frag::Error(e.code(), std::string(e.what()) + "\n(the work folder '" + work +
                                      "' is kept: start over with --force once the scene or mesh is changed" +
                                      (fs::exists(ckpt, ec) ? std::string(", or go on from its last checkpoint with "
                                                                          "--restart, e.g. with an earlier end_time")
                                                            : std::string()) +
                                      ")");
    }
    if (sim.cycle() % plan.history_interval == 0) hist.record(sim);
    while (next_snap < plan.times.size() && plan.times[next_snap] <= sim.time()) {
      write_snapshot(next_snap);
      ++next_snap;
    }
    const bool stop = opt.stop_after >= 0 && sim.time() >= opt.stop_after;
    if ((sim.time() >= next_ckpt || (stop && opt.checkpoint_at_stop)) && sim.time() < plan.end_time) {
      while (next_ckpt <= sim.time()) next_ckpt += plan.checkpoint_interval;
      write_checkpoint_file(ckpt, sim, hist, next_snap, next_ckpt, input_sha, scene, io);
      if (io && !opt.keep_checkpoints.empty()) {
        const fs::path kept = fs::path(opt.keep_checkpoints) / std::to_string(kept_checkpoints++);
        fs::create_directories(kept.parent_path(), ec);
        fs::remove_all(kept, ec);
        fs::copy(work, kept, fs::copy_options::recursive, ec);
        if (ec) throw output_error("cannot copy the work folder to '" + kept.string() + "': " + ec.message());
      }
    }
    char note[96];
    std::snprintf(note, sizeof note, "cycle %lld, dt %.3g ns, energy error %.2e", sim.cycle(), sim.dt_last() * 1e9,
                  sim.energy().error);
    progress.update(sim.time(), note);
    if (stop) {
      if (io) print_phases();
      sum.stopped = true;
      sum.cycles = sim.cycle();
      sum.time = sim.time();
      return sum;  // as if killed: the work folder stays, the output is not written
    }
  }
  if (hist.last_cycle() != sim.cycle()) hist.record(sim);
  progress.finish();
  if (io) print_phases();  // rank 0 speaks for the run
  if (sim.crack().on) {
    const CrackPhase& cr = sim.crack();
    char line[768];
    const double s0 = cr.first_sigma_c;
    std::snprintf(line, sizeof line,
                  "solver: cracks along faces: %zu faces broken, %zu nodes added, %zu node pairs open; cohesive "
                  "dissipated %.4g J; first insertion traction %.4g MPa (zone length %.3g mm); largest penetration "
                  "%.3g of the element size; largest unloading stiffness ratio dt^2 A k (1/m_a + 1/m_b) %.3g (stable "
                  "below 4)",
                  cr.faces_broken, cr.nodes_added, cr.pairs_open, cr.dissipated, s0 * 1e-6,
                  s0 > 0 && cr.elastic.young > 0
                      ? 1e3 * frag::fracture::cohesive_zone_length(cr.elastic, cr.cohesive.fracture_energy, s0)
                      : 0.0,
                  cr.max_penetration, cr.max_unloading_ratio);
    frag::info(line);
  }

  sum.cycles = sim.cycle();
  sum.time = sim.time();
  sum.snapshots = next_snap;
  sum.energy_error = sim.energy().error;
  if (!io) {
    sum.wall_seconds = omp_get_wtime() - wall0;
    return sum;
  }

  // 4. The run file: header, the snapshots copied from their parts, histories.
  std::vector<frag::SnapshotInfo> infos;
  std::vector<long long> num_particles;  // per snapshot, for the XDMF
  std::vector<long long> split_nodes;    // per snapshot: its own node count (faces mode, split), else 0
  {
    auto f = frag::h5::File::create(out->temp_path());
    frag::write_run_header(f, frag::h5::File::open_read(header), &rec);
    auto snaps = f.open_group("snapshots");
    for (std::size_t k = 0; k < next_snap; ++k) {
      auto part = frag::h5::File::open_read(snapshot_part(work, k));
      char name[32];
      std::snprintf(name, sizeof name, "%06zu", k);
      if (H5Ocopy(part.id(), (std::string("/snapshots/000000")).c_str(), snaps.id(), name, H5P_DEFAULT,
                  H5P_DEFAULT) < 0)
        throw output_error("cannot copy snapshot " + std::to_string(k) + " from '" + snapshot_part(work, k) +
                           "' into '" + out->temp_path() + "'");
    }
    snaps.set_attr("count", static_cast<long long>(next_snap));
    frag::write_run_history(f, hist.columns());
    infos = frag::list_snapshots(f);
    for (const auto& si : infos) {
      char name[48];
      std::snprintf(name, sizeof name, "%06zu/particles", si.index);
      num_particles.push_back(snaps.has(name) ? snaps.open_group(name).attr_int("count") : 0);
      std::snprintf(name, sizeof name, "%06zu/nodes/id", si.index);
      split_nodes.push_back(snaps.has(name) ? static_cast<long long>(snaps.dims(name).at(0)) : 0);
    }
    snaps = {};
    f.close();  // checked: a write that failed in the flush is an output error
  }
  // An eroding run's snapshots also have the mass each element carries.
  std::vector<std::string> xdmf_fields = plan.fields;
  if (!sim.elements().carried.empty()) xdmf_fields.push_back("mass");
  // The XDMF written before either is renamed: a failed write leaves neither.
  frag::AtomicOutput side(xdmf_path(opt.output), true, {opt.input}, frag::AtomicOutput::Lock::no);
  frag::write_file(side.temp_path(),
                   xdmf_for(fs::path(opt.output).filename().string(), shape, infos, xdmf_fields, num_particles,
                            split_nodes),
                   xdmf_path(opt.output));
  out->commit();
  side.commit();
  fs::remove_all(work, ec);

  sum.wall_seconds = omp_get_wtime() - wall0;
  return sum;
}

}  // namespace frag::solver
