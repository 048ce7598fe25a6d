// Task axes (task_axes.hpp): the names and the rows of [v; w] of each set, in one place.
#include "hstool/analyses/task_axes.hpp"

#include <array>

namespace hstool {

const char* toString(TaskAxes a) {
  switch (a) {
    case TaskAxes::All:
      return "all";
    case TaskAxes::Trans:
      return "trans";
    case TaskAxes::Rot:
      return "rot";
    case TaskAxes::XY:
      return "xy";
    case TaskAxes::Planar:
      return "planar";
  }
  return "all";
}

std::vector<int> taskRows(TaskAxes a) {
  switch (a) {
    case TaskAxes::Trans:
      return {0, 1, 2};
    case TaskAxes::Rot:
      return {3, 4, 5};
    case TaskAxes::XY:
      return {0, 1};
    case TaskAxes::Planar:
      return {0, 1, 5};
    case TaskAxes::All:
      break;
  }
  return {0, 1, 2, 3, 4, 5};
}

std::optional<TaskAxes> taskAxesFromString(const std::string& name) {
  for (TaskAxes a : {TaskAxes::All, TaskAxes::Trans, TaskAxes::Rot, TaskAxes::XY, TaskAxes::Planar})
    if (name == toString(a)) return a;
  return std::nullopt;
}

Eigen::MatrixXd selectTaskRows(const Eigen::MatrixXd& J, TaskAxes a) {
  const std::vector<int> rows = taskRows(a);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), J.cols());
  for (size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = J.row(rows[i]);
  return out;
}

const char* taskRowName(int row) {
  static const std::array<const char*, 6> names = {"x", "y", "z", "rx", "ry", "rz"};
  return names.at(static_cast<size_t>(row));
}

TaskAxes readTaskAxes(const JsonView& v, const std::string& key, const std::vector<TaskAxes>& allowed, TaskAxes def) {
  std::vector<std::string> names;
  for (TaskAxes a : allowed) names.emplace_back(toString(a));
  const std::string s = v.choice(key, names, toString(def));
  for (TaskAxes a : allowed)
    if (s == toString(a)) return a;
  return def;  // not reached: choice() accepts only the names above
}

}  // namespace hstool
