#include "retarget/support_polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.h"

namespace ikeer::retarget {

namespace {

// z of (b − a) × (c − a): > 0 when a, b, c turn counter-clockwise.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

double DistanceToSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  // Lower hull left to right, then upper hull right to left; `<= 0` drops collinear points.
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (const Eigen::Vector2d& p : points) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point is the first one again
  return hull;
}

double SignedDistanceToConvexPolygon(const std::vector<Eigen::Vector2d>& hull,
                                     const Eigen::Vector2d& p) {
  if (hull.empty()) throw Error("SignedDistanceToConvexPolygon: the polygon has no vertices");
  if (hull.size() == 1) return (hull[0] - p).norm();
  if (hull.size() == 2) return DistanceToSegment(hull[0], hull[1], p);
  bool inside = true;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    if (Cross(a, b, p) < 0.0) inside = false;  // right of a counter-clockwise edge
    nearest = std::min(nearest, DistanceToSegment(a, b, p));
  }
  return inside ? -nearest : nearest;
}

}  // namespace ikeer::retarget
