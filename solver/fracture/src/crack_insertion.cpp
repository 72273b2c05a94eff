// Which faces break. See solver/crack_insertion.h.
#include "solver/crack_insertion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "frag/error.h"

namespace frag::fracture {

std::vector<BreakingFace> select_faces_to_break(const InsertionParams& p, const FaceTable& t,
                                                std::span<const std::uint8_t> broken, std::span<const double> normal,
                                                std::span<const double> factor, std::span<const double> damage,
                                                std::span<const double> stress, std::span<const std::uint8_t> can_crack,
                                                const NucleationInput* nucleation,
                                                std::span<const std::int32_t> candidates) {
  const std::size_t nf = t.size(), ne = can_crack.size(), fpe = static_cast<std::size_t>(t.fpe);
  const std::size_t nd = ne > 0 ? damage.size() / ne : 1;  // damage values per element: 1, or one per face direction
  if (broken.size() != nf || normal.size() != 3 * nf || factor.size() != nf || stress.size() != 6 * ne ||
      damage.size() != nd * ne || (nd != 1 && nd != static_cast<std::size_t>(face_directions(t.type))) ||
      t.face_of.size() != fpe * ne)
    throw Error(ExitCode::internal, "select_faces_to_break: array sizes do not match the face table and elements");
  // The work is restricted to the faces that meet (1) and (2) (the list C,
  // increasing) and to the faces of their elements (the list E): only they
  // can break or rank in (0) and (4), and only they are looked up in (5).
  // Every face's answer is the one a pass over the whole table gives.
  const auto side = [&](std::size_t i, std::size_t k) { return static_cast<std::size_t>(t.elem[2 * i + k]); };
  // The damage of side k of face i (by the face's direction there when per direction).
  const auto dmg = [&](std::size_t i, std::size_t k) {
    return nd == 1 ? damage[side(i, k)]
                   : damage[nd * side(i, k) + static_cast<std::size_t>(face_direction(t.type, t.local[2 * i + k]))];
  };
  std::vector<std::int32_t> C;
  auto consider = [&](std::size_t i) {
    if (broken[i]) return;
    const std::size_t a = side(i, 0), b = side(i, 1);
    if (can_crack[a] && can_crack[b] && 0.5 * (dmg(i, 0) + dmg(i, 1)) >= factor[i]) C.push_back(static_cast<std::int32_t>(i));
  };
  if (!candidates.empty()) {
    std::int32_t prev = -1;
    for (const std::int32_t i : candidates) {
      if (i <= prev || static_cast<std::size_t>(i) >= nf)
        throw Error(ExitCode::internal, "select_faces_to_break: candidates must be increasing face indices");
      consider(static_cast<std::size_t>(i));
      prev = i;
    }
  } else {
    for (std::size_t i = 0; i < nf; ++i) consider(i);
  }
  if (C.empty()) return {};
  const std::int64_t nc = static_cast<std::int64_t>(C.size());
  auto in_c = [&](std::int32_t i) {  // position of face i in C, or -1
    const auto it = std::lower_bound(C.begin(), C.end(), i);
    return it != C.end() && *it == i ? static_cast<std::int64_t>(it - C.begin()) : std::int64_t{-1};
  };
  std::vector<std::int32_t> E;
  E.reserve(2 * C.size());
  for (auto i : C)
    for (std::size_t k = 0; k < 2; ++k) E.push_back(t.elem[2 * static_cast<std::size_t>(i) + k]);
  std::sort(E.begin(), E.end());
  E.erase(std::unique(E.begin(), E.end()), E.end());
  const std::int64_t nel = static_cast<std::int64_t>(E.size());
  auto in_e = [&](std::size_t e) {
    return static_cast<std::size_t>(std::lower_bound(E.begin(), E.end(), static_cast<std::int32_t>(e)) - E.begin());
  };
  // Normal traction n . sigma_f n of an unbroken face (a zero normal gives 0:
  // never preferred, never in tension), sigma_f the mean stress of its elements.
  auto mean_stress = [&](std::size_t i, double* s) {
    const std::size_t a = side(i, 0), b = side(i, 1);
    for (std::size_t k = 0; k < 6; ++k) s[k] = 0.5 * (stress[6 * a + k] + stress[6 * b + k]);
  };
  auto traction = [&](std::size_t i, double* tr) {
    const double* n = &normal[3 * i];
    double s[6];
    mean_stress(i, s);
    tr[0] = s[0] * n[0] + s[3] * n[1] + s[5] * n[2];
    tr[1] = s[3] * n[0] + s[1] * n[1] + s[4] * n[2];
    tr[2] = s[5] * n[0] + s[4] * n[1] + s[2] * n[2];
  };
  auto tn_of = [&](std::size_t i) {
    double tr[3];
    traction(i, tr);
    const double* n = &normal[3 * i];
    return tr[0] * n[0] + tr[1] * n[1] + tr[2] * n[2];
  };
  std::vector<double> tnc(C.size());
#pragma omp parallel for schedule(static) if (nc > 4096)
  for (std::int64_t k = 0; k < nc; ++k) tnc[static_cast<std::size_t>(k)] = tn_of(static_cast<std::size_t>(C[static_cast<std::size_t>(k)]));
  // Per element of E: its face of largest tn among those that `usable` admits
  // (ties: the smaller face index); `tn_at` gives a face's tn.
  auto best_face = [&](std::size_t e, auto&& usable, auto&& tn_at) {
    std::int32_t bf = -1;
    double bt = 0;
    for (std::size_t f = 0; f < fpe; ++f) {
      const std::int32_t i = t.face_of[fpe * e + f];
      if (i < 0 || !usable(i)) continue;
      const double ti = tn_at(i);
      if (bf < 0 || ti > bt || (ti == bt && i < bf)) bf = i, bt = ti;
    }
    return bf;
  };
  // (0) (most_normal_only) per element: its unbroken face of largest tn,
  // chosen before any flaw is looked at.
  std::vector<std::int32_t> most(p.most_normal_only ? E.size() : 0, -1);
  if (p.most_normal_only) {
#pragma omp parallel for schedule(static) if (nel > 4096)
    for (std::int64_t k = 0; k < nel; ++k) {
      const auto e = static_cast<std::size_t>(E[static_cast<std::size_t>(k)]);
      most[static_cast<std::size_t>(k)] = best_face(
          e, [&](std::int32_t i) { return !broken[static_cast<std::size_t>(i)]; },
          [&](std::int32_t i) { return tn_of(static_cast<std::size_t>(i)); });
    }
  }
  // (3): the face is in tension.
  auto in_tension = [&](double tn) { return tn > p.min_normal_traction && tn > 0; };
  // (0) and (3) on C (which meets (1) and (2)).
  std::vector<std::uint8_t> ok(C.size(), 0);
#pragma omp parallel for schedule(static) if (nc > 4096)
  for (std::int64_t kk = 0; kk < nc; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const auto i = C[k];
    if (p.most_normal_only && most[in_e(side(static_cast<std::size_t>(i), 0))] != i &&
        most[in_e(side(static_cast<std::size_t>(i), 1))] != i)
      continue;
    if (in_tension(tnc[k])) ok[k] = 1;
    else if (p.compressive_growth) ok[k] = 2;  // (3') only if it extends a crack (below)
  }
  // The faces that meet (0)-(3) and touch a crack (share a conforming node with a broken face).
  const bool need_touch = p.nucleation_spacing > 0 || p.compressive_growth;
  std::vector<std::uint8_t> touches(need_touch ? C.size() : 0, 0);
  if (need_touch) {
    const std::size_t npf = static_cast<std::size_t>(t.npf);
    if (!nucleation || nucleation->face_node.size() != npf * nf)
      throw Error(ExitCode::internal, "select_faces_to_break: nucleation_spacing or compressive_growth without the crack nodes");
    const NucleationInput& nu = *nucleation;
    for (std::size_t k = 0; k < C.size(); ++k)
      if (ok[k])
        for (std::size_t q = 0; q < npf; ++q)
          if (nu.on_crack[static_cast<std::size_t>(nu.face_node[npf * static_cast<std::size_t>(C[k]) + q])]) touches[k] = 1;
    // (3') a face not in tension breaks only where it carries a crack on.
    for (std::size_t k = 0; k < C.size(); ++k)
      if (ok[k] == 2) ok[k] = touches[k];
  }
  // (5) a new crack is the weakest face of its neighbourhood, and none starts
  // beside a crack that has not come apart.
  if (p.nucleation_spacing > 0) {
    const std::size_t npf = static_cast<std::size_t>(t.npf);
    if (!nucleation->grid || nucleation->centroid.size() != 3 * nf || nucleation->face_node.size() != npf * nf ||
        nucleation->cohesive.size() != nf)
      throw Error(ExitCode::internal, "select_faces_to_break: nucleation_spacing without its per-face inputs");
    const NucleationInput& nu = *nucleation;
    // The faces that meet (1)-(3) and touch a crack grow it; the others would start one.
    auto drive = [&](std::size_t i) { return 0.5 * (dmg(i, 0) + dmg(i, 1)) / factor[i]; };
    std::vector<std::uint8_t> keep(ok);
#pragma omp parallel for schedule(dynamic, 64) if (nc > 4096)
    for (std::int64_t kk = 0; kk < nc; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      if (!ok[k] || touches[k]) continue;
      const auto i = static_cast<std::size_t>(C[k]);
      // (a) no unopened crack within l
      bool held = false;
      for_each_face_within(*nu.grid, nu.centroid, i, p.nucleation_spacing,
                           [&](std::size_t j) { held = held || (broken[j] && nu.cohesive[j]); });
      // (b) of the faces within l that meet (1)-(3), the largest drive
      if (!held) {
        const double di = drive(i);
        for_each_face_within(*nu.grid, nu.centroid, i, p.nucleation_spacing, [&](std::size_t j) {
          if (held || j == i) return;
          const std::int64_t kj = in_c(static_cast<std::int32_t>(j));
          if (kj < 0 || !ok[static_cast<std::size_t>(kj)]) return;
          const double dj = drive(j);
          held = dj > di || (dj == di && j < i);
        });
      }
      if (held) keep[k] = 0;
    }
    ok = std::move(keep);
  }
  // (4) per element: its eligible face of largest tn (the first in face order on ties).
  std::vector<std::uint8_t> chosen(C.size(), 0);
  if (p.one_face_per_element) {
    std::vector<std::int32_t> best(E.size(), -1);
#pragma omp parallel for schedule(static) if (nel > 4096)
    for (std::int64_t k = 0; k < nel; ++k) {
      const auto e = static_cast<std::size_t>(E[static_cast<std::size_t>(k)]);
      best[static_cast<std::size_t>(k)] = best_face(
          e,
          [&](std::int32_t i) {
            const std::int64_t ki = in_c(i);
            return ki >= 0 && ok[static_cast<std::size_t>(ki)] != 0;
          },
          [&](std::int32_t i) { return tnc[static_cast<std::size_t>(in_c(i))]; });
    }
    for (std::size_t k = 0; k < C.size(); ++k)
      if (ok[k]) {
        const auto i = static_cast<std::size_t>(C[k]);
        chosen[k] = best[in_e(side(i, 0))] == C[k] || best[in_e(side(i, 1))] == C[k];
      }
  } else {
    chosen = ok;
  }
  std::vector<BreakingFace> out;
  for (std::size_t k = 0; k < C.size(); ++k) {
    if (!chosen[k]) continue;
    const auto i = static_cast<std::size_t>(C[k]);
    const double* n = &normal[3 * i];
    double tr[3];
    traction(i, tr);
    BreakingFace bf;
    bf.face = C[k];
    bf.tn = tnc[k];
    for (int q = 0; q < 3; ++q) bf.ts[q] = tr[q] - tnc[k] * n[q];
    bf.compressive = !in_tension(tnc[k]);
    out.push_back(bf);
  }
  return out;
}

FaceGrid build_face_grid(std::span<const double> centroid, double cell) {
  if (!(cell > 0) || !std::isfinite(cell) || centroid.size() % 3 != 0)
    throw Error(ExitCode::internal, "build_face_grid: cell must be positive, centroids 3 per face");
  FaceGrid g;
  g.cell = cell;
  const std::size_t nf = centroid.size() / 3;
  double hi[3];
  for (int q = 0; q < 3; ++q) {
    g.lo[q] = std::numeric_limits<double>::infinity();
    hi[q] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t i = 0; i < nf; ++i)
    for (int q = 0; q < 3; ++q) {
      g.lo[q] = std::min(g.lo[q], centroid[3 * i + static_cast<std::size_t>(q)]);
      hi[q] = std::max(hi[q], centroid[3 * i + static_cast<std::size_t>(q)]);
    }
  if (nf == 0)
    for (int q = 0; q < 3; ++q) g.lo[q] = hi[q] = 0;
  for (int q = 0; q < 3; ++q) g.n[q] = static_cast<std::int64_t>(std::floor((hi[q] - g.lo[q]) / cell)) + 1;
  if (static_cast<double>(g.n[0]) * static_cast<double>(g.n[1]) * static_cast<double>(g.n[2]) > 8.0 * static_cast<double>(nf) + 1e6)
    throw input_error("[fracture] nucleation_spacing: " + std::to_string(cell) +
                      " m is too small for this mesh's extent (more cubes than eight per face); use a larger value or 0");
  std::vector<std::int64_t> cube(nf);
  for (std::size_t i = 0; i < nf; ++i) cube[i] = face_cube(g, &centroid[3 * i]);
  g.start.assign(static_cast<std::size_t>(g.n[0] * g.n[1] * g.n[2]) + 1, 0);
  for (auto k : cube) ++g.start[static_cast<std::size_t>(k) + 1];
  for (std::size_t k = 1; k < g.start.size(); ++k) g.start[k] += g.start[k - 1];
  g.items.resize(nf);
  std::vector<std::int32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < nf; ++i) g.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cube[i])]++)] = static_cast<std::int32_t>(i);
  return g;
}

