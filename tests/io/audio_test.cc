// Audio reading / writing / resampling. Fixtures are written here with libsndfile's own API
// (not with the code under test) in every format BEAT2-adjacent corpora use; oracles are the
// integer sample values written, Python's `wave` module, a hand-written RIFF parser in Python,
// and the analytic sine for resampling.
#include "io/audio.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "io/resample.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;

// A deterministic test signal in [-0.9, 0.9]: a few sines plus seeded noise.
std::vector<float> TestSignal(int n, int rate, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-0.1, 0.1);
  std::vector<float> x(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    double t = static_cast<double>(i) / rate;
    x[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * 220 * t) +
                              0.3 * std::sin(2 * M_PI * 1330 * t + 0.4) + noise(rng));
  }
  return x;
}

// Opens a file for writing with libsndfile directly (the fixture writer, independent of
// io/audio.cc).
SNDFILE* OpenForWrite(const std::string& path, int format, int rate, int channels) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (f == nullptr)
    ADD_FAILURE() << "fixture: cannot write " << path << ": " << sf_strerror(nullptr);
  return f;
}

void WriteFloatFile(const std::string& path, int format, int rate, int channels,
                    const std::vector<float>& interleaved) {
  SNDFILE* f = OpenForWrite(path, format, rate, channels);
  ASSERT_NE(f, nullptr);
  sf_count_t frames = static_cast<sf_count_t>(interleaved.size() / channels);
  ASSERT_EQ(sf_writef_float(f, interleaved.data(), frames), frames);
  sf_close(f);
}

// Integer PCM fixtures: the exact integer codes are known, so the expected float read is
// code / 2^(bits-1) (libsndfile's normalisation) with no rounding question on the write side.
std::vector<int32_t> QuantiseTo(const std::vector<float>& x, int bits) {
  const double full = std::ldexp(1.0, bits - 1) - 1.0;
  std::vector<int32_t> codes(x.size());
  for (size_t i = 0; i < x.size(); ++i) codes[i] = static_cast<int32_t>(std::lround(x[i] * full));
  return codes;
}

void WritePcmFile(const std::string& path, int format, int rate, int bits,
                  const std::vector<int32_t>& codes) {
  SNDFILE* f = OpenForWrite(path, format, rate, 1);
  ASSERT_NE(f, nullptr);
  const sf_count_t n = static_cast<sf_count_t>(codes.size());
  if (bits == 16) {
    std::vector<short> s(codes.begin(), codes.end());
    ASSERT_EQ(sf_write_short(f, s.data(), n), n);
  } else {
    // sf_write_int takes full-scale int32 and keeps the top `bits` bits.
    std::vector<int> s(codes.size());
    for (size_t i = 0; i < codes.size(); ++i) s[i] = codes[i] * (1 << (32 - bits));
    ASSERT_EQ(sf_write_int(f, s.data(), n), n);
  }
  sf_close(f);
}

void WriteRawFloats(const std::string& path, const std::vector<float>& x) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(x.data()),
            static_cast<std::streamsize>(x.size() * sizeof(float)));
}

TEST(ReadAudio, FloatWavIsReadBitExact) {
  ScratchDir dir("audio");
  const std::vector<float> x = TestSignal(8000, 16000, 1);
  const std::string path = (dir / "f32.wav").string();
  WriteFloatFile(path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 1, x);
  Audio a = ReadAudio(path);
  EXPECT_EQ(a.sample_rate, 16000);
  ASSERT_EQ(a.samples.size(), x.size());
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(a.samples[i], x[i]) << "sample " << i;
  EXPECT_DOUBLE_EQ(a.duration_s(), 0.5);
}

struct PcmCase {
  const char* name;
  int format;
  int bits;
};

