// `ikeer make-demo-corpus`, run as a user runs it (the executable, in scratch folders).
//
// Oracles: numpy (Debian's python3) loads every .npz and must see exactly BEAT2's keys, dtypes
// and shapes, and must fail on the truncated one; a hand-written RIFF parser in Python reads the
// WAV headers; file bytes compared between runs; properties of the motion measured with the
// project's BEAT2 reader, human FK and audio features (tested on their own elsewhere): feet on
// the floor and not sliding on clean sequences, wrist speed correlated with the audio energy
// (and much less with another sequence's audio), and every defect visible in the data exactly
// where defects.json says.
//
// Why one file of ~540 lines: one generated corpus (the fixture, made once) that every case
// reads back from its own side.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/audio.h"
#include "io/audio_features.h"
#include "io/beat2_corpus.h"
#include "io/error.h"
#include "io/npz.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using ::ikeer::testing::IkeerBinary;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunCommand;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;
using json = nlohmann::json;
namespace sj = retarget::smplx_joint;

// 12 sequences with 2/3 defective: every one of the 8 kinds once, 4 clean. 8 s keeps it quick.
constexpr const char* kCorpusArgs = " --sequences 12 --seconds 8 --defect-fraction 0.67";
constexpr int kFrames = 240;
const std::vector<std::string> kVocabulary = {
    "floating",      "ground_penetration", "twisted_limb",  "nan_frames",
    "root_teleport", "truncated_npz",      "missing_audio", "length_mismatch"};

testing::CommandResult MakeCorpus(const fs::path& out, const std::string& extra) {
  return RunCommand(IkeerBinary().string() + " make-demo-corpus --out " + out.string() + extra);
}

std::map<std::string, std::string> AllFiles(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) {
      files[fs::relative(e.path(), root).string()] = ReadTextFile(e.path());
    }
  }
  return files;
}

class DemoCorpusTest : public ::testing::Test {
 protected:
  // One corpus per test process (ctest runs every TEST in its own process); the determinism
  // tests make their second one themselves.
  static void SetUpTestSuite() {
    dirs_ = new ScratchDir("demo-corpus");
    const testing::CommandResult r = MakeCorpus(Root(), std::string(kCorpusArgs) + " --seed 5");
    output_ = r.output;
    exit_code_ = r.exit_code;
  }
  static void TearDownTestSuite() {
    delete dirs_;
    dirs_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(exit_code_, 0) << output_; }

  static fs::path Root() { return dirs_->path() / "a"; }
  static json Truth() { return json::parse(ReadTextFile(Root() / "defects.json")); }
  static std::vector<json> Entries(const std::string& defect) {
    std::vector<json> out;
    const json truth = Truth();  // a named copy: the loop must not outlive a temporary
    for (const json& e : truth["sequences"]) {
      if (e["defect"] == defect) out.push_back(e);
    }
    return out;
  }
  static json Only(const std::string& defect) {
    const std::vector<json> e = Entries(defect);
    EXPECT_EQ(e.size(), 1u) << defect;
    return e.empty() ? json() : e[0];
  }
  static fs::path NpzPath(const json& e) {
    return Root() / "smplxflame_30" / (e["id"].get<std::string>() + ".npz");
  }
  static fs::path WavPath(const json& e) {
    return Root() / "wave16k" / (e["id"].get<std::string>() + ".wav");
  }

  static ScratchDir* dirs_;
  static std::string output_;
  static int exit_code_;
};

ScratchDir* DemoCorpusTest::dirs_ = nullptr;
std::string DemoCorpusTest::output_;
int DemoCorpusTest::exit_code_ = -1;