void crack_eligibility(const InsertionParams& p, std::span<const double> damage, std::span<const double> spent,
                       std::span<const double> plastic_rate, std::span<const std::uint8_t> material_can,
                       std::span<double> effective_damage, std::span<std::uint8_t> can_crack) {
  const std::size_t ne = damage.size();
  const std::size_t nd = p.damage_per_crack && ne > 0 ? spent.size() / ne : 1;
  if ((p.damage_per_crack && (spent.size() != nd * ne || nd < 1 || nd > 3)) ||
      (p.require_plastic_flow && plastic_rate.size() != ne) || material_can.size() != ne ||
      effective_damage.size() != nd * ne || can_crack.size() != ne)
    throw Error(ExitCode::internal, "crack_eligibility: per-element arrays of different sizes");
  for (std::size_t e = 0; e < ne; ++e) {
    for (std::size_t d = 0; d < nd; ++d)
      effective_damage[nd * e + d] =
          fracture::effective_damage(p, damage, spent, e, static_cast<int>(d), static_cast<int>(nd));
    can_crack[e] = material_can[e] && (!p.require_plastic_flow || plastic_rate[e] > 0) ? 1 : 0;
  }
}

void spend_damage(const FaceTable& t, std::span<const BreakingFace> faces, std::span<const double> damage,
                  std::span<double> spent) {
  const std::size_t nd = damage.empty() ? 1 : spent.size() / damage.size();
  for (const auto& b : faces) {
    const auto f = static_cast<std::size_t>(b.face);
    for (std::size_t side = 0; side < 2; ++side) {
      const auto e = static_cast<std::size_t>(t.elem[2 * f + side]);
      const std::size_t d = nd == 1 ? 0 : static_cast<std::size_t>(face_direction(t.type, t.local[2 * f + side]));
      spent[nd * e + d] = damage[e];
    }
  }
}

}  // namespace frag::fracture
