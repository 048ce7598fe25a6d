// What the files of manipulability share (internal to the library).
#pragma once
#include <Eigen/Core>

#include "hstool/multibody/multibody.hpp"

namespace hstool {
namespace manipulability {

/// seed 003 eq. 1-3: the diff-drive base's columns of a frame Jacobian over its commands (v, omega):
/// J_b P(psi), with P(psi) embedded in the system velocity by Multibody::diffDriveBasis (the one
/// definition of the no-slip base motions, shared with every effective mass).
inline Eigen::MatrixXd diffDriveColumns(const Multibody& mb, const Eigen::MatrixXd& Jfull) { return Jfull * mb.diffDriveBasis(); }

}  // namespace manipulability
}  // namespace hstool
