#pragma once
// Crack topology: cracks that open along element faces (hexahedra) or edges
// (quadrilaterals) by splitting the nodes the broken faces join (issue #14;
// solver/fracture/README.md, "Cracks along faces").
//
// Three steps, all kernels over plain arrays:
//  1. build_face_table, once, on the conforming mesh (before any split): the
//     interior faces, each the pair of elements that share it, with a global
//     face id that depends only on global element ids and the elements' own
//     node order (not on storage order, thread count or partition).
//  2. The caller flags faces as broken (crack_insertion.h chooses which).
//  3. split_nodes on the current connectivity: each node of a newly broken
//     face gets one copy per group of its elements still joined across
//     unbroken faces at that node. It rewrites the connectivity and returns
//     the new nodes (parent, global id, the element corners moved to them);
//     extend_per_node, distribute_corner_shares and extend_node_set then
//     bring the caller's per-node arrays, lumped masses and node sets along.
//
// Invariant kept by split_nodes: the two sides of an unbroken face always
// reference the same nodes (an unbroken face joins its two elements at each
// of its nodes, so they are in one group there). A broken face may still
// share some or all nodes: a node splits only once the broken faces cut its
// element star in two (a crack front, or a lone broken face, splits nothing).
//
// Boundary faces (one element) are not in the table and never break: a face
// on a symmetry plane or the outer surface has no partner to separate from
// (README, "Boundary faces").
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "frag/error.h"
#include "frag/vocabulary.h"

