// Fuzz target: an encoded audio file (io/audio.h DecodeAudio): libsndfile's format detection
// and decoders (WAV / RF64 / AIFF / FLAC / ...), downmix, the non-finite check and resampling.
// The first byte picks the target rate (0 = the file's own, 16000, 8000) and is not part of the
// file, so seeds start with it (tests/fuzz/make_corpus.py). Decoded audio must have a positive
// rate and finite samples; a header that claims hours of audio must not make the decoder
// reserve memory for them (libFuzzer's -malloc_limit_mb catches that).
#include <cmath>
#include <cstdint>

#include "fuzz_util.h"
#include "io/audio.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const int kRates[] = {0, 16000, 8000};
  const int rate = kRates[data[0] % 3];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  IKEER_FUZZ_EXPECT_ERROR({
    const ikeer::io::Audio a = ikeer::io::DecodeAudio(bytes, "fuzz.wav", rate);
    if (a.sample_rate <= 0 || (rate != 0 && a.sample_rate != rate)) {
      ikeer::fuzz::Unexpected("decoded audio has the wrong sample rate");
    }
    for (float s : a.samples) {
      if (!std::isfinite(s)) ikeer::fuzz::Unexpected("decoded audio has a non-finite sample");
    }
  });
  return 0;
}
