// The exports for tracking-policy trainers (curation/exports/), unit by unit: GMR's pickle
// writer, csv_to_npz's frame count, the simulator's body / joint order and the tracking
// motion's velocities. The oracles are outside the code under test: CPython's own pickler and
// `pickle.load`, the MJCF of ../shared for the order of bodies and joints, central differences
// of FK. A whole run's exports read back by Python: exports_run_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "curation/exports/model_order.h"
#include "curation/exports/python_pickle.h"
#include "curation/exports/tracking_motion.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using curation::PickleWriter;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// ---- the pickle writer -------------------------------------------------------------------

// Byte for byte what CPython writes (protocol 3, memo removed by pickletools.optimize) for the
// same dict, and what pickle.load gives back.
TEST(PickleWriter, WritesWhatCPythonWrites) {
  ScratchDir dir("pickle");
  const std::vector<double> a64 = {0.0, -1.5, 3.25, 1e-300, 123456.789, -0.0};
  const std::vector<float> a32(100, 0.5f);  // 400 bytes: BINBYTES rather than SHORT_BINBYTES
  PickleWriter w;
  w.BeginDict();
  w.Str("fps");
  w.Int(30);
  w.Str("big");
  w.Int(70000);
  w.Str("neg");
  w.Int(-5);
  w.Str("rate");
  w.Float(2.5);
  w.Str("names");
  w.StrList({"pelvis", "left_hip_pitch_link", "Ünï"});
  w.Str("none");
  w.None();
  w.Str("flag");
  w.Bool(true);
  w.Str("a64");
  w.Float64Array({2, 3}, a64);
  w.EndDict();
  WriteBytes(dir / "a.pkl", w.Finish());
  PickleWriter w32;
  w32.BeginDict();
  w32.Str("a32");
  w32.Float32Array({4, 5, 5}, a32);
  w32.EndDict();
  WriteBytes(dir / "b.pkl", w32.Finish());

  const std::string script = R"PY(
import io, pickle, pickletools, sys
import numpy as np
d = sys.argv[1]
a = open(d + "/a.pkl", "rb").read()
b = open(d + "/b.pkl", "rb").read()
ga, gb = pickle.loads(a), pickle.loads(b)
want_a = {"fps": 30, "big": 70000, "neg": -5, "rate": 2.5,
          "names": ["pelvis", "left_hip_pitch_link", "Ünï"], "none": None, "flag": True,
          "a64": np.array([[0.0, -1.5, 3.25], [1e-300, 123456.789, -0.0]])}
want_b = {"a32": np.full((4, 5, 5), 0.5, dtype=np.float32)}
assert list(ga) == list(want_a), list(ga)
for k, v in want_a.items():
    if isinstance(v, np.ndarray):
        assert type(ga[k]) is np.ndarray and ga[k].dtype == v.dtype and ga[k].shape == v.shape
        assert np.array_equal(ga[k], v) and ga[k].flags.writeable and ga[k].flags.c_contiguous
        assert np.signbit(ga[k][1, 2])
    else:
        assert type(ga[k]) is type(v) and ga[k] == v, (k, ga[k])
assert gb["a32"].dtype == np.float32 and np.array_equal(gb["a32"], want_b["a32"])
# The same bytes CPython's pickler writes (its memo entries removed).
for name, got, want in (("a", a, want_a), ("b", b, want_b)):
    ref = pickletools.optimize(pickle.dumps(want, protocol=3))
    assert got == ref, (name, got.hex(), ref.hex())
    pickletools.dis(got, out=io.StringIO())   # well-formed: stack and marks balance
print("PICKLE OK")
)PY";
  CommandResult py = RunPython(script, dir.path().string());
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_THAT(py.output, ::testing::HasSubstr("PICKLE OK"));
}

TEST(PickleWriter, RejectsMisuse) {
  PickleWriter a;
  EXPECT_THROW(a.EndDict(), Error);
  PickleWriter b;
  b.BeginDict();
  b.Str("key without value");
  EXPECT_THROW(b.EndDict(), Error);
  PickleWriter c;
  c.BeginList();
  EXPECT_THROW(c.Finish(), Error);
  PickleWriter d;
  EXPECT_THROW(d.Float64Array({2, 2}, {1.0, 2.0, 3.0}), Error);
}

// ---- csv_to_npz's frame count ---------------------------------------------------------------

