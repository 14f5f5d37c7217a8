// NumPy `.npz` archives (np.savez / np.savez_compressed): a zip of `<key>.npy` members.
//
// Reading and writing go through libarchive (zip members stored or deflated); no hand-written
// zip parsing. Errors name the archive path and, where it applies, the member: a truncated
// archive, a corrupt member (CRC / inflate failure), a missing key, a non-.npy member.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/npy.h"

namespace ikeer::io {

// All members of an archive, keyed without the ".npy" suffix.
class NpzFile {
 public:
  static NpzFile Read(const std::string& path);

  bool Has(const std::string& key) const { return arrays_.count(key) > 0; }
  // Throws Error "<path>: missing key '<key>' (has: a, b, c)".
  const NpyArray& Get(const std::string& key) const;
  std::vector<std::string> Keys() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::string, NpyArray> arrays_;
};

enum class NpzCompression { kStored, kDeflated };

// Writes members in the order given (numpy writes in argument order too). Written to
// `<path>.tmp` and renamed so a reader never sees half an archive.
void WriteNpz(const std::string& path, const std::vector<std::pair<std::string, NpyArray>>& arrays,
              NpzCompression compression = NpzCompression::kStored);

}  // namespace ikeer::io
