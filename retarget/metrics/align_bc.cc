#include "retarget/metrics/align_bc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "io/error.h"
#include "io/onsets.h"

namespace ikeer::retarget {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Per-joint speed ‖v[t, j]‖ (m/s) by the code of record's differences (one-sided at the ends).
Eigen::MatrixXd JointSpeeds(const Eigen::MatrixXd& positions, double fps, const char* who) {
  const Eigen::Index T = positions.rows(), C = positions.cols();
  Check(fps > 0.0 && std::isfinite(fps),
        std::string(who) + ": fps must be positive, got " + std::to_string(fps));
  Check(T >= 2, std::string(who) + ": needs at least 2 frames, got " + std::to_string(T));
  Check(C > 0 && C % 3 == 0,
        std::string(who) + ": positions need 3 columns per joint, got " + std::to_string(C));
  for (Eigen::Index t = 0; t < T; ++t) {
    for (Eigen::Index c = 0; c < C; ++c) {
      if (!std::isfinite(positions(t, c))) {
        throw Error(std::string(who) + ": position not finite at frame " + std::to_string(t) +
                    ", column " + std::to_string(c));
      }
    }
  }
  const Eigen::Index J = C / 3;
  Eigen::MatrixXd speed(T, J);
  for (Eigen::Index t = 0; t < T; ++t) {
    // Same arithmetic as the code of record: forward / backward difference divided by dt, the
    // central one by 2·dt.
    const Eigen::Index a = t == 0 ? 0 : t - 1;
    const Eigen::Index b = t == T - 1 ? T - 1 : t + 1;
    const double dt = 1.0 / fps;
    const double span = (b - a) == 2 ? 2.0 * dt : dt;
    for (Eigen::Index j = 0; j < J; ++j) {
      const Eigen::Vector3d d =
          (positions.block<1, 3>(b, 3 * j) - positions.block<1, 3>(a, 3 * j)).transpose() / span;
      speed(t, j) = d.norm();
    }
  }
  return speed;
}

}  // namespace

const char* BeatModeName(BeatMode mode) { return mode == BeatMode::kPaper ? "paper" : "corrected"; }

BeatMode ParseBeatMode(const std::string& name) {
  if (name == "paper") return BeatMode::kPaper;
  if (name == "corrected") return BeatMode::kCorrected;
  throw Error("beat mode: expected 'paper' or 'corrected', got '" + name + "'");
}

int AlignMaskFrames(double fps) {
  Check(fps > 0.0 && std::isfinite(fps), "align: fps must be positive, got " + std::to_string(fps));
  return static_cast<int>(std::lround(kAlignMaskSeconds * fps));
}

Eigen::MatrixXd NormalizedJointSpeeds(const Eigen::MatrixXd& positions,
                                      const Eigen::VectorXd& mean_speed, double fps) {
  Eigen::MatrixXd s = JointSpeeds(positions, fps, "align speeds");
  Check(mean_speed.size() == s.cols(), "align speeds: mean_speed has " +
                                           std::to_string(mean_speed.size()) + " values for " +
                                           std::to_string(s.cols()) + " joints");
  for (Eigen::Index j = 0; j < s.cols(); ++j) {
    Check(mean_speed[j] > 0.0 && std::isfinite(mean_speed[j]),
          "align speeds: mean_speed[" + std::to_string(j) + "] must be positive, got " +
              std::to_string(mean_speed[j]));
    s.col(j) /= mean_speed[j];
  }
  return s;
}

std::vector<int> StrictLocalMinima(const Eigen::Ref<const Eigen::VectorXd>& x, int order) {
  Check(order >= 1, "argrelextrema: order must be >= 1, got " + std::to_string(order));
  const int n = static_cast<int>(x.size());
  std::vector<int> minima;
  for (int i = 0; i < n; ++i) {
    bool is_min = true;
    for (int d = 1; d <= order && is_min; ++d) {
      const int plus = std::min(i + d, n - 1), minus = std::max(i - d, 0);
      is_min = x[i] < x[plus] && x[i] < x[minus];
    }
    if (is_min) minima.push_back(i);
  }
  return minima;
}