TEST(ReadAudio, PcmWavAndFlacAreReadWithinQuantisation) {
  const PcmCase cases[] = {
      {"pcm16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16},
      {"pcm24.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 24},
      {"pcm32.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_32, 32},
      {"pcm16.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 16},
      {"pcm24.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_24, 24},
  };
  ScratchDir dir("audio");
  const std::vector<float> x = TestSignal(4000, 16000, 2);
  for (const PcmCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = (dir / c.name).string();
    const std::vector<int32_t> codes = QuantiseTo(x, c.bits);
    WritePcmFile(path, c.format, 16000, c.bits, codes);
    Audio a = ReadAudio(path);
    ASSERT_EQ(a.samples.size(), x.size());
    EXPECT_EQ(a.sample_rate, 16000);
    const double lsb = std::ldexp(1.0, -(c.bits - 1));
    double max_code_err = 0.0, max_signal_err = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double expected = static_cast<double>(codes[i]) * lsb;
      max_code_err = std::max(max_code_err, std::abs(a.samples[i] - expected));
      max_signal_err = std::max(max_signal_err, std::abs(a.samples[i] - double{x[i]}));
    }
    // float holds 24 significant bits, so 32-bit codes are only float-exact to ~6e-8.
    EXPECT_LE(max_code_err, std::max(1e-7, 1e-3 * lsb));
    // Quantisation: half an LSB of rounding plus the 2^(b-1)-1 vs 2^(b-1) scale difference.
    EXPECT_LE(max_signal_err, 1.5 * lsb + 1e-7);
  }
}

TEST(ReadAudio, StereoIsDownmixedToTheMean) {
  ScratchDir dir("audio");
  const std::vector<float> left = TestSignal(3000, 16000, 3);
  const std::vector<float> right = TestSignal(3000, 16000, 4);
  std::vector<float> interleaved;
  for (size_t i = 0; i < left.size(); ++i) {
    interleaved.push_back(left[i]);
    interleaved.push_back(right[i]);
  }
  const std::string path = (dir / "stereo.wav").string();
  WriteFloatFile(path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 2, interleaved);
  Audio a = ReadAudio(path);
  ASSERT_EQ(a.samples.size(), left.size());
  for (size_t i = 0; i < left.size(); ++i) {
    ASSERT_NEAR(a.samples[i], 0.5 * (double{left[i]} + right[i]), 1e-7) << "frame " << i;
  }
}

// Zero crossings (linear interpolation) of x in [begin, end): their times in samples.
std::vector<double> ZeroCrossings(const std::vector<float>& x, size_t begin, size_t end) {
  std::vector<double> t;
  for (size_t i = begin; i + 1 < end; ++i) {
    if ((x[i] < 0) != (x[i + 1] < 0)) t.push_back(i + x[i] / (double{x[i]} - x[i + 1]));
  }
  return t;
}

TEST(ReadAudio, A44kSineIsResampledTo16kKeepingFrequencyAmplitudeAndPhase) {
  ScratchDir dir("audio");
  const int rate = 44100, n = 44100;  // 1 s
  std::vector<float> x(n);
  for (int i = 0; i < n; ++i) x[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * 440 * i / rate));
  const std::string path = (dir / "sine44k.wav").string();
  WriteFloatFile(path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, rate, 1, x);

  Audio native = ReadAudio(path, 0);
  EXPECT_EQ(native.sample_rate, rate);
  EXPECT_EQ(native.samples.size(), static_cast<size_t>(n));

  Audio a = ReadAudio(path);  // default target 16 kHz
  EXPECT_EQ(a.sample_rate, 16000);
  ASSERT_EQ(a.samples.size(), 16000u);  // round(44100 * 16000 / 44100)

  // Away from the edges (filter start-up), sample k must be the same sine at time k / 16000:
  // this checks frequency, amplitude and that the converter adds no delay.
  double max_err = 0.0, peak = 0.0;
  for (int k = 800; k < 15200; ++k) {
    double expected = 0.5 * std::sin(2 * M_PI * 440 * k / 16000.0);
    max_err = std::max(max_err, std::abs(a.samples[k] - expected));
    peak = std::max(peak, std::abs(double{a.samples[k]}));
  }
  EXPECT_LT(max_err, 1e-3);
  EXPECT_NEAR(peak, 0.5, 1e-3);

  // Frequency from zero crossings: (crossings − 1) half-periods between first and last.
  std::vector<double> zc = ZeroCrossings(a.samples, 800, 15200);
  ASSERT_GT(zc.size(), 100u);
  const double freq = (zc.size() - 1) / (2.0 * (zc.back() - zc.front()) / 16000.0);
  EXPECT_NEAR(freq, 440.0, 0.05);
}

TEST(Resample, LengthIsExactAndSameRateIsACopy) {
  Audio a;
  a.sample_rate = 22050;
  a.samples = TestSignal(22051, 22050, 5);
  EXPECT_EQ(Resample(a, 16000).samples.size(),
            static_cast<size_t>(std::lround(22051 * 16000.0 / 22050)));
  EXPECT_EQ(Resample(a, 48000).samples.size(),
            static_cast<size_t>(std::lround(22051 * 48000.0 / 22050)));
  Audio same = Resample(a, 22050);
  EXPECT_EQ(same.samples, a.samples);
  Audio empty;
  EXPECT_TRUE(Resample(empty, 8000).samples.empty());
  EXPECT_THROW(Resample(a, 0), Error);
  EXPECT_THROW(Resample(a, 22050 * 300), Error);  // ratio beyond libsamplerate's 256
}

TEST(ReadAudio, Pcm16AgreesWithPythonWaveModule) {
  ScratchDir dir("audio");
  const std::vector<float> x = TestSignal(2000, 16000, 6);
  const std::string path = (dir / "pcm16.wav").string();
  WritePcmFile(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 16, QuantiseTo(x, 16));
  Audio a = ReadAudio(path);

  const std::string script = R"py(
import sys, wave, numpy as np
with wave.open(sys.argv[1], 'rb') as w:
    assert w.getnchannels() == 1 and w.getsampwidth() == 2, 'unexpected layout'
    print(w.getframerate())
    codes = np.frombuffer(w.readframes(w.getnframes()), dtype='<i2')
ours = np.fromfile(sys.argv[2], dtype='<f4')
assert codes.size == ours.size, (codes.size, ours.size)
print(int(np.max(np.abs(codes.astype(np.float64) - ours.astype(np.float64) * 32768.0))))
)py";
  const std::string ours_path = (dir / "ours.f32").string();
  WriteRawFloats(ours_path, a.samples);
  auto r = RunPython(script, path + " " + ours_path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "16000\n0\n");
}

TEST(WavFloat, OurFileIsBeat2sFormatByAHandWrittenRiffParser) {
  ScratchDir dir("audio");
  Audio a;
  a.sample_rate = 16000;
  a.samples = TestSignal(1601, 16000, 7);
  const std::string path = (dir / "ours.wav").string();
  WriteWavFloat(path, a);
  WriteRawFloats((dir / "expected.f32").string(), a.samples);

  // Parses the RIFF chunk list by hand (Python's `wave` cannot read format tag 3).
  const std::string script = R"py(
import struct, sys, numpy as np
data = open(sys.argv[1], 'rb').read()
assert data[0:4] == b'RIFF' and data[8:12] == b'WAVE', 'not RIFF/WAVE'
assert struct.unpack('<I', data[4:8])[0] == len(data) - 8, 'RIFF size field'
pos, chunks, fmt, samples = 12, [], None, None
while pos + 8 <= len(data):
    cid, size = data[pos:pos+4], struct.unpack('<I', data[pos+4:pos+8])[0]
    body = data[pos+8:pos+8+size]
    chunks.append(cid.decode())
    if cid == b'fmt ':
        fmt = struct.unpack('<HHIIHH', body[:16])
    if cid == b'data':
        samples = np.frombuffer(body, dtype='<f4')
    pos += 8 + size + (size & 1)
tag, channels, rate, byte_rate, block_align, bits = fmt
expected = np.fromfile(sys.argv[2], dtype='<f4')
print('tag=%d channels=%d rate=%d bits=%d byte_rate=%d block_align=%d' %
      (tag, channels, rate, bits, byte_rate, block_align))
print('chunks=' + ','.join(chunks))
print('n=%d equal=%s' % (samples.size, np.array_equal(samples, expected)))
)py";
  auto r = RunPython(script, path + " " + (dir / "expected.f32").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("tag=3 channels=1 rate=16000 bits=32 byte_rate=64000 block_align=4\n"));
  // No PEAK chunk (it would carry a wall-clock timestamp). libsndfile reserves the PEAK space
  // when the file is opened and fills it with a PAD chunk once PEAK is switched off.
  EXPECT_THAT(r.output, HasSubstr("chunks=fmt ,fact,PAD ,data\n"));
  EXPECT_THAT(r.output, HasSubstr("n=1601 equal=True\n"));
}

TEST(WavFloat, EncodingIsDeterministicAndRoundTrips) {
  ScratchDir dir("audio");
  Audio a;
  a.sample_rate = 16000;
  a.samples = TestSignal(5000, 16000, 8);
  const std::string bytes = EncodeWavFloat(a);
  EXPECT_EQ(EncodeWavFloat(a), bytes);
  const std::string path = (dir / "a.wav").string();
  WriteWavFloat(path, a);
  EXPECT_EQ(ReadTextFile(path), bytes);

  Audio back = DecodeAudio(bytes, "memory.wav");
  EXPECT_EQ(back.sample_rate, 16000);
  EXPECT_EQ(back.samples, a.samples);

  Audio empty;
  Audio empty_back = DecodeAudio(EncodeWavFloat(empty), "empty.wav");
  EXPECT_TRUE(empty_back.samples.empty());
}

TEST(ReadAudio, ErrorsNameThePath) {
  ScratchDir dir("audio");
  const std::string missing = (dir / "missing.wav").string();
  const std::string text = (dir / "notes.wav").string();
  const std::string empty = (dir / "empty.wav").string();
  WriteTextFile(text, "this is a text file, not audio at all\n");
  WriteTextFile(empty, "");
  for (const std::string& path : {missing, text, empty}) {
    try {
      ReadAudio(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
    }
  }
  // A float WAV holding NaN is rejected too (it would poison every feature downstream).
  const std::string nan_path = (dir / "nan.wav").string();
  WriteFloatFile(nan_path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 1, {0.0f, NAN, 0.0f});
  EXPECT_THAT([&] { ReadAudio(nan_path); },
              ::testing::ThrowsMessage<Error>(HasSubstr("nan.wav: non-finite sample at frame 1")));
  // A truncated header (first 20 bytes of a real WAV).
  Audio a;
  a.samples = TestSignal(100, 16000, 9);
  EXPECT_THROW(DecodeAudio(EncodeWavFloat(a).substr(0, 20), "cut.wav"), Error);
}

}  // namespace
}  // namespace ikeer::io
