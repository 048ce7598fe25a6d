// Peaks and level crossings of sampled signals (impact's force and compression). Tested on
// polynomials and closed-form signals in tests/unit/test_numerics.cpp.
#pragma once
#include <cstddef>
#include <utility>
#include <vector>

namespace hstool {

/// Maximum of sampled values V(T) with their time derivatives D: the largest sample, refined inside
/// the step where the derivative changes sign by the cubic Hermite interpolant through the two
/// samples and their derivatives (exact for a cubic). Not across t_kink (a switching instant, where
/// there is no smooth interpolant; negative: none) nor where a value is <= 0 (clipped). Returns
/// (time, value).
std::pair<double, double> refinedMaximum(const std::vector<double>& T, const std::vector<double>& V, const std::vector<double>& D,
                                         double t_kink);
/// The same for the local maximum at sample k (refined in the steps on either side of it).
std::pair<double, double> refinedMaximumAt(const std::vector<double>& T, const std::vector<double>& V, const std::vector<double>& D,
                                           double t_kink, std::size_t k);

/// The time within a step of length dt that a signal going linearly from a to b spends above lim.
double timeAbove(double a, double b, double lim, double dt);

}  // namespace hstool
