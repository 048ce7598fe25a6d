// The task axes of a frame Jacobian with rows [v; w] (world frame): the closed set the "axes" keys of
// impedance and manipulability name, and the one mapping from a set to its rows.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/json_reader.hpp"

namespace hstool {

enum class TaskAxes {
  All,     ///< "all": [v; w], 6 rows
  Trans,   ///< "trans": v, rows 0-2
  Rot,     ///< "rot": w, rows 3-5
  XY,      ///< "xy": v_x, v_y
  Planar,  ///< "planar": v_x, v_y, w_z
};

const char* toString(TaskAxes a);  ///< "all", "trans", "rot", "xy", "planar"
/// The set a name names (the command line's --axes); none for an unknown name.
std::optional<TaskAxes> taskAxesFromString(const std::string& name);
/// The rows of the set taken from a matrix with rows [v; w] (6 rows).
Eigen::MatrixXd selectTaskRows(const Eigen::MatrixXd& J, TaskAxes a);
/// The rows of [v; w] (0-2 v, 3-5 w) of the set, in order: all {0..5}, trans {0, 1, 2}, rot {3, 4, 5},
/// xy {0, 1}, planar {0, 1, 5}.
std::vector<int> taskRows(TaskAxes a);
/// The name of a row of [v; w]: "x", "y", "z", "rx", "ry", "rz".
const char* taskRowName(int row);
/// Reads `key` of `v` as one of `allowed` (the message lists them in that order; `def` when absent).
TaskAxes readTaskAxes(const JsonView& v, const std::string& key, const std::vector<TaskAxes>& allowed, TaskAxes def);

}  // namespace hstool
