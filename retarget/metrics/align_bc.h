// The BEAT2 beat-consistency metric ("BC"; the IK-EER paper's "Align"): how well the motion's
// beats (moments where a joint's speed has a local minimum) fall on the speech's audio onsets.
// It is computed exactly as the co-speech code of record does (PantoMatrix EMAGE
// `utils/metric.py`, class `alignment`, called from the trainers' `test()`; metrics.md), so the
// human-side numbers are comparable with the papers (which print BC × 10).
//
//   const AlignResult r = HumanAlign(human_keypoints, audio);          // BeatMode::kPaper
//   AlignAccumulator corpus;  corpus.Add(r.bc, r.frames);  corpus.Corpus();
//
// Recipe (T frames at fps, 30 in BEAT2; M = mask frames = round(2 s · fps) = 60):
//   1. Speeds. Positions P[t, j] (m) → velocity by central differences (p[t+1] − p[t−1])·fps/2,
//      one-sided differences (p[1] − p[0])·fps and (p[T−1] − p[T−2])·fps at the ends (as the
//      code of record; identical to numpy.gradient). s[t, j] = ‖v[t, j]‖ / mean_speed[j]
//      (dimensionless; mean_speed in m/s).
//   2. Candidates: strict local minima of s[M : T−M, j] over ±7 frames with scipy
//      `argrelextrema(…, np.less, order=7, mode='clip')` semantics: k is a candidate iff
//      s_w[k] < s_w[clip(k ± d)] for every d = 1..7, clip(i) = min(max(i, 0), n−1), with s_w the
//      window of n = T − 2M frames. Consequences: the window's first and last frames are never
//      candidates (each is compared with itself), plateaus (ties) never are, and near the
//      window's ends a frame is compared with the end frame instead of frames outside the window.
//      Indices k are relative to frame M.
//   3. Threshold 0.3 on the normalised speed:
//        BeatMode::kPaper     keep k iff s[k, j] > 0.3 — the code of record's quirk: it tests
//                             the *relative* index k against the full-length array, i.e. the
//                             speed 2 s before the candidate;
//        BeatMode::kCorrected keep k iff s[k + M, j] > 0.3 (the candidate's own speed).
//   4. Beat time b = k / fps seconds, relative to the 2 s offset (the start of the windows).
//   Score: for the audio onsets A (seconds, relative to the audio window's start) and the beats
//   B_j of each scored joint j,
//        BC_j   = (1/|A|) Σ_{a∈A} exp(−min_{b∈B_j} (a − b)² / (2σ²)),   σ = 0.3 s
//        BC_seq = mean_j BC_j
//   A joint without beats scores 0 (the code of record's min over an empty set is +inf). A
//   window without audio onsets makes BC_seq undefined: NaN here (the code of record divides by
//   zero); AlignAccumulator skips it.
//   Corpus: BC = Σ BC_seq · (T − 2M) / Σ (T − 2M) (AlignAccumulator).
//
// The audio window (AlignAudioWindow; onsets come from io::DetectOnsetTimes on that slice: 16 kHz
// analysis, librosa 0.10 defaults, BEAT2's 16 kHz audio used directly — see io/onsets.h):
//   kPaper     the code of record's slice: it first cuts the audio to the motion's length,
//              y = audio[: int(rate/fps · T)], then takes y[off : N − off] with off =
//              int(M · rate/fps) (32000 samples) and N the length of the *uncut* audio. So the
//              window is [2 s, min(T/fps, N/rate − 2 s)]: for BEAT2, whose audio runs ~0.56 s
//              past the motion, it ends ~1.44 s (not 2 s) before the motion does.
//   kCorrected [M/fps, (T − M)/fps] s (samples [off, int(rate/fps · (T − M)))), the same span
//              as the motion window, cut where the audio ends.
// Both modes therefore differ in the threshold test *and* the audio window; kPaper reproduces
// the published numbers, kCorrected is the metric as metrics.md describes its intent.
//
// Which positions (HumanAlign): the 13 upper-body joints U = {3, 6, 9, 12, 13, 14, 15, 16, 17,
// 18, 19, 20, 21} (spine1–3, neck, collars, head, shoulders, elbows, wrists), measured from the
// pelvis — the code of record evaluates SMPL-X with the translation zeroed (`transl = rec_trans −
// rec_trans`), which for speeds is the same as subtracting the pelvis position (the pelvis sits
// at J_0 + trans). The frame (SMPL-X Y-up or robot Z-up) does not matter: speeds are rotation
// invariant. mean_speed = BEAT2's `mean_vel_smplxflame_30` (kBeat2MeanJointSpeed). Both modes
// use these positions.
// Robot motion (AlignSequence): pass the positions of the robot links that correspond to U
// (torso, shoulders, elbows, wrists/hands), measured from the robot's pelvis/root like the human
// side, and per-link mean speeds over the corpus being scored (MeanSpeedAccumulator); reports
// must say so.
//
// Frame rate: the metric is defined at 30 fps. Other rates are accepted (the mask stays 2 s, the
// ±7-frame test stays 7 frames, dt = 1/fps), but such scores are not comparable with the papers.
//
// All functions are pure and thread-safe; the accumulators are plain values (merge them).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/audio.h"
#include "retarget/human_fk.h"

