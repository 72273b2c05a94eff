// Cracks along element faces in the cycle. See solver/crack_phase.h.
#include "solver/crack_phase.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "frag/error.h"
#include "frag/exact_sum.h"
#include "solver/conversion.h"
#include "solver/particle_phase.h"
#include "solver/phases.h"
#include "solver/weibull.h"

namespace frag::solver {

namespace fr = frag::fracture;

void cauchy_stress(const ElementState& st, std::size_t e, double out[6]) {
  const double pq = st.p[e] + st.q[e];
  for (int k = 0; k < 6; ++k) out[k] = st.s[6 * e + k] - (k < 3 ? pq : 0.0);
}

namespace {

// Traction sigma n of a symmetric tensor (xx yy zz xy yz zx).
void traction_of(const double s[6], const double n[3], double t[3]) {
  t[0] = s[0] * n[0] + s[3] * n[1] + s[5] * n[2];
  t[1] = s[3] * n[0] + s[1] * n[1] + s[4] * n[2];
  t[2] = s[5] * n[0] + s[4] * n[1] + s[2] * n[2];
}

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Two unit tangents of the unit normal n: s1 along the tangential part of
// `hint` when it has one, else along the coordinate axis least aligned with n.
void tangents(const double n[3], const double hint[3], double s1[3], double s2[3]) {
  const double hn = dot3(hint, n);
  double u[3] = {hint[0] - hn * n[0], hint[1] - hn * n[1], hint[2] - hn * n[2]};
  double len = std::sqrt(dot3(u, u));
  const double hl = std::sqrt(dot3(hint, hint));
  if (!(len > 1e-9 * hl) || !(hl > 0)) {
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(n[k]) < std::fabs(n[a])) a = k;
    double e[3] = {0, 0, 0};
    e[a] = 1;
    const double en = n[a];
    for (int k = 0; k < 3; ++k) u[k] = e[k] - en * n[k];
    len = std::sqrt(dot3(u, u));
  }
  for (int k = 0; k < 3; ++k) s1[k] = u[k] / len;
  s2[0] = n[1] * s1[2] - n[2] * s1[1];
  s2[1] = n[2] * s1[0] - n[0] * s1[2];
  s2[2] = n[0] * s1[1] - n[1] * s1[0];
}

void gather(const Nodes& nodes, const std::int32_t* ids, int npf, double* xyz) {
  for (int k = 0; k < npf; ++k)
    for (int c = 0; c < 3; ++c) xyz[3 * k + c] = nodes.x[3 * static_cast<std::size_t>(ids[k]) + c];
}

// Unit normal of face i at the current positions (side a's nodes).
void face_normal(const CrackPhase& c, const Elements& el, const Nodes& nodes, std::int32_t i, double n[3]) {
  std::int32_t ids[4];
  double xyz[12];
  fr::face_nodes(c.table, el.conn, i, 0, ids);
  gather(nodes, ids, c.table.npf, xyz);
  const fr::FaceGeometry g = fr::face_geometry(c.type, c.domain, xyz);
  for (int q = 0; q < 3; ++q) n[q] = g.normal[q];
}

// Pair pk has come apart: open, and past delta_c (zero traction from then on).
bool pair_apart(const CrackPhase& c, std::size_t pk) {
  return c.pair_open[pk] && fr::cohesive_damage(c.pair_state[pk]) >= 1.0;
}

std::size_t split_and_open(CrackPhase& c, Nodes& nodes, Elements& el, const ElementState& st, NodeConstraints& bc,
                           std::vector<BoundaryCondition>& boundaries, std::vector<std::int32_t>& active_per_node,
                           ParticleContact& contact, double dt, std::span<const std::int32_t> faces);

}  // namespace

