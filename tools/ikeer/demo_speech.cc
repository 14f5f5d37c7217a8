#include "tools/ikeer/demo_speech.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "io/error.h"
#include "tools/ikeer/demo_corpus.h"

namespace ikeer::demo {
namespace {

// Vowel formants F1–F3 (Hz) of an adult male voice (Peterson & Barney's classic averages,
// rounded); other voices scale them with Voice::formant_scale.
struct Vowel {
  double f1, f2, f3;
};
constexpr Vowel kVowels[] = {
    {730, 1090, 2440},  // a
    {270, 2290, 3010},  // i
    {300, 870, 2240},   // u
    {530, 1840, 2480},  // e
    {570, 840, 2410},   // o
    {660, 1720, 2410},  // ae
    {490, 1350, 1690},  // er
    {520, 1190, 2390},  // uh
};
constexpr int kNumVowels = sizeof(kVowels) / sizeof(kVowels[0]);
constexpr double kFormantBandwidthHz[3] = {80.0, 100.0, 140.0};

// Klatt's digital resonator: y[n] = A x[n] + B y[n−1] + C y[n−2], unity gain at DC, so a
// cascade of them keeps the natural relative formant amplitudes.
class Resonator {
 public:
  void Set(double f_hz, double bandwidth_hz, double rate) {
    const double r = std::exp(-M_PI * bandwidth_hz / rate);
    c_ = -r * r;
    b_ = 2.0 * r * std::cos(2.0 * M_PI * f_hz / rate);
    a_ = 1.0 - b_ - c_;
  }
  double Step(double x) {
    const double y = a_ * x + b_ * y1_ + c_ * y2_;
    y2_ = y1_;
    y1_ = y;
    return y;
  }

