// The BEAT2 beat-consistency metric (retarget/metrics/align_bc.h). Oracles: a numpy
// re-implementation of the code of record (`alignment.load_pose`, `GAHR`, `calculate_align`,
// with scipy's argrelextrema(np.less, order=7, mode='clip') written out in numpy) on synthetic
// motion and onsets; hand-derived beats and scores on a motion built so that the paper and the
// corrected threshold disagree; hand-derived audio windows; properties (translation invariance).
//
// Why one file of ~590 lines: every case is judged by the one numpy re-implementation of the
// code of record below (~100 lines), shared by all of them.
#include "retarget/metrics/align_bc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "io/onsets.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// The code of record in numpy (metric.py, class `alignment`), written from its source:
// argv: positions.txt (T, 3J) mmae.txt (J) onsets.txt fps mask sigma.
// Prints, per mode ("paper", "corrected"): one line "beats <mode> <j> k0 k1 ..." per joint
// (window indices) and "bc <mode> <value>".
constexpr char kAlignOracle[] = R"py(
import sys
import numpy as np

def argrelmin_clip(data, order):
    # scipy.signal._peak_finding._boolrelextrema with np.less, mode='clip', axis 0.
    datalen = data.shape[0]
    locs = np.arange(0, datalen)
    results = np.ones(data.shape, dtype=bool)
    main = data.take(locs, mode='clip')
    for shift in range(1, order + 1):
        plus = data.take(locs + shift, mode='clip')
        minus = data.take(locs - shift, mode='clip')
        results &= np.less(main, plus)
        results &= np.less(main, minus)
        if not results.any():
            break
    return np.nonzero(results)[0]

def load_pose(data_each_file, t_start, t_end, pose_fps, mmae, mode, threshold=0.3, order=7):
    joints = data_each_file.transpose(1, 0)
    dt = 1 / pose_fps
    init_vel = (joints[:, 1:2] - joints[:, :1]) / dt
    middle_vel = (joints[:, 2:] - joints[:, 0:-2]) / (2 * dt)
    final_vel = (joints[:, -1:] - joints[:, -2:-1]) / dt
    vel = np.concatenate([init_vel, middle_vel, final_vel], 1).transpose(1, 0).reshape(
        data_each_file.shape[0], -1, 3)
    vel = np.linalg.norm(vel, axis=2) / mmae
    beat_vel_all = []
    for i in range(vel.shape[1]):
        vel_mask = np.where(vel[:, i] > threshold)
        beat_vel = argrelmin_clip(vel[t_start:t_end, i], order)
        offset = 0 if mode == 'paper' else t_start
        beat_vel_all.append(np.array([j for j in beat_vel if (j + offset) in vel_mask[0]]))
    return beat_vel_all

def GAHR(a, b, sigma):
    dis_all_b2a = 0
    for b_each in b:
        l2_min = np.inf
        for a_each in a:
            l2_dis = abs(a_each - b_each)
            if l2_dis < l2_min:
                l2_min = l2_dis
        dis_all_b2a += np.exp(-(l2_min ** 2) / (2 * sigma ** 2))
    dis_all_b2a /= len(b)
    return dis_all_b2a

P = np.loadtxt(sys.argv[1], ndmin=2)
mmae = np.atleast_1d(np.loadtxt(sys.argv[2]))
onsets = np.atleast_1d(np.loadtxt(sys.argv[3]))
fps, mask, sigma = float(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
T = P.shape[0]
for mode in ('paper', 'corrected'):
    beats = load_pose(P, mask, T - mask, fps, mmae, mode)
    for j, b in enumerate(beats):
        print('beats', mode, j, ' '.join(str(int(k)) for k in b))
    scores = [GAHR(b / fps, onsets, sigma) for b in beats]
    print('bc', mode, repr(float(sum(scores) / len(scores))))
)py";

struct OracleOutput {
  std::vector<std::vector<int>> beats[2];  // [paper, corrected][joint] window indices
  double bc[2] = {0.0, 0.0};
};

