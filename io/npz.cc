#include "io/npz.h"

#include <archive.h>
#include <archive_entry.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <set>

#include "io/error.h"
#include "io/hash.h"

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

// Reads up to `n` bytes of the current member into `out` (appending); returns how many came.
// A negative status (including ARCHIVE_WARN, which is how libarchive reports a CRC mismatch)
// means the member is corrupt.
size_t ReadSome(archive* a, size_t n, std::vector<uint8_t>* out, const std::string& where) {
  const size_t start = out->size();
  out->resize(start + n);
  size_t got = 0;
  while (got < n) {
    const la_ssize_t r = archive_read_data(a, out->data() + start + got, n - got);
    if (r < 0) throw Error(where + ": corrupt member data (" + LibarchiveError(a) + ")");
    if (r == 0) break;
    got += static_cast<size_t>(r);
  }
  out->resize(start + got);
  return got;
}

// Reads the current member as a .npy array, header first: its dtype, shape and the payload
// size they imply are checked against the member's size in the zip directory (and, when the
// directory gives none, against what deflate could possibly expand the archive to) before the
// payload buffer is allocated, so a header claiming 10^12 elements costs a few bytes of
// reading, not terabytes of memory. The member is then read to its end, which is where
// libarchive checks the CRC.
NpyArray ReadNpyMember(archive* a, archive_entry* entry, uint64_t archive_size,
                       const std::string& where) {
  std::vector<uint8_t> buf;
  constexpr size_t kFirst = 12;  // enough for NpyHeaderSize with any version
  ReadSome(a, kFirst, &buf, where);
  const std::string_view first(reinterpret_cast<const char*>(buf.data()), buf.size());
  size_t header_size = 0;
  if (buf.size() >= 10) {
    header_size = NpyHeaderSize(first, where);
  } else {
    ParseNpy(first, where);  // throws the precise "truncated" / "not a .npy" message
  }
  if (header_size > buf.size()) ReadSome(a, header_size - buf.size(), &buf, where);
  const NpyHeader h = ParseNpyHeader(
      std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()), where);
  if (h.pickled) return ParseNpy(std::move(buf), where);  // throws the object-array message
  const uint64_t needed = h.data_offset + h.data_bytes;
  const bool size_known = archive_entry_size_is_set(entry) != 0;
  const uint64_t declared = size_known ? static_cast<uint64_t>(archive_entry_size(entry)) : 0;
  if (size_known && declared < needed) {
    throw Error(where + ": truncated .npy data: " + h.descr + " shape " + h.ShapeString() +
                " needs " + std::to_string(h.data_bytes) + " bytes, the member holds " +
                std::to_string(declared - std::min<uint64_t>(declared, h.data_offset)));
  }
  // Deflate's best ratio is about 1032:1: no honest member is larger than that.
  const uint64_t possible = 1032 * archive_size + 64;
  if (needed > possible) {
    throw Error(where + ": truncated .npy data: " + h.descr + " shape " + h.ShapeString() +
                " needs " + std::to_string(h.data_bytes) + " bytes, more than a " +
                std::to_string(archive_size) + "-byte archive can hold");
  }
  buf.reserve(static_cast<size_t>(needed) + 1);
  if (needed > buf.size()) ReadSome(a, static_cast<size_t>(needed - buf.size()), &buf, where);
  // One byte more: a longer member is trailing garbage, and reaching the end checks the CRC.
  while (ReadSome(a, 1 << 16, &buf, where) > 0) {
    if (buf.size() > needed + (1 << 20)) break;  // enough to report; do not read on
  }
  if (size_known && declared != buf.size() && buf.size() <= needed) {
    throw Error(where + ": corrupt member: read " + std::to_string(buf.size()) +
                " bytes, the zip directory says " + std::to_string(declared));
  }
  return ParseNpy(std::move(buf), where);
}

// Walks every member of an opened archive, checking the structure (names, types, duplicates)
// throughout, and calls `visit(key, where, entry)` for each; when it returns false the member's
// data is skipped unread (a seek, not an inflate).
void ScanMembers(
    archive* a, const std::string& name,
    const std::function<bool(const std::string&, const std::string&, archive_entry*)>& visit) {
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
    const std::string key = member.substr(0, member.size() - kSuffix.size());
    if (!seen.insert(key).second) {
      throw Error(where + ": duplicate member '" + member + "' in the archive");
    }
    if (!visit(key, where, entry) && archive_read_data_skip(a) != ARCHIVE_OK) {
      throw Error(where + ": corrupt member (" + LibarchiveError(a) + ")");
    }
  }
}

// Reads every member of an opened archive (or those in `only`) into `arrays`.
void ReadMembers(archive* a, const std::string& name, uint64_t archive_size,
                 const std::vector<std::string>* only, std::map<std::string, NpyArray>* arrays) {
  std::set<std::string> wanted;
  if (only != nullptr) wanted.insert(only->begin(), only->end());
  ScanMembers(a, name, [&](const std::string& key, const std::string& where, archive_entry* e) {
    if (only != nullptr && wanted.count(key) == 0) return false;
    arrays->emplace(key, ReadNpyMember(a, e, archive_size, where));
    return true;
  });
}

