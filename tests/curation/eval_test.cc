// `ikeer eval` (curation/eval/): two cheap variants on a 3-sequence demo corpus, one of which
// drops a sequence. Oracles: the sequence set and the frame-weighted means recomputed here from
// the variants' manifests; the corpus-level Align (metrics.md: per-link mean speed over the
// corpus being scored, then BC, then Σ BC·(T − 120) / Σ (T − 120)) and the L1 diversity by a
// numpy implementation written from metrics.md (after tests/retarget/align_bc_test.cc), fed
// with link positions computed here from the shard samples and onsets from each sample's audio
// in the paper window derived by hand; the human Align against the retarget_metrics stage's
// per-sequence align_human; same bytes on a second run except fps. Config errors: exit code 2
// and nothing run.
//
// Why one file of ~540 lines: one end-to-end eval (~220 lines of oracle recomputation) and
// the config cases that share its variant jobs and demo corpus.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/eval/eval_config.h"
#include "curation/job_config.h"
#include "io/audio.h"
#include "io/beat2_corpus.h"
#include "io/npy.h"
#include "io/onsets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::curation {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using testing::ReadTextFile;
using testing::RunIkeer;
using testing::ScratchDir;
using testing::WriteTextFile;

const char* const kNineKeys[] = {
    "g_mpjpe", "foot_contact_distance", "skating_velocity", "align", "ncc",
    "jerk",    "joint_violation",       "diversity",        "fps"};

// The robot links standing for the upper-body joints (torso <- spine3, shoulders, elbows,
// wrists) and those SMPL-X joints, as metrics.md asks for Align.
const char* const kRobotLinks[] = {
    "torso_link",       "left_shoulder_yaw_link", "right_shoulder_yaw_link", "left_elbow_link",
    "right_elbow_link", "left_wrist_yaw_link",    "right_wrist_yaw_link"};
const int kHumanJoints[] = {9, 16, 17, 18, 19, 20, 21};

std::string RobotYaml() {
  return (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string();
}

// A variant job; its own corpus points nowhere: the evaluation's corpus must replace it.
std::string VariantJob(const std::string& name, const std::string& stages,
                       const std::string& extra = "") {
  return "name: " + name +
         "\ncorpus:\n  path: /nonexistent/corpus\n  splits: [val]\nrobot: " + RobotYaml() + "\n" +
         extra + "stages:\n" + stages + "output:\n  dir: unused\nrun:\n  progress: none\n";
}

const char kIkOnlyStages[] =
    "  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n  - stage: ik_init\n  - "
    "stage: retarget_metrics\n";

// ---- the numpy oracle: corpus-level Align (paper mode) and L1 diversity -------------------
// argv: a JSON file {"fps", "samples": [{"positions": (T, 3J), "onsets": [...]}]}. Prints the
// corpus BC and Σ S / Σ T.
constexpr char kCorpusAlignOracle[] = R"py(
import json, sys
import numpy as np

def argrelmin_clip(data, order):
    # scipy.signal.argrelextrema(data, np.less, order, mode='clip')
    n = data.shape[0]
    locs = np.arange(0, n)
    results = np.ones(data.shape, dtype=bool)
    main = data.take(locs, mode='clip')
    for shift in range(1, order + 1):
        results &= np.less(main, data.take(locs + shift, mode='clip'))
        results &= np.less(main, data.take(locs - shift, mode='clip'))
    return np.nonzero(results)[0]

def speeds(P, fps):
    # central differences, one-sided at the ends; ||v|| per joint: (T, J)
    T = P.shape[0]
    X = P.reshape(T, -1, 3)
    v = np.empty_like(X)
    v[0] = (X[1] - X[0]) * fps
    v[-1] = (X[-1] - X[-2]) * fps
    v[1:-1] = (X[2:] - X[:-2]) * fps / 2
    return np.linalg.norm(v, axis=2)

def gahr(beats, onsets, sigma):
    total = 0.0
    for a in onsets:
        d = min((abs(b - a) for b in beats), default=np.inf)
        total += np.exp(-(d ** 2) / (2 * sigma ** 2))
    return total / len(onsets)

data = json.load(open(sys.argv[1]))
fps = data['fps']
mask = int(round(2 * fps))
samples = [(np.array(s['positions'], dtype=float), np.array(s['onsets'], dtype=float))
           for s in data['samples']]
sp = [speeds(P, fps) for P, _ in samples]
# metrics.md: the robot's per-link mean speed over the corpus being scored
mean_speed = sum(s.sum(axis=0) for s in sp) / sum(s.shape[0] for s in sp)
num = den = 0.0
for (P, onsets), s in zip(samples, sp):
    T = P.shape[0]
    if T <= 2 * mask or len(onsets) == 0:
        continue
    vel = s / mean_speed
    scores = []
    for j in range(vel.shape[1]):
        above = set(np.where(vel[:, j] > 0.3)[0])
        cand = argrelmin_clip(vel[mask:T - mask, j], 7)
        beats = [k / fps for k in cand if k in above]  # paper mode: the relative index
        scores.append(gahr(beats, onsets, 0.3))
    num += sum(scores) / len(scores) * (T - 2 * mask)
    den += T - 2 * mask
S = sum(np.abs(P - P.mean(axis=0)).sum() for P, _ in samples)
print(repr(num / den), repr(S / sum(P.shape[0] for P, _ in samples)))
)py";

