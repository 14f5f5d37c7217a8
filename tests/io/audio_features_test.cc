// Mel features on the motion clock and the energy envelope E_a. Oracles: an independent numpy
// implementation (Slaney filterbank from the metrics.md formula, np.fft.rfft, periodic Hann,
// frame centres from exact integer arithmetic), hand-derived mel-band edges for a 1 kHz tone,
// hand-computed logs, and the geometry of where a click falls relative to frame windows.
#include "io/audio_features.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "io/mel.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;

Audio Noise(int n, double amplitude, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, amplitude);
  Audio a;
  a.sample_rate = 16000;
  a.samples.resize(static_cast<size_t>(n));
  for (float& s : a.samples) s = static_cast<float>(g(rng));
  return a;
}

void WriteRawFloats(const std::string& path, const std::vector<float>& x) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(x.data()),
            static_cast<std::streamsize>(x.size() * sizeof(float)));
}

std::vector<double> ReadRawDoubles(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::vector<double> v(static_cast<size_t>(in.tellg()) / sizeof(double));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 8));
  return v;
}

TEST(FrameCenterSample, IsTheRoundedExactRationalTime) {
  // Integer oracle: round(i * 16000 / 30) = floor((2 * i * 16000 + 30) / 60).
  for (int64_t i = 0; i < 200000; i += 7) {
    ASSERT_EQ(FrameCenterSample(i, 16000, 30.0), (2 * i * 16000 + 30) / 60) << "frame " << i;
  }
  EXPECT_EQ(FrameCenterSample(1, 16000, 30.0), 533);   // 533.33
  EXPECT_EQ(FrameCenterSample(2, 16000, 30.0), 1067);  // 1066.67
  EXPECT_EQ(FrameCenterSample(1906, 16000, 30.0), 1016533);
}

TEST(AudioForMotion, TrimsLongAudioAndPadsShortAudio) {
  Audio a = Noise(16000 * 2 + 8960, 0.1, 1);     // 2.56 s: like BEAT2, longer than the motion
  AudioSpan span = AudioForMotion(a, 60, 30.0);  // 2 s of motion
  EXPECT_EQ(span.audio.samples.size(), 32000u);
  EXPECT_FALSE(span.audio_shorter);
  EXPECT_DOUBLE_EQ(span.overlap_s, 2.0);
  EXPECT_TRUE(std::equal(span.audio.samples.begin(), span.audio.samples.end(), a.samples.begin()));

  AudioSpan longer = AudioForMotion(a, 91, 30.0);  // 3.0333 s of motion
  ASSERT_EQ(longer.audio.samples.size(), static_cast<size_t>((2 * 91 * 16000 + 30) / 60));
  EXPECT_TRUE(longer.audio_shorter);
  EXPECT_DOUBLE_EQ(longer.overlap_s, a.duration_s());
  for (size_t i = 0; i < longer.audio.samples.size(); ++i) {
    ASSERT_EQ(longer.audio.samples[i], i < a.samples.size() ? a.samples[i] : 0.0f);
  }
  EXPECT_THROW(AudioForMotion(a, -1, 30.0), Error);
  EXPECT_THROW(AudioForMotion(a, 10, 0.0), Error);
}

// Independent numpy mel power at motion frames. argv: signal.f32 out.f64 frames fps_num
// n_fft win_length n_mels fmin fmax slaney(0/1).
constexpr char kMelOracle[] = R"py(
import sys, numpy as np
x = np.fromfile(sys.argv[1], dtype='<f4').astype(np.float64)
frames, fps = int(sys.argv[3]), int(sys.argv[4])
n_fft, win, n_mels = int(sys.argv[5]), int(sys.argv[6]), int(sys.argv[7])
fmin, fmax, slaney = float(sys.argv[8]), float(sys.argv[9]), sys.argv[10] == '1'
sr = 16000
def mel(f):   # Slaney: linear below 1 kHz, log above (metrics.md)
    f = np.asarray(f, dtype=np.float64)
    return np.where(f < 1000, f / (200 / 3),
                    15 + np.log(np.maximum(f, 1e-9) / 1000) / (np.log(6.4) / 27))
