#include "curation/shard_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <system_error>

#include "io/error.h"

namespace ikeer::curation {
namespace {

constexpr uint64_t kMinimalSampleBytes = 512;  // one member, empty data: a bare header
constexpr size_t kMinIndexDigits = 5;

bool IsDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "{split}-{task:03d}-".
std::string ShardPrefix(const std::string& split, int task) {
  char task_digits[16];
  std::snprintf(task_digits, sizeof(task_digits), "%03d", task);
  return split + "-" + task_digits + "-";
}

// The index in "<prefix><digits><suffix>", or -1 when `name` is not of that form.
int ParseIndex(std::string_view name, std::string_view prefix, std::string_view suffix) {
  if (name.size() < prefix.size() + suffix.size() + kMinIndexDigits) return -1;
  if (name.substr(0, prefix.size()) != prefix) return -1;
  if (name.substr(name.size() - suffix.size()) != suffix) return -1;
  const std::string_view digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!IsDigits(digits) || digits.size() > 9) return -1;  // 9 digits always fit an int
  return std::stoi(std::string(digits));
}

// ".{split}-{task:03d}-{index}.tar.tmp-<pid>" -> true.
bool IsTemporaryOf(std::string_view name, const std::string& prefix) {
  const std::string head = "." + prefix;
  constexpr std::string_view kMarker = ".tar.tmp-";
  if (name.substr(0, head.size()) != head) return false;
  const size_t marker = name.find(kMarker, head.size());
  if (marker == std::string_view::npos) return false;
  const std::string_view digits = name.substr(head.size(), marker - head.size());
  const std::string_view pid = name.substr(marker + kMarker.size());
  return IsDigits(digits) && digits.size() >= kMinIndexDigits && IsDigits(pid);
}

void CheckSplit(const std::string& split) {
  Check(!split.empty(), "ShardWriter: empty split name");
  for (const char c : split) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) {
      throw Error("ShardWriter: split '" + split +
                  "' may only contain letters, digits, '_' and '-'");
    }
  }
}

void CheckTask(int task) {
  if (task < 0) throw Error("ShardWriter: task " + std::to_string(task) + " is negative");
}

// Printable ASCII other than space: what both tar (see io/tar_writer.h) and shell users cope with.
bool IsPlainByte(char c) { return c > 0x20 && c < 0x7f; }

void CheckSample(const ShardSample& sample) {
  const std::string& key = sample.key;
  Check(!key.empty(), "ShardWriter: sample with an empty key");
  for (const char c : key) {
    if (c == '.' || c == '/' || !IsPlainByte(c)) {
      throw Error("ShardWriter: sample key '" + key +
                  "' contains '.', '/', a space or a non-printable byte (WebDataset splits "
                  "member names at the first dot)");
    }
  }
  if (sample.members.empty()) throw Error("ShardWriter: sample '" + key + "' has no members");
  std::set<std::string> extensions;
  for (const auto& [extension, bytes] : sample.members) {
    const bool ok = !extension.empty() && extension.front() != '.' && extension.back() != '.' &&
                    extension.find('/') == std::string::npos &&
                    extension.find("..") == std::string::npos &&
                    std::all_of(extension.begin(), extension.end(), IsPlainByte);
    if (!ok) {
      throw Error("ShardWriter: sample '" + key + "': invalid member extension '" + extension +
                  "' (non-empty, printable, no '/', no leading/trailing/double dot)");
    }
    if (!extensions.insert(extension).second) {
      throw Error("ShardWriter: sample '" + key + "' has member '" + extension + "' twice");
    }
  }
}

void FsyncDirectory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw Error("shard folder " + dir.string() + ": cannot open: " + std::strerror(errno));
  const int status = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (status != 0) {
    throw Error("shard folder " + dir.string() + ": fsync failed: " + std::strerror(saved));
  }
}

std::vector<std::string> FileNames(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return names;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) throw Error("shard folder " + dir.string() + ": cannot list: " + ec.message());
  for (const auto& entry : it) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void RemoveFile(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  if (ec) throw Error("cannot remove " + path.string() + ": " + ec.message());
}

}  // namespace