std::pair<double, double> CorpusAlignOracle(const json& input) {
  ScratchDir dir("eval_oracle");
  WriteTextFile(dir / "in.json", input.dump());
  const testing::CommandResult r =
      testing::RunPython(kCorpusAlignOracle, (dir / "in.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(r.output);
  double align = NAN, diversity = NAN;
  in >> align >> diversity;
  return {align, diversity};
}

// Onsets of a sample's audio in the paper-mode window, derived by hand from align_bc.h: the
// audio cut to the motion, y = audio[: int(rate/fps · T)], then y[off : N − off] with
// off = int(60 · rate/fps) and N the length of the audio given.
std::vector<double> PaperOnsets(const io::Audio& audio, int frames) {
  const int64_t n = static_cast<int64_t>(audio.samples.size());
  const double spf = audio.sample_rate / 30.0;
  const int64_t off = static_cast<int64_t>(60 * spf);
  const int64_t end = std::min(std::min(n, static_cast<int64_t>(spf * frames)), n - off);
  io::Audio slice;
  slice.sample_rate = audio.sample_rate;
  if (end > off) slice.samples.assign(audio.samples.begin() + off, audio.samples.begin() + end);
  return io::DetectOnsetTimes(slice);
}

json PositionsJson(const Eigen::MatrixXd& p) {
  json rows = json::array();
  for (Eigen::Index t = 0; t < p.rows(); ++t) {
    json row = json::array();
    for (Eigen::Index c = 0; c < p.cols(); ++c) row.push_back(p(t, c));
    rows.push_back(row);
  }
  return rows;
}

// The 7 links' pelvis-relative positions of a shard sample, by the robot's FK.
Eigen::MatrixXd RobotLinkPositions(const std::map<std::string, std::string>& members,
                                   const retarget::RobotDescription& robot) {
  const std::vector<double> p = io::ParseNpy(members.at("root_pos.npy"), "root_pos").ToDoubles();
  const std::vector<double> r = io::ParseNpy(members.at("root_quat.npy"), "root_quat").ToDoubles();
  const std::vector<double> q = io::ParseNpy(members.at("dof.npy"), "dof").ToDoubles();
  const retarget::RobotModel& model = robot.model;
  const int nq = model.num_q();
  const int T = static_cast<int>(p.size() / 3);
  EXPECT_EQ(q.size(), static_cast<size_t>(T * nq));
  retarget::RobotData<double> data(model);
  Eigen::MatrixXd rel(T, 3 * std::size(kRobotLinks));
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d p_WR(p[3 * t], p[3 * t + 1], p[3 * t + 2]);
    const Eigen::Quaterniond quat(r[4 * t + 3], r[4 * t], r[4 * t + 1], r[4 * t + 2]);  // xyzw
    Eigen::VectorXd q_t(nq);
    for (int j = 0; j < nq; ++j) q_t(j) = q[static_cast<size_t>(t * nq + j)];
    retarget::ForwardKinematics(model, p_WR, quat.normalized().toRotationMatrix(), q_t, &data);
    for (size_t i = 0; i < std::size(kRobotLinks); ++i) {
      const Eigen::Vector3d p_WL =
          retarget::FramePose(model, data, model.FrameIndex(kRobotLinks[i])).p;
      rel.block<1, 3>(t, 3 * i) = (p_WL - p_WR).transpose();
    }
  }
  return rel;
}

std::map<std::string, json> ManifestById(const fs::path& run) {
  std::map<std::string, json> rows;
  for (const std::string& line : testing::ReadLines(run / "manifest.jsonl")) {
    const json row = json::parse(line);
    rows[row["id"].get<std::string>()] = row;
  }
  return rows;
}

// eval.json without what may change between two evaluations of the same inputs.
json WithoutFps(json j) {
  for (json& v : j["variants"]) {
    v.erase("fps");
    v.erase("fps_source");
  }
  return j;
}

// eval.md with the last (frames/s) cell of every table row removed.
std::string WithoutFpsColumn(const std::string& md) {
  std::istringstream in(md);
  std::string line, out;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '|') {
      const size_t last = line.rfind('|', line.size() - 2);
      line = line.substr(0, last + 1);
    }
    out += line + "\n";
  }
  return out;
}