TEST(TrackingMotion, FrameCountIsCsvToNpzRule) {
  std::ostringstream want;
  const std::vector<std::pair<double, double>> rates = {{30, 50}, {30, 30}, {120, 50},
                                                        {25, 50}, {60, 50}, {30, 60}};
  for (const auto& [in, out] : rates) {
    for (int T = 2; T <= 400; ++T) want << curation::TrackingFrameCount(T, in, out) << " ";
    want << "\n";
  }
  // The same numbers from numpy: len(np.arange(0, duration, 1 / fps_out)) with csv_to_npz's
  // duration = (frames - 1) * (1 / fps_in).
  const std::string script = R"PY(
import numpy as np
for fin, fout in ((30, 50), (30, 30), (120, 50), (25, 50), (60, 50), (30, 60)):
    print(" ".join(str(len(np.arange(0, (T - 1) * (1.0 / fin), 1.0 / fout))) for T in range(2, 401)) + " ")
)PY";
  CommandResult py = RunPython(script);
  ASSERT_EQ(py.exit_code, 0) << py.output;
  EXPECT_EQ(py.output, want.str());
  EXPECT_EQ(curation::TrackingFrameCount(300, 30, 50), 499);  // 9.9667 s at 50 fps
  EXPECT_EQ(curation::TrackingFrameCount(1, 30, 50), 1);
}

// ---- the body / joint order --------------------------------------------------------------

// A robot whose URDF document order differs from both the alphabetical order (urdfdom's) and the
// configured q order: the export must follow the document.
TEST(ModelOrder, FollowsUrdfDocumentOrderNotJointConfig) {
  ScratchDir dir("order");
  const std::string urdf = R"(<robot name="toy">
  <link name="base"/><link name="z_arm"/><link name="z_hand"/><link name="a_leg"/>
  <link name="fixed_plate"/><link name="m_toe"/>
  <joint name="z_shoulder" type="revolute"><parent link="base"/><child link="z_arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="z_wrist" type="revolute"><parent link="z_arm"/><child link="z_hand"/>
    <origin xyz="0 0 -0.3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="a_hip" type="continuous"><parent link="base"/><child link="a_leg"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/></joint>
  <joint name="plate" type="fixed"><parent link="a_leg"/><child link="fixed_plate"/></joint>
  <joint name="m_ankle" type="revolute"><parent link="fixed_plate"/><child link="m_toe"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  WriteTextFile(dir / "toy.urdf", urdf);
  retarget::RobotDescription robot;
  robot.urdf_path = dir / "toy.urdf";
  retarget::RobotModelOptions options;
  options.joint_order = {"m_ankle", "a_hip", "z_wrist", "z_shoulder"};
  robot.model = retarget::RobotModel::FromUrdfFile(robot.urdf_path.string(), options);
  const curation::ModelOrder order = curation::SimulatorModelOrder(robot);
  EXPECT_EQ(order.body_names,
            (std::vector<std::string>{"base", "z_arm", "z_hand", "a_leg", "m_toe"}));
  EXPECT_EQ(order.joint_names,
            (std::vector<std::string>{"z_shoulder", "z_wrist", "a_hip", "m_ankle"}));
  EXPECT_EQ(order.joints, (std::vector<int>{3, 2, 1, 0}));  // q indices of those joints
}

// The G1's bodies and joints in the order of Unitree's MJCF (what mjlab's G1 loads), and for the
// G1 that joint order is the SDK order of robot.yaml.
TEST(ModelOrder, G1MatchesTheMjcf) {
  const curation::ModelOrder order = curation::SimulatorModelOrder(G1());
  EXPECT_EQ(order.joint_names, G1().joint_names);
  ASSERT_EQ(order.body_names.size(), 30u);
  EXPECT_EQ(order.body_names.front(), "pelvis");
  if (SharedDir().empty()) GTEST_SKIP() << "../shared not present: MJCF comparison skipped";
  const fs::path mjcf = SharedDir() / "robots/unitree_g1/g1_29dof.xml";
  ASSERT_TRUE(fs::exists(mjcf)) << mjcf;
  const std::string script = R"PY(
import sys, xml.etree.ElementTree as ET
world = ET.parse(sys.argv[1]).getroot().find("worldbody")
print("B " + " ".join(b.get("name") for b in world.iter("body")))
print("J " + " ".join(j.get("name") for j in world.iter("joint") if j.get("type") != "free"))
)PY";
  CommandResult py = RunPython(script, mjcf.string());
  ASSERT_EQ(py.exit_code, 0) << py.output;
  std::string bodies = "B", joints = "J";
  for (const std::string& b : order.body_names) bodies += " " + b;
  for (const std::string& j : order.joint_names) joints += " " + j;
  EXPECT_EQ(py.output, bodies + "\n" + joints + "\n");
}