ShardWriter::ShardWriter(std::filesystem::path dir, std::string split, int task, int first_index,
                         ShardLimits limits)
    : dir_(std::move(dir)),
      split_(std::move(split)),
      task_(task),
      index_(first_index),
      limits_(limits) {
  CheckSplit(split_);
  CheckTask(task_);
  Check(first_index >= 0, "ShardWriter: negative first shard index");
  Check(limits_.max_bytes >= kMinimalSampleBytes + io::TarWriter::kEndOfArchiveBytes,
        "ShardWriter: max_bytes " + std::to_string(limits_.max_bytes) +
            " cannot hold even an empty shard (minimum 1536)");
  Check(limits_.max_samples >= 0, "ShardWriter: negative max_samples");
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw Error("shard folder " + dir_.string() + ": cannot create: " + ec.message());
}

ShardWriter::~ShardWriter() { Abandon(); }

uint64_t ShardWriter::SampleBytes(const ShardSample& sample) {
  uint64_t total = 0;
  for (const auto& [extension, bytes] : sample.members) {
    total += io::TarWriter::EntrySize(sample.key + "." + extension, bytes.size());
  }
  return total;
}

std::vector<FinishedShard> ShardWriter::Add(const ShardSample& sample) {
  return AddSamples({&sample});
}

std::vector<FinishedShard> ShardWriter::AddGroup(const std::vector<ShardSample>& group) {
  std::vector<const ShardSample*> samples;
  samples.reserve(group.size());
  for (const ShardSample& s : group) samples.push_back(&s);
  return AddSamples(samples);
}

std::vector<FinishedShard> ShardWriter::AddSamples(const std::vector<const ShardSample*>& group) {
  if (failed_) throw Error("ShardWriter " + dir_.string() + ": Add after an earlier failure");
  if (group.empty()) throw Error("ShardWriter " + dir_.string() + ": AddGroup with no samples");
  std::set<std::string> group_keys;
  uint64_t group_bytes = 0;
  for (const ShardSample* sample : group) {
    CheckSample(*sample);
    if (seen_keys_.count(sample->key) != 0 || !group_keys.insert(sample->key).second) {
      throw Error("ShardWriter " + dir_.string() + ": sample key '" + sample->key +
                  "' was already written (split " + split_ + ", task " + std::to_string(task_) +
                  ")");
    }
    group_bytes += SampleBytes(*sample);
  }
  const int64_t group_samples = static_cast<int64_t>(group.size());
  std::vector<FinishedShard> finished;
  try {
    if (tar_ != nullptr && !open_keys_.empty()) {
      const bool too_many =
          limits_.max_samples > 0 && open_samples() + group_samples > limits_.max_samples;
      const bool too_big = tar_->bytes_written() + group_bytes + io::TarWriter::kEndOfArchiveBytes >
                           limits_.max_bytes;
      if (too_many || too_big) finished.push_back(Finish());
    }
    if (tar_ == nullptr) {
      const std::string name = ShardName(split_, task_, index_);
      if (std::filesystem::exists(dir_ / name)) {
        throw Error("ShardWriter: shard " + (dir_ / name).string() +
                    " already exists; resume from ShardWriter::NextShardIndex()");
      }
      temp_path_ = dir_ / ("." + name + ".tmp-" + std::to_string(::getpid()));
      tar_ = std::make_unique<io::TarWriter>(temp_path_.string());
    }
    for (const ShardSample* sample : group) {
      for (const auto& [extension, bytes] : sample->members) {
        tar_->Add(sample->key + "." + extension, bytes);
      }
      open_keys_.push_back(sample->key);
      seen_keys_.insert(sample->key);
    }
    if (IsFull()) finished.push_back(Finish());
  } catch (...) {
    failed_ = true;
    Abandon();
    throw;
  }
  return finished;
}

std::optional<FinishedShard> ShardWriter::FinishShard() {
  if (failed_) {
    throw Error("ShardWriter " + dir_.string() + ": FinishShard() after an earlier failure");
  }
  if (tar_ == nullptr || open_keys_.empty()) return std::nullopt;
  try {
    return Finish();
  } catch (...) {
    failed_ = true;
    Abandon();
    throw;
  }
}

