#include "filters/balance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/error.h"
#include "retarget/robot_kinematics.h"
#include "retarget/support_polygon.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::filters {

using retarget::ConvexHull;
using retarget::SignedDistanceToConvexPolygon;
namespace {

// d/dt of the rows of X (T, 3) at fps: central differences, one-sided at the ends.
Eigen::MatrixXd RateOf(const Eigen::MatrixXd& X, double fps) {
  const Eigen::Index T = X.rows();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(T, X.cols());
  if (T < 2) return out;
  for (Eigen::Index t = 0; t < T; ++t) {
    const Eigen::Index a = std::max<Eigen::Index>(0, t - 1), b = std::min(T - 1, t + 1);
    out.row(t) = (X.row(b) - X.row(a)) * fps / static_cast<double>(b - a);
  }
  return out;
}

}  // namespace

CentroidalMotion ComputeCentroidalMotion(const retarget::RobotModel& model,
                                         const retarget::RobotTrajectory& traj, double ground_z) {
  const int T = traj.frames();
  if (traj.p_WR.rows() != T || static_cast<int>(traj.R_WR.size()) != T ||
      traj.q.cols() != model.num_q()) {
    throw Error("centroidal motion: the trajectory has " + std::to_string(T) + " x " +
                std::to_string(traj.q.cols()) + " joint values (model: " +
                std::to_string(model.num_q()) + "), " + std::to_string(traj.p_WR.rows()) +
                " root positions and " + std::to_string(traj.R_WR.size()) + " orientations");
  }
  return ComputeCentroidalMotion(retarget::TrajectoryFk(model, traj), traj.fps, ground_z);
}

CentroidalMotion ComputeCentroidalMotion(const retarget::TrajectoryFk& fk, double fps,
                                         double ground_z) {
  const retarget::RobotModel& model = fk.model();
  const int T = fk.frames();
  const int B = model.num_bodies();
  if (!(fps > 0.0)) throw Error("centroidal motion: fps must be > 0");
  if (!(model.total_mass() > 0.0)) {
    throw Error("centroidal motion: robot " + model.source() + " has no mass (URDF inertials)");
  }
  const double dt = 1.0 / fps;

  // Per frame and body: the body's CoM in W and its orientation.
  std::vector<Eigen::Vector3d> p_WBcm(static_cast<size_t>(T) * B);
  std::vector<Eigen::Matrix3d> R_WB(static_cast<size_t>(T) * B);
  CentroidalMotion out;
  out.mass = model.total_mass();
  out.ground_z = ground_z;
  out.p_WCm.resize(T, 3);
  for (int t = 0; t < T; ++t) {
    const retarget::RobotData<double>& data = fk.frame(t);
    for (int b = 0; b < B; ++b) {
      const size_t i = static_cast<size_t>(t) * B + b;
      p_WBcm[i] = retarget::TransformPoint(data.X_WB[b], model.body(b).p_BBcm);
      R_WB[i] = data.X_WB[b].R;
    }
    out.p_WCm.row(t) = fk.p_WCm(t).transpose();
  }

  // L(t) = Σ_b m_b (p_b − c) × v_b + R_b I_b R_bᵀ ω_b, with central-difference velocities.
  out.L_Cm = Eigen::MatrixXd::Zero(T, 3);
  if (T >= 2) {
    for (int t = 0; t < T; ++t) {
      const int a = std::max(0, t - 1), c = std::min(T - 1, t + 1);
      const double span = (c - a) * dt;
      const Eigen::Vector3d p_c = out.p_WCm.row(t).transpose();
      Eigen::Vector3d L = Eigen::Vector3d::Zero();
      for (int b = 0; b < B; ++b) {
        const retarget::RobotModel::Body& body = model.body(b);
        if (body.mass == 0.0 && body.I_BBcm_B.isZero(0.0)) continue;
        const size_t i = static_cast<size_t>(t) * B + b;
        const size_t ia = static_cast<size_t>(a) * B + b, ic = static_cast<size_t>(c) * B + b;
        const Eigen::Vector3d v = (p_WBcm[ic] - p_WBcm[ia]) / span;
        const Eigen::AngleAxisd turn(R_WB[ic] * R_WB[ia].transpose());
        const Eigen::Vector3d w = turn.axis() * (turn.angle() / span);
        L += body.mass * (p_WBcm[i] - p_c).cross(v) +
             R_WB[i] * body.I_BBcm_B * R_WB[i].transpose() * w;
      }
      out.L_Cm.row(t) = L.transpose();
    }
  }
  out.Ld_Cm = T >= 3 ? RateOf(out.L_Cm, fps) : Eigen::MatrixXd::Zero(T, 3);

  // c̈: second differences (the ends take their neighbour's).
  out.a_WCm = Eigen::MatrixXd::Zero(T, 3);
  if (T >= 3) {
    for (int t = 1; t + 1 < T; ++t) {
      out.a_WCm.row(t) =
          (out.p_WCm.row(t + 1) - 2.0 * out.p_WCm.row(t) + out.p_WCm.row(t - 1)) / (dt * dt);
    }
    out.a_WCm.row(0) = out.a_WCm.row(1);
    out.a_WCm.row(T - 1) = out.a_WCm.row(T - 2);
  }
  return out;
}

