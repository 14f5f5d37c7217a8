#include "tools/ikeer/bench_kdl.h"

#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>

#include "io/error.h"
#include "retarget/pose.h"
#include "retarget/robot_kinematics.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::bench {
namespace {

using retarget::Keypoint;
using retarget::Pose;
using retarget::RobotModel;

// The four limb ends, by SMPL-X joint: the map may name its keypoints as it likes.
const char* const kLimbJoints[] = {"left_ankle", "right_ankle", "left_wrist", "right_wrist"};

KDL::Vector ToKdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::Rotation ToKdl(const Eigen::Matrix3d& R) {
  return KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                       R(2, 2));
}

KDL::Frame ToKdl(const Pose<double>& X) { return KDL::Frame(ToKdl(X.R), ToKdl(X.p)); }

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double AngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

}  // namespace

void KdlPeerStats::Add(const KdlPeerStats& o) {
  frames += o.frames;
  solves += o.solves;
  wall_s += o.wall_s;
  cpu_s += o.cpu_s;
  failures += o.failures;
  iterations += o.iterations;
  out_of_limits += o.out_of_limits;
  pos_err_sum_m += o.pos_err_sum_m;
  pos_err_max_m = std::max(pos_err_max_m, o.pos_err_max_m);
  rot_err_sum_rad += o.rot_err_sum_rad;
  rot_err_max_rad = std::max(rot_err_max_rad, o.rot_err_max_rad);
  ik_init_pos_err_sum_m += o.ik_init_pos_err_sum_m;
  ik_init_rot_err_sum_rad += o.ik_init_rot_err_sum_rad;
}

struct KdlLimbPeer::Impl {
  struct Limb {
    KdlLimbInfo info;
    int keypoint = 0;
    int base_body = 0;
    std::vector<int> q_index;  // per chain joint, its entry in the robot's q
    Pose<double> X_BT;         // the tip (tracked point, rotation link's axes) in the end body
    KDL::Chain chain;
    std::unique_ptr<KDL::ChainIkSolverPos_LMA> solver;  // refers to `chain`
  };

  const retarget::RobotDescription& robot;
  const retarget::KeypointMap& map;
  std::vector<Limb> limbs;

  Impl(const retarget::RobotDescription& r, const retarget::KeypointMap& m) : robot(r), map(m) {
    const RobotModel& model = robot.model;
    std::vector<int> children(static_cast<size_t>(model.num_bodies()), 0);
    for (int b = 1; b < model.num_bodies(); ++b) ++children[model.body(b).parent];
    for (const char* joint : kLimbJoints) {
      const int human = retarget::SmplxJointIndex(joint);
      int k = -1;
      for (int i = 0; i < map.num_keypoints(); ++i) {
        if (map.keypoint(i).human_joint == human) k = i;
      }
      if (k < 0) {
        throw Error("bench: keypoint map " + map.path().string() +
                    " has no keypoint on the SMPL-X joint " + joint + " (the KDL peer's limbs)");
      }
      limbs.push_back(MakeLimb(k, children));
    }
    // The solver keeps a reference to its chain: build it once the chains stop moving.
    for (Limb& limb : limbs) limb.solver = std::make_unique<KDL::ChainIkSolverPos_LMA>(limb.chain);
  }

  Limb MakeLimb(int k, const std::vector<int>& children) const {
    const RobotModel& model = robot.model;
    const Keypoint& kp = map.keypoint(k);
    const RobotModel::Frame& F = model.frame(kp.rotation_frame);
    if (F.body != kp.body) {
      throw Error("bench: keypoint " + kp.name + " of " + map.path().string() +
                  ": its rotation link " + kp.robot_rotation +
                  " is not on the body of its point (a KDL chain has one tip)");
    }
    Limb limb;
    limb.keypoint = k;
    // Bodies from the tip up to (not including) the nearest branching ancestor.
    std::vector<int> path;
    int b = kp.body;
    while (b > 0) {
      path.push_back(b);
      b = model.body(b).parent;
      if (children[static_cast<size_t>(b)] > 1) break;
    }
    if (path.empty()) throw Error("bench: keypoint " + kp.name + " is on the root body");
    limb.base_body = b;
    std::reverse(path.begin(), path.end());
    for (int body_index : path) {
      const RobotModel::Body& body = model.body(body_index);
      // The body's frame coincides with its joint frame J at q = 0 and turns about the joint
      // axis through J's origin (robot_model.h), which is KDL's RotAxis joint in the parent.
      const Eigen::Vector3d axis_P = body.X_PJ.R * body.axis_J;
      const KDL::Joint joint(body.joint, ToKdl(body.X_PJ.p), ToKdl(axis_P), KDL::Joint::RotAxis);
      limb.chain.addSegment(KDL::Segment(body.link, joint, ToKdl(body.X_PJ)));
      limb.q_index.push_back(body.q_index);
    }
    limb.X_BT = Pose<double>(F.X_BF.R, kp.p_BP);
    limb.chain.addSegment(
        KDL::Segment(kp.name + "_tip", KDL::Joint(KDL::Joint::None), ToKdl(limb.X_BT)));
    limb.info.keypoint = kp.name;
    limb.info.base_link = model.body(limb.base_body).link;
    limb.info.tip_link = model.body(kp.body).link;
    limb.info.joints = static_cast<int>(limb.chain.getNrOfJoints());
    return limb;
  }