void crack_setup(CrackPhase& c, const FractureParams& fp, const std::vector<MaterialModel>& models,
                 const Nodes& nodes, const Elements& el, std::uint64_t weibull_seed, double dt_factor) {
  c = CrackPhase{};
  c.on = true;
  c.type = el.kind == ElementKind::hex8 ? frag::ElementType::hex8 : frag::ElementType::quad4;
  c.domain = el.kind == ElementKind::hex8               ? frag::MeshDomain::full3d
             : el.kind == ElementKind::quad_axisymmetric ? frag::MeshDomain::axisymmetric
                                                         : frag::MeshDomain::plane_strain;
  const std::size_t ne = el.size();
  c.table = fr::build_face_table(c.type, el.conn, el.id);
  const std::size_t nf = c.table.size();
  const int npf = c.table.npf;
  c.broken.assign(nf, 0);
  c.normal.assign(3 * nf, 0.0);
  c.traction.assign(3 * nf, 0.0);
  c.area0.assign(nf, 0.0);
  c.element_length.assign(nf, 0.0);
  c.factor.assign(nf, 1.0);
  std::vector<double>& centroid = c.centroid0;
  centroid.assign(3 * nf, 0.0);
  c.face_node0.assign(static_cast<std::size_t>(npf) * nf, -1);
  c.nodes0 = nodes.size();
  // The element's size from its volume; axisymmetric: from the area of its
  // section (vol0 is the ring's), as in plane strain (area x 1 m).
  auto section_volume = [&](std::size_t e) {
    if (c.domain != frag::MeshDomain::axisymmetric) return el.vol0[e];
    double twice = 0;  // the section's area, by the shoelace formula
    for (std::size_t k = 0; k < 4; ++k) {
      const double* p = &nodes.x[3 * static_cast<std::size_t>(el.conn[4 * e + k])];
      const double* q = &nodes.x[3 * static_cast<std::size_t>(el.conn[4 * e + (k + 1) % 4])];
      twice += p[0] * q[1] - q[0] * p[1];
    }
    return 0.5 * std::fabs(twice);
  };
  {
    std::int32_t ids[4];
    double xyz[12];
    for (std::size_t i = 0; i < nf; ++i) {
      fr::face_nodes(c.table, el.conn, static_cast<std::int32_t>(i), 0, ids);
      for (int k = 0; k < npf; ++k) c.face_node0[static_cast<std::size_t>(npf) * i + static_cast<std::size_t>(k)] = ids[k];
      gather(nodes, ids, npf, xyz);
      c.area0[i] = fr::face_geometry(c.type, c.domain, xyz).area;
      for (int k = 0; k < npf; ++k)
        for (int q = 0; q < 3; ++q) centroid[3 * i + static_cast<std::size_t>(q)] += xyz[3 * k + q] / npf;
      const auto a = static_cast<std::size_t>(c.table.elem[2 * i]), b = static_cast<std::size_t>(c.table.elem[2 * i + 1]);
      const double v = std::min(section_volume(a), section_volume(b));
      c.element_length[i] = c.type == frag::ElementType::hex8 ? std::cbrt(v) : std::sqrt(v);  // 2D: area x 1 m
    }
  }
  std::int64_t max_eid = 0;
  for (auto id : el.id) max_eid = std::max(max_eid, id);
  if (fp.crack.face_weibull && nf > 0 && fp.crack.flaw_correlation_length > 0)
    fr::weibull_field_factors(fp.crack.face_weibull_params.weibull, weibull_seed, centroid,
                              fp.crack.flaw_correlation_length, c.factor);
  else if (fp.crack.face_weibull && nf > 0)
    fr::weibull_face_factors(fp.crack.face_weibull_params, weibull_seed, c.table.id, c.area0,
                             static_cast<std::int64_t>(c.table.fpe) * (max_eid + 1), c.factor);
  std::int64_t max_nid = -1;
  for (auto id : nodes.id) max_nid = std::max(max_nid, id);
  c.new_id_base = max_nid + 1;

  // Cohesive parameters: G_c from the scene, else from K_f and the elastic
  // constants of the first material that can crack (damage on, G > 0).
  const MaterialModel* crack_mat = nullptr;
  for (const auto& mm : models)
    if (mm.damage.enabled && mm.mat.shear_modulus > 0 && mm.mat.c0 > 0) {
      crack_mat = &mm;
      break;
    }
  if (crack_mat) c.elastic = fr::elastic_constants(crack_mat->mat.shear_modulus, crack_mat->mat.density, crack_mat->mat.c0);
  c.cohesive.shear_weight = fp.crack.shear_weight;
  c.cohesive.fracture_energy = fp.crack.fracture_energy;
  if (!(c.cohesive.fracture_energy > 0)) {
    if (!crack_mat)
      throw input_error("[fracture], key fracture_energy: no material with damage and a shear modulus to derive "
                        "G_c from the fracture toughness; give fracture_energy");
    c.cohesive.fracture_energy = fr::fracture_energy_from_toughness(fp.crack.toughness, c.elastic);
  }
  c.insertion.min_normal_traction = fp.crack.min_normal_traction;
  c.insertion.one_face_per_element = fp.crack.one_face_per_element;
  c.insertion.most_normal_only = fp.crack.most_normal_only;
  c.insertion.require_plastic_flow = fp.crack.require_plastic_flow;
  c.insertion.damage_per_crack = fp.crack.damage_per_crack;
  c.insertion.damage_per_direction = fp.crack.damage_per_direction;
  c.damage_spent.assign(static_cast<std::size_t>(fr::spent_per_element(c.insertion, c.type)) * ne, 0.0);
  c.insertion.nucleation_spacing = fp.crack.nucleation_spacing;
  c.insertion.compressive_growth = fp.crack.compressive_growth;
  if (c.insertion.nucleation_spacing > 0) c.grid = fr::build_face_grid(c.centroid0, c.insertion.nucleation_spacing);
  c.penalty_factor = fp.crack.penalty_factor;
  {
    const double C = std::clamp(dt_factor, 0.0, 1.0);  // the step's safety factor
    c.penalty_cap = 2.0 * (1.0 - C * C);
  }
  (void)ne;
}

