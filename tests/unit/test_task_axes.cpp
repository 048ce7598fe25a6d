// TaskAxes (lib/include/hstool/analyses/task_axes.hpp): the rows of a frame Jacobian [v; w] each set
// names, and the "axes" key read as one of a given subset.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hstool/analyses/task_axes.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"

using namespace hstool;

// by definition (docs/formats.md "impedance"/"manipulability"): [v; w] rows 0-2 are v_x, v_y, v_z and
// 3-5 are w_x, w_y, w_z; "planar" is the motion in the floor plane, v_x, v_y and the yaw rate w_z
TEST(TaskAxes, RowsOfEachSet) {
  EXPECT_EQ(taskRows(TaskAxes::All), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(taskRows(TaskAxes::Trans), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(taskRows(TaskAxes::Rot), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(taskRows(TaskAxes::XY), (std::vector<int>{0, 1}));
  EXPECT_EQ(taskRows(TaskAxes::Planar), (std::vector<int>{0, 1, 5}));
  const std::vector<std::string> names = {"x", "y", "z", "rx", "ry", "rz"};
  for (int r = 0; r < 6; ++r) EXPECT_EQ(taskRowName(r), names[static_cast<size_t>(r)]);
}

TEST(TaskAxes, ReadsOnlyTheAllowedNames) {
  const std::vector<TaskAxes> allowed = {TaskAxes::Trans, TaskAxes::All, TaskAxes::XY};
  for (TaskAxes a : allowed) {
    Json j = {{"axes", toString(a)}};
    EXPECT_EQ(readTaskAxes(JsonView(j, "f.json", "/impedance"), "axes", allowed, TaskAxes::Trans), a);
  }
  Json none = Json::object();
  EXPECT_EQ(readTaskAxes(JsonView(none, "f.json", "/impedance"), "axes", allowed, TaskAxes::XY), TaskAxes::XY);  // the default
  Json rot = {{"axes", "rot"}};  // a set of the enum that this key does not allow
  try {
    readTaskAxes(JsonView(rot, "f.json", "/impedance"), "axes", allowed, TaskAxes::Trans);
    FAIL() << "\"rot\" accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/impedance/axes"), std::string::npos) << msg;
    EXPECT_NE(msg.find("trans"), std::string::npos) << msg;
  }
}