def hz(m):
    m = np.asarray(m, dtype=np.float64)
    return np.where(m < 15, m * (200 / 3), 1000 * np.exp((m - 15) * (np.log(6.4) / 27)))
edges = hz(np.linspace(mel(fmin), mel(fmax), n_mels + 2))
bins = np.arange(n_fft // 2 + 1) * sr / n_fft
fb = np.zeros((n_mels, bins.size))
for m in range(n_mels):
    a, b, c = edges[m], edges[m + 1], edges[m + 2]
    fb[m] = np.clip(np.minimum((bins - a) / (b - a), (c - bins) / (c - b)), 0, None)
    if slaney:
        fb[m] *= 2 / (c - a)
w = np.zeros(n_fft)
off = (n_fft - win) // 2
w[off:off + win] = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(win) / win)   # periodic Hann
pad = np.concatenate([np.zeros(n_fft), x, np.zeros(n_fft + 2 * sr)])
out = np.zeros((frames, n_mels))
for i in range(frames):
    c = (2 * i * sr + fps) // (2 * fps)          # round(i * sr / fps), exact integers
    seg = pad[c - n_fft // 2 + n_fft : c - n_fft // 2 + 2 * n_fft]
    out[i] = fb @ (np.abs(np.fft.rfft(seg * w)) ** 2)
out.astype('<f8').tofile(sys.argv[2])
)py";

