#include "io/resample.h"

#include <samplerate.h>

#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::io {

Audio Resample(const Audio& audio, int target_rate) {
  Check(audio.sample_rate > 0,
        "Resample: invalid source sample rate " + std::to_string(audio.sample_rate));
  Check(target_rate > 0, "Resample: invalid target sample rate " + std::to_string(target_rate));
  if (target_rate == audio.sample_rate) return audio;
  const double ratio = static_cast<double>(target_rate) / audio.sample_rate;
  Check(src_is_valid_ratio(ratio) != 0, "Resample: unsupported ratio " +
                                            std::to_string(audio.sample_rate) + " Hz -> " +
                                            std::to_string(target_rate) + " Hz");
  Audio out;
  out.sample_rate = target_rate;
  const long n_in = static_cast<long>(audio.samples.size());
  const long n_out = std::lround(static_cast<double>(n_in) * ratio);
  if (n_in == 0) return out;

  // A little slack beyond n_out so libsamplerate is never short of room.
  out.samples.assign(static_cast<size_t>(n_out + 64), 0.0f);
  SRC_DATA data{};
  data.data_in = audio.samples.data();
  data.input_frames = n_in;
  data.data_out = out.samples.data();
  data.output_frames = static_cast<long>(out.samples.size());
  data.src_ratio = ratio;
  data.end_of_input = 1;
  int err = src_simple(&data, SRC_SINC_BEST_QUALITY, 1);
  if (err != 0) throw Error(std::string("Resample: libsamplerate failed: ") + src_strerror(err));
  // Zeros already fill anything libsamplerate did not produce; trim to the exact length.
  out.samples.resize(static_cast<size_t>(n_out));
  // Finite input can still overflow the filter: float samples near FLT_MAX (a float WAV is not
  // bounded to [-1, 1]) sum to infinity (found by the audio fuzz target).
  for (size_t i = 0; i < out.samples.size(); ++i) {
    if (!std::isfinite(out.samples[i])) {
      throw Error("Resample: " + std::to_string(audio.sample_rate) + " Hz -> " +
                  std::to_string(target_rate) + " Hz gives a non-finite sample at frame " +
                  std::to_string(i) + " (input samples too large to filter)");
    }
  }
  return out;
}

}  // namespace ikeer::io