// Lowest foot joint height per frame (robot Z = SMPL-X Y), and horizontal foot speeds.
struct FootTrack {
  std::vector<double> lowest;     // per frame
  std::vector<double> max_speed;  // per frame (from frame 1), max over the 4 foot joints, m/s
};
FootTrack Feet(const io::SmplxMotion& m) {
  const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(
      m, retarget::SmplxSkeleton::Neutral(), retarget::HumanFkOptions::BodyOnly());
  FootTrack f;
  const int feet[] = {sj::kLeftAnkle, sj::kRightAnkle, sj::kLeftFoot, sj::kRightFoot};
  for (int t = 0; t < kp.num_frames(); ++t) {
    double lowest = 1e9, speed = 0.0;
    for (int j : feet) {
      lowest = std::min(lowest, kp.position(t, j).z());
      if (t > 0) {
        const Eigen::Vector3d d = kp.position(t, j) - kp.position(t - 1, j);
        speed = std::max(speed, std::hypot(d.x(), d.y()) * m.fps);
      }
    }
    f.lowest.push_back(lowest);
    if (t > 0) f.max_speed.push_back(speed);
  }
  return f;
}

// NCC of z-normalised signals (metrics.md).
double Ncc(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd za = a.array() - a.mean(), zb = b.array() - b.mean();
  return (za * zb).mean() / std::sqrt(za.square().mean() * zb.square().mean());
}

// E_m of the wrists: ‖(m_{t+1} − m_{t−1}) / 2Δt‖ over both wrists (one-sided at the ends).
Eigen::VectorXd WristEnergy(const io::SmplxMotion& m) {
  const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(
      m, retarget::SmplxSkeleton::Neutral(), retarget::HumanFkOptions::BodyOnly());
  const int T = kp.num_frames();
  Eigen::VectorXd e(T);
  for (int t = 0; t < T; ++t) {
    const int a = std::max(0, t - 1), b = std::min(T - 1, t + 1);
    double sq = 0.0;
    for (int j : {sj::kLeftWrist, sj::kRightWrist}) {
      sq += ((kp.position(b, j) - kp.position(a, j)) * m.fps / (b - a)).squaredNorm();
    }
    e[t] = std::sqrt(sq);
  }
  return e;
}

// ------------------------------------------------------------------------------ determinism

TEST_F(DemoCorpusTest, SameSeedGivesByteIdenticalFiles) {
  const fs::path again = dirs_->path() / "again";
  const testing::CommandResult r = MakeCorpus(again, std::string(kCorpusArgs) + " --seed 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = AllFiles(Root()), b = AllFiles(again);
  ASSERT_GT(a.size(), 20u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [path, bytes] : a) {
    ASSERT_TRUE(b.count(path)) << path;
    EXPECT_TRUE(bytes == b.at(path)) << path << " differs between two runs with the same seed";
  }
}

TEST_F(DemoCorpusTest, DifferentSeedGivesDifferentCorpus) {
  const fs::path other = dirs_->path() / "other";
  const testing::CommandResult r = MakeCorpus(other, std::string(kCorpusArgs) + " --seed 6");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = AllFiles(Root()), c = AllFiles(other);
  EXPECT_NE(a.at("defects.json"), c.at("defects.json"));
  int same = 0;
  for (const auto& [path, bytes] : a) {
    if (path.rfind("smplxflame_30/", 0) == 0 && c.count(path) && c.at(path) == bytes) ++same;
  }
  EXPECT_EQ(same, 0);
}

TEST_F(DemoCorpusTest, PrintsASummary) {
  const std::string& out = output_;
  EXPECT_THAT(out, HasSubstr(Root().string()));
  EXPECT_THAT(out, HasSubstr("4 clean, 8 defective"));
  EXPECT_THAT(out, HasSubstr("12 .npz"));
  EXPECT_THAT(out, HasSubstr("11 .wav"));
}

// ----------------------------------------------------------------------------- the format

TEST_F(DemoCorpusTest, NumpyLoadsEveryNpzWithBeat2KeysDtypesAndShapes) {
  const std::string script = R"PY(
import json, sys, zipfile
import numpy as np
root = sys.argv[1]
truth = json.load(open(root + '/defects.json'))
want = {'betas': ('<f4', (300,)), 'poses': ('<f4', None), 'expressions': ('<f8', None),
        'trans': ('<f8', None), 'model': ('<U9', ()), 'gender': ('<U7', ()),
        'mocap_frame_rate': ('<i4', ())}
loaded = 0
for s in truth['sequences']:
    path = root + '/smplxflame_30/' + s['id'] + '.npz'
    if s['defect'] == 'truncated_npz':
        try:
            np.load(path, allow_pickle=False)['poses']
        except Exception as e:
            print('truncated fails:', type(e).__name__)
            continue
        sys.exit('truncated file loaded: ' + path)
    assert zipfile.ZipFile(path).namelist() == [k + '.npy' for k in want], path  # np.savez order
    d = np.load(path, allow_pickle=False)
    assert sorted(d.files) == sorted(want), (path, d.files)
    T = s['frames']
    shapes = {'poses': (T, 165), 'expressions': (T, 100), 'trans': (T, 3)}
    for k, (dt, shape) in want.items():
        a = d[k]
        assert a.dtype.str == dt, (path, k, a.dtype.str)
        assert a.shape == (shape if shape is not None else shapes[k]), (path, k, a.shape)
    assert str(d['model']) == 'smplx2020' and str(d['gender']) == 'neutral', path
    assert int(d['mocap_frame_rate']) == 30, path
    assert not np.any(d['betas']), path
    if s['defect'] != 'nan_frames':
        assert np.all(np.isfinite(d['poses'])) and np.all(np.isfinite(d['trans'])), path
    loaded += 1
print('loaded', loaded)
)PY";
  const testing::CommandResult r = RunPython(script, Root().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("loaded 11"));
  EXPECT_THAT(r.output, HasSubstr("truncated fails:"));
}