 private:
  double a_ = 1.0, b_ = 0.0, c_ = 0.0, y1_ = 0.0, y2_ = 0.0;
};

// Rosenberg's glottal flow pulse over one period (phase p in [0, 1)): opening for 40 % of the
// period, closing for 16 %, closed for the rest.
double GlottalFlow(double p) {
  constexpr double kOpen = 0.40, kClose = 0.16;
  if (p < kOpen) return 0.5 * (1.0 - std::cos(M_PI * p / kOpen));
  if (p < kOpen + kClose) return std::cos(0.5 * M_PI * (p - kOpen) / kClose);
  return 0.0;
}

// Raised-cosine fade: 0 at x <= 0, 1 at x >= 1.
double Fade(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return 0.5 - 0.5 * std::cos(M_PI * x);
}

int64_t ToSample(double t_s, int64_t n) {
  return std::clamp<int64_t>(static_cast<int64_t>(std::llround(t_s * kDemoSampleRate)), 0, n);
}

}  // namespace

SpeechTrack SynthesizeSpeech(const Voice& voice, double duration_s, uint64_t seed) {
  Check(duration_s > 0.0 && duration_s < 3600.0, "SynthesizeSpeech: duration out of range");
  Check(voice.f0_hz > 40.0 && voice.f0_hz < 500.0, "SynthesizeSpeech: f0 out of range");
  DemoRandom plan_rng(seed);
  DemoRandom noise_rng(plan_rng.ChildSeed());
  const double rate = kDemoSampleRate;
  const int64_t n = static_cast<int64_t>(std::llround(duration_s * rate));

  SpeechTrack track;
  // Control tracks, one value per sample.
  std::vector<float> f0(n, static_cast<float>(voice.f0_hz));
  std::vector<float> voiced_gain(n, 0.0f);
  std::vector<float> frication_gain(n, 0.0f);
  std::vector<std::array<float, 3>> formants(n);
  {
    const Vowel& v0 = kVowels[0];
    const double s = voice.formant_scale;
    std::fill(formants.begin(), formants.end(),
              std::array<float, 3>{static_cast<float>(v0.f1 * s), static_cast<float>(v0.f2 * s),
                                   static_cast<float>(v0.f3 * s)});
  }

  // Plan phrases and syllables.
  double t = plan_rng.Uniform(0.15, 0.40);
  Vowel previous_vowel = kVowels[0];
  const double tail_s = 0.3;
  while (true) {
    const double remaining = duration_s - tail_s - t;
    if (remaining < 1.0) break;
    const double phrase_end_limit = t + std::min(plan_rng.Uniform(1.5, 4.0), remaining);
    const double phrase_gain = std::pow(10.0, plan_rng.Uniform(-6.0, 2.0) / 20.0);
    const double phrase_f0 = voice.f0_hz * plan_rng.Uniform(0.92, 1.08);
    const double vibrato_phase = plan_rng.Uniform(0.0, 2.0 * M_PI);
    Phrase phrase{t, t};
    std::vector<Syllable> phrase_syllables;
    double tau = t;
    while (true) {
      const bool stressed = plan_rng.Bernoulli(0.3);
      double dur = plan_rng.Uniform(0.75, 1.25) / voice.syllables_per_s;
      if (stressed) dur *= 1.15;
      if (tau + dur > phrase_end_limit && !phrase_syllables.empty()) break;
      Syllable syl;
      syl.start_s = tau;
      syl.duration_s = dur;
      syl.stressed = stressed;
      syl.amplitude = phrase_gain * (stressed ? 1.0 : plan_rng.Uniform(0.45, 0.75));
      phrase_syllables.push_back(syl);
      tau += dur;
    }
    if (phrase_syllables.size() >= 2) phrase_syllables.back().amplitude *= 0.7;  // final fall
    phrase.end_s = tau;

    for (const Syllable& syl : phrase_syllables) {
      // Optional unvoiced onset (a fricative or a burst), then the voiced nucleus, then a short
      // closure before the next syllable.
      const bool has_frication = plan_rng.Bernoulli(0.45);
      const double fric_s = has_frication ? plan_rng.Uniform(0.035, 0.08) : 0.0;
      const double gap_s = plan_rng.Uniform(0.015, 0.04);
      const double v0 = syl.start_s + fric_s;
      const double v1 = std::max(v0 + 0.04, syl.start_s + syl.duration_s - gap_s);
      const Vowel vowel = kVowels[plan_rng.UniformInt(0, kNumVowels - 1)];
      const double fric_gain = 0.25 * syl.amplitude * plan_rng.Uniform(0.6, 1.2);

      const int64_t f_begin = ToSample(syl.start_s, n), f_end = ToSample(v0, n);
      for (int64_t i = f_begin; i < f_end; ++i) {
        const double x = static_cast<double>(i - f_begin) / std::max<int64_t>(1, f_end - f_begin);
        frication_gain[i] = static_cast<float>(fric_gain * std::sin(M_PI * x));
      }
      const int64_t v_begin = ToSample(v0, n), v_end = ToSample(v1, n);
      const double phrase_len = std::max(1e-3, phrase.end_s - phrase.start_s);
      for (int64_t i = v_begin; i < v_end; ++i) {
        const double ts = i / rate;
        const double since = ts - v0, until = v1 - ts;
        const double env =
            Fade(since / 0.025) * Fade(until / 0.05) * (1.0 - 0.2 * since / (v1 - v0));
        voiced_gain[i] = static_cast<float>(syl.amplitude * env);
        // F0: phrase declination, a stress bump, a little vibrato.
        const double u = (ts - phrase.start_s) / phrase_len;
        const double bump = syl.stressed ? 0.12 * std::sin(M_PI * since / (v1 - v0)) : 0.0;
        const double vib = 0.02 * std::sin(2.0 * M_PI * 5.5 * ts + vibrato_phase);
        f0[i] = static_cast<float>(phrase_f0 * (1.08 - 0.16 * u) * (1.0 + bump) * (1.0 + vib));
        // Formants glide from the previous vowel over the first 50 ms (coarticulation).
        const double w = Fade(since / 0.05);
        const double s = voice.formant_scale;
        formants[i] = {static_cast<float>(s * ((1 - w) * previous_vowel.f1 + w * vowel.f1)),
                       static_cast<float>(s * ((1 - w) * previous_vowel.f2 + w * vowel.f2)),
                       static_cast<float>(s * ((1 - w) * previous_vowel.f3 + w * vowel.f3))};
      }
      previous_vowel = vowel;
      track.syllables.push_back(syl);
    }
    track.phrases.push_back(phrase);
    t = phrase.end_s + plan_rng.Uniform(0.2, 0.8);
  }

  // Voiced part: glottal flow derivative (the lip radiation makes it a derivative) plus a
  // little aspiration, through the formant cascade.
  std::vector<double> voiced(n, 0.0), frication(n, 0.0);
  Resonator r1, r2, r3;
  double phase = 0.0, flow_prev = 0.0;
  double x1 = 0.0, x2 = 0.0;  // white-noise history for the high-passed frication
  for (int64_t i = 0; i < n; ++i) {
    if (i % 16 == 0) {  // formants move slowly; updating every 1 ms is plenty
      r1.Set(formants[i][0], kFormantBandwidthHz[0] * voice.formant_scale, rate);
      r2.Set(formants[i][1], kFormantBandwidthHz[1] * voice.formant_scale, rate);
      r3.Set(formants[i][2], kFormantBandwidthHz[2] * voice.formant_scale, rate);
    }
    phase += f0[i] / rate;
    if (phase >= 1.0) phase -= 1.0;
    const double flow = GlottalFlow(phase);
    const double white = noise_rng.Uniform(-1.0, 1.0);
    const double source = voiced_gain[i] * ((flow - flow_prev) + 0.01 * white);
    flow_prev = flow;
    voiced[i] = r3.Step(r2.Step(r1.Step(source)));
    // Second difference of white noise: a +12 dB/octave hiss, like /s/ or a release burst.
    frication[i] = frication_gain[i] * 0.25 * (white - 2.0 * x1 + x2);
    x2 = x1;
    x1 = white;
  }
  double peak = 0.0;
  for (double v : voiced) peak = std::max(peak, std::abs(v));
  const double voiced_scale = peak > 0.0 ? 0.55 / peak : 0.0;

  track.audio.sample_rate = kDemoSampleRate;
  track.audio.samples.resize(n);
  double out_peak = 0.0;
  std::vector<double> mix(n);
  for (int64_t i = 0; i < n; ++i) {
    const double floor_noise = 5e-4 * noise_rng.Uniform(-1.0, 1.0);
    mix[i] = voiced_scale * voiced[i] + 0.5 * frication[i] + floor_noise;
    out_peak = std::max(out_peak, std::abs(mix[i]));
  }
  const double final_scale = out_peak > 0.6 ? 0.6 / out_peak : 1.0;
  for (int64_t i = 0; i < n; ++i) track.audio.samples[i] = static_cast<float>(final_scale * mix[i]);
  return track;
}

}  // namespace ikeer::demo
