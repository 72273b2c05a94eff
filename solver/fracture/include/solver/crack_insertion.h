#pragma once
// Which faces break (issue #14; solver/fracture/README.md, "Which faces
// break"). A kernel over the face table (crack_topology.h) and per-element
// arrays; the caller then sets the broken flags, calls split_nodes and starts
// a cohesive state (cohesive.h) from the traction returned here.
//
// An interior face i between elements a and b breaks in a call when
//   (0) (most_normal_only) it is, among the unbroken faces of a or among those
//       of b, the one with the largest tn (defined in (3); ties: the smaller
//       face id), whatever the faces' flaws: a tensile crack runs normal to
//       the largest principal stress, and the flaws decide when, not which
//       way. Without it, each face of an element has its own flaw and the
//       weakest face in any tension opens first, so that a hoop-stressed
//       ring opens faces normal to the radius and the axis as often as the
//       ones normal to the hoop stress;
//   (1) both elements may crack (material with damage, not converted: `can_crack`);
//   (2) its damage reaches one: (D_a + D_b) / (2 f_i) >= 1, D the elements'
//       Johnson-Cook damage accumulated with element factor 1, f_i the face's
//       flaw factor (weibull_face_factors);
//   (3) it is in tension: tn = n . sigma_f n > min_normal_traction, sigma_f =
//       (sigma_a + sigma_b) / 2 the mean Cauchy stress of the two elements
//       (tension positive), n the face's unit normal;
//   (3') (compressive_growth) or, if it is not in tension, it extends a
//       crack: it shares a node of the conforming mesh with a broken face.
//       Material whose Johnson-Cook damage has reached its factor has failed
//       whatever the sign of the normal stress (the Johnson-Cook fracture
//       strain is a function of the triaxiality, and in compressive shear it
//       is larger, not infinite); the crack that reaches it from a tensile
//       region runs on through it. Such a face is held shut by the closing
//       penalty and carries no cohesive traction: its fracture energy was the
//       plastic work that took the damage to failure (crack_phase.h);
//   (4) (one_face_per_element) it is, among the faces of a or of b that meet
//       (1)-(3), the one with the largest tn (ties: the smaller face id): the
//       face most normal to the largest principal stress, since n . sigma n
//       is largest for n along the principal direction of the largest
//       principal stress. Each element opens at most one new face per call;
//   (5) (nucleation_spacing l > 0) a face that shares no node of the
//       conforming mesh with a broken face starts a new crack (a nucleation;
//       a face that does share one extends a crack and is not held by this
//       rule). It may break only if, among the faces whose conforming
//       centroids lie within l of its own,
//         (a) no broken face is still in its cohesive phase (some node pair
//             short of delta_c, or not yet apart): a crack that has not
//             come apart is the one crack of its neighbourhood, which then
//             grows from its front or waits for it to open;
//         (b) no other face that meets (1)-(3) has a larger drive
//             (D_a + D_b) / (2 f) (ties: the smaller face index): a crack
//             starts at the weakest point of a flaw, a local maximum of the
//             drive over l. Faces beside a crack that still flow and have
//             a larger drive hold the faces just outside l too, until the
//             crack's release stops them flowing (1): new cracks start only
//             beyond the release, as in Mott's (1947) picture.
//       Without it, a region of one flaw (the field's correlation length)
//       reaches its factor at once and every other face in it breaks in one
//       step, (4) alternating between the two faces of each element: many
//       parallel part-through cracks share the opening, and the finer the
//       mesh the more of them, so that fewer come through the wall.
// The traction sigma_f n on the face is returned for the cohesive law.
//
// Before that, the caller's per-element inputs come from crack_eligibility:
//   - (release shielding, require_plastic_flow) an element may crack only
//     while it flows plastically (plastic strain rate > 0 in the last step).
//     A crack's release unloads the material around it, which then stops
//     flowing: Mott's (1947) shielding, the mechanism that spaces the cracks
//     of a stretching ring (Grady 2006, ch. 2). Damage grows only with
//     plastic strain, but an element that reached its factor before the
//     release arrived would otherwise still open a face after it.
//   - (damage_per_crack) the damage D in (2) is what the element has
//     accumulated since one of its faces last broke (spend_damage). In a
//     crack-band reading (Bazant and Oh 1983) an element at damage 1 holds
//     one crack; once that crack is on one of its faces, a second crack
//     through the element needs new damage. Without this rule an element
//     past its factor opens one face per cycle until it is a free piece of
//     one element, which is the conversion mode's pile-up again.
//
// Order-free: each face's answer depends only on its own and its two
// elements' data, so the result (increasing face index = increasing face id)
// is the same on any thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/crack_topology.h"

