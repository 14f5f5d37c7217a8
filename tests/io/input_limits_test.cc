// Files that claim to be huge: each must be refused (an ikeer::Error naming the file) or read as
// what it really holds — quickly, with bounded memory, never std::bad_alloc — under a memory cap
// (tests/common/memory_cap.h: RLIMIT_AS = current size + 512 MiB, a 30 s watchdog).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <cstring>
#include <string>

#include "common/memory_cap.h"
#include "common/test_util.h"
#include "io/audio.h"
#include "io/npy.h"
#include "io/npz.h"

namespace ikeer::testing {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kCap = int64_t{512} << 20;
constexpr int64_t kRssBound = int64_t{128} << 20;
constexpr int kTimeoutS = 30;

// A v1.0 .npy header for `descr`/`shape_text` followed by `payload` (the header lies about the
// data when the shape is larger than the payload).
std::string NpyWithHeader(const std::string& descr, const std::string& shape_text,
                          const std::string& payload) {
  std::string dict =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape_text + ", }";
  while ((10 + dict.size() + 1) % 64 != 0) dict += ' ';
  dict += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  return out + dict + payload;
}

void ExpectRefused(const CappedResult& r, const std::string& source) {
  EXPECT_EQ(r.outcome, CappedResult::kError) << Describe(r);
  EXPECT_THAT(r.message, HasSubstr(source)) << "the Error names the file";
  EXPECT_LT(r.rss_growth, kRssBound) << Describe(r);
}

// ---- .npy / .npz: a header claiming 10^12 elements ------------------------------------------
// (io/npy.* checks the payload against the claimed shape before allocating; the npy rewrite
// must keep it so.)

TEST(InputLimits, NpyHeaderClaimingAnArrayOf1e12ElementsIsRefused) {
  for (const std::string& shape :
       {std::string("(1000000000000,)"), std::string("(1000000, 1000000)"),
        std::string("(4611686018427387904, 4)")}) {
    const std::string bytes = NpyWithHeader("<f8", shape, std::string(64, '\0'));
    CappedResult r = RunUnderMemoryCap(
        [&] {
          const io::NpyArray a = io::ParseNpy(bytes, "claims.npy");
          return "parsed " + std::to_string(a.bytes.size()) + " bytes";
        },
        kCap, kTimeoutS);
    SCOPED_TRACE(shape);
    ExpectRefused(r, "claims.npy");
  }
}

TEST(InputLimits, NpzMemberClaimingAnArrayOf1e12ElementsIsRefused) {
  // The member's npy header lies; the zip layer is honest (numpy's layout via Python's zipfile).
  ScratchDir dir("limits-npz");
  const std::string member = NpyWithHeader("<f4", "(1000000000000, 165)", std::string(256, '\1'));
  WriteTextFile(dir / "member.npy", member);
  CommandResult py = RunPython(
      "import sys, zipfile\n"
      "with zipfile.ZipFile(sys.argv[2], 'w') as z:\n"
      "    i = zipfile.ZipInfo('poses.npy', date_time=(1980, 1, 1, 0, 0, 0))\n"
      "    z.writestr(i, open(sys.argv[1], 'rb').read())\n",
      (dir / "member.npy").string() + " " + (dir / "claims.npz").string());
  ASSERT_EQ(py.exit_code, 0) << py.output;
  const std::string path = (dir / "claims.npz").string();
  CappedResult r = RunUnderMemoryCap(
      [&] {
        const io::NpzFile npz = io::NpzFile::Read(path);
        return std::to_string(npz.Keys().size()) + " members";
      },
      kCap, kTimeoutS);
  ExpectRefused(r, "claims.npz");
}

// ---- audio: headers claiming hours -------------------------------------------------------
// libsndfile's header claims are never trusted for memory: io/audio.cc decodes to the end of
// what is there, so such a file yields its real content (or an Error), fast and small.

std::string FloatWav(uint32_t riff_claim, uint32_t data_claim, uint16_t channels,
                     const std::string& payload) {
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [](uint16_t v) { return std::string(reinterpret_cast<const char*>(&v), 2); };
  std::string fmt = u16(3) + u16(channels) + u32(16000) + u32(16000u * 4u * channels) +
                    u16(static_cast<uint16_t>(4 * channels)) + u16(32);
  return "RIFF" + u32(riff_claim) + "WAVE" + "fmt " + u32(16) + fmt + "data" + u32(data_claim) +
         payload;
}

TEST(InputLimits, WavWhoseHeaderClaimsHoursDecodesOnlyWhatTheFileHolds) {
  // data chunk: 0xfffffff0 bytes = 18.6 hours of 16 kHz float; the file holds 256 samples.
  const std::string wav = FloatWav(0xffffffffu, 0xfffffff0u, 1, std::string(256 * 4, '\0'));
  CappedResult r = RunUnderMemoryCap(
      [&] {
        const io::Audio a = io::DecodeAudio(wav, "hours.wav");
        return std::to_string(a.samples.size()) + " samples";
      },
      kCap, kTimeoutS);
  EXPECT_EQ(r.outcome, CappedResult::kReturned) << Describe(r);
  EXPECT_EQ(r.message, "256 samples") << Describe(r);
  EXPECT_LT(r.rss_growth, kRssBound) << Describe(r);
}

TEST(InputLimits, WavClaiming1024ChannelsDecodesInBoundedMemory) {
  // libsndfile's channel maximum: the decoder's block must not scale with the claim.
  const std::string wav = FloatWav(0xffffffffu, 0xfffffff0u, 1024, std::string(1024 * 4 * 3, '\0'));
  CappedResult r = RunUnderMemoryCap(
      [&] {
        const io::Audio a = io::DecodeAudio(wav, "channels.wav");
        return std::to_string(a.samples.size()) + " samples";
      },
      kCap, kTimeoutS);
  EXPECT_NE(r.outcome, CappedResult::kOtherException) << Describe(r);
  EXPECT_NE(r.outcome, CappedResult::kKilled) << Describe(r);
  EXPECT_LT(r.rss_growth, int64_t{32} << 20) << Describe(r);
}

// A real FLAC file (written by libsndfile) whose STREAMINFO then claims 2^34 - 1 frames
// (12.4 days at 16 kHz; the field is 36 bits) — it decodes to its 4000 real frames.
std::string FlacClaimingFrames(uint64_t claimed) {
  ScratchDir dir("limits-flac");
  const std::string path = (dir / "t.flac").string();
  SF_INFO info{};
  info.samplerate = 16000;
  info.channels = 1;
  info.format = SF_FORMAT_FLAC | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (f == nullptr) return "";
  std::vector<float> tone(4000);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * std::sin(0.1f * static_cast<float>(i));
  sf_writef_float(f, tone.data(), static_cast<sf_count_t>(tone.size()));
  sf_close(f);
  std::string bytes = ReadTextFile(path);
  // "fLaC", block header (4 bytes), STREAMINFO: bytes 18..25 hold rate(20) channels(3) bps(5)
  // and total samples(36), big-endian.
  uint64_t v = 0;
  for (int i = 18; i < 26; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[i]);
  v = (v & ~((uint64_t{1} << 36) - 1)) | (claimed & ((uint64_t{1} << 36) - 1));
  for (int i = 25; i >= 18; --i, v >>= 8) bytes[i] = static_cast<char>(v & 0xff);
  return bytes;
}

TEST(InputLimits, FlacWhoseStreamInfoClaimsDaysDecodesOnlyWhatTheFileHolds) {
  const std::string flac = FlacClaimingFrames((uint64_t{1} << 34) - 1);
  ASSERT_FALSE(flac.empty());
  CappedResult r = RunUnderMemoryCap(
      [&] {
        const io::Audio a = io::DecodeAudio(flac, "days.flac");
        return std::to_string(a.samples.size()) + " samples";
      },
      kCap, kTimeoutS);
  EXPECT_EQ(r.outcome, CappedResult::kReturned) << Describe(r);
  EXPECT_EQ(r.message, "4000 samples") << Describe(r);
  EXPECT_LT(r.rss_growth, kRssBound) << Describe(r);
}

}  // namespace
}  // namespace ikeer::testing