// ---- the evaluation end to end ---------------------------------------------------------------

TEST(EvalE2E, RunsTheVariantsAndWritesTheTable) {
  const fs::path corpus = testing::DemoCorpus(3, 6.0, 11);
  const io::Beat2Corpus listing = io::Beat2Corpus::Open(corpus.string());
  ASSERT_EQ(listing.sequences().size(), 3u);
  const std::string dropped_id = listing.sequences().back().id;
  ScratchDir dir("eval");
  fs::create_directories(dir / "variants");
  WriteTextFile(dir / "variants/ik_only.yaml", VariantJob("ik_only", kIkOnlyStages));
  WriteTextFile(dir / "variants/refine.yaml",
                VariantJob("refine",
                           "  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n"
                           "  - stage: drop_by_id\n    params: {pattern: \"" +
                               dropped_id +
                               "\"}\n  - stage: ik_init\n  - stage: ikeer_refine\n"
                               "    params:\n      iterations: 2\n      outer_iterations: 1\n"
                               "      losses:\n        - {loss: keypoints, weight: 1}\n"
                               "        - {loss: energy_envelope, weight: 0.01}\n"
                               "        - {loss: joint_limits, weight: 100}\n"
                               "  - stage: retarget_metrics\n",
                           std::string("plugins: [") + IKEER_TEST_STAGES_PLUGIN + "]\n"));
  WriteTextFile(dir / "eval.yaml", "name: test_eval\ncorpus:\n  path: " + corpus.string() +
                                       "\nvariants:\n  - variants/ik_only.yaml\n"
                                       "  - {job: variants/refine.yaml, label: refine_fast}\n"
                                       "output:\n  dir: out\nthreads: 2\n");
  const fs::path out = dir / "out";
  const testing::CommandResult first =
      RunIkeer("eval " + (dir / "eval.yaml").string() + " --progress none");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  std::cout << first.output;  // the runs' frames and seconds (never asserted on)

  const json eval = json::parse(ReadTextFile(out / "eval.json"));
  const std::vector<std::string> labels = {"ik_only", "refine_fast"};
  ASSERT_EQ(eval["variants"].size(), 2u) << eval.dump(1);

  // Which sequences: kept by both (the refine variant dropped one), from the manifests.
  std::vector<std::map<std::string, json>> manifests;
  for (const std::string& label : labels) {
    manifests.push_back(ManifestById(out / "variants" / label));
  }
  std::vector<std::string> common;
  int64_t frames = 0;
  for (const auto& [id, row] : manifests[0]) {
    if (manifests[1].count(id)) {
      common.push_back(id);
      frames += row["frames"].get<int64_t>();
    }
  }
  EXPECT_FALSE(manifests[1].count(dropped_id));
  ASSERT_EQ(common.size(), 2u) << "the demo corpus should keep all but the dropped sequence";
  EXPECT_EQ(eval["ids"].get<std::vector<std::string>>(), common);
  EXPECT_EQ(eval["sequences"], 2);
  EXPECT_EQ(eval["frames"], frames);
  EXPECT_EQ(eval["excluded"]["not_kept_by_all"], 1);

  // The robot in the test, for FK of the shard samples.
  const retarget::RobotDescription robot = retarget::LoadRobotDescription(RobotYaml());
  testing::StageHarness harness;
  std::map<std::string, Eigen::MatrixXd> human_links;  // by id
  std::map<std::string, std::vector<double>> onsets;   // by id
  for (const std::string& id : common) {
    curation::Sequence seq;
    for (const auto& ref : listing.sequences()) {
      if (ref.id == id) seq.ref = ref;
    }
    for (const char* stage : {"load", "human_fk"}) {
      ASSERT_EQ(harness.Make(stage)->Process(seq).decision, curation::Decision::kKeep);
    }
    const int T = seq.frames();
    Eigen::MatrixXd h(T, 3 * std::size(kHumanJoints));
    for (int t = 0; t < T; ++t) {
      for (size_t i = 0; i < std::size(kHumanJoints); ++i) {
        h.block<1, 3>(t, 3 * i) =
            (seq.human->position(t, kHumanJoints[i]) - seq.human->position(t, 0)).transpose();
      }
    }
    human_links[id] = h;
  }

  for (size_t v = 0; v < labels.size(); ++v) {
    SCOPED_TRACE(labels[v]);
    const json& row = eval["variants"][v];
    EXPECT_EQ(row["label"], labels[v]);
    for (const char* key : kNineKeys) {
      ASSERT_TRUE(row.contains(key)) << key;
      EXPECT_TRUE(row[key].is_number() || row[key].is_null()) << key;
      EXPECT_TRUE(row["units"].contains(key)) << key;
    }
    EXPECT_EQ(row["sequences"], 2);
    EXPECT_EQ(row["frames"], frames);
    EXPECT_EQ(row["fps_source"], "run");
    EXPECT_GT(row["fps"].get<double>(), 0.0);

    // Frame-weighted means of the per-sequence metrics over the common sequences.
    const std::map<std::string, std::string> per_sequence = {
        {"g_mpjpe", "g_mpjpe_m"},
        {"foot_contact_distance", "foot_contact_m"},
        {"skating_velocity", "skating_mps"},
        {"jerk", "jerk_mps3"},
        {"ncc", "ncc_robot"},
        {"joint_violation", "joint_violation_mean_rad"}};
    for (const auto& [key, metric] : per_sequence) {
      double sum = 0, weight = 0;
      for (const std::string& id : common) {
        const json& m = manifests[v].at(id)["metrics"]["retarget_metrics"][metric];
        if (!m.is_number()) continue;
        const double w = manifests[v].at(id)["frames"].get<double>();
        sum += m.get<double>() * w;
        weight += w;
      }
      if (weight == 0) {
        EXPECT_TRUE(row[key].is_null()) << key;
      } else {
        EXPECT_NEAR(row[key].get<double>(), sum / weight, 1e-12 * (1 + std::abs(sum / weight)))
            << key;
      }
    }

    // The feasibility table: frame-weighted durations, depths pooled over the penetrating
    // frames, maxima over the sequences (eval_table.h).
    for (const char* kind : {"ground", "self"}) {
      const std::string p = std::string("penetration_") + kind;
      double frames_sum = 0, pen_frames = 0, depth_sum = 0, largest = -1e300;
      for (const std::string& id : common) {
        const json& m = manifests[v].at(id)["metrics"]["retarget_metrics"];
        const double w = manifests[v].at(id)["frames"].get<double>();
        ASSERT_TRUE(m[p + "_frac"].is_number()) << p;
        frames_sum += w;
        pen_frames += m[p + "_frac"].get<double>() * w;
        if (m[p + "_frac"].get<double>() > 0) {
          depth_sum += m[p + "_depth_m"].get<double>() * m[p + "_frac"].get<double>() * w;
        }
        largest = std::max(largest, m[p + "_max_m"].get<double>());
      }
      EXPECT_NEAR(row[p + "_duration"].get<double>(), pen_frames / frames_sum, 1e-12) << p;
      if (pen_frames == 0) {
        EXPECT_TRUE(row[p + "_depth"].is_null()) << p;
      } else {
        EXPECT_NEAR(row[p + "_depth"].get<double>(), depth_sum / pen_frames, 1e-12) << p;
      }
      EXPECT_DOUBLE_EQ(row[p + "_max"].get<double>(), largest) << p;
      EXPECT_TRUE(row["units"].contains(p + "_duration"));
    }
    for (const char* key : {"sliding_duration", "contact_preservation", "zmp_margin_max"}) {
      ASSERT_TRUE(row.contains(key)) << key;
      EXPECT_TRUE(row[key].is_number()) << key;  // the demo speakers stand on both feet
    }
    EXPECT_GE(row["contact_preservation"].get<double>(), 0.0);
    EXPECT_LE(row["contact_preservation"].get<double>(), 1.0);

    // Align and diversity: numpy from the shard samples.
    const testing::SampleSet samples = testing::ReadAllSamples(out / "variants" / labels[v]);
    json input = {{"fps", 30.0}, {"samples", json::array()}};
    for (const std::string& id : common) {
      ASSERT_TRUE(samples.count(id)) << id;
      const auto& members = samples.at(id);
      const io::Audio audio = io::DecodeAudio(members.at("audio.wav"), id + ".audio.wav");
      const Eigen::MatrixXd rel = RobotLinkPositions(members, robot);
      onsets[id] = PaperOnsets(audio, static_cast<int>(rel.rows()));
      input["samples"].push_back({{"positions", PositionsJson(rel)}, {"onsets", onsets[id]}});
    }
    const auto [align, diversity] = CorpusAlignOracle(input);
    EXPECT_NEAR(row["align"].get<double>(), align, 1e-9);
    EXPECT_NEAR(row["diversity"].get<double>(), diversity, 1e-9);
  }

  // The human source: the code of record's corpus value from the stage's per-sequence
  // align_human (weights T − 120), and the like-for-like value by the same numpy oracle.
  {
    double sum = 0, weight = 0;
    for (const std::string& id : common) {
      const json& row = manifests[0].at(id);
      const double w = row["frames"].get<double>() - 120;
      sum += row["metrics"]["retarget_metrics"]["align_human"].get<double>() * w;
      weight += w;
    }
    EXPECT_NEAR(eval["human"]["align"].get<double>(), sum / weight, 1e-12);
    json input = {{"fps", 30.0}, {"samples", json::array()}};
    for (const std::string& id : common) {
      input["samples"].push_back(
          {{"positions", PositionsJson(human_links.at(id))}, {"onsets", onsets.at(id)}});
    }
    const auto [align, diversity] = CorpusAlignOracle(input);
    EXPECT_NEAR(eval["human"]["align_links"].get<double>(), align, 1e-9);
    EXPECT_NEAR(eval["human"]["diversity"].get<double>(), diversity, 1e-9);
  }

  // The Markdown table and the report's section.
  const std::string md = ReadTextFile(out / "eval.md");
  EXPECT_THAT(md, HasSubstr("| variant | G_MPJPE (m) ↓ | foot contact distance (m) ↓ | skating "
                            "velocity (m/s) ↓ | Align ↑ | NCC ↑ | jerk (m/s³) ↓ | joint "
                            "violation (rad) ↓ | diversity (m) ↑ | frames/s |"));
  EXPECT_THAT(md, HasSubstr("| ik_only | "));
  EXPECT_THAT(md, HasSubstr("| refine_fast | "));
  EXPECT_THAT(md, HasSubstr("| human source, code of record |"));
  EXPECT_THAT(md, HasSubstr("## Physical feasibility (OmniRetarget / holosoma)"));
  EXPECT_THAT(md, HasSubstr("| max self-penetration (m) ↓ |"));
  EXPECT_THAT(md, HasSubstr("`ikeer eval " + (dir / "eval.yaml").string() + "`"));
  const std::string html = ReadTextFile(out / "report.html");
  EXPECT_THAT(html, HasSubstr("<section id=\"eval\" class=\"extra\"><h2>Evaluation</h2>"));
  EXPECT_THAT(html, HasSubstr("<table id=\"eval-table\">"));
  for (const std::string& label : labels) {
    EXPECT_THAT(html, HasSubstr("<tr data-variant=\"" + label + "\">"));
    EXPECT_TRUE(fs::exists(out / "variants" / label / "report.html")) << label;
  }
  // Both numbers of a row are in its cells (as the table prints them, 4 significant digits).
  std::ostringstream g;
  g.precision(4);
  g << eval["variants"][0]["g_mpjpe"].get<double>();
  EXPECT_THAT(html, HasSubstr("<td class=\"num\">" + g.str() + "</td>"));

  // Again into the same folder: every run is complete, so nothing is redone and only the speed
  // (now from stats.json) may differ.
  const testing::CommandResult second =
      RunIkeer("eval " + (dir / "eval.yaml").string() + " --progress none");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const json again = json::parse(ReadTextFile(out / "eval.json"));
  EXPECT_EQ(WithoutFps(again), WithoutFps(eval));
  EXPECT_EQ(again["variants"][0]["fps_source"], "stats");
  EXPECT_EQ(WithoutFpsColumn(ReadTextFile(out / "eval.md")), WithoutFpsColumn(md));
  EXPECT_THAT(ReadTextFile(out / "eval.md"), HasSubstr(" * |"));  // stats-based fps marked
}

