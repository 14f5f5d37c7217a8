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
