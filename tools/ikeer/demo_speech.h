// Speech-like audio for the demo corpus: a small formant synthesiser (Klatt-style cascade of
// resonators on a glottal-pulse source) that produces phrases of voiced syllables with a
// moving F0, unvoiced noise bursts, pauses and varying loudness. It is not intelligible
// speech; it has the properties the pipeline measures (a syllabic energy envelope at
// 3–5 syllables/s, onsets, phrase/pause structure, a harmonic spectrum shaped by formants).
#pragma once

#include <cstdint>
#include <vector>

#include "io/audio.h"

namespace ikeer::demo {

// A speaker's invented voice.
struct Voice {
  double f0_hz = 120.0;        // mean fundamental frequency (≈ 100–130 male, 180–220 female)
  double formant_scale = 1.0;  // vocal-tract length factor applied to the vowel formants
  double syllables_per_s = 4.0;  // speaking rate
};

// One synthesised syllable (times in seconds from the start of the audio).
struct Syllable {
  double start_s = 0.0;
  double duration_s = 0.0;
  double amplitude = 0.0;  // linear gain of the voiced nucleus (phrase gain × stress)
  bool stressed = false;
};

struct Phrase {
  double start_s = 0.0;
  double end_s = 0.0;
};

struct SpeechTrack {
  io::Audio audio;  // mono, kDemoSampleRate
  std::vector<Syllable> syllables;
  std::vector<Phrase> phrases;
};

// `duration_s` seconds of speech: a short lead-in silence, phrases of 1.5–4 s separated by
// pauses of 0.2–0.8 s, a quiet noise floor (≈ −66 dBFS) everywhere so the log-energy of the
// pauses stays finite, voiced peaks at 0.55 and no sample above 0.6. Deterministic in `seed`.
SpeechTrack SynthesizeSpeech(const Voice& voice, double duration_s, uint64_t seed);

}  // namespace ikeer::demo
