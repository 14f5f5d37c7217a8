// Audio features on the motion's clock: the audio span that belongs to a motion clip, the mel
// power spectrum sampled at every motion frame, its log (the log-mel feature stored in shards)
// and the audio energy envelope E_a that the IK-EER energy-envelope loss aligns with motion.
//
// Time alignment (beat2.md): motion frame i is at t_i = i / fps and corresponds to audio sample
// round(i · rate / fps), computed per frame from the exact product — never by accumulating a
// per-frame hop, which would drift (16000 / 30 = 533.33… samples per frame). Audio is usually
// a little longer than the motion, sometimes shorter; nothing here assumes equal lengths.
//
// E_a (method.md, metrics.md): E_a(t) = log(Σ_{m=1..80} S[m, t] + 1e-6) with S the 80-bin *mel
// power* spectrogram (method.md calls S "log-Mel", but taking the log of a sum of logs would
// make no sense; the log is applied once, here). Natural logarithm throughout.
//
// All functions are thread-safe; MelPowerAtFrames reuses a per-thread MelSpectrogram.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "io/audio.h"
#include "io/mel.h"

namespace ikeer::io {

// The epsilon inside both logs (method.md: ε = 1e-6).
inline constexpr double kLogMelEpsilon = 1e-6;

// Sample index round(frame · sample_rate / fps) of motion frame `frame` (half away from zero).
int64_t FrameCenterSample(int64_t frame, int sample_rate, double fps);

// The audio that accompanies motion frames [0, frames) at `fps`: samples
// [0, round(frames · rate / fps)), zero-padded where the audio ends early.
struct AudioSpan {
  Audio audio;                 // exactly round(frames · rate / fps) samples
  double overlap_s = 0.0;      // seconds covered by real audio: min(audio, motion) duration
  bool audio_shorter = false;  // true when zero padding was needed
};
AudioSpan AudioForMotion(const Audio& audio, int frames, double fps);

// Mel power spectrogram at the motion's frame times: row i is the STFT frame centred at
// FrameCenterSample(i) (conventions in io/mel.h; zeros beyond the signal). Shape
// (frames × n_mels). Throws Error for frames < 0, fps <= 0 or unusable params.
FeatureMatrix MelPowerAtFrames(const Audio& audio, int frames, double fps,
                               const MelParams& params = MelParams());

// log(mel_power + 1e-6), element-wise, natural log.
FeatureMatrix LogMel(const FeatureMatrix& mel_power);

// E_a[t] = log(Σ_m mel_power[t, m] + 1e-6), one value per row (the sum is taken in double).
Eigen::VectorXd EnergyEnvelope(const FeatureMatrix& mel_power);

}  // namespace ikeer::io
