#include "io/mel.h"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::io {
namespace {

// Slaney mel-scale constants (librosa.core.convert.hz_to_mel, htk=False).
constexpr double kSlaneyHzPerMel = 200.0 / 3.0;
constexpr double kSlaneyLogHz = 1000.0;
constexpr double kSlaneyLogMel = kSlaneyLogHz / kSlaneyHzPerMel;  // 15
const double kSlaneyLogStep = std::log(6.4) / 27.0;
constexpr double kPi = 3.14159265358979323846;

// numpy.linspace(start, stop, num) including its endpoint handling.
std::vector<double> Linspace(double start, double stop, int num) {
  std::vector<double> v(static_cast<size_t>(num));
  if (num == 1) {
    v[0] = start;
    return v;
  }
  const double step = (stop - start) / (num - 1);
  for (int i = 0; i < num; ++i) v[static_cast<size_t>(i)] = start + i * step;
  v.back() = stop;
  return v;
}

}  // namespace

struct MelSpectrogram::Fft {
  Eigen::FFT<float> fft;
};

void ValidateMelParams(const MelParams& p, int sample_rate) {
  Check(sample_rate > 0, "MelParams: sample_rate must be > 0, got " + std::to_string(sample_rate));
  Check(p.n_fft >= 4 && p.n_fft % 2 == 0,
        "MelParams.n_fft must be even and >= 4, got " + std::to_string(p.n_fft));
  Check(p.win_length >= 1 && p.win_length <= p.n_fft,
        "MelParams.win_length must be in [1, n_fft], got " + std::to_string(p.win_length));
  Check(p.n_mels >= 1, "MelParams.n_mels must be >= 1, got " + std::to_string(p.n_mels));
  Check(p.fmin >= 0.0 && p.fmin < p.fmax,
        "MelParams.fmin must be in [0, fmax), got " + std::to_string(p.fmin));
  Check(p.fmax <= sample_rate / 2.0, "MelParams.fmax (" + std::to_string(p.fmax) +
                                         " Hz) exceeds the Nyquist frequency of " +
                                         std::to_string(sample_rate) + " Hz audio");
}

double HzToMelSlaney(double hz) {
  if (hz >= kSlaneyLogHz) return kSlaneyLogMel + std::log(hz / kSlaneyLogHz) / kSlaneyLogStep;
  return hz / kSlaneyHzPerMel;
}

double MelToHzSlaney(double mel) {
  if (mel >= kSlaneyLogMel) return kSlaneyLogHz * std::exp(kSlaneyLogStep * (mel - kSlaneyLogMel));
  return mel * kSlaneyHzPerMel;
}

Eigen::MatrixXf MelFilterbank(int sample_rate, const MelParams& p) {
  ValidateMelParams(p, sample_rate);
  const int n_bins = p.n_fft / 2 + 1;
  const std::vector<double> fft_hz = Linspace(0.0, sample_rate / 2.0, n_bins);
  std::vector<double> edge_hz =
      Linspace(HzToMelSlaney(p.fmin), HzToMelSlaney(p.fmax), p.n_mels + 2);
  for (double& f : edge_hz) f = MelToHzSlaney(f);

  Eigen::MatrixXf weights(p.n_mels, n_bins);
  for (int m = 0; m < p.n_mels; ++m) {
    const double f0 = edge_hz[m], f1 = edge_hz[m + 1], f2 = edge_hz[m + 2];
    const double scale = p.slaney_norm ? 2.0 / (f2 - f0) : 1.0;
    for (int k = 0; k < n_bins; ++k) {
      const double lower = (fft_hz[k] - f0) / (f1 - f0);  // rising edge
      const double upper = (f2 - fft_hz[k]) / (f2 - f1);  // falling edge
      weights(m, k) = static_cast<float>(std::max(0.0, std::min(lower, upper)) * scale);
    }
  }
  return weights;
}

