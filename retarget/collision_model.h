// Self-collision geometry of a robot: capsules (a segment swept by a sphere) fixed to its links,
// and the capsule pairs that are checked against each other, read from the robot's
// `collision` file (robot.yaml key; the G1's is configs/robots/unitree_g1_29dof/collision.yaml).
// ik_init and the refinement keep the links apart with it; the robot_attributes filter measures
// how deep they still penetrate each other.
//
//   const CollisionModel collision = CollisionModel::Load(robot.collision_path, robot.model);
//   RobotData<double> data(robot.model);
//   ForwardKinematics(robot.model, p_WR, R_WR, q, &data);
//   const SelfContact c = collision.Deepest(data);   // c.depth_m > 0: links interpenetrate
//   collision.capsule(c.capsule_a).link;              // which links
//
// File format (strict: unknown keys, unknown links and malformed values are Errors naming the
// file and the key):
//   capsules:                       # link -> one or more capsules, in that link's frame L
//     <urdf link>:
//       - {a: [x, y, z], b: [x, y, z], radius: r}    # segment endpoints p_LA, p_LB (m), r > 0
//   ignore_pairs:                   # link pairs never checked (adjacent links, pairs that
//     - [<link>, <link>]            # overlap in the zero pose by construction)
// A sphere is a capsule with a == b. Capsules on links that ride on the same rigid body of the
// RobotModel (links joined by fixed joints, e.g. torso_link and head_link) cannot move against
// each other and are never paired; every other pair of capsules on different links is checked
// unless its links are listed in ignore_pairs.
//
// Thread safety: a loaded CollisionModel is immutable; share it by const reference.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"

namespace ikeer::retarget {

// Closest points of the segments [p0, p1] and [q0, q1]: c_p = p0 + s (p1 − p0),
// c_q = q0 + t (q1 − q0), s, t in [0, 1]. Degenerate segments (points) are allowed; for parallel
// segments one of the closest pairs is returned (the distance is unique).
struct SegmentClosestPoints {
  double s = 0.0;
  double t = 0.0;
  Eigen::Vector3d c_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d c_q = Eigen::Vector3d::Zero();
  double distance = 0.0;  // ‖c_p − c_q‖
};
SegmentClosestPoints ClosestPointsOnSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

// Signed distance between two capsules (segment + radius), all in one frame: the gap between
// their surfaces when positive, minus the penetration depth (how far they overlap along the
// line of the segments' closest points) when negative.
double CapsuleSignedDistance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, double radius_a,
                             const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, double radius_b);

// What a gradient of that distance needs: the closest points c_a, c_b of the two segments, the
// signed distance d and the unit normal n from b to a. d is a minimum over the segment
// parameters, so (envelope theorem) a motion of the two bodies changes it by
//   δd = nᵀ (δc_a − δc_b),   c_a, c_b held fixed to their bodies,
// which is how the IK's and the refinement's collision terms get their Jacobians. When the
// segments cross (d = −r_a − r_b) any direction separates them as well as another: n is then
// normal to both (or to the first when they are parallel), so the gradient still pushes apart.
struct CapsulePairGeometry {
  Eigen::Vector3d c_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d c_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  double d = 0.0;  // m; < 0: they interpenetrate
};
CapsulePairGeometry CapsulePair(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                double radius_a, const Eigen::Vector3d& b0,
                                const Eigen::Vector3d& b1, double radius_b);

// One capsule, resolved on the robot model: endpoints in the frame of the body carrying it.
struct CollisionCapsule {
  std::string link;  // URDF link it was declared on
  int frame = -1;    // model frame of `link`
  int body = -1;     // model body carrying `link`
  Eigen::Vector3d p_BA = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BB = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// The deepest interpenetration of one pose (or the smallest gap when nothing overlaps).
struct SelfContact {
  double depth_m = 0.0;  // −(smallest signed distance): > 0 overlap, < 0 the closest gap
  int capsule_a = -1;    // capsule indices of that pair (a < b); −1 when no pair is checked
  int capsule_b = -1;
};

class CollisionModel {
 public:
  // Reads `path` and resolves its links on `model`. Throws Error naming the file and the key.
  static CollisionModel Load(const std::filesystem::path& path, const RobotModel& model);

  const std::filesystem::path& path() const { return path_; }
  int num_capsules() const { return static_cast<int>(capsules_.size()); }
  const std::vector<CollisionCapsule>& capsules() const { return capsules_; }
  const CollisionCapsule& capsule(int i) const { return capsules_.at(static_cast<size_t>(i)); }
  // The capsule pairs (a < b) that are checked, sorted.
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  // The link pairs of ignore_pairs, as written (each sorted by name).
  const std::vector<std::pair<std::string, std::string>>& ignored_links() const { return ignored_; }

  // Signed distance of each checked pair (pairs() order) at the pose of a finished FK pass.
  std::vector<double> PairDistances(const RobotData<double>& data) const;
  // The pair with the smallest signed distance at that pose.
  SelfContact Deepest(const RobotData<double>& data) const;

 private:
  std::filesystem::path path_;
  std::vector<CollisionCapsule> capsules_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<std::pair<std::string, std::string>> ignored_;
};

}  // namespace ikeer::retarget
