// Forward kinematics, centre of mass and Jacobians of RobotModel, against independent oracles:
// orocos-KDL (a KDL::Tree built here from urdfdom's parse of the same URDF), hand-computed
// values on a toy robot, autodiff (ceres::Jet) and central finite differences.
//
// Why one file of ~510 lines: the oracles (the KDL tree, the Jet FK, the toy robot) are built
// here once and shared by the cases.
#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"

// ---- Heap allocation counter: FK must not allocate. Replaces the global operator new for
// this test executable only.
namespace {
std::atomic<long> g_heap_allocations{0};

void* CountedAlloc(std::size_t size, std::size_t alignment) {
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = nullptr;
  if (alignment <= alignof(std::max_align_t)) {
    p = std::malloc(size);
  } else if (posix_memalign(&p, alignment, size) != 0) {
    p = nullptr;
  }
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return CountedAlloc(size, alignof(std::max_align_t)); }
void* operator new[](std::size_t size) { return CountedAlloc(size, alignof(std::max_align_t)); }
void* operator new(std::size_t size, std::align_val_t a) {
  return CountedAlloc(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return CountedAlloc(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them). The standard's default
// nothrow forms call the replaced throwing ones, but AddressSanitizer intercepts every form:
// without these, its nothrow operator new met our free() in operator delete
// ("alloc-dealloc-mismatch", tools/test --sanitize).
namespace {
void* CountedAllocOrNull(std::size_t size, std::size_t alignment) noexcept {
  try {
    return CountedAlloc(size, alignment);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
}  // namespace
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return CountedAllocOrNull(size, alignof(std::max_align_t));
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return CountedAllocOrNull(size, alignof(std::max_align_t));
}
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedAllocOrNull(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedAllocOrNull(size, static_cast<std::size_t>(a));
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace ikeer::retarget {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;

constexpr int kNq = 29;
constexpr int kCols = kRootColumns + kNq;
using Jet = ceres::Jet<double, kCols>;

std::filesystem::path G1Yaml() {
  return SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml";
}

const RobotDescription& G1() {
  static const RobotDescription* const g1 = new RobotDescription(LoadRobotDescription(G1Yaml()));
  return *g1;
}

// A configuration drawn uniformly within the joint limits, and a random root pose.
struct Sample {
  Eigen::Vector3d p_WR;
  Eigen::Matrix3d R_WR;
  Eigen::VectorXd q;
};

Sample RandomSample(const RobotModel& model, std::mt19937_64* rng) {
  Sample s;
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  s.p_WR = Eigen::Vector3d(pos(*rng), pos(*rng), pos(*rng));
  Eigen::Quaterniond quat(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  s.R_WR = quat.normalized().toRotationMatrix();
  s.q.resize(model.num_q());
  for (int i = 0; i < model.num_q(); ++i) {
    std::uniform_real_distribution<double> u(model.joint(i).lower, model.joint(i).upper);
    s.q(i) = u(*rng);
  }
  return s;
}

// ---- KDL oracle, built from urdfdom's model the way kdl_parser does it ----
KDL::Frame ToKdl(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  return KDL::Frame(KDL::Rotation::Quaternion(r.x, r.y, r.z, r.w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

void AddKdlChildren(const urdf::Link& link, KDL::Tree* tree) {
  for (const urdf::JointSharedPtr& joint : link.child_joints) {
    const KDL::Frame F_parent_joint = ToKdl(joint->parent_to_joint_origin_transform);
    KDL::Joint kdl_joint(joint->name, KDL::Joint::None);
    if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS) {
      const KDL::Vector axis(joint->axis.x, joint->axis.y, joint->axis.z);
      kdl_joint =
          KDL::Joint(joint->name, F_parent_joint.p, F_parent_joint.M * axis, KDL::Joint::RotAxis);
    } else {
      ASSERT_EQ(joint->type, urdf::Joint::FIXED) << joint->name;
    }
    ASSERT_TRUE(tree->addSegment(KDL::Segment(joint->child_link_name, kdl_joint, F_parent_joint),
                                 link.name));
    for (const urdf::LinkSharedPtr& child : link.child_links) {
      if (child->name == joint->child_link_name) AddKdlChildren(*child, tree);
    }
  }
}

// Pose of one link by KDL: a chain from the root and its recursive FK solver.
struct KdlLinkFk {
  std::string link;
  KDL::Chain chain;
  std::vector<int> q_index;  // per chain joint, its entry in q
};

KDL::Frame KdlFk(KdlLinkFk& fk, const Eigen::VectorXd& q) {
  KDL::JntArray joints(fk.chain.getNrOfJoints());
  for (size_t i = 0; i < fk.q_index.size(); ++i) joints(i) = q(fk.q_index[i]);
  KDL::ChainFkSolverPos_recursive solver(fk.chain);
  KDL::Frame out;
  EXPECT_GE(solver.JntToCart(joints, out), 0);
  return out;
}

Eigen::Matrix3d ToEigen(const KDL::Rotation& M) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = M(i, j);
  }
  return R;
}

// (1) Every link of the G1 and every named point agree with KDL on 1,000 random configurations
// and root poses, to 1e-9 m / 1e-9 rad; the whole-body CoM agrees with the CoM computed from
// KDL's link poses and urdfdom's link inertials (no folding of fixed links involved).
TEST(RobotKinematicsTest, MatchesKdlOnG1) {
  const RobotDescription& g1 = G1();
  const RobotModel& model = g1.model;
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(ReadTextFile(g1.urdf_path));
  ASSERT_NE(urdf, nullptr);
  KDL::Tree tree(urdf->getRoot()->name);
  AddKdlChildren(*urdf->getRoot(), &tree);
  ASSERT_EQ(static_cast<int>(tree.getNrOfJoints()), kNq);

  std::vector<KdlLinkFk> fks;
  for (const auto& [name, link] : urdf->links_) {
    KdlLinkFk fk;
    fk.link = name;
    ASSERT_TRUE(tree.getChain(urdf->getRoot()->name, name, fk.chain)) << name;
    for (unsigned s = 0; s < fk.chain.getNrOfSegments(); ++s) {
      const KDL::Joint& j = fk.chain.getSegment(s).getJoint();
      if (j.getType() != KDL::Joint::None) fk.q_index.push_back(model.JointIndex(j.getName()));
    }
    fks.push_back(fk);
  }
  ASSERT_EQ(static_cast<int>(fks.size()), model.num_frames());

  std::mt19937_64 rng(20240611);
  RobotData<double> data(model);
  double worst_p = 0.0, worst_R = 0.0, worst_com = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Sample s = RandomSample(model, &rng);
    ForwardKinematics(model, s.p_WR, s.R_WR, s.q, &data);
    const Pose<double> X_WR(s.R_WR, s.p_WR);
    std::map<std::string, Pose<double>> kdl_world;
    double mass = 0.0;
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (KdlLinkFk& fk : fks) {
      const KDL::Frame F = KdlFk(fk, s.q);
      const Pose<double> X_WL =
          X_WR * Pose<double>(ToEigen(F.M), Eigen::Vector3d(F.p.x(), F.p.y(), F.p.z()));
      kdl_world[fk.link] = X_WL;
      const Pose<double> X_WF = FramePose(model, data, model.FrameIndex(fk.link));
      worst_p = std::max(worst_p, (X_WF.p - X_WL.p).norm());
      worst_R = std::max(worst_R, (X_WF.R - X_WL.R).cwiseAbs().maxCoeff());
      const urdf::InertialSharedPtr& in = urdf->getLink(fk.link)->inertial;
      if (in != nullptr) {
        mass += in->mass;
        const Eigen::Vector3d p_LC(in->origin.position.x, in->origin.position.y,
                                   in->origin.position.z);
        moment += in->mass * (X_WL * p_LC);
      }
    }
    for (const NamedPoint& np : g1.points) {
      const Eigen::Vector3d p_WP = kdl_world.at(np.link) * np.p_LP;
      worst_p = std::max(worst_p, (data.p_WP[model.PointIndex(np.name)] - p_WP).norm());
    }
    worst_com = std::max(worst_com, (CenterOfMass(model, data) - moment / mass).norm());
    if (trial == 0) {
      EXPECT_NEAR(model.total_mass(), mass, 1e-12);
    }
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  EXPECT_LT(worst_com, 1e-9);
}

// The Jet FK on a (p_WR, q) seeded with unit derivatives.
struct JetFk {
  explicit JetFk(const RobotModel& model) : data(model) {}
  void Run(const RobotModel& model, const Sample& s) {
    Eigen::Matrix<Jet, 3, 1> p;
    Eigen::Matrix<Jet, Eigen::Dynamic, 1> q(model.num_q());
    for (int i = 0; i < 3; ++i) p(i) = Jet(s.p_WR(i), i);
    for (int i = 0; i < model.num_q(); ++i) q(i) = Jet(s.q(i), kRootColumns + i);
    const Eigen::Matrix<Jet, 3, 3> R = s.R_WR.cast<Jet>();
    ForwardKinematics(model, p, R, q, &data);
  }
  RobotData<Jet> data;
};

Eigen::Matrix<double, 3, kCols> JetJacobian(const Eigen::Matrix<Jet, 3, 1>& p) {
  Eigen::Matrix<double, 3, kCols> J;
  for (int i = 0; i < 3; ++i) J.row(i) = p(i).v.transpose();
  return J;
}

// Angular Jacobian from the Jet rotation: column k is vee(dR/dx_k R^T).
Eigen::Matrix<double, 3, kCols> JetAngularJacobian(const Eigen::Matrix<Jet, 3, 3>& R) {
  Eigen::Matrix3d R0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R0(i, j) = R(i, j).a;
  }
  Eigen::Matrix<double, 3, kCols> J;
  for (int k = 0; k < kCols; ++k) {
    Eigen::Matrix3d dR;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) dR(i, j) = R(i, j).v(k);
    }
    const Eigen::Matrix3d W = dR * R0.transpose();
    J.col(k) = Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
  }
  return J;
}

// (3a) Jet derivatives of every named point and frame origin agree with central differences
// of the double FK.
TEST(RobotKinematicsTest, JetJacobianMatchesFiniteDifferences) {
  const RobotModel& model = G1().model;
  std::mt19937_64 rng(7);
  JetFk jet(model);
  RobotData<double> plus(model), minus(model);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Sample s = RandomSample(model, &rng);
    jet.Run(model, s);
    for (int k = 0; k < kCols; ++k) {
      Sample sp = s, sm = s;
      if (k < kRootColumns) {
        sp.p_WR(k) += h;
        sm.p_WR(k) -= h;
      } else {
        sp.q(k - kRootColumns) += h;
        sm.q(k - kRootColumns) -= h;
      }
      ForwardKinematics(model, sp.p_WR, sp.R_WR, sp.q, &plus);
      ForwardKinematics(model, sm.p_WR, sm.R_WR, sm.q, &minus);
      for (int p = 0; p < model.num_points(); ++p) {
        const Eigen::Vector3d fd = (plus.p_WP[p] - minus.p_WP[p]) / (2 * h);
        worst = std::max(worst, (fd - JetJacobian(jet.data.p_WP[p]).col(k)).norm());
      }
      for (int f = 0; f < model.num_frames(); ++f) {
        const Eigen::Vector3d fd =
            (FramePose(model, plus, f).p - FramePose(model, minus, f).p) / (2 * h);
        const Eigen::Matrix<Jet, 3, 1> p_WF = FramePose(model, jet.data, f).p;
        worst = std::max(worst, (fd - JetJacobian(p_WF).col(k)).norm());
      }
    }
  }
  EXPECT_LT(worst, 1e-7);
}

// (3b) The analytic Jacobians agree with the Jet ones: named points, frame origins, frame
// orientations and the centre of mass.
TEST(RobotKinematicsTest, AnalyticJacobiansMatchJet) {
  const RobotModel& model = G1().model;
  std::mt19937_64 rng(11);
  JetFk jet(model);
  RobotData<double> data(model);
  Eigen::Matrix<double, 3, kCols> J;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Sample s = RandomSample(model, &rng);
    jet.Run(model, s);
    ForwardKinematics(model, s.p_WR, s.R_WR, s.q, &data);
    for (int p = 0; p < model.num_points(); ++p) {
      PointJacobian(model, data, p, J);
      worst = std::max(worst, (J - JetJacobian(jet.data.p_WP[p])).cwiseAbs().maxCoeff());
    }
    for (int f = 0; f < model.num_frames(); ++f) {
      const Pose<Jet> X_WF = FramePose(model, jet.data, f);
      FramePositionJacobian(model, data, f, J);
      worst = std::max(worst, (J - JetJacobian(X_WF.p)).cwiseAbs().maxCoeff());
      FrameAngularJacobian(model, data, f, J);
      worst = std::max(worst, (J - JetAngularJacobian(X_WF.R)).cwiseAbs().maxCoeff());
    }
    CenterOfMassJacobian(model, data, J);
    worst = std::max(worst, (J - JetJacobian(CenterOfMass(model, jet.data))).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
}

// The toy robot: a root with a point mass, a revolute joint about x, and a link with a fixed
// child. Hand-computed: body 1 = link1 + tip, mass 2, CoM (0, 0, 0.2) in link1;
// inertia about it diag(0.01 + 0.002 + 0.02, 0.02 + 0.001 + 0.02, 0.03 + 0.003) (the tip's
// inertial frame is turned 90 deg about z, swapping its xx and yy; each link sits 0.1 m from
// the common CoM along z, adding m d^2 = 0.01 to xx and yy).
constexpr char kToyUrdf[] = R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" velocity="5" effort="10"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.1"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="j2" type="fixed">
    <parent link="link1"/><child link="tip"/><origin xyz="0 0 0.3"/>
  </joint>
  <link name="tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial>
  </link>
</robot>
)";

TEST(RobotKinematicsTest, CenterOfMassOfToyRobotByHand) {
  const RobotModel model = RobotModel::FromUrdfString(kToyUrdf, "toy.urdf");
  ASSERT_EQ(model.num_q(), 1);
  ASSERT_EQ(model.num_bodies(), 2);
  EXPECT_DOUBLE_EQ(model.total_mass(), 4.0);
  const RobotModel::Body& b1 = model.body(1);
  EXPECT_DOUBLE_EQ(b1.mass, 2.0);
  EXPECT_LT((b1.p_BBcm - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-15);
  const Eigen::Matrix3d I_expected = Eigen::Vector3d(0.032, 0.041, 0.033).asDiagonal();
  EXPECT_LT((b1.I_BBcm_B - I_expected).cwiseAbs().maxCoeff(), 1e-15);

  // q = pi/2 about x takes link1's CoM (0, 0, 0.2) to (0, -0.2, 0): body 1's CoM in the root
  // frame is (0.5, -0.2, 0); with the root's (0.1, 0, 0), CoM = (0.3, -0.1, 0) in R. The root
  // at (1, 2, 3), turned 90 deg about z, maps it to (1 + 0.1, 2 + 0.3, 3).
  RobotData<double> data(model);
  const Eigen::Matrix3d R_WR = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  Eigen::VectorXd q(1);
  q << M_PI / 2;
  ForwardKinematics(model, Eigen::Vector3d(1, 2, 3), R_WR, q, &data);
  EXPECT_LT((CenterOfMass(model, data) - Eigen::Vector3d(1.1, 2.3, 3.0)).norm(), 1e-14);
  // The tip frame: root -> (0.5, 0, 0) -> rotate about x by pi/2 -> (0, 0, 0.3) -> (0, -0.3, 0).
  const Pose<double> X_WTip = FramePose(model, data, model.FrameIndex("tip"));
  EXPECT_LT((X_WTip.p - Eigen::Vector3d(1 + 0.3, 2 + 0.5, 3)).norm(), 1e-14);
}

TEST(RobotKinematicsTest, LoudArgumentChecks) {
  const RobotModel& model = G1().model;
  RobotData<double> data(model);
  const Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Eigen::VectorXd q28 = Eigen::VectorXd::Zero(28);
  try {
    ForwardKinematics(model, p, R, q28, &data);
    FAIL() << "no Error for a q of 28 entries";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("q has 28 entries"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("29"), std::string::npos) << e.what();
  }
  const RobotModel toy = RobotModel::FromUrdfString(kToyUrdf, "toy.urdf");
  RobotData<double> toy_data(toy);
  EXPECT_THROW(ForwardKinematics(model, p, R, Eigen::VectorXd::Zero(29).eval(), &toy_data), Error);
  try {
    model.FrameIndex("left_pinky_link");
    FAIL() << "no Error for an unknown frame";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'left_pinky_link'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("g1_29dof.urdf"), std::string::npos) << e.what();
  }
  EXPECT_THROW(model.PointIndex("nose"), Error);
  EXPECT_THROW(model.JointIndex("left_toe_joint"), Error);
  EXPECT_THROW(FramePose(model, data, model.num_frames()), Error);
  Eigen::MatrixXd J_wrong(3, 29);
  EXPECT_THROW(PointJacobian(model, data, 0, J_wrong), Error);
}

// FK, the named points and the Jacobians run without touching the heap once RobotData exists,
// (asserted); their speed is printed for the record, not asserted.
TEST(RobotKinematicsTest, NoHeapAllocationAndThroughput) {
  const RobotModel& model = G1().model;
  std::mt19937_64 rng(3);
  std::vector<Sample> samples;
  for (int i = 0; i < 256; ++i) samples.push_back(RandomSample(model, &rng));
  RobotData<double> data(model);
  JetFk jet(model);
  Eigen::Matrix<double, 3, kCols> J;
  const int toe = model.PointIndex("left_toe");
  const int hand = model.FrameIndex("right_rubber_hand");

  const long before = g_heap_allocations.load();
  for (const Sample& s : samples) {
    ForwardKinematics(model, s.p_WR, s.R_WR, s.q, &data);
    PointJacobian(model, data, toe, J);
    FrameAngularJacobian(model, data, hand, J);
    CenterOfMassJacobian(model, data, J);
  }
  EXPECT_EQ(g_heap_allocations.load() - before, 0) << "double FK / Jacobians allocated";
  // The Jet FK with preallocated inputs (the caller's Maps in a Ceres functor) also must not.
  Eigen::Matrix<Jet, 3, 1> p_jet = samples[0].p_WR.cast<Jet>();
  Eigen::Matrix<Jet, 3, 3> R_jet = samples[0].R_WR.cast<Jet>();
  Eigen::Matrix<Jet, Eigen::Dynamic, 1> q_jet = samples[0].q.cast<Jet>();
  const long before_jet = g_heap_allocations.load();
  ForwardKinematics(model, p_jet, R_jet, q_jet, &jet.data);
  EXPECT_EQ(g_heap_allocations.load() - before_jet, 0) << "Jet FK allocated";

  const int reps = 40000;
  double sink = 0.0;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) {
    const Sample& s = samples[i % samples.size()];
    ForwardKinematics(model, s.p_WR, s.R_WR, s.q, &data);
    sink += data.p_WP[toe](2);
  }
  auto t1 = std::chrono::steady_clock::now();
  const double fk_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) {
    PointJacobian(model, data, i % model.num_points(), J);
    sink += J(0, 5);
  }
  t1 = std::chrono::steady_clock::now();
  const double jac_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
  const int jet_reps = 2000;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < jet_reps; ++i) {
    q_jet(i % kNq).a += 1e-9;
    ForwardKinematics(model, p_jet, R_jet, q_jet, &jet.data);
    sink += jet.data.p_WP[toe](2).a;
  }
  t1 = std::chrono::steady_clock::now();
  const double jet_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / jet_reps;
  std::printf("[ perf ] FK double %.3f us, point Jacobian %.3f us, FK Jet<%d> %.2f us (sink %g)\n",
              fk_us, jac_us, kCols, jet_us, sink);
  RecordProperty("fk_double_us", std::to_string(fk_us));
  RecordProperty("point_jacobian_us", std::to_string(jac_us));
  RecordProperty("fk_jet_us", std::to_string(jet_us));
  // Speed is reported, not asserted: timing belongs in `ikeer bench`, not in a unit test.
}

}  // namespace
}  // namespace ikeer::retarget