// ---- configuration errors: exit code 2, before any work ----------------------------------

class EvalConfigErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    corpus_ = testing::DemoCorpus(3, 6.0, 11);
    WriteTextFile(dir_ / "ok.yaml", VariantJob("ok", kIkOnlyStages));
  }
  testing::CommandResult Eval(const std::string& body) {
    WriteTextFile(dir_ / "eval.yaml",
                  "corpus:\n  path: " + corpus_.string() + "\n" + body + "output:\n  dir: out\n");
    return RunIkeer("eval " + (dir_ / "eval.yaml").string() + " --progress none");
  }
  ScratchDir dir_{"eval_errors"};
  fs::path corpus_;
};

TEST_F(EvalConfigErrors, UnknownKeyNamesFileLineAndKey) {
  const testing::CommandResult r = Eval("variants: [ok.yaml]\ncolour: red\n");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("eval.yaml:4: colour: unknown key"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(EvalConfigErrors, MissingVariantFileStopsBeforeTheFirstRun) {
  const testing::CommandResult r =
      Eval("variants:\n  - ok.yaml\n  - missing.yaml\n  - {job: ok.yaml}\n");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("eval.yaml:5: variants[1].job: job file not found"));
  EXPECT_THAT(r.output, HasSubstr("eval.yaml:6: variants[2].label: duplicate label 'ok'"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(EvalConfigErrors, EveryBadVariantJobIsReportedBeforeTheFirstRun) {
  WriteTextFile(dir_ / "typo.yaml", VariantJob("typo", "  - stage: load\n  - stage: human_fkk\n"));
  WriteTextFile(dir_ / "nometrics.yaml",
                VariantJob("nometrics", "  - stage: load\n  - stage: human_fk\n"));
  const testing::CommandResult r =
      Eval("variants:\n  - ok.yaml\n  - typo.yaml\n  - nometrics.yaml\n");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("typo.yaml:"));
  EXPECT_THAT(r.output, HasSubstr("unknown stage 'human_fkk'"));
  EXPECT_THAT(r.output, HasSubstr("variants[2]: job "));
  EXPECT_THAT(r.output, HasSubstr("has no retarget_metrics stage"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST(EvalConfig, LabelsAndTheCorpusThatReplacesEachJobs) {
  const fs::path corpus = testing::DemoCorpus(3, 6.0, 11);
  ScratchDir dir("eval_config");
  fs::create_directories(dir / "jobs");
  WriteTextFile(dir / "jobs/ik.yaml", VariantJob("ik", kIkOnlyStages));
  WriteTextFile(dir / "eval.yaml", "corpus:\n  path: " + corpus.string() +
                                       "\n  ids: [\"2_*\"]\nvariants:\n  - jobs/ik.yaml\n"
                                       "  - {job: jobs/ik.yaml, label: again}\n"
                                       "align_mode: corrected\n");
  const EvalConfig config = LoadEvalConfig((dir / "eval.yaml").string());
  EXPECT_EQ(config.name, "eval");
  ASSERT_EQ(config.variants.size(), 2u);
  EXPECT_EQ(config.variants[0].label, "ik");
  EXPECT_EQ(config.variants[1].label, "again");
  EXPECT_EQ(config.variants[1].line, 6);
  EXPECT_EQ(config.variants[0].job_file, (dir / "jobs/ik.yaml").lexically_normal().string());
  EXPECT_EQ(config.align_mode, retarget::BeatMode::kCorrected);
  EXPECT_TRUE(config.out_dir.empty());

  // The overrides replace the job's whole corpus section (its splits: [val] included).
  StageRegistry registry;
  RegisterBuiltinStages(&registry);
  const JobConfig job =
      LoadJobConfig(config.variants[0].job_file, CorpusOverrides(config.corpus), registry);
  EXPECT_EQ(job.corpus.path, corpus.lexically_normal().string());
  EXPECT_TRUE(job.corpus.splits.empty());
  EXPECT_EQ(job.corpus.ids, std::vector<std::string>{"2_*"});

  WriteTextFile(dir / "bad.yaml", "corpus: {path: " + corpus.string() +
                                      "}\nvariants: []\nthreads: -1\nalign_mode: sloppy\n");
  try {
    LoadEvalConfig((dir / "bad.yaml").string());
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    std::set<std::string> keys;
    for (const Diagnostic& d : e.diagnostics()) keys.insert(d.key);
    EXPECT_EQ(keys, (std::set<std::string>{"variants", "threads", "align_mode"})) << e.what();
  }
}

}  // namespace
}  // namespace ikeer::curation