// ---- the tracking motion on an analytic trajectory --------------------------------------

// Root moving at constant velocity and yaw rate, joints as sines: the root's velocities are
// known exactly, and every body's J·q̇ velocity must match central differences of its FK
// positions (which a missing root twist or a wrong joint column would break by m/s).
TEST(TrackingMotion, VelocitiesMatchTheMotion) {
  const retarget::RobotDescription& g1 = G1();
  const int T = 91;  // 3 s at 30 fps
  retarget::RobotTrajectory r;
  r.fps = 30.0;
  r.p_WR.resize(T, 3);
  r.q.resize(T, g1.model.num_q());
  const Eigen::Vector3d v(0.4, -0.2, 0.05);
  const double yaw_rate = 1.3;
  for (int t = 0; t < T; ++t) {
    const double s = t / r.fps;
    r.p_WR.row(t) = (Eigen::Vector3d(0, 0, 0.8) + v * s).transpose();
    r.R_WR.emplace_back(Eigen::AngleAxisd(yaw_rate * s, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
    for (int j = 0; j < r.q.cols(); ++j) r.q(t, j) = 0.5 * std::sin(2.0 * s + 0.4 * j);
  }
  const curation::ModelOrder order = curation::SimulatorModelOrder(g1);
  const curation::TrackingMotion m = curation::ComputeTrackingMotion(r, 0, T, g1, order, 50.0);
  ASSERT_EQ(m.frames, curation::TrackingFrameCount(T, 30.0, 50.0));
  ASSERT_EQ(m.frames, 150);
  const int B = static_cast<int>(order.bodies.size());
  const double dt = 1.0 / 50.0;
  auto at = [&](const std::vector<float>& a, int i, int b, int c, int width = 3) {
    return static_cast<double>(a[(static_cast<size_t>(i) * B + b) * width + c]);
  };
  double worst_v = 0, worst_w = 0, fastest = 0;
  for (int i = 0; i < m.frames; ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(at(m.body_lin_vel_w, i, 0, c), v(c), 1e-5);
      EXPECT_NEAR(at(m.body_ang_vel_w, i, 0, c), c == 2 ? yaw_rate : 0.0, 1e-5) << i;
    }
    if (i == 0 || i + 1 == m.frames) continue;
    for (int b = 0; b < B; ++b) {
      for (int c = 0; c < 3; ++c) {
        const double fd =
            (at(m.body_pos_w, i + 1, b, c) - at(m.body_pos_w, i - 1, b, c)) / (2 * dt);
        worst_v = std::max(worst_v, std::abs(fd - at(m.body_lin_vel_w, i, b, c)));
        fastest = std::max(fastest, std::abs(fd));
      }
      // Angular velocity from neighbouring orientations: log(R(i+1) R(i-1)ᵀ) / 2dt.
      auto quat = [&](int k) {
        return Eigen::Quaterniond(at(m.body_quat_w, k, b, 0, 4), at(m.body_quat_w, k, b, 1, 4),
                                  at(m.body_quat_w, k, b, 2, 4), at(m.body_quat_w, k, b, 3, 4));
      };
      const Eigen::AngleAxisd d(quat(i + 1).normalized() * quat(i - 1).normalized().conjugate());
      const Eigen::Vector3d w_fd = d.axis() * d.angle() / (2 * dt);
      for (int c = 0; c < 3; ++c) {
        worst_w = std::max(worst_w, std::abs(w_fd(c) - at(m.body_ang_vel_w, i, b, c)));
      }
    }
  }
  EXPECT_GT(fastest, 1.0);   // the hands sweep at over 1 m/s: the check has teeth
  EXPECT_LT(worst_v, 5e-3);  // m/s: second-order difference error at 50 fps
  EXPECT_LT(worst_w, 5e-3);  // rad/s
  std::cout << "worst |J qdot - finite difference|: " << worst_v << " m/s, " << worst_w
            << " rad/s; fastest body " << fastest << " m/s\n";
}

}  // namespace
}  // namespace ikeer::testing
