// cover-thickness: the clearance of the covered links at their covers' thickness (the convex cores
// of their shapes grown by the thickness, geometry module), over the configurations of the check.
#include <map>
#include <optional>

#include "cover_internal.hpp"
#include "hstool/geometry/geometry.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

void checkClearance(const RobotModel& robot, const RobotState& state, const CoverThicknessOptions& o, CoverThicknessResult& res) {
  Multibody mb(robot);
  std::map<std::string, double> thickness;
  for (const auto& l : robot.links)
    if (l.cover) thickness[l.name] = l.cover->thickness;
  for (const auto& lr : res.links) thickness[lr.link] = lr.recommended_thickness_m;
  std::vector<std::string> covered;
  for (const auto& l : robot.links)
    if (l.cover) covered.push_back(l.name);
  auto parentOf = [&](const std::string& link) { return robot.joints[static_cast<size_t>(robot.jointOfChild(link))].parent; };
  for (size_t ci = 0; ci < o.configurations.size(); ++ci) {
    RobotState s = state;
    s.q = o.configurations[ci];
    mb.setState(s);
    std::map<std::string, ConvexCore> cores;
    for (const auto& n : covered) {
      const Link& L = robot.links[static_cast<size_t>(robot.linkIndex(n))];
      cores[n] = transformed(*shapeCore(L.shape), mb.linkRotation(n), mb.pointInWorld(n, Eigen::Vector3d::Zero()));
    }
    std::optional<ConvexCore> base_core;
    if (robot.base.moving()) {
      if (auto bc = shapeCore(robot.base.shape)) {
        // the base body frame: the mount's frame composed back (mount = base -> arm frame)
        Eigen::Matrix3d Rm = mb.linkRotation("base") * robot.base.mount.R.transpose();
        Eigen::Vector3d pm = mb.pointInWorld("base", Eigen::Vector3d::Zero()) - Rm * robot.base.mount.p;
        base_core = transformed(*bc, Rm, pm);
      }
    }
    for (auto& lr : res.links) {
      auto consider = [&](double c, const std::string& pair) {
        if (!lr.min_clearance_m || c < *lr.min_clearance_m) {
          lr.min_clearance_m = c;
          lr.clearance_pair = pair;
          lr.clearance_configuration = static_cast<int>(ci);
        }
      };
      for (const auto& other : covered) {
        if (other == lr.link || parentOf(other) == lr.link || parentOf(lr.link) == other) continue;  // adjacent links touch at their joint
        consider(clearance(cores[lr.link], thickness[lr.link], cores[other], thickness[other]), lr.link + "/" + other);
      }
      if (base_core && parentOf(lr.link) != "base")
        consider(clearance(cores[lr.link], thickness[lr.link], *base_core, 0.0), lr.link + "/base");
    }
  }
}

}  // namespace hstool
