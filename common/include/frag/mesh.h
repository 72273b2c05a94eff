#pragma once
// The mesh: nodes, elements (8-node hexahedra in 3D, 4-node quadrilaterals in
// 2D), parts, materials and node sets, as structures of arrays. Stored in
// mesh.h5 at the root and in run.h5 under /mesh (same layout; docs/formats.md).
//
// Element node order is VTK's: hexahedron bottom face 0-1-2-3 counter-clockwise
// seen from above (+ local zeta), top face 4-5-6-7 above 0-1-2-3; quadrilateral
// 0-1-2-3 counter-clockwise. Every corner Jacobian of a written mesh is positive.
//
// 2D coordinates: plane strain uses (x, y); axisymmetric uses (r, z) stored as
// (x, y) = (r, z). Positions are still stored with 3 components (third = 0).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "frag/h5.h"
#include "frag/vocabulary.h"

namespace frag {

// ElementType, MeshDomain (the model the mesh is for, as the scene's [domain] says),
// nodes_per_element: frag/vocabulary.h.

struct NodeSet {
  std::string name;                 // "symmetry_0", "outer_surface", "probe_<name>", "axis"
  std::string kind;                 // "symmetry" | "rigid_wall" | "velocity" | "surface" | "probe" | "axis"
  std::vector<std::int64_t> nodes;  // node indices (0-based), sorted
  std::array<double, 3> point{0, 0, 0};   // a point of the plane (symmetry, wall) [m]
  std::array<double, 3> normal{0, 0, 0};  // outward unit normal of the plane [-] (0 if not a plane)
  double value = 0;                 // probes: the axial position of the ring [m]
};

struct PartInfo {
  std::string name;
  std::string material;                // material name
  std::array<double, 3> velocity{0, 0, 0};  // initial velocity [m/s]
  bool debris = true;                  // counts as debris (fragfind's default selection)
  double inner_radius = 0, outer_radius = 0, z_min = 0, z_max = 0;  // analytic geometry [m]
};

struct Mesh {
  ElementType type = ElementType::hex8;
  MeshDomain domain = MeshDomain::full3d;
  double sector_angle = 0;             // rad, for sectors (2 pi for full 3D)

  // Nodes
  std::vector<double> x;               // positions, 3 per node [m]
  std::vector<std::int64_t> node_id;   // global node ids (stable across decompositions)

  // Elements
  std::vector<std::int64_t> conn;      // node indices, nodes_per_element per element
  std::vector<std::int64_t> elem_id;   // global element ids
  std::vector<std::int32_t> part;      // index into parts
  std::vector<std::int32_t> material;  // index into materials
  std::vector<double> volume;          // initial volume [m^3]; 2D: ring volume (axisymmetric) or area x 1 m (plane strain)
  std::vector<double> mass;            // initial mass = density x volume [kg]
  std::vector<double> min_scaled_jacobian;  // quality: min over corners of det(J)/(|e1||e2||e3|) [-]
  std::vector<double> aspect_ratio;    // quality: longest over shortest edge [-]

  std::vector<PartInfo> parts;
  std::vector<std::string> materials;  // material names
  std::vector<NodeSet> nodesets;

  std::size_t num_nodes() const { return x.size() / 3; }
  std::size_t num_elements() const { return elem_id.size(); }
  int npe() const { return nodes_per_element(type); }
  const NodeSet* find_nodeset(const std::string& name) const;
};

// Writes the mesh groups (nodes, elements, parts, materials, nodesets) into `g`.
void write_mesh(const h5::Group& g, const Mesh& m);
// Reads and checks them (shapes, units, index ranges); errors name the file and dataset.
Mesh read_mesh(const h5::Group& g);

// Element geometry shared by the mesher, solver and fragfind.
// Corner Jacobian determinants of a hexahedron (8) or quadrilateral (4) given
// its node coordinates (3 per node).
void corner_jacobians(ElementType t, const double* xyz, double* det_out);
double element_volume(ElementType t, MeshDomain d, const double* xyz);  // see Mesh::volume
void element_quality(ElementType t, const double* xyz, double& min_scaled_jac, double& aspect);

// XDMF (ParaView) beside an HDF5 file. `h5_name` is the file name as the XDMF
// refers to it (relative). Fields are element or node datasets in the HDF5
// file, given by their paths.
struct XdmfField {
  std::string name;
  std::string h5_path;    // e.g. "/elements/part"
  bool on_nodes = false;  // Center="Node" else "Cell"
  std::size_t components = 1;
  std::string number_type = "Float";  // "Float" or "Int"
  int precision = 8;
};
struct XdmfGrid {
  std::string name;
  double time = -1;                  // < 0: not part of a time series
  std::string geometry_path;         // node positions, n x 3
  std::string topology_path;         // connectivity
  std::size_t num_nodes = 0, num_elements = 0;
  ElementType type = ElementType::hex8;
  std::vector<XdmfField> fields;
  // A point set (particles) instead of a mesh: topology_path empty, num_elements = points.
  bool points = false;
  // Grids shown with this one at its time (e.g. the particles beside the
  // mesh): the grid and these are written as one spatial collection.
  std::vector<XdmfGrid> beside;
};
// One grid, or a temporal collection when several grids have times.
std::string xdmf_text(const std::string& h5_name, const std::vector<XdmfGrid>& grids);

}  // namespace frag
