// Balance for the robot_attributes filter: the support polygon of the feet in contact (the
// convex hull of their sole contact points, projected on the floor), the robot's whole-body
// dynamics (centre of mass, its acceleration, the centroidal angular momentum and its rate, from
// the URDF inertials through the project's FK) and the point that must lie inside the polygon:
// the zero-moment point (dynamic balance) or the CoM's ground projection (static balance).
//
//   const CentroidalMotion cm = ComputeCentroidalMotion(model, traj);  // whole trajectory
//   const Eigen::Vector2d p_zmp = ZeroMomentPoint(cm, t);               // on the floor z = 0
//   const double d = SignedDistanceToConvexPolygon(ConvexHull(sole_points_xy), p_zmp);
//   // d > 0: the ZMP is d metres outside the support polygon; d <= 0: inside, −d metres from
//   // its nearest edge.
//
// ZMP (Kajita et al., "Introduction to Humanoid Robotics", 3.3; Sardain & Bessonnet 2004): the
// ground reaction balances gravity and the rate of momentum, f = m (c̈ + g e_z) and, about the
// CoM, the contact moment is L̇ (centroidal angular momentum rate). The point p on the floor
// z = z_g about which the contact moment has no horizontal part is
//   p_x = c_x − (c_z − z_g) c̈_x / (c̈_z + g) − L̇_y / (m (c̈_z + g))
//   p_y = c_y − (c_z − z_g) c̈_y / (c̈_z + g) + L̇_x / (m (c̈_z + g));
// for a point mass (L = 0) at constant height, p_x = c_x − c_z c̈_x / g.
// Time derivatives are central differences of the FK of consecutive frames (one-sided at the
// ends): body velocities v_b = (p_b(t+1) − p_b(t−1)) / 2Δt, angular velocities
// ω_b = log(R_b(t+1) R_b(t−1)ᵀ) / 2Δt (in W), L = Σ_b m_b (p_b − c) × v_b + R_b I_b R_bᵀ ω_b,
// then L̇ and c̈ the same way (c̈ the second difference).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"
#include "retarget/support_polygon.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::filters {

// Standard gravity (m/s²).
inline constexpr double kGravity = retarget::kStandardGravity;

// The whole-body centroidal motion of a trajectory, per frame, in the world frame W.
struct CentroidalMotion {
  double mass = 0.0;      // total mass (kg)
  double ground_z = 0.0;  // the floor the ZMP is taken on
  Eigen::MatrixXd p_WCm;  // (T, 3) centre of mass (m)
  Eigen::MatrixXd a_WCm;  // (T, 3) its acceleration (m/s²)
  Eigen::MatrixXd L_Cm;   // (T, 3) angular momentum about the CoM (kg m²/s)
  Eigen::MatrixXd Ld_Cm;  // (T, 3) its rate of change (N m)
  int frames() const { return static_cast<int>(p_WCm.rows()); }
};

// FK of every frame of `traj` (p_WR, R_WR, q in the model's q order) and the finite differences
// above. Fewer than 3 frames give zero accelerations and rates (nothing to differentiate).
// Throws Error for mismatched sizes, fps <= 0 or a model without mass.
CentroidalMotion ComputeCentroidalMotion(const retarget::RobotModel& model,
                                         const retarget::RobotTrajectory& traj,
                                         double ground_z = 0.0);
// The same from a trajectory's FK (the sequence's cache, retarget/trajectory_fk.h) at `fps`.
CentroidalMotion ComputeCentroidalMotion(const retarget::TrajectoryFk& fk, double fps,
                                         double ground_z = 0.0);

// The ZMP of frame t on the floor (formula above). When c̈_z + g <= 0 (the robot falls faster
// than gravity: no contact force can exist) the result is not finite.
Eigen::Vector2d ZeroMomentPoint(const CentroidalMotion& motion, int t, double gravity = kGravity);

// Balance of a trajectory, per frame: how far the ZMP and the CoM's ground projection lie outside
// the support polygon (SignedDistanceToConvexPolygon; NaN on frames with no foot in contact,
// +inf when no contact force can exist). Support feet: the feet the retargeting solved in
// contact (traj.contacts, column 0 the foot named "left", 1 "right") and every other foot
// whose lowest sole contact point is below contact_height_m (on the floor, so it bears weight
// whatever the labels say; without labels this height test alone decides). The polygon is the
// convex hull of the support feet's contact points (robot.yaml contact_points), projected on
// the floor z = 0.
struct BalanceTrace {
  std::vector<double> zmp_outside, com_outside;  // T each (m)
  // T: both the left and the right foot labelled in contact (double support; the frames the
  // refinement's zmp loss works on).
  std::vector<bool> double_support;
  int support_frames = 0;  // frames with a foot in contact
  // Support frames on which the ZMP does not exist (zmp_outside = +inf): the CoM falls at g or
  // faster, so the feet carry no load (a jump's take-off and landing frames on real mocap).
  int unloaded_frames = 0;
  // Max over the support frames with a ZMP (the unloaded ones are counted above, not here: a
  // single +inf would hide every other frame's margin); NaN when there are none.
  double zmp_outside_max() const;
  double com_outside_max() const;
  // Over the double-support frames with a ZMP: the largest distance outside (NaN when there are
  // none) and the fraction of them with the ZMP outside the polygon.
  double double_support_zmp_outside_max() const;
  double double_support_zmp_outside_frac() const;
};
BalanceTrace MeasureBalance(const retarget::RobotDescription& robot,
                            const retarget::RobotTrajectory& traj, double contact_height_m);
// The same on the trajectory's FK (`fk` of `traj` on robot.model; Error when its frame count
// differs).
BalanceTrace MeasureBalance(const retarget::RobotDescription& robot,
                            const retarget::RobotTrajectory& traj, const retarget::TrajectoryFk& fk,
                            double contact_height_m);

}  // namespace ikeer::filters
