#include "hstool/analyses/contact.hpp"

#include <algorithm>
#include <cmath>

namespace hstool {

double contactForce(const ContactLaw& law, double delta, double delta_dot) {
  // In contact while compressed, and at the instant of touch (delta = 0) while closing.
  if (!(delta > 0) && !(delta == 0 && delta_dot > 0)) return 0.0;
  double f = 0;
  if (law.type == ContactLawType::KelvinVoigt) {
    f = law.stiffness * delta + law.damping * delta_dot;  // seed 000 eq. (5)
  } else {
    f = law.stiffness * std::pow(delta, law.exponent) * (1.0 + 1.5 * law.hc_damping * delta_dot);
  }
  if (delta > law.bottom_compression) f += law.bottom_stiffness * (delta - law.bottom_compression);  // the hard core
  return std::max(0.0, f);
}

double seriesStiffness(double k1, double k2) { return k2 > 0 ? 1.0 / (1.0 / k1 + 1.0 / k2) : k1; }

const char* toString(ContactLawType t) { return t == ContactLawType::KelvinVoigt ? "kelvin-voigt" : "hunt-crossley"; }

}  // namespace hstool
