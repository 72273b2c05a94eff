// Which faces break. See solver/crack_insertion.h.
#include "solver/crack_insertion.h"

#include <cmath>
#include <limits>
#include <string>

#include "frag/error.h"

namespace frag::fracture {

std::vector<BreakingFace> select_faces_to_break(const InsertionParams& p, const FaceTable& t,
                                                std::span<const std::uint8_t> broken, std::span<const double> normal,
                                                std::span<const double> factor, std::span<const double> damage,
                                                std::span<const double> stress, std::span<const std::uint8_t> can_crack,
                                                const NucleationInput* nucleation) {
  const std::size_t nf = t.size(), ne = damage.size(), fpe = static_cast<std::size_t>(t.fpe);
  if (broken.size() != nf || normal.size() != 3 * nf || factor.size() != nf || stress.size() != 6 * ne ||
      can_crack.size() != ne || t.face_of.size() != fpe * ne)
    throw Error(ExitCode::internal, "select_faces_to_break: array sizes do not match the face table and elements");
  // Normal traction n . sigma_f n of every unbroken face with a normal (a
  // zero normal gives 0: never preferred, never in tension).
  std::vector<double> tn(nf, -1.0);
#pragma omp parallel for schedule(static) if (nf > 4096)
  for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(nf); ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    if (broken[i]) continue;
    const std::size_t a = static_cast<std::size_t>(t.elem[2 * i]), b = static_cast<std::size_t>(t.elem[2 * i + 1]);
    const double* n = &normal[3 * i];
    double s[6];
    for (int k = 0; k < 6; ++k) s[k] = 0.5 * (stress[6 * a + static_cast<std::size_t>(k)] + stress[6 * b + static_cast<std::size_t>(k)]);
    const double tx = s[0] * n[0] + s[3] * n[1] + s[5] * n[2];
    const double ty = s[3] * n[0] + s[1] * n[1] + s[4] * n[2];
    const double tz = s[5] * n[0] + s[4] * n[1] + s[2] * n[2];
    tn[i] = tx * n[0] + ty * n[1] + tz * n[2];
  }
  // (0) (most_normal_only) per element: its unbroken face of largest tn (ties:
  // the smaller face index), chosen before any flaw is looked at.
  std::vector<std::int32_t> most(p.most_normal_only ? ne : 0, -1);
  auto best_face = [&](std::size_t e, auto&& usable) {
    std::int32_t bf = -1;
    for (std::size_t f = 0; f < fpe; ++f) {
      const std::int32_t i = t.face_of[fpe * e + f];
      if (i < 0 || !usable(static_cast<std::size_t>(i))) continue;
      if (bf < 0 || tn[static_cast<std::size_t>(i)] > tn[static_cast<std::size_t>(bf)] ||
          (tn[static_cast<std::size_t>(i)] == tn[static_cast<std::size_t>(bf)] && i < bf))
        bf = i;
    }
    return bf;
  };
  if (p.most_normal_only) {
#pragma omp parallel for schedule(static) if (ne > 4096)
    for (std::int64_t ee = 0; ee < static_cast<std::int64_t>(ne); ++ee) {
      const auto e = static_cast<std::size_t>(ee);
      if (can_crack[e]) most[e] = best_face(e, [&](std::size_t i) { return !broken[i]; });
    }
  }
  // (3): the face is in tension.
  auto in_tension = [&](std::size_t i) { return tn[i] > p.min_normal_traction && tn[i] > 0; };
  // (1)-(3) per face.
  std::vector<std::uint8_t> ok(nf, 0);
#pragma omp parallel for schedule(static) if (nf > 4096)
  for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(nf); ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    if (broken[i]) continue;
    const std::size_t a = static_cast<std::size_t>(t.elem[2 * i]), b = static_cast<std::size_t>(t.elem[2 * i + 1]);
    if (!can_crack[a] || !can_crack[b]) continue;
    if (p.most_normal_only && most[a] != static_cast<std::int32_t>(i) && most[b] != static_cast<std::int32_t>(i)) continue;
    if (!(0.5 * (damage[a] + damage[b]) >= factor[i])) continue;
    if (in_tension(i)) ok[i] = 1;
    else if (p.compressive_growth) ok[i] = 2;  // (3') only if it extends a crack (below)
  }
  // The faces that meet (0)-(2) and touch a crack (share a conforming node with a broken face).
  const bool need_touch = p.nucleation_spacing > 0 || p.compressive_growth;
  std::vector<std::uint8_t> touches(need_touch ? nf : 0, 0);
  if (need_touch) {
    const std::size_t npf = static_cast<std::size_t>(t.npf);
    if (!nucleation || nucleation->face_node.size() != npf * nf)
      throw Error(ExitCode::internal, "select_faces_to_break: nucleation_spacing or compressive_growth without the crack nodes");
    const NucleationInput& nu = *nucleation;
    for (std::size_t i = 0; i < nf; ++i)
      if (ok[i])
        for (std::size_t k = 0; k < npf; ++k)
          if (nu.on_crack[static_cast<std::size_t>(nu.face_node[npf * i + k])]) touches[i] = 1;
    // (3') a face not in tension breaks only where it carries a crack on.
    for (std::size_t i = 0; i < nf; ++i)
      if (ok[i] == 2) ok[i] = touches[i];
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
    auto drive = [&](std::size_t i) {
      const std::size_t a = static_cast<std::size_t>(t.elem[2 * i]), b = static_cast<std::size_t>(t.elem[2 * i + 1]);
      return 0.5 * (damage[a] + damage[b]) / factor[i];
    };
    // (a) the faces that could start a crack and have no unopened crack within l
    std::vector<std::uint8_t> cand(nf, 0);
#pragma omp parallel for schedule(dynamic, 64) if (nf > 4096)
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(nf); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (!ok[i] || touches[i]) continue;
      bool held = false;
      for_each_face_within(*nu.grid, nu.centroid, i, p.nucleation_spacing,
                           [&](std::size_t j) { held = held || (broken[j] && nu.cohesive[j]); });
      cand[i] = held ? 0 : 1;
    }
    // (b) of the faces within l that meet (1)-(3), the largest drive
    std::vector<std::uint8_t> keep(ok);
