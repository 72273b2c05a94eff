// Names of the shared vocabulary (frag/vocabulary.h).
#include "frag/vocabulary.h"

namespace frag {

const char* to_string(ElementType t) { return t == ElementType::hex8 ? "hex8" : "quad4"; }
const char* to_string(MeshDomain d) {
  switch (d) {
    case MeshDomain::full3d: return "full3d";
    case MeshDomain::sector3d: return "sector3d";
    case MeshDomain::axisymmetric: return "axisymmetric";
    case MeshDomain::plane_strain: return "plane_strain";
  }
  return "?";
}

}  // namespace frag