// ---------------------------------------------------------------------------
void crack_forces(CrackPhase& c, const Elements& el, Nodes& nodes, double dt) {
  c.stored = c.dissipated = c.penalty = 0;
  if (!c.on || c.pair_face.empty()) return;
  const int npf = c.table.npf;
  const std::size_t nfaces = c.pair_face.size() / static_cast<std::size_t>(npf);
  // The energies exactly (frag/exact_sum.h): the same in any pair order.
  frag::ExactSum stored, dissipated, penalty;
  auto active_face = [&](std::size_t f) {
    return !el.status[static_cast<std::size_t>(c.table.elem[2 * f])] && !el.status[static_cast<std::size_t>(c.table.elem[2 * f + 1])];
  };
  auto reduced_mass = [&](std::size_t a, std::size_t b) {
    const double ma = nodes.mass[a], mb = nodes.mass[b];
    return ma + mb > 0 ? ma * mb / (ma + mb) : 0.0;
  };
  // The faces broken since the last call join the live list (pairs come npf
  // at a time per broken face: face j's pairs are npf j .. npf j + npf - 1).
  CrackPhase::ForceScratch& fs = c.force_scratch;
  for (std::size_t j = fs.seen; j < nfaces; ++j) fs.live.push_back(static_cast<std::int32_t>(j));
  fs.seen = nfaces;
  fs.spent.resize(nfaces, 2);
  // The closing penalty's stability is a node's, not a pair's: a node on a
  // plane of broken faces carries one pair per face (four inside a hexahedral
  // crack), and their springs add, and they add to the stiffness of the
  // node's elements, which the step already puts at (2 C)^2 of the limit 4
  // (C the step's safety factor). Per node, the sum of the pairs' ratios
  // k dt^2 / m* (each capped alike) is held at penalty_cap, half the room
  // the elements leave, 2 (1 - C^2): where it is larger, every pair on the
  // node is scaled down alike. (A frozen face's pairs have no penalty or
  // an element out of the mesh: the live faces' pairs, in pair order, make
  // the same sums.)
  // (The sums are made below over the evaluated faces, in the live list's
  // order: the faces left out have no open pair, or are frozen, and so
  // carry no penalty.)
  std::vector<double>& ratio_sum = fs.ratio_sum;
  if (ratio_sum.size() != nodes.size()) ratio_sum.assign(nodes.size(), 0.0);
  // Which live faces are evaluated (serial: the live list's compaction, the
  // frozen sum and the penalty ratios' sums).
  std::vector<std::int32_t>& eval = fs.eval;
  eval.clear();
  std::size_t kept = 0;
  for (const std::int32_t jj : fs.live) {
    const std::size_t p0 = static_cast<std::size_t>(npf) * static_cast<std::size_t>(jj);
    bool any = false;
    for (int k = 0; k < npf; ++k) any = any || c.pair_open[p0 + static_cast<std::size_t>(k)];
    if (!any) {
      fs.live[kept++] = jj;
      continue;
    }
    // A face with a converted element (geometric criteria) carries nothing any
    // more; what its pairs dissipated stays dissipated. So does a face all of
    // whose pairs are spent: open, past delta_c (zero traction and stored
    // energy from then on, whatever the opening) and with the closing penalty
    // off for good; it needs no geometry. Either is frozen: its dissipation
    // joins the frozen sum, and the face leaves the live list.
    // (Spent is final: all its pairs are open, so none opens again. The last
    // evaluation of the face recorded it; a face not evaluated since it
    // joined, or since a restart, reads it from its pairs.)
    const auto f = static_cast<std::size_t>(c.pair_face[p0]);
    bool spent = fs.spent[static_cast<std::size_t>(jj)] == 1;
    if (fs.spent[static_cast<std::size_t>(jj)] == 2) {
      spent = true;
      for (int k = 0; k < npf && spent; ++k) {
        const std::size_t pk = p0 + static_cast<std::size_t>(k);
        spent = pair_apart(c, pk) && !(c.pair_stiffness[pk] > 0);
      }
    }
    if (spent || !active_face(f)) {
      for (int k = 0; k < npf; ++k) fs.frozen_dissipated[0].add(c.pair_dissipated[p0 + static_cast<std::size_t>(k)]);
      continue;
    }
    fs.live[kept++] = jj;
    eval.push_back(jj);
    if (dt > 0)
      for (int k = 0; k < npf; ++k) {
        const std::size_t pk = p0 + static_cast<std::size_t>(k);
        if (!c.pair_open[pk] || !(c.pair_stiffness[pk] > 0)) continue;
        const auto a = static_cast<std::size_t>(c.pair_na[pk]), b = static_cast<std::size_t>(c.pair_nb[pk]);
        const double mstar = reduced_mass(a, b);
        if (!(mstar > 0)) continue;
        const double r = std::min(c.pair_stiffness[pk] * dt * dt / mstar, c.penalty_cap);
        for (const std::size_t n : {a, b}) {
          if (ratio_sum[n] == 0.0) fs.touched.push_back(static_cast<std::int32_t>(n));
          ratio_sum[n] += r;
        }
      }
  }
  fs.live.resize(kept);
  // Each evaluated face's pairs: their states, energies and forces (the
  // forces into a per-pair scratch), face by face in parallel; every face
  // reads the positions and writes only its own pairs. The energies are
  // exact sums and the bounds maxima, so the thread count changes nothing.
  fs.pair_force.resize(3 * c.pair_face.size());
  double max_pen = c.max_penetration, max_unl = c.max_unloading_ratio;
  const std::int64_t neval = static_cast<std::int64_t>(eval.size());
#pragma omp parallel if (neval > kParallelMin / 4)
  {
    frag::ExactSum stored_t, dissipated_t, penalty_t;
    double pen_t = 0, unl_t = 0;
#pragma omp for schedule(static) nowait
    for (std::int64_t ii = 0; ii < neval; ++ii) {
      const std::size_t p0 = static_cast<std::size_t>(npf) * static_cast<std::size_t>(eval[static_cast<std::size_t>(ii)]);
      const auto f = static_cast<std::size_t>(c.pair_face[p0]);
      // The mid-surface of the two sides and its normal (from side a to side b).
      double mid[12];
      for (int k = 0; k < npf; ++k) {
        const auto a = static_cast<std::size_t>(c.pair_na[p0 + static_cast<std::size_t>(k)]);
        const auto b = static_cast<std::size_t>(c.pair_nb[p0 + static_cast<std::size_t>(k)]);
        for (int q = 0; q < 3; ++q) mid[3 * k + q] = 0.5 * (nodes.x[3 * a + q] + nodes.x[3 * b + q]);
      }
      const fr::FaceGeometry g = fr::face_geometry(c.type, c.domain, mid);
      const double* n = g.normal;
      // The pairs' nodal areas on the mid-surface now: the traction is a Cauchy
      // traction, per area of the crack as it is (docs/physics.md, "Cracks along faces").
      double area_now[4];
      fr::face_node_areas(c.type, c.domain, mid, area_now);
      bool face_spent = true;  // after this evaluation (fs.spent)
      for (int k = 0; k < npf; ++k) {
        const std::size_t pk = p0 + static_cast<std::size_t>(k);
        if (!c.pair_open[pk]) {
          face_spent = false;
          continue;
        }
        const auto a = static_cast<std::size_t>(c.pair_na[pk]), b = static_cast<std::size_t>(c.pair_nb[pk]);
        double dx[3];
        for (int q = 0; q < 3; ++q) dx[q] = nodes.x[3 * b + q] - nodes.x[3 * a + q];
        double s1[3], s2[3];
        tangents(n, &c.pair_t0[3 * pk], s1, s2);
        const double open[3] = {dot3(dx, n), dot3(dx, s1), dot3(dx, s2)};
        fr::CohesiveState& st = c.pair_state[pk];
        // insertion traction in the present frame (used only at zero opening)
        st.t0[1] = std::max(0.0, dot3(&c.pair_t0[3 * pk], s1));
        st.t0[2] = 0.0;
        const double A = area_now[k];
        // The unloading slope's bound, k_max = m* / (A dt^2) (cohesive.h), on
        // the pair as it is now: the step grows after opening, the area with
        // the crack, and the nodes lose mass when they split again, so the
        // bound of the moment of opening let the ratio dt^2 A k / m* reach
        // 2.2-3.4 on the default scene, too close to the limit of 4 beside the
        // elements' own stiffness. Lowering it only moves dissipation forward.
        const double mstar = reduced_mass(a, b);
        if (dt > 0 && A > 0 && st.k_max > 0 && mstar > 0) st.k_max = std::min(st.k_max, mstar / (A * dt * dt));
        double T[3];
        const double per_area_before = st.dissipated;
        const fr::CohesiveUpdate u = fr::cohesive_update(c.cohesive, st, open, T);
        c.pair_dissipated[pk] += A * (st.dissipated - per_area_before);  // the law's new dissipation, on this area
        {
          const double ma = nodes.mass[a], mb = nodes.mass[b];
          if (u.deff > 0 && u.deff < st.delta_max && ma > 0 && mb > 0 && u.teff > 0)
            unl_t = std::max(unl_t, dt * dt * A * u.slope * (1 / ma + 1 / mb));
        }
        double* F = &fs.pair_force[3 * pk];
        for (int q = 0; q < 3; ++q) F[q] = A * (T[0] * n[q] + T[1] * s1[q] + T[2] * s2[q]);
        // A pair whose two sides no longer face each other node to node has
        // its closing penalty off for good: it has come apart by more than the
        // element size, or its mid-surface has shrunk below half the area it
        // had at opening (one side has turned relative to the other, and the
        // mid-surface's normal is no longer the faces'). Else a fragment that
        // turns round meets the penalty on a mid-surface turned inside out,
        // dn < 0 across a gap, and the force k dn n along a normal that turns
        // with the nodes works on them: on the default scene with hourglass
        // 0.1 one such pair (opened 7.5 delta_c, nodes 0.87 L apart, area 12% of
        // its opening area) pumped 0.8 kJ in 20 cycles. Off while dn >= 0:
        // no penalty energy is lost.
        {
          const double L = c.element_length[f];
          if (c.pair_stiffness[pk] > 0 && open[0] >= 0 && (dot3(dx, dx) > L * L || A < 0.5 * c.pair_area[pk]))
            c.pair_stiffness[pk] = 0;
        }
        // Closing: a penalty on the normal interpenetration, equal and opposite.
        if (open[0] < 0 && c.pair_stiffness[pk] > 0) {
          double k_pen = c.pair_stiffness[pk];
          // bounded by the stable step of the pair's oscillator (k dt^2 / m* < 4), and of its nodes'
          if (dt > 0) {
            k_pen = std::min(k_pen, c.penalty_cap * mstar / (dt * dt));
            const double sum = std::max(ratio_sum[a], ratio_sum[b]);
            if (sum > c.penalty_cap) k_pen *= c.penalty_cap / sum;
          }
          for (int q = 0; q < 3; ++q) F[q] += k_pen * open[0] * n[q];
          penalty_t.add(0.5 * k_pen * open[0] * open[0]);
          pen_t = std::max(pen_t, -open[0] / c.element_length[f]);
        }
        dissipated_t.add(c.pair_dissipated[pk]);
        stored_t.add(A * u.stored);
        face_spent = face_spent && pair_apart(c, pk) && !(c.pair_stiffness[pk] > 0);
      }
      fs.spent[static_cast<std::size_t>(eval[static_cast<std::size_t>(ii)])] = face_spent ? 1 : 0;
    }
#pragma omp critical(crack_forces_sums)
    {
      stored.merge(stored_t);
      dissipated.merge(dissipated_t);
      penalty.merge(penalty_t);
      max_pen = std::max(max_pen, pen_t);
      max_unl = std::max(max_unl, unl_t);
    }
  }
  c.max_penetration = max_pen;
  c.max_unloading_ratio = max_unl;
  // The forces onto the nodes, serially in pair order, equal and opposite.
  // Axisymmetric: F is the force on the node's ring (the tractions act on
  // the ring areas); the nodal forces are area-weighted (a = f / amass), so
  // f = F amass / mass, and the ring momentum mass dv = F dt of each node is
  // the force's impulse (as for the particles' contact reactions).
  const bool axi = !nodes.amass.empty();
  auto ring = [&](std::size_t n) { return !axi ? 1.0 : nodes.mass[n] > 0 ? nodes.amass[n] / nodes.mass[n] : 0.0; };
  for (const std::int32_t jj : eval) {
    const std::size_t p0 = static_cast<std::size_t>(npf) * static_cast<std::size_t>(jj);
    for (int k = 0; k < npf; ++k) {
      const std::size_t pk = p0 + static_cast<std::size_t>(k);
      if (!c.pair_open[pk]) continue;
      const auto a = static_cast<std::size_t>(c.pair_na[pk]), b = static_cast<std::size_t>(c.pair_nb[pk]);
      const double* F = &fs.pair_force[3 * pk];
      if (!axi) {
        for (int q = 0; q < 3; ++q) {
          nodes.f[3 * a + q] += F[q];
          nodes.f[3 * b + q] -= F[q];
        }
      } else {
        const double sa = ring(a), sb = ring(b);
        for (int q = 0; q < 3; ++q) {
          nodes.f[3 * a + q] += sa * F[q];
          nodes.f[3 * b + q] -= sb * F[q];
        }
      }
    }
  }
  for (const std::int32_t n : fs.touched) ratio_sum[static_cast<std::size_t>(n)] = 0.0;
  fs.touched.clear();
  dissipated.merge(fs.frozen_dissipated[0]);
  c.stored = stored.value();
  c.dissipated = dissipated.value();
  c.penalty = penalty.value();
}