std::unique_ptr<archive, ReadDeleter> OpenMemory(std::string_view data, const std::string& name) {
  std::unique_ptr<archive, ReadDeleter> a(archive_read_new());
  if (!a) throw Error(name + ": cannot allocate a libarchive reader");
  if (archive_read_support_format_zip_seekable(a.get()) != ARCHIVE_OK ||
      archive_read_open_memory(a.get(), data.data(), data.size()) != ARCHIVE_OK) {
    throw Error(OpenFailure(data, name, a.get()));
  }
  return a;
}

struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// Opens `path` for reading; Error unless it is a regular file. `size` receives its size.
int OpenRegularFile(const std::string& path, uint64_t* size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw Error(path + ": cannot stat: " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": not a regular file");
  }
  *size = static_cast<uint64_t>(st.st_size);
  return fd;
}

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
  uint64_t size = 0;
  const int fd = OpenRegularFile(path, &size);
  const FdCloser closer{fd};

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
  auto a = OpenMemory(data, name);
  ReadMembers(a.get(), name, data.size(), keys, &npz.arrays_);
  return npz;
}

NpzArchive NpzArchive::Open(const std::string& path) {
  uint64_t size = 0;
  const int fd = OpenRegularFile(path, &size);
  const FdCloser closer{fd};
  std::string bytes(static_cast<size_t>(size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t r = ::pread(fd, bytes.data() + got, bytes.size() - got, static_cast<off_t>(got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(path + ": read error: " + std::strerror(errno));
    if (r == 0) throw Error(path + ": file shrank while being read");
    got += static_cast<size_t>(r);
  }
  return FromBytes(std::move(bytes), path);
}

NpzArchive NpzArchive::FromBytes(std::string bytes, const std::string& name) {
  NpzArchive npz;
  npz.path_ = name;
  npz.bytes_ = std::move(bytes);
  if (IsEmptyZip(npz.bytes_)) return npz;
  auto a = OpenMemory(npz.bytes_, name);
  int ordinal = 0;
  ScanMembers(a.get(), name, [&](const std::string& key, const std::string&, archive_entry*) {
    npz.members_.emplace(key, ordinal++);
    return false;
  });
  return npz;
}

std::string NpzArchive::Sha256() const { return Sha256Hex(bytes_); }

std::vector<std::string> NpzArchive::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [k, ordinal] : members_) keys.push_back(k);
  return keys;
}

std::string NpzArchive::MissingKey(const std::string& key) const {
  std::string has;
  for (const auto& [k, v] : members_) has += (has.empty() ? "" : ", ") + k;
  return path_ + ": missing key '" + key + "' (has: " + (has.empty() ? "nothing" : has) + ")";
}

template <typename Fn>
auto NpzArchive::WithMember(const std::string& key, Fn&& fn) const {
  auto it = members_.find(key);
  if (it == members_.end()) throw Error(MissingKey(key));
  auto a = OpenMemory(bytes_, path_);
  // Members before it are skipped (seeks); members after it are never visited.
  archive_entry* entry = nullptr;
  for (int ordinal = 0;; ++ordinal) {
    const int r = archive_read_next_header(a.get(), &entry);
    if (r != ARCHIVE_OK) {
      throw Error(path_ + ": truncated or corrupt .npz archive (" + LibarchiveError(a.get()) + ")");
    }
    if (ordinal == it->second) return fn(a.get(), entry, path_ + ":" + key + std::string(kSuffix));
    if (archive_read_data_skip(a.get()) != ARCHIVE_OK) {
      throw Error(path_ + ": corrupt member (" + LibarchiveError(a.get()) + ")");
    }
  }
}

NpyArray NpzArchive::Get(const std::string& key) const {
  return WithMember(key, [&](archive* a, archive_entry* e, const std::string& where) {
    return ReadNpyMember(a, e, bytes_.size(), where);
  });
}

NpyHeader NpzArchive::Header(const std::string& key) const {
  return WithMember(key, [&](archive* a, archive_entry*, const std::string& where) {
    std::vector<uint8_t> buf;
    ReadSome(a, 12, &buf, where);
    const std::string_view first(reinterpret_cast<const char*>(buf.data()), buf.size());
    if (buf.size() < 10) ParseNpy(first, where);  // throws the precise message
    const size_t size = NpyHeaderSize(first, where);
    if (size > buf.size()) ReadSome(a, size - buf.size(), &buf, where);
    return ParseNpyHeader(std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()),
                          where);
  });
}

static std::string NpyKindName(NpyKind kind) {
  switch (kind) {
    case NpyKind::kNumber:
      return "a numeric array";
    case NpyKind::kString:
      return "a string (str or bytes)";
  }
  return "?";
}

NpyArray RequireMember(const NpzArchive& npz, const std::string& key, NpyKind kind,
                       const std::string& expected) {
  const std::string where = npz.path() + ": member '" + key + "'";
  const std::string want = "; expected " + NpyKindName(kind) + ", " + expected;
  if (!npz.Has(key)) {
    std::string has;
    for (const std::string& k : npz.Keys()) has += (has.empty() ? "" : ", ") + k;
    throw Error(where + " is missing (has: " + (has.empty() ? "nothing" : has) + ")" + want);
  }
  const NpyHeader h = npz.Header(key);
  if (h.pickled) {
    throw Error(where + " is a pickled object array (dtype '" + h.descr +
                "'), which is never unpickled" + want);
  }
  const bool is_string = h.dtype == DType::kUnicode || h.dtype == DType::kBytes;
  if (is_string != (kind == NpyKind::kString)) {
    throw Error(where + " has dtype '" + h.descr + "' shape " + h.ShapeString() + want);
  }
  return npz.Get(key);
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
