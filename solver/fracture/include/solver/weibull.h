#pragma once
// Weibull variability of the fracture strain (paper eq. (6)).
//
// Each element's Johnson-Cook fracture strain (4) is multiplied by a factor f
// drawn from a three-parameter Weibull distribution
//     F(f) = 1 - exp(-((f - f0) / lambda)^k),  f >= f0,
// with shape k, scale lambda and cut-off (location) f0. Its mean is
// f0 + lambda Gamma(1 + 1/k) and its variance lambda^2 (Gamma(1 + 2/k) - Gamma(1 + 1/k)^2).
//
// Weakest-link size effect (option): an element of volume V takes the scale
// lambda (V_ref / V)^(1/k), so that the probability that a volume survives a
// strain does not depend on how finely it is meshed (a volume V made of n
// elements of V/n survives with the same probability as one element of V).
//
// Reproducibility: the factors are drawn with GSL's MT19937 seeded with the
// scene's seed, one draw per element in increasing global element id, whatever
// the order of the elements in memory and the thread count. A domain-decomposed
// run draws the same sequence on every rank and keeps its own elements' draws
// (1,000,000 draws take about 20 ms).
#include <cstdint>
#include <span>

namespace frag::fracture {

struct WeibullParams {
  double shape = 4.0;        // k [-]
  double scale = 0.5;        // lambda [-]
  double cutoff = 0.55;      // f0 [-], the smallest factor
  bool volume_scaling = false;
  double reference_volume = 8e-9;  // V_ref [m^3] (a 2 mm cube, the paper's element)
};

double weibull_mean(const WeibullParams& p);      // f0 + lambda Gamma(1 + 1/k)
double weibull_variance(const WeibullParams& p);  // lambda^2 (Gamma(1 + 2/k) - Gamma(1 + 1/k)^2)
double weibull_cdf(const WeibullParams& p, double f, double volume = 0);  // F(f); volume used with volume_scaling

// Fills factor[i] for the elements with global ids global_id[i] (any order) and
// volumes volume[i] [m^3] (used with volume_scaling). Ids must be unique and
// below max_id (the number of elements in the whole mesh).
void weibull_factors(const WeibullParams& p, std::uint64_t seed, std::span<const std::int64_t> global_id,
                     std::span<const double> volume, std::int64_t max_id, std::span<double> factor);

// Per-face factors for cracks along faces (crack_topology.h; README, "Flaws
// that do not change with the mesh"): the same three-parameter distribution,
// drawn per interior face, with the weakest-link scale taken over the face
// AREA, lambda (A_ref / A)^(1/k): a surface of area A cut into n faces of
// A / n then survives a factor with the probability one face of A would, so
// the strength of a given section does not depend on how finely it is meshed.
// The draws are those of weibull_factors with face ids in place of element
// ids (one per face id below max_face_id, in id order) from a stream of their
// own, face_stream_seed(seed), so that the face and element factors of one
// scene are independent.
struct FaceWeibullParams {
  WeibullParams weibull;             // shape, scale, cut-off (its volume fields are not used)
  bool area_scaling = true;          // weakest-link scaling by the face area
  double reference_area = 4e-6;      // A_ref [m^2] (a face of the 2 mm cube, the paper's element)
};
std::uint64_t face_stream_seed(std::uint64_t seed);
double weibull_face_cdf(const FaceWeibullParams& p, double f, double area);
// factor[i] for the faces of ids face_id[i] (FaceTable::id, any order) and
// areas area[i] [m^2]; ids unique and below max_face_id (faces per element
// times the number of elements of the whole mesh).
void weibull_face_factors(const FaceWeibullParams& p, std::uint64_t seed, std::span<const std::int64_t> face_id,
                          std::span<const double> area, std::int64_t max_face_id, std::span<double> factor);

// Factors from a random field with a physical correlation length ell [m]
// (cracks along faces; README, "Flaws that do not change with the mesh"):
// the factor at a point x (a face centroid on the initial mesh, 3 per point)
// is F^-1(Phi(g(x))), F the three-parameter Weibull above (no size scaling),
// Phi the standard normal distribution and g a Gaussian field of unit
// variance: independent standard normals z_j on the nodes of a cubic lattice
// of spacing ell, interpolated trilinearly and renormalised,
//     g(x) = sum_j w_j(x) z_j / sqrt(sum_j w_j(x)^2),
// so that every point has exactly the Weibull distribution, points in one
// lattice cell are strongly correlated and points more than 2 ell apart
// (no lattice node in common) are independent. The field depends only on
// the position, the seed and ell: not on the mesh, its storage order, the
// thread count or the partition; a finer mesh samples the same flaws more
// densely. The lattice variates come from a counter-based hash of (seed,
// lattice node), so that no sequence is drawn.
void weibull_field_factors(const WeibullParams& p, std::uint64_t seed, std::span<const double> points,
                           double correlation_length, std::span<double> factor);

}  // namespace frag::fracture
