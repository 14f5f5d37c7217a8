// Tests of io/bvh (parser) and io/bvh_fk (FK, units, axes). Oracles: a numpy FK of BVH's rule
// written independently in the fixture script (per-channel rotation products in each joint's
// own order), hand-derived poses, and properties of the two real CMU clips in
// ../shared/data/cmu_mocap (rigid bones, no mirror, upright subject) when they are present.
#include "io/bvh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/bvh_fk.h"
#include "io/error.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::SharedDir;
using ::ikeer::testing::Split;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Writes quirks.bvh (mixed channel orders incl. ZXY, names with colons and spaces, a brace on
// the JOINT line, a 6-channel non-root joint, End Sites, CRLF, tabs, a Frames: header shorter
// than the rows) and expected.tsv: per frame and joint, p_WJ (m) and R_WJ (row-major) by
// numpy, with unit 0.01 m (cm) and R_WB for Y up / Z forward.
constexpr char kFixture[] = R"PY(
import sys, os
import numpy as np
out = sys.argv[1]
rng = np.random.default_rng(5)
def R(axis, deg):
    a = np.radians(deg); c, s = np.cos(a), np.sin(a)
    return {'X': np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            'Y': np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            'Z': np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
# name, parent, offset, channels (None = End Site)
joints = [
    ('mixamorig:Hips', -1, [0, 90, 0], ['Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Xrotation', 'Yrotation']),
    ('mixamorig:Spine', 0, [0, 10, 1], ['Zrotation', 'Xrotation', 'Yrotation']),
    ('Left Arm', 1, [15, 30, 0], ['Xrotation', 'Yrotation', 'Zrotation']),
    ('Left Fore Arm', 2, [25, 0, 0], ['Yrotation', 'Zrotation', 'Xrotation']),
    ('Left Fore Arm_End', 3, [20, 0, 0], None),
    ('Head', 1, [0, 35, 2], ['Zrotation', 'Xrotation', 'Yrotation']),
    ('Head_End', 5, [0, 15, 0], None),
    ('RightUpLeg', 0, [-10, -5, 0], ['Xposition', 'Yposition', 'Zposition', 'Yrotation', 'Xrotation', 'Zrotation']),
    ('RightLeg', 7, [0, -40, 0], ['Xrotation', 'Zrotation', 'Yrotation']),
    ('RightLeg_End', 8, [0, -40, 5], None),
]
T = 6
rows = []
for t in range(T):
    row = []
    for name, parent, off, ch in joints:
        if ch is None: continue
        for c in ch:
            row.append(rng.uniform(-20, 20) + (off['XYZ'.index(c[0])] if 'position' in c else 0)
                       if 'position' in c else rng.uniform(-170, 170))
    rows.append(row)
# The text: written by hand-rolled code (not a library) with the quirks above.
L = ['HIERARCHY']
children = {}
for i, j in enumerate(joints): children.setdefault(j[1], []).append(i)
def emit(i, depth):
    name, parent, off, ch = joints[i]
    tab = '\t' * depth
    if ch is None:
        L.append(tab + 'End Site'); L.append(tab + '{')
        L.append(tab + '\tOFFSET %r %r %r' % tuple(float(v) for v in off)); L.append(tab + '}')
        return
    kw = 'ROOT' if parent < 0 else 'JOINT'
    if name == 'Head':
        L.append(tab + kw + ' ' + name + ' {')
    else:
        L.append(tab + kw + ' ' + name); L.append(tab + '{')
    L.append(tab + '\tOFFSET\t%r %r %r' % tuple(float(v) for v in off))
    L.append(tab + '\tCHANNELS %d %s' % (len(ch), ' '.join(ch)))
    for c in children.get(i, []): emit(c, depth + 1)
    L.append(tab + '}')
emit(0, 0)
L.append('MOTION'); L.append('Frames: 4'); L.append('Frame Time: 0.0333333')
for row in rows: L.append(' '.join(repr(float(v)) for v in row))
open(os.path.join(out, 'quirks.bvh'), 'wb').write(('\r\n'.join(L) + '\r\n').encode())

# numpy FK: R_PJ = product of the rotation channels in the order written; position channels
# replace the offset's component; p_BJ = p_BP + R_BP (s t_PJ); then R_WB.
s = 0.01
R_WB = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], float)
with open(os.path.join(out, 'expected.tsv'), 'w') as f:
    for t in range(T):
        col = 0
        gR, gp = {}, {}
        for i, (name, parent, off, ch) in enumerate(joints):
            Rl = np.eye(3); tl = np.array(off, float)
            for c in (ch or []):
                v = rows[t][col]; col += 1
                if 'rotation' in c: Rl = Rl @ R(c[0], v)
                else: tl['XYZ'.index(c[0])] = v
            if parent < 0: gR[i], gp[i] = Rl, s * tl
            else: gR[i], gp[i] = gR[parent] @ Rl, gp[parent] + gR[parent] @ (s * tl)
            pW = R_WB @ gp[i]; RW = R_WB @ gR[i] @ R_WB.T
            f.write('\t'.join([str(t), name] + [float(x).hex() for x in list(pW) + list(RW.ravel())]) + '\n')