// ---------------------------------------------------------------------------
std::size_t crack_insert(CrackPhase& c, const std::vector<MaterialModel>& models, Nodes& nodes, Elements& el,
                         const ElementState& st, NodeConstraints& bc, std::vector<BoundaryCondition>& boundaries,
                         std::vector<std::int32_t>& active_per_node, ParticleContact& contact,
                         double dt, const std::vector<std::int32_t>* forced) {
  if (!c.on) return 0;
  const std::size_t nf = c.table.size(), ne = el.size();
  const int npf = c.table.npf;
  const std::span<const double> D(st.hist.damage.data(), ne);
  const int nd = fr::spent_per_element(c.insertion, c.type);  // spent damage values per element

  std::vector<fr::BreakingFace> brk;
  if (forced) {
    for (auto f : *forced) {
      if (f < 0 || static_cast<std::size_t>(f) >= nf || c.broken[static_cast<std::size_t>(f)]) continue;
      fr::BreakingFace b;
      b.face = f;
      brk.push_back(b);
    }
  } else {
    // Cheap screen: a face can break only where both its elements may crack
    // (rule (1): not converted, material with damage, flowing plastically if
    // required) and its damage reaches its factor. A face that fails it
    // could not break, and only the faces of elements that may crack rank
    // in rule (0), so the screen changes no outcome; once the damage has
    // passed the factors, the flow condition is what keeps it cheap. The
    // rest of the call works on the faces that pass and their elements'
    // faces only (the scratch keeps the arrays from call to call).
    CrackPhase::InsertScratch& sc = c.scratch;
    const std::span<const double> rate(st.hist.eps_p_rate.data(), ne);
    auto may_crack = [&](std::size_t e) {
      return el.status[e] == 0 && models[static_cast<std::size_t>(el.material[e])].damage.enabled &&
             (!c.insertion.require_plastic_flow || rate[e] > 0);
    };
    for (const std::int32_t i : sc.normal_set) {  // every other normal is zero already
      double* n = &c.normal[3 * static_cast<std::size_t>(i)];
      n[0] = n[1] = n[2] = 0.0;
    }
    sc.normal_set.clear();
    sc.pass.resize(nf);
    bool candidate = false;
#pragma omp parallel for schedule(static) reduction(|| : candidate) if (static_cast<long long>(nf) > kParallelMin)
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(nf); ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const auto a = static_cast<std::size_t>(c.table.elem[2 * i]), b = static_cast<std::size_t>(c.table.elem[2 * i + 1]);
      const int da = nd > 1 ? fr::face_direction(c.type, c.table.local[2 * i]) : 0;
      const int db = nd > 1 ? fr::face_direction(c.type, c.table.local[2 * i + 1]) : 0;
      const bool pass = !(c.broken[i] || !may_crack(a) || !may_crack(b) ||
                          fr::effective_damage(c.insertion, D, c.damage_spent, a, da, nd) +
                                  fr::effective_damage(c.insertion, D, c.damage_spent, b, db, nd) <
                              2 * c.factor[i]);
      sc.pass[i] = pass ? 1 : 0;
      candidate = candidate || pass;
    }
    if (!candidate) return 0;
    std::vector<std::int32_t> cand;  // the faces that passed, increasing
    for (std::size_t i = 0; i < nf; ++i)
      if (sc.pass[i]) cand.push_back(static_cast<std::int32_t>(i));
    const std::int64_t ncand = static_cast<std::int64_t>(cand.size());
#pragma omp parallel for schedule(static) if (ncand > kParallelMin)
    for (std::int64_t k = 0; k < ncand; ++k)
      face_normal(c, el, nodes, cand[static_cast<std::size_t>(k)], &c.normal[3 * static_cast<std::size_t>(cand[static_cast<std::size_t>(k)])]);
    sc.normal_set = cand;
    if (c.insertion.most_normal_only) {
      // Rule (0) ranks all unbroken faces of an element with a candidate face: their normals too.
      const std::size_t fpe = static_cast<std::size_t>(c.table.fpe);
      std::vector<std::int32_t> near;
      near.reserve(2 * cand.size());
      for (const std::int32_t i : cand)
        for (int k = 0; k < 2; ++k) near.push_back(c.table.elem[2 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)]);
      std::sort(near.begin(), near.end());
      near.erase(std::unique(near.begin(), near.end()), near.end());
      for (const std::int32_t e : near)
        for (std::size_t k = 0; k < fpe; ++k) {
          const std::int32_t i = c.table.face_of[fpe * static_cast<std::size_t>(e) + k];
          if (i < 0 || c.broken[static_cast<std::size_t>(i)]) continue;
          double* n = &c.normal[3 * static_cast<std::size_t>(i)];
          if (n[0] != 0 || n[1] != 0 || n[2] != 0) continue;
          face_normal(c, el, nodes, i, n);
          sc.normal_set.push_back(i);
        }
    }
    // Per element: the damage that may still open a face and whether the
    // element may crack (crack_insertion.h, crack_eligibility); the stress of
    // the elements on each side of a face with a normal (the only ones read).
    sc.damage.resize(static_cast<std::size_t>(nd) * ne);
    sc.can.resize(ne);
    sc.material_can.resize(ne);
    sc.stress.resize(6 * ne);
    for (std::size_t e = 0; e < ne; ++e)
      sc.material_can[e] = el.status[e] == 0 && models[static_cast<std::size_t>(el.material[e])].damage.enabled ? 1 : 0;
    for (const std::int32_t i : sc.normal_set)
      for (int k = 0; k < 2; ++k) {
        const auto e = static_cast<std::size_t>(c.table.elem[2 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)]);
        cauchy_stress(st, e, &sc.stress[6 * e]);
      }
    fr::crack_eligibility(c.insertion, D, c.damage_spent, std::span<const double>(st.hist.eps_p_rate.data(), ne),
                          sc.material_can, sc.damage, sc.can);
    // Rule (5)'s inputs: the conforming nodes of the broken faces, and which
    // broken faces have not come apart (a pair not yet apart or short of
    // delta_c). Both only grow or settle: a node stays on a crack, and a face
    // whose pairs are all open and past delta_c stays apart.
    fr::NucleationInput nu;
    if (c.insertion.nucleation_spacing > 0 || c.insertion.compressive_growth) {
      if (sc.on_crack.size() != c.nodes0) {
        sc.on_crack.assign(c.nodes0, 0);
        sc.pairs_seen = 0;
      }
      for (std::size_t pk = sc.pairs_seen; pk < c.pair_face.size(); ++pk) {
        const auto f = static_cast<std::size_t>(c.pair_face[pk]);
        sc.on_crack[static_cast<std::size_t>(c.face_node0[static_cast<std::size_t>(npf) * f + c.pair_k[pk]])] = 1;
      }
      sc.pairs_seen = c.pair_face.size();
      if (sc.cohesive.size() != nf) {
        sc.cohesive.assign(nf, 0);
        sc.cohesive_faces.clear();
        sc.faces_seen = 0;
      }
      const std::size_t groups = c.pair_face.size() / static_cast<std::size_t>(npf);  // npf pairs per broken face
      for (std::size_t j = sc.faces_seen; j < groups; ++j) sc.cohesive_faces.push_back(static_cast<std::int32_t>(j));
      sc.faces_seen = groups;
      std::size_t kept = 0;
      for (const std::int32_t j : sc.cohesive_faces) {
        const std::size_t p0 = static_cast<std::size_t>(npf) * static_cast<std::size_t>(j);
        bool together = false;
        for (int k = 0; k < npf; ++k) together = together || !pair_apart(c, p0 + static_cast<std::size_t>(k));
        sc.cohesive[static_cast<std::size_t>(c.pair_face[p0])] = together ? 1 : 0;
        if (together) sc.cohesive_faces[kept++] = j;
      }
      sc.cohesive_faces.resize(kept);
      nu = {&c.grid, c.centroid0, c.face_node0, sc.on_crack, sc.cohesive};
    }
    brk = fr::select_faces_to_break(c.insertion, c.table, c.broken, c.normal, c.factor, sc.damage, sc.stress, sc.can,
                                    &nu, cand);
  }
  if (brk.empty()) return 0;
  std::vector<std::int32_t> faces;
  for (const auto& b : brk) {
    const auto f = static_cast<std::size_t>(b.face);
    c.broken[f] = b.compressive ? 2 : 1;  // 2: no cohesive zone (crack_insertion.h, (3'))
    faces.push_back(b.face);
    for (int q = 0; q < 3; ++q) c.traction[3 * f + q] = b.tn * c.normal[3 * f + q] + b.ts[q];
    for (int k = 0; k < npf; ++k) {
      c.pair_face.push_back(b.face);
      c.pair_k.push_back(static_cast<std::uint8_t>(k));
      c.pair_na.push_back(-1);
      c.pair_nb.push_back(-1);
      c.pair_open.push_back(0);
      c.pair_area.push_back(0.0);
      c.pair_dissipated.push_back(0.0);
      for (int q = 0; q < 3; ++q) c.pair_t0.push_back(0.0);
      c.pair_stiffness.push_back(0.0);
      c.pair_state.emplace_back();
      c.waiting.push_back(static_cast<std::int32_t>(c.pair_face.size() - 1));
    }
  }
  c.faces_broken += faces.size();
  fr::spend_damage(c.table, brk, D, c.damage_spent);
  return split_and_open(c, nodes, el, st, bc, boundaries, active_per_node, contact, dt, faces);
}

