// Writes kept sequences as WebDataset tar shards, atomically: a shard is either absent or
// complete, never half-written, whatever moment the process is killed at.
//
// One writer serves one output folder and one (split, task) pair and names its shards
// `{split}-{task:03d}-{shard:05d}.tar`. A sample is one WebDataset sample: its key and ordered
// members `<key>.<extension>` (`motion.npy`, `dof.npy`, `json`, `audio.wav`, ...). A sequence
// cut into several pieces gives several samples, added together with AddGroup() so that they
// land in the same shard: one sequence = one shard is what lets the ledger record a sequence
// as kept (or not) with a single shard name, which the resume protocol below depends on.
// Samples are packed greedily in the order they are added; a shard rolls over before a sample
// (group) that would push it past `max_bytes` or `max_samples`, so shard boundaries depend only
// on the sample sizes (a sample or group bigger than the limits on its own gets a shard of its
// own, over the limit).
//
// The open shard lives under a hidden temporary name `.{name}.tmp-<pid>` in the same folder.
// Finishing it writes the end marker, fsyncs the file, renames it to its final name and fsyncs
// the folder; only then is it reported as a `FinishedShard` with the keys it holds, for the
// caller to commit to the ledger. The resume protocol that makes "no sequence lost, none
// duplicated" hold (the runner's job, with curation::Ledger as the source of truth):
//
//   1. hold the task's ledger (it locks out a second runner on the same task);
//   2. RemoveStaleTemporaries(dir, split, task) — shards a killed run never finished;
//   3. RemoveOrphanShards(dir, split, task, ledger.KeptShards()) — shards renamed into place
//      but killed before their ledger commit; their sequences are still pending and will be
//      written again, byte-identical;
//   4. ShardWriter(dir, split, task, NextShardIndex(dir, split, task), limits);
//   5. for each kept sequence, in input order: for (auto& s : writer.AddGroup(its samples))
//      ledger.CommitKept(s.name, rows of the sequences in s.keys); at the end, the same with
//      FinishShard(). (Were one sequence's pieces split over two shards, a kill between the two
//      commits would duplicate the first pieces on resume, and a shard holding only non-final
//      pieces would look like an orphan.)
//
// A writer destroyed with an unfinished shard deletes its temporary file: those samples were
// never reported, so the ledger still has them pending.
//
// Not thread-safe: the runner's in-order commit path owns the writer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/tar_writer.h"

namespace ikeer::curation {

// One WebDataset sample. Members are (extension, bytes), written in this order as
// `<key>.<extension>`. The key may not contain '.', '/' or control bytes (WebDataset splits the
// member name at the first dot); extensions are non-empty, may contain dots ("motion.npy"), and
// must be unique within the sample.
struct ShardSample {
  std::string key;
  std::vector<std::pair<std::string, std::string>> members;
};

struct ShardLimits {
  // Largest shard file, in bytes, counting tar headers, padding and the end marker.
  uint64_t max_bytes = uint64_t{1} << 30;
  // Most samples per shard; 0 = no limit.
  int64_t max_samples = 0;
};

// A shard that is complete, durable and visible under its final name.
struct FinishedShard {
  int index = 0;
  std::string name;  // file name, e.g. "train-003-00012.tar" (what the ledger records)
  std::filesystem::path path;
  std::vector<std::string> keys;  // in the order they were added
  uint64_t bytes = 0;             // file size
};

class ShardWriter {
 public:
  // Creates `dir` if needed. Shards are numbered from `first_index` (on resume,
  // NextShardIndex()). Throws Error for an invalid split, task or limits.
  ShardWriter(std::filesystem::path dir, std::string split, int task, int first_index,
              ShardLimits limits = {});
  ~ShardWriter();  // abandons (deletes) an unfinished shard
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  // Appends a sample. Returns the shards this call finished, oldest first: the previous shard
  // when this sample did not fit in it, and this sample's shard when it is now full (the
  // sample limit is reached, or no further sample could fit in the byte limit). Throws Error
  // for an invalid or duplicate key, an invalid extension, or an I/O failure (after which the
  // writer is unusable).
  std::vector<FinishedShard> Add(const ShardSample& sample);
  // Appends samples that must share a shard (one sequence's pieces), in order, with the same
  // rules as Add() applied to the group as a whole. Throws Error for an empty group.
  std::vector<FinishedShard> AddGroup(const std::vector<ShardSample>& group);

  // Finishes the open shard, if it holds any sample. The writer stays usable: the next Add()
  // opens the next shard index.
  std::optional<FinishedShard> FinishShard();

  // Index the next shard to open will get (the open shard's index while one is open).
  int current_index() const { return index_; }
  int64_t open_samples() const { return static_cast<int64_t>(open_keys_.size()); }

  // Bytes `sample` adds to a shard (headers + padded data; the end marker not included).
  static uint64_t SampleBytes(const ShardSample& sample);

  // "{split}-{task:03d}-{index:05d}.tar".
  static std::string ShardName(const std::string& split, int task, int index);
  // Indices of the finished shards of (split, task) in `dir`, ascending; empty if `dir` does
  // not exist.
  static std::vector<int> ListShardIndices(const std::filesystem::path& dir,
                                           const std::string& split, int task);
  // One past the highest existing shard index of (split, task), 0 when there is none.
  static int NextShardIndex(const std::filesystem::path& dir, const std::string& split, int task);
  // Deletes the temporary files of unfinished (split, task) shards left by killed runs; returns
  // what it removed. Only call while holding the task's ledger: a live writer of the same task
  // would lose its open shard. Other splits and tasks are never touched.
  static std::vector<std::filesystem::path> RemoveStaleTemporaries(const std::filesystem::path& dir,
                                                                   const std::string& split,
                                                                   int task);
  // Deletes finished (split, task) shards whose names are not in `committed` (a run killed
  // between rename and ledger commit); returns what it removed.
  static std::vector<std::filesystem::path> RemoveOrphanShards(
      const std::filesystem::path& dir, const std::string& split, int task,
      const std::set<std::string>& committed);

 private:
  std::vector<FinishedShard> AddSamples(const std::vector<const ShardSample*>& group);
  bool IsFull() const;
  FinishedShard Finish();
  void Abandon() noexcept;

  std::filesystem::path dir_;
  std::string split_;
  int task_;
  int index_;
  ShardLimits limits_;

  std::unique_ptr<io::TarWriter> tar_;  // the open shard, if any
  std::filesystem::path temp_path_;
  std::vector<std::string> open_keys_;
  std::set<std::string> seen_keys_;  // every key this writer accepted, across shards
  bool failed_ = false;
};

}  // namespace ikeer::curation