namespace frag::fracture {

struct InsertionParams {
  double min_normal_traction = 0;    // (3): least normal traction for a face to break [Pa]
  bool one_face_per_element = true;  // (4) on; off: every face that meets (1)-(3) breaks
  bool most_normal_only = true;      // (0) on: only an element's face of largest tn may break (before the flaws)
  bool require_plastic_flow = true;  // crack_eligibility: only elements flowing plastically may crack
  bool damage_per_crack = false;     // crack_eligibility: damage counts from the element's last broken face
  bool damage_per_direction = false; // with damage_per_crack: from its last broken face parallel to the face
  double nucleation_spacing = 0;     // (5): l [m]; 0 off
  bool compressive_growth = false;   // (3'): a face that extends a crack breaks without tension
};

// Faces binned by their conforming centroid in cubes of side `cell`, for the
// neighbourhood queries of rule (5). Built once.
struct FaceGrid {
  double cell = 0;
  double lo[3] = {0, 0, 0};
  std::int64_t n[3] = {0, 0, 0};
  std::vector<std::int32_t> start;  // per cube (x fastest): first entry in `items`; one more entry at the end
  std::vector<std::int32_t> items;  // face indices, increasing within a cube
};
FaceGrid build_face_grid(std::span<const double> centroid, double cell);

// The cube of point x (clamped to the grid).
inline std::int64_t face_cube(const FaceGrid& g, const double* x) {
  std::int64_t k[3];
  for (int q = 0; q < 3; ++q) {
    const double c = std::floor((x[q] - g.lo[q]) / g.cell);
    k[q] = std::clamp(static_cast<std::int64_t>(c < 0 ? 0 : c), std::int64_t{0}, g.n[q] - 1);
  }
  return (k[2] * g.n[1] + k[1]) * g.n[0] + k[0];
}

// Calls f(j) for every face j whose centroid lies within r of face i's
// (i included), in increasing cube then face order. r <= g.cell.
template <class F>
void for_each_face_within(const FaceGrid& g, std::span<const double> centroid, std::size_t i, double r, F&& f) {
  const double* x = &centroid[3 * i];
  std::int64_t k[3];
  for (int q = 0; q < 3; ++q)
    k[q] = std::clamp(static_cast<std::int64_t>(std::floor((x[q] - g.lo[q]) / g.cell)), std::int64_t{0}, g.n[q] - 1);
  const double r2 = r * r;
  for (std::int64_t c2 = std::max<std::int64_t>(k[2] - 1, 0); c2 <= std::min(k[2] + 1, g.n[2] - 1); ++c2)
    for (std::int64_t c1 = std::max<std::int64_t>(k[1] - 1, 0); c1 <= std::min(k[1] + 1, g.n[1] - 1); ++c1)
      for (std::int64_t c0 = std::max<std::int64_t>(k[0] - 1, 0); c0 <= std::min(k[0] + 1, g.n[0] - 1); ++c0) {
        const auto cube = static_cast<std::size_t>((c2 * g.n[1] + c1) * g.n[0] + c0);
        for (std::int32_t s = g.start[cube]; s < g.start[cube + 1]; ++s) {
          const auto j = static_cast<std::size_t>(g.items[static_cast<std::size_t>(s)]);
          const double* y = &centroid[3 * j];
          const double dx = y[0] - x[0], dy = y[1] - x[1], dz = y[2] - x[2];
          if (dx * dx + dy * dy + dz * dz <= r2) f(j);
        }
      }
}

// Rule (5)'s inputs: per face (table order) its conforming centroid (3 per
// face) [m] and its npf conforming nodes [index], and whether a broken face is
// still in its cohesive phase (cohesive); per conforming node, whether it is
// a node of a broken face (on_crack). A face touches a crack when one of its
// conforming nodes is on_crack; this is looked up only for the faces that
// meet (1)-(3).
struct NucleationInput {
  const FaceGrid* grid = nullptr;
  std::span<const double> centroid;
  std::span<const std::int32_t> face_node;
  std::span<const std::uint8_t> on_crack;
  std::span<const std::uint8_t> cohesive;
};

struct BreakingFace {
  std::int32_t face = -1;            // index in the face table [index]
  double tn = 0;                     // normal traction n . sigma_f n [Pa]
  double ts[3] = {0, 0, 0};          // tangential traction sigma_f n - tn n, global frame [Pa]
  bool compressive = false;          // broken by (3'): not in tension, it extends a crack
};

// Per face (table order): unit normal (3 per face, face_geometry at the
// current positions; with most_normal_only it must be given for every unbroken
// face of an element that has a face meeting (2), a zero normal counting as
// no tension), flaw factor f_i; per face: broken flag. Per element:
// damage D [-] (or nd values per element, one per face direction, read by
// each face's direction on each side; nd = damage.size() / can_crack.size()), Cauchy stress (6 per element: xx yy zz xy yz zx, tension
// positive: the deviator minus (p + q)) [Pa], can_crack (1 = yes).
// candidates (optional, increasing): a superset of the faces that meet (1)
// and (2), e.g. a screen's; only they are examined (else the whole table).
// Only the stress of the elements on either side of the faces examined and
// of their elements' faces is read.
std::vector<BreakingFace> select_faces_to_break(const InsertionParams& p, const FaceTable& t,
                                                std::span<const std::uint8_t> broken, std::span<const double> normal,
                                                std::span<const double> factor, std::span<const double> damage,
                                                std::span<const double> stress, std::span<const std::uint8_t> can_crack,
                                                const NucleationInput* nucleation = nullptr,
                                                std::span<const std::int32_t> candidates = {});

// How many spent-damage values an element keeps: one, or one per face
// direction (crack_topology.h, face_direction) with damage_per_direction.
inline int spent_per_element(const InsertionParams& p, ElementType t) {
  return p.damage_per_crack && p.damage_per_direction ? face_directions(t) : 1;
}

// The damage of element e that may open a face of direction d: D - spent with
// damage_per_crack (spent: nd values per element, nd = spent_per_element; d
// is ignored for nd = 1), else D.
inline double effective_damage(const InsertionParams& p, std::span<const double> damage, std::span<const double> spent,
                               std::size_t e, int d = 0, int nd = 1) {
  return p.damage_per_crack ? damage[e] - spent[static_cast<std::size_t>(nd) * e + static_cast<std::size_t>(nd > 1 ? d : 0)]
                            : damage[e];
}

// Per element (and face direction): the damage that may open a face (D -
// spent with damage_per_crack, else D) and whether the element may crack
// (`material_can` (material with damage, not converted) and, with
// require_plastic_flow, plastic strain rate > 0). spent and effective_damage
// hold nd values per element (nd = spent.size() / damage.size(): 1, or the
// face directions with damage_per_direction), can_crack one.
void crack_eligibility(const InsertionParams& p, std::span<const double> damage, std::span<const double> spent,
                       std::span<const double> plastic_rate, std::span<const std::uint8_t> material_can,
                       std::span<double> effective_damage, std::span<std::uint8_t> can_crack);

// After faces break: each of their two elements has spent its present damage
// (spent[e] = damage[e]; with nd = spent.size() / damage.size() > 1 values per
// element, only the broken face's direction on each side).
void spend_damage(const FaceTable& t, std::span<const BreakingFace> faces, std::span<const double> damage,
                  std::span<double> spent);

}  // namespace frag::fracture
