#pragma once
// The conversion phase of a cycle (issue #4; docs/physics.md, "Damage, variability,
// conversion"): after update_materials, every active element is tested
// against the enabled [fracture] criteria; those that meet one leave the mesh
// and become SPH particles, through solver_fracture's convert_element (the
// exact mass, momentum and energy bookkeeping; nodes whose elements are all
// gone carry no mass). Conversions are applied serially in increasing global
// element id, so the result does not depend on the thread count.
//
// A cycle in which an element tangles (non-positive Jacobian) is handled by
// the driver's retry loop (driver.h advance_cycle): when the geometric criteria are on, the tangled elements
// are converted at the start-of-cycle state and the cycle is repeated; only
// an element that no criterion catches leads to the halving retries and,
// after them, the numerical-failure stop.
#include <cstdint>
#include <span>
#include <vector>

#include "frag/vocabulary.h"
#include "solver/sph_particles.h"
#include "solver/state.h"

namespace frag::solver {

// The first criterion (frag::Criterion order) that element e meets in the
// state st with its nodes at nodes.x; Criterion::none when none is met or the
// element is already converted.
frag::Criterion element_criterion(const Params& prm, const MaterialModel& mm, const Nodes& nodes,
                                  const Elements& el, const ElementState& st, std::size_t e);

// Active elements that element_criterion flags, with their criteria
// (parallel over elements; the list is in increasing local index).
struct ConversionList {
  std::vector<std::int32_t> element;       // local element index [index]
  std::vector<frag::Criterion> criterion;  // criterion that fired
  std::size_t size() const { return element.size(); }
};
ConversionList find_failed_elements(const Params& prm, const std::vector<MaterialModel>& models,
                                    const Nodes& nodes, const Elements& el, const ElementState& st);

// Active elements whose corner Jacobian or volume is not positive at the node
// positions nodes.x, or whose mid-step volume (x - dt/2 v) is not (what makes
// update_kinematics fail), in increasing index.
std::vector<std::int32_t> tangled_elements(const Nodes& nodes, const Elements& el, double dt);

// Converts the listed elements (in increasing global id): each becomes a
// particle appended to `particles` with the element's material, density,
// deviatoric stress and pressure, history, strain rate st.d, the time, the
// criterion, its source element (global id) and K_rel. The nodes lose the
// element's corner shares (mass/npe + carried; nodes.mass); active_per_node is
// kept up to date. The element's state in st is copied into `other` (the
// second time level), so that both hold the state at conversion.
// keep (per element; empty: all): a distributed run converts its ghost
// elements too, as their owner does, but appends only its owned elements'
// particles (the driver then shares them, Simulation::new_particles).
//
// Erosion (prm.fracture.erodes: a solid part's element flagged by a
// distortion criterion, distorted_solids = "erode"; docs/physics.md, "Erosion
// of distorted elements"): the element leaves the mesh (status eroded) and
// its mass stays on the mesh. The share s_a of each corner a (mass/npe +
// carried) goes to the corners of the other active elements at that node, in
// proportion to their masses (Elements::carried), so that a node's mass stays
// the sum of its active elements' corner shares. A node that it leaves with
// no active element (an orphaned corner) merges into the element's other
// nodes, in equal parts and perfectly inelastic (mass and momentum kept; the
// kinetic energy lost is booked with the element's internal energy as
// eroded), and leaves the integration. An element none of whose nodes has
// another active element is a piece of one element: it converts (a particle
// of all its nodes' mass).
struct ConversionOutcome {
  std::size_t converted = 0;   // elements that became particles
  std::size_t eroded = 0;      // elements eroded (no particle: their mass stays on the mesh)
  double eroded_energy = 0;    // their internal energy and the kinetic energy their merged corners lost [J]
};
ConversionOutcome convert_failed_elements(const Params& prm, const std::vector<MaterialModel>& models,
                                          const ConversionList& list, Nodes& nodes, Elements& el, ElementState& st,
                                          ElementState& other, std::span<std::int32_t> active_per_node,
                                          frag::sph::Particles& particles, double time,
                                          std::span<const std::uint8_t> keep = {});

}  // namespace frag::solver
