#pragma once
// The material point physics of the solver, one header per piece:
//   tensor6.h        storage of symmetric tensors and spins; Jaumann rotation
//   point_history.h  PointHistory: what each point remembers between steps
//   strength.h       Johnson-Cook flow stress (1)-(3); deviatoric update with radial return and heating
//   eos.h            Mie-Gruneisen, JWL, ideal gas; internal-energy update
//   burn.h           programmed burn (lighting time, burn fraction)
//   viscosity.h      artificial bulk viscosity; wave speed of the stable time step
//   damage.h         Johnson-Cook fracture strain (4) and damage (5)
// Order within a step (what the solver's update_materials does per material),
// after the kinematics have given D, W at t_{n+1/2} and rho at t_{n+1}:
//   compute_bulk_viscosity   q from tr D, the element length and the sound speed of t_n
//   update_deviatoric_stress s, eps_p, eps_p_rate, temperature; dev_work
//   update_burn              burn fraction (explosives)
//   update_energy            e, p, c2 at t_{n+1} (work of p, s and q)
//   update_damage            damage from this step's plastic increment, triaxiality from p_{n+1}
//   stable_time_step         next dt from c2, G, l and tr D
#include "solver/burn.h"
#include "solver/damage.h"
#include "solver/eos.h"
#include "solver/point_history.h"
#include "solver/strength.h"
#include "solver/tensor6.h"
#include "solver/viscosity.h"