TEST_F(DemoCorpusTest, WavFilesAreFloat32Mono16kAndSlightlyLongerThanTheMotion) {
  const std::string script = R"PY(
import json, struct, sys
root = sys.argv[1]
truth = json.load(open(root + '/defects.json'))
for s in truth['sequences']:
    path = root + '/wave16k/' + s['id'] + '.wav'
    if s['defect'] == 'missing_audio':
        try:
            open(path, 'rb')
        except FileNotFoundError:
            print('missing ok'); continue
        sys.exit('wav exists: ' + path)
    b = open(path, 'rb').read()
    assert b[0:4] == b'RIFF' and b[8:12] == b'WAVE', path
    assert struct.unpack('<I', b[4:8])[0] == len(b) - 8, path
    i, fmt, n = 12, None, None
    while i + 8 <= len(b):
        cid, size = b[i:i+4], struct.unpack('<I', b[i+4:i+8])[0]
        if cid == b'fmt ': fmt = struct.unpack('<HHIIHH', b[i+8:i+24])
        if cid == b'data': n = size // 4
        i += 8 + size + (size & 1)
    assert fmt == (3, 1, 16000, 64000, 4, 32), (path, fmt)
    seconds = n / 16000.0
    assert abs(seconds - s['audio_seconds']) < 1e-9, (path, seconds, s['audio_seconds'])
    extra = seconds - s['motion_seconds']
    if s['defect'] == 'length_mismatch':
        assert seconds < 0.5 * s['motion_seconds'], (path, seconds)
    else:
        assert 0.2 - 1e-9 <= extra <= 0.6 + 1e-9, (path, extra)
    print('ok', s['id'])
)PY";
  const testing::CommandResult r = RunPython(script, Root().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing ok"));
}

TEST_F(DemoCorpusTest, SplitFileAndIdsFollowBeat2) {
  const std::string csv = ReadTextFile(Root() / "train_test_split.csv");
  std::istringstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "id,type");
  std::map<std::string, std::string> split;
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    EXPECT_TRUE(split.emplace(line.substr(0, comma), line.substr(comma + 1)).second) << line;
  }
  std::map<std::string, int> per_type;
  std::set<std::string> emotions;
  const std::set<std::string> names = {"1_wayne",   "2_scott", "3_solomon", "4_lawrence",
                                       "5_stewart", "6_carla", "7_sophie",  "9_miranda"};
  for (const auto& [id, type] : split) {
    ++per_type[type];
    EXPECT_TRUE(type == "train" || type == "val" || type == "test") << type;
    io::SequenceRef ref;
    ASSERT_TRUE(io::ParseBeat2Id(id, &ref)) << id;
    EXPECT_EQ(ref.TagInt("kind"), 0) << id;
    EXPECT_EQ(ref.TagInt("index_start"), ref.TagInt("index_end")) << id;
    EXPECT_GE(ref.TagInt("index_start"), 1);
    EXPECT_LE(ref.TagInt("index_start"), 118);
    EXPECT_TRUE(names.count(std::to_string(ref.TagInt("speaker_id")) + "_" + ref.Tag("speaker")))
        << id;
    emotions.insert(ref.Tag("emotion"));
  }
  EXPECT_EQ(split.size(), 12u);
  EXPECT_GT(per_type["train"], per_type["val"] + per_type["test"]);
  EXPECT_GE(per_type["val"], 1);
  EXPECT_GE(per_type["test"], 1);
  EXPECT_GE(emotions.size(), 2u);

  // The project's corpus reader sees the same folder the same way.
  const io::Beat2Corpus corpus = io::Beat2Corpus::Open(Root().string());
  ASSERT_EQ(corpus.sequences().size(), 12u);
  for (const io::SequenceRef& ref : corpus.sequences()) EXPECT_EQ(ref.split, split[ref.id]);
  EXPECT_TRUE(corpus.missing_motion_ids().empty());
}

