#include "curation/exports/tracking_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "io/error.h"
#include "io/npy.h"
#include "io/npz.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {
namespace {

// The rotation vector of R_WB(t+) R_WB(t-)ᵀ given as a quaternion, on the short arc (Isaac
// Lab's axis_angle_from_quat, which csv_to_npz uses).
Eigen::Vector3d RotationVector(Eigen::Quaterniond d) {
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  const double s = d.vec().norm();
  const double angle = 2.0 * std::atan2(s, d.w());
  return s > 1e-12 ? Eigen::Vector3d(d.vec() * (angle / s)) : Eigen::Vector3d(2.0 * d.vec());
}

// The source motion at the output times (see the header for the rule).
struct Resampled {
  std::vector<Eigen::Vector3d> p_WR;
  std::vector<Eigen::Quaterniond> R_WR;
  Eigen::MatrixXd q;  // (N, nq) in the robot's q order
};

Resampled Resample(const retarget::RobotTrajectory& r, int begin, int end, double fps_out) {
  const int T = end - begin;
  const int N = TrackingFrameCount(T, r.fps, fps_out);
  const int nq = static_cast<int>(r.q.cols());
  Resampled out;
  out.p_WR.resize(N);
  out.R_WR.resize(N);
  out.q.resize(N, nq);
  const double duration = (T - 1) * (1.0 / r.fps);
  const double dt = 1.0 / fps_out;
  for (int i = 0; i < N; ++i) {
    int i0 = 0, i1 = 0;
    double blend = 0.0;
    if (T > 1) {
      const double x = (i * dt) / duration * (T - 1);
      i0 = std::clamp(static_cast<int>(std::floor(x)), 0, T - 1);
      i1 = std::min(i0 + 1, T - 1);
      blend = x - i0;
    }
    const int s0 = begin + i0, s1 = begin + i1;
    out.p_WR[i] = (r.p_WR.row(s0) * (1.0 - blend) + r.p_WR.row(s1) * blend).transpose();
    out.q.row(i) = r.q.row(s0) * (1.0 - blend) + r.q.row(s1) * blend;
    const Eigen::Quaterniond q0 = r.R_WR[s0].normalized(), q1 = r.R_WR[s1].normalized();
    out.R_WR[i] = blend == 0.0 ? q0 : q0.slerp(blend, q1).normalized();  // Eigen: short arc
  }
  return out;
}

// np.gradient along rows with spacing dt (edge_order 1); zeros for one row.
Eigen::MatrixXd Gradient(const Eigen::MatrixXd& x, double dt) {
  const int n = static_cast<int>(x.rows());
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(x.rows(), x.cols());
  if (n < 2) return g;
  g.row(0) = (x.row(1) - x.row(0)) / dt;
  g.row(n - 1) = (x.row(n - 1) - x.row(n - 2)) / dt;
  for (int i = 1; i + 1 < n; ++i) g.row(i) = (x.row(i + 1) - x.row(i - 1)) / (2.0 * dt);
  return g;
}

// w_WR per frame from neighbouring orientations (csv_to_npz's _so3_derivative).
std::vector<Eigen::Vector3d> AngularVelocity(const std::vector<Eigen::Quaterniond>& R, double dt) {
  const int n = static_cast<int>(R.size());
  std::vector<Eigen::Vector3d> w(n, Eigen::Vector3d::Zero());
  if (n == 2) {
    w[0] = w[1] = RotationVector(R[1] * R[0].conjugate()) / dt;
  } else if (n >= 3) {
    for (int i = 1; i + 1 < n; ++i) {
      w[i] = RotationVector(R[i + 1] * R[i - 1].conjugate()) / (2.0 * dt);
    }
    w[0] = w[1];
    w[n - 1] = w[n - 2];
  }
  return w;
}

}  // namespace

int TrackingFrameCount(int frames, double fps_in, double fps_out) {
  Check(fps_in > 0 && fps_out > 0, "TrackingFrameCount: frame rates must be positive");
  if (frames <= 1) return 1;
  const double duration = (frames - 1) * (1.0 / fps_in);  // as csv_to_npz computes it
  return static_cast<int>(std::ceil(duration / (1.0 / fps_out)));
}

