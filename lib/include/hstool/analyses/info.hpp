// `hs-tool info`: the model in words and numbers at a configuration.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/io/output.hpp"
#include "hstool/model/config.hpp"

namespace hstool {

struct InfoResult {
  std::vector<std::string> coordinates;  ///< names of the mobilities (base first, then joints, wheels)
  Eigen::VectorXd q;                     ///< arm joints (rad or m)
  double total_mass_kg = 0;
  Eigen::MatrixXd mass_matrix;              ///< nu x nu, the links alone
  Eigen::MatrixXd mass_matrix_with_drives;  ///< nu x nu, + the engaged drives' n^2 I_r (Multibody::massMatrix)
  Eigen::VectorXd gravity_torques;          ///< nu, holding torques (N m or N)
  bool has_tool = false;
  Eigen::Vector3d tool_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_arm_base_m = Eigen::Vector3d::Zero();
  Eigen::MatrixXd tool_jacobian;  ///< 6 x nu, rows [v; w], world frame
};

InfoResult analyseInfo(const RobotModel& robot, const RobotState& state);

OJson toJson(const RobotModel& robot, const InfoResult& r);
/// One row per mobility: gravity torque, the mass-matrix row, the tool-Jacobian column.
Table toTable(const InfoResult& r);

}  // namespace hstool
