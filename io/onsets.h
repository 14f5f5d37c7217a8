// Audio onsets ("audio beats") for the BEAT2 beat-consistency metric (Align / BC): a
// re-implementation of `librosa.onset.onset_detect(y, sr=16000, hop_length=512, units='time')`
// with librosa 0.10 defaults, as the code of record (PantoMatrix EMAGE `utils/metric.py`,
// class `alignment`) calls it. Recipe (metrics.md):
//   1. STFT n_fft 2048, periodic Hann, centred with zero padding (frames T = 1 + ⌊N/512⌋),
//      power |X|²;
//   2. 128 Slaney mel bands with Slaney area normalisation, fmin 0, fmax 8000 (io/mel.h);
//   3. D = 10·log10(max(1e-10, M)), then D = max(D, max(D) − 80), the max over the whole input;
//   4. onset strength raw[k] = mean_f max(0, D[f, k+1] − D[f, k]); env = [0, 0, 0, raw…] cut to
//      T frames (librosa's lag-1 difference plus its n_fft / (2·hop) centring shift);
//   5. env −= min; env /= max + FLT_MIN; frame n is an onset iff env[n] > 0 and
//      env[n] ≥ mean(env[max(0, n−3) .. min(T−1, n+3)]) + 0.07 (librosa's peak_pick with its
//      16 kHz / hop-512 defaults: pre_max 0, post_max 1, pre_avg 3, post_avg 4, wait 0 — so no
//      local-maximum test and adjacent frames may all fire); time = n · 512 / 16000 s.
//
// Which audio: the input is analysed at 16 kHz. BEAT2's 16 kHz files are used directly (the
// paper-era code loads at 22.05 kHz and resamples back to 16 kHz first, which gives near-
// identical onsets; we do not reproduce that round trip). Audio at another rate is resampled
// to 16 kHz first (io/resample.h). Times are relative to the first sample given: to score the
// metric's window [2 s, end − 2 s], pass that slice, exactly as the code of record does.
//
// Numerics: spectra are computed in float (like librosa's float32 path), dB values and the
// envelope in double; a frame whose envelope lies within ~1e-6 of the threshold may therefore
// flip relative to librosa. Thread-safe.
#pragma once

#include <vector>

#include "io/audio.h"

namespace ikeer::io {

// The fixed analysis settings of the recipe above.
inline constexpr int kOnsetSampleRate = 16000;
inline constexpr int kOnsetHopLength = 512;
inline constexpr int kOnsetFftSize = 2048;
inline constexpr int kOnsetMels = 128;

// Steps 1–4: librosa's onset_strength (un-normalised), one value per STFT frame (T values;
// T = 1 + ⌊N/512⌋ samples at 16 kHz; empty for empty audio).
std::vector<double> OnsetStrength(const Audio& audio);

// Step 5 on an onset-strength envelope: the onset frame indices, increasing.
std::vector<int> PickOnsetFrames(const std::vector<double>& onset_strength);

// The whole recipe: onset times in seconds (frame · 0.032 s), increasing; empty for silence.
std::vector<double> DetectOnsetTimes(const Audio& audio);

}  // namespace ikeer::io
