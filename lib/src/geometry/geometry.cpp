// The one translation unit that includes CGAL (it compiles slowly).
#include "hstool/geometry/geometry.hpp"

#include <CGAL/Homogeneous.h>
#include <CGAL/Polytope_distance_d.h>
#include <CGAL/Polytope_distance_d_traits_3.h>
#ifdef CGAL_USE_GMP
#include <CGAL/Gmpzf.h>
#else
#include <CGAL/MP_Float.h>
#endif

#include <cmath>

#include "hstool/core/error.hpp"

namespace hstool {

namespace {
#ifdef CGAL_USE_GMP
using ET = CGAL::Gmpzf;
#else
using ET = CGAL::MP_Float;
#endif
using K = CGAL::Homogeneous<double>;
using Traits = CGAL::Polytope_distance_d_traits_3<K, ET, double>;
using PolytopeDistance = CGAL::Polytope_distance_d<Traits>;
}  // namespace

std::optional<ConvexCore> shapeCore(const Shape& s) {
  ConvexCore c;
  switch (s.type) {
    case ShapeType::None:
      return std::nullopt;
    case ShapeType::Rod:
      c.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d(s.length, 0, 0)};
      break;
    case ShapeType::Cylinder:
    case ShapeType::HollowCylinder:
      c.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d(s.length, 0, 0)};
      c.radius = s.radius;
      break;
    case ShapeType::Box:
      for (int i = 0; i < 8; ++i)
        c.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * s.size.x(), (i & 2 ? 0.5 : -0.5) * s.size.y(), (i & 4 ? 0.5 : -0.5) * s.size.z());
      break;
    case ShapeType::Sphere:
      c.vertices = {Eigen::Vector3d::Zero()};
      c.radius = s.radius;
      break;
  }
  for (auto& v : c.vertices) v = s.origin.apply(v);
  return c;
}

ConvexCore transformed(const ConvexCore& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  ConvexCore out;
  out.radius = c.radius;
  for (const auto& v : c.vertices) out.vertices.push_back(R * v + p);
  return out;
}

double hullDistance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.empty() || b.empty()) throw AnalysisError("hullDistance: empty vertex set");
  std::vector<K::Point_3> P, Q;
  for (const auto& v : a) P.emplace_back(v.x(), v.y(), v.z(), 1.0);
  for (const auto& v : b) Q.emplace_back(v.x(), v.y(), v.z(), 1.0);
  PolytopeDistance pd(P.begin(), P.end(), Q.begin(), Q.end());
  double d2 = CGAL::to_double(pd.squared_distance_numerator()) / CGAL::to_double(pd.squared_distance_denominator());
  return std::sqrt(std::max(0.0, d2));
}

double clearance(const ConvexCore& a, double ta, const ConvexCore& b, double tb) {
  return hullDistance(a.vertices, b.vertices) - (a.radius + ta) - (b.radius + tb);
}

}  // namespace hstool
