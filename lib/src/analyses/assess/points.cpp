// Candidate contact points from the links' geometry (docs/formats.md, "The assess block": points).
#include <algorithm>
#include <cmath>

#include "hstool/analyses/assess.hpp"
#include "hstool/core/error.hpp"

namespace hstool {

namespace {

constexpr size_t kMaxPoints = 100000;  // candidate points in all (a bound on the work)

int intervals(double len, double h) { return std::max(1, static_cast<int>(std::ceil(len / h - 1e-9))); }
int ringCount(double r, double h) { return std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / h - 1e-9))); }
int sphereCount(double r, double h) { return std::max(14, static_cast<int>(std::ceil(4 * M_PI * r * r / (h * h) - 1e-9))); }

struct PointList {
  std::vector<Eigen::Vector3d>& pts;
  std::vector<std::string>* labels;
  const char* kind;
  void add(const Eigen::Vector3d& p) {
    if (labels) labels->push_back(kind + std::to_string(pts.size()));
    pts.push_back(p);
  }
  void ring(double x, double r, double h) {  // a circle of radius r about the x axis at x
    const int m = ringCount(r, h);
    for (int k = 0; k < m; ++k) add({x, r * std::cos(2 * M_PI * k / m), r * std::sin(2 * M_PI * k / m)});
  }
};

/// A cylinder's points: rings of radius r at the axial stations, the end caps as concentric rings
/// down to ri (a hollow cylinder's bore) or to the centre (a solid one).
void cylinderPoints(const Shape& s, double h, PointList& out) {
  const int n = intervals(s.length, h);
  for (int i = 0; i <= n; ++i) out.ring(s.length * i / n, s.radius, h);
  const double annulus = s.radius - s.inner_radius;
  const int nr = intervals(annulus, h);
  for (double x : {0.0, s.length})
    for (int k = nr - 1; k >= 0; --k) {  // the outer rim is the station ring already
      const double rho = s.inner_radius + annulus * k / nr;
      if (rho > 0)
        out.ring(x, rho, h);
      else
        out.add({x, 0, 0});
    }
}

void boxPoints(const Shape& s, double h, PointList& out) {
  const int nx = intervals(s.size.x(), h), ny = intervals(s.size.y(), h), nz = intervals(s.size.z(), h);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k <= nz; ++k) {
        if (i != 0 && i != nx && j != 0 && j != ny && k != 0 && k != nz) continue;  // inside
        out.add({s.size.x() * (static_cast<double>(i) / nx - 0.5), s.size.y() * (static_cast<double>(j) / ny - 0.5),
                 s.size.z() * (static_cast<double>(k) / nz - 0.5)});
      }
}

/// A Fibonacci lattice: z_i = 1 - 2 i / (N - 1) (the poles at i = 0 and N - 1), azimuth i times the
/// golden angle.
void spherePoints(const Shape& s, double h, PointList& out) {
  const int N = sphereCount(s.radius, h);
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < N; ++i) {
    const double z = 1 - 2.0 * i / (N - 1), rho = std::sqrt(std::max(0.0, 1 - z * z)), phi = golden * i;
    out.add(s.radius * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z));
  }
}

/// An upper estimate of shapeContactPoints' count, in doubles (no int overflow for a tiny spacing).
double pointEstimate(const Shape& s, double h) {
  auto n = [&](double len) { return std::ceil(len / h) + 1; };
  const double ring = std::max(8.0, std::ceil(2 * M_PI * s.radius / h));
  switch (s.type) {
    case ShapeType::Rod:
      return n(s.length);
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      return ring * (n(s.length) + 2 * n(s.radius));
    case ShapeType::Box:
      return 2 * (n(s.size.x()) * n(s.size.y()) + n(s.size.x()) * n(s.size.z()) + n(s.size.y()) * n(s.size.z()));
    case ShapeType::Sphere:
      return std::max(14.0, std::ceil(4 * M_PI * s.radius * s.radius / (h * h)));
    default:
      return 0;
  }
}

const char* kindOf(ShapeType t) {
  switch (t) {
    case ShapeType::Rod:
      return "rod";
    case ShapeType::Cylinder:
      return "cylinder";
    case ShapeType::HollowCylinder:
      return "hollow-cylinder";
    case ShapeType::Box:
      return "box";
    case ShapeType::Sphere:
      return "sphere";
    default:
      return "none";
  }
}

}  // namespace

std::vector<Eigen::Vector3d> shapeContactPoints(const Shape& s, double h, std::vector<std::string>* labels) {
  if (!(h > 0)) throw AnalysisError("shapeContactPoints: the spacing must be > 0");
  std::vector<Eigen::Vector3d> local;
  PointList out{local, labels, kindOf(s.type)};
  switch (s.type) {
    case ShapeType::Rod:
      for (int n = intervals(s.length, h), i = 0; i <= n; ++i) out.add({s.length * i / n, 0, 0});
      break;
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      cylinderPoints(s, h, out);
      break;
    case ShapeType::Box:
      boxPoints(s, h, out);
      break;
    case ShapeType::Sphere:
      spherePoints(s, h, out);
      break;
    default:
      break;
  }
  for (auto& p : local) p = s.origin.apply(p);  // shape-local -> link frame
  return local;
}

