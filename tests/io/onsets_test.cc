// Audio onsets for the BEAT2 Align/BC metric. Oracles: an independent numpy implementation of
// the metrics.md recipe (librosa 0.10 onset_detect at 16 kHz / hop 512), the known positions
// of clicks, and silence.
#include "io/onsets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/resample.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;

constexpr double kHop = 512.0 / 16000.0;  // 0.032 s

Audio ClickTrain(double duration_s, int rate, std::vector<double>* click_times) {
  Audio a;
  a.sample_rate = rate;
  a.samples.assign(static_cast<size_t>(duration_s * rate), 0.0f);
  for (double t = 0.25; t < duration_s - 0.1; t += 0.5) {
    const size_t s = static_cast<size_t>(std::lround(t * rate));
    a.samples[s] = 1.0f;
    click_times->push_back(static_cast<double>(s) / rate);
  }
  return a;
}

// Syllable-like bursts: voiced harmonic tones (f0 90–220 Hz, attack/decay envelope) of
// 80–300 ms, pauses of 40–300 ms, some fricative (differentiated white noise) bursts and a
// low noise floor. Seeded, so the oracle comparison is reproducible.
Audio SpeechLike(double duration_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const int rate = 16000;
  Audio a;
  a.sample_rate = rate;
  a.samples.assign(static_cast<size_t>(duration_s * rate), 0.0f);
  for (float& s : a.samples) s = static_cast<float>(1e-3 * g(rng));
  size_t pos = static_cast<size_t>(0.1 * rate);
  while (pos < a.samples.size()) {
    const size_t len = static_cast<size_t>((0.08 + 0.22 * u(rng)) * rate);
    const double f0 = 90.0 + 130.0 * u(rng), amp = 0.05 + 0.5 * u(rng);
    const bool fricative = u(rng) < 0.25;
    double prev = 0.0;
    for (size_t i = 0; i < len && pos + i < a.samples.size(); ++i) {
      const double t = static_cast<double>(i) / rate, frac = static_cast<double>(i) / len;
      const double env = std::min(1.0, frac / 0.1) * std::pow(1.0 - frac, 1.5);
      double v;
      if (fricative) {
        const double w = g(rng);
        v = 0.5 * (w - prev);
        prev = w;
      } else {
        v = 0.0;
        for (int h = 1; h <= 8; ++h) v += std::sin(2 * M_PI * f0 * h * t + h) / h;
        v *= 0.4;
      }
      a.samples[pos + i] += static_cast<float>(amp * env * v);
    }
    pos += len + static_cast<size_t>((0.04 + 0.26 * u(rng)) * rate);
  }
  return a;
}

// metrics.md's recipe in numpy, written from the spec (float64 throughout). argv: signal.f32
// env.f64 onsets.txt. onsets.txt: one line per frame, "<frame> <is_onset> <margin>", margin =
// env_norm − (local mean + 0.07), so near-ties can be recognised.
constexpr char kOnsetOracle[] = R"py(
import sys, numpy as np
def mel(f):
    f = np.asarray(f, dtype=np.float64)
    return np.where(f < 1000, f / (200 / 3),
                    15 + np.log(np.maximum(f, 1e-9) / 1000) / (np.log(6.4) / 27))
def hz(m):
    m = np.asarray(m, dtype=np.float64)
    return np.where(m < 15, m * (200 / 3), 1000 * np.exp((m - 15) * (np.log(6.4) / 27)))
