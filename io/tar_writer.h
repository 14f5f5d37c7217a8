// Uncompressed tar archives with reproducible bytes, the container of WebDataset shards.
//
// Written through libarchive in "restricted pax" format: a plain ustar header for every member
// whose name fits ustar (all WebDataset members of this project do), and a pax extended header
// only where ustar cannot say it (names longer than ustar's 100 + 155 characters). Python's
// `tarfile`, GNU tar and WebDataset read both. Every header field that could leak the
// environment is pinned — mtime 0, uid/gid 0, empty uname/gname, mode 0644, regular file — and
// members appear in insertion order, so the same members always give the same bytes.
//
// The archive is not padded to tar's traditional 10240-byte record: it ends right after the two
// zero blocks of the end-of-archive marker. That keeps the file size predictable
// (`EntrySize` per member + `kEndOfArchiveBytes`), which the shard writer needs to respect a
// byte limit exactly; readers do not need the padding.
//
//   ikeer::io::TarWriter tar("/out/.train-000-00000.tar.tmp-42");
//   tar.Add("2_scott_0_1_1.motion.npy", npy_bytes);
//   tar.Add("2_scott_0_1_1.json", json_text);
//   tar.Close();  // writes the end marker, fsyncs, closes; throws Error on any failure
//
// A writer destroyed without Close() leaves a truncated archive behind (no end marker) and
// never flushes what libarchive still buffered; write to a temporary name and rename after
// Close() when readers must never see a partial file (curation::ShardWriter does).
//
// Not thread-safe: one writer per thread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

struct archive;

namespace ikeer::io {

class TarWriter {
 public:
  // Size of the end-of-archive marker (two zero blocks) that Close() appends.
  static constexpr uint64_t kEndOfArchiveBytes = 1024;
  // Largest member ustar's size field holds (8 GiB - 1); larger members are rejected rather
  // than silently switching header layout.
  static constexpr uint64_t kMaxMemberBytes = 077777777777ULL;

  // Creates (or truncates) `path` with mode 0644. Throws Error naming the path on failure.
  explicit TarWriter(std::string path);
  ~TarWriter();
  TarWriter(const TarWriter&) = delete;
  TarWriter& operator=(const TarWriter&) = delete;

  // Appends a regular-file member. `name` must be non-empty printable ASCII (libarchive's
  // handling of other bytes depends on the process locale, which would break reproducibility);
  // it is stored verbatim, so callers choose WebDataset names themselves.
  void Add(const std::string& name, std::string_view bytes);

  // Bytes the archive occupies so far: every member's header and padded data, plus the end
  // marker once closed. After Close() this equals the file size.
  uint64_t bytes_written() const { return bytes_written_; }
  int64_t members() const { return members_; }
  const std::string& path() const { return path_; }

  // Writes the end marker, flushes, fsyncs the file and closes it. Throws Error on failure.
  void Close();

  // The exact number of bytes `Add(name, <size bytes>)` appends: header(s) plus data padded to
  // 512 bytes. Measured with libarchive itself, so it stays right for pax headers too.
  static uint64_t EntrySize(const std::string& name, uint64_t size);

 private:
  std::string path_;
  int fd_ = -1;
  archive* archive_ = nullptr;
  bool closed_ = false;
  bool failed_ = false;  // a write failed; the archive is unusable
  uint64_t bytes_written_ = 0;
  int64_t members_ = 0;
};

// Reads every regular-file member of a tar archive (any tar dialect libarchive knows, optionally
// compressed), in archive order, as (name, bytes). Throws Error naming the path and the member
// on a truncated or corrupt archive.
std::vector<std::pair<std::string, std::string>> ReadTar(const std::string& path);

}  // namespace ikeer::io