void CompareWithNumpy(const Audio& audio, int frames, const MelParams& p) {
  ScratchDir dir("mel");
  WriteRawFloats((dir / "x.f32").string(), audio.samples);
  const std::string args = (dir / "x.f32").string() + " " + (dir / "mel.f64").string() + " " +
                           std::to_string(frames) + " 30 " + std::to_string(p.n_fft) + " " +
                           std::to_string(p.win_length) + " " + std::to_string(p.n_mels) + " " +
                           std::to_string(p.fmin) + " " + std::to_string(p.fmax) + " " +
                           (p.slaney_norm ? "1" : "0");
  auto r = RunPython(kMelOracle, args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> expected = ReadRawDoubles((dir / "mel.f64").string());
  ASSERT_EQ(expected.size(), static_cast<size_t>(frames) * p.n_mels);

  const FeatureMatrix ours = MelPowerAtFrames(audio, frames, 30.0, p);
  ASSERT_EQ(ours.rows(), frames);
  ASSERT_EQ(ours.cols(), p.n_mels);
  double worst = 0.0;
  int zero_rows = 0;
  for (int i = 0; i < frames; ++i) {
    double row_max = 0.0;
    for (int m = 0; m < p.n_mels; ++m) row_max = std::max(row_max, expected[i * p.n_mels + m]);
    if (row_max == 0.0) ++zero_rows;
    for (int m = 0; m < p.n_mels; ++m) {
      const double e = expected[i * p.n_mels + m];
      const double err = std::abs(ours(i, m) - e) / (std::abs(e) + 1e-6 * row_max + 1e-30);
      worst = std::max(worst, err);
      if (row_max == 0.0) {
        ASSERT_EQ(ours(i, m), 0.0f) << "frame " << i << " beyond the audio";
      }
    }
  }
  EXPECT_LT(worst, 1e-4);
  // The oracle's frames must include some wholly past the end of the audio (zero padding).
  EXPECT_GT(zero_rows, 0);
}

TEST(MelPowerAtFrames, MatchesNumpyOnNoiseWithDefaultParams) {
  // 1.3 s of audio, 45 frames (1.5 s): the last frames are partly or wholly beyond the end.
  CompareWithNumpy(Noise(20800, 0.3, 2), 45, MelParams());
}

TEST(MelPowerAtFrames, MatchesNumpyWithNonDefaultParams) {
  MelParams p;
  p.n_fft = 2048;
  p.win_length = 1600;  // shorter than n_fft: the window is centred in the FFT frame
  p.n_mels = 128;
  p.fmin = 50.0;
  p.fmax = 7600.0;
  p.slaney_norm = false;
  CompareWithNumpy(Noise(20800, 0.3, 3), 45, p);
}

TEST(MelPowerAtFrames, A1kHzSinePeaksInTheMelBandContaining1kHz) {
  Audio a;
  a.sample_rate = 16000;
  a.samples.resize(16000);
  for (int i = 0; i < 16000; ++i)
    a.samples[i] = static_cast<float>(std::sin(2 * M_PI * 1000.0 * i / 16000));
  const FeatureMatrix mel = MelPowerAtFrames(a, 30, 30.0);
  // Band edges by hand: 82 points evenly spaced in Slaney mel between mel(0) = 0 and
  // mel(8000) = 15 + ln(8) / (ln(6.4) / 27); 1000 Hz is mel 15 exactly.
  const double mel_max = 15.0 + std::log(8.0) / (std::log(6.4) / 27.0);
  for (int frame = 5; frame < 25; ++frame) {
    Eigen::Index best;
    mel.row(frame).maxCoeff(&best);
    const double lo = mel_max * best / 81.0, hi = mel_max * (best + 2) / 81.0;
    EXPECT_LT(lo, 15.0) << "frame " << frame << " band " << best;
    EXPECT_GT(hi, 15.0) << "frame " << frame << " band " << best;
    // Far bands (> 10 bands away) see only window leakage.
    for (int m = 0; m < 80; ++m) {
      if (std::abs(m - best) > 10) {
        EXPECT_LT(mel(frame, m), 1e-6 * mel(frame, best)) << "frame " << frame << " band " << m;
      }
    }
  }
}

TEST(EnergyEnvelope, IsLogOfTheRowSumPlusEpsilon) {
  FeatureMatrix m(3, 4);
  m << 1, 2, 3, 4,  //
      0, 0, 0, 0,   //
      0.5, 0.25, 0.125, 0.125;
  Eigen::VectorXd e = EnergyEnvelope(m);
  ASSERT_EQ(e.size(), 3);
  EXPECT_DOUBLE_EQ(e[0], std::log(10.000001));
  EXPECT_DOUBLE_EQ(e[1], std::log(1e-6));
  EXPECT_DOUBLE_EQ(e[2], std::log(1.000001));
  FeatureMatrix l = LogMel(m);
  EXPECT_NEAR(l(0, 2), std::log(3.000001), 1e-6);
  EXPECT_NEAR(l(1, 0), std::log(1e-6), 1e-5);
  EXPECT_NEAR(l(2, 3), std::log(0.125001), 1e-6);
}

TEST(EnergyEnvelope, OrdersSilenceQuietAndLoudSegments) {
  // 1 s silence, 1 s quiet noise (σ = 0.01), 1 s loud noise (σ = 0.3).
  Audio a;
  a.sample_rate = 16000;
  a.samples.assign(16000, 0.0f);
  Audio quiet = Noise(16000, 0.01, 4), loud = Noise(16000, 0.3, 5);
  a.samples.insert(a.samples.end(), quiet.samples.begin(), quiet.samples.end());
  a.samples.insert(a.samples.end(), loud.samples.begin(), loud.samples.end());
  const Eigen::VectorXd e = EnergyEnvelope(MelPowerAtFrames(a, 90, 30.0));
  // Frames whose whole 1024-sample window lies inside one segment (±2 frames from each edge).
  for (int i = 2; i < 28; ++i) EXPECT_DOUBLE_EQ(e[i], std::log(1e-6)) << "silent frame " << i;
  for (int i = 32; i < 58; ++i) {
    EXPECT_GT(e[i], std::log(1e-6) + 5) << "quiet frame " << i;
    for (int j = 62; j < 88; ++j) ASSERT_GT(e[j], e[i] + 5) << "loud " << j << " vs quiet " << i;
  }
  // Noise power scales with σ²: (0.3 / 0.01)² = 900, i.e. log ratio ≈ 6.8.
  EXPECT_NEAR(e.segment(62, 26).mean() - e.segment(32, 26).mean(), std::log(900.0), 0.2);
}

TEST(MelPowerAtFrames, AClickIsSeenOnlyByTheFrameCentredOnIt) {
  // Frame 45 is centred at sample 24000; frames 44 and 46 at 23467 and 24533, more than
  // n_fft / 2 = 512 samples away, so their windows do not reach the click.
  Audio a;
  a.sample_rate = 16000;
  a.samples.assign(48000, 0.0f);
  a.samples[24000] = 1.0f;
  const Eigen::VectorXd e = EnergyEnvelope(MelPowerAtFrames(a, 90, 30.0));
  for (int i = 0; i < 90; ++i) {
    if (i == 45) {
      EXPECT_GT(e[i], std::log(1e-6) + 5);
    } else {
      EXPECT_DOUBLE_EQ(e[i], std::log(1e-6)) << "frame " << i;
    }
  }
}

TEST(MelPowerAtFrames, ThreadsAgreeWithOneThreadAndTheExplicitObject) {
  const Audio a = Noise(48000, 0.2, 6);
  const FeatureMatrix reference = MelPowerAtFrames(a, 90, 30.0);
  MelSpectrogram direct(16000, MelParams());
  std::vector<int64_t> centers;
  for (int i = 0; i < 90; ++i) centers.push_back(FrameCenterSample(i, 16000, 30.0));
  EXPECT_EQ(direct.PowerAtCenters(a.samples.data(), 48000, centers), reference);

  std::vector<FeatureMatrix> results(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 5; ++rep) results[t] = MelPowerAtFrames(a, 90, 30.0);
    });
  }
  for (auto& th : threads) th.join();
  for (const FeatureMatrix& r : results) EXPECT_EQ(r, reference);
}

