// The sole points of the robot's feet per human contact column (0 left, 1 right), for the
// contact losses: a foot's `contact_points` from robot.yaml (its toe and heel when it lists
// none). Feet named other than "left" / "right" have no contact column and are skipped.
// ContactWeight: how much a foot counts as planted at a frame, for the contact losses.
#pragma once

#include <array>
#include <vector>

#include "retarget/robot_description.h"
#include "retarget/stages/losses/frame_kinematics.h"
#include "retarget/stages/losses/loss.h"

namespace ikeer::retarget {

inline std::array<std::vector<BodyPoint>, 2> SolePoints(const RobotDescription& robot) {
  std::array<std::vector<BodyPoint>, 2> out;
  for (const FootDescription& foot : robot.feet) {
    const int side = foot.name == "left" ? 0 : foot.name == "right" ? 1 : -1;
    if (side < 0) continue;
    std::vector<int> points = foot.contact_points;
    if (points.empty()) points = {foot.toe, foot.heel};
    for (int p : points) {
      if (p < 0) continue;
      const RobotModel::Point& point = robot.model.point(p);
      out[static_cast<size_t>(side)].push_back({point.body, point.p_BP});
    }
  }
  return out;
}

// The contact weight of foot `side` (0 left, 1 right) at sequence frame t: the targets' ramped
// weight (contact_weights.h), so the losses fade in and out with the grounded foot targets
// around a contact change; the binary human contact where the targets carry no weights.
inline double ContactWeight(const LossContext& ctx, int t, int side) {
  const Eigen::MatrixXd& w = ctx.targets->contact_weights;
  if (w.rows() == ctx.contacts->rows() && w.cols() == 2) return w(t, side);
  return (*ctx.contacts)(t, side) > 0.5 ? 1.0 : 0.0;
}

}  // namespace ikeer::retarget