TEST_F(DemoCorpusTest, DefectsJsonListsEverySequenceWithTheDocumentedVocabulary) {
  const json truth = Truth();
  EXPECT_EQ(truth["defect_kinds"].get<std::vector<std::string>>(), kVocabulary);
  EXPECT_EQ(truth["floor_height_m"].get<double>(), 0.0);
  std::set<std::string> listed;
  std::map<std::string, int> kinds;
  for (const json& e : truth["sequences"]) {
    listed.insert(e["id"].get<std::string>());
    const std::string d = e["defect"];
    ++kinds[d];
    if (d == "clean") continue;
    EXPECT_TRUE(std::find(kVocabulary.begin(), kVocabulary.end(), d) != kVocabulary.end()) << d;
    for (const char* key : {"frame_start", "frame_end", "time_start_s", "time_end_s", "magnitude",
                            "magnitude_unit", "detail"}) {
      EXPECT_TRUE(e.contains(key)) << e["id"] << " lacks " << key;
    }
    EXPECT_LT(e["frame_start"].get<int>(), e["frame_end"].get<int>()) << e["id"];
    EXPECT_LE(e["frame_end"].get<int>(), kFrames) << e["id"];
    EXPECT_DOUBLE_EQ(e["time_start_s"].get<double>(), e["frame_start"].get<int>() / 30.0);
  }
  std::set<std::string> files;
  for (const auto& f : fs::directory_iterator(Root() / "smplxflame_30")) {
    files.insert(f.path().stem().string());
  }
  EXPECT_EQ(listed, files);
  EXPECT_EQ(kinds["clean"], 4);
  for (const std::string& k : kVocabulary) EXPECT_EQ(kinds[k], 1) << k;  // spread evenly
  EXPECT_EQ(truth["counts"]["clean"].get<int>(), 4);
}

// ----------------------------------------------------------------- the clean motion

TEST_F(DemoCorpusTest, CleanSequencesStandOnTheFloorWithoutSliding) {
  const std::vector<json> clean = Entries("clean");
  ASSERT_EQ(clean.size(), 4u);
  for (const json& e : clean) {
    const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
    ASSERT_EQ(m.frames(), kFrames);
    EXPECT_EQ(m.fps, 30.0);
    const FootTrack f = Feet(m);
    // float32 poses: the floor holds to a fraction of a millimetre.
    for (double h : f.lowest) ASSERT_NEAR(h, 0.0, 5e-4) << e["id"];
    // BEAT2's contact test (EMAGE): < 1 cm per frame; these feet are planted far better.
    const double fastest = *std::max_element(f.max_speed.begin(), f.max_speed.end());
    EXPECT_LT(fastest, 0.01) << e["id"] << " (m/s)";
    for (int t = 0; t < m.frames(); ++t) {
      ASSERT_GE(m.trans(t, 1), 1.1) << e["id"];
      ASSERT_LE(m.trans(t, 1), 1.35) << e["id"];
    }
    // The arms hang by the sides, not in SMPL-X's T-pose (wrists 0.67 m out at shoulder
    // height): wrists near the body sideways, on average well below the shoulders.
    const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(
        m, retarget::SmplxSkeleton::Neutral(), retarget::HumanFkOptions::BodyOnly());
    double drop = 0.0;
    for (int t = 0; t < m.frames(); ++t) {
      for (auto [wrist, shoulder] : {std::pair{sj::kLeftWrist, sj::kLeftShoulder},
                                     std::pair{sj::kRightWrist, sj::kRightShoulder}}) {
        const double lateral =
            std::abs(kp.position(t, wrist).y() - kp.position(t, sj::kPelvis).y());
        ASSERT_LT(lateral, 0.4) << e["id"] << " frame " << t;
        drop += (kp.position(t, shoulder).z() - kp.position(t, wrist).z()) / (2 * m.frames());
      }
    }
    EXPECT_GT(drop, 0.3) << e["id"];
  }
}

