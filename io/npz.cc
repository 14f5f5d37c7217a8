#include "io/npz.h"

#include <archive.h>
#include <archive_entry.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <set>

#include "io/error.h"

namespace ikeer::io {
namespace {

constexpr std::string_view kSuffix = ".npy";
constexpr size_t kReadBlockSize = 1 << 18;

struct ReadDeleter {
  void operator()(archive* a) const { archive_read_free(a); }
};
struct WriteDeleter {
  void operator()(archive* a) const { archive_write_free(a); }
};
struct EntryDeleter {
  void operator()(archive_entry* e) const { archive_entry_free(e); }
};

std::string LibarchiveError(archive* a) {
  const char* s = archive_error_string(a);
  return s != nullptr ? s : "unknown libarchive error";
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// Why libarchive could not open `data` as a zip, in words that help someone with a batch log.
std::string OpenFailure(std::string_view data, const std::string& name, archive* a) {
  if (data.empty()) return name + ": empty file (0 bytes): truncated, or not an .npz archive";
  if (StartsWith(data, "\x93NUMPY")) return name + ": is a single .npy array, not an .npz archive";
  if (StartsWith(data, "PK")) {
    return name +
           ": truncated or corrupt .npz archive: no valid zip end-of-central-directory record "
           "(libarchive: " +
           LibarchiveError(a) + ")";
  }
  return name +
         ": not an .npz (zip) archive, or truncated/corrupt (libarchive: " + LibarchiveError(a) +
         ")";
}

// An archive without members is a lone end-of-central-directory record (np.savez() with no
// arrays writes one), which libarchive's seekable zip bidder does not recognise.
bool IsEmptyZip(std::string_view data) {
  constexpr size_t kEocdSize = 22;
  if (data.size() < kEocdSize || !StartsWith(data, std::string_view("PK\x05\x06", 4))) {
    return false;
  }
  // Disk numbers, entry counts, directory size and offset: all zero.
  for (size_t i = 4; i < 20; ++i) {
    if (data[i] != 0) return false;
  }
  const size_t comment = static_cast<unsigned char>(data[20]) |
                         (static_cast<size_t>(static_cast<unsigned char>(data[21])) << 8);
  return data.size() == kEocdSize + comment;
}

// Reads the current member's bytes; a negative status (including ARCHIVE_WARN, which is how
// libarchive reports a CRC mismatch) means the member is corrupt.
std::vector<uint8_t> ReadMember(archive* a, archive_entry* entry, uint64_t archive_size,
                                const std::string& where) {
  std::vector<uint8_t> out;
  if (archive_entry_size_is_set(entry) && archive_entry_size(entry) > 0) {
    // One allocation of the declared size, trusted only as far as deflate's best ratio
    // (about 1032:1) allows, so a lying directory cannot make us reserve gigabytes.
    const uint64_t declared = static_cast<uint64_t>(archive_entry_size(entry));
    out.reserve(static_cast<size_t>(std::min<uint64_t>(declared, 1032 * archive_size + 64)));
  }
  while (true) {
    const void* block = nullptr;
    size_t len = 0;
    la_int64_t offset = 0;
    const int r = archive_read_data_block(a, &block, &len, &offset);
    if (r == ARCHIVE_EOF) break;
    if (r != ARCHIVE_OK) {
      throw Error(where + ": corrupt member data (" + LibarchiveError(a) + ")");
    }
    if (offset != static_cast<la_int64_t>(out.size())) {
      throw Error(where + ": corrupt member data (block at offset " + std::to_string(offset) +
                  " after " + std::to_string(out.size()) + " bytes)");
    }
    const uint8_t* p = static_cast<const uint8_t*>(block);
    out.insert(out.end(), p, p + len);
  }
  if (archive_entry_size_is_set(entry) &&
      static_cast<uint64_t>(archive_entry_size(entry)) != out.size()) {
    throw Error(where + ": corrupt member: read " + std::to_string(out.size()) +
                " bytes, the zip directory says " + std::to_string(archive_entry_size(entry)));
  }
  return out;
}

// Reads every member of an opened archive into `arrays`, keyed without ".npy".
void ReadMembers(archive* a, const std::string& name, uint64_t archive_size,
                 const std::vector<std::string>* only, std::map<std::string, NpyArray>* arrays) {
  std::set<std::string> wanted;
  if (only != nullptr) wanted.insert(only->begin(), only->end());
  std::set<std::string> seen;
  archive_entry* entry = nullptr;
  while (true) {
    const int r = archive_read_next_header(a, &entry);
    if (r == ARCHIVE_EOF) break;
    if (r == ARCHIVE_WARN) {
      // In practice a member name libarchive cannot convert to this process's locale (the C
      // locale only takes ASCII); the entry is unusable without its name.
      throw Error(name + ": unreadable member header (libarchive: " + LibarchiveError(a) +
                  "); .npz keys must be ASCII");
    }
    if (r != ARCHIVE_OK) {
      throw Error(name + ": truncated or corrupt .npz archive (" + LibarchiveError(a) + ")");
    }
    const char* raw = archive_entry_pathname_utf8(entry);
    if (raw == nullptr) raw = archive_entry_pathname(entry);
    if (raw == nullptr) throw Error(name + ": corrupt .npz archive: a member has no name");
    const std::string member = raw;
    const std::string where = name + ":" + member;
    if (!EndsWith(member, kSuffix) || member.size() == kSuffix.size()) {
      throw Error(where + ": member is not a <key>.npy array (an .npz holds only .npy members)");
    }
    if (archive_entry_filetype(entry) != AE_IFREG) {
      throw Error(where + ": member is not a regular file");
    }
    std::string key = member.substr(0, member.size() - kSuffix.size());
    if (!seen.insert(key).second) {
      throw Error(where + ": duplicate member '" + member + "' in the archive");
    }
    if (only != nullptr && wanted.count(key) == 0) {
      if (archive_read_data_skip(a) != ARCHIVE_OK) {
        throw Error(where + ": corrupt member (" + LibarchiveError(a) + ")");
      }
      continue;
    }
    arrays->emplace(std::move(key), ParseNpy(ReadMember(a, entry, archive_size, where), where));
  }
}

struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// Up to `n` bytes from the start of `fd` (for diagnosing a file libarchive refused).
std::string ReadPrefix(int fd, size_t n) {
  std::string out(n, '\0');
  size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd, out.data() + got, n - got, static_cast<off_t>(got));
    if (r <= 0) break;
    got += static_cast<size_t>(r);
  }
  out.resize(got);
  return out;
}

la_ssize_t AppendToString(archive*, void* client, const void* buffer, size_t length) {
  static_cast<std::string*>(client)->append(static_cast<const char*>(buffer), length);
  return static_cast<la_ssize_t>(length);
}

}  // namespace