TEST(MelPowerAtFrames, RejectsBadArguments) {
  const Audio a = Noise(1000, 0.1, 7);
  EXPECT_THROW(MelPowerAtFrames(a, -1, 30.0), Error);
  EXPECT_THROW(MelPowerAtFrames(a, 10, 0.0), Error);
  MelParams p;
  p.fmax = 9000.0;  // above Nyquist of 16 kHz audio
  EXPECT_THAT([&] { MelPowerAtFrames(a, 10, 30.0, p); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("fmax")));
  p = MelParams();
  p.n_fft = 1023;
  EXPECT_THAT([&] { MelPowerAtFrames(a, 10, 30.0, p); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("n_fft")));
  p = MelParams();
  p.win_length = 2048;
  EXPECT_THROW(MelPowerAtFrames(a, 10, 30.0, p), Error);
  EXPECT_EQ(MelPowerAtFrames(a, 0, 30.0).rows(), 0);
}

TEST(MelPowerAtFrames, Throughput) {
  // 5 minutes of audio at 30 fps; reported, not asserted (build types differ).
  const Audio a = Noise(16000 * 300, 0.2, 8);
  MelPowerAtFrames(a, 10, 30.0);  // warm the per-thread cache
  // CPU time as well as wall time: on a shared machine the wall clock mostly measures the queue.
  const std::clock_t cpu_start = std::clock();
  const auto start = std::chrono::steady_clock::now();
  const FeatureMatrix mel = MelPowerAtFrames(a, 9000, 30.0);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  RecordProperty("mel_frames_per_wall_second", std::to_string(9000 / wall));
  RecordProperty("mel_frames_per_cpu_second", std::to_string(9000 / cpu));
  std::printf("MelPowerAtFrames (n_fft 1024, 80 mels): %.0f frames/s wall, %.0f frames/s CPU\n",
              9000 / wall, 9000 / cpu);
  EXPECT_EQ(mel.rows(), 9000);
}

}  // namespace
}  // namespace ikeer::io
