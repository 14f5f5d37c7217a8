// The support polygon of a robot's feet on the floor: the convex hull of the sole contact points
// of the feet in contact, projected on z = 0, and how far a point (the ZMP, the CoM's ground
// projection) lies outside it. Used by the balance check (filters/balance.h) and by the
// refinement's `zmp` loss, so both judge the same polygon.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ikeer::retarget {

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

}  // namespace ikeer::retarget