MelSpectrogram::MelSpectrogram(int sample_rate, const MelParams& params)
    : sample_rate_(sample_rate), params_(params), fft_(std::make_unique<Fft>()) {
  ValidateMelParams(params, sample_rate);
  const int n_fft = params.n_fft;
  const int n_bins = n_fft / 2 + 1;

  window_.assign(static_cast<size_t>(n_fft), 0.0f);
  const int offset = (n_fft - params.win_length) / 2;
  for (int i = 0; i < params.win_length; ++i) {
    window_[static_cast<size_t>(offset + i)] =
        static_cast<float>(0.5 - 0.5 * std::cos(2.0 * kPi * i / params.win_length));
  }

  const Eigen::MatrixXf bank = MelFilterbank(sample_rate, params);
  band_offset_.push_back(0);
  for (int m = 0; m < params.n_mels; ++m) {
    int first = 0;
    while (first < n_bins && bank(m, first) == 0.0f) ++first;
    int last = n_bins - 1;
    while (last >= first && bank(m, last) == 0.0f) --last;
    band_first_bin_.push_back(first);
    for (int k = first; k <= last; ++k) band_weights_.push_back(bank(m, k));
    band_offset_.push_back(static_cast<int>(band_weights_.size()));
  }

  fft_->fft.SetFlag(Eigen::FFT<float>::HalfSpectrum);
  frame_.assign(static_cast<size_t>(n_fft), 0.0f);
  spectrum_.assign(static_cast<size_t>(n_bins), {0.0f, 0.0f});
  power_.assign(static_cast<size_t>(n_bins), 0.0f);
  // Builds and caches the FFT plan now, so the first real frame does not allocate.
  fft_->fft.fwd(spectrum_.data(), frame_.data(), n_fft);
}

MelSpectrogram::~MelSpectrogram() = default;

void MelSpectrogram::PowerOfFrame(const float* samples, int64_t n, int64_t center, float* mel_out) {
  const int n_fft = params_.n_fft;
  const int n_bins = n_fft / 2 + 1;
  const int64_t start = center - n_fft / 2;
  float* frame = frame_.data();
  const float* window = window_.data();
  if (start >= 0 && start + n_fft <= n) {
    const float* src = samples + start;
    for (int j = 0; j < n_fft; ++j) frame[j] = src[j] * window[j];
  } else {
    for (int j = 0; j < n_fft; ++j) {
      const int64_t s = start + j;
      frame[j] = (s >= 0 && s < n) ? samples[s] * window[j] : 0.0f;
    }
  }
  fft_->fft.fwd(spectrum_.data(), frame, n_fft);
  float* power = power_.data();
  const std::complex<float>* spectrum = spectrum_.data();
  for (int k = 0; k < n_bins; ++k) power[k] = std::norm(spectrum[k]);
  const float* weights = band_weights_.data();
  for (int m = 0; m < params_.n_mels; ++m) {
    const float* p = power + band_first_bin_[m];
    const int begin = band_offset_[m], end = band_offset_[m + 1];
    float acc = 0.0f;
    for (int i = begin; i < end; ++i) acc += weights[i] * p[i - begin];
    mel_out[m] = acc;
  }
}

void MelSpectrogram::PowerAtCenters(const float* samples, int64_t n,
                                    const std::vector<int64_t>& centers, FeatureMatrix* out) {
  Check(out != nullptr, "MelSpectrogram::PowerAtCenters: null output");
  Check(n == 0 || samples != nullptr, "MelSpectrogram::PowerAtCenters: null samples");
  const Eigen::Index rows = static_cast<Eigen::Index>(centers.size());
  if (out->rows() != rows || out->cols() != params_.n_mels) out->resize(rows, params_.n_mels);
  for (Eigen::Index r = 0; r < rows; ++r) {
    PowerOfFrame(samples, n, centers[static_cast<size_t>(r)], out->row(r).data());
  }
}

FeatureMatrix MelSpectrogram::PowerAtCenters(const float* samples, int64_t n,
                                             const std::vector<int64_t>& centers) {
  FeatureMatrix out;
  PowerAtCenters(samples, n, centers, &out);
  return out;
}

MelSpectrogram& ThreadLocalMelSpectrogram(int sample_rate, const MelParams& params) {
  // Most-recently-used first; a pipeline uses two or three parameter sets (features, onsets).
  constexpr size_t kMaxCached = 4;
  thread_local std::vector<std::unique_ptr<MelSpectrogram>> cache;
  for (size_t i = 0; i < cache.size(); ++i) {
    if (cache[i]->sample_rate() == sample_rate && cache[i]->params() == params) {
      if (i != 0)
        std::rotate(cache.begin(), cache.begin() + static_cast<long>(i),
                    cache.begin() + static_cast<long>(i) + 1);
      return *cache.front();
    }
  }
  auto fresh = std::make_unique<MelSpectrogram>(sample_rate, params);
  if (cache.size() == kMaxCached) cache.pop_back();
  cache.insert(cache.begin(), std::move(fresh));
  return *cache.front();
}

}  // namespace ikeer::io