std::size_t crack_release(CrackPhase& c, const std::vector<MaterialModel>& models, Nodes& nodes, Elements& el,
                          const ElementState& st, NodeConstraints& bc, std::vector<BoundaryCondition>& boundaries,
                          std::vector<std::int32_t>& active_per_node, ParticleContact& contact, double dt,
                          std::span<const std::int32_t> left) {
  if (!c.on || left.empty()) return 0;
  const std::size_t fpe = static_cast<std::size_t>(c.table.fpe);
  auto cracks = [&](std::int32_t e) {
    return models[static_cast<std::size_t>(el.material[static_cast<std::size_t>(e)])].damage.enabled;
  };
  // The faces of the elements that left with a side of a material that
  // cracks: their nodes are examined (a node only the explosive's elements
  // share never splits, as no face between two of them ever breaks).
  std::vector<std::int32_t> faces;
  for (const std::int32_t e : left) {
    if (e < 0 || static_cast<std::size_t>(e) >= el.size() || el.status[static_cast<std::size_t>(e)] == 0) continue;
    for (std::size_t k = 0; k < fpe; ++k) {
      const std::int32_t i = c.table.face_of[fpe * static_cast<std::size_t>(e) + k];
      if (i >= 0 && (cracks(c.table.elem[2 * static_cast<std::size_t>(i)]) ||
                     cracks(c.table.elem[2 * static_cast<std::size_t>(i) + 1])))
        faces.push_back(i);
    }
  }
  if (faces.empty()) return 0;
  return split_and_open(c, nodes, el, st, bc, boundaries, active_per_node, contact, dt, faces);
}

