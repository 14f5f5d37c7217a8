#include "io/tar_writer.h"

#include <archive.h>
#include <archive_entry.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "io/error.h"

namespace ikeer::io {
namespace {

constexpr uint64_t kBlock = 512;

uint64_t PadToBlock(uint64_t size) { return (size + kBlock - 1) / kBlock * kBlock; }

std::string ArchiveMessage(archive* a) {
  const char* message = archive_error_string(a);
  return message != nullptr ? message : "unknown libarchive error";
}

// The one place the archive format is chosen, so the writer and EntrySize() never disagree.
void ConfigureFormat(archive* a, const std::string& what) {
  if (archive_write_set_format_pax_restricted(a) != ARCHIVE_OK ||
      archive_write_add_filter_none(a) != ARCHIVE_OK ||
      // libarchive still hands the sink full 10240-byte records (few, large writes) but does
      // not pad the last one, so the file ends right after the end-of-archive marker.
      archive_write_set_bytes_per_block(a, 10240) != ARCHIVE_OK ||
      archive_write_set_bytes_in_last_block(a, 1) != ARCHIVE_OK) {
    throw Error(what + ": cannot configure tar writer: " + ArchiveMessage(a));
  }
}

// A regular-file header with every environment-dependent field pinned.
struct EntryDeleter {
  void operator()(archive_entry* e) const { archive_entry_free(e); }
};
std::unique_ptr<archive_entry, EntryDeleter> MakeEntry(const std::string& name, uint64_t size) {
  std::unique_ptr<archive_entry, EntryDeleter> entry(archive_entry_new());
  archive_entry_copy_pathname(entry.get(), name.c_str());
  archive_entry_set_filetype(entry.get(), AE_IFREG);
  archive_entry_set_perm(entry.get(), 0644);
  archive_entry_set_size(entry.get(), static_cast<la_int64_t>(size));
  archive_entry_set_mtime(entry.get(), 0, 0);
  archive_entry_set_uid(entry.get(), 0);
  archive_entry_set_gid(entry.get(), 0);
  return entry;
}

void CheckName(const std::string& name, const std::string& path) {
  if (name.empty()) throw Error("tar " + path + ": empty member name");
  for (const char c : name) {
    // Non-ASCII names would go through libarchive's locale-dependent charset conversion
    // (which fails, or worse, differs between machines); WebDataset keys here are ASCII.
    if (c < 0x20 || c > 0x7e) {
      throw Error("tar " + path + ": member name '" + name +
                  "' has a byte outside printable ASCII");
    }
  }
}

// Sink for the real archive: client data is the file descriptor.
la_ssize_t WriteToFd(archive* a, void* client, const void* buffer, size_t length) {
  const int fd = *static_cast<int*>(client);
  const char* data = static_cast<const char*>(buffer);
  size_t done = 0;
  while (done < length) {
    const ssize_t n = ::write(fd, data + done, length - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      archive_set_error(a, errno, "write failed: %s", std::strerror(errno));
      return -1;
    }
    done += static_cast<size_t>(n);
  }
  return static_cast<la_ssize_t>(length);
}

// Sink for EntrySize(): counts and discards.
la_ssize_t CountBytes(archive*, void* client, const void*, size_t length) {
  *static_cast<uint64_t*>(client) += length;
  return static_cast<la_ssize_t>(length);
}

struct ArchiveWriteDeleter {
  void operator()(archive* a) const { archive_write_free(a); }
};

}  // namespace

TarWriter::TarWriter(std::string path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error("tar " + path_ + ": cannot create: " + std::strerror(errno));
  archive_ = archive_write_new();
  try {
    Check(archive_ != nullptr, "tar " + path_ + ": archive_write_new failed");
    ConfigureFormat(archive_, "tar " + path_);
    if (archive_write_open(archive_, &fd_, nullptr, &WriteToFd, nullptr) != ARCHIVE_OK) {
      throw Error("tar " + path_ + ": cannot open: " + ArchiveMessage(archive_));
    }
  } catch (...) {
    if (archive_ != nullptr) archive_write_free(archive_);
    ::close(fd_);
    throw;
  }
}

TarWriter::~TarWriter() {
  if (archive_ != nullptr) {
    if (!closed_) {
      // Abandoned: make libarchive's close (end marker, final record) write nothing by taking
      // the descriptor away first (WriteToFd then fails with EBADF); the file stays truncated,
      // which is the point. The close itself must still run: it is what frees the output
      // filter's state and 10 KiB block buffer, and libarchive 3.6's archive_write_free skips
      // it for an archive in the FATAL state (archive_write_fail, or an earlier failed write),
      // leaking them (libarchive issue #1568, fixed upstream in 2025 by PR #2729; LeakSanitizer
      // found it in ShardWriterTest.DestroyedWithoutFinishLeavesNothingBehind). Its error is
      // expected and ignored.
      ::close(fd_);
      fd_ = -1;
      (void)archive_write_close(archive_);
    }
    archive_write_free(archive_);
  }
  if (fd_ >= 0) ::close(fd_);
}

void TarWriter::Add(const std::string& name, std::string_view bytes) {
  if (closed_) throw Error("tar " + path_ + ": Add('" + name + "') after Close()");
  if (failed_) throw Error("tar " + path_ + ": Add('" + name + "') after an earlier write failed");
  CheckName(name, path_);
  if (bytes.size() > kMaxMemberBytes) {
    throw Error("tar " + path_ + ": member '" + name + "' is " + std::to_string(bytes.size()) +
                " bytes; the limit is 8 GiB");
  }
  const auto entry = MakeEntry(name, bytes.size());
  failed_ = true;  // until the member is completely written
  if (archive_write_header(archive_, entry.get()) != ARCHIVE_OK) {
    throw Error("tar " + path_ + ": member '" + name + "': " + ArchiveMessage(archive_));
  }
  size_t done = 0;
  while (done < bytes.size()) {
    const la_ssize_t n = archive_write_data(archive_, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      throw Error("tar " + path_ + ": member '" + name + "': " + ArchiveMessage(archive_));
    }
    done += static_cast<size_t>(n);
  }
  if (archive_write_finish_entry(archive_) != ARCHIVE_OK) {
    throw Error("tar " + path_ + ": member '" + name + "': " + ArchiveMessage(archive_));
  }
  failed_ = false;
  // libarchive counts what the format layer produced, before record buffering.
  bytes_written_ = static_cast<uint64_t>(archive_filter_bytes(archive_, 0));
  ++members_;
}

void TarWriter::Close() {
  if (closed_) throw Error("tar " + path_ + ": Close() called twice");
  if (failed_) throw Error("tar " + path_ + ": Close() after an earlier write failed");
  if (archive_write_close(archive_) != ARCHIVE_OK) {
    failed_ = true;
    throw Error("tar " + path_ + ": cannot finish archive: " + ArchiveMessage(archive_));
  }
  closed_ = true;
  bytes_written_ = static_cast<uint64_t>(archive_filter_bytes(archive_, 0));
  const int fd = fd_;
  fd_ = -1;
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    throw Error("tar " + path_ + ": fsync failed: " + std::strerror(saved));
  }
  if (::close(fd) != 0) throw Error("tar " + path_ + ": close failed: " + std::strerror(errno));
}

