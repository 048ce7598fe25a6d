// admittance (seed 003 sec. 3): see admittance.hpp. docs/validation.md has the checks and what was
// read into the paper's garbled parts (eq. 22's gate, Figure 4's output peaks). This file: the fuzzy
// damping (Table 1, eq. 8), the virtual mass (eq. 6), the methods and the input's interpolation. The
// options are read in options.cpp, the control loop is in simulate.cpp, method IV's feed-forward in
// feedforward.cpp and the writers in writers.cpp.
#include "hstool/analyses/admittance.hpp"

#include <algorithm>
#include <cmath>

namespace hstool {

// Table 1 of seed 003 (rows v_h NB..PB, columns F_h NB..PB); 0 VS, 1 S, 2 M, 3 B, 4 VB.
const std::array<std::array<int, 7>, 7> kFuzzyRuleTable = {{
    {0, 0, 1, 2, 3, 4, 4},  // v NB
    {0, 1, 1, 2, 3, 4, 4},  // v NM
    {1, 1, 2, 3, 4, 3, 3},  // v NS
    {2, 2, 3, 4, 3, 2, 2},  // v ZO
    {3, 3, 4, 3, 2, 1, 1},  // v PS
    {4, 4, 3, 2, 1, 1, 0},  // v PM
    {4, 4, 3, 2, 1, 0, 0},  // v PB
}};

const char* fuzzyClassName(int c) {
  static const char* n[] = {"VS", "S", "M", "B", "VB"};
  return n[std::clamp(c, 0, 4)];
}

namespace {
// memberships of the seven sets NB..PB with peaks at (i - 3) * spacing; the outer sets are shoulders
std::array<double, 7> memberships(double x, double spacing) {
  std::array<double, 7> mu{};
  for (int i = 0; i < 7; ++i) {
    const double p = (i - 3) * spacing;
    if ((i == 0 && x <= p) || (i == 6 && x >= p))
      mu[static_cast<size_t>(i)] = 1;
    else
      mu[static_cast<size_t>(i)] = std::max(0.0, 1 - std::abs(x - p) / spacing);
  }
  return mu;
}
}  // namespace

double FuzzyDamping::operator()(double v, double F) const {
  const auto mv = memberships(v, velocity_spacing_m_s), mf = memberships(F, force_spacing_N);
  std::array<double, 5> mc{};
  for (size_t i = 0; i < 7; ++i) {
    if (mv[i] == 0) continue;
    for (size_t j = 0; j < 7; ++j) {
      const double w = std::min(mv[i], mf[j]);  // AND = min
      auto& c = mc[static_cast<size_t>(kFuzzyRuleTable[i][j])];
      c = std::max(c, w);  // rules with the same class: max
    }
  }
  double num = 0, den = 0;
  for (int k = 0; k < 5; ++k) {
    num += mc[static_cast<size_t>(k)] * peak(k);
    den += mc[static_cast<size_t>(k)];
  }
  double C = den > 0 ? num / den : peak(2);
  if (!std::isfinite(C)) {  // the sum overflowed (peaks near the largest double): weights first
    C = 0;
    for (int k = 0; k < 5; ++k) C += mc[static_cast<size_t>(k)] / den * peak(k);
  }
  return std::clamp(C, C_min_Ns_per_m, C_max_Ns_per_m);  // eq. 8, eq. 7's range
}

double virtualMass(double C, const AdmittanceParams& p) {
  if (C <= p.C0_Ns_per_m) return p.beta_s * C;
  return p.beta_s * (1 - p.epsilon * (1 - std::exp(-p.mu_m_per_Ns * (C - p.C0_Ns_per_m)))) * C;  // eq. 6
}

const char* toString(AdmittanceMethod m) {
  switch (m) {
    case AdmittanceMethod::I:
      return "I";
    case AdmittanceMethod::II:
      return "II";
    case AdmittanceMethod::III:
      return "III";
    default:
      return "IV";
  }
}
const char* describe(AdmittanceMethod m) {
  switch (m) {
    case AdmittanceMethod::I:
      return "constant admittance (C = C0, M = beta C0)";
    case AdmittanceMethod::II:
      return "fuzzy damping, constant mass";
    case AdmittanceMethod::III:
      return "fuzzy damping, virtual mass of eq. 6";
    default:
      return "fuzzy damping, eq. 6 mass, observer velocity feed-forward (eq. 14, 21-23)";
  }
}

Eigen::Vector3d AdmittanceInput::at(double time) const {
  if (t.empty()) return Eigen::Vector3d::Zero();
  if (time <= t.front()) return value.front();
  if (time >= t.back()) return value.back();
  auto it = std::upper_bound(t.begin(), t.end(), time);
  const size_t k = static_cast<size_t>(it - t.begin());
  const double a = (time - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - a) * value[k - 1] + a * value[k];
}

}  // namespace hstool