#pragma omp parallel for schedule(dynamic, 64) if (nf > 4096)
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(nf); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (!ok[i] || touches[i]) continue;
      if (!cand[i]) {
        keep[i] = 0;
        continue;
      }
      const double di = drive(i);
      bool held = false;
      for_each_face_within(*nu.grid, nu.centroid, i, p.nucleation_spacing, [&](std::size_t j) {
        if (held || j == i || !ok[j]) return;
        const double dj = drive(j);
        held = dj > di || (dj == di && j < i);
      });
      if (held) keep[i] = 0;
    }
    ok = std::move(keep);
  }
  // (4) per element: its eligible face of largest tn (the first in face order on ties).
  std::vector<std::uint8_t> chosen(nf, 0);
  if (p.one_face_per_element) {
    std::vector<std::int32_t> best(ne, -1);
#pragma omp parallel for schedule(static) if (ne > 4096)
    for (std::int64_t ee = 0; ee < static_cast<std::int64_t>(ne); ++ee) {
      const std::size_t e = static_cast<std::size_t>(ee);
      best[e] = best_face(e, [&](std::size_t i) { return ok[i] != 0; });
    }
    for (std::size_t i = 0; i < nf; ++i)
      if (ok[i]) {
        const std::int32_t fi = static_cast<std::int32_t>(i);
        chosen[i] = best[static_cast<std::size_t>(t.elem[2 * i])] == fi || best[static_cast<std::size_t>(t.elem[2 * i + 1])] == fi;
      }
  } else {
    chosen = ok;
  }
  std::vector<BreakingFace> out;
  for (std::size_t i = 0; i < nf; ++i) {
    if (!chosen[i]) continue;
    const std::size_t a = static_cast<std::size_t>(t.elem[2 * i]), b = static_cast<std::size_t>(t.elem[2 * i + 1]);
    const double* n = &normal[3 * i];
    double s[6];
    for (int k = 0; k < 6; ++k) s[k] = 0.5 * (stress[6 * a + static_cast<std::size_t>(k)] + stress[6 * b + static_cast<std::size_t>(k)]);
    const double tr[3] = {s[0] * n[0] + s[3] * n[1] + s[5] * n[2], s[3] * n[0] + s[1] * n[1] + s[4] * n[2],
                          s[5] * n[0] + s[4] * n[1] + s[2] * n[2]};
    BreakingFace bf;
    bf.face = static_cast<std::int32_t>(i);
    bf.tn = tn[i];
    for (int k = 0; k < 3; ++k) bf.ts[k] = tr[k] - tn[i] * n[k];
    bf.compressive = !in_tension(i);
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
  if ((p.damage_per_crack && spent.size() != ne) || (p.require_plastic_flow && plastic_rate.size() != ne) ||
      material_can.size() != ne || effective_damage.size() != ne || can_crack.size() != ne)
    throw Error(ExitCode::internal, "crack_eligibility: per-element arrays of different sizes");
  for (std::size_t e = 0; e < ne; ++e) {
    effective_damage[e] = fracture::effective_damage(p, damage, spent, e);
    can_crack[e] = material_can[e] && (!p.require_plastic_flow || plastic_rate[e] > 0) ? 1 : 0;
  }
}

void spend_damage(const FaceTable& t, std::span<const BreakingFace> faces, std::span<const double> damage,
                  std::span<double> spent) {
  for (const auto& b : faces) {
    const auto f = static_cast<std::size_t>(b.face);
    for (std::size_t side = 0; side < 2; ++side) {
      const auto e = static_cast<std::size_t>(t.elem[2 * f + side]);
      spent[e] = damage[e];
    }
  }
}

}  // namespace frag::fracture