void WriteMatrix(const std::filesystem::path& path, const Eigen::MatrixXd& m) {
  std::ofstream out(path);
  out.precision(17);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out << (c ? " " : "") << m(r, c);
    out << "\n";
  }
}

void WriteVector(const std::filesystem::path& path, const std::vector<double>& v) {
  std::ofstream out(path);
  out.precision(17);
  for (const double x : v) out << x << "\n";
}

OracleOutput RunAlignOracle(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mmae,
                            const std::vector<double>& onsets, double fps, int mask) {
  ScratchDir dir("align_oracle");
  WriteMatrix(dir / "p.txt", positions);
  WriteVector(dir / "mmae.txt", std::vector<double>(mmae.data(), mmae.data() + mmae.size()));
  WriteVector(dir / "onsets.txt", onsets);
  std::ostringstream args;
  args << (dir / "p.txt").string() << " " << (dir / "mmae.txt").string() << " "
       << (dir / "onsets.txt").string() << " " << fps << " " << mask << " 0.3";
  const auto r = RunPython(kAlignOracle, args.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  OracleOutput out;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kind, mode;
    ls >> kind >> mode;
    const int m = mode == "paper" ? 0 : 1;
    if (kind == "beats") {
      int j;
      ls >> j;
      std::vector<int> ks;
      int k;
      while (ls >> k) ks.push_back(k);
      out.beats[m].push_back(ks);
    } else if (kind == "bc") {
      ls >> out.bc[m];
    }
  }
  return out;
}

// Joint trajectories with varied speed profiles: sums of random sinusoids on each axis plus a
// little noise; joint 0 is still for a stretch (ties at speed 0); joint 1 moves along x only on a
// 1/256 m grid (exactly repeated speeds: ties in both implementations alike).
Eigen::MatrixXd SyntheticMotion(int T, int J, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd P(T, 3 * J);
  for (int j = 0; j < J; ++j) {
    for (int c = 0; c < 3; ++c) {
      const double f1 = 0.2 + 1.3 * u(rng), f2 = 0.5 + 2.5 * u(rng);
      const double a1 = 0.02 + 0.05 * u(rng), a2 = 0.005 + 0.02 * u(rng);
      const double ph1 = 2 * kPi * u(rng), ph2 = 2 * kPi * u(rng);
      for (int t = 0; t < T; ++t) {
        const double s = t / 30.0;
        P(t, 3 * j + c) = a1 * std::sin(2 * kPi * f1 * s + ph1) +
                          a2 * std::sin(2 * kPi * f2 * s + ph2) + 2e-4 * g(rng);
      }
    }
  }
  for (int t = 100; t < 220 && t < T; ++t) P.block<1, 3>(t, 0) = P.block<1, 3>(99, 0);
  for (int t = 0; t < T; ++t) {
    P(t, 3) = std::round(256.0 * 0.05 * std::sin(2 * kPi * 0.7 * t / 30.0)) / 256.0;
    P(t, 4) = 0.0;
    P(t, 5) = 0.0;
  }
  return P;
}

std::vector<double> RandomOnsets(double duration_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> onsets;
  for (double t = 0.032 * 3; t < duration_s; t += 0.032 * (1 + std::floor(12 * u(rng)))) {
    onsets.push_back(t);
  }
  return onsets;
}

std::vector<int> ToFrames(const std::vector<double>& times_s, double fps) {
  std::vector<int> frames;
  for (const double t : times_s) frames.push_back(static_cast<int>(std::lround(t * fps)));
  return frames;
}

// ---------------------------------------------------------------- argrelextrema semantics

