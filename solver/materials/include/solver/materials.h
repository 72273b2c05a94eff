#pragma once
// The material point physics of the solver, one header per piece:
//   tensor6.h        storage of symmetric tensors and spins; Jaumann rotation
//   point_history.h  PointHistory: what each point remembers between steps
//   strength.h       Johnson-Cook flow stress (1)-(3); deviatoric update with radial return and heating
//   eos.h            Mie-Gruneisen, JWL, ideal gas; internal-energy update
//   burn.h           programmed burn (lighting time, burn fraction)
//   viscosity.h      artificial bulk viscosity; wave speed of the stable time step
//   damage.h         Johnson-Cook fracture strain (4) and damage (5)
// Order within a step (what the solver's update_materials does per material):
//   update_deviatoric_stress -> update_burn -> update_energy (EOS) -> update_damage
#include "solver/burn.h"
#include "solver/damage.h"
#include "solver/eos.h"
#include "solver/point_history.h"
#include "solver/strength.h"
#include "solver/tensor6.h"
#include "solver/viscosity.h"
