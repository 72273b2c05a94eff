// Keys of the scene's geometry sections: [scene], [[part]], [explosive],
// [mesh], [domain], [[boundary]], [[probe]] (owned by the mesher).
#include "scene_spec_detail.h"

namespace frag::detail {

SectionSpec spec_scene() {
  return {"scene", "The study: its name, the random seed of every stage, the materials library.", false,
          {
              {"name", KeyKind::string, Dim::none, "", "short name of the scene (used in output names)"},
              {"description", KeyKind::string, Dim::none, "\"\"", "free text"},
              {"seed", KeyKind::integer, Dim::none, "1", "random seed (Weibull factors, sub-grid draws)", Range::non_negative(9007199254740991.0)},
              {"materials_file", KeyKind::string, Dim::none, "\"\"",
               "a materials library to use instead of the built-in data/materials.toml (path relative to the scene)"},
          }};
}

SectionSpec spec_part() {
  return {"part", "A coaxial cylinder along z: hollow (inner_radius > 0, a casing) or solid (a fill, a bar). "
                  "Parts may not overlap; a solid fill may extend beyond a casing at either end.",
          true,
          {
              {"name", KeyKind::string, Dim::none, "", "part name"},
              {"material", KeyKind::string, Dim::none, "", "material name in the library"},
              {"inner_radius", KeyKind::number, Dim::length, "0.0", "inner radius (0: solid)", Range::non_negative(100.0)},
              {"outer_radius", KeyKind::number, Dim::length, "", "outer radius", Range::positive(100.0)},
              {"z_min", KeyKind::number, Dim::length, "", "axial start", Range::magnitude(100.0)},
              {"z_max", KeyKind::number, Dim::length, "", "axial end", Range::magnitude(100.0)},
              {"velocity", KeyKind::vector3, Dim::velocity, "[0.0, 0.0, 0.0]", "initial velocity (2D: (v_r, v_z) or (v_x, v_y); see Vectors above)", Range::magnitude(1.0e5)},
              {"debris", KeyKind::boolean, Dim::none, "", "counts as debris for fragfind (default: true, false for explosives)", true},
          }};
}

SectionSpec spec_explosive() {
  return {"explosive", "The charge and its initiation (programmed burn).", false,
          {
              {"part", KeyKind::string, Dim::none, "", "the part that detonates (default: the part whose material has a JWL equation of state)", true},
              {"initiation_point", KeyKind::vector3, Dim::length, "",
               "detonation point (2D: (r, z) or (x, y); default: on the axis at the charge's z_min face, in plane strain the section's centre (0, 0))", true, {}, Range::magnitude(100.0)},
              {"burn", KeyKind::string, Dim::none, "\"lighting_time\"",
               "programmed-burn form (docs/physics.md, \"Programmed burn\"): lighting_time (F from the lighting time only; "
               "LS-DYNA's BETA = 2), lighting_time_and_compression (the larger of the two; BETA = 0) or compression "
               "(F from compression only; BETA = 1)",
               false, {"lighting_time", "lighting_time_and_compression", "compression"}},
              {"compression_threshold", KeyKind::number, Dim::none, "0.01",
               "compression 1 - rho0/rho below which compression lights nothing (the compression forms only; 0 = "
               "LS-DYNA's F2 exactly, which lights on round-off)", Range::half_open(0.0, 1.0)},
          }};
}

SectionSpec spec_mesh() {
  return {"mesh", "Mesh resolution.", false,
          {
              {"size", KeyKind::number, Dim::length, "", "target element size (around and along; radial in a solid core)", Range::positive(10.0)},
              {"wall_elements", KeyKind::integer, Dim::none, "10", "elements through the thickness of each hollow part", Range::closed(1, 100000)},
              {"axial_size", KeyKind::number, Dim::length, "", "element size along z (default: size)", true, {}, Range::positive(10.0)},
              {"core_ratio", KeyKind::number, Dim::none, "0.6",
               "O-grid of a solid core: half-width of the central block over the core radius (0.2 to 0.8)", Range::closed(0.2, 0.8)},
              {"max_memory", KeyKind::number, Dim::bytes, "\"8 GB\"",
               "refuse (before meshing) a resolution whose estimated memory is above this", Range::positive(1.0e15)},
          }};
}

SectionSpec spec_domain() {
  return {"domain", "Which part of the cylinder is modelled.", false,
          {
              {"kind", KeyKind::string, Dim::none, "\"full3d\"", "full3d, sector (3D, symmetry planes), axisymmetric (2D r-z), plane_strain (2D x-y section)",
               false, {"full3d", "sector", "axisymmetric", "plane_strain"}},
              {"sector_angle", KeyKind::number, Dim::angle, "\"90 deg\"",
               "angle of a sector (3D sector or plane-strain section): 360/k degrees for an integer k", Range::positive(2 * units::pi)},
              {"section_z", KeyKind::number, Dim::length, "", "plane strain: the axial position of the section", true, {}, Range::magnitude(100.0)},
          }};
}

SectionSpec spec_boundary() {
  return {"boundary", "A boundary plane on the nodes that lie in it (sector symmetry planes are added by themselves).", true,
          {
              {"kind", KeyKind::string, Dim::none, "",
               "symmetry (a bilateral plane: its nodes never leave it), rigid_wall (unilateral contact on every node: "
               "a node is held only while the wall pushes it and leaves when it moves away; Coulomb friction) or "
               "velocity (prescribed)",
               false, {"symmetry", "rigid_wall", "velocity"}},
              {"point", KeyKind::vector3, Dim::length, "[0.0, 0.0, 0.0]", "a point of the plane (in 2D of the line: (r, z) or (x, y))", Range::magnitude(100.0)},
              {"normal", KeyKind::vector3, Dim::none, "", "outward normal of the plane (2D: in the model's plane, (n_r, n_z) or (n_x, n_y))", Range::magnitude(1.0e6)},
              {"velocity", KeyKind::vector3, Dim::velocity, "[0.0, 0.0, 0.0]", "prescribed velocity (kind = velocity; 2D: in the model's plane)", Range::magnitude(1.0e5)},
              {"friction", KeyKind::number, Dim::none, "0.0",
               "rigid_wall: Coulomb friction coefficient mu (a node in contact slides with its tangential velocity "
               "cut by mu times the normal one the wall removes, or sticks; the work is the energy balance's "
               "friction_work)", Range::non_negative(100.0)},
          }};
}

SectionSpec spec_probe() {
  return {"probe", "A ring of the outer surface whose mean radius and radial velocity are recorded.", true,
          {
              {"name", KeyKind::string, Dim::none, "", "probe name"},
              {"z", KeyKind::number, Dim::length, "", "axial position (the nearest ring of nodes is used)", Range::magnitude(100.0)},
          }};
}

}  // namespace frag::detail