namespace frag::fracture {

// Faces of the 8-node hexahedron in VTK order (solver/hex8.h kFaces: same face
// numbering), each wound so that (x2 - x0) x (x3 - x1) points out of the element.
inline constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
// Edges of the 4-node quadrilateral (0-1-2-3 counter-clockwise): edge k from
// node k to node k + 1; its outward normal is the tangent turned clockwise.
inline constexpr int kQuadEdges[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};

inline int faces_per_element(ElementType t) { return t == ElementType::hex8 ? 6 : 4; }
inline int nodes_per_face(ElementType t) { return t == ElementType::hex8 ? 4 : 2; }
// The direction of local face f: which pair of opposite faces it is one of
// (hexahedron: {0, 1}, {2, 4}, {3, 5} -> 0, 1, 2; quadrilateral edges {0, 2},
// {1, 3} -> 0, 1), and the number of such pairs.
inline int face_directions(ElementType t) { return t == ElementType::hex8 ? 3 : 2; }
inline int face_direction(ElementType t, int f) {
  if (t == ElementType::hex8) return f < 2 ? 0 : (f == 2 || f == 4 ? 1 : 2);
  return f % 2;
}
// Corner (0..npe-1) of node k of local face f.
inline int face_corner(ElementType t, int f, int k) { return t == ElementType::hex8 ? kHexFaces[f][k] : kQuadEdges[f][k]; }

// The interior faces of a mesh, in increasing face id. Side a is the element
// of smaller global id, side b the other; the face's normal (face_geometry on
// side a's winding) points from a to b.
//
// Face id = faces_per_element * (global id of side a) + (local face of side a):
// unique, below faces_per_element * (largest global element id + 1), and the
// same on any storage order, thread count or partition.
struct FaceTable {
  ElementType type = ElementType::hex8;
  int fpe = 6;                         // faces per element: 6 (hex8), 4 (quad4) [count]
  int npf = 4;                         // nodes per face: 4 (hex8), 2 (quad4) [count]
  std::vector<std::int64_t> id;        // global face id, increasing [id]
  std::vector<std::int32_t> elem;      // 2 per face: side a (smaller global id), side b [local element index]
  std::vector<std::int8_t> local;      // 2 per face: the local face of side a, of side b [0, fpe)
  std::vector<std::int8_t> match;      // npf per face: node k of side a's face is node match[k] of side b's face [0, npf)
  std::vector<std::int32_t> face_of;   // fpe per element: the face at (element, local face), -1 on the boundary [face index]
  std::size_t size() const { return id.size(); }
};

// Builds the table from a conforming connectivity (npe local node indices per
// element, VTK order) and the global element ids. Throws frag::Error when a
// face is shared by more than two elements or two elements share one with
// mismatched nodes. Cost O(ne log ne), once.
FaceTable build_face_table(ElementType type, std::span<const std::int32_t> conn, std::span<const std::int64_t> elem_id);

// Current nodes of face `face` on side 0 (a) and side 1 (b), in side a's
// winding (node k of both lists came from one node of the conforming mesh):
// the node pairs across which a cohesive law acts. nodes has npf entries.
void face_nodes(const FaceTable& t, std::span<const std::int32_t> conn, std::int32_t face, int side,
                std::span<std::int32_t> nodes);

// The new nodes made by one call of split_nodes. New node j has local index
// first_new + j; new nodes are numbered in increasing global id.
struct SplitResult {
  std::size_t first_new = 0;                // number of nodes before the call [count]
  std::vector<std::int32_t> parent;         // per new node: the node it was copied from, always one that existed
                                            //   before the call (below first_new) [local node index]
  std::vector<std::int64_t> id;             // per new node: its global id [id]
  std::vector<std::int32_t> corner_offset;  // size() + 1: corners of new node j are corner[corner_offset[j] ..
  std::vector<std::int32_t> corner;         //   corner_offset[j+1]), each npe * element + corner [index]
  std::size_t size() const { return parent.size(); }
};

// Splits the nodes of the faces in `faces` (the faces broken since the last
// call; passing every broken face is also correct, only slower) on the current
// connectivity `conn` (rewritten in place), with the broken flags `broken`
// (one per face of the table, 1 = broken).
//
// At a node: union-find over the elements around it, joined across the faces
// that contain the node and are not broken; the group holding the smallest
// global element id keeps the node, each other group gets a new node whose
// global id is
//     new_id_base + npe * g + c,
// g the smallest global element id of the group and c the corner of the node
// in element g. new_id_base must exceed every global node id of the original
// mesh (e.g. the largest + 1, a global reduction once in MPI). The corner
// (g, c) identifies the parent's original node, so the id depends only on
// global element ids and the broken set, and incremental splitting gives the
// ids of a one-shot split of the same final broken set (README proves both).
// Serial and deterministic; cost O(ne npe) for one pass over conn plus the
// stars of the nodes examined.
//
// `removed` (optional, one flag per element, nonzero = the element has left
// the mesh: converted to a particle or eroded): such an element joins
// nothing and is in no group; its corners stay on the node they are on. An
// element that leaves can thereby cut a node's star in two without a broken
// face (two elements that met across it, or whose only link round the node
// ran through it); pass its faces in `faces` to split its nodes then. The
// invariant above holds for faces between two elements still in the mesh.
SplitResult split_nodes(const FaceTable& t, std::span<const std::uint8_t> broken, std::span<const std::int32_t> faces,
                        std::span<std::int32_t> conn, std::span<const std::int64_t> elem_id, std::size_t num_nodes,
                        std::int64_t new_id_base, std::span<const std::uint8_t> removed = {});

// Appends one entry per new node to a per-node array of `ncomp` components
// (positions, velocities, ids of boundary conditions...): copies the parent's.
template <class T>
void extend_per_node(const SplitResult& r, std::vector<T>& a, std::size_t ncomp = 1) {
  if (a.size() != ncomp * r.first_new)
    throw Error(ExitCode::internal, "extend_per_node: the array does not hold " + std::to_string(ncomp) +
                                        " entries per node before the split");
  a.resize(ncomp * (r.first_new + r.size()));
  for (std::size_t j = 0; j < r.size(); ++j)
    for (std::size_t k = 0; k < ncomp; ++k)
      a[ncomp * (r.first_new + j) + k] = a[ncomp * static_cast<std::size_t>(r.parent[j]) + k];
}

// Additive nodal quantities gathered from element corners (lumped mass m_e/npe
// per corner; in axisymmetry whatever corner weights the caller lumps): each
// new node takes the sum of corner_share over its corners and its parent gives
// up exactly that, so the total is unchanged to round-off. corner_share has
// npe entries per element (index npe * e + c); nodal has first_new entries and
// is extended.
void distribute_corner_shares(const SplitResult& r, std::span<const double> corner_share, std::vector<double>& nodal);

// A sorted node set (symmetry plane, wall, surface, probe): adds the new nodes
// whose parents belong to it, keeping it sorted. Copies stay on the planes
// their parents were on.
template <class I>
void extend_node_set(const SplitResult& r, std::vector<I>& set) {
  const std::size_t n0 = set.size();
  for (std::size_t j = 0; j < r.size(); ++j) {
    const I p = static_cast<I>(r.parent[j]);  // a node that existed before the call
    const auto it = std::lower_bound(set.begin(), set.begin() + static_cast<std::ptrdiff_t>(n0), p);
    if (it != set.begin() + static_cast<std::ptrdiff_t>(n0) && *it == p) set.push_back(static_cast<I>(r.first_new + j));
  }
  // The appended indices are above every old one and increasing: the set stays sorted.
}

// Geometry of one face from its npf node positions (3 per node, in the table's
// winding of side a). hex8: the vector area of the bilinear face,
// (x2 - x0) x (x3 - x1) / 2 (exact), its unit normal and the node average.
// quad4: the edge's length times 1 m (plane strain) or its ring area
// 2 pi L (r0 + r1)/2 (axisymmetric, (x, y) = (r, z)), the in-plane normal
// (tangent turned clockwise), the midpoint.
struct FaceGeometry {
  double area = 0;                      // [m^2]
  double normal[3] = {0, 0, 0};         // unit normal, from side a to side b [-]
  double centroid[3] = {0, 0, 0};       // [m]
};
FaceGeometry face_geometry(ElementType type, MeshDomain domain, std::span<const double> xyz);

// The area each node of a face stands for, the integral of its shape function
// over the face (nodal quadrature of a cohesive law: node pair k carries
// T_k times this) [m^2]; npf values. hex8: 2 x 2 Gauss points on the bilinear
// face (exact for a plane face); quad4: L / 2 (plane strain), 2 pi L (2 r_k +
// r_other) / 6 (axisymmetric). They add up to the face's area (exactly for
// plane faces and edges).
void face_node_areas(ElementType type, MeshDomain domain, std::span<const double> xyz, std::span<double> area);

}  // namespace frag::fracture
