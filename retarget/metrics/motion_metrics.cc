#include "retarget/metrics/motion_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/error.h"

namespace ikeer::retarget {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckPoints(const std::vector<Eigen::Vector3d>& robot,
                 const std::vector<Eigen::Vector3d>& target, const char* who) {
  Check(robot.size() == target.size(), std::string(who) + ": " + std::to_string(robot.size()) +
                                           " robot points but " + std::to_string(target.size()) +
                                           " target points");
  Check(!robot.empty(), std::string(who) + ": no points");
  for (size_t i = 0; i < robot.size(); ++i) {
    Check(robot[i].allFinite() && target[i].allFinite(),
          std::string(who) + ": point " + std::to_string(i) + " is not finite");
  }
}

// A (T, 3P) point trajectory: the column count and finiteness.
void CheckTrajectory(const Eigen::MatrixXd& p, const char* who) {
  Check(p.cols() > 0 && p.cols() % 3 == 0,
        std::string(who) + ": points need 3 columns each, got " + std::to_string(p.cols()));
  for (Eigen::Index t = 0; t < p.rows(); ++t) {
    for (Eigen::Index c = 0; c < p.cols(); ++c) {
      if (!std::isfinite(p(t, c))) {
        throw Error(std::string(who) + ": point coordinate not finite at frame " +
                    std::to_string(t) + ", column " + std::to_string(c));
      }
    }
  }
}

void CheckFps(double fps, const char* who) {
  Check(fps > 0.0 && std::isfinite(fps),
        std::string(who) + ": fps must be positive, got " + std::to_string(fps));
}

}  // namespace

double GlobalMpjpe(const std::vector<Eigen::Vector3d>& p_W_robot,
                   const std::vector<Eigen::Vector3d>& p_W_target) {
  CheckPoints(p_W_robot, p_W_target, "G_MPJPE");
  double sum = 0.0;
  for (size_t i = 0; i < p_W_robot.size(); ++i) sum += (p_W_robot[i] - p_W_target[i]).norm();
  return sum / static_cast<double>(p_W_robot.size());
}

Eigen::VectorXd GlobalMpjpePerKeypoint(const std::vector<Eigen::Vector3d>& p_W_robot,
                                       const std::vector<Eigen::Vector3d>& p_W_target,
                                       int num_keypoints) {
  CheckPoints(p_W_robot, p_W_target, "G_MPJPE per keypoint");
  Check(num_keypoints > 0 && p_W_robot.size() % static_cast<size_t>(num_keypoints) == 0,
        "G_MPJPE per keypoint: " + std::to_string(p_W_robot.size()) +
            " points are not a whole number of frames of " + std::to_string(num_keypoints) +
            " keypoints");
  const size_t K = static_cast<size_t>(num_keypoints), T = p_W_robot.size() / K;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(num_keypoints);
  for (size_t t = 0; t < T; ++t) {
    for (size_t k = 0; k < K; ++k) {
      sum[static_cast<Eigen::Index>(k)] += (p_W_robot[t * K + k] - p_W_target[t * K + k]).norm();
    }
  }
  return sum / static_cast<double>(T);
}

JointViolation JointLimitViolation(const Eigen::MatrixXd& q, const Eigen::VectorXd& lower,
                                   const Eigen::VectorXd& upper, double range_scale,
                                   double tolerance_rad) {
  const Eigen::Index N = q.cols();
  Check(lower.size() == N && upper.size() == N,
        "joint violation: q has " + std::to_string(N) + " joints, limits " +
            std::to_string(lower.size()) + " lower / " + std::to_string(upper.size()) + " upper");
  Check(range_scale > 0.0 && std::isfinite(range_scale),
        "joint violation: range_scale must be positive, got " + std::to_string(range_scale));
  Check(tolerance_rad >= 0.0 && std::isfinite(tolerance_rad),
        "joint violation: tolerance_rad must be >= 0, got " + std::to_string(tolerance_rad));
  for (Eigen::Index i = 0; i < N; ++i) {
    Check(!(lower[i] > upper[i]), "joint violation: joint " + std::to_string(i) +
                                      " has lower limit " + std::to_string(lower[i]) +
                                      " above upper " + std::to_string(upper[i]));
  }
  JointViolation out;
  if (q.rows() == 0) return out;
  double sum = 0.0;
  int64_t violating = 0;
  for (Eigen::Index t = 0; t < q.rows(); ++t) {
    bool frame_violates = false;
    for (Eigen::Index i = 0; i < N; ++i) {
      const double v = q(t, i);
      if (!std::isfinite(v)) {
        throw Error("joint violation: q not finite at frame " + std::to_string(t) + ", joint " +
                    std::to_string(i));
      }
      const double beyond = std::max({0.0, range_scale * lower[i] - v, v - range_scale * upper[i]});
      if (beyond > tolerance_rad) {
        frame_violates = true;
        sum += beyond;
        ++violating;
        if (beyond > out.max_rad) {
          out.max_rad = beyond;
          out.worst_joint = static_cast<int>(i);
        }
      }
    }
    if (frame_violates) ++out.violating_frames;
  }
  out.mean_rad = sum / static_cast<double>(q.rows() * N);
  out.mean_violating_rad = violating > 0 ? sum / static_cast<double>(violating) : 0.0;
  out.frame_fraction = static_cast<double>(out.violating_frames) / static_cast<double>(q.rows());
  return out;
}

