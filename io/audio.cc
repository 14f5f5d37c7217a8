#include "io/audio.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/resample.h"

namespace ikeer::io {
namespace {

// libsndfile reports open failures through a process-wide slot (sf_strerror(nullptr)); the lock
// keeps one thread's message from being replaced by another's.
std::mutex& SndfileOpenMutex() {
  static std::mutex mutex;
  return mutex;
}

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

// Virtual I/O over bytes in memory. Reading uses a view; writing grows a string and supports
// the seek-back libsndfile does to patch the RIFF sizes on close.
struct MemoryFile {
  const char* read_data = nullptr;
  std::string* write_data = nullptr;
  sf_count_t size = 0;
  sf_count_t pos = 0;
};

sf_count_t MemLength(void* user) { return static_cast<MemoryFile*>(user)->size; }

sf_count_t MemSeek(sf_count_t offset, int whence, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  sf_count_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? f->pos : f->size;
  sf_count_t target = base + offset;
  if (target < 0) return -1;
  f->pos = target;
  return f->pos;
}

sf_count_t MemRead(void* ptr, sf_count_t count, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  if (f->read_data == nullptr || f->pos >= f->size || count <= 0) return 0;
  sf_count_t n = std::min(count, f->size - f->pos);
  std::memcpy(ptr, f->read_data + f->pos, static_cast<size_t>(n));
  f->pos += n;
  return n;
}

sf_count_t MemWrite(const void* ptr, sf_count_t count, void* user) {
  auto* f = static_cast<MemoryFile*>(user);
  if (f->write_data == nullptr || count <= 0) return 0;
  sf_count_t end = f->pos + count;
  if (end > static_cast<sf_count_t>(f->write_data->size())) {
    f->write_data->resize(static_cast<size_t>(end), '\0');
  }
  std::memcpy(&(*f->write_data)[static_cast<size_t>(f->pos)], ptr, static_cast<size_t>(count));
  f->pos = end;
  f->size = std::max(f->size, end);
  return count;
}

sf_count_t MemTell(void* user) { return static_cast<MemoryFile*>(user)->pos; }

SF_VIRTUAL_IO MemoryIo() {
  SF_VIRTUAL_IO io;
  io.get_filelen = &MemLength;
  io.seek = &MemSeek;
  io.read = &MemRead;
  io.write = &MemWrite;
  io.tell = &MemTell;
  return io;
}

SndfileHandle OpenVirtual(MemoryFile* file, int mode, SF_INFO* info, const std::string& source,
                          const char* what) {
  SF_VIRTUAL_IO io = MemoryIo();
  std::lock_guard<std::mutex> lock(SndfileOpenMutex());
  SNDFILE* handle = sf_open_virtual(&io, mode, info, file);
  if (handle == nullptr) {
    throw Error(source + ": " + what + ": " + sf_strerror(nullptr));
  }
  return SndfileHandle(handle);
}

}  // namespace

Audio DecodeAudio(std::string_view bytes, const std::string& source, int target_rate) {
  Check(target_rate >= 0,
        source + ": target sample rate must be >= 0, got " + std::to_string(target_rate));
  Check(!bytes.empty(), source + ": empty file (0 bytes), not audio");
  MemoryFile file;
  file.read_data = bytes.data();
  file.size = static_cast<sf_count_t>(bytes.size());
  SF_INFO info{};  // format 0: detect from the header
  SndfileHandle handle = OpenVirtual(&file, SFM_READ, &info, source, "cannot read audio");
  Check(info.channels > 0, source + ": audio has no channels");
  Check(info.samplerate > 0, source + ": audio has an invalid sample rate");

  // Read in blocks until the end rather than trusting `info.frames`: it is only a header claim
  // (a FLAC STREAMINFO may claim 2^36 frames, a WAV data chunk 4 GiB, in a file of a few kB).
  // Memory therefore follows what the file actually decodes to, never what it claims: the
  // block holds 64 Ki samples whatever the channel count (up to libsndfile's 1024), and the
  // up-front reservation is capped by the encoded size (one frame per input byte covers every
  // PCM and float layout; compressed files grow the vector as they decode).
  const int channels = info.channels;
  const sf_count_t block_frames = std::max<sf_count_t>(1, (sf_count_t{1} << 16) / channels);
  std::vector<float> block(static_cast<size_t>(block_frames * channels));
  Audio audio;
  audio.sample_rate = info.samplerate;
  if (info.frames > 0) {
    audio.samples.reserve(static_cast<size_t>(
        std::min<sf_count_t>(info.frames, static_cast<sf_count_t>(bytes.size()))));
  }
  for (;;) {
    sf_count_t got = sf_readf_float(handle.get(), block.data(), block_frames);
    if (got <= 0) break;
    for (sf_count_t i = 0; i < got; ++i) {
      const float* frame = &block[static_cast<size_t>(i * channels)];
      float sum = 0.0f;
      for (int c = 0; c < channels; ++c) sum += frame[c];
      float mono = channels == 1 ? sum : sum / static_cast<float>(channels);
      if (!std::isfinite(mono)) {
        throw Error(source + ": non-finite sample at frame " +
                    std::to_string(audio.samples.size()));
      }
      audio.samples.push_back(mono);
    }
  }
  if (sf_error(handle.get()) != SF_ERR_NO_ERROR) {
    throw Error(source + ": error while decoding audio: " + sf_strerror(handle.get()));
  }
  if (target_rate != 0 && target_rate != audio.sample_rate) {
    try {
      audio = Resample(audio, target_rate);
    } catch (const Error& e) {
      throw Error(source + ": " + e.what());
    }
  }
  return audio;
}

Audio ReadAudio(const std::string& path, int target_rate) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such audio file");
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, not audio");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open audio file for reading");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": read error");
  return DecodeAudio(bytes, path, target_rate);
}

std::string EncodeWavFloat(const Audio& audio) {
  Check(audio.sample_rate > 0,
        "EncodeWavFloat: invalid sample rate " + std::to_string(audio.sample_rate));
  std::string bytes;
  MemoryFile file;
  file.write_data = &bytes;
  SF_INFO info{};
  info.samplerate = audio.sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  {
    SndfileHandle handle = OpenVirtual(&file, SFM_WRITE, &info, "EncodeWavFloat", "cannot encode");
    // The PEAK chunk holds time(NULL): two encodes of the same audio would differ.
    sf_command(handle.get(), SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
    const sf_count_t n = static_cast<sf_count_t>(audio.samples.size());
    if (n > 0 && sf_writef_float(handle.get(), audio.samples.data(), n) != n) {
      throw Error(std::string("EncodeWavFloat: write failed: ") + sf_strerror(handle.get()));
    }
  }  // sf_close patches the header sizes
  return bytes;
}

void WriteWavFloat(const std::string& path, const Audio& audio) {
  std::string bytes;
  try {
    bytes = EncodeWavFloat(audio);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace ikeer::io
