#pragma once
// Cohesive law on an opened face (issue #14; solver/fracture/README.md,
// "Cohesive law"): an extrinsic, linearly softening law with an effective
// opening for mixed mode and unloading towards the origin, as a point
// function of the displacement jump at one quadrature point of a face.
//
// Frame: the caller's orthonormal face frame (n, s1, s2), n from side a to
// side b. Opening (jump) delta = x_b - x_a = (dn, ds1, ds2); traction T =
// (Tn, Ts1, Ts2): the force per area on side a is +T (towards b), on side b
// -T, so that positive Tn holds the faces together and T . d(delta) is the
// work done against the law.
//
//   effective opening   d = sqrt(<dn>^2 + beta^2 (ds1^2 + ds2^2)),  <x> = max(x, 0)
//   envelope            t(d) = sigma_c (1 - d / delta_c) for d < delta_c, 0 beyond,
//                       delta_c = 2 G_c / sigma_c (the triangle's area is G_c)
//   traction            T = (t / d) (<dn>, beta^2 ds1, beta^2 ds2)
//   loading (d >= d_max): t = t(d), d_max = d
//   unloading / reloading (d < d_max): t = k d towards the origin, with the
//       slope k = t(d_max) / d_max, bounded by k_max (> 0): k = min(t(d_max) / d_max, k_max)
//
// Bounded unloading: just after insertion d_max is tiny and the slope to the
// origin, t(d_max) / d_max, unbounded; an explicit step is stable on it only
// while dt^2 A k (1/m_a + 1/m_b) < 4 for the pair. The caller bounds it with
// k_max (crack_insert: m* / (A dt^2) at insertion, a quarter of the stable
// limit). Where the bound acts (d_max < t(d_max) / k_max, a few microns: about
// the elastic stretch of one element at the traction), the traction drops
// from t(d_max) to k_max d_max when the face turns to close: the difference
// is dissipated (the state functions below book it), never created, and the
// traction stays continuous at the origin, where the closing contact takes
// over. Once d_max is past t(d_max) / k_max the line to the origin is the
// flatter one and the bound plays no part.
//
// Insertion (time continuity, Papoulia, Sam and Vavasis 2003): sigma_c is
// the face's effective traction when it breaks, sqrt(tn^2 + |ts|^2 / beta^2)
// (tn > 0), and at zero opening the law returns that traction itself, so the
// force across the face does not jump when the nodes split.
//
// Compression (dn < 0): no cohesive normal traction (the interpenetration is
// the contact's to resist); the shear part acts through beta |ds|.
//
// Energy per area, exact state functions (no integration error): with
// W(d_max) the work along the envelope, sigma_c d_max (1 - d_max / (2 delta_c))
// (G_c beyond delta_c), and k the unloading slope,
//   stored      psi = k d^2 / 2   (given back on unloading),
//   dissipated  D = W(d_max) - k d_max^2 / 2   (sigma_c min(d_max, delta_c) / 2 where
//               k = t(d_max) / d_max; G_c once d_max >= delta_c; non-decreasing in d_max),
// and the work done on the face since insertion is D + psi.
#include <cstdint>
#include <limits>