TEST_F(DemoCorpusTest, CleanWristSpeedFollowsItsOwnAudioEnergy) {
  const std::vector<json> clean = Entries("clean");
  ASSERT_EQ(clean.size(), 4u);
  std::vector<Eigen::VectorXd> motion, audio;
  for (const json& e : clean) {
    const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
    const io::Audio a = io::Beat2Corpus::LoadAudio(WavPath(e).string());
    motion.push_back(WristEnergy(m));
    audio.push_back(io::EnergyEnvelope(io::MelPowerAtFrames(a, m.frames(), m.fps)));
  }
  double matched = 0.0, mismatched = 0.0;
  const int n = static_cast<int>(clean.size());
  for (int i = 0; i < n; ++i) {
    const double ncc = Ncc(motion[i], audio[i]);
    std::printf("  %s: NCC(wrist speed, E_a) = %.3f (generator says %.3f)\n",
                clean[i]["id"].get<std::string>().c_str(), ncc,
                clean[i]["ncc_wrist_speed_vs_audio_energy"].get<double>());
    EXPECT_GT(ncc, 0.25) << clean[i]["id"];
    EXPECT_NEAR(ncc, clean[i]["ncc_wrist_speed_vs_audio_energy"].get<double>(), 0.02);
    matched += ncc / n;
    mismatched += Ncc(motion[i], audio[(i + 1) % n]) / n;
  }
  std::printf("  mean NCC matched %.3f, with another sequence's audio %.3f\n", matched, mismatched);
  EXPECT_GT(matched, mismatched + 0.2);
}

// ------------------------------------------------------------------- the defects, in data

TEST_F(DemoCorpusTest, FloatingAndPenetrationMoveTheFeetAsListed) {
  for (const std::string kind : {"floating", "ground_penetration"}) {
    const json e = Only(kind);
    const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
    const FootTrack f = Feet(m);
    const int s = e["frame_start"], end = e["frame_end"];
    const double mag = e["magnitude"];
    const double sign = kind == "floating" ? 1.0 : -1.0;
    for (int t = s; t < end; ++t) ASSERT_NEAR(f.lowest[t], sign * mag, 1e-3) << kind << " " << t;
    for (int t = 0; t < s - 15; ++t) ASSERT_NEAR(f.lowest[t], 0.0, 1e-3) << kind << " " << t;
    for (int t = end + 15; t < m.frames(); ++t) ASSERT_NEAR(f.lowest[t], 0.0, 1e-3) << kind;
    if (kind == "floating") {
      EXPECT_GT(mag, 0.25);
      EXPECT_GT((end - s) / 30.0, 1.5);
    } else {
      EXPECT_GT(mag, 0.1);
    }
  }
}

TEST_F(DemoCorpusTest, NanFramesAndTeleportAreWhereListed) {
  {
    const json e = Only("nan_frames");
    const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
    const int s = e["frame_start"], end = e["frame_end"];
    for (int t = 0; t < m.frames(); ++t) {
      const bool nan = !m.poses.row(t).allFinite() || !m.trans.row(t).allFinite();
      EXPECT_EQ(nan, t >= s && t < end) << "frame " << t;
    }
  }
  {
    const json e = Only("root_teleport");
    const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
    const int s = e["frame_start"], end = e["frame_end"];
    const double mag = e["magnitude"];
    EXPECT_GT(mag, 1.0);
    for (int t = 1; t < m.frames(); ++t) {
      const double jump = (m.trans.row(t) - m.trans.row(t - 1)).norm();
      if (t == s || t == end) {
        EXPECT_NEAR(jump, mag, 0.01) << t;
      } else {
        EXPECT_LT(jump, 0.05) << t;
      }
    }
  }
}