uint64_t TarWriter::EntrySize(const std::string& name, uint64_t size) {
  CheckName(name, "(size estimate)");
  Check(size <= kMaxMemberBytes, "tar member '" + name + "' is larger than 8 GiB");
  // Headers do not depend on the data size below 8 GiB, so write a header-only member and
  // count what libarchive emits (unblocked, so every byte reaches the counter at once).
  uint64_t counted = 0;
  std::unique_ptr<archive, ArchiveWriteDeleter> a(archive_write_new());
  ConfigureFormat(a.get(), "tar size estimate");
  archive_write_set_bytes_per_block(a.get(), 0);
  if (archive_write_open(a.get(), &counted, nullptr, &CountBytes, nullptr) != ARCHIVE_OK ||
      archive_write_header(a.get(), MakeEntry(name, 0).get()) != ARCHIVE_OK ||
      archive_write_finish_entry(a.get()) != ARCHIVE_OK) {
    throw Error("tar size estimate for member '" + name + "': " + ArchiveMessage(a.get()));
  }
  const uint64_t header_bytes = counted;
  return header_bytes + PadToBlock(size);
}

std::vector<std::pair<std::string, std::string>> ReadTar(const std::string& path) {
  struct ReadDeleter {
    void operator()(archive* a) const { archive_read_free(a); }
  };
  std::unique_ptr<archive, ReadDeleter> a(archive_read_new());
  Check(a != nullptr, "tar " + path + ": archive_read_new failed");
  archive_read_support_format_tar(a.get());
  archive_read_support_filter_all(a.get());
  if (archive_read_open_filename(a.get(), path.c_str(), 1 << 16) != ARCHIVE_OK) {
    throw Error("tar " + path + ": cannot open: " + ArchiveMessage(a.get()));
  }
  std::vector<std::pair<std::string, std::string>> members;
  archive_entry* entry = nullptr;
  while (true) {
    const int status = archive_read_next_header(a.get(), &entry);
    if (status == ARCHIVE_EOF) break;
    const std::string after =
        members.empty() ? "at the first member" : "after member '" + members.back().first + "'";
    if (status < ARCHIVE_WARN) {
      throw Error("tar " + path + ": corrupt or truncated " + after + ": " +
                  ArchiveMessage(a.get()));
    }
    if (archive_entry_filetype(entry) != AE_IFREG) continue;  // directories, links
    const char* utf8 = archive_entry_pathname_utf8(entry);
    const char* raw = archive_entry_pathname(entry);
    std::string name = utf8 != nullptr ? utf8 : (raw != nullptr ? raw : "");
    std::string bytes;
    if (archive_entry_size_is_set(entry)) {
      bytes.reserve(static_cast<size_t>(archive_entry_size(entry)));
    }
    char buffer[1 << 16];
    while (true) {
      const la_ssize_t n = archive_read_data(a.get(), buffer, sizeof(buffer));
      if (n == 0) break;
      if (n < 0) {
        throw Error("tar " + path + ": member '" + name +
                    "': corrupt or truncated data: " + ArchiveMessage(a.get()));
      }
      bytes.append(buffer, static_cast<size_t>(n));
    }
    members.emplace_back(std::move(name), std::move(bytes));
  }
  return members;
}

}  // namespace ikeer::io
