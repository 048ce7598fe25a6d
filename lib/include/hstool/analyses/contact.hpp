// Contact laws between a soft cover and the other party (seed 000 eq. 5; Hunt & Crossley 1975).
#pragma once
#include <limits>
#include <string>

namespace hstool {

enum class ContactLawType { KelvinVoigt, HuntCrossley };

struct ContactLaw {
  ContactLawType type = ContactLawType::KelvinVoigt;
  double stiffness = 0;   ///< k: N/m (Kelvin-Voigt), N/m^n (Hunt-Crossley)
  double damping = 0;     ///< c: N s/m (Kelvin-Voigt)
  double exponent = 1.5;  ///< n (Hunt-Crossley)
  double hc_damping = 0;  ///< c_H: s/m (Hunt-Crossley)
  /// The compression delta (m) at which the cover is fully compressed (bottoms out); infinite: never.
  /// Past it the person meets the link's hard core through their own tissue and the law continues
  /// with the added stiffness bottom_stiffness (N/m): F = law(delta, delta_dot) + k_bottom (delta - delta_b).
  double bottom_compression = std::numeric_limits<double>::infinity();
  double bottom_stiffness = 0;  ///< N/m, added past bottom_compression (0: none)
};

/// Contact force magnitude (>= 0, no tension) for compression delta (m) and its rate (m/s):
///   Kelvin-Voigt  F = max(0, k delta + c delta_dot)            while delta > 0   (seed 000 eq. 5)
///   Hunt-Crossley F = max(0, k delta^n (1 + 1.5 c_H delta_dot)) while delta > 0
/// plus k_bottom (delta - delta_b) once delta > delta_b (the cover bottomed out; issue 17).
/// At the instant of touch (delta = 0, delta_dot > 0) Kelvin-Voigt gives c delta_dot: the force jump
/// at first touch that Hunt-Crossley avoids.
double contactForce(const ContactLaw& law, double delta, double delta_dot);

/// Two springs in series (cover and body region): 1/k = 1/k1 + 1/k2; k2 <= 0 means "no second spring".
double seriesStiffness(double k1, double k2);

const char* toString(ContactLawType t);

}  // namespace hstool
