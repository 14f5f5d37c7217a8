// A robot is configuration only: `ikeer robot-check` and real jobs on
//   - the shipped robots (G1, H1, T1) with their SMPL-X keypoint maps: robot-check finds no
//     error, and the demo corpus through each robot's shipped job keeps samples with zero joint
//     violation and a G_MPJPE, shards naming the robot and its joint order, and a GMR export
//     whose arrays (read by numpy) have the robot's joint count;
//   - a robot folder that exists only in this test (the G1 with an arm joint renamed and its
//     limit narrowed, under another name): robot-check reports both, a job on it runs and keeps
//     the renamed joint inside the new limit; broken variants are refused with exit 2 and a
//     line naming the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/run_fixture.h"
#include "common/test_util.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::ikeer::testing::ReadLines;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunIkeer;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::SourceDir;
using ::ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path Configs() { return SourceDir() / "configs"; }

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  while (at != std::string::npos) {
    text.replace(at, from.size(), to);
    at = text.find(from, at + to.size());
  }
  return text;
}

TEST(RobotsTest, ShippedRobotsPassRobotCheck) {
  for (const auto& [robot, map] :
       std::vector<std::pair<std::string, std::string>>{{"unitree_g1_29dof", "g1_smplx.yaml"},
                                                        {"unitree_h1", "h1_smplx.yaml"},
                                                        {"booster_t1", "t1_smplx.yaml"}}) {
    const testing::CommandResult r =
        RunIkeer("robot-check " + (Configs() / "robots" / robot / "robot.yaml").string() +
                 " --map " + (Configs() / "keypoint_maps" / map).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("0 error(s)")) << robot;
    EXPECT_THAT(r.output, HasSubstr("zero pose: no capsule overlap")) << robot;
    EXPECT_THAT(r.output, HasSubstr("every name resolved")) << robot;
  }
  // Without a map, and a robot.yaml that is not there.
  EXPECT_EQ(
      RunIkeer("robot-check " + (Configs() / "robots/unitree_h1/robot.yaml").string()).exit_code,
      0);
  const testing::CommandResult missing = RunIkeer("robot-check /nonexistent/robot.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("error: "));
  EXPECT_THAT(missing.output, HasSubstr("/nonexistent/robot.yaml"));
}

// The test-only robot: the G1's files rewritten into `dir` with left_elbow_joint renamed to
// left_forearm_joint and its upper limit set to `elbow_upper`, under the name test_humanoid.
// Returns robot.yaml; the keypoint map is dir/map.yaml.
fs::path WriteTestRobot(const fs::path& dir, const std::string& elbow_upper) {
  const fs::path g1 = Configs() / "robots/unitree_g1_29dof";
  fs::create_directories(dir);
  std::string urdf = ReadTextFile(g1 / "g1_29dof.urdf");
  urdf = Replace(urdf, "left_elbow_joint", "left_forearm_joint");
  urdf = Replace(urdf, "<robot name=\"unitree_g1_29dof\">", "<robot name=\"test_humanoid\">");
  // The G1's elbow limits are [-1.0472, 2.0944]; only the left one changes.
  const std::string joint = "<joint name=\"left_forearm_joint\"";
  const size_t at = urdf.find("upper=\"2.0944\"", urdf.find(joint));
  EXPECT_NE(at, std::string::npos);
  urdf.replace(at, std::string("upper=\"2.0944\"").size(), "upper=\"" + elbow_upper + "\"");
  WriteTextFile(dir / "body.urdf", urdf);
  std::string yaml = ReadTextFile(g1 / "robot.yaml");
  yaml = Replace(yaml, "name: unitree_g1_29dof", "name: test_humanoid");
  yaml = Replace(yaml, "urdf: g1_29dof.urdf", "urdf: body.urdf");
  yaml = Replace(yaml, "left_elbow_joint", "left_forearm_joint");
  WriteTextFile(dir / "robot.yaml", yaml);
  WriteTextFile(dir / "collision.yaml", ReadTextFile(g1 / "collision.yaml"));
  std::string map = ReadTextFile(Configs() / "keypoint_maps/g1_smplx.yaml");
  map = Replace(map, "robot: unitree_g1_29dof", "robot: test_humanoid");
  map = Replace(map, "left_elbow_joint", "left_forearm_joint");
  WriteTextFile(dir / "map.yaml", map);
  return dir / "robot.yaml";
}

TEST(RobotsTest, ARobotThatOnlyThisTestKnows) {
  const ScratchDir dir("robots_test");
  const fs::path robot = WriteTestRobot(dir / "robot", "1.9");
  const std::string map = (dir / "robot/map.yaml").string();

  const testing::CommandResult ok = RunIkeer("robot-check " + robot.string() + " --map " + map);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("robot test_humanoid: 29 joints"));
  EXPECT_THAT(ok.output, HasSubstr("18 left_forearm_joint: left_shoulder_yaw_link -> "
                                   "left_elbow_link"));
  EXPECT_THAT(ok.output, HasSubstr("limits [-1.047, 1.9] rad"));
  EXPECT_THAT(ok.output, Not(HasSubstr("left_elbow_joint")));

  // Broken variants: each refused with exit 2 and one line naming the problem.
  {
    // The calibration pose (elbow straight, pi/2) outside a narrowed limit.
    const fs::path narrow = WriteTestRobot(dir / "narrow", "1.5");
    const testing::CommandResult r =
        RunIkeer("robot-check " + narrow.string() + " --map " + (dir / "narrow/map.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("error: calibration_pose: left_forearm_joint = 1.571 rad is "
                                    "outside its limits [-1.047, 1.5]"));
  }
  {
    // A keypoint map still naming the old joint.
    WriteTextFile(dir / "old_map.yaml",
                  Replace(ReadTextFile(map), "left_forearm_joint", "left_elbow_joint"));
    const testing::CommandResult r =
        RunIkeer("robot-check " + robot.string() + " --map " + (dir / "old_map.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("error: keypoint map"));
    EXPECT_THAT(r.output, HasSubstr("calibration_pose.left_elbow_joint"));
  }
  {
    // A metric point set naming an undeclared keypoint.
    WriteTextFile(dir / "bad_metrics.yaml",
                  Replace(ReadTextFile(map), "jerk: [left_wrist,", "jerk: [left_hand,"));
    const testing::CommandResult r =
        RunIkeer("robot-check " + robot.string() + " --map " + (dir / "bad_metrics.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("metrics.jerk[0]"));
    EXPECT_THAT(r.output, HasSubstr("'left_hand'"));
  }
  {
    // Overlapping capsules at the zero pose (the torso capsule grown into the arms).
    fs::copy(dir / "robot", dir / "fat", fs::copy_options::recursive);
    WriteTextFile(dir / "fat/collision.yaml", Replace(ReadTextFile(dir / "fat/collision.yaml"),
                                                      "b: [0.001, 0.0, 0.187], radius: 0.087}",
                                                      "b: [0.001, 0.0, 0.187], radius: 0.3}"));
    const testing::CommandResult r = RunIkeer("robot-check " + (dir / "fat/robot.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("error: zero pose: capsules of torso_link and"));
  }

  // A short job on it: every retargeting stage, both filters, the metrics.
  const fs::path corpus = testing::DemoCorpus(2, 6.0, 5);
  const fs::path job = dir / "job.yaml";
  WriteTextFile(job,
                "name: test_humanoid\ncorpus: {format: beat2, path: " + corpus.string() +
                    "}\nrobot: robot/robot.yaml\nretarget: {keypoint_map: robot/map.yaml}\n"
                    "stages:\n  - stage: load\n  - stage: human_fk\n"
                    "  - stage: retarget_targets\n  - stage: ik_init\n  - stage: ikeer_refine\n"
                    "  - stage: robot_attributes\n  - stage: retarget_metrics\n"
                    "output: {dir: out, gmr_export: true}\n");
  const testing::CommandResult run = RunIkeer("run " + job.string() + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::string> rows = ReadLines(dir / "out/manifest.jsonl");
  ASSERT_FALSE(rows.empty());
  for (const std::string& line : rows) {
    const json row = json::parse(line);
    const json& m = row["metrics"]["retarget_metrics"];
    EXPECT_EQ(m["joint_violation_max_rad"].get<double>(), 0.0) << row["id"];
    EXPECT_TRUE(m["g_mpjpe_m"].is_number()) << row["id"];
  }
  // The shards name the robot and its joints; numpy reads the GMR export: the renamed joint
  // (column 18) never beyond its new limit.
  const testing::CommandResult py = RunPython(R"(
import glob, io, json, sys, tarfile, numpy as np
out = sys.argv[1]
for shard in sorted(glob.glob(out + "/shards/*.tar")):
    with tarfile.open(shard) as tar:
        for m in tar.getmembers():
            if m.name.endswith(".json"):
                meta = json.loads(tar.extractfile(m).read())
                assert meta["robot"]["name"] == "test_humanoid", meta["robot"]
                assert meta["joint_names"][18] == "left_forearm_joint"
n = 0
for f in sorted(glob.glob(out + "/gmr/*.npz")):
    z = np.load(f, allow_pickle=False)
    assert list(z["dof_names"])[18] == "left_forearm_joint"
    assert z["dof_pos"].shape[1] == 29
    assert z["dof_pos"][:, 18].max() <= 1.9 + 1e-9, z["dof_pos"][:, 18].max()
    n += 1
print(n)
)",
                                              (dir / "out").string());
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_GE(std::stoi(py.output), 1) << py.output;
}

// The demo corpus through each shipped robot's job (configs/demo.yaml, demo_h1.yaml,
// demo_t1.yaml), as `ikeer run` runs them.
TEST(RobotsTest, DemoCorpusThroughEveryRobot) {
  const ScratchDir dir("robots_demo");
  const fs::path corpus = testing::DemoCorpus(3, 8.0, 7);
  for (const auto& [job, robot, dof] :
       std::vector<std::tuple<std::string, std::string, int>>{{"demo.yaml", "unitree_g1_29dof", 29},
                                                              {"demo_h1.yaml", "unitree_h1", 19},
                                                              {"demo_t1.yaml", "booster_t1", 29}}) {
    const fs::path out = dir / robot;
    const testing::CommandResult r =
        RunIkeer("run " + (Configs() / job).string() + " --threads 2 --out " + out.string() +
                 " --set corpus.path=" + corpus.string() + " --set output.gmr_export=true");
    ASSERT_EQ(r.exit_code, 0) << job << "\n" << r.output;
    const std::vector<std::string> rows = ReadLines(out / "manifest.jsonl");
    EXPECT_FALSE(rows.empty()) << job;
    for (const std::string& line : rows) {
      const json row = json::parse(line);
      const json& m = row["metrics"]["retarget_metrics"];
      EXPECT_EQ(m["joint_violation_max_rad"].get<double>(), 0.0) << job << " " << row["id"];
      ASSERT_TRUE(m["g_mpjpe_m"].is_number()) << job << " " << row["id"];
      EXPECT_LT(m["g_mpjpe_m"].get<double>(), 0.15) << job << " " << row["id"];
      // One upper-body energy: what the refinement reports is what the metrics report (the
      // same trajectory when the sequence was not cut).
      if (!row.contains("trim") && m["ncc_robot"].is_number()) {
        EXPECT_DOUBLE_EQ(row["metrics"]["ikeer_refine"]["ncc_after"].get<double>(),
                         m["ncc_robot"].get<double>())
            << job << " " << row["id"];
      }
    }
    const testing::CommandResult py =
        RunPython(R"(
import glob, io, json, sys, tarfile, numpy as np
out, robot, dof = sys.argv[1], sys.argv[2], int(sys.argv[3])
run = json.load(open(out + "/run.json"))
samples = 0
for shard in sorted(glob.glob(out + "/shards/*.tar")):
    with tarfile.open(shard) as tar:
        for m in tar.getmembers():
            data = tar.extractfile(m).read()
            if m.name.endswith(".json"):
                meta = json.loads(data)
                assert meta["robot"]["name"] == robot, meta["robot"]
                assert meta["robot"]["hash"] == run["robot_hash"]
                assert len(meta["joint_names"]) == dof
                samples += 1
            if m.name.endswith(".dof.npy"):
                assert np.load(io.BytesIO(data)).shape[1] == dof
gmr = sorted(glob.glob(out + "/gmr/*.npz"))
for f in gmr:
    z = np.load(f, allow_pickle=False)
    assert z["dof_pos"].shape[1] == dof and len(z["dof_names"]) == dof
    assert z["local_body_pos"].shape[1] == len(z["link_body_list"])
assert samples > 0 and len(gmr) == samples, (samples, len(gmr))
print(samples)
)",
                  out.string() + " " + robot + " " + std::to_string(dof));
    EXPECT_EQ(py.exit_code, 0) << job << "\n" << py.output;
  }
}

}  // namespace
}  // namespace ikeer