print('fixture ok')
)PY";

class BvhTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("bvh");
    const auto r = RunPython(kFixture, dir_->path().string());
    log_ = new std::string(r.output);
    ok_ = r.exit_code == 0 && r.output.find("fixture ok") != std::string::npos;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete log_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static ScratchDir* dir_;
  static std::string* log_;
  static bool ok_;
};
ScratchDir* BvhTest::dir_ = nullptr;
std::string* BvhTest::log_ = nullptr;
bool BvhTest::ok_ = false;

TEST_F(BvhTest, ParsesEveryQuirkAndMatchesNumpyFk) {
  ASSERT_TRUE(ok_) << *log_;
  const BvhFile bvh = ReadBvhFile(Path("quirks.bvh"));
  ASSERT_EQ(bvh.joints.size(), 10u);
  EXPECT_EQ(bvh.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(bvh.joints[2].name, "Left Arm");
  EXPECT_EQ(bvh.joints[4].name, "Left Fore Arm_End");
  EXPECT_TRUE(bvh.joints[4].end_site);
  EXPECT_EQ(bvh.joints[5].name, "Head");
  EXPECT_EQ(bvh.joints[8].parent, 7);
  EXPECT_EQ(bvh.joints[1].channels,
            (std::vector<BvhChannel>{BvhChannel::kZrotation, BvhChannel::kXrotation,
                                     BvhChannel::kYrotation}));
  EXPECT_EQ(bvh.num_channels, 6 + 3 + 3 + 3 + 3 + 6 + 3);
  EXPECT_EQ(bvh.header_frames, 4);
  EXPECT_EQ(bvh.num_frames, 6);  // the rows, not the header
  ASSERT_EQ(bvh.warnings.size(), 1u);
  EXPECT_THAT(bvh.warnings[0], HasSubstr("'Frames: 4' but the file has 6 frame rows"));
  EXPECT_EQ(bvh.fps(), 30.0);  // 0.0333333 snapped
  EXPECT_EQ(bvh.JointIndex("Left Fore Arm"), 3);

  BvhFkOptions o;
  o.unit_m = 0.01;
  const JointMotion m = BvhForwardKinematics(bvh, o);
  EXPECT_EQ(m.fps, 30.0);
  EXPECT_EQ(m.num_frames, 6);
  double worst_p = 0, worst_R = 0;
  int rows = 0;
  for (const std::string& line : Split(ReadTextFile(Path("expected.tsv")), '\n')) {
    if (line.empty()) continue;
    const std::vector<std::string> f = Split(line, '\t');
    ASSERT_EQ(f.size(), 14u);
    const int t = std::stoi(f[0]);
    const int j = m.JointIndex(f[1]);
    ASSERT_GE(j, 0) << f[1];
    std::vector<double> v;
    for (size_t k = 2; k < f.size(); ++k) v.push_back(std::strtod(f[k].c_str(), nullptr));
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&v[3]);
    worst_p = std::max(worst_p, (m.position(t, j) - p).norm());
    worst_R = std::max(worst_R, (m.orientation(t, j) - R).norm());
    ++rows;
  }
  EXPECT_EQ(rows, 6 * 10);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_R, 1e-12);
}

