// NumPy `.npz` archives (np.savez / np.savez_compressed): a zip of `<key>.npy` members.
//
// Reading and writing go through libarchive (zip members stored or deflated); no hand-written
// zip parsing. Errors name the archive path and, where it applies, the member: a truncated
// archive, a corrupt member (CRC / inflate failure), a missing key, a non-.npy member, a
// duplicate member.
//
// Reading uses libarchive's *seekable* zip reader only, which starts from the central
// directory at the end of the file. The streaming reader (local headers) is deliberately not
// enabled: given a file cut between two members it would return the first members and report
// a clean end, silently dropping the rest. A file without its end-of-central-directory record
// is therefore always reported as truncated or corrupt.
//
// Thread safety: no shared state; any number of threads may read and write archives at once.
//
// Writing is byte-deterministic: members in the order given, DOS time 1980-01-01 00:00 (as
// numpy writes), no timestamps, uid/gid 0, mode 0644 — the same bytes on every run and in
// every time zone (for one libarchive/zlib build).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/npy.h"

namespace ikeer::io {

// All members of an archive, keyed without the ".npy" suffix.
class NpzFile {
 public:
  static NpzFile Read(const std::string& path);
  // Reads only the members named in `keys`; the others are skipped unparsed (so, e.g., a body
  // model file's pickled or float16 members do not matter) and keys the archive lacks are
  // simply absent (Get reports them). The archive's structure is still checked throughout:
  // truncation, non-.npy and duplicate members are errors; skipped data is not CRC-checked.
  static NpzFile Read(const std::string& path, const std::vector<std::string>& keys);
  // Parses an archive already in memory; `name` stands for the path in error messages.
  static NpzFile FromBytes(std::string_view data, const std::string& name);
  static NpzFile FromBytes(std::string_view data, const std::string& name,
                           const std::vector<std::string>& keys);

  bool Has(const std::string& key) const { return arrays_.count(key) > 0; }
  // Throws Error "<path>: missing key '<key>' (has: a, b, c)".
  const NpyArray& Get(const std::string& key) const;
  std::vector<std::string> Keys() const;  // sorted
  const std::map<std::string, NpyArray>& arrays() const { return arrays_; }
  const std::string& path() const { return path_; }

 private:
  // `keys` == nullptr reads every member.
  static NpzFile ReadFile(const std::string& path, const std::vector<std::string>* keys);
  static NpzFile ReadMemory(std::string_view data, const std::string& name,
                            const std::vector<std::string>* keys);

  std::string path_;
  std::map<std::string, NpyArray> arrays_;
};

// An .npz read from disk once and decoded member by member, only when asked.
//
// Open() reads the file into memory in one pass and lists its members (checking the archive's
// structure: truncation, non-.npy and duplicate members are errors); nothing is decoded. The
// same bytes give the content hash (Sha256), so a loader that needs both hashes and parses
// from one read. Get(key) decodes that one member: the others are never decoded, not even
// their headers, so an unneeded member may be anything (a pickled object array, complex
// numbers, a structured dtype). A needed member is read header first and its size checked
// against the archive before any buffer is allocated (see npy.h for what is refused).
//
// Use for corpus files (one sequence's motion, a few MB). Very large archives that only need a
// few members (a body model) are better read with NpzFile::Read(path, keys), which streams from
// the file instead of holding it. Not thread-safe to share: one object per thread.
//
//   NpzArchive npz = NpzArchive::Open(path);
//   seq.source_hash = npz.Sha256();
//   NpyArray poses = npz.Get("poses");  // "<path>:poses.npy: ..." errors
class NpzArchive {
 public:
  static NpzArchive Open(const std::string& path);
  // `name` stands for the path in error messages.
  static NpzArchive FromBytes(std::string bytes, const std::string& name);

  bool Has(const std::string& key) const { return members_.count(key) > 0; }
  std::vector<std::string> Keys() const;  // sorted
  // Decodes member `key`. Throws Error "<path>: missing key '<key>' (has: ...)" or the
  // member's own error "<path>:<key>.npy: ..." (pickled, truncated, corrupt, ...).
  NpyArray Get(const std::string& key) const;
  // Only the member's .npy header (its first bytes are inflated, nothing more): to check dtype
  // and shape without reading the data. Same errors as Get.
  NpyHeader Header(const std::string& key) const;
  // SHA-256 (lowercase hex) of the archive's bytes, as io::Sha256FileHex(path) would give.
  std::string Sha256() const;
  const std::string& path() const { return path_; }
  std::string_view bytes() const { return bytes_; }

 private:
  std::string MissingKey(const std::string& key) const;
  // Positions libarchive on member `key` and returns fn(archive*, archive_entry*, where).
  template <typename Fn>
  auto WithMember(const std::string& key, Fn&& fn) const;

  std::string path_;
  std::string bytes_;
  std::map<std::string, int> members_;  // key -> position in the archive
};

// What a format needs a member to be. Numbers include bool and every integer and float width
// (0-d int and float scalars alike: a rate may be 30 or 120.0000458).
enum class NpyKind { kNumber, kString };

// A member a format needs, read with the kind checked first: Error
//   "<path>: member '<key>' is a pickled object array (dtype '|O'), which is never unpickled;
//    expected a string (str or bytes), <expected>"
// and likewise when it is missing or of the other kind. `expected` describes the shape the
// format wants (e.g. "shape (T, 156) or (T, 165)"); checking the shape itself is the
// format's job, with the same wording.
NpyArray RequireMember(const NpzArchive& npz, const std::string& key, NpyKind kind,
                       const std::string& expected);

enum class NpzCompression { kStored, kDeflated };

// The archive bytes WriteNpz would write. Keys must be non-empty, unique and printable ASCII
// (libarchive cannot read other names back in the C locale).
std::string SerializeNpz(const std::vector<std::pair<std::string, NpyArray>>& arrays,
                         NpzCompression compression = NpzCompression::kStored);

// Writes members in the order given (numpy writes in argument order too). Written to a
// temporary file beside `path` and renamed so a reader never sees half an archive.
void WriteNpz(const std::string& path, const std::vector<std::pair<std::string, NpyArray>>& arrays,
              NpzCompression compression = NpzCompression::kStored);

}  // namespace ikeer::io