bool ShardWriter::IsFull() const {
  if (limits_.max_samples > 0 && open_samples() >= limits_.max_samples) return true;
  return tar_->bytes_written() + kMinimalSampleBytes + io::TarWriter::kEndOfArchiveBytes >
         limits_.max_bytes;
}

FinishedShard ShardWriter::Finish() {
  FinishedShard shard;
  shard.index = index_;
  shard.name = ShardName(split_, task_, index_);
  shard.path = dir_ / shard.name;
  tar_->Close();  // end marker + fsync of the file
  shard.bytes = tar_->bytes_written();
  tar_.reset();
  // Never replace a shard: with one writer per task (the ledger lock) this only fires when the
  // caller chose a wrong first index.
  if (std::filesystem::exists(shard.path)) {
    throw Error("ShardWriter: shard " + shard.path.string() + " appeared while being written");
  }
  if (::rename(temp_path_.c_str(), shard.path.c_str()) != 0) {
    throw Error("ShardWriter: cannot rename " + temp_path_.string() + " to " + shard.path.string() +
                ": " + std::strerror(errno));
  }
  temp_path_.clear();
  FsyncDirectory(dir_);  // the rename itself must be durable before the ledger hears of it
  shard.keys = std::move(open_keys_);
  open_keys_.clear();
  ++index_;
  return shard;
}

void ShardWriter::Abandon() noexcept {
  tar_.reset();
  if (!temp_path_.empty()) {
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);  // best effort; RemoveStaleTemporaries() follows up
    temp_path_.clear();
  }
  open_keys_.clear();
}

std::string ShardWriter::ShardName(const std::string& split, int task, int index) {
  CheckSplit(split);
  CheckTask(task);
  Check(index >= 0, "ShardWriter: negative shard index");
  char index_digits[16];
  std::snprintf(index_digits, sizeof(index_digits), "%05d", index);
  return ShardPrefix(split, task) + index_digits + ".tar";
}

std::vector<int> ShardWriter::ListShardIndices(const std::filesystem::path& dir,
                                               const std::string& split, int task) {
  CheckSplit(split);
  CheckTask(task);
  const std::string prefix = ShardPrefix(split, task);
  std::vector<int> indices;
  for (const std::string& name : FileNames(dir)) {
    const int index = ParseIndex(name, prefix, ".tar");
    // Only canonical names count, so that ShardName(index) names the very same file.
    if (index >= 0 && ShardName(split, task, index) == name) indices.push_back(index);
  }
  std::sort(indices.begin(), indices.end());
  return indices;
}

int ShardWriter::NextShardIndex(const std::filesystem::path& dir, const std::string& split,
                                int task) {
  const std::vector<int> indices = ListShardIndices(dir, split, task);
  if (indices.empty()) return 0;
  Check(indices.back() < std::numeric_limits<int>::max(), "ShardWriter: shard index overflow");
  return indices.back() + 1;
}

std::vector<std::filesystem::path> ShardWriter::RemoveStaleTemporaries(
    const std::filesystem::path& dir, const std::string& split, int task) {
  CheckSplit(split);
  CheckTask(task);
  const std::string prefix = ShardPrefix(split, task);
  std::vector<std::filesystem::path> removed;
  for (const std::string& name : FileNames(dir)) {
    if (!IsTemporaryOf(name, prefix)) continue;
    RemoveFile(dir / name);
    removed.push_back(dir / name);
  }
  return removed;
}

std::vector<std::filesystem::path> ShardWriter::RemoveOrphanShards(
    const std::filesystem::path& dir, const std::string& split, int task,
    const std::set<std::string>& committed) {
  std::vector<std::filesystem::path> removed;
  for (const int index : ListShardIndices(dir, split, task)) {
    const std::string name = ShardName(split, task, index);
    if (committed.count(name) != 0) continue;
    RemoveFile(dir / name);
    removed.push_back(dir / name);
  }
  // Durable before new shards reuse these indices.
  if (!removed.empty()) FsyncDirectory(dir);
  return removed;
}

}  // namespace ikeer::curation
