// SliceSequence, member by member: a record whose every per-frame value encodes its own frame
// (value = f(frame, column)) is cut, and each member of the piece must hold exactly the values
// of the source frames it covers; per-sequence members are copied; the audio follows the
// frame-to-sample alignment round(frame · rate / fps) of the source, also for a piece of a
// piece.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "curation/core/sequence.h"
#include "io/error.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::curation {
namespace {

using ::testing::HasSubstr;

constexpr int kFrames = 90;
constexpr double kFps = 30;
constexpr int kRate = 16000;

// The value stored at (frame, column) of every per-frame array: unique per cell.
double Cell(int frame, int col) { return frame + 0.001 * col; }

// Source sample of source frame f, written out independently of the code under test.
int64_t SampleOf(int frame) { return std::llround(frame * static_cast<double>(kRate) / kFps); }

Sequence MakeRecord(int audio_samples) {
  Sequence seq;
  seq.ref.id = "9_test_0_1_1";
  seq.ref.split = "train";
  seq.source_hash = "abc123";
  io::SmplxMotion& m = seq.motion.emplace();
  m.fps = kFps;
  m.poses.resize(kFrames, 165);
  m.trans.resize(kFrames, 3);
  m.betas = Eigen::VectorXd::LinSpaced(10, 0.0, 0.9);
  m.model = "smplx2020";
  m.gender = "female";
  for (int t = 0; t < kFrames; ++t) {
    for (int c = 0; c < 165; ++c) m.poses(t, c) = Cell(t, c);
    for (int c = 0; c < 3; ++c) m.trans(t, c) = -Cell(t, c);
  }
  seq.has_audio = true;
  seq.audio.sample_rate = kRate;
  for (int i = 0; i < audio_samples; ++i) seq.audio.samples.push_back(static_cast<float>(i));
  seq.audio_source_s = static_cast<double>(audio_samples) / kRate;
  seq.audio_overlap_s = std::min(seq.audio_source_s, kFrames / kFps);
  seq.log_mel.resize(kFrames, 80);
  for (int t = 0; t < kFrames; ++t) {
    for (int b = 0; b < 80; ++b) seq.log_mel(t, b) = static_cast<float>(Cell(t, b));
  }
  seq.audio_energy.resize(kFrames);
  for (int t = 0; t < kFrames; ++t) seq.audio_energy(t) = 2.0 * t;

  const std::vector<int> joints = {0, 1, 2, 3};
  retarget::HumanKeypoints& h =
      seq.human.emplace(kFps, kFrames, retarget::SmplxSkeleton::Neutral(), joints);
  for (int t = 0; t < kFrames; ++t) {
    for (int j : joints) {
      h.mutable_position(t, j) = Eigen::Vector3d(t, j, Cell(t, j));
      h.mutable_orientation(t, j) =
          Eigen::AngleAxisd(0.01 * t + j, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
  }
  retarget::RobotTrajectory& r = seq.robot;
  r.fps = kFps;
  r.q.resize(kFrames, 29);
  r.p_WR.resize(kFrames, 3);
  r.contacts.resize(kFrames, 2);
  for (int t = 0; t < kFrames; ++t) {
    for (int j = 0; j < 29; ++j) r.q(t, j) = Cell(t, j);
    for (int c = 0; c < 3; ++c) r.p_WR(t, c) = 10 + Cell(t, c);
    r.contacts(t, 0) = t % 2;
    r.contacts(t, 1) = t % 3 == 0;
    r.R_WR.emplace_back(Eigen::AngleAxisd(0.02 * t, Eigen::Vector3d::UnitY()));
  }
  seq.keep_ranges = {{5, 20}, {40, 80}};
  seq.outcomes.push_back({"load", Decision::kKeep, "", "", {{"frames", kFrames}}, 0.5});
  return seq;
}

// Checks every per-frame member of `piece` against source frames [f0, f0 + n) of `seq`
// (whose frame 0 is source frame seq.frame_offset).
void ExpectFramesOf(const Sequence& piece, const Sequence& seq, int f0, int n) {
  const int s = f0 - seq.frame_offset;  // the piece's frame 0 in seq's frames
  ASSERT_EQ(piece.frames(), n);
  EXPECT_EQ(piece.frame_offset, f0);
  ASSERT_EQ(piece.motion->poses.rows(), n);
  ASSERT_EQ(piece.motion->trans.rows(), n);
  ASSERT_EQ(piece.log_mel.rows(), n);
  ASSERT_EQ(piece.audio_energy.size(), n);
  ASSERT_EQ(piece.human->num_frames(), n);
  ASSERT_EQ(piece.robot.q.rows(), n);
  ASSERT_EQ(piece.robot.p_WR.rows(), n);
  ASSERT_EQ(piece.robot.contacts.rows(), n);
  ASSERT_EQ(static_cast<int>(piece.robot.R_WR.size()), n);
  for (int t = 0; t < n; ++t) {
    const int src = f0 + t;  // source frame
    EXPECT_EQ(piece.motion->poses(t, 7), Cell(src, 7));
    EXPECT_EQ(piece.motion->poses(t, 164), Cell(src, 164));
    EXPECT_EQ(piece.motion->trans(t, 2), -Cell(src, 2));
    EXPECT_EQ(piece.log_mel(t, 79), static_cast<float>(Cell(src, 79)));
    EXPECT_EQ(piece.audio_energy(t), 2.0 * src);
    EXPECT_EQ(piece.human->position(t, 3), Eigen::Vector3d(src, 3, Cell(src, 3)));
    EXPECT_TRUE(piece.human->orientation(t, 2) == seq.human->orientation(s + t, 2));
    EXPECT_EQ(piece.robot.q(t, 28), Cell(src, 28));
    EXPECT_EQ(piece.robot.p_WR(t, 1), 10 + Cell(src, 1));
    EXPECT_EQ(piece.robot.contacts(t, 0), src % 2);
    EXPECT_EQ(piece.robot.contacts(t, 1), src % 3 == 0);
    EXPECT_TRUE(piece.robot.R_WR[t].coeffs() == seq.robot.R_WR[s + t].coeffs());
  }
}

TEST(SliceSequence, SlicesEveryPerFrameMemberAndCopiesTheRest) {
  const Sequence seq = MakeRecord(static_cast<int>(SampleOf(kFrames)) + 500);
  const Sequence piece = SliceSequence(seq, {10, 50});
  ExpectFramesOf(piece, seq, 10, 40);
  // Per-sequence members.
  EXPECT_EQ(piece.ref.id, seq.ref.id);
  EXPECT_EQ(piece.ref.split, "train");
  EXPECT_EQ(piece.source_hash, "abc123");
  EXPECT_EQ(piece.fps(), kFps);
  EXPECT_EQ(piece.motion->betas, seq.motion->betas);
  EXPECT_EQ(piece.motion->gender, "female");
  EXPECT_EQ(piece.motion->model, "smplx2020");
  EXPECT_EQ(piece.human->joints(), seq.human->joints());
  EXPECT_EQ(piece.human->fps(), kFps);
  EXPECT_EQ(piece.robot.fps, kFps);
  EXPECT_TRUE(piece.has_audio);
  EXPECT_EQ(piece.audio_source_s, seq.audio_source_s);
  EXPECT_EQ(piece.log_mel.cols(), 80);
  ASSERT_EQ(piece.outcomes.size(), 1u);
  EXPECT_EQ(piece.outcomes[0].stage, "load");
  // Audio: samples [round(10 * 16000 / 30), round(50 * 16000 / 30)) = [5333, 26667).
  ASSERT_EQ(piece.audio.sample_rate, kRate);
  ASSERT_EQ(static_cast<int64_t>(piece.audio.samples.size()), SampleOf(50) - SampleOf(10));
  EXPECT_EQ(piece.audio.samples.front(), static_cast<float>(SampleOf(10)));
  EXPECT_EQ(piece.audio.samples.back(), static_cast<float>(SampleOf(50) - 1));
  // The audio is longer than the motion, so the whole piece is under real audio.
  EXPECT_DOUBLE_EQ(piece.audio_overlap_s, 40 / kFps);
  // keep_ranges {5,20}, {40,80} meet [10,50) in [10,20) and [40,50): piece frames [0,10), [30,40).
  ASSERT_EQ(piece.keep_ranges.size(), 2u);
  EXPECT_EQ(piece.keep_ranges[0].begin, 0);
  EXPECT_EQ(piece.keep_ranges[0].end, 10);
  EXPECT_EQ(piece.keep_ranges[1].begin, 30);
  EXPECT_EQ(piece.keep_ranges[1].end, 40);
}

TEST(SliceSequence, APieceOfAPieceIsTheDirectPiece) {
  const Sequence seq = MakeRecord(static_cast<int>(SampleOf(kFrames)));
  // Frames whose sample positions round differently (x.33, x.67): 7 -> 3733.33, 29 -> 15466.67.
  const Sequence outer = SliceSequence(seq, {7, 80});
  const Sequence inner = SliceSequence(outer, {22, 60});  // source frames [29, 67)
  const Sequence direct = SliceSequence(seq, {29, 67});
  ExpectFramesOf(inner, outer, 29, 38);
  EXPECT_EQ(inner.frame_offset, 29);
  EXPECT_EQ(inner.audio.samples, direct.audio.samples);
  ASSERT_EQ(static_cast<int64_t>(inner.audio.samples.size()), SampleOf(67) - SampleOf(29));
  EXPECT_EQ(inner.audio.samples.front(), static_cast<float>(SampleOf(29)));
  EXPECT_EQ(inner.log_mel, direct.log_mel);
  EXPECT_EQ(inner.robot.q, direct.robot.q);
}

TEST(SliceSequence, AudioShorterThanTheMotion) {
  // 1.5 s of audio under 3 s of motion: frames from 45 on have none.
  Sequence seq = MakeRecord(static_cast<int>(SampleOf(kFrames)));
  seq.audio.samples.resize(static_cast<size_t>(SampleOf(kFrames)));  // load pads with zeros
  seq.audio_source_s = 1.5;
  seq.audio_overlap_s = 1.5;
  EXPECT_DOUBLE_EQ(SliceSequence(seq, {30, 60}).audio_overlap_s, 0.5);  // [1, 2) s
  EXPECT_DOUBLE_EQ(SliceSequence(seq, {60, 90}).audio_overlap_s, 0.0);  // [2, 3) s
  EXPECT_DOUBLE_EQ(SliceSequence(seq, {0, 30}).audio_overlap_s, 1.0);   // [0, 1) s
  seq.has_audio = false;
  EXPECT_DOUBLE_EQ(SliceSequence(seq, {0, 30}).audio_overlap_s, 0.0);
}

TEST(SliceSequence, EmptyMembersStayEmptyAndKeepRangesMissedKeepNothing) {
  Sequence seq = MakeRecord(0);
  seq.has_audio = false;
  seq.log_mel.resize(0, 80);
  seq.audio_energy.resize(0);
  seq.human.reset();
  seq.robot = {};
  const Sequence piece = SliceSequence(seq, {25, 35});
  EXPECT_EQ(piece.frames(), 10);
  EXPECT_TRUE(piece.audio.samples.empty());
  EXPECT_EQ(piece.log_mel.rows(), 0);
  EXPECT_EQ(piece.audio_energy.size(), 0);
  EXPECT_FALSE(piece.human.has_value());
  EXPECT_TRUE(piece.robot.empty());
  EXPECT_TRUE(piece.robot.R_WR.empty());
  // [25, 35) meets neither {5,20} nor {40,80}: an explicit empty range, not "the whole piece".
  ASSERT_EQ(piece.keep_ranges.size(), 1u);
  EXPECT_EQ(piece.keep_ranges[0].size(), 0);
}

TEST(SliceSequence, RejectsBadRangesAndInconsistentMembers) {
  Sequence seq = MakeRecord(100);
  for (const FrameRange r : {FrameRange{-1, 5}, FrameRange{5, 5}, FrameRange{80, 91}}) {
    try {
      SliceSequence(seq, r);
      ADD_FAILURE() << "expected an Error for [" << r.begin << ", " << r.end << ")";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("9_test_0_1_1"));
      EXPECT_THAT(e.what(), HasSubstr("[0, 90)"));
    }
  }
  seq.robot.q.conservativeResize(89, 29);
  try {
    SliceSequence(seq, {0, 10});
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("robot.q has 89 rows, the motion 90 frames"));
  }
}

}  // namespace
}  // namespace ikeer::curation
