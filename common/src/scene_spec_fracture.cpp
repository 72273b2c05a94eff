// Keys of the scene's [fracture] section (the solver's fracture and conversion).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_fracture() {
  return {"fracture",
          "Johnson-Cook damage (4)-(5), Weibull variability of the fracture strain (6), and the criteria that "
          "convert an element to an SPH particle (any enabled one suffices; 0 disables a criterion). Three "
          "switches, each on its own: `enabled` is damage (D, its Weibull factors, conversion or cracks where D "
          "reaches 1, failure_pressure); the distortion criteria (max_volume_ratio, min_volume_ratio, "
          "max_aspect_ratio, min_scaled_jacobian, min_time_step) convert the solid parts' elements when "
          "convert_distorted is on and the explosive's (products') elements when convert_products is on, "
          "with damage on or off.",
          false,
          {
              {"enabled", KeyKind::boolean, Dim::none, "false",
               "damage: accumulate Johnson-Cook damage and convert (or, faces mode, crack) where it fails; "
               "failure_pressure; not the distortion criteria (convert_distorted, convert_products)"},
              {"convert_distorted", KeyKind::boolean, Dim::none, "true",
               "the distortion criteria convert elements of the solid (non-explosive) parts, damage on or off"},
              {"convert_products", KeyKind::boolean, Dim::none, "true",
               "the distortion criteria convert elements of the explosive (detonation products), damage on or off"},
              {"mode", KeyKind::string, Dim::none, "\"conversion\"",
               "how failed material comes apart: \"conversion\" (a failed element becomes a particle) or \"faces\" "
               "(cracks open along element faces with a cohesive law and no mass leaves the fragments; hexahedra "
               "and quadrilaterals, plane strain or axisymmetric; docs/physics.md, \"Cracks along faces\")"},
              {"fracture_energy", KeyKind::number, Dim::none, "0.0",
               "faces mode: fracture energy G_c of the cohesive law in J/m^2 (0: K_f^2 (1 - nu^2) / E with K_f the "
               "[subgrid] fracture_toughness)", Range::non_negative(1e8)},
              {"shear_weight", KeyKind::number, Dim::none, "1.0",
               "faces mode: weight beta of the tangential opening in the cohesive law's effective opening",
               Range::non_negative(1e3)},
              {"min_normal_traction", KeyKind::number, Dim::pressure, "0.0",
               "faces mode: least normal traction for a face to break", Range::non_negative(1e12)},
              {"one_face_per_element", KeyKind::boolean, Dim::none, "true",
               "faces mode: each element opens at most one new face per cycle (the one most normal to the largest "
               "principal stress)"},
              {"most_normal_only", KeyKind::boolean, Dim::none, "true",
               "faces mode: a face may break only if it is, of one of its two elements' unbroken faces, the one "
               "with the largest normal traction (most normal to the largest principal stress); the flaws then "
               "decide when it breaks, not which way the crack runs"},
              {"require_plastic_flow", KeyKind::boolean, Dim::none, "true",
               "faces mode: a face opens only while both its elements flow plastically (plastic strain rate > 0 in "
               "the last step): material that a nearby crack has unloaded stops flowing and does not crack (Mott's "
               "release shielding; docs/physics.md, \"Cracks along faces\")"},
              {"damage_per_crack", KeyKind::boolean, Dim::none, "false",
               "faces mode: an element's damage opens one of its faces; another face of it opens only on damage "
               "accumulated since (the crack-band reading: an element at damage 1 holds one crack). Off: every face "
               "of an element past its flaw factor may break (the Johnson-Cook damage is a scalar; docs/physics.md, "
               "\"Cracks along faces\")"},
              {"damage_per_direction", KeyKind::boolean, Dim::none, "false",
               "faces mode, with damage_per_crack: the damage an element spent on a broken face counts against the "
               "faces parallel to it only (one crack per damage per direction: a face crossing the crack may open "
               "on the same damage, a parallel one needs new damage; multi-directional fixed cracks, de Borst and "
               "Nauta 1985; docs/physics.md, \"Cracks along faces\")"},
              {"closing_penalty", KeyKind::number, Dim::none, "0.5",
               "faces mode: penalty stiffness against closing crack faces, k = closing_penalty m* / dt^2 per node "
               "pair (m* the pair's reduced mass, dt the step at opening), capped per node at 2 (1 - C^2) m* / dt^2 (C the "
               "dt_factor: the room the elements leave under the stable limit 4, halved)",
               Range::closed(0, 2)},
              {"flaw_correlation_length", KeyKind::number, Dim::length, "\"2 mm\"",
               "faces mode: correlation length of the flaw field: the faces' Weibull factors (weibull_shape, "
               "weibull_scale, weibull_cutoff) are read from a random field with this physical length at the face "
               "centroids, so that the flaws do not change with the mesh (0: one independent factor per face, "
               "scaled with its area by face_reference_area)", Range::non_negative(10.0)},
              {"nucleation_spacing", KeyKind::number, Dim::length, "\"2 mm\"",
               "faces mode: a face that starts a new crack (one that touches no broken face) must be the weakest "
               "(largest damage over flaw factor) of the faces within this distance that could start one, and "
               "none starts within it of a crack that has not yet come apart (by default the flaw field's "
               "correlation length: one crack per flaw; 0: off; docs/physics.md, \"Cracks along faces\")",
               Range::non_negative(10.0)},
              {"compressive_growth", KeyKind::boolean, Dim::none, "false",
               "faces mode: a face whose damage has reached its flaw factor and that extends a crack (shares a node "
               "with a broken face) breaks even if it is not in tension; it has no cohesive zone and only the closing "
               "penalty acts on it (failed material in compressive shear carries the crack on; docs/physics.md, "
               "\"Cracks along faces\")"},
              {"face_reference_area", KeyKind::number, Dim::area, "4.0e-6",
               "faces mode: A_ref of the per-face Weibull flaws, scale lambda (A_ref/A)^(1/k) (a face of the 2 mm "
               "cube); the factors use weibull_shape, weibull_scale, weibull_cutoff and are on when weibull is",
               Range::positive(1.0)},
              {"weibull", KeyKind::boolean, Dim::none, "true", "multiply each element's fracture strain by a Weibull factor"},
              {"weibull_shape", KeyKind::number, Dim::none, "4.0", "Weibull shape k", Range::positive(1000.0)},
              {"weibull_scale", KeyKind::number, Dim::none, "0.5", "Weibull scale lambda", Range::positive(1000.0)},
              {"weibull_cutoff", KeyKind::number, Dim::none, "0.55",
               "Weibull location (cut-off) f0; mean = f0 + lambda Gamma(1 + 1/k) (1.0032 with the defaults)", Range::non_negative(1000.0)},
              {"weibull_volume_scaling", KeyKind::boolean, Dim::none, "false",
               "scale lambda by (V_ref/V)^(1/k) per element (weakest link), so refining the mesh keeps the strength"},
              {"weibull_reference_volume", KeyKind::number, Dim::volume, "8.0e-9",
               "V_ref of the volume scaling (a 2 mm cube, the paper's element)", Range::positive(1.0e6)},
              {"convert_on_damage", KeyKind::boolean, Dim::none, "true", "convert when the damage D reaches 1"},
              {"max_volume_ratio", KeyKind::number, Dim::none, "0.0", "convert when V/V0 rises above this (0: off)", Range::non_negative(1.0e6)},
              {"min_volume_ratio", KeyKind::number, Dim::none, "0.0", "convert when V/V0 falls below this (0: off)", Range::half_open(0.0, 1.0)},
              {"max_aspect_ratio", KeyKind::number, Dim::none, "0.0", "convert when the edge aspect ratio exceeds this (0: off)", Range::non_negative(1.0e6)},
              {"min_scaled_jacobian", KeyKind::number, Dim::none, "0.0",
               "skew: convert when the smallest scaled corner Jacobian falls below this (0: off)", Range::half_open(0.0, 1.0)},
              {"min_time_step", KeyKind::number, Dim::time, "0.0", "convert when the element's stable time step falls below this (0: off)", Range::non_negative(1.0)},
              {"failure_pressure", KeyKind::number, Dim::pressure, "0.0",
               "convert when the pressure falls below minus this value, i.e. in tension (0: off; with enabled)", Range::non_negative(1.0e15)},
              {"distorted_solids", KeyKind::string, Dim::none, "\"particles\"",
               "what becomes of a solid part's element that meets a distortion criterion: \"particles\" (it converts "
               "to a particle, like a failed element) or \"erode\" (it leaves the mesh and its mass stays on its "
               "nodes, given to the corners of the elements still there, so that it stays with the fragment; only the "
               "shares of nodes it leaves with no element become a particle; its internal energy is booked as eroded; "
               "hexahedra and plane-strain quadrilaterals, one process; docs/physics.md, \"Erosion of distorted "
               "elements\"). Explosive elements and failed (damaged) ones always become particles"},
              {"particle_motion", KeyKind::string, Dim::none, "\"ballistic\"",
               "how particles move: \"sph\" (pair forces, artificial viscosity and stress, ghosts at the symmetry "
               "planes; 3D, plane strain (2D SPH) and axisymmetric (ring SPH; the axis and planes r = const reflect "
               "without ghosts)) or \"ballistic\" (x += v dt; only the contact acts)"},
              {"particle_contact", KeyKind::boolean, Dim::none, "true",
               "particles push on the boundary faces of the remaining elements, in 2D on their boundary edges (penalty "
               "contact, equal and opposite)"},
          }};
}
}  // namespace frag::detail