NpzFile NpzFile::Read(const std::string& path) { return ReadFile(path, nullptr); }

NpzFile NpzFile::Read(const std::string& path, const std::vector<std::string>& keys) {
  return ReadFile(path, &keys);
}

NpzFile NpzFile::FromBytes(std::string_view data, const std::string& name) {
  return ReadMemory(data, name, nullptr);
}

NpzFile NpzFile::FromBytes(std::string_view data, const std::string& name,
                           const std::vector<std::string>& keys) {
  return ReadMemory(data, name, &keys);
}

NpzFile NpzFile::ReadFile(const std::string& path, const std::vector<std::string>* keys) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  const FdCloser closer{fd};
  struct stat st;
  if (::fstat(fd, &st) != 0) throw Error(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw Error(path + ": not a regular file");
  const uint64_t size = static_cast<uint64_t>(st.st_size);

  NpzFile npz;
  npz.path_ = path;
  // Declared after `closer`, so the reader is freed before the descriptor is closed.
  std::unique_ptr<archive, ReadDeleter> a(archive_read_new());
  if (!a) throw Error(path + ": cannot allocate a libarchive reader");
  // Seekable mode only (see the header comment). libarchive reads through its own reused
  // block buffer and seeks to the central directory; the file is never held in memory whole.
  if (archive_read_support_format_zip_seekable(a.get()) != ARCHIVE_OK ||
      archive_read_open_fd(a.get(), fd, kReadBlockSize) != ARCHIVE_OK) {
    const std::string head = ReadPrefix(fd, static_cast<size_t>(std::min<uint64_t>(size, 1 << 17)));
    if (head.size() == size && IsEmptyZip(head)) return npz;
    throw Error(OpenFailure(head, path, a.get()));
  }
  ReadMembers(a.get(), path, size, keys, &npz.arrays_);
  return npz;
}

