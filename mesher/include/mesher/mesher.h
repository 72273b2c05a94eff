#pragma once
// The mesher: builds the mesh of a scene's parts with gmsh.
//
// Geometry. Parts are coaxial cylinders along z. Their radii cut the cross-
// section into radial bands: a solid core (an O-grid: in each sub-sector of at
// most 90 degrees a central kite block and two blocks out to the arc, so that
// no element is degenerate on the axis) and annuli (structured, wall_elements
// through each hollow part). Their z ends cut the length into axial segments.
// gmsh meshes the cross-section with transfinite, recombined surfaces and
// extrudes it through the segments in layers (3D: hexahedra), or meshes the
// cross-section (plane strain) or the r-z rectangles (axisymmetric) as
// quadrilaterals. A (band, segment) block belongs to the part that covers it;
// blocks no part covers are dropped. Every node is shared where blocks meet.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "frag/mesh.h"
#include "frag/scene.h"

namespace frag::mesher {

struct Options {
  double size = 0;          // target element size [m] (scene [mesh] size unless overridden)
  double axial_size = 0;    // element size along z [m]
  int wall_elements = 10;   // elements through each hollow part
  double core_ratio = 0.6;  // O-grid central block half-width over the core radius
  double max_memory = 8e9;  // refuse resolutions whose estimate is above this [B]
};

// The options from a scene's [mesh] section.
Options options_from_scene(const Scene& scene);

// What the mesh will be, computed before meshing.
struct Plan {
  int sub_sectors = 0;           // sub-sectors of at most 90 degrees
  int around_per_half = 0;       // divisions along each half sub-sector arc (n_c)
  int core_radial = 0;           // radial divisions of the O-grid's outer blocks (3D, plane strain)
  std::size_t elements = 0;      // elements meshed (including blocks no part covers)
  std::size_t elements_kept = 0; // elements written
  std::size_t nodes_estimate = 0;
  double memory_estimate = 0;    // peak bytes, estimated
  int elements_around = 0;       // elements around the full modelled angle
};
Plan plan(const Scene& scene, const Options& opt);  // bad_input error if the geometry is not supported

// Builds the mesh. Throws bad_input (with the estimate) if the plan's memory is over opt.max_memory.
Mesh build_mesh(const Scene& scene, const Options& opt, Plan* plan_out = nullptr);

// Topology checks (tests and the mesher's own self-check).
struct Topology {
  std::size_t nodes = 0, edges = 0, faces = 0, cells = 0;
  long long euler() const;        // V - E + F - C (3D), V - E + F (2D; faces = cells)
  std::size_t orphan_nodes = 0;   // nodes no element uses
  std::size_t duplicate_nodes = 0;  // distinct nodes at the same position (within 1e-9 of the size)
  std::size_t overshared_faces = 0;  // faces (2D: edges) used by more than two elements
};
Topology topology(const Mesh& m, double tol);

// Faces (3D: 4 nodes; 2D: edges, 2 nodes) used by one element only: the body's surface.
std::vector<std::vector<std::int64_t>> boundary_faces(const Mesh& m);

}  // namespace frag::mesher