TEST(StrictLocalMinimaTest, HandCases) {
  const auto minima = [](std::vector<double> v, int order) {
    return StrictLocalMinima(Eigen::Map<Eigen::VectorXd>(v.data(), v.size()), order);
  };
  EXPECT_THAT(minima({3, 1, 3}, 1), ElementsAre(1));
  EXPECT_THAT(minima({1, 2, 3}, 1), ElementsAre());  // an end is compared with itself
  EXPECT_THAT(minima({3, 2, 1}, 1), ElementsAre());
  EXPECT_THAT(minima({2, 1, 1, 2}, 1), ElementsAre());                // ties are not strict minima
  EXPECT_THAT(minima({5, 4, 3, 2, 1, 0.5, 0.7}, 3), ElementsAre(5));  // clipped to the end
  EXPECT_THAT(minima({5, 0, 5, 5, 1, 5, 5, 5}, 2), ElementsAre(1, 4));
  EXPECT_THAT(minima({5, 0, 5, 1, 5}, 2), ElementsAre(1));  // 1 at index 3 sees the 0
  EXPECT_THAT(minima({3, NAN, 3, 1, 3}, 1), ElementsAre(3));
  EXPECT_THAT(minima({}, 7), ElementsAre());
  EXPECT_THAT(minima({1.0}, 7), ElementsAre());
  EXPECT_THAT([&] { minima({1, 0, 1}, 0); }, ::testing::ThrowsMessage<Error>(HasSubstr("order")));
}