  KdlPeerStats Solve(const retarget::RetargetTargets& targets,
                     const retarget::RobotTrajectory& base) {
    const RobotModel& model = robot.model;
    const int T = targets.frames();
    if (base.frames() != T || static_cast<int>(base.R_WR.size()) != T) {
      throw Error("bench: the KDL peer needs ik_init's trajectory of the same " +
                  std::to_string(T) + " frames (got " + std::to_string(base.frames()) + ")");
    }
    // Goals in each chain's base, from the robot's own FK at ik_init's solution (untimed).
    retarget::RobotData<double> data(model);
    std::vector<std::vector<KDL::Frame>> goals(limbs.size(), std::vector<KDL::Frame>(T));
    for (int t = 0; t < T; ++t) {
      const Eigen::Matrix3d R_WR = base.R_WR[static_cast<size_t>(t)].toRotationMatrix();
      retarget::ForwardKinematics(model, Eigen::Vector3d(base.p_WR.row(t).transpose()), R_WR,
                                  Eigen::VectorXd(base.q.row(t).transpose()), &data);
      for (size_t c = 0; c < limbs.size(); ++c) {
        const Pose<double>& X_WBase = data.X_WB[limbs[c].base_body];
        const int k = limbs[c].keypoint;
        const Pose<double> X_WGoal(targets.rotation(t, k), targets.position(t, k));
        goals[c][static_cast<size_t>(t)] = ToKdl(X_WBase.inverse() * X_WGoal);
      }
    }

    KdlPeerStats s;
    s.frames = T;
    s.solves = static_cast<int64_t>(T) * static_cast<int64_t>(limbs.size());
    std::vector<Eigen::MatrixXd> solutions;
    std::vector<KDL::JntArray> q_prev, q_out;
    const Eigen::VectorXd lower = model.lower_limits(), upper = model.upper_limits();
    for (const Limb& limb : limbs) {
      const unsigned n = limb.chain.getNrOfJoints();
      solutions.emplace_back(T, n);
      q_prev.emplace_back(n);
      q_out.emplace_back(n);
      for (unsigned i = 0; i < n; ++i) {
        const int j = limb.q_index[i];
        q_prev.back()(i) = std::clamp(0.0, lower[j], upper[j]);
      }
    }

    const double cpu0 = ThreadCpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    for (int t = 0; t < T; ++t) {
      for (size_t c = 0; c < limbs.size(); ++c) {
        KDL::ChainIkSolverPos_LMA& solver = *limbs[c].solver;
        if (solver.CartToJnt(q_prev[c], goals[c][static_cast<size_t>(t)], q_out[c]) < 0) {
          ++s.failures;
        }
        s.iterations += solver.lastNrOfIter;
        solutions[c].row(t) = q_out[c].data.transpose();
        q_prev[c] = q_out[c];
      }
    }
    s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    s.cpu_s = ThreadCpuSeconds() - cpu0;

    // Errors with the project's FK: ik_init's pose, then the KDL joints written into it.
    for (int t = 0; t < T; ++t) {
      const Eigen::Matrix3d R_WR = base.R_WR[static_cast<size_t>(t)].toRotationMatrix();
      const Eigen::Vector3d p_WR = base.p_WR.row(t).transpose();
      Eigen::VectorXd q = base.q.row(t).transpose();
      retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);
      for (const Limb& limb : limbs) {
        const Keypoint& kp = map.keypoint(limb.keypoint);
        const Pose<double> X_WT = data.X_WB[kp.body] * limb.X_BT;
        s.ik_init_pos_err_sum_m += (X_WT.p - targets.position(t, limb.keypoint)).norm();
        s.ik_init_rot_err_sum_rad += AngleBetween(X_WT.R, targets.rotation(t, limb.keypoint));
      }
      for (size_t c = 0; c < limbs.size(); ++c) {
        bool outside = false;
        for (size_t i = 0; i < limbs[c].q_index.size(); ++i) {
          const int j = limbs[c].q_index[i];
          q[j] = solutions[c](t, static_cast<int>(i));
          outside = outside || q[j] < lower[j] - 1e-9 || q[j] > upper[j] + 1e-9;
        }
        if (outside) ++s.out_of_limits;
      }
      retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);
      for (const Limb& limb : limbs) {
        const Keypoint& kp = map.keypoint(limb.keypoint);
        const Pose<double> X_WT = data.X_WB[kp.body] * limb.X_BT;
        const double e_p = (X_WT.p - targets.position(t, limb.keypoint)).norm();
        const double e_r = AngleBetween(X_WT.R, targets.rotation(t, limb.keypoint));
        s.pos_err_sum_m += e_p;
        s.pos_err_max_m = std::max(s.pos_err_max_m, e_p);
        s.rot_err_sum_rad += e_r;
        s.rot_err_max_rad = std::max(s.rot_err_max_rad, e_r);
      }
    }
    return s;
  }
};

KdlLimbPeer::KdlLimbPeer(const retarget::RobotDescription& robot, const retarget::KeypointMap& map)
    : impl_(std::make_unique<Impl>(robot, map)) {}

KdlLimbPeer::~KdlLimbPeer() = default;

std::vector<KdlLimbInfo> KdlLimbPeer::limbs() const {
  std::vector<KdlLimbInfo> out;
  for (const Impl::Limb& l : impl_->limbs) out.push_back(l.info);
  return out;
}

KdlPeerStats KdlLimbPeer::Solve(const retarget::RetargetTargets& targets,
                                const retarget::RobotTrajectory& base) {
  return impl_->Solve(targets, base);
}

}  // namespace ikeer::bench
