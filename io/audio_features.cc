#include "io/audio_features.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::io {

int64_t FrameCenterSample(int64_t frame, int sample_rate, double fps) {
  // One rounding of the exact product; at BEAT2's 30 fps the fractional part is 0, 1/3 or 2/3,
  // far from a rounding tie.
  return std::llround(static_cast<double>(frame) * sample_rate / fps);
}

AudioSpan AudioForMotion(const Audio& audio, int frames, double fps) {
  Check(frames >= 0, "AudioForMotion: frames must be >= 0, got " + std::to_string(frames));
  Check(fps > 0.0, "AudioForMotion: fps must be > 0, got " + std::to_string(fps));
  Check(audio.sample_rate > 0,
        "AudioForMotion: invalid sample rate " + std::to_string(audio.sample_rate));
  AudioSpan span;
  span.audio.sample_rate = audio.sample_rate;
  const size_t needed = static_cast<size_t>(FrameCenterSample(frames, audio.sample_rate, fps));
  const size_t have = std::min(needed, audio.samples.size());
  span.audio.samples.assign(audio.samples.begin(), audio.samples.begin() + static_cast<long>(have));
  span.audio.samples.resize(needed, 0.0f);
  span.audio_shorter = audio.samples.size() < needed;
  span.overlap_s = std::min(audio.duration_s(), frames / fps);
  return span;
}

FeatureMatrix MelPowerAtFrames(const Audio& audio, int frames, double fps,
                               const MelParams& params) {
  Check(frames >= 0, "MelPowerAtFrames: frames must be >= 0, got " + std::to_string(frames));
  Check(fps > 0.0, "MelPowerAtFrames: fps must be > 0, got " + std::to_string(fps));
  MelSpectrogram& mel = ThreadLocalMelSpectrogram(audio.sample_rate, params);
  std::vector<int64_t> centers(static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    centers[static_cast<size_t>(i)] = FrameCenterSample(i, audio.sample_rate, fps);
  }
  return mel.PowerAtCenters(audio.samples.data(), static_cast<int64_t>(audio.samples.size()),
                            centers);
}

FeatureMatrix LogMel(const FeatureMatrix& mel_power) {
  return (mel_power.array() + static_cast<float>(kLogMelEpsilon)).log().matrix();
}

Eigen::VectorXd EnergyEnvelope(const FeatureMatrix& mel_power) {
  Eigen::VectorXd energy(mel_power.rows());
  for (Eigen::Index t = 0; t < mel_power.rows(); ++t) {
    energy[t] = std::log(mel_power.row(t).cast<double>().sum() + kLogMelEpsilon);
  }
  return energy;
}

}  // namespace ikeer::io