x = np.fromfile(sys.argv[1], dtype='<f4').astype(np.float64)
sr, hop, n_fft, n_mels = 16000, 512, 2048, 128
T = 1 + len(x) // hop
edges = hz(np.linspace(mel(0.0), mel(8000.0), n_mels + 2))
bins = np.linspace(0, sr / 2, n_fft // 2 + 1)
fb = np.zeros((n_mels, bins.size))
for m in range(n_mels):
    a, b, c = edges[m:m + 3]
    fb[m] = np.clip(np.minimum((bins - a) / (b - a), (c - bins) / (c - b)), 0, None) * 2 / (c - a)
w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n_fft) / n_fft)
pad = np.concatenate([np.zeros(n_fft // 2), x, np.zeros(n_fft)])
frames = np.stack([pad[k * hop:k * hop + n_fft] for k in range(T)])
M = (np.abs(np.fft.rfft(frames * w, axis=1)) ** 2) @ fb.T
D = 10 * np.log10(np.maximum(1e-10, M))
D = np.maximum(D, D.max() - 80)
raw = np.maximum(0, D[1:] - D[:-1]).mean(axis=1)
env = np.concatenate([np.zeros(3), raw])[:T]
env.astype('<f8').tofile(sys.argv[2])
with open(sys.argv[3], 'w') as out:
    if env.any():
        e = env - env.min()
        e = e / (e.max() + 1.1754944e-38)
        for n in range(T):
            thr = e[max(0, n - 3):min(T, n + 4)].mean() + 0.07
            out.write('%d %d %.9g\n' % (n, int(e[n] > 0 and e[n] >= thr), e[n] - thr))
)py";

struct OracleResult {
  std::vector<double> env;
  std::vector<int> onsets;
  std::vector<double> margin;
};

OracleResult RunOracle(const Audio& a) {
  ScratchDir dir("onsets");
  {
    std::ofstream out((dir / "x.f32").string(), std::ios::binary);
    out.write(reinterpret_cast<const char*>(a.samples.data()),
              static_cast<std::streamsize>(a.samples.size() * sizeof(float)));
  }
  auto r = RunPython(kOnsetOracle, (dir / "x.f32").string() + " " + (dir / "env.f64").string() +
                                       " " + (dir / "onsets.txt").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  OracleResult result;
  std::ifstream env_in((dir / "env.f64").string(), std::ios::binary | std::ios::ate);
  result.env.resize(static_cast<size_t>(env_in.tellg()) / sizeof(double));
  env_in.seekg(0);
  env_in.read(reinterpret_cast<char*>(result.env.data()),
              static_cast<std::streamsize>(result.env.size() * sizeof(double)));
  std::ifstream txt((dir / "onsets.txt").string());
  int frame, is_onset;
  double margin;
  while (txt >> frame >> is_onset >> margin) {
    if (is_onset) result.onsets.push_back(frame);
    result.margin.push_back(margin);
  }
  return result;
}

void ExpectAgreesWithOracle(const Audio& a, int min_onsets) {
  const OracleResult oracle = RunOracle(a);
  const std::vector<double> env = OnsetStrength(a);
  ASSERT_EQ(env.size(), oracle.env.size());
  ASSERT_EQ(env.size(), 1 + a.samples.size() / 512);
  double env_max = 0.0, worst = 0.0;
  for (double v : oracle.env) env_max = std::max(env_max, v);
  for (size_t i = 0; i < env.size(); ++i) worst = std::max(worst, std::abs(env[i] - oracle.env[i]));
  EXPECT_LT(worst, 1e-4 * env_max) << "onset strength (dB) differs from numpy";

  const std::vector<int> ours = PickOnsetFrames(env);
  EXPECT_GE(static_cast<int>(oracle.onsets.size()), min_onsets);
  // Same decisions everywhere except where numpy itself is within 1e-5 of the threshold.
  std::vector<bool> ours_set(env.size(), false), theirs_set(env.size(), false);
  for (int f : ours) ours_set[f] = true;
  for (int f : oracle.onsets) theirs_set[f] = true;
  int ties = 0;
  for (size_t n = 0; n < env.size(); ++n) {
    if (ours_set[n] == theirs_set[n]) continue;
    ASSERT_LT(std::abs(oracle.margin[n]), 1e-5) << "frame " << n << " decided differently";
    ++ties;
  }
  EXPECT_LE(ties, 1);
  const std::vector<double> times = DetectOnsetTimes(a);
  ASSERT_EQ(times.size(), ours.size());
  for (size_t i = 0; i < ours.size(); ++i) EXPECT_DOUBLE_EQ(times[i], ours[i] * kHop);
}

TEST(DetectOnsetTimes, AgreesWithNumpyOnSpeechLikeAudio) {
  ExpectAgreesWithOracle(SpeechLike(8.0, 11), 10);
}

TEST(DetectOnsetTimes, AgreesWithNumpyOnAnotherSeedAndAnOddLength) {
  Audio a = SpeechLike(5.0, 12);
  a.samples.resize(a.samples.size() - 333);  // not a multiple of the hop
  ExpectAgreesWithOracle(a, 5);
}

TEST(DetectOnsetTimes, AgreesWithNumpyOnAClickTrain) {
  std::vector<double> clicks;
  ExpectAgreesWithOracle(ClickTrain(5.0, 16000, &clicks), 9);
}

// librosa reports a click in the first frame whose (centred) window reaches it, shifted by its
// n_fft / (2·hop) centring correction: at most one hop after the click; the next frame (a
// second, smaller rise as the click moves to the window centre) may fire too.
void ExpectOnsetsAtClicks(const std::vector<double>& onsets, const std::vector<double>& clicks) {
  for (double c : clicks) {
    bool found = false;
    for (double t : onsets) found = found || (t >= c - 1e-9 && t <= c + kHop + 1e-9);
    EXPECT_TRUE(found) << "no onset within one hop after the click at " << c << " s";
  }
  for (double t : onsets) {
    double nearest = 1e9;
    for (double c : clicks) nearest = std::min(nearest, std::abs(t - c));
    EXPECT_LE(nearest, 2 * kHop + 1e-9) << "onset at " << t << " s is not at a click";
  }
}

TEST(DetectOnsetTimes, FindsEveryClickOfAClickTrain) {
  std::vector<double> clicks;
  const Audio a = ClickTrain(5.0, 16000, &clicks);
  ASSERT_EQ(clicks.size(), 10u);
  const std::vector<double> onsets = DetectOnsetTimes(a);
  EXPECT_GE(onsets.size(), clicks.size());
  ExpectOnsetsAtClicks(onsets, clicks);
}

TEST(DetectOnsetTimes, ResamplesOtherRatesTo16kFirst) {
  std::vector<double> clicks;
  const Audio a = ClickTrain(5.0, 32000, &clicks);
  ExpectOnsetsAtClicks(DetectOnsetTimes(a), clicks);
}

TEST(DetectOnsetTimes, SilenceAndEmptyAudioHaveNoOnsets) {
  Audio silence;
  silence.samples.assign(16000 * 3, 0.0f);
  EXPECT_TRUE(DetectOnsetTimes(silence).empty());
  const std::vector<double> env = OnsetStrength(silence);
  EXPECT_EQ(env.size(), 1u + 48000 / 512);
  for (double v : env) EXPECT_EQ(v, 0.0);
  Audio empty;
  EXPECT_TRUE(OnsetStrength(empty).empty());
  EXPECT_TRUE(DetectOnsetTimes(empty).empty());
  EXPECT_TRUE(PickOnsetFrames({0.0, 0.0, 0.0}).empty());
}

TEST(PickOnsetFrames, FollowsThePeakRuleByHand) {
  // env (already in [0, 1]); frame 5 = 1.0: window mean over frames 2..8 = (1 + 0.2) / 7 =
  // 0.171 → threshold 0.241 → onset; frame 6 = 0.2: mean (1.2) / 7 + 0.07 = 0.241 > 0.2 → not.
  // Frame 12 = 0.5 alone near the end: window 9..13 (truncated) → 0.5/5 + 0.07 = 0.17 → onset.
  std::vector<double> env(14, 0.0);
  env[5] = 1.0;
  env[6] = 0.2;
  env[12] = 0.5;
  EXPECT_EQ(PickOnsetFrames(env), (std::vector<int>{5, 12}));
  // Neighbours can all fire (no local-maximum test): a plateau of three equal values in zeros.
  std::vector<double> plateau(20, 0.0);
  plateau[8] = plateau[9] = plateau[10] = 1.0;
  EXPECT_EQ(PickOnsetFrames(plateau), (std::vector<int>{8, 9, 10}));
}

}  // namespace
}  // namespace ikeer::io