Eigen::Vector2d ZeroMomentPoint(const CentroidalMotion& m, int t, double gravity) {
  if (t < 0 || t >= m.frames()) {
    throw Error("ZeroMomentPoint: frame " + std::to_string(t) + " of " +
                std::to_string(m.frames()));
  }
  const Eigen::Vector3d c = m.p_WCm.row(t).transpose();
  const Eigen::Vector3d a = m.a_WCm.row(t).transpose();
  const Eigen::Vector3d Ld = m.Ld_Cm.row(t).transpose();
  const double fz = a.z() + gravity;  // f_z / m
  if (!(fz > 0.0)) {
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const double h = c.z() - m.ground_z;
  return {c.x() - h * a.x() / fz - Ld.y() / (m.mass * fz),
          c.y() - h * a.y() / fz + Ld.x() / (m.mass * fz)};
}

namespace {

// The largest finite value; NaN when there is none.
double MaxFinite(const std::vector<double>& v) {
  double out = std::numeric_limits<double>::quiet_NaN();
  for (double x : v) {
    if (std::isfinite(x) && (std::isnan(out) || x > out)) out = x;
  }
  return out;
}

}  // namespace

double BalanceTrace::zmp_outside_max() const { return MaxFinite(zmp_outside); }
double BalanceTrace::com_outside_max() const { return MaxFinite(com_outside); }

double BalanceTrace::double_support_zmp_outside_max() const {
  std::vector<double> v;
  for (size_t t = 0; t < zmp_outside.size(); ++t) {
    if (double_support[t]) v.push_back(zmp_outside[t]);
  }
  return MaxFinite(v);
}

double BalanceTrace::double_support_zmp_outside_frac() const {
  int n = 0, outside = 0;
  for (size_t t = 0; t < zmp_outside.size(); ++t) {
    if (!double_support[t] || !std::isfinite(zmp_outside[t])) continue;
    ++n;
    if (zmp_outside[t] > 0.0) ++outside;
  }
  return n > 0 ? static_cast<double>(outside) / n : std::numeric_limits<double>::quiet_NaN();
}

BalanceTrace MeasureBalance(const retarget::RobotDescription& robot,
                            const retarget::RobotTrajectory& traj, double contact_height_m) {
  return MeasureBalance(robot, traj, retarget::TrajectoryFk(robot.model, traj), contact_height_m);
}

BalanceTrace MeasureBalance(const retarget::RobotDescription& robot,
                            const retarget::RobotTrajectory& traj, const retarget::TrajectoryFk& fk,
                            double contact_height_m) {
  const int T = traj.frames();
  if (fk.frames() != T) {
    throw Error("balance: the FK has " + std::to_string(fk.frames()) + " frames, the trajectory " +
                std::to_string(T));
  }
  const CentroidalMotion centroidal = ComputeCentroidalMotion(fk, traj.fps);
  const bool labelled = traj.contacts.rows() == T && traj.contacts.cols() >= 2;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  BalanceTrace out;
  out.zmp_outside.assign(static_cast<size_t>(T), kNaN);
  out.com_outside.assign(static_cast<size_t>(T), kNaN);
  out.double_support.assign(static_cast<size_t>(T), false);
  for (int t = 0; t < T; ++t) {
    const retarget::RobotData<double>& data = fk.frame(t);
    std::vector<Eigen::Vector2d> support;
    bool left = false, right = false;
    for (const retarget::FootDescription& foot : robot.feet) {
      std::vector<int> sole = foot.contact_points;
      if (sole.empty()) sole = {foot.toe, foot.heel};
      const int column = foot.name == "left" ? 0 : foot.name == "right" ? 1 : -1;
      // A foot the retargeting put in contact supports; so does one it left free that is on
      // the floor anyway (a robot that could not lift the foot the human lifted still stands
      // on it: the H1's narrow soles and wide stance make that single-foot polygon miss a
      // CoM that the two feet really hold).
      double lowest = std::numeric_limits<double>::infinity();
      for (int pt : sole) lowest = std::min(lowest, data.p_WP[pt].z());
      const bool labelled_contact = labelled && column >= 0 && traj.contacts(t, column) > 0.5;
      if (labelled_contact) (column == 0 ? left : right) = true;
      if (!labelled_contact && !(lowest < contact_height_m)) continue;
      for (int pt : sole) support.push_back(data.p_WP[pt].head<2>());
    }
    if (support.empty()) continue;
    ++out.support_frames;
    out.double_support[static_cast<size_t>(t)] = left && right;
    const std::vector<Eigen::Vector2d> hull = ConvexHull(support);
    out.com_outside[t] = SignedDistanceToConvexPolygon(
        hull, Eigen::Vector2d(centroidal.p_WCm(t, 0), centroidal.p_WCm(t, 1)));
    const Eigen::Vector2d p_zmp = ZeroMomentPoint(centroidal, t);
    out.zmp_outside[t] = p_zmp.allFinite() ? SignedDistanceToConvexPolygon(hull, p_zmp)
                                           : std::numeric_limits<double>::infinity();
    if (!p_zmp.allFinite()) ++out.unloaded_frames;
  }
  return out;
}

}  // namespace ikeer::filters