TEST(StrictLocalMinimaTest, MatchesNumpyArgrelextremaClipOnRandomSignalsWithTies) {
  ScratchDir dir("argrel");
  std::mt19937_64 rng(123);
  std::uniform_int_distribution<int> level(0, 6);  // few levels: many ties and plateaus
  std::uniform_int_distribution<int> len(0, 60);
  std::ofstream out(dir / "signals.txt");
  std::vector<std::vector<double>> signals;
  for (int i = 0; i < 200; ++i) {
    std::vector<double> s(static_cast<size_t>(i < 10 ? i : len(rng)));
    for (double& x : s) x = level(rng);
    for (size_t k = 0; k < s.size(); ++k) out << (k ? " " : "") << s[k];
    out << "\n";
    signals.push_back(s);
  }
  out.close();
  const auto r = RunPython(R"py(
import sys, numpy as np
def argrelmin_clip(data, order):
    locs = np.arange(data.shape[0])
    results = np.ones(data.shape, dtype=bool)
    for shift in range(1, order + 1):
        results &= np.less(data, data.take(locs + shift, mode='clip'))
        results &= np.less(data, data.take(locs - shift, mode='clip'))
    return np.nonzero(results)[0]
for order in (1, 3, 7):
    for line in open(sys.argv[1]):
        x = np.array([float(v) for v in line.split()])
        print(' '.join(str(int(k)) for k in argrelmin_clip(x, order)))
)py",
                           (dir / "signals.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(r.output);
  std::string line;
  int checked = 0, with_minima = 0;
  for (const int order : {1, 3, 7}) {
    for (const std::vector<double>& s : signals) {
      ASSERT_TRUE(std::getline(in, line));
      std::istringstream ls(line);
      std::vector<int> expected;
      int k;
      while (ls >> k) expected.push_back(k);
      std::vector<double> copy = s;
      const std::vector<int> got =
          StrictLocalMinima(Eigen::Map<Eigen::VectorXd>(copy.data(), copy.size()), order);
      EXPECT_EQ(got, expected) << "order " << order << " signal " << line;
      ++checked;
      with_minima += !expected.empty();
    }
  }
  EXPECT_EQ(checked, 600);
  EXPECT_GT(with_minima, 100);  // the comparison is not vacuous
}

// ---------------------------------------------------------------- motion beats and BC

TEST(AlignOracleTest, BeatsAndScoreMatchTheCodeOfRecordInBothModes) {
  const double fps = 30.0;
  const int M = AlignMaskFrames(fps);
  ASSERT_EQ(M, 60);
  for (const uint64_t seed : {11u, 12u, 13u}) {
    const int T = 600 + 50 * static_cast<int>(seed - 11), J = 5;
    const Eigen::MatrixXd P = SyntheticMotion(T, J, seed);
    Eigen::VectorXd mmae(J);
    std::mt19937_64 rng(seed * 7);
    std::uniform_real_distribution<double> u(0.05, 0.3);
    for (int j = 0; j < J; ++j) mmae[j] = u(rng);
    const std::vector<double> onsets = RandomOnsets((T - 2 * M) / fps, seed * 13);

    const OracleOutput oracle = RunAlignOracle(P, mmae, onsets, fps, M);
    int total_beats[2] = {0, 0};
    for (const BeatMode mode : {BeatMode::kPaper, BeatMode::kCorrected}) {
      const int m = mode == BeatMode::kPaper ? 0 : 1;
      const std::vector<std::vector<double>> beats = MotionBeatTimes(P, mmae, fps, mode);
      ASSERT_EQ(beats.size(), static_cast<size_t>(J));
      ASSERT_EQ(oracle.beats[m].size(), static_cast<size_t>(J));
      for (int j = 0; j < J; ++j) {
        EXPECT_EQ(ToFrames(beats[j], fps), oracle.beats[m][j])
            << BeatModeName(mode) << " seed " << seed << " joint " << j;
        for (size_t b = 0; b < beats[j].size(); ++b) {
          EXPECT_DOUBLE_EQ(beats[j][b], oracle.beats[m][j][b] / fps);
        }
        total_beats[m] += static_cast<int>(beats[j].size());
      }
      EXPECT_NEAR(BeatConsistency(onsets, beats), oracle.bc[m], 1e-12)
          << BeatModeName(mode) << " seed " << seed;
    }
    EXPECT_GT(total_beats[0], 20) << "seed " << seed;  // not vacuous
    EXPECT_GT(total_beats[1], 20) << "seed " << seed;
  }
}

// x = 0 until frame 100, then A(t' + B sin ωt') with t' = t − 100, ω = 2π/30, A·fps = 1.5,
// B sin ω = 2/3: the central-difference speed is 1.5 (1 + (2/3) cos ωt') ∈ [0.5, 2.5] (mean
// speed 1), with strict minima 0.5 at t = 115 + 30n, i.e. window indices k = 55 + 30n. The paper
// threshold looks at s[k]: for k = 55 and 85 that is the still stretch (s = 0), so it drops
// them; the corrected threshold looks at s[k + 60] = 0.5 and keeps all eight.
Eigen::MatrixXd PaperCorrectedMotion(int T) {
  const double fps = 30.0, w = 2 * kPi / 30.0, A = 1.5 / fps, B = (2.0 / 3.0) / std::sin(w);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(T, 3);
  for (int t = 100; t < T; ++t) P(t, 0) = A * ((t - 100) + B * std::sin(w * (t - 100)));
  return P;
}

TEST(MotionBeatTest, PaperAndCorrectedThresholdsDisagreeWhereConstructed) {
  const Eigen::MatrixXd P = PaperCorrectedMotion(400);
  const Eigen::VectorXd mmae = Eigen::VectorXd::Ones(1);
  const auto paper = MotionBeatTimes(P, mmae, 30.0, BeatMode::kPaper);
  const auto corrected = MotionBeatTimes(P, mmae, 30.0, BeatMode::kCorrected);
  EXPECT_THAT(ToFrames(paper[0], 30.0), ElementsAre(115, 145, 175, 205, 235, 265));
  EXPECT_THAT(ToFrames(corrected[0], 30.0), ElementsAre(55, 85, 115, 145, 175, 205, 235, 265));

  // Onsets exactly on the two beats only the corrected mode keeps: corrected BC = 1; paper BC
  // sees its nearest beat (115/30 s) 2 s and 1 s away.
  const std::vector<double> onsets = {55 / 30.0, 85 / 30.0};
  const double s2 = 2 * 0.3 * 0.3;
  EXPECT_NEAR(BeatConsistency(onsets, corrected), 1.0, 1e-12);
  EXPECT_NEAR(BeatConsistency(onsets, paper), (std::exp(-4.0 / s2) + std::exp(-1.0 / s2)) / 2,
              1e-12);

  // And the numpy code of record agrees on the same motion.
  const OracleOutput oracle = RunAlignOracle(P, mmae, onsets, 30.0, 60);
  EXPECT_EQ(oracle.beats[0][0], ToFrames(paper[0], 30.0));
  EXPECT_EQ(oracle.beats[1][0], ToFrames(corrected[0], 30.0));
  EXPECT_NEAR(oracle.bc[0], BeatConsistency(onsets, paper), 1e-12);
  EXPECT_NEAR(oracle.bc[1], 1.0, 1e-12);
}

TEST(MotionBeatTest, ShortSequencesHaveNoBeatsAndBadInputThrows) {
  const Eigen::MatrixXd P = PaperCorrectedMotion(120);  // T = 2M: empty window
  const auto beats = MotionBeatTimes(P, Eigen::VectorXd::Ones(1), 30.0);
  ASSERT_EQ(beats.size(), 1u);
  EXPECT_TRUE(beats[0].empty());
  EXPECT_THAT([] { MotionBeatTimes(Eigen::MatrixXd::Zero(1, 3), Eigen::VectorXd::Ones(1), 30); },
              ::testing::ThrowsMessage<Error>(HasSubstr("at least 2 frames")));
  EXPECT_THAT([] { MotionBeatTimes(Eigen::MatrixXd::Zero(10, 4), Eigen::VectorXd::Ones(1), 30); },
              ::testing::ThrowsMessage<Error>(HasSubstr("3 columns per joint")));
  EXPECT_THAT([] { MotionBeatTimes(Eigen::MatrixXd::Zero(10, 6), Eigen::VectorXd::Ones(1), 30); },
              ::testing::ThrowsMessage<Error>(HasSubstr("mean_speed has 1 values for 2")));
  EXPECT_THAT([] { MotionBeatTimes(Eigen::MatrixXd::Zero(10, 3), Eigen::VectorXd::Zero(1), 30); },
              ::testing::ThrowsMessage<Error>(HasSubstr("mean_speed[0] must be positive")));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(10, 3);
  bad(4, 2) = NAN;
  EXPECT_THAT([&] { MotionBeatTimes(bad, Eigen::VectorXd::Ones(1), 30); },
              ::testing::ThrowsMessage<Error>(HasSubstr("frame 4, column 2")));
}

TEST(BeatConsistencyTest, HandValuesEmptyJointsAndNoOnsets) {
  const double s2 = 2 * 0.3 * 0.3;
  // One onset 0.3 s from the nearest beat: exp(−0.09 / 0.18) = exp(−½); another on a beat.
  EXPECT_NEAR(JointBeatConsistency({1.0, 2.0}, {0.7, 2.0, 5.0}), (std::exp(-0.5) + 1.0) / 2, 1e-15);
  // Unsorted beats are fine; the nearest is taken on either side.
  EXPECT_NEAR(JointBeatConsistency({1.0}, {1.5, 0.8}), std::exp(-0.04 / s2), 1e-15);
  // A joint without beats scores 0 and still counts in the mean over joints.
  EXPECT_NEAR(BeatConsistency({1.0, 2.0}, {{1.0, 2.0}, {}}), 0.5, 1e-15);
  EXPECT_TRUE(std::isnan(BeatConsistency({}, {{1.0}})));
  EXPECT_TRUE(std::isnan(JointBeatConsistency({}, {1.0})));
  EXPECT_THAT([] { BeatConsistency({1.0}, {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no joints")));
  EXPECT_THAT([] { BeatConsistency({1.0}, {{1.0}}, 0.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("sigma")));
}

// ---------------------------------------------------------------- audio window

TEST(AlignAudioWindowTest, HandDerivedWindows) {
  // The real BEAT2 file's shape: T = 1906, audio 0.56 s (8960 samples) longer than the motion.
  // Paper: cut = int(16000/30 · 1906) = 1016533; end = min(cut, N − 32000) = 993493.
  // Corrected: int(16000/30 · (1906 − 60)) = 984533.
  const int64_t N = 1016533 + 8960;
  AudioWindow w = AlignAudioWindow(N, 16000, 1906, 30.0, BeatMode::kPaper);
  EXPECT_EQ(w.begin, 32000);
  EXPECT_EQ(w.end, 993493);
  w = AlignAudioWindow(N, 16000, 1906, 30.0, BeatMode::kCorrected);
  EXPECT_EQ(w.begin, 32000);
  EXPECT_EQ(w.end, 984533);
  // Audio much longer than the motion: the paper's window runs to the motion's end.
  w = AlignAudioWindow(2000000, 16000, 900, 30.0, BeatMode::kPaper);
  EXPECT_EQ(w.end, 480000);
  EXPECT_EQ(AlignAudioWindow(2000000, 16000, 900, 30.0, BeatMode::kCorrected).end, 448000);
  // Audio shorter than the motion.
  EXPECT_EQ(AlignAudioWindow(470000, 16000, 900, 30.0, BeatMode::kPaper).end, 438000);
  EXPECT_EQ(AlignAudioWindow(470000, 16000, 900, 30.0, BeatMode::kCorrected).end, 448000);
  // Audio ending before the window starts, and a motion too short for a window: empty.
  w = AlignAudioWindow(20000, 16000, 900, 30.0, BeatMode::kPaper);
  EXPECT_EQ(w.size(), 0);
  EXPECT_EQ(AlignAudioWindow(200000, 16000, 100, 30.0, BeatMode::kCorrected).size(), 0);
  // Another audio rate: 44.1 kHz, offset int(60 · 1470) = 88200.
  w = AlignAudioWindow(10000000, 44100, 900, 30.0, BeatMode::kCorrected);
  EXPECT_EQ(w.begin, 88200);
  EXPECT_EQ(w.end, 1470 * 840);
}

// ---------------------------------------------------------------- human recipe

io::SmplxMotion GestureMotion(int T, bool translate) {
  io::SmplxMotion m;
  m.fps = 30.0;
  m.poses = Eigen::MatrixXd::Zero(T, 165);
  m.trans = Eigen::MatrixXd::Zero(T, 3);
  m.betas = Eigen::VectorXd::Zero(300);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Spine, neck, collars, shoulders, elbows, wrists and the root swing at their own rhythms.
  for (const int j : {0, 3, 6, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21}) {
    for (int c = 0; c < 3; ++c) {
      const double f = 0.3 + 1.5 * u(rng), a = (j == 0 ? 0.05 : 0.3) * u(rng),
                   ph = 2 * kPi * u(rng);
      for (int t = 0; t < T; ++t) {
        m.poses(t, 3 * j + c) = a * std::sin(2 * kPi * f * t / 30.0 + ph);
      }
    }
  }
  m.trans.col(1).setConstant(1.2);
  if (translate) {
    for (int t = 0; t < T; ++t) {
      m.trans(t, 0) = 0.3 * std::sin(t / 40.0);
      m.trans(t, 2) = 0.01 * t;
    }
  }
  return m;
}

// Decaying tone bursts at random gaps; exactly `num_samples` samples at 16 kHz.
io::Audio ClickAudio(size_t num_samples, uint64_t seed) {
  io::Audio a;
  a.sample_rate = 16000;
  a.samples.assign(num_samples, 0.0f);
  const double duration_s = num_samples / 16000.0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> gap(0.2, 0.7);
  for (double t = 0.1; t < duration_s - 0.05; t += gap(rng)) {
    const size_t s = static_cast<size_t>(t * 16000);
    for (size_t i = 0; i < 200 && s + i < a.samples.size(); ++i) {
      a.samples[s + i] = static_cast<float>(0.5 * std::exp(-0.02 * i) * std::sin(0.7 * i));
    }
  }
  return a;
}

TEST(HumanAlignTest, MatchesTheCodeOfRecordOnPelvisRelativeUpperBodyJoints) {
  const int T = 450;  // 15 s
  const HumanKeypoints kp = ComputeHumanKeypoints(GestureMotion(T, true), SmplxSkeleton::Neutral(),
                                                  HumanFkOptions::BodyOnly());
  const io::Audio audio = ClickAudio(240000 + 8960, 5);  // BEAT2-like: 0.56 s longer

  // The positions the code of record sees: SMPL-X joints with zero translation, i.e. relative
  // to the pelvis; its mean speeds (metrics.md's table, typed in again here).
  const std::vector<int> U = {3, 6, 9, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21};
  const Eigen::VectorXd mmae =
      (Eigen::VectorXd(13) << 0.08498276, 0.08740553, 0.08831158, 0.09609303, 0.0920161, 0.09240643,
       0.1032715, 0.1050297, 0.1037482, 0.1570949, 0.1602564, 0.2508906, 0.2696023)
          .finished();
  Eigen::MatrixXd P(T, 39);
  for (int t = 0; t < T; ++t) {
    for (size_t i = 0; i < U.size(); ++i) {
      P.block<1, 3>(t, 3 * static_cast<int>(i)) =
          (kp.position(t, U[i]) - kp.position(t, 0)).transpose();
    }
  }
  for (const BeatMode mode : {BeatMode::kPaper, BeatMode::kCorrected}) {
    const AlignResult r = HumanAlign(kp, audio, mode);
    const int m = mode == BeatMode::kPaper ? 0 : 1;
    // Hand-derived windows (see AlignAudioWindowTest): N = 240000 + 8960.
    EXPECT_EQ(r.audio_window.begin, 32000);
    EXPECT_EQ(r.audio_window.end, mode == BeatMode::kPaper ? 240000 + 8960 - 32000 : 208000);
    EXPECT_EQ(r.frames, T);
    EXPECT_EQ(r.weight_frames, T - 120);
    // The onsets of that slice (io/onsets.h has its own librosa oracle).
    io::Audio slice;
    slice.samples.assign(audio.samples.begin() + r.audio_window.begin,
                         audio.samples.begin() + r.audio_window.end);
    const std::vector<double> onsets = io::DetectOnsetTimes(slice);
    ASSERT_GT(onsets.size(), 10u);
    EXPECT_EQ(r.num_audio_onsets, static_cast<int>(onsets.size()));

    const OracleOutput oracle = RunAlignOracle(P, mmae, onsets, 30.0, 60);
    ASSERT_EQ(r.joint_beats.size(), 13u);
    int beats = 0;
    for (int j = 0; j < 13; ++j) {
      EXPECT_EQ(r.joint_beats[j], static_cast<int>(oracle.beats[m][j].size())) << j;
      beats += r.joint_beats[j];
    }
    EXPECT_GT(beats, 30);
    EXPECT_NEAR(r.bc, oracle.bc[m], 1e-12) << BeatModeName(mode);
    EXPECT_GT(r.bc, 0.0);
    EXPECT_LT(r.bc, 1.0);
  }
}

TEST(HumanAlignTest, RootTranslationDoesNotChangeTheScore) {
  const int T = 300;
  const io::Audio audio = ClickAudio(T * 16000 / 30 + 4800, 9);
  const HumanKeypoints still = ComputeHumanKeypoints(
      GestureMotion(T, false), SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  const HumanKeypoints moving = ComputeHumanKeypoints(
      GestureMotion(T, true), SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  const AlignResult a = HumanAlign(still, audio), b = HumanAlign(moving, audio);
  EXPECT_EQ(a.joint_beats, b.joint_beats);
  EXPECT_NEAR(a.bc, b.bc, 1e-9);
  EXPECT_FALSE(std::isnan(a.bc));
}

TEST(HumanAlignTest, SilentAudioGivesNaNThatTheCorpusSkips) {
  const int T = 300;
  const HumanKeypoints kp = ComputeHumanKeypoints(GestureMotion(T, false), SmplxSkeleton::Neutral(),
                                                  HumanFkOptions::BodyOnly());
  io::Audio silence;
  silence.samples.assign(T * 16000 / 30, 0.0f);
  const AlignResult r = HumanAlign(kp, silence);
  EXPECT_EQ(r.num_audio_onsets, 0);
  EXPECT_TRUE(std::isnan(r.bc));
  AlignAccumulator acc;
  acc.Add(r);
  acc.Add(0.6, 220);
  EXPECT_EQ(acc.skipped(), 1);
  EXPECT_EQ(acc.sequences(), 1);
  EXPECT_DOUBLE_EQ(acc.Corpus(), 0.6);
}

// ---------------------------------------------------------------- accumulators

TEST(AlignAccumulatorTest, WeightsByFramesBeyondTheMasks) {
  AlignAccumulator a, b;
  EXPECT_TRUE(std::isnan(a.Corpus()));
  a.Add(0.5, 220);  // weight 100
  b.Add(0.8, 420);  // weight 300
  b.Add(0.9, 120);  // weight 0: skipped (the code of record would weigh it 0)
  b.Add(0.9, 50);   // negative weight in the code of record: skipped here
  a.Merge(b);
  EXPECT_NEAR(a.Corpus(), (0.5 * 100 + 0.8 * 300) / 400.0, 1e-15);
  EXPECT_EQ(a.sequences(), 2);
  EXPECT_EQ(a.skipped(), 2);
  EXPECT_DOUBLE_EQ(a.total_weight(), 400.0);
}

TEST(MeanSpeedAccumulatorTest, FrameWeightedMeanOfConstantSpeeds) {
  // Two joints at constant velocities: speeds 1.3 and 0.5 m/s in the first sequence (T = 40),
  // 2.6 and 0 in the second (T = 10): means (40·1.3 + 10·2.6)/50 and (40·0.5)/50.
  const auto motion = [](int T, const Eigen::Vector3d& v0, const Eigen::Vector3d& v1) {
    Eigen::MatrixXd P(T, 6);
    for (int t = 0; t < T; ++t) {
      P.block<1, 3>(t, 0) = (v0 * t / 30.0).transpose();
      P.block<1, 3>(t, 3) = (Eigen::Vector3d(1, 1, 1) + v1 * t / 30.0).transpose();
    }
    return P;
  };
  MeanSpeedAccumulator a, b;
  a.Add(motion(40, {0.3, -0.4, 1.2}, {0.0, 0.3, 0.4}), 30.0);
  b.Add(motion(10, {0.6, -0.8, 2.4}, {0.0, 0.0, 0.0}), 30.0);
  a.Merge(b);
  EXPECT_EQ(a.frames(), 50);
  const Eigen::VectorXd mean = a.Mean();
  EXPECT_NEAR(mean[0], (40 * 1.3 + 10 * 2.6) / 50.0, 1e-12);
  EXPECT_NEAR(mean[1], 40 * 0.5 / 50.0, 1e-12);
  EXPECT_THAT([] { MeanSpeedAccumulator().Mean(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no frames")));
  EXPECT_THAT([&] { a.Add(Eigen::MatrixXd::Zero(5, 3), 30.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("1 joints, earlier ones 2")));
}

TEST(BeatModeTest, NamesRoundTrip) {
  EXPECT_EQ(ParseBeatMode(BeatModeName(BeatMode::kPaper)), BeatMode::kPaper);
  EXPECT_EQ(ParseBeatMode(BeatModeName(BeatMode::kCorrected)), BeatMode::kCorrected);
  EXPECT_THAT([] { ParseBeatMode("papers"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("'papers'")));
}

}  // namespace
}  // namespace ikeer::retarget
