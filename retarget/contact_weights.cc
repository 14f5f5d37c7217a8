#include "retarget/contact_weights.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::retarget {

int ContactRampHalfWidth(double ramp_s, double fps) {
  if (!(ramp_s >= 0.0) || !(fps > 0.0)) {
    throw Error("contact ramp: ramp " + std::to_string(ramp_s) + " s at " + std::to_string(fps) +
                " fps (need ramp >= 0 and fps > 0)");
  }
  return static_cast<int>(std::lround(ramp_s * fps / 2.0));
}

Eigen::MatrixXd RampContactWeights(const Eigen::MatrixXd& contacts, int half_width) {
  if (half_width < 0) {
    throw Error("contact ramp: half width " + std::to_string(half_width) + " is negative");
  }
  const int T = static_cast<int>(contacts.rows());
  const int r = half_width;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(contacts.rows(), contacts.cols());
  if (T == 0) return w;
  for (Eigen::Index c = 0; c < contacts.cols(); ++c) {
    for (int t = 0; t < T; ++t) {
      double sum = 0.0;
      for (int d = -r; d <= r; ++d) {
        sum += contacts(std::clamp(t + d, 0, T - 1), c) > 0.5 ? 1.0 : 0.0;
      }
      w(t, c) = sum / static_cast<double>(2 * r + 1);
    }
  }
  return w;
}

}  // namespace ikeer::retarget
