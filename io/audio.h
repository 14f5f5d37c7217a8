// Speech audio as the pipeline sees it: one mono float track at a known sample rate, read from
// WAV/FLAC (any channel count, any rate) and written back in exactly BEAT2's format.
//
// BEAT2 ships `wave16k/<id>.wav` as 16 kHz mono 32-bit IEEE-float WAV (format tag 3), which
// many simple readers (e.g. Python's `wave`) reject; everything here goes through libsndfile,
// which reads it, PCM 16/24/32 WAV and FLAC alike. Samples are normalised floats: PCM is
// scaled by libsndfile to [-1, 1), float files are passed through unchanged.
//
// Reading policy:
//   * multi-channel files are downmixed to mono by the per-frame mean of the channels;
//   * a file at another rate is resampled to `target_rate` (io/resample.h: libsamplerate,
//     SRC_SINC_BEST_QUALITY); `target_rate = 0` keeps the file's own rate;
//   * a valid file with zero frames gives an empty Audio (callers decide whether that is fatal);
//   * missing, empty (0-byte), unreadable or non-audio input, or non-finite samples, throw
//     ikeer::Error naming the path.
//
// Writing policy: 32-bit float mono WAV. Chunks: `fmt ` (16 bytes, format tag 3), `fact`, `PAD `,
// `data`. libsndfile's PEAK chunk is switched off because it carries a wall-clock timestamp
// (libsndfile then fills the space it had reserved for PEAK with a PAD chunk, which every RIFF
// reader skips); the bytes are therefore a pure function of (sample_rate, samples). The
// in-memory encoder exists because the shard writer stores `.audio.wav` members inside tar files.
//
// All functions are thread-safe (no shared state besides a lock around libsndfile's global
// error slot).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ikeer::io {

struct Audio {
  int sample_rate = 16000;     // Hz
  std::vector<float> samples;  // mono

  double duration_s() const {
    return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0.0;
  }
};

// BEAT2's audio rate; the default target of ReadAudio.
inline constexpr int kBeat2SampleRate = 16000;

// Reads any libsndfile-readable file (WAV float/PCM, FLAC, ...). See the policy above.
Audio ReadAudio(const std::string& path, int target_rate = kBeat2SampleRate);

// The same from an encoded file held in memory (e.g. a tar member); `source` names it in errors.
Audio DecodeAudio(std::string_view bytes, const std::string& source,
                  int target_rate = kBeat2SampleRate);

// 32-bit float mono WAV bytes of `audio` (deterministic; see above).
std::string EncodeWavFloat(const Audio& audio);

// Writes EncodeWavFloat(audio) to `path` atomically (io/atomic_file.h; errors name the path).
void WriteWavFloat(const std::string& path, const Audio& audio);

}  // namespace ikeer::io
