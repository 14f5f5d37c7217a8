// Short-time Fourier transform + mel filterbank: the mel *power* spectrum of audio frames centred
// at arbitrary sample positions, computed the way librosa does it so our features and onsets
// are comparable with the co-speech literature (EMAGE / BEAT2 use librosa).
//
// Conventions (librosa 0.10, `center=True`, `pad_mode='constant'`):
//   * the frame centred at sample c covers samples [c − n_fft/2, c − n_fft/2 + n_fft); samples
//     outside the signal are zeros;
//   * window: periodic Hann of `win_length` (scipy `get_window('hann', N, fftbins=True)`),
//     zero-padded symmetrically to n_fft (librosa `pad_center`);
//   * power spectrum |X[k]|², k = 0..n_fft/2, no scaling;
//   * mel filterbank = `librosa.filters.mel(htk=False)`: Slaney mel scale (linear below 1 kHz,
//     logarithmic above), n_mels + 2 edges evenly spaced in mel between fmin and fmax, triangles
//     on the FFT bin frequencies linspace(0, sr/2, n_fft/2 + 1); with `slaney_norm` each
//     triangle is scaled by 2 / (f[i+2] − f[i]) (constant area, librosa `norm='slaney'`).
//
// Speed: the window, the filterbank (stored sparsely, one contiguous run of bins per band) and
// the FFT plan (Eigen's kissfft, real-input half spectrum) are built once per MelSpectrogram;
// computing a frame allocates nothing.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

namespace ikeer::io {

// Row-major (frames × bins) float matrix: one row per analysis frame, rows contiguous — the
// memory layout of a C-order numpy array of shape (frames, n_mels).
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct MelParams {
  int n_fft = 1024;       // FFT size (even)
  int win_length = 1024;  // Hann window length, <= n_fft
  int n_mels = 80;
  double fmin = 0.0;     // Hz
  double fmax = 8000.0;  // Hz, <= sample_rate / 2
  bool slaney_norm = true;

  bool operator==(const MelParams& o) const {
    return n_fft == o.n_fft && win_length == o.win_length && n_mels == o.n_mels && fmin == o.fmin &&
           fmax == o.fmax && slaney_norm == o.slaney_norm;
  }
  bool operator!=(const MelParams& o) const { return !(*this == o); }
};

// Throws Error naming the offending field when `params` cannot be used at `sample_rate`.
void ValidateMelParams(const MelParams& params, int sample_rate);

// The Slaney mel scale (librosa `hz_to_mel` / `mel_to_hz` with htk=False).
double HzToMelSlaney(double hz);
double MelToHzSlaney(double mel);

// Dense (n_mels × (n_fft/2 + 1)) filterbank, numerically librosa.filters.mel(sr, n_fft, n_mels,
// fmin, fmax, htk=False, norm='slaney' or None), computed in double and rounded to float.
Eigen::MatrixXf MelFilterbank(int sample_rate, const MelParams& params);

// Mel power spectra of frames centred at given samples. Not thread-safe (it owns the FFT
// workspace): use one per thread, e.g. through ThreadLocalMelSpectrogram().
class MelSpectrogram {
 public:
  MelSpectrogram(int sample_rate, const MelParams& params);
  ~MelSpectrogram();
  MelSpectrogram(const MelSpectrogram&) = delete;
  MelSpectrogram& operator=(const MelSpectrogram&) = delete;

  int sample_rate() const { return sample_rate_; }
  const MelParams& params() const { return params_; }

  // Row r of the result is the mel power of the frame centred at sample centers[r] of
  // `samples` (size n). Centres may lie anywhere, even outside [0, n) (zeros are read there).
  FeatureMatrix PowerAtCenters(const float* samples, int64_t n,
                               const std::vector<int64_t>& centers);
  // Same, writing into `out` (resized to centers.size() × n_mels; no allocation when it
  // already has that shape).
  void PowerAtCenters(const float* samples, int64_t n, const std::vector<int64_t>& centers,
                      FeatureMatrix* out);

 private:
  struct Fft;  // hides the Eigen FFT header from includers
  void PowerOfFrame(const float* samples, int64_t n, int64_t center, float* mel_out);

  int sample_rate_;
  MelParams params_;
  std::vector<float> window_;  // n_fft, Hann centred
  // Sparse filterbank: band m has weights band_weights_[band_offset_[m] ..
  // band_offset_[m + 1]) on bins band_first_bin_[m] ...
  std::vector<int> band_first_bin_;
  std::vector<int> band_offset_;
  std::vector<float> band_weights_;
  std::unique_ptr<Fft> fft_;
  std::vector<float> frame_;                   // windowed frame, n_fft
  std::vector<std::complex<float>> spectrum_;  // n_fft/2 + 1
  std::vector<float> power_;                   // n_fft/2 + 1
};

// A MelSpectrogram for (sample_rate, params) owned by the calling thread, built on first use and
// cached (a few parameter sets per thread), so hot loops over many sequences pay the set-up once.
MelSpectrogram& ThreadLocalMelSpectrogram(int sample_rate, const MelParams& params);

}  // namespace ikeer::io