namespace ikeer::retarget {

// U, the SMPL-X joints the score averages over (metrics.md).
inline constexpr std::array<int, 13> kUpperBodyJoints = {3,  6,  9,  12, 13, 14, 15,
                                                         16, 17, 18, 19, 20, 21};

// BEAT2 `weights/mean_vel_smplxflame_30.npy`: the dataset-mean speed of each SMPL-X joint 0–54
// (m/s; metrics.md's table), the normaliser of step 1 for human motion.
inline constexpr std::array<double, 55> kBeat2MeanJointSpeed = {
    0.08326994, 0.08421235, 0.08482563, 0.08498276, 0.08027432, 0.08032092, 0.08740553, 0.04917417,
    0.05225527, 0.08831158, 0.04706389, 0.05170335, 0.09609303, 0.0920161,  0.09240643, 0.1032715,
    0.1050297,  0.1037482,  0.1570949,  0.1602564,  0.2508906,  0.2696023,  0.1032418,  0.1085417,
    0.1087006,  0.3371918,  0.3695436,  0.3697034,  0.3434887,  0.367981,   0.3615236,  0.3250547,
    0.3356458,  0.3327279,  0.3341522,  0.3540113,  0.3468554,  0.2835751,  0.3058172,  0.3302559,
    0.365297,   0.4015715,  0.4022614,  0.3720074,  0.3968564,  0.3899646,  0.3511343,  0.3644963,
    0.3608434,  0.3613712,  0.3821715,  0.3749941,  0.3056682,  0.3308732,  0.3576867};

inline constexpr double kAlignMaskSeconds = 2.0;    // trimmed at both ends (60 frames at 30 fps)
inline constexpr int kBeatOrder = 7;                // ± frames of the strict-minimum test
inline constexpr double kBeatSpeedThreshold = 0.3;  // on the normalised speed
inline constexpr double kBeatSigma = 0.3;           // s, the Gaussian's width in the score

enum class BeatMode {
  kPaper,      // the code of record, quirks included (threshold index, audio window)
  kCorrected,  // threshold at the candidate's own frame, audio window = motion window
};

// "paper" / "corrected", and back (Error naming the value for anything else).
const char* BeatModeName(BeatMode mode);
BeatMode ParseBeatMode(const std::string& name);

// M = round(2 s · fps) (60 at 30 fps). Throws Error unless fps > 0.
int AlignMaskFrames(double fps);

// Step 1. positions: (T, 3J), joint j in columns 3j..3j+2 (x, y, z; m); mean_speed: J values
// (m/s, > 0); returns s (T, J). Throws Error for T < 2, a column count not 3J, fps <= 0, a
// non-positive mean speed or a non-finite position (naming the frame and column).
Eigen::MatrixXd NormalizedJointSpeeds(const Eigen::MatrixXd& positions,
                                      const Eigen::VectorXd& mean_speed, double fps);

// Step 2 on one signal: the indices scipy.signal.argrelextrema(x, np.less, order, mode='clip')
// returns, increasing (see the header comment; NaN compares false, so a NaN is never a minimum
// and never lets a neighbour be one). Throws Error for order < 1.
std::vector<int> StrictLocalMinima(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   int order = kBeatOrder);

// Steps 1–4: per joint (column triple of `positions`), the beat times in seconds relative to the
// 2 s offset, increasing. Empty lists when T <= 2M. Errors as NormalizedJointSpeeds.
std::vector<std::vector<double>> MotionBeatTimes(const Eigen::MatrixXd& positions,
                                                 const Eigen::VectorXd& mean_speed, double fps,
                                                 BeatMode mode = BeatMode::kPaper);

// BC_j of one joint: NaN when `audio_onsets_s` is empty, 0 when `beats_s` is. Any order.
double JointBeatConsistency(const std::vector<double>& audio_onsets_s,
                            const std::vector<double>& beats_s, double sigma = kBeatSigma);

// BC_seq: the mean of JointBeatConsistency over every list in `motion_beats_s` (pass only the
// scored joints). NaN when there are no onsets; throws Error when there are no joints or
// sigma <= 0.
double BeatConsistency(const std::vector<double>& audio_onsets_s,
                       const std::vector<std::vector<double>>& motion_beats_s,
                       double sigma = kBeatSigma);

// The audio samples [begin, end) whose onsets the score uses (see the header comment), for an
// audio track of `num_samples` samples at `sample_rate` accompanying T = `frames` motion frames.
// Empty (begin == end) when the audio ends before the window starts.
struct AudioWindow {
  int64_t begin = 0;
  int64_t end = 0;
  int64_t size() const { return end - begin; }
};
AudioWindow AlignAudioWindow(int64_t num_samples, int sample_rate, int frames, double fps,
                             BeatMode mode = BeatMode::kPaper);

// One sequence's score and what went into it (for reports).
struct AlignResult {
  BeatMode mode = BeatMode::kPaper;
  double bc = 0.0;               // BC_seq; NaN when the audio window has no onsets
  int frames = 0;                // T
  int weight_frames = 0;         // T − 2M: the corpus weight (0 when T <= 2M)
  AudioWindow audio_window;      // samples of the analysed audio
  int num_audio_onsets = 0;      // |A|
  std::vector<double> joint_bc;  // BC_j per scored joint, in input order
  std::vector<int> joint_beats;  // |B_j|
};

// The whole recipe for any motion: beats from `positions` / `mean_speed` (as MotionBeatTimes;
// every joint given is scored), onsets from the mode's audio window of `audio`.
AlignResult AlignSequence(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mean_speed,
                          double fps, const io::Audio& audio, BeatMode mode = BeatMode::kPaper);

// The recipe for a human sequence: U's pelvis-relative positions from `human` (any FK options:
// joints 0–21 are always there), normalised by kBeat2MeanJointSpeed, at human.fps().
AlignResult HumanAlign(const HumanKeypoints& human, const io::Audio& audio,
                       BeatMode mode = BeatMode::kPaper);

// Corpus BC = Σ BC_seq · (T − 2M) / Σ (T − 2M). Sequences with T <= 2M (weight <= 0; the code
// of record would give them a negative weight) and NaN scores are skipped and counted.
class AlignAccumulator {
 public:
  // `frames` is T; `fps` sets M (AlignMaskFrames).
  void Add(double bc_seq, int frames, double fps = 30.0);
  void Add(const AlignResult& result);
  void Merge(const AlignAccumulator& other);
  // NaN when nothing was added with a positive weight.
  double Corpus() const;
  int64_t sequences() const { return sequences_; }  // added with a weight
  int64_t skipped() const { return skipped_; }
  double total_weight() const { return weight_; }

 private:
  double weighted_sum_ = 0.0;
  double weight_ = 0.0;
  int64_t sequences_ = 0;
  int64_t skipped_ = 0;
};

// Mean speed of each joint (column triple) over every frame of every sequence added, with the
// velocities of step 1: the per-link normaliser for robot motion ("a per-link mean speed over
// the corpus being scored"). Mean() is (Σ_sequences Σ_t ‖v[t, j]‖) / Σ_sequences T (m/s).
class MeanSpeedAccumulator {
 public:
  // Errors as NormalizedJointSpeeds; every sequence must have the same joint count.
  void Add(const Eigen::MatrixXd& positions, double fps);
  void Merge(const MeanSpeedAccumulator& other);
  // Throws Error when nothing was added.
  Eigen::VectorXd Mean() const;
  int64_t frames() const { return frames_; }

 private:
  Eigen::VectorXd speed_sum_;
  int64_t frames_ = 0;
};

}  // namespace ikeer::retarget