TrackingMotion ComputeTrackingMotion(const retarget::RobotTrajectory& r, int begin, int end,
                                     const retarget::RobotDescription& description,
                                     const ModelOrder& order, double fps_out) {
  const retarget::RobotModel& model = description.model;
  Check(begin >= 0 && end <= r.frames() && end > begin,
        "tracking export: empty or out-of-range frame span");
  Check(r.q.cols() == model.num_q(), "tracking export: the trajectory has " +
                                         std::to_string(r.q.cols()) + " joints, the robot " +
                                         std::to_string(model.num_q()));
  const Resampled s = Resample(r, begin, end, fps_out);
  const int N = static_cast<int>(s.R_WR.size());
  const int nq = model.num_q();
  const int B = static_cast<int>(order.bodies.size());
  const double dt = 1.0 / fps_out;

  Eigen::MatrixXd p_WR(N, 3);
  for (int i = 0; i < N; ++i) p_WR.row(i) = s.p_WR[i].transpose();
  const Eigen::MatrixXd v_WR = Gradient(p_WR, dt);
  const Eigen::MatrixXd qdot = Gradient(s.q, dt);
  const std::vector<Eigen::Vector3d> w_WR = AngularVelocity(s.R_WR, dt);

  TrackingMotion m;
  m.fps = fps_out;
  m.frames = N;
  m.joint_names = order.joint_names;
  m.body_names = order.body_names;
  m.joint_pos.reserve(static_cast<size_t>(N) * nq);
  m.joint_vel.reserve(static_cast<size_t>(N) * nq);
  m.body_pos_w.reserve(static_cast<size_t>(N) * B * 3);
  m.body_quat_w.reserve(static_cast<size_t>(N) * B * 4);
  m.body_lin_vel_w.reserve(static_cast<size_t>(N) * B * 3);
  m.body_ang_vel_w.reserve(static_cast<size_t>(N) * B * 3);

  std::vector<int> frame_of_body(model.num_bodies());
  for (int b = 0; b < model.num_bodies(); ++b)
    frame_of_body[b] = model.FrameIndex(model.body(b).link);
  retarget::RobotData<double> data(model);
  Eigen::MatrixXd J(3, retarget::kRootColumns + nq);
  Eigen::VectorXd u(retarget::kRootColumns + nq);  // [v_WR; q̇] in the Jacobians' columns
  for (int i = 0; i < N; ++i) {
    const Eigen::Matrix3d R_WR = s.R_WR[i].toRotationMatrix();
    const Eigen::VectorXd q = s.q.row(i).transpose();
    retarget::ForwardKinematics(model, s.p_WR[i], R_WR, q, &data);
    u.head<3>() = v_WR.row(i).transpose();
    u.tail(nq) = qdot.row(i).transpose();
    for (int k = 0; k < nq; ++k) {
      m.joint_pos.push_back(static_cast<float>(q(order.joints[k])));
      m.joint_vel.push_back(static_cast<float>(qdot(i, order.joints[k])));
    }
    for (int b : order.bodies) {
      const retarget::Pose<double>& X_WB = data.X_WB[b];
      retarget::BodyPointJacobian(model, data, b, X_WB.p, J);
      const Eigen::Vector3d v_WB = J * u + w_WR[i].cross(X_WB.p - s.p_WR[i]);
      retarget::FrameAngularJacobian(model, data, frame_of_body[b], J);
      const Eigen::Vector3d w_WB = J * u + w_WR[i];
      Eigen::Quaterniond q_WB(X_WB.R);
      q_WB.normalize();
      if (q_WB.w() < 0) q_WB.coeffs() = -q_WB.coeffs();
      for (int c = 0; c < 3; ++c) {
        m.body_pos_w.push_back(static_cast<float>(X_WB.p(c)));
        m.body_lin_vel_w.push_back(static_cast<float>(v_WB(c)));
        m.body_ang_vel_w.push_back(static_cast<float>(w_WB(c)));
      }
      for (double c : {q_WB.w(), q_WB.x(), q_WB.y(), q_WB.z()}) {
        m.body_quat_w.push_back(static_cast<float>(c));
      }
    }
  }
  return m;
}

std::string EncodeTrackingNpz(const TrackingMotion& m) {
  const int64_t N = m.frames;
  const int64_t n = static_cast<int64_t>(m.joint_names.size());
  const int64_t B = static_cast<int64_t>(m.body_names.size());
  std::vector<std::pair<std::string, io::NpyArray>> arrays;
  arrays.emplace_back("fps", io::NpyArray::FromDoubles({1}, {m.fps}));
  arrays.emplace_back("joint_pos", io::NpyArray::FromFloats({N, n}, m.joint_pos));
  arrays.emplace_back("joint_vel", io::NpyArray::FromFloats({N, n}, m.joint_vel));
  arrays.emplace_back("body_pos_w", io::NpyArray::FromFloats({N, B, 3}, m.body_pos_w));
  arrays.emplace_back("body_quat_w", io::NpyArray::FromFloats({N, B, 4}, m.body_quat_w));
  arrays.emplace_back("body_lin_vel_w", io::NpyArray::FromFloats({N, B, 3}, m.body_lin_vel_w));
  arrays.emplace_back("body_ang_vel_w", io::NpyArray::FromFloats({N, B, 3}, m.body_ang_vel_w));
  arrays.emplace_back("joint_names", io::NpyArray::FromStrings({n}, m.joint_names));
  arrays.emplace_back("body_names", io::NpyArray::FromStrings({B}, m.body_names));
  return io::SerializeNpz(arrays, io::NpzCompression::kStored);
}

}  // namespace ikeer::curation