std::vector<std::vector<double>> MotionBeatTimes(const Eigen::MatrixXd& positions,
                                                 const Eigen::VectorXd& mean_speed, double fps,
                                                 BeatMode mode) {
  const Eigen::MatrixXd s = NormalizedJointSpeeds(positions, mean_speed, fps);
  const int T = static_cast<int>(s.rows());
  const int M = AlignMaskFrames(fps);
  std::vector<std::vector<double>> beats(static_cast<size_t>(s.cols()));
  if (T <= 2 * M) return beats;
  const int n = T - 2 * M;
  for (Eigen::Index j = 0; j < s.cols(); ++j) {
    const Eigen::VectorXd window = s.col(j).segment(M, n);
    for (const int k : StrictLocalMinima(window, kBeatOrder)) {
      // kPaper: the code of record's `j in np.where(vel[:, i] > 0.3)` with a window index.
      const int tested = mode == BeatMode::kPaper ? k : k + M;
      if (s(tested, j) > kBeatSpeedThreshold) beats[j].push_back(k / fps);
    }
  }
  return beats;
}

double JointBeatConsistency(const std::vector<double>& audio_onsets_s,
                            const std::vector<double>& beats_s, double sigma) {
  Check(sigma > 0.0, "beat consistency: sigma must be positive, got " + std::to_string(sigma));
  if (audio_onsets_s.empty()) return kNaN;
  if (beats_s.empty()) return 0.0;
  std::vector<double> b = beats_s;
  std::sort(b.begin(), b.end());
  double sum = 0.0;
  for (const double a : audio_onsets_s) {
    // The nearest beat is one of the two around a's insertion point.
    const auto it = std::lower_bound(b.begin(), b.end(), a);
    double nearest = std::numeric_limits<double>::infinity();
    if (it != b.end()) nearest = std::min(nearest, std::abs(*it - a));
    if (it != b.begin()) nearest = std::min(nearest, std::abs(*(it - 1) - a));
    sum += std::exp(-(nearest * nearest) / (2.0 * sigma * sigma));
  }
  return sum / static_cast<double>(audio_onsets_s.size());
}

double BeatConsistency(const std::vector<double>& audio_onsets_s,
                       const std::vector<std::vector<double>>& motion_beats_s, double sigma) {
  Check(!motion_beats_s.empty(), "beat consistency: no joints to score");
  Check(sigma > 0.0, "beat consistency: sigma must be positive, got " + std::to_string(sigma));
  if (audio_onsets_s.empty()) return kNaN;
  double sum = 0.0;
  for (const std::vector<double>& beats : motion_beats_s) {
    sum += JointBeatConsistency(audio_onsets_s, beats, sigma);
  }
  return sum / static_cast<double>(motion_beats_s.size());
}

AudioWindow AlignAudioWindow(int64_t num_samples, int sample_rate, int frames, double fps,
                             BeatMode mode) {
  Check(sample_rate > 0,
        "align audio window: sample rate must be positive, got " + std::to_string(sample_rate));
  Check(frames >= 0, "align audio window: negative frame count " + std::to_string(frames));
  Check(num_samples >= 0, "align audio window: negative sample count");
  const int M = AlignMaskFrames(fps);
  // Python's int(x) of the same double expressions: `int(align_mask * (sr / fps))` and
  // `int(sr / fps * n)` (truncation; all values are non-negative).
  const double samples_per_frame = static_cast<double>(sample_rate) / fps;
  const int64_t offset = static_cast<int64_t>(M * samples_per_frame);
  int64_t end = 0;
  if (mode == BeatMode::kPaper) {
    const int64_t cut = std::min(num_samples, static_cast<int64_t>(samples_per_frame * frames));
    end = std::min(cut, num_samples - offset);
  } else {
    const int64_t motion_end =
        frames > M ? static_cast<int64_t>(samples_per_frame * (frames - M)) : 0;
    end = std::min(num_samples, motion_end);
  }
  AudioWindow w;
  w.begin = std::min(offset, num_samples);
  w.end = std::max(w.begin, end);
  return w;
}