double shapeContactGap(const Shape& s, double h) {
  // half the diagonal of the largest surface cell between neighbouring candidates
  auto half = [](double a, double b) { return 0.5 * std::hypot(a, b); };
  switch (s.type) {
    case ShapeType::Rod:
      return 0.5 * s.length / intervals(s.length, h);
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder: {
      const double arc = 2 * M_PI * s.radius / ringCount(s.radius, h);
      const double annulus = s.radius - s.inner_radius;
      return std::max(half(s.length / intervals(s.length, h), arc), half(annulus / intervals(annulus, h), arc));
    }
    case ShapeType::Box: {
      const Eigen::Vector3d d(s.size.x() / intervals(s.size.x(), h), s.size.y() / intervals(s.size.y(), h),
                              s.size.z() / intervals(s.size.z(), h));
      return std::max({half(d.x(), d.y()), half(d.x(), d.z()), half(d.y(), d.z())});
    }
    case ShapeType::Sphere: {
      // a lattice cell of area 4 pi r^2 / N taken as a square gives 0.92 x the lattice's covering radius
      // (a review's Monte Carlo: the true one is 1.08-1.09 x this estimate for N = 14 ... 1000): x 1.1
      const double a = std::sqrt(4 * M_PI * s.radius * s.radius / sphereCount(s.radius, h));
      return 1.1 * half(a, a);
    }
    default:
      return 0;
  }
}

namespace {
/// The shape grown by a cover of thickness t: its outer surface, where a person meets it (a rod becomes
/// a cylinder of radius t; a cylinder's and a sphere's radius, a box's half-edges grow by t, the
/// cylinder's length by t at each end). Points there are farther from the joint axes than on the core,
/// so they move faster: the safe side.
Shape coverSurface(Shape s, double t) {
  switch (s.type) {
    case ShapeType::Rod:
      s.type = ShapeType::Cylinder;
      s.radius = 0;
      [[fallthrough]];
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      s.radius += t;
      s.origin = s.origin * Transform{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-t, 0, 0)};
      s.length += 2 * t;
      break;
    case ShapeType::Box:
      s.size += Eigen::Vector3d::Constant(2 * t);
      break;
    case ShapeType::Sphere:
      s.radius += t;
      break;
    case ShapeType::None:
      break;
  }
  return s;
}
}  // namespace

ContactPointSet contactPoints(const RobotModel& robot, const AssessOptions& o) {
  ContactPointSet set;
  auto excludedLink = [&](const std::string& l) {
    return std::find(o.exclude_links.begin(), o.exclude_links.end(), l) != o.exclude_links.end();
  };
  std::vector<std::string> names;  // every generated point, excluded ones too
  auto add = [&](ContactPoint p) {
    names.push_back(p.name);
    if (std::find(o.exclude_points.begin(), o.exclude_points.end(), p.name) != o.exclude_points.end()) return;
    if (excludedLink(p.link)) return;
    p.regions = o.link_regions.at(p.link);
    if (auto it = o.normal_world.find(p.link); it != o.normal_world.end()) p.normal_world = it->second;
    set.points.push_back(p);
    if (set.points.size() > kMaxPoints)
      throw InputError(o.file, "/assess/spacing_m",
                       "more than " + std::to_string(kMaxPoints) + " candidate points at a spacing of " + fmtNum(o.spacing_m) +
                           " m: give a larger spacing");
  };
  for (const Link& l : robot.links) {
    std::vector<Shape> shapes;
    std::vector<bool> covered;  // the shape's points are on the link's cover (its outer surface)
    if (l.shape.type != ShapeType::None) {
      shapes.push_back(l.shape);
      covered.push_back(l.cover.has_value());
    }
    if (auto it = o.contact_shapes.find(l.name); it != o.contact_shapes.end()) {
      shapes.insert(shapes.end(), it->second.begin(), it->second.end());
      const auto& c = o.contact_shape_covered.at(l.name);
      covered.insert(covered.end(), c.begin(), c.end());
    }
    if (shapes.empty() && !excludedLink(l.name)) {
      set.links_not_covered.push_back(l.name);
      continue;
    }
    size_t index = 0;
    for (size_t k = 0; k < shapes.size(); ++k) {
      const Shape s = covered[k] ? coverSurface(shapes[k], l.cover->thickness) : shapes[k];
      if (pointEstimate(s, o.spacing_m) > kMaxPoints)
        throw InputError(o.file, "/assess/spacing_m",
                         "link '" + l.name + "' would have more than " + std::to_string(kMaxPoints) + " candidate points at a spacing of " +
                             fmtNum(o.spacing_m) + " m: give a larger spacing");
      for (const Eigen::Vector3d& p : shapeContactPoints(s, o.spacing_m))
        add({l.name + "/" + kindOf(shapes[k].type) + std::to_string(index++),
             l.name,
             kindOf(shapes[k].type),
             p,
             covered[k],
             {},
             std::nullopt});
      set.gap_m[l.name] = std::max(set.gap_m[l.name], shapeContactGap(s, o.spacing_m));
    }
  }
  // the tool point is bare unless the scenario puts it under the link's cover (a gripper is not covered)
  if (o.tool_point) add({"tool", robot.tool->link, "tool", robot.tool->offset.p, o.tool_covered, {}, std::nullopt});
  // the payload's centre of mass (it has no geometry): its own surface is not the link's cover
  if (o.payload_point)
    add({"payload", robot.payload->link, "payload", robot.tool->offset.apply(robot.payload->com), false, {}, std::nullopt});
  for (size_t i = 0; i < o.exclude_points.size(); ++i) {
    const std::string& n = o.exclude_points[i];
    if (std::find(names.begin(), names.end(), n) == names.end())
      throw InputError(o.file, "/assess/exclude_points/" + std::to_string(i),
                       "no candidate point '" + n + "' (names are <link>/<kind><index>, tool, payload; see the output's contact_points)");
  }
  if (set.points.empty()) throw InputError(o.file, "/assess", "no candidate contact points: every link is excluded or has no shape");
  return set;
}

}  // namespace hstool
