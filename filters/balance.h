// Static balance geometry for the robot_attributes filter: the support polygon of the feet on
// the ground (the convex hull of their sole contact points, projected on the floor) and how far
// the centre of mass's ground projection lies outside it.
//
//   const std::vector<Eigen::Vector2d> hull = ConvexHull(sole_points_xy);
//   const double d = SignedDistanceToConvexPolygon(hull, p_WCm.head<2>());
//   // d > 0: the CoM projection is d metres outside the support polygon; d <= 0: inside, −d
//   // metres from its nearest edge.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ikeer::filters {

// Convex hull of 2-D points (Andrew's monotone chain): its vertices counter-clockwise, without
// collinear or repeated points. Fewer than three non-collinear points give the one or two
// extreme points (a point or a segment); no points give an empty hull.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

// Signed distance from `p` to the convex polygon `hull` (as ConvexHull returns it): the
// Euclidean distance to the polygon when p is outside, minus the distance to the nearest edge
// when inside (0 on the boundary). A one- or two-point hull is a point or a segment (the
// distance to it, never negative). Throws Error for an empty hull.
double SignedDistanceToConvexPolygon(const std::vector<Eigen::Vector2d>& hull,
                                     const Eigen::Vector2d& p);

}  // namespace ikeer::filters