namespace {

// Splits the nodes of `faces` on the current connectivity, the elements out of
// the mesh joining nothing (fr::split_nodes); brings every per-node array
// along; starts the cohesive states of the broken faces' pairs whose two
// nodes are now distinct. Returns the number of nodes added.
std::size_t split_and_open(CrackPhase& c, Nodes& nodes, Elements& el, const ElementState& st, NodeConstraints& bc,
                           std::vector<BoundaryCondition>& boundaries, std::vector<std::int32_t>& active_per_node,
                           ParticleContact& contact, double dt, std::span<const std::int32_t> faces) {
  const std::size_t ne = el.size();
  const int npf = c.table.npf;
  const std::size_t npe = static_cast<std::size_t>(el.npe);
  // Split the nodes; bring every per-node array along.
  const std::size_t nn0 = nodes.size();
  const fr::SplitResult r = fr::split_nodes(c.table, c.broken, faces, el.conn, el.id, nn0, c.new_id_base, el.status);
  if (r.size() > 0) {
    std::vector<double> share(npe * ne);
    for (std::size_t e = 0; e < ne; ++e)
      for (std::size_t a = 0; a < npe; ++a)
        share[npe * e + a] = el.status[e] ? 0.0
                                          : el.mass[e] / static_cast<double>(npe) +
                                                (el.carried.empty() ? 0.0 : el.carried[npe * e + a]);
    fr::distribute_corner_shares(r, share, nodes.mass);
    for (auto* v : {&nodes.x, &nodes.v, &nodes.f, &nodes.x_prev, &nodes.v_prev}) fr::extend_per_node(r, *v, 3);
    nodes.id.resize(nn0 + r.size());
    for (std::size_t j = 0; j < r.size(); ++j) nodes.id[nn0 + j] = r.id[j];
    if (!nodes.amass.empty()) fr::extend_per_node(r, nodes.amass, 1);
    const std::size_t nn = nodes.size();
    build_node_element_map(nodes, el);  // from the connectivity (increasing corner order)
    // Boundary node sets and the per-node constraints: each copy takes its parent's.
    for (auto& b : boundaries) {
      std::vector<std::int32_t> sorted = b.nodes;
      const bool was_sorted = std::is_sorted(sorted.begin(), sorted.end());
      if (!was_sorted) std::sort(sorted.begin(), sorted.end());
      fr::extend_node_set(r, sorted);
      b.nodes = std::move(sorted);
    }
    {
      const std::size_t m0 = bc.node.size();
      for (std::size_t j = 0; j < r.size(); ++j) {
        const auto it = std::lower_bound(bc.node.begin(), bc.node.begin() + static_cast<std::ptrdiff_t>(m0), r.parent[j]);
        if (it == bc.node.begin() + static_cast<std::ptrdiff_t>(m0) || *it != r.parent[j]) continue;
        const auto m = static_cast<std::size_t>(it - bc.node.begin());
        bc.node.push_back(static_cast<std::int32_t>(nn0 + j));
        bc.nplanes.push_back(bc.nplanes[m]);
        for (int q = 0; q < 9; ++q) bc.dir.push_back(bc.dir[9 * m + static_cast<std::size_t>(q)]);
        bc.prescribed.push_back(bc.prescribed[m]);
        for (int q = 0; q < 3; ++q) bc.vpres.push_back(bc.vpres[3 * m + static_cast<std::size_t>(q)]);
      }
    }
    {
      std::vector<std::int64_t> conn(el.conn.begin(), el.conn.end());
      std::vector<std::uint8_t> active(ne);
      for (std::size_t e = 0; e < ne; ++e) active[e] = el.status[e] ? 0 : 1;
      active_per_node = fr::active_elements_per_node(nn, el.npe, conn, active);
    }
    if (!contact.node_force.empty()) contact.node_force.resize(3 * nn, 0.0);
    contact.dirty = true;
    c.nodes_added += r.size();
  }

  // The current nodes of every broken face's pairs; start the pairs whose
  // two nodes are now distinct, with the face's present traction (time continuity).
  for (std::size_t pk = 0; pk < c.pair_face.size(); pk += static_cast<std::size_t>(npf)) {
    std::int32_t na[4], nb[4];
    fr::face_nodes(c.table, el.conn, c.pair_face[pk], 0, na);
    fr::face_nodes(c.table, el.conn, c.pair_face[pk], 1, nb);
    for (int k = 0; k < npf; ++k) {
      c.pair_na[pk + static_cast<std::size_t>(k)] = na[k];
      c.pair_nb[pk + static_cast<std::size_t>(k)] = nb[k];
    }
  }
  std::vector<std::int32_t> still;
  for (auto pi : c.waiting) {
    const auto pk = static_cast<std::size_t>(pi);
    if (c.pair_na[pk] == c.pair_nb[pk]) {
      still.push_back(pi);
      continue;
    }
    const auto f = static_cast<std::size_t>(c.pair_face[pk]);
    const std::size_t p0 = pk - static_cast<std::size_t>(c.pair_k[pk]);
    const bool released = c.broken[f] == 2;
    std::int32_t na[4];
    double xyz[12], area[4];
    for (int k = 0; k < npf; ++k) na[k] = c.pair_na[p0 + static_cast<std::size_t>(k)];
    gather(nodes, na, npf, xyz);
    fr::face_node_areas(c.type, c.domain, xyz, area);
    const fr::FaceGeometry g = fr::face_geometry(c.type, c.domain, xyz);
    // Traction now: the mean Cauchy stress of the two elements on the normal;
    // if that is not a tension (or shear), the traction the face broke with.
    const auto ea = static_cast<std::size_t>(c.table.elem[2 * f]), eb = static_cast<std::size_t>(c.table.elem[2 * f + 1]);
    double sa[6], sb[6], sm[6], t[3];
    cauchy_stress(st, ea, sa);
    cauchy_stress(st, eb, sb);
    for (int q = 0; q < 6; ++q) sm[q] = 0.5 * (sa[q] + sb[q]);
    traction_of(sm, g.normal, t);
    const double beta = c.cohesive.shear_weight;
    auto effective = [&](const double* tv) {
      const double tn = dot3(tv, g.normal);
      double ts[3];
      for (int q = 0; q < 3; ++q) ts[q] = tv[q] - tn * g.normal[q];
      const double pos = tn > 0 ? tn : 0.0;
      return beta > 0 ? std::sqrt(pos * pos + dot3(ts, ts) / (beta * beta)) : pos;
    };
    if (!(effective(t) > 0)) {
      for (int q = 0; q < 3; ++q) t[q] = c.traction[3 * f + q];
      if (!(effective(t) > 0)) {  // no traction on record either: the face's normal stress scale
        for (int q = 0; q < 3; ++q) t[q] = 0.0;
        const double s = std::max(std::fabs(sm[0]) + std::fabs(sm[1]) + std::fabs(sm[2]), 1.0);
        for (int q = 0; q < 3; ++q) t[q] = s * g.normal[q];
      }
    }
    const double tn = dot3(t, g.normal);
    double ts[3];
    for (int q = 0; q < 3; ++q) ts[q] = t[q] - tn * g.normal[q];
    c.pair_state[pk] = released ? fr::cohesive_released() : fr::cohesive_insert(c.cohesive, tn, std::sqrt(dot3(ts, ts)), 0.0);
    for (int q = 0; q < 3; ++q) c.pair_t0[3 * pk + static_cast<std::size_t>(q)] = t[q];
    c.pair_area[pk] = area[c.pair_k[pk]];
    const double ma = nodes.mass[static_cast<std::size_t>(c.pair_na[pk])];
    const double mb = nodes.mass[static_cast<std::size_t>(c.pair_nb[pk])];
    const double mstar = ma + mb > 0 ? ma * mb / (ma + mb) : 0.0;
    c.pair_stiffness[pk] = dt > 0 ? c.penalty_factor * mstar / (dt * dt) : 0.0;
    // The unloading slope's bound (cohesive.h): dt^2 A k_max / m* = 1, a quarter of the stable limit.
    if (dt > 0 && c.pair_area[pk] > 0) c.pair_state[pk].k_max = mstar / (c.pair_area[pk] * dt * dt);
    c.pair_open[pk] = 1;
    ++c.pairs_open;
    if (auto& spent = c.force_scratch.spent; pk / static_cast<std::size_t>(npf) < spent.size())
      spent[pk / static_cast<std::size_t>(npf)] = 2;  // its face's spent state is read again (crack_forces)
    if (c.first_sigma_c == 0 && !released) c.first_sigma_c = c.pair_state[pk].sigma_c;
  }
  c.waiting = std::move(still);
  return r.size();
}

}  // namespace

}  // namespace frag::solver
