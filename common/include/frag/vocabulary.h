#pragma once
// The vocabulary that the mesh, the scene, the run file and the solver share,
// without HDF5: element types, the modelled domain, and the codes of the
// element fields (conversion criterion, element status). The solver's core
// (its phases and kernels: solver_core, solver_materials, solver_fracture,
// solver_sph) includes this header, never frag/mesh.h or frag/run_file.h, so
// that it compiles and links without HDF5 (common_core; common/CMakeLists.txt).
#include <cstdint>

namespace frag {

enum class ElementType { hex8, quad4 };
// The model a scene describes and its mesh is for (the scene's [domain] kind;
// the mesh file's /mesh attribute "domain").
enum class MeshDomain { full3d, sector3d, axisymmetric, plane_strain };

const char* to_string(ElementType t);  // "hex8", "quad4"
const char* to_string(MeshDomain d);   // "full3d", "sector3d", "axisymmetric", "plane_strain"
inline int nodes_per_element(ElementType t) { return t == ElementType::hex8 ? 8 : 4; }
inline bool is_2d(MeshDomain d) { return d == MeshDomain::axisymmetric || d == MeshDomain::plane_strain; }

// Conversion criterion that turned an element into a particle (elements/criterion, particles/criterion).
enum class Criterion : std::uint8_t {
  none = 0, damage = 1, volume_ratio = 2, aspect_ratio = 3, skew = 4, time_step = 5, failure_pressure = 6
};
// Element status (elements/status).
// eroded: a distorted element that left the mesh with its mass kept on its
// nodes ([fracture] distorted_solids = "erode").
enum class ElementStatus : std::uint8_t { active = 0, converted = 1, eroded = 2 };

}  // namespace frag
