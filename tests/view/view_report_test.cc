// `ikeer view` and the run report's view links and time plots on a run the trim policy cut
// (test plug-in stages; the cut ranges are derived by hand as in tests/curation/trim_test.cc).
// The page's data is read back from its JSON and compared with the shards (the pelvis link's
// pose is the shard's root pose; the audio is the shard's speech) and with the hand-derived cuts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "common/run_fixture.h"
#include "common/test_util.h"
#include "io/audio.h"
#include "io/npy.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using namespace ikeer::testing;

// load -> cut_a (frames [100, 130) and [300, 310) of every sequence) -> human_fk -> fake robot.
// margin 15 frames, shortest piece 60: pieces [0, 85) and [145, 285); removed [85, 145) and
// [285, 360) of each 360-frame sequence.
const fs::path& CutRun() {
  static const fs::path out = [] {
    static ScratchDir dir("view-run");
    const fs::path job =
        WriteTestJob(dir.path(), DemoCorpus(3, 12, 7),
                     "  - stage: load\n"
                     "  - stage: drop_frames\n"
                     "    id: cut_a\n"
                     "    params: {ranges: \"100:130,300:310\"}\n"
                     "  - stage: human_fk\n"
                     "  - stage: synthetic_retarget\n",
                     "trim:\n  policy: trim\n  min_piece_s: 2.0\n  margin_s: 0.5\n");
    const CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
    return dir / "out";
  }();
  return out;
}

std::string Base64Decode(const std::string& s) {
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    const char* const table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* p = std::strchr(table, c);
    if (c == '=' || p == nullptr) continue;
    acc = (acc << 6) | static_cast<uint32_t>(p - table);
    bits += 6;
    if (bits >= 8) out += static_cast<char>((acc >> (bits -= 8)) & 0xff);
  }
  return out;
}

