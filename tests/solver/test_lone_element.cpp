// A lone hexahedron in free flight (a one-element fragment): it neither
// gains energy nor yields. Two defects made it do both (docs/physics.md,
// "Johnson-Cook strength" and "Time step"; solver/README.md, "A lone
// hexahedron that gained energy"): the stress increment of the
// mid-step added in the frame of the end of the step, and a stable step that
// switched with the sign of the element's volume rate at every half period
// of its vibration. Before the fixes, a 1 mm iron cube spinning at 3e3 rad/s
// reached the yield stress from round-off within 5,000 cycles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "solver/tensor6.h"
#include "solver_test_util.h"

using namespace frag::solver;

namespace {

constexpr double kSide = 1e-3;  // [m]

// Velocity of a corner at (x, y, z) from the cube's centre [m/s].
using Field = std::array<double, 3> (*)(double x, double y, double z, double a);

struct Flight {
  double kinetic0 = 0, internal_max = 0, eps_p = 0;
  double vm_first = 0, vm_last = 0;  // largest von Mises stress over the first and the last window [Pa]
  double kinetic_end = 0, internal_end = 0, hourglass_end = 0;
};

// Runs `cycles` cycles of a free cube whose corners start with `field` (with
// amplitude a), plus, when `noise` > 0, random velocities of that size.
Flight fly(Field field, double a, double noise, int cycles, int window, const Params& prm = Params{}) {
  frag::Mesh m = solver_test::make_box(1, 1, 1, kSide, kSide, kSide, {"armco_iron"});
  SolverSetup su = solver_test::setup_for(m, prm);
  su.initial_velocity.assign(3 * m.num_nodes(), 0.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const auto v = field(m.x[3 * i] - 0.5 * kSide, m.x[3 * i + 1] - 0.5 * kSide, m.x[3 * i + 2] - 0.5 * kSide, a);
    for (int c = 0; c < 3; ++c) su.initial_velocity[3 * i + static_cast<std::size_t>(c)] = v[static_cast<std::size_t>(c)] + noise * nd(rng);
  }
  Simulation sim(m, su);
  Flight f;
  f.kinetic0 = sim.energy().kinetic;
  for (int n = 0; n < cycles; ++n) {
    sim.step(1.0);
    const double vm = frag::mat::von_mises6(&sim.state().s[0]);
    if (n < window) f.vm_first = std::max(f.vm_first, vm);
    if (n >= cycles - window) f.vm_last = std::max(f.vm_last, vm);
    f.internal_max = std::max(f.internal_max, sim.energy().internal);
  }
  f.eps_p = sim.state().hist.eps_p[0];
  f.kinetic_end = sim.energy().kinetic;
  f.internal_end = sim.energy().internal;
  f.hourglass_end = sim.energy().hourglass;
  return f;
}

std::array<double, 3> spin_z(double x, double y, double, double w) { return {-w * y, w * x, 0.0}; }
// A pure shear vibration (a free mode of the cube) on top of the spin.
std::array<double, 3> spin_and_shear(double x, double y, double, double w) {
  const double g = 1.5e3;  // shear rate [1/s]: corners at 0.75 m/s
  return {-w * y + g * y, w * x + g * x, 0.0};
}

}  // namespace

// A rigid spin stays a rigid spin: the only stress is the centripetal one,
// rho w^2 L^2 ~ 1e4 Pa, whose strain energy is ~1e-15 J, against a kinetic
// energy of 1.8e-5 J. Before the step's fix, round-off grew into a vibration
// that reached the yield stress by cycle 5,000 (internal energy 1e-3 J).
TEST(LoneElement, RigidSpinStaysRigid) {
  const Flight f = fly(spin_z, 3e3, 0.0, 20000, 2000);
  EXPECT_EQ(f.eps_p, 0.0);
  EXPECT_LT(f.internal_max, 1e-6 * f.kinetic0);
  EXPECT_NEAR(f.kinetic_end, f.kinetic0, 1e-6 * f.kinetic0);
}

// An elastic vibration of a spinning cube does not grow: its largest von
// Mises stress over the last 5,000 of 100,000 cycles (12 ms, six turns) is
// no larger than over the first 5,000, within the exchange between the
// cube's shear modes that the rotation makes (a fifth), and it never yields
// (its von Mises stress, about 56 MPa, is a third of the yield stress). Before the rotation's fix the
// same cube reached the yield stress within 10,000 cycles.
TEST(LoneElement, VibrationOfASpinningCubeStaysBounded) {
  const Flight f = fly(spin_and_shear, 3e3, 0.0, 100000, 5000);
  EXPECT_EQ(f.eps_p, 0.0);
  EXPECT_GT(f.vm_first, 0.0);
  EXPECT_LT(f.vm_last, 1.2 * f.vm_first) << "first " << f.vm_first << " Pa, last " << f.vm_last << " Pa";
}

// Random corner velocities of about 1 m/s (spin, vibration and hourglass
// motion together) on a cube that spins at 2e4 rad/s: no yielding, and the
// vibration does not grow.
TEST(LoneElement, RandomMotionOfAFastSpinningCubeStaysBounded) {
  const Flight f = fly(spin_z, 2e4, 1.0, 100000, 5000);
  EXPECT_EQ(f.eps_p, 0.0);
  EXPECT_LT(f.vm_last, 1.2 * f.vm_first) << "first " << f.vm_first << " Pa, last " << f.vm_last << " Pa";
}

// The stiffness hourglass form on a cube with random corner velocities of
// about 1 m/s (hourglass modes among them) and no imposed spin: the work
// booked against its hourglass springs is their energy, which cannot exceed
// what the cube was given (its initial kinetic energy). Booking Q^n . qh
// instead of the springs' energy change added k (qh dt)^2 / 2 at every step:
// 0.14 J after 100,000 cycles against 1e-5 J of motion.
TEST(LoneElement, StiffnessHourglassWorkIsTheSpringsEnergy) {
  Params prm;
  prm.hourglass_form = HourglassForm::stiffness;
  const Flight f = fly(spin_z, 0.0, 1.0, 100000, 5000, prm);
  EXPECT_EQ(f.eps_p, 0.0);
  EXPECT_GT(f.hourglass_end, 0.0);
  EXPECT_LT(f.hourglass_end, f.kinetic0);
}
