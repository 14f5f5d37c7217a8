// Sample-rate conversion of mono audio, so that audio recorded at 44.1 / 48 kHz (or
// paper-era pipelines that load at 22.05 kHz) lines up with BEAT2's 16 kHz features.
//
// Uses libsamplerate's SRC_SINC_BEST_QUALITY converter (band-limited sinc, ~97 dB stop-band):
// speed hardly matters because BEAT2 audio is already 16 kHz and is never resampled in a normal
// run, while quality does for the rare foreign file. The converter is phase-compensated (no
// group delay), so sample k of the output is the signal at time k / target_rate — the alignment
// with motion frames survives resampling. The output has exactly
// round(N · target_rate / sample_rate) samples (libsamplerate's own count is trimmed or
// zero-padded by at most a few samples to make the length a pure function of N and the rates).
// Thread-safe.
#pragma once

#include "io/audio.h"

namespace ikeer::io {

// Returns `audio` converted to `target_rate` (a copy when the rates already agree). Throws
// Error for non-positive rates or a ratio libsamplerate does not support (outside 1/256..256).
Audio Resample(const Audio& audio, int target_rate);

}  // namespace ikeer::io