namespace frag::fracture {

struct CohesiveParams {
  double fracture_energy = 0;   // G_c, fracture energy per area [J/m^2]
  double shear_weight = 1;      // beta, weight of the tangential opening in the effective opening [-]
};

// State of one quadrature point of an opened face (set at insertion, changed by cohesive_traction).
struct CohesiveState {
  double sigma_c = 0;           // effective traction at insertion, the peak of the envelope [Pa]
  double delta_c = 0;           // effective opening at which the traction reaches zero, 2 G_c / sigma_c [m]
  double delta_max = 0;         // largest effective opening reached [m]
  double dissipated = 0;        // dissipated energy per area, G_c min(delta_max / delta_c, 1) [J/m^2]
  double t0[3] = {0, 0, 0};     // traction at insertion in the face frame (n, s1, s2) [Pa]
  double k_max = 0;             // largest unloading slope, traction per opening (0: unbounded) [Pa/m]
};

// State of a face that breaks with traction (tn, ts1, ts2) in the face frame
// [Pa]. Throws frag::Error (bad_input) when G_c <= 0, beta < 0, or the
// effective traction is not positive (no tension and no shear with beta > 0).
CohesiveState cohesive_insert(const CohesiveParams& p, double tn, double ts1, double ts2);

// Traction [Pa] at the opening (dn, ds1, ds2) [m]; updates d_max and the
// dissipated energy. Returns the effective traction t [Pa].
double cohesive_traction(const CohesiveParams& p, CohesiveState& s, const double opening[3], double traction[3]);

// One pair's whole update in one pass (what the cycle needs of it): the
// traction as cohesive_traction, and from the same effective opening the
// stored energy and the unloading slope after the update, each the number
// cohesive_stored_energy and cohesive_unloading_slope would give.
struct CohesiveUpdate {
  double teff = 0;     // effective traction (cohesive_traction's return) [Pa]
  double deff = 0;     // effective opening [m]
  double slope = 0;    // unloading slope after the update (cohesive_unloading_slope) [Pa/m]
  double stored = 0;   // stored energy per area after the update (cohesive_stored_energy) [J/m^2]
};
CohesiveUpdate cohesive_update(const CohesiveParams& p, CohesiveState& s, const double opening[3], double traction[3]);

// Effective opening of (dn, ds1, ds2) [m].
double cohesive_effective_opening(const CohesiveParams& p, const double opening[3]);
// Damage d_max / delta_c clipped to 1 [-]; 1 = traction-free for good.
// A pair with no cohesive zone (cohesive_released: delta_c = 0) is fully released.
inline double cohesive_damage(const CohesiveState& s) {
  return s.delta_c > 0 ? (s.delta_max < s.delta_c ? s.delta_max / s.delta_c : 1.0) : 1.0;
}
// d_max / delta_c, the opening the snapshots carry: +inf for a released pair.
inline double cohesive_opening_ratio(const CohesiveState& s) {
  return s.delta_c > 0 ? s.delta_max / s.delta_c : std::numeric_limits<double>::infinity();
}
// The state of a face that broke in compression (crack_insertion.h, (3')):
// no cohesive zone (sigma_c = delta_c = 0), no traction at any opening, nothing
// stored or dissipated; only the closing penalty acts on it.
inline CohesiveState cohesive_released() { return CohesiveState{}; }
// Energy the face gives back if unloaded from `opening` [J/m^2].
double cohesive_stored_energy(const CohesiveParams& p, const CohesiveState& s, const double opening[3]);
// Slope of the unloading branch at the present d_max, t(d_max) / d_max
// bounded by k_max [Pa/m]; 0 before the face has opened.
double cohesive_unloading_slope(const CohesiveState& s);

// Elastic constants of a material from its shear modulus G [Pa], density rho
// [kg/m^3] and bulk sound speed c0 [m/s] (K = rho c0^2, E = 9 K G / (3 K + G),
// nu = (3 K - 2 G) / (2 (3 K + G))).
struct ElasticConstants {
  double bulk = 0;              // K [Pa]
  double young = 0;             // E [Pa]
  double poisson = 0;           // nu [-]
  double plane_strain_young() const { return young / (1 - poisson * poisson); }  // E' [Pa]
};
ElasticConstants elastic_constants(double shear_modulus, double density, double c0);

// Fracture energy from the fracture toughness, G_c = K_f^2 (1 - nu^2) / E = K_f^2 / E'
// (Irwin 1957, plane strain) [J/m^2]; K_f [Pa m^1/2].
double fracture_energy_from_toughness(double K_f, const ElasticConstants& el);

// Length of the cohesive zone ahead of a crack tip, (pi / 8) E' G_c / sigma_c^2
// [m] (Rice 1968; Falk, Needleman and Rice 2001): the element size must be a
// fraction of it for the law to be resolved.
double cohesive_zone_length(const ElasticConstants& el, double G_c, double sigma_c);

}  // namespace frag::fracture
