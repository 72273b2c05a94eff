#pragma once
// fragfind kernels: free functions over arrays, no I/O, no hidden state.
//
//   adjacency      elements sharing a face / edge / node (hex8 and quad4)
//   components     union-find over that adjacency, restricted to the alive elements
//   numbering      fragments by decreasing mass, ties by the smallest global
//                  element id; sums taken in global-id order so the result is
//                  bitwise independent of the element order and the thread count
//   properties     mass, centre, momentum, energy, angular momentum, inertia,
//                  principal axes, principal-axis box, symmetry planes, part
//   geometry       convex hull and optimal oriented box (CGAL, geometry_cgal.cpp)
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "frag/fragments_file.h"
#include "frag/mesh.h"

namespace frag::fragfind {

enum class Connectivity { face, edge, node };
const char* to_string(Connectivity c);
Connectivity connectivity_from_string(const std::string& s);  // usage error if not face|edge|node

// Compressed rows: the entries of row i are items[offset[i] .. offset[i+1]).
struct Csr {
  std::vector<std::int64_t> offset;  // rows + 1 entries [index]
  std::vector<std::int64_t> items;   // [index]
  std::size_t rows() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::span<const std::int64_t> row(std::size_t i) const {
    return {items.data() + offset[i], static_cast<std::size_t>(offset[i + 1] - offset[i])};
  }
};

// Elements of each node (rows = num_nodes), each row ascending.
Csr node_elements(std::span<const std::int64_t> conn, int npe, std::size_t num_nodes);

// Neighbours of each element (rows = elements, each row ascending, no self):
// elements sharing a whole face (hex8: 4 nodes of one of its 6 faces; quad4: an
// edge), an edge (hex8: 2 nodes of one of its 12 edges; quad4: an edge, as for
// face) or any node. Linear in the number of elements for a bounded valence.
Csr element_adjacency(ElementType type, std::span<const std::int64_t> conn, std::size_t num_nodes,
                      Connectivity c);

// Union-find with path halving and union by smaller index (deterministic roots).
class UnionFind {
 public:
  explicit UnionFind(std::size_t n);
  std::int64_t find(std::int64_t a);
  void unite(std::int64_t a, std::int64_t b);

 private:
  std::vector<std::int64_t> parent_;
};

// Component root of each alive element (-1 for the others): two alive elements
// are in one component when a chain of adjacent alive elements joins them.
std::vector<std::int64_t> components(const Csr& adjacency, std::span<const std::uint8_t> alive);

// Fragments numbered by decreasing mass; equal masses by the smallest global
// element id. `elements` lists each fragment's elements in ascending global id.
struct Numbering {
  std::vector<std::int64_t> element_fragment;  // per element: fragment id or kNotDebris [index]
  Csr elements;                                 // rows = fragments: element indices, ascending global id
  std::vector<double> mass;                     // per fragment [kg]
  std::vector<std::int64_t> first_element;      // per fragment: smallest global element id [index]
};
Numbering number_fragments(std::span<const std::int64_t> root, std::span<const double> elem_mass,
                           std::span<const std::int64_t> elem_gid);


// What the per-fragment properties read.
struct FragmentInputs {
  ElementType type = ElementType::hex8;
  std::span<const std::int64_t> conn;      // npe per element [index]
  std::span<const double> x;               // current node positions, 3 per node [m]
  std::span<const double> v;               // node velocities, 3 per node [m/s]
  std::span<const double> elem_mass;       // element masses [kg]
  std::span<const std::int32_t> elem_part; // [index]
  std::span<const std::int32_t> elem_material;  // [index]
  std::span<const std::uint32_t> node_planes;   // per node: bit i set when on symmetry plane i (empty: none)
  int num_parts = 0, num_materials = 0;
};

struct PropertyParams {
  bool hulls = true;                  // convex hull volume and area (3D)
  long long obb_min_elements = -1;    // optimal oriented box for fragments of at least this many elements; -1 none
};

// Keeps the fragments of mass >= limit (ids stay in decreasing mass order),
// marks the elements of the others kLumped and returns their sums (mass,
// momentum, kinetic energy with the lumped nodal masses, as for fragments).
LumpedClass lump_below(const FragmentInputs& in, Numbering& num, double mass_limit);

// Fills every column of `out` (resized to the number of fragments) except the
// CGAL ones when the params say not to (left NaN). Parallel over fragments;
// each fragment's sums in the order of `num.elements`, so the numbers do not
// depend on the thread count.
void fragment_properties(const FragmentInputs& in, const Numbering& num, const PropertyParams& p, Fragments& out);

// ---- single-fragment pieces (exposed for tests) ------------------------------
// Inertia tensor (xx yy zz xy yz zx) about `c` of one element of mass m at
// uniform density over its current shape (2x2x2 Gauss points; quad4: 2x2 in
// the plane). Adds to `I`.
void add_element_inertia(ElementType type, const double* xyz, double mass, const double c[3], double I[6]);
// Eigen-decomposition of a symmetric tensor: values descending, axes rows.
void principal_axes(const double I[6], double values[3], double axes[9]);
// Box along the given axes (rows) around the points: lengths descending with
// their axes reordered to match.
void axis_box(std::span<const double> pts, const double axes_in[9], double lengths[3], double axes_out[9]);

// CGAL (geometry_cgal.cpp). Points 3 per point.
struct HullResult {
  double volume = 0;  // [m^3]
  double area = 0;    // [m^2]
};
// Convex hull; NaN for fewer than 4 points or a flat set.
HullResult convex_hull(std::span<const double> pts);
// CGAL's optimal oriented bounding box: edge lengths descending.
std::array<double, 3> optimal_box(std::span<const double> pts);

}  // namespace frag::fragfind