AlignResult AlignSequence(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mean_speed,
                          double fps, const io::Audio& audio, BeatMode mode) {
  AlignResult r;
  r.mode = mode;
  r.frames = static_cast<int>(positions.rows());
  r.weight_frames = std::max(0, r.frames - 2 * AlignMaskFrames(fps));
  const std::vector<std::vector<double>> beats = MotionBeatTimes(positions, mean_speed, fps, mode);

  r.audio_window = AlignAudioWindow(static_cast<int64_t>(audio.samples.size()), audio.sample_rate,
                                    r.frames, fps, mode);
  io::Audio slice;
  slice.sample_rate = audio.sample_rate;
  slice.samples.assign(audio.samples.begin() + r.audio_window.begin,
                       audio.samples.begin() + r.audio_window.end);
  const std::vector<double> onsets = io::DetectOnsetTimes(slice);
  r.num_audio_onsets = static_cast<int>(onsets.size());

  double sum = 0.0;
  for (const std::vector<double>& b : beats) {
    r.joint_beats.push_back(static_cast<int>(b.size()));
    r.joint_bc.push_back(JointBeatConsistency(onsets, b));
    sum += r.joint_bc.back();
  }
  r.bc = onsets.empty() ? kNaN : sum / static_cast<double>(beats.size());
  return r;
}

AlignResult HumanAlign(const HumanKeypoints& human, const io::Audio& audio, BeatMode mode) {
  const int T = human.num_frames();
  const int J = static_cast<int>(kUpperBodyJoints.size());
  Eigen::MatrixXd positions(T, 3 * J);
  Eigen::VectorXd mean_speed(J);
  for (int i = 0; i < J; ++i) {
    const int joint = kUpperBodyJoints[static_cast<size_t>(i)];
    mean_speed[i] = kBeat2MeanJointSpeed[static_cast<size_t>(joint)];
    for (int t = 0; t < T; ++t) {
      // Pelvis-relative: the code of record's zeroed SMPL-X translation (header comment).
      positions.block<1, 3>(t, 3 * i) =
          (human.position(t, joint) - human.position(t, 0)).transpose();
    }
  }
  return AlignSequence(positions, mean_speed, human.fps(), audio, mode);
}

void AlignAccumulator::Add(double bc_seq, int frames, double fps) {
  const int weight = frames - 2 * AlignMaskFrames(fps);
  if (weight <= 0 || !std::isfinite(bc_seq)) {
    ++skipped_;
    return;
  }
  weighted_sum_ += bc_seq * weight;
  weight_ += weight;
  ++sequences_;
}

void AlignAccumulator::Add(const AlignResult& result) {
  if (result.weight_frames <= 0 || !std::isfinite(result.bc)) {
    ++skipped_;
    return;
  }
  weighted_sum_ += result.bc * result.weight_frames;
  weight_ += result.weight_frames;
  ++sequences_;
}

void AlignAccumulator::Merge(const AlignAccumulator& other) {
  weighted_sum_ += other.weighted_sum_;
  weight_ += other.weight_;
  sequences_ += other.sequences_;
  skipped_ += other.skipped_;
}

double AlignAccumulator::Corpus() const { return weight_ > 0.0 ? weighted_sum_ / weight_ : kNaN; }

void MeanSpeedAccumulator::Add(const Eigen::MatrixXd& positions, double fps) {
  const Eigen::MatrixXd speed = JointSpeeds(positions, fps, "mean speed");
  if (speed_sum_.size() == 0) {
    speed_sum_ = Eigen::VectorXd::Zero(speed.cols());
  }
  Check(speed_sum_.size() == speed.cols(),
        "mean speed: sequence has " + std::to_string(speed.cols()) + " joints, earlier ones " +
            std::to_string(speed_sum_.size()));
  speed_sum_ += speed.colwise().sum().transpose();
  frames_ += speed.rows();
}

void MeanSpeedAccumulator::Merge(const MeanSpeedAccumulator& other) {
  if (other.frames_ == 0) return;
  if (frames_ == 0) {
    *this = other;
    return;
  }
  Check(speed_sum_.size() == other.speed_sum_.size(),
        "mean speed: merging accumulators of " + std::to_string(speed_sum_.size()) + " and " +
            std::to_string(other.speed_sum_.size()) + " joints");
  speed_sum_ += other.speed_sum_;
  frames_ += other.frames_;
}

Eigen::VectorXd MeanSpeedAccumulator::Mean() const {
  Check(frames_ > 0, "mean speed: no frames added");
  return speed_sum_ / static_cast<double>(frames_);
}

}  // namespace ikeer::retarget
