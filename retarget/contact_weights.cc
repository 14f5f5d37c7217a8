#include "retarget/contact_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/error.h"
#include "retarget/half_width.h"

namespace ikeer::retarget {

int ContactRampHalfWidth(double ramp_s, double fps) {
  return HalfWidthFrames(ramp_s, fps, "contact ramp");
}

Eigen::MatrixXd RampContactWeights(const Eigen::MatrixXd& contacts, int half_width) {
  if (half_width < 0) {
    throw Error("contact ramp: half width " + std::to_string(half_width) + " is negative");
  }
  const int T = static_cast<int>(contacts.rows());
  const double steps = static_cast<double>(half_width + 1);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(contacts.rows(), contacts.cols());
  constexpr int kFar = std::numeric_limits<int>::max() / 2;
  for (Eigen::Index c = 0; c < contacts.cols(); ++c) {
    // Two sweeps give every frame its distance to the nearest frame off contact.
    std::vector<int> d(static_cast<size_t>(T), kFar);
    int last = -kFar;
    for (int t = 0; t < T; ++t) {
      if (contacts(t, c) <= 0.5) last = t;
      d[static_cast<size_t>(t)] = t - last;
    }
    last = kFar;
    for (int t = T - 1; t >= 0; --t) {
      if (contacts(t, c) <= 0.5) last = t;
      d[static_cast<size_t>(t)] = std::min(d[static_cast<size_t>(t)], last - t);
    }
    for (int t = 0; t < T; ++t) {
      w(t, c) = std::min(1.0, static_cast<double>(d[static_cast<size_t>(t)]) / steps);
    }
  }
  return w;
}

}  // namespace ikeer::retarget