double FootContactDistance(const Eigen::MatrixXd& p_W_points, const std::vector<int>& point_contact,
                           const Eigen::MatrixXd& human_contacts, double ground_z) {
  CheckTrajectory(p_W_points, "foot contact distance");
  const Eigen::Index P = p_W_points.cols() / 3;
  Check(static_cast<Eigen::Index>(point_contact.size()) == P,
        "foot contact distance: " + std::to_string(P) + " points but " +
            std::to_string(point_contact.size()) + " point_contact entries");
  Check(human_contacts.rows() == p_W_points.rows(),
        "foot contact distance: " + std::to_string(p_W_points.rows()) + " frames of points but " +
            std::to_string(human_contacts.rows()) + " of human contacts");
  for (Eigen::Index p = 0; p < P; ++p) {
    const int c = point_contact[static_cast<size_t>(p)];
    Check(c >= 0 && c < human_contacts.cols(), "foot contact distance: point " + std::to_string(p) +
                                                   " names contact column " + std::to_string(c) +
                                                   " of " + std::to_string(human_contacts.cols()));
  }
  double sum = 0.0;
  int64_t count = 0;
  for (Eigen::Index t = 0; t < p_W_points.rows(); ++t) {
    for (Eigen::Index p = 0; p < P; ++p) {
      if (human_contacts(t, point_contact[static_cast<size_t>(p)]) > 0.5) {
        sum += std::abs(p_W_points(t, 3 * p + 2) - ground_z);
        ++count;
      }
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : kNaN;
}

double SkatingVelocity(const Eigen::MatrixXd& p_W_points, double fps, double ground_z,
                       double height_threshold_m) {
  CheckFps(fps, "skating velocity");
  Check(height_threshold_m > 0.0, "skating velocity: height threshold must be positive, got " +
                                      std::to_string(height_threshold_m));
  CheckTrajectory(p_W_points, "skating velocity");
  const Eigen::Index P = p_W_points.cols() / 3;
  double sum = 0.0;
  int64_t count = 0;
  for (Eigen::Index t = 0; t + 1 < p_W_points.rows(); ++t) {
    for (Eigen::Index p = 0; p < P; ++p) {
      if (std::abs(p_W_points(t, 3 * p + 2) - ground_z) < height_threshold_m) {
        const Eigen::Vector2d d =
            (p_W_points.block<1, 2>(t + 1, 3 * p) - p_W_points.block<1, 2>(t, 3 * p)).transpose();
        sum += d.norm() * fps;
        ++count;
      }
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : kNaN;
}

double Jerk(const Eigen::MatrixXd& p_W_points, double fps) {
  CheckFps(fps, "jerk");
  CheckTrajectory(p_W_points, "jerk");
  const Eigen::Index T = p_W_points.rows(), E = p_W_points.cols() / 3;
  if (T < 4) return kNaN;
  const double fps3 = fps * fps * fps;
  double sum = 0.0;
  for (Eigen::Index t = 0; t + 3 < T; ++t) {
    for (Eigen::Index e = 0; e < E; ++e) {
      const auto p = [&](Eigen::Index f) {
        return p_W_points.block<1, 3>(f, 3 * e).transpose().eval();
      };
      sum += (p(t + 3) - 3.0 * p(t + 2) + 3.0 * p(t + 1) - p(t)).norm() * fps3;
    }
  }
  return sum / static_cast<double>((T - 3) * E);
}

PenetrationSummary SummarizePenetration(const std::vector<double>& depth_m, double tolerance_m) {
  Check(tolerance_m >= 0.0, "penetration: tolerance_m must be >= 0");
  PenetrationSummary out;
  double sum = 0.0;
  for (size_t t = 0; t < depth_m.size(); ++t) {
    const double d = depth_m[t];
    Check(!std::isnan(d), "penetration: depth of frame " + std::to_string(t) + " is NaN");
    out.max_m = std::max(out.max_m, d);
    if (d > tolerance_m) {
      ++out.frames;
      sum += d;
    }
  }
  out.duration = depth_m.empty() ? 0.0 : static_cast<double>(out.frames) / depth_m.size();
  out.depth_m = out.frames > 0 ? sum / out.frames : std::numeric_limits<double>::quiet_NaN();
  return out;
}

namespace {

void CheckFeet(const Eigen::MatrixXd& per_foot, Eigen::Index feet, const Eigen::MatrixXd& contacts,
               const char* what) {
  Check(contacts.rows() == per_foot.rows() && contacts.cols() == feet,
        std::string(what) + ": " + std::to_string(per_foot.rows()) + " frames of " +
            std::to_string(feet) + " feet but contacts are " + std::to_string(contacts.rows()) +
            " x " + std::to_string(contacts.cols()));
}

}  // namespace

double FootSlidingDuration(const Eigen::MatrixXd& p_W_toes, const Eigen::MatrixXd& contacts,
                           double step_threshold_m) {
  CheckTrajectory(p_W_toes, "foot sliding");
  Check(step_threshold_m > 0.0, "foot sliding: step_threshold_m must be > 0");
  const Eigen::Index F = p_W_toes.cols() / 3;
  CheckFeet(p_W_toes, F, contacts, "foot sliding");
  int64_t sticking = 0, sliding = 0;
  for (Eigen::Index t = 0; t < p_W_toes.rows(); ++t) {
    bool any_contact = false, any_slide = false;
    for (Eigen::Index f = 0; f < F; ++f) {
      if (!(contacts(t, f) > 0.5)) continue;
      any_contact = true;
      if (t == 0) continue;
      const Eigen::Vector2d step = p_W_toes.block<1, 2>(t, 3 * f).transpose() -
                                   p_W_toes.block<1, 2>(t - 1, 3 * f).transpose();
      if (step.norm() > step_threshold_m) any_slide = true;
    }
    sticking += any_contact ? 1 : 0;
    sliding += any_slide ? 1 : 0;
  }
  return sticking > 0 ? static_cast<double>(sliding) / static_cast<double>(sticking)
                      : std::numeric_limits<double>::quiet_NaN();
}

double ContactPreservation(const Eigen::MatrixXd& sole_z, const Eigen::MatrixXd& contacts,
                           double distance_threshold_m, double ground_z) {
  Check(sole_z.allFinite(), "contact preservation: sole heights must be finite");
  CheckFeet(sole_z, sole_z.cols(), contacts, "contact preservation");
  int64_t frames = 0, kept = 0;
  for (Eigen::Index t = 0; t < sole_z.rows(); ++t) {
    bool any = false, all_touch = true;
    for (Eigen::Index f = 0; f < sole_z.cols(); ++f) {
      if (!(contacts(t, f) > 0.5)) continue;
      any = true;
      if (sole_z(t, f) - ground_z > distance_threshold_m) all_touch = false;
    }
    if (!any) continue;
    ++frames;
    kept += all_touch ? 1 : 0;
  }
  return frames > 0 ? static_cast<double>(kept) / static_cast<double>(frames)
                    : std::numeric_limits<double>::quiet_NaN();
}

double L1DiversitySum(const Eigen::MatrixXd& X) {
  if (X.rows() == 0) return 0.0;
  Check(X.allFinite(), "L1 diversity: the sequence has non-finite values");
  const Eigen::RowVectorXd mean = X.colwise().mean();
  return (X.rowwise() - mean).cwiseAbs().sum();
}

void L1DiversityAccumulator::Add(const Eigen::MatrixXd& X) {
  sum_ += L1DiversitySum(X);
  frames_ += X.rows();
}

void L1DiversityAccumulator::Merge(const L1DiversityAccumulator& other) {
  sum_ += other.sum_;
  frames_ += other.frames_;
}

double L1DiversityAccumulator::Corpus() const {
  return frames_ > 0 ? sum_ / static_cast<double>(frames_) : kNaN;
}

}  // namespace ikeer::retarget
