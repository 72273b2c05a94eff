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
//   (4) (one_face_per_element) it is, among the faces of a or of b that meet
//       (1)-(3), the one with the largest tn (ties: the smaller face id): the
//       face most normal to the largest principal stress, since n . sigma n
//       is largest for n along the principal direction of the largest
//       principal stress. Each element opens at most one new face per call.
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
//     accumulated since one of its faces last opened (spend_damage). In a
//     crack-band reading (Bazant and Oh 1983) an element at damage 1 holds
//     one crack; once that crack is on one of its faces, a second crack
//     through the element needs new damage. Without this rule an element
//     past its factor opens one face per cycle until it is a free piece of
//     one element, which is the conversion mode's pile-up again.
//
// Order-free: each face's answer depends only on its own and its two
// elements' data, so the result (increasing face index = increasing face id)
// is the same on any thread count.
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
  bool damage_per_crack = true;      // crack_eligibility: damage counts from the element's last opened face
};

struct BreakingFace {
  std::int32_t face = -1;            // index in the face table [index]
  double tn = 0;                     // normal traction n . sigma_f n [Pa]
  double ts[3] = {0, 0, 0};          // tangential traction sigma_f n - tn n, global frame [Pa]
};

// Per face (table order): unit normal (3 per face, face_geometry at the
// current positions; with most_normal_only it must be given for every unbroken
// face of an element that has a face meeting (2), a zero normal counting as
// no tension), flaw factor f_i; per face: broken flag. Per element:
// damage D [-], Cauchy stress (6 per element: xx yy zz xy yz zx, tension
// positive: the deviator minus (p + q)) [Pa], can_crack (1 = yes).
std::vector<BreakingFace> select_faces_to_break(const InsertionParams& p, const FaceTable& t,
                                                std::span<const std::uint8_t> broken, std::span<const double> normal,
                                                std::span<const double> factor, std::span<const double> damage,
                                                std::span<const double> stress, std::span<const std::uint8_t> can_crack);

// The damage of element e that may open a face: D - spent with damage_per_crack, else D.
inline double effective_damage(const InsertionParams& p, std::span<const double> damage, std::span<const double> spent,
                               std::size_t e) {
  return p.damage_per_crack ? damage[e] - spent[e] : damage[e];
}

// Per element: the damage that may open a face (D - spent with
// damage_per_crack, else D) and whether the element may crack (`material_can`
// (material with damage, not converted) and, with require_plastic_flow,
// plastic strain rate > 0). Outputs sized like `damage`.
void crack_eligibility(const InsertionParams& p, std::span<const double> damage, std::span<const double> spent,
                       std::span<const double> plastic_rate, std::span<const std::uint8_t> material_can,
                       std::span<double> effective_damage, std::span<std::uint8_t> can_crack);

// After faces break: each of their two elements has spent its present damage
// (spent[e] = damage[e]).
void spend_damage(const FaceTable& t, std::span<const BreakingFace> faces, std::span<const double> damage,
                  std::span<double> spent);

}  // namespace frag::fracture
