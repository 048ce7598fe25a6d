// Geometry of covered links: convex cores grown by a radius, and their clearances.
// The only module that uses CGAL (lib/src/geometry.cpp); this header does not include it.
#pragma once
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/model.hpp"

namespace hstool {

/// A convex body: the convex hull of `vertices` grown by `radius` (a Minkowski sum with a ball).
/// A rod is its segment (radius 0), a cylinder its axis segment with its radius (i.e. a capsule: exact
/// beside the cylinder, conservative beyond its flat ends), a box its 8 corners, a sphere its centre.
struct ConvexCore {
  std::vector<Eigen::Vector3d> vertices;
  double radius = 0;
};

/// The core of a link's shape in the link frame; nullopt when the link has no geometry.
std::optional<ConvexCore> shapeCore(const Shape& shape);
/// Transforms a core (vertices) into another frame.
ConvexCore transformed(const ConvexCore& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& p);

/// Euclidean distance between the convex hulls of the two vertex sets (0 when they intersect),
/// computed exactly by CGAL's Polytope_distance_d.
double hullDistance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

/// Clearance between two cores each grown by a further thickness (its cover):
/// hullDistance - (r_a + t_a) - (r_b + t_b); negative when they overlap (a lower bound on the depth).
double clearance(const ConvexCore& a, double ta, const ConvexCore& b, double tb);

}  // namespace hstool