std::vector<float> Floats(const std::string& b64) {
  const std::string bytes = Base64Decode(b64);
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

json ScriptJson(const std::string& page, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const size_t b = page.find(open);
  if (b == std::string::npos) return nullptr;
  const size_t e = page.find("</script>", b);
  return json::parse(page.substr(b + open.size(), e - b - open.size()));
}

TEST(ViewPageTest, EmbedsEverySampleWithItsPosesSpeechHumanAndCuts) {
  const fs::path out = CutRun();
  const CommandResult r =
      RunIkeer("view " + out.string() + " --out " + (out / "view.html").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string page = ReadTextFile(out / "view.html");
  EXPECT_EQ(page.find("http://"), page.find("http://www.w3.org"));  // no fetched resources
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  const json run = ScriptJson(page, "ikeer-run");
  ASSERT_TRUE(run.is_object());
  const SampleSet shards = ReadAllSamples(out);
  ASSERT_EQ(run["samples"].size(), shards.size());
  ASSERT_EQ(shards.size(), 6u);  // 3 sequences x 2 pieces
  const json& links = run["robot"]["links"];
  const int pelvis = run["robot"]["markers"]["pelvis"]["link"];
  EXPECT_EQ(links[pelvis], "pelvis");
  for (const json& listing : run["samples"]) {
    const std::string key = listing["key"];
    SCOPED_TRACE(key);
    const json s = ScriptJson(page, listing["data"]);
    ASSERT_TRUE(s.is_object());
    const auto& members = shards.at(key);
    const io::NpyArray pos = io::ParseNpy(members.at("root_pos.npy"), "root_pos");
    const io::NpyArray quat = io::ParseNpy(members.at("root_quat.npy"), "root_quat");
    const int T = static_cast<int>(pos.shape[0]);
    EXPECT_EQ(s["frames"], T);
    const std::vector<float> poses = Floats(s["poses"]);
    ASSERT_EQ(poses.size(), static_cast<size_t>(T) * links.size() * 7);
    const std::vector<double> p = pos.ToDoubles(), q = quat.ToDoubles();
    for (int t = 0; t < T; t += 17) {
      const float* o = &poses[(static_cast<size_t>(t) * links.size() + pelvis) * 7];
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(o[i], p[3 * t + i], 1e-6);
      double dot = 0;  // the same rotation: |<q_page, q_shard>| = 1
      for (int i = 0; i < 4; ++i) dot += o[3 + i] * q[4 * t + i];
      EXPECT_NEAR(std::abs(dot), 1.0, 1e-5);
    }
    // The speech: the shard's audio, as 16-bit PCM.
    const std::string url = s["audio"];
    ASSERT_EQ(url.rfind("data:audio/wav;base64,", 0), 0u);
    const io::Audio page_audio = io::DecodeAudio(Base64Decode(url.substr(22)), key + " page", 0);
    const io::Audio shard_audio = io::DecodeAudio(members.at("audio.wav"), key + " shard", 0);
    ASSERT_EQ(page_audio.samples.size(), shard_audio.samples.size());
    EXPECT_NEAR(page_audio.duration_s(), T / 30.0, 1.0 / 16000);
    for (size_t i = 0; i < shard_audio.samples.size(); i += 101) {
      EXPECT_NEAR(page_audio.samples[i], shard_audio.samples[i], 1.0 / 32000);
    }
    // The human: every map keypoint on every frame, finite.
    ASSERT_TRUE(s["human"].is_object()) << s["human_missing"];
    const std::vector<float> human = Floats(s["human"]["positions"]);
    EXPECT_EQ(human.size(), static_cast<size_t>(T) * s["human"]["names"].size() * 3);
    for (const float x : human) ASSERT_TRUE(std::isfinite(x));
    // The cuts of the source sequence, derived by hand.
    ASSERT_EQ(s["cuts"].size(), 2u);
    EXPECT_EQ(s["cuts"][0]["begin"], 85);
    EXPECT_EQ(s["cuts"][0]["end"], 145);
    EXPECT_EQ(s["cuts"][1]["begin"], 285);
    EXPECT_EQ(s["cuts"][1]["end"], 360);
    EXPECT_EQ(s["cuts"][0]["stage"], "cut_a");
    EXPECT_EQ(s["pieces"], json::parse("[[0, 85], [145, 285]]"));
    EXPECT_EQ(s["source_frames"], 360);
    const bool second = key.size() > 7 && key.substr(key.size() - 7) == "_part01";
    EXPECT_EQ(s["frame_offset"], second ? 145 : 0);
    EXPECT_EQ(T, second ? 140 : 85);
  }
}

TEST(ViewPageTest, RunReportLinksToTheViewAndPlotsFewSequencesOverTime) {
  const fs::path out = CutRun();
  ASSERT_EQ(RunIkeer("view " + out.string()).exit_code, 0);  // default: OUT/view.html
  const CommandResult r = RunIkeer("report " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = ReadTextFile(out / "report.html");
  const std::vector<std::string> rows = ReadLines(out / "manifest.jsonl");
  std::set<std::string> ids;
  for (const std::string& line : rows) {
    const json row = json::parse(line);
    const std::string key = row["samples"][0]["key"];
    EXPECT_THAT(html, HasSubstr("href=\"view.html#sample=" + key + "\"")) << key;
    EXPECT_THAT(html, HasSubstr("class=\"ikeer-sequence\" width=\"560\"")) << key;
    EXPECT_THAT(html, HasSubstr("data-key=\"" + key + "\""));
    ids.insert(row["id"].get<std::string>());
  }
  EXPECT_THAT(html, HasSubstr("<section id=\"sequences\">"));
  // Every sample's strip shows both cuts with their stage, and their source frames on hover.
  const std::regex cut("<rect class=\"cut\" data-reason=\"cut_a/[a-z_]+\"");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(html.begin(), html.end(), cut), std::sregex_iterator()),
      2 * static_cast<long>(rows.size()));
  EXPECT_THAT(html, HasSubstr("(source frames 85–145)"));
  EXPECT_THAT(html, HasSubstr("(source frames 285–360)"));
  // Few samples: metric values per sample, no one-bar histograms.
  EXPECT_THAT(html, HasSubstr("<table class=\"values\">"));
  EXPECT_EQ(html.find("<rect class=\"bin\""), std::string::npos);
}

// A view of an H1 run marks the H1's own points: the markers come from the job's keypoint map
// (the keypoints tracking the human pelvis and wrists), not from any robot's link names. The
// H1 has no wrists, so the hand markers are its forearm ends (robot.yaml's hand_center points
// on the elbow links); the page's marker (drawn link pose + offset) is compared with the H1's
// FK of that point from the shard's root pose and joint angles.
// The plotted E_m is the one the metrics report: NCC of the page's E_m and E_a series (computed
// here, Pearson) equals retarget_metrics' ncc_robot of the sample (pelvis-relative upper-body
// motion, upper_body_energy.h), to float32 rounding. The page used to plot world-frame E_m, whose
// root sway made it another signal.
TEST(ViewPageTest, PlottedMotionEnergyIsTheMetricsOne) {
  static ScratchDir dir("view-energy");
  const fs::path job = WriteTestJob(dir.path(), DemoCorpus(2, 12, 7),
                                    "  - stage: load\n"
                                    "  - stage: human_fk\n"
                                    "  - stage: retarget_targets\n"
                                    "  - stage: synthetic_retarget\n"
                                    "  - stage: retarget_metrics\n");
  CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunIkeer("view " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string page = ReadTextFile(dir / "out" / "view.html");
  const json run = ScriptJson(page, "ikeer-run");
  std::map<std::string, double> ncc_robot;
  for (const std::string& line : ReadLines(dir / "out" / "manifest.jsonl")) {
    const json m = json::parse(line);
    ncc_robot[m.value("key", m["id"].get<std::string>())] =
        m["metrics"]["retarget_metrics"]["ncc_robot"].get<double>();
  }
  int checked = 0;
  for (const json& listing : run["samples"]) {
    const std::string key = listing["key"];
    SCOPED_TRACE(key);
    const json s = ScriptJson(page, listing["data"]);
    std::vector<double> em, ea;
    for (const json& series : s["series"]) {
      const std::vector<float> v = Floats(series["values"]);
      if (series["id"] == "energy_motion") em.assign(v.begin(), v.end());
      if (series["id"] == "energy_audio") ea.assign(v.begin(), v.end());
    }
    ASSERT_EQ(em.size(), ea.size());
    ASSERT_GT(em.size(), 10u);
    const double n = static_cast<double>(em.size());
    double ma = 0, mb = 0;
    for (size_t i = 0; i < em.size(); ++i) ma += em[i] / n, mb += ea[i] / n;
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < em.size(); ++i) {
      sab += (em[i] - ma) * (ea[i] - mb);
      saa += (em[i] - ma) * (em[i] - ma);
      sbb += (ea[i] - mb) * (ea[i] - mb);
    }
    ASSERT_EQ(ncc_robot.count(key), 1u);
    EXPECT_NEAR(sab / std::sqrt(saa * sbb), ncc_robot[key], 1e-4);
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

TEST(ViewPageTest, AnH1RunsMarkersAreOnTheH1sLinks) {
  static ScratchDir dir("view-h1");
  const fs::path g1_job = WriteTestJob(dir.path(), DemoCorpus(3, 12, 7),
                                       "  - stage: load\n"
                                       "  - stage: human_fk\n"
                                       "  - stage: synthetic_retarget\n"
                                       "    params: {joints: 19}\n");
  const fs::path robots = SourceDir() / "configs" / "robots";
  std::string text = ReadTextFile(g1_job);
  const std::string g1 = (robots / "unitree_g1_29dof" / "robot.yaml").string();
  ASSERT_NE(text.find(g1), std::string::npos);
  text.replace(text.find(g1), g1.size(), (robots / "unitree_h1" / "robot.yaml").string());
  text += "retarget: {keypoint_map: " +
          (SourceDir() / "configs" / "keypoint_maps" / "h1_smplx.yaml").string() + "}\n";
  const fs::path job = dir / "h1.yaml";
  WriteTextFile(job, text);
  CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunIkeer("view " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string page = ReadTextFile(dir / "out" / "view.html");
  const json run = ScriptJson(page, "ikeer-run");
  ASSERT_TRUE(run.is_object());
  EXPECT_EQ(run["robot"]["name"], "unitree_h1");
  const json& links = run["robot"]["links"];
  const json& markers = run["robot"]["markers"];
  ASSERT_TRUE(markers.contains("left_hand") && markers.contains("right_hand")) << markers;
  EXPECT_EQ(links[markers["pelvis"]["link"].get<int>()], "pelvis");
  EXPECT_EQ(links[markers["left_hand"]["link"].get<int>()], "left_elbow_link");
  EXPECT_EQ(links[markers["right_hand"]["link"].get<int>()], "right_elbow_link");
  EXPECT_EQ(page.find("rubber_hand"), std::string::npos);
  EXPECT_EQ(page.find("wrist_yaw"), std::string::npos);

  const retarget::RobotDescription h1 =
      retarget::LoadRobotDescription(robots / "unitree_h1" / "robot.yaml");
  const retarget::RobotModel& model = h1.model;
  const SampleSet shards = ReadAllSamples(dir / "out");
  ASSERT_FALSE(shards.empty());
  const json& listing = run["samples"][0];
  const json s = ScriptJson(page, listing["data"]);
  ASSERT_TRUE(s.is_object());
  const auto& members = shards.at(listing["key"].get<std::string>());
  const std::vector<double> p = io::ParseNpy(members.at("root_pos.npy"), "p").ToDoubles();
  const std::vector<double> quat = io::ParseNpy(members.at("root_quat.npy"), "q").ToDoubles();
  const std::vector<double> dof = io::ParseNpy(members.at("dof.npy"), "dof").ToDoubles();
  const int T = s["frames"];
  const std::vector<float> poses = Floats(s["poses"]);
  retarget::RobotData<double> data(model);
  for (int t = 0; t < T; t += 53) {
    const Eigen::Quaterniond q_WR(quat[4 * t + 3], quat[4 * t], quat[4 * t + 1], quat[4 * t + 2]);
    const Eigen::Map<const Eigen::VectorXd> q(&dof[static_cast<size_t>(t) * model.num_q()],
                                              model.num_q());
    retarget::ForwardKinematics(model, Eigen::Vector3d(p[3 * t], p[3 * t + 1], p[3 * t + 2]),
                                q_WR.normalized().toRotationMatrix(), q, &data);
    for (const char* side : {"left", "right"}) {
      const json& m = markers[std::string(side) + "_hand"];
      const float* o = &poses[(static_cast<size_t>(t) * links.size() + m["link"].get<int>()) * 7];
      const Eigen::Quaterniond q_WF(o[6], o[3], o[4], o[5]);
      const Eigen::Vector3d p_FM(m["p"][0], m["p"][1], m["p"][2]);
      const Eigen::Vector3d p_WM = Eigen::Vector3d(o[0], o[1], o[2]) + q_WF * p_FM;
      const Eigen::Vector3d expected =
          data.p_WP[model.PointIndex(std::string(side) + "_hand_center")];
      EXPECT_LT((p_WM - expected).norm(), 1e-5) << side << " frame " << t;
    }
  }
}

TEST(ViewPageTest, BadInputsAreNamed) {
  const fs::path out = CutRun();
  CommandResult r = RunIkeer("view " + out.string() + " --meshes /nonexistent/meshes --out " +
                             (out / "x.html").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/meshes"));
  // A damaged shard is named.
  ScratchDir copy("view-bad");
  fs::copy(out, copy.path() / "out", fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(copy.path() / "out" / "shards")) {
    fs::resize_file(e.path(), 1000);
  }
  r = RunIkeer("view " + (copy.path() / "out").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(".tar"));
}

}  // namespace
}  // namespace ikeer
