#include "retarget/root_smoothing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"
#include "retarget/half_width.h"

namespace ikeer::retarget {

int RootSmoothingHalfWidth(double seconds, double fps) {
  return HalfWidthFrames(seconds, fps, "root smoothing");
}

std::vector<Eigen::Matrix3d> SmoothRootOrientation(const HumanKeypoints& human, int joint,
                                                   int half_width) {
  const int T = human.num_frames();
  std::vector<Eigen::Matrix3d> out(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) out[static_cast<size_t>(t)] = human.orientation(t, joint);
  if (half_width <= 0 || T < 2) return out;
  std::vector<Eigen::Quaterniond> q(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) q[static_cast<size_t>(t)] = Eigen::Quaterniond(out[t]).normalized();
  const int h = half_width;
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector4d& centre = q[static_cast<size_t>(t)].coeffs();
    Eigen::Vector4d sum = Eigen::Vector4d::Zero();
    for (int d = -h; d <= h; ++d) {
      const int u = t + d;
      if (u < 0 || u >= T) continue;
      const double w = 1.0 - std::abs(d) / static_cast<double>(h + 1);
      const Eigen::Vector4d& c = q[static_cast<size_t>(u)].coeffs();
      sum += (c.dot(centre) < 0.0 ? -w : w) * c;  // same hemisphere as the centre
    }
    Eigen::Quaterniond mean;
    mean.coeffs() = sum.normalized();
    out[static_cast<size_t>(t)] = mean.toRotationMatrix();
  }
  return out;
}

}  // namespace ikeer::retarget
