// The unit-step response of a second-order system x'' + 2 zeta w x' + w^2 x = w^2 (x(0) = x'(0) = 0)
// in closed form, for under-, critically and over-damped zeta (Ogata, "Modern Control Engineering",
// sec. 5-3), and its first crossing of a level. Used for impedance's predictions.
#pragma once

namespace hstool {

/// x(t) of the unit step.
double secondOrderStep(double w, double zeta, double t);
/// x(t) - 1 of the unit step decayed from 1: the deviation of an initial unit offset released at rest,
/// e^{-zeta w t} (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t) for zeta < 1 (1 - secondOrderStep).
double secondOrderOffsetDecay(double w, double zeta, double t);
/// The first time the step response reaches `level` (bisection on the monotonic rise to the first
/// peak, 200 halvings); -1 when it never does.
double secondOrderCrossing(double w, double zeta, double level);

}  // namespace hstool