// Hand-derived: a root turned +90 deg about the file's Y (up) carries a child offset along +Z
// (forward) to +X_file (the subject's left): in the robot frame, from +X_W to +Y_W, and the
// root's orientation is +90 deg about Z_W (yaw left), in metres at unit 0.01.
TEST(BvhFkTest, HandDerivedPoseAndAxes) {
  const std::string text =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation "
      "Xrotation Zrotation\n JOINT b\n {\n  OFFSET 0 0 100\n  CHANNELS 3 Zrotation Yrotation "
      "Xrotation\n  End Site\n  {\n   OFFSET 0 50 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: "
      "0.01\n0 0 0 0 0 0 0 0 0\n10 200 30 90 0 0 0 0 0\n";
  const BvhFile bvh = ParseBvh(text, "hand.bvh");
  EXPECT_TRUE(bvh.warnings.empty());
  BvhFkOptions o;
  o.unit_m = 0.01;
  const JointMotion m = BvhForwardKinematics(bvh, o);
  // Rest: b is 1 m forward (+X_W), its end site 0.5 m above it; all orientations identity.
  EXPECT_LT((m.position(0, 1) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((m.position(0, 2) - Eigen::Vector3d(1, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT((m.orientation(0, 1) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // Frame 1: root at (10, 200, 30) cm in the file = (0.3, 0.1, 2.0) m in W; turned left.
  EXPECT_LT((m.position(1, 0) - Eigen::Vector3d(0.3, 0.1, 2.0)).norm(), 1e-12);
  EXPECT_LT((m.position(1, 1) - Eigen::Vector3d(0.3, 1.1, 2.0)).norm(), 1e-12);
  const Eigen::Matrix3d yaw_left = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  EXPECT_LT((m.orientation(1, 0) - yaw_left).norm(), 1e-12);
  // Units from a stated height: the rest pose spans 50 units along Y (b's end site).
  EXPECT_EQ(BvhRestHeight(bvh, Axis::kPosY), 50.0);
  BvhFkOptions h;
  h.subject_height_m = 1.0;
  EXPECT_LT((BvhForwardKinematics(bvh, h).position(0, 2) - Eigen::Vector3d(2, 0, 1)).norm(), 1e-12);
  BvhFkOptions none;
  EXPECT_THAT([&] { BvhForwardKinematics(bvh, none); },
              ThrowsMessage<Error>(HasSubstr("give unit_m (metres per file unit) or "
                                             "subject_height_m")));
  // Position channels added to the offset instead of replacing it.
  BvhFkOptions add = o;
  add.position_channels = PositionChannels::kAddToOffset;
  EXPECT_LT((BvhForwardKinematics(bvh, add).position(1, 0) - Eigen::Vector3d(0.3, 0.1, 2.0)).norm(),
            1e-12);  // the root's offset is zero, so both agree here
}

// The same skeleton written Z-up (up +Z, forward -Y) lands exactly where the Y-up one does.
TEST(BvhFkTest, ZUpFileMatchesTheYUpFile) {
  const std::string y_up =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT b\n"
      " {\n  OFFSET 10 20 30\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 1 2 3\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n4 5 6\n";
  // (x, y, z)_Y-up -> (x, -z, y)_Z-up (Rx(+90 deg)).
  const std::string z_up =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT b\n"
      " {\n  OFFSET 10 -30 20\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 1 -3 2\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n4 -6 5\n";
  BvhFkOptions oy;
  oy.unit_m = 1;
  BvhFkOptions oz = oy;
  oz.up = Axis::kPosZ;
  oz.forward = DefaultForward(Axis::kPosZ);
  const JointMotion a = BvhForwardKinematics(ParseBvh(y_up, "y.bvh"), oy);
  const JointMotion b = BvhForwardKinematics(ParseBvh(z_up, "z.bvh"), oz);
  for (int j = 0; j < 3; ++j) EXPECT_LT((a.position(0, j) - b.position(0, j)).norm(), 1e-12) << j;
  EXPECT_LT((a.position(0, 2) - Eigen::Vector3d(39, 15, 27)).norm(), 1e-12);  // (z, x, y)
}

TEST(BvhFkTest, AxisConversionsAreProperRotations) {
  const Axis all[] = {Axis::kPosX, Axis::kNegX, Axis::kPosY, Axis::kNegY, Axis::kPosZ, Axis::kNegZ};
  int proper = 0;
  for (Axis up : all) {
    EXPECT_LT(AxisVector(up).dot(AxisVector(DefaultForward(up))), 0.5);
    for (Axis fwd : all) {
      if (std::abs(AxisVector(up).dot(AxisVector(fwd))) > 0.5) {
        EXPECT_THROW(BvhToRobotRotation(up, fwd), Error);
        continue;
      }
      const Eigen::Matrix3d R = BvhToRobotRotation(up, fwd);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
      EXPECT_LT((R * AxisVector(up) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
      EXPECT_LT((R * AxisVector(fwd) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
      ++proper;
    }
  }
  EXPECT_EQ(proper, 24);
  EXPECT_EQ(ParseAxis("-Z", "up"), Axis::kNegZ);
  EXPECT_THROW(ParseAxis("w", "up"), Error);
  EXPECT_EQ(UnitMetres("cm", "unit"), 0.01);
  EXPECT_EQ(UnitMetres("inches", "unit"), 0.0254);
  EXPECT_THROW(UnitMetres("furlong", "unit"), Error);
}

std::string Skeleton(const std::string& body) {
  return "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n" + body +
         "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0\n";
}

TEST(BvhParseTest, MalformedFilesNameTheLineAndProblem) {
  const std::string ok = Skeleton("");
  ASSERT_NO_THROW(ParseBvh(ok, "ok.bvh"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "empty file"},
      {"ROOT r\n", "expected HIERARCHY"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0\n", "expected a finite number for OFFSET"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation\n", "unknown channel"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n", "unexpected end of file inside joint 'r'"},
      {Skeleton("JOINT\n{\nOFFSET 0 0 0\n}\n"), "a joint without a name"},
      {Skeleton("JOINT c\n{\nCHANNELS 1 Xrotation\n}\n"), ":9: joint 'c' has no OFFSET"},
      {Skeleton("JOINT c\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation xROTATION\n}\n"),
       "channel 'Xrotation' twice"},
      {Skeleton("JOINT c\n{\nOFFSET 0 0 0\nCHANNELS 10000000 Xrotation\n}\n"),
       "CHANNELS count must be 0 to 6"},
      {Skeleton("End Site\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n"),
       "an End Site cannot have CHANNELS"},
      {Skeleton("JOINT r\n{\nOFFSET 0 0 0\n}\n"), "duplicate joint name 'r' (first at line 2)"},
      {Skeleton("BONE c\n"), "unexpected 'BONE' in joint 'r'"},
      {Skeleton("End Sight\n"), "expected 'End Site'"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
       "Frames: 2\nFrame Time: 0.01\n0 0 0\n0 0\n",
       ":11: frame 1 has 2 values, the hierarchy has 3 channels"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
       "Frames: 1\nFrame Time: 0.01\n0 nan 0\n",
       ":10: frame 0: value 2 is 'nan', not a finite number"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
       "Frames: 1\nFrame Time: 0\n0 0 0\n",
       "positive time"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
       "Frame Time: 0.01\n0 0 0\n",
       "expected 'Frames: <count>'"},
      {"HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n",
       "no channels"},
  };
  for (const auto& [text, reason] : cases) {
    try {
      ParseBvh(text, "bad.bvh");
      ADD_FAILURE() << "accepted: " << reason;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.bvh")) << reason;
      EXPECT_THAT(e.what(), HasSubstr(reason));
    }
  }
}

// Absurd claims are refused at once with bounded memory: a hierarchy of 10^5 joints (past
// max_joints) or nested 10^5 deep stops at the limit; a `Frames:` header of 10^14 sizes
// nothing (two rows are read, with a warning).
TEST(BvhParseTest, AbsurdSizesAreRefusedQuickly) {
  std::string wide = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 100000; ++i) wide += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 0\n}\n";
  wide += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0\n";
  EXPECT_THAT([&] { ParseBvh(wide, "wide.bvh"); },
              ThrowsMessage<Error>(HasSubstr("more than 4096 joints")));
  std::string deep = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 100000; ++i) deep += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 0\n";
  EXPECT_THAT([&] { ParseBvh(deep, "deep.bvh"); },
              ThrowsMessage<Error>(HasSubstr("nested deeper than 512")));
  const BvhFile big = ParseBvh(
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: "
      "100000000000000\nFrame Time: 0.01\n1\n2\n",
      "claims.bvh");
  EXPECT_EQ(big.num_frames, 2);
  EXPECT_LT(big.values.capacity(), 1000u);
  ASSERT_EQ(big.warnings.size(), 1u);
  BvhLimits tight;
  tight.max_frames = 1;
  EXPECT_THAT(
      [&] {
        ParseBvh(
            "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.01\n1\n2\n",
            "rows.bvh", tight);
      },
      ThrowsMessage<Error>(HasSubstr("more than 1 frames")));
  tight.max_file_bytes = 10;
  EXPECT_THAT([&] { ParseBvh(Skeleton(""), "size.bvh", tight); },
              ThrowsMessage<Error>(HasSubstr("more than the limit of 10")));
}

// The two real CMU clips (cgspeed conversion): parsed whole, and their FK is a plausible
// human in the robot frame: rigid bones, left at +Y of the pelvis frame (no mirror), upright,
// feet down to the floor.
TEST(BvhCmuTest, RealClipsParseAndMoveLikeAHuman) {
  const std::filesystem::path dir = SharedDir() / "data" / "cmu_mocap";
  if (SharedDir().empty() || !std::filesystem::exists(dir / "01_01.bvh")) {
    GTEST_SKIP() << "../shared/data/cmu_mocap not present";
  }
  for (const auto& [file, frames] : {std::pair<std::string, int>{"01_01.bvh", 2752},
                                     std::pair<std::string, int>{"01_03.bvh", 4511}}) {
    SCOPED_TRACE(file);
    const auto start = std::chrono::steady_clock::now();
    const BvhFile bvh = ReadBvhFile((dir / file).string());
    EXPECT_EQ(bvh.num_frames, frames);
    EXPECT_TRUE(bvh.warnings.empty());
    EXPECT_EQ(bvh.fps(), 120.0);
    int real = 0;
    for (const BvhJoint& j : bvh.joints) real += j.end_site ? 0 : 1;
    EXPECT_EQ(real, 31);
    EXPECT_EQ(bvh.num_channels, 6 + 30 * 3);
    for (const char* name : {"Hips", "LHipJoint", "LeftUpLeg", "LeftToeBase", "Spine1", "Neck1",
                             "Head", "LeftArm", "LeftForeArm", "LeftHand", "RThumb"}) {
      EXPECT_GE(bvh.JointIndex(name), 0) << name;
    }
    BvhFkOptions o;
    o.unit_m = 0.0254 / 0.45;  // the CMU/cgspeed unit
    const JointMotion m = BvhForwardKinematics(bvh, o);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %d frames, %d joints, parse + FK %.3f s, rest height %.3f m\n", file.c_str(),
                m.num_frames, m.num_joints(), seconds, BvhRestHeight(bvh, Axis::kPosY) * o.unit_m);
    const int hips = m.JointIndex("Hips"), lhip = m.JointIndex("LeftUpLeg"),
              knee = m.JointIndex("LeftLeg"), head = m.JointIndex("Head");
    const double femur = (m.position(0, knee) - m.position(0, lhip)).norm();
    EXPECT_GT(femur, 0.3);
    EXPECT_LT(femur, 0.5);
    int upright = 0, left_ok = 0;
    double worst_bone = 0, lowest_head = 1e9, lowest_toe = 1e9, highest_toe = -1e9;
    for (int t = 0; t < m.num_frames; ++t) {
      worst_bone = std::max(worst_bone,
                            std::abs((m.position(t, knee) - m.position(t, lhip)).norm() - femur));
      const Eigen::Vector3d d =
          m.orientation(t, hips).transpose() * (m.position(t, lhip) - m.position(t, hips));
      left_ok += d.y() > 0.03 ? 1 : 0;
      upright += m.position(t, head).z() > m.position(t, hips).z() + 0.2 ? 1 : 0;
      lowest_head = std::min(lowest_head, m.position(t, head).z() - m.position(t, hips).z());
      lowest_toe = std::min(lowest_toe, m.position(t, m.JointIndex("LeftToeBase")).z());
      highest_toe = std::max(highest_toe, m.position(t, m.JointIndex("LeftToeBase")).z());
      const double det = m.orientation(t, knee).determinant();
      ASSERT_NEAR(det, 1.0, 1e-9);
    }
    std::printf("  upright %d/%d, head-hips min %.3f m, left toe z %.3f..%.3f m\n", upright,
                m.num_frames, lowest_head, lowest_toe, highest_toe);
    EXPECT_LT(worst_bone, 1e-9);
    EXPECT_EQ(left_ok, m.num_frames);
    // Upright and on the floor: the head never drops to the hips (01_03 bends over to 0.12 m
    // while climbing), and the toes come down to a few cm above z = 0 (the floor, so up and
    // the unit are right).
    EXPECT_GT(upright, 0.9 * m.num_frames);
    EXPECT_GT(lowest_head, 0.05);
    EXPECT_GT(lowest_toe, 0.0);
    EXPECT_LT(lowest_toe, 0.08);
  }
}

}  // namespace
}  // namespace ikeer::io