TEST_F(DemoCorpusTest, TwistedLimbBendsTheJointTheWrongWay) {
  const json e = Only("twisted_limb");
  ASSERT_EQ(e["limb"], "elbow_backwards");  // the first twisted_limb of a corpus
  const io::SmplxMotion m = io::Beat2Corpus::LoadMotion(NpzPath(e).string());
  const std::string detail = e["detail"];
  const bool left = detail.rfind("left", 0) == 0;
  const int col = 3 * (left ? sj::kLeftElbow : sj::kRightElbow) + 1;
  // SMPL-X elbows flex about their local y axis: negative on the left, positive on the right
  // (forearm towards +Z from the T-pose). The defect flips that sign.
  const double flex = left ? -1.0 : 1.0;
  const int s = e["frame_start"], end = e["frame_end"];
  for (int t = 0; t < m.frames(); ++t) {
    const double y = m.poses(t, col);
    if (t >= s && t < end) {
      ASSERT_NEAR(-flex * y, e["magnitude"].get<double>(), 1e-5) << t;
    } else if (t < s - 6 || t >= end + 6) {
      ASSERT_GT(flex * y, 0.1) << t;
    }
  }
}

TEST_F(DemoCorpusTest, FileLevelDefectsAreOnDisk) {
  {
    const json e = Only("truncated_npz");
    EXPECT_THROW(io::NpzFile::Read(NpzPath(e).string()), Error);
    const std::string bytes = ReadTextFile(NpzPath(e));
    const std::string full = ReadTextFile(NpzPath(Only("missing_audio")));  // same T, intact
    EXPECT_NEAR(static_cast<double>(bytes.size()) / full.size(), e["magnitude"].get<double>(),
                1e-4);
  }
  EXPECT_FALSE(fs::exists(WavPath(Only("missing_audio"))));
  {
    const json e = Only("length_mismatch");
    const io::Audio a = io::Beat2Corpus::LoadAudio(WavPath(e).string());
    const double ratio = a.duration_s() / (kFrames / 30.0);
    EXPECT_LT(ratio, 0.5);
    EXPECT_NEAR(ratio, e["magnitude"].get<double>(), 1e-9);
    EXPECT_EQ(e["frame_start"].get<int>(), static_cast<int>(std::ceil(a.duration_s() * 30.0)));
  }
}

// ---------------------------------------------------------------------- the command line

TEST(DemoCorpusCliTest, RejectsBadArgumentsAndRefusesToOverwrite) {
  ScratchDir dir("demo-corpus-cli");
  const std::string bin = IkeerBinary().string() + " make-demo-corpus";
  EXPECT_EQ(RunCommand(bin).exit_code, 2);  // --out is required
  testing::CommandResult r = RunCommand(bin + " --out " + (dir / "x").string() + " --seconds 2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--seconds"));
  r = RunCommand(bin + " --out " + (dir / "x").string() + " --defect-fraction 1.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;

  const fs::path out = dir / "corpus";
  const std::string small = " --sequences 3 --seconds 6 --defect-fraction 0.34";
  r = RunCommand(bin + " --out " + out.string() + small + " --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  WriteTextFile(out / "notes.txt", "mine");
  WriteTextFile(out / "wave16k" / "stale.wav", "old");
  r = RunCommand(bin + " --out " + out.string() + small + " --seed 2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--force"));
  r = RunCommand(bin + " --out " + out.string() + small + " --seed 2 --force");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "notes.txt"));  // not ours: kept
  EXPECT_FALSE(fs::exists(out / "wave16k" / "stale.wav"));
  const json truth = json::parse(ReadTextFile(out / "defects.json"));
  EXPECT_EQ(truth["seed"].get<int>(), 2);
  EXPECT_EQ(truth["sequences"].size(), 3u);
}

}  // namespace
}  // namespace ikeer
