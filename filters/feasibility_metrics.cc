#include "filters/feasibility_metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <vector>

#include "filters/balance.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::filters {

void AddFeasibilityMetrics(const retarget::RobotDescription& robot,
                           const retarget::CollisionModel* collision,
                           const retarget::RobotTrajectory& traj, const retarget::TrajectoryFk& fk,
                           const Eigen::MatrixXd& contacts, curation::Metrics* m) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const int T = traj.frames();
  const int F = static_cast<int>(robot.feet.size());

  // Labels per robot foot (robot.yaml order): the trajectory's, else the caller's.
  retarget::RobotTrajectory labelled = traj;
  if (labelled.contacts.rows() != T) labelled.contacts = contacts;
  const bool has_labels = labelled.contacts.rows() == T && labelled.contacts.cols() >= 2;
  Eigen::MatrixXd foot_contacts = Eigen::MatrixXd::Zero(T, F);
  for (int f = 0; f < F; ++f) {
    const std::string& name = robot.feet[static_cast<size_t>(f)].name;
    const int column = name == "left" ? 0 : name == "right" ? 1 : -1;
    if (has_labels && column >= 0) foot_contacts.col(f) = labelled.contacts.col(column);
  }

  std::vector<double> ground(static_cast<size_t>(T), 0.0), self(static_cast<size_t>(T), 0.0);
  Eigen::MatrixXd toes(T, 3 * F), sole_z(T, F);
  for (int t = 0; t < T; ++t) {
    const retarget::RobotData<double>& data = fk.frame(t);
    for (int f = 0; f < F; ++f) {
      const retarget::FootDescription& foot = robot.feet[static_cast<size_t>(f)];
      toes.block<1, 3>(t, 3 * f) = data.p_WP[foot.toe].transpose();
      std::vector<int> sole = foot.contact_points;
      if (sole.empty()) sole = {foot.toe, foot.heel};
      double lowest = std::numeric_limits<double>::infinity();
      for (int pt : sole) lowest = std::min(lowest, data.p_WP[pt].z());
      sole_z(t, f) = lowest;
    }
    if (collision != nullptr && collision->num_capsules() > 0) {
      double lowest = std::numeric_limits<double>::infinity();
      for (const retarget::CollisionCapsule& c : collision->capsules()) {
        const retarget::Pose<double>& X_WB = data.X_WB[static_cast<size_t>(c.body)];
        const double z = std::min(retarget::TransformPoint(X_WB, c.p_BA).z(),
                                  retarget::TransformPoint(X_WB, c.p_BB).z());
        lowest = std::min(lowest, z - c.radius);
      }
      ground[static_cast<size_t>(t)] = -lowest;
      self[static_cast<size_t>(t)] =
          collision->pairs().empty() ? 0.0 : collision->Deepest(data).depth_m;
    }
  }

  const auto put = [&](const char* prefix, const std::vector<double>& depth) {
    const std::string p = prefix;
    if (collision == nullptr || T == 0) {
      (*m)[p + "_frac"] = (*m)[p + "_depth_m"] = (*m)[p + "_max_m"] = kNaN;
      return;
    }
    const retarget::PenetrationSummary s = retarget::SummarizePenetration(depth);
    (*m)[p + "_frac"] = s.duration;
    (*m)[p + "_depth_m"] = s.depth_m;
    (*m)[p + "_max_m"] = s.max_m;
  };
  put("penetration_ground", ground);
  put("penetration_self", self);
  (*m)["sliding_frac"] = F > 0 ? retarget::FootSlidingDuration(toes, foot_contacts) : kNaN;
  (*m)["contact_preservation"] =
      F > 0 ? retarget::ContactPreservation(sole_z, foot_contacts) : kNaN;
  if (T > 0) {
    const BalanceTrace balance =
        MeasureBalance(robot, labelled, fk, retarget::kSkatingHeightThreshold);
    (*m)["zmp_margin_max_m"] = balance.zmp_outside_max();
    (*m)["zmp_unloaded_frac"] = static_cast<double>(balance.unloaded_frames) / T;
    (*m)["zmp_double_support_margin_max_m"] = balance.double_support_zmp_outside_max();
    (*m)["zmp_double_support_outside_frac"] = balance.double_support_zmp_outside_frac();
  } else {
    (*m)["zmp_margin_max_m"] = (*m)["zmp_unloaded_frac"] = kNaN;
    (*m)["zmp_double_support_margin_max_m"] = (*m)["zmp_double_support_outside_frac"] = kNaN;
  }
}

}  // namespace ikeer::filters
