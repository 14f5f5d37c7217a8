#include "io/onsets.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "io/mel.h"
#include "io/resample.h"

namespace ikeer::io {
namespace {

constexpr double kAmin = 1e-10;  // librosa power_to_db amin
constexpr double kTopDb = 80.0;  // librosa power_to_db top_db
constexpr double kDelta = 0.07;  // librosa onset_detect delta
constexpr int kPreAvg = 3;       // 0.10 * sr // hop at 16 kHz / 512
constexpr int kPostAvg = 4;      // 0.10 * sr // hop + 1 (exclusive end)
constexpr int kCentreShift = 1 + kOnsetFftSize / (2 * kOnsetHopLength);  // lag + centring = 3

MelParams OnsetMelParams() {
  MelParams p;
  p.n_fft = kOnsetFftSize;
  p.win_length = kOnsetFftSize;
  p.n_mels = kOnsetMels;
  p.fmin = 0.0;
  p.fmax = kOnsetSampleRate / 2.0;
  p.slaney_norm = true;
  return p;
}

}  // namespace

std::vector<double> OnsetStrength(const Audio& audio) {
  const Audio resampled =
      audio.sample_rate == kOnsetSampleRate ? Audio() : Resample(audio, kOnsetSampleRate);
  const Audio& a = audio.sample_rate == kOnsetSampleRate ? audio : resampled;
  const int64_t n = static_cast<int64_t>(a.samples.size());
  if (n == 0) return {};

  const int64_t frames = 1 + n / kOnsetHopLength;
  std::vector<int64_t> centers(static_cast<size_t>(frames));
  for (int64_t k = 0; k < frames; ++k) centers[static_cast<size_t>(k)] = k * kOnsetHopLength;
  MelSpectrogram& mel = ThreadLocalMelSpectrogram(kOnsetSampleRate, OnsetMelParams());
  const FeatureMatrix power = mel.PowerAtCenters(a.samples.data(), n, centers);

  // power_to_db(ref=1, amin=1e-10, top_db=80), floor relative to the maximum over everything.
  using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajorXd db = (power.cast<double>().array().max(kAmin).log10() * 10.0).matrix();  // T × mels
  const double floor_db = db.maxCoeff() - kTopDb;
  db = db.array().max(floor_db).matrix();

  std::vector<double> env(static_cast<size_t>(frames), 0.0);
  for (int64_t k = 0; k + 1 < frames && k + kCentreShift < frames; ++k) {
    const double rise = (db.row(k + 1) - db.row(k)).array().max(0.0).mean();
    env[static_cast<size_t>(k + kCentreShift)] = rise;
  }
  return env;
}

std::vector<int> PickOnsetFrames(const std::vector<double>& onset_strength) {
  const int n = static_cast<int>(onset_strength.size());
  if (std::none_of(onset_strength.begin(), onset_strength.end(),
                   [](double v) { return v != 0.0; })) {
    return {};  // librosa: "no onsets to grab"
  }
  std::vector<double> env = onset_strength;
  const double lo = *std::min_element(env.begin(), env.end());
  for (double& v : env) v -= lo;
  const double hi = *std::max_element(env.begin(), env.end());
  const double scale = hi + static_cast<double>(std::numeric_limits<float>::min());
  for (double& v : env) v /= scale;

  std::vector<int> onsets;
  for (int i = 0; i < n; ++i) {
    if (!(env[i] > 0.0)) continue;
    const int begin = std::max(0, i - kPreAvg);
    const int end = std::min(n, i + kPostAvg);
    double sum = 0.0;
    for (int j = begin; j < end; ++j) sum += env[j];
    if (env[i] >= sum / (end - begin) + kDelta) onsets.push_back(i);
  }
  return onsets;
}

std::vector<double> DetectOnsetTimes(const Audio& audio) {
  std::vector<double> times;
  for (int frame : PickOnsetFrames(OnsetStrength(audio))) {
    times.push_back(static_cast<double>(frame) * kOnsetHopLength / kOnsetSampleRate);
  }
  return times;
}

}  // namespace ikeer::io