NpzFile NpzFile::ReadMemory(std::string_view data, const std::string& name,
                            const std::vector<std::string>* keys) {
  NpzFile npz;
  npz.path_ = name;
  if (IsEmptyZip(data)) return npz;
  std::unique_ptr<archive, ReadDeleter> a(archive_read_new());
  if (!a) throw Error(name + ": cannot allocate a libarchive reader");
  if (archive_read_support_format_zip_seekable(a.get()) != ARCHIVE_OK ||
      archive_read_open_memory(a.get(), data.data(), data.size()) != ARCHIVE_OK) {
    throw Error(OpenFailure(data, name, a.get()));
  }
  ReadMembers(a.get(), name, data.size(), keys, &npz.arrays_);
  return npz;
}

const NpyArray& NpzFile::Get(const std::string& key) const {
  auto it = arrays_.find(key);
  if (it != arrays_.end()) return it->second;
  std::string has;
  for (const auto& [k, v] : arrays_) has += (has.empty() ? "" : ", ") + k;
  throw Error(path_ + ": missing key '" + key + "' (has: " + (has.empty() ? "nothing" : has) + ")");
}

std::vector<std::string> NpzFile::Keys() const {
  std::vector<std::string> keys;
  keys.reserve(arrays_.size());
  for (const auto& [k, v] : arrays_) keys.push_back(k);
  return keys;
}

std::string SerializeNpz(const std::vector<std::pair<std::string, NpyArray>>& arrays,
                         NpzCompression compression) {
  std::set<std::string> seen;
  for (const auto& [key, array] : arrays) {
    Check(!key.empty(), "SerializeNpz: empty key");
    // ASCII only: libarchive cannot read other names back in the C locale, and numpy's keys
    // are identifiers anyway.
    for (char c : key) {
      Check(c > 0x1F && c < 0x7F, "SerializeNpz: key '" + key +
                                      "' has a non-printable or non-ASCII character (keys must "
                                      "be printable ASCII)");
    }
    Check(seen.insert(key).second, "SerializeNpz: duplicate key '" + key + "'");
  }

  std::string out;
  std::unique_ptr<archive, WriteDeleter> a(archive_write_new());
  if (!a) throw Error("SerializeNpz: cannot allocate a libarchive writer");
  auto check = [&](int r, const char* step) {
    if (r != ARCHIVE_OK) {
      throw Error(std::string("SerializeNpz: libarchive ") + step +
                  " failed: " + LibarchiveError(a.get()));
    }
  };
  check(archive_write_set_format_zip(a.get()), "set_format_zip");
  check(archive_write_set_options(a.get(), compression == NpzCompression::kStored
                                               ? "zip:compression=store"
                                               : "zip:compression=deflate"),
        "set compression");
  // No blocking: the archive is exactly the zip bytes, nothing padded after them.
  check(archive_write_set_bytes_per_block(a.get(), 0), "set_bytes_per_block");
  check(archive_write_open2(a.get(), &out, nullptr, AppendToString, nullptr, nullptr), "open");

  for (const auto& [key, array] : arrays) {
    const std::string bytes = SerializeNpy(array);
    std::unique_ptr<archive_entry, EntryDeleter> entry(archive_entry_new());
    archive_entry_set_pathname(entry.get(), (key + std::string(kSuffix)).c_str());
    archive_entry_set_filetype(entry.get(), AE_IFREG);
    archive_entry_set_perm(entry.get(), 0644);
    archive_entry_set_size(entry.get(), static_cast<la_int64_t>(bytes.size()));
    archive_entry_set_uid(entry.get(), 0);
    archive_entry_set_gid(entry.get(), 0);
    // mtime deliberately left unset: libarchive then writes DOS time 1980-01-01 00:00 and no
    // timestamp in the 'UT' extra field. Any set time would be converted with localtime()
    // and make the bytes depend on the machine's time zone.
    check(archive_write_header(a.get(), entry.get()), "write_header");
    const la_ssize_t n = archive_write_data(a.get(), bytes.data(), bytes.size());
    if (n < 0 || static_cast<size_t>(n) != bytes.size()) {
      throw Error("SerializeNpz: libarchive failed writing member '" + key +
                  ".npy': " + LibarchiveError(a.get()));
    }
  }
  check(archive_write_close(a.get()), "close");
  return out;
}

void WriteNpz(const std::string& path, const std::vector<std::pair<std::string, NpyArray>>& arrays,
              NpzCompression compression) {
  std::string bytes;
  try {
    bytes = SerializeNpz(arrays, compression);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace ikeer::io
