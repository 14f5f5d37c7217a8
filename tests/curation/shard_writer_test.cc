// curation/shard_writer: Python tarfile + numpy read the shards as a WebDataset reader would;
// rollover is checked against file sizes on disk and a hand-derived ustar size; crash safety by
// killing a forked writer.
//
// Why one file of ~530 lines: one writer, every case against the Python tarfile reader and
// the forked-writer harness defined here.
#include "curation/shard_writer.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "io/tar_writer.h"

namespace ikeer::curation {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::RunPython;
using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;

// A minimal .npy v1.0 writer for <f4 C-order arrays, written from the format spec so the test
// does not depend on io/npy.
std::string NpyFloat32(const std::vector<int64_t>& shape, const std::vector<float>& values) {
  std::string dims;  // Python tuple syntax: "29," and "2, 3"
  for (size_t i = 0; i < shape.size(); ++i) dims += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  return out;
}

ShardLimits Limits(uint64_t max_bytes, int64_t max_samples) {
  ShardLimits limits;
  limits.max_bytes = max_bytes;
  limits.max_samples = max_samples;
  return limits;
}

std::string RandomBytes(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  return bytes;
}

std::string Key(int i) {
  char key[32];
  std::snprintf(key, sizeof(key), "2_scott_0_%d_%d", i / 10, i);
  return key;
}

// Sample i: motion (i+1)x3 floats 0.25*k - i (exact in float32), dof, json, and audio bytes.
ShardSample MakeSample(int i, size_t audio_bytes = 3000) {
  ShardSample s;
  s.key = Key(i);
  std::vector<float> motion(static_cast<size_t>(3 * (i + 1)));
  for (size_t k = 0; k < motion.size(); ++k) motion[k] = 0.25f * static_cast<float>(k) - i;
  s.members.emplace_back("motion.npy", NpyFloat32({i + 1, 3}, motion));
  s.members.emplace_back("dof.npy", NpyFloat32({29}, std::vector<float>(29, 0.5f * i)));
  s.members.emplace_back("json", "{\"id\": \"" + s.key + "\"}");
  s.members.emplace_back("audio.wav", RandomBytes(audio_bytes, static_cast<uint64_t>(i)));
  return s;
}

// Hand-derived tar size of a sample with short member names: 512-byte header + padded data.
uint64_t UstarSampleBytes(const ShardSample& s) {
  uint64_t total = 0;
  for (const auto& [ext, bytes] : s.members) total += 512 + (bytes.size() + 511) / 512 * 512;
  return total;
}

std::vector<std::string> VisibleFiles(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(ShardWriterTest, PythonReadsShardsAsWebDatasetSamples) {
  ScratchDir dir("shard-python");
  const auto out = dir / "out";
  std::filesystem::create_directories(dir / "expected");
  std::string order;
  std::vector<FinishedShard> finished;
  {
    ShardWriter writer(out, "train", 3, 0, Limits(1 << 20, 4));
    for (int i = 0; i < 10; ++i) {
      const ShardSample s = MakeSample(i);
      for (auto& f : writer.Add(s)) finished.push_back(f);
      for (const auto& [ext, bytes] : s.members) {
        WriteTextFile(dir.path() / "expected" / (s.key + "." + ext), bytes);
        order += s.key + "." + ext + "\n";
      }
    }
    auto last = writer.FinishShard();
    ASSERT_TRUE(last.has_value());
    finished.push_back(*last);
  }
  ASSERT_EQ(finished.size(), 3u);
  EXPECT_EQ(finished[0].name, "train-003-00000.tar");
  EXPECT_EQ(finished[2].name, "train-003-00002.tar");
  EXPECT_EQ(finished[2].keys, (std::vector<std::string>{Key(8), Key(9)}));
  EXPECT_EQ(VisibleFiles(out),
            (std::vector<std::string>{"train-003-00000.tar", "train-003-00001.tar",
                                      "train-003-00002.tar"}));
  WriteTextFile(dir / "order.txt", order);
  const std::string script = R"py(
import sys, os, io, tarfile
import numpy as np
out, d = sys.argv[1], sys.argv[2]
names = open(os.path.join(d, "order.txt")).read().split("\n")[:-1]
seen, samples = [], {}
for shard in sorted(os.listdir(out)):
    with tarfile.open(os.path.join(out, shard), "r:") as t:
        for m in t.getmembers():
            assert m.isreg() and m.mtime == 0 and m.mode == 0o644 and m.uname == "", m.name
            data = t.extractfile(m).read()
            assert data == open(os.path.join(d, "expected", m.name), "rb").read(), m.name
            seen.append(m.name)
            key, ext = m.name.split(".", 1)  # WebDataset's rule: the key ends at the first dot
            samples.setdefault(key, {})[ext] = data
assert seen == names, seen
assert len(samples) == 10
for key, s in samples.items():
    i = int(key.split("_")[-1])
    assert list(s) == ["motion.npy", "dof.npy", "json", "audio.wav"], list(s)
    motion = np.load(io.BytesIO(s["motion.npy"]))
    assert motion.dtype == np.float32 and motion.shape == (i + 1, 3)
    expected = np.arange(3 * (i + 1), dtype=np.float32) * 0.25 - i
    assert np.array_equal(motion, expected.reshape(i + 1, 3))
    dof = np.load(io.BytesIO(s["dof.npy"]))
    assert dof.shape == (29,) and np.all(dof == np.float32(0.5 * i))
print("OK", len(seen))
)py";
  const auto result = RunPython(script, out.string() + " " + dir.path().string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("OK 40"), std::string::npos) << result.output;
}

TEST(ShardWriterTest, SamplesAreByteIdenticalWhateverTheShardBoundaries) {
  ScratchDir dir("shard-boundaries");
  std::vector<ShardSample> samples;
  for (int i = 0; i < 12; ++i) samples.push_back(MakeSample(i, 1000 + 300 * i));
  // One big shard, and the same samples cut in three places (as after resumes).
  {
    ShardWriter one(dir / "one", "val", 0, 0, {});
    for (const auto& s : samples) EXPECT_TRUE(one.Add(s).empty());
    ASSERT_TRUE(one.FinishShard().has_value());
  }
  {
    ShardWriter cut(dir / "cut", "val", 0, 7, {});
    for (size_t i = 0; i < samples.size(); ++i) {
      cut.Add(samples[i]);
      if (i == 2 || i == 3 || i == 8) {
        ASSERT_TRUE(cut.FinishShard().has_value());
      }
    }
    ASSERT_TRUE(cut.FinishShard().has_value());
    EXPECT_EQ(cut.current_index(), 11);
  }
  // A tar is its entries followed by the end marker, so the concatenated entries of the cut
  // shards must equal the entries of the single shard, byte for byte.
  const auto strip = [](const std::string& tar) {
    return tar.substr(0, tar.size() - io::TarWriter::kEndOfArchiveBytes);
  };
  const std::string whole = strip(ReadTextFile(dir / "one" / "val-000-00000.tar"));
  std::string joined;
  for (const int index : ShardWriter::ListShardIndices(dir / "cut", "val", 0)) {
    joined += strip(ReadTextFile(dir / "cut" / ShardWriter::ShardName("val", 0, index)));
  }
  EXPECT_EQ(ShardWriter::ListShardIndices(dir / "cut", "val", 0), (std::vector<int>{7, 8, 9, 10}));
  EXPECT_EQ(whole.size(), joined.size());
  EXPECT_TRUE(whole == joined);
}

TEST(ShardWriterTest, RolloverRespectsTheByteLimit) {
  ScratchDir dir("shard-rollover");
  const uint64_t max_bytes = 40000;
  std::mt19937_64 rng(20240611);
  std::vector<ShardSample> samples;
  for (int i = 0; i < 60; ++i) {
    size_t audio = rng() % 12000;
    if (i == 17) audio = 100000;  // larger than the limit on its own
    if (i == 18) audio = 100000;  // and twice in a row
    samples.push_back(MakeSample(i % 5, audio));
    samples.back().key = "s" + std::to_string(i);
  }
  std::vector<FinishedShard> finished;
  {
    ShardWriter writer(dir.path(), "train", 0, 0, Limits(max_bytes, 0));
    for (const auto& s : samples) {
      EXPECT_EQ(ShardWriter::SampleBytes(s), UstarSampleBytes(s));
      for (auto& f : writer.Add(s)) finished.push_back(f);
    }
    if (auto last = writer.FinishShard()) finished.push_back(*last);
  }
  ASSERT_GE(finished.size(), 5u);
  size_t next = 0;  // samples are packed in order, each exactly once
  for (size_t k = 0; k < finished.size(); ++k) {
    const FinishedShard& f = finished[k];
    EXPECT_EQ(f.index, static_cast<int>(k));
    const uint64_t size = std::filesystem::file_size(f.path);
    EXPECT_EQ(f.bytes, size);
    uint64_t entries = 0;
    for (const std::string& key : f.keys) {
      ASSERT_LT(next, samples.size());
      EXPECT_EQ(key, samples[next].key);
      entries += UstarSampleBytes(samples[next]);
      ++next;
    }
    EXPECT_EQ(size, entries + 1024) << f.name;
    if (f.keys.size() > 1) {
      EXPECT_LE(size, max_bytes) << f.name;
    }
    if (size > max_bytes) {
      EXPECT_EQ(f.keys.size(), 1u) << f.name;
    }
    // Greedy: the next shard's first sample would not have fitted into this one.
    if (next < samples.size()) {
      EXPECT_GT(size + UstarSampleBytes(samples[next]), max_bytes) << f.name;
    }
    // The shard holds exactly the reported keys, in order.
    std::vector<std::string> keys;
    for (const auto& [name, bytes] : io::ReadTar(f.path.string())) {
      const std::string key = name.substr(0, name.find('.'));
      if (keys.empty() || keys.back() != key) keys.push_back(key);
    }
    EXPECT_EQ(keys, f.keys);
  }
  EXPECT_EQ(next, samples.size());
  // The oversized samples got shards of their own.
  int alone = 0;
  for (const auto& f : finished)
    alone +=
        (f.keys == std::vector<std::string>{"s17"}) + (f.keys == std::vector<std::string>{"s18"});
  EXPECT_EQ(alone, 2);
  // Nothing hidden is left behind.
  for (const std::string& name : VisibleFiles(dir.path())) EXPECT_NE(name[0], '.') << name;
}

TEST(ShardWriterTest, SampleLimitFinishesTheShardAsSoonAsItIsFull) {
  ScratchDir dir("shard-count");
  ShardWriter writer(dir.path(), "test", 12, 0, Limits(1 << 30, 3));
  std::vector<size_t> finished_at;
  for (int i = 0; i < 10; ++i) {
    const auto finished = writer.Add(MakeSample(i));
    if (!finished.empty()) {
      ASSERT_EQ(finished.size(), 1u);
      EXPECT_EQ(finished[0].keys.size(), 3u);
      // Visible and complete the moment it is reported.
      EXPECT_TRUE(std::filesystem::exists(finished[0].path));
      EXPECT_EQ(io::ReadTar(finished[0].path.string()).size(), 12u);
      finished_at.push_back(static_cast<size_t>(i));
    }
  }
  EXPECT_EQ(finished_at, (std::vector<size_t>{2, 5, 8}));
  EXPECT_EQ(writer.open_samples(), 1);
  const auto last = writer.FinishShard();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->name, "test-012-00003.tar");
  EXPECT_FALSE(writer.FinishShard().has_value());  // nothing open
}

// Group g has keys "g<g>p<k>"; the group of a key is what precedes 'p'.
std::string GroupOf(const std::string& key) { return key.substr(0, key.find('p')); }

TEST(ShardWriterTest, AGroupNeverStraddlesTwoShards) {
  ScratchDir dir("shard-groups");
  {
    // Sample limit: groups of 3, 2, 5, 1, 2 with at most 4 per shard.
    ShardWriter writer(dir / "count", "train", 0, 0, Limits(1 << 30, 4));
    std::vector<size_t> sizes;
    int g = 0;
    for (const int n : {3, 2, 5, 1, 2}) {
      std::vector<ShardSample> group;
      for (int k = 0; k < n; ++k) {
        group.push_back(MakeSample(k));
        group.back().key = "g" + std::to_string(g) + "p" + std::to_string(k);
      }
      ++g;
      for (const auto& f : writer.AddGroup(group)) sizes.push_back(f.keys.size());
    }
    sizes.push_back(writer.FinishShard()->keys.size());
    // [3] [2] [5: alone, over the limit, finished at once] [1 + 2]
    EXPECT_EQ(sizes, (std::vector<size_t>{3, 2, 5, 3}));
  }
  // Byte and sample limits together, random group sizes: every group in exactly one shard,
  // limits kept unless a shard holds a single group, and packing greedy.
  const uint64_t max_bytes = 60000;
  const int64_t max_samples = 5;
  std::mt19937_64 rng(99);
  std::vector<std::vector<ShardSample>> groups;
  for (int g = 0; g < 40; ++g) {
    std::vector<ShardSample> group;
    const int n = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < n; ++k) {
      group.push_back(MakeSample(k, rng() % (g == 13 ? 80000 : 15000)));
      group.back().key = "g" + std::to_string(g) + "p" + std::to_string(k);
    }
    groups.push_back(std::move(group));
  }
  std::vector<FinishedShard> finished;
  {
    ShardWriter writer(dir / "mixed", "train", 0, 0, Limits(max_bytes, max_samples));
    for (const auto& group : groups) {
      for (auto& f : writer.AddGroup(group)) finished.push_back(f);
    }
    if (auto last = writer.FinishShard()) finished.push_back(*last);
  }
  std::map<std::string, uint64_t> group_bytes;
  std::map<std::string, int64_t> group_size;
  for (const auto& group : groups) {
    for (const auto& s : group) {
      group_bytes[GroupOf(s.key)] += UstarSampleBytes(s);
      ++group_size[GroupOf(s.key)];
    }
  }
  std::map<std::string, int> shard_of_group;
  std::vector<std::string> order;  // groups in shard order
  for (size_t i = 0; i < finished.size(); ++i) {
    std::set<std::string> in_shard;
    for (const std::string& key : finished[i].keys) {
      const std::string g = GroupOf(key);
      if (in_shard.insert(g).second) order.push_back(g);
      const auto [it, inserted] = shard_of_group.emplace(g, static_cast<int>(i));
      EXPECT_EQ(it->second, static_cast<int>(i)) << g << " is in two shards";
      (void)inserted;
    }
    for (const std::string& g : in_shard) {
      EXPECT_EQ(std::count_if(finished[i].keys.begin(), finished[i].keys.end(),
                              [&](const std::string& k) { return GroupOf(k) == g; }),
                group_size[g])
          << g << " incomplete in " << finished[i].name;
    }
    const uint64_t size = std::filesystem::file_size(finished[i].path);
    if (in_shard.size() > 1) {
      EXPECT_LE(size, max_bytes) << finished[i].name;
      EXPECT_LE(static_cast<int64_t>(finished[i].keys.size()), max_samples) << finished[i].name;
    }
    if (i + 1 < finished.size()) {
      const std::string next = GroupOf(finished[i + 1].keys.front());
      const bool bytes_full = size + group_bytes[next] > max_bytes;
      const bool count_full =
          static_cast<int64_t>(finished[i].keys.size()) + group_size[next] > max_samples;
      EXPECT_TRUE(bytes_full || count_full) << finished[i].name << " could have taken " << next;
    }
  }
  ASSERT_EQ(order.size(), groups.size());
  for (size_t g = 0; g < groups.size(); ++g) EXPECT_EQ(order[g], "g" + std::to_string(g));
}

TEST(ShardWriterTest, RejectsBadKeysAndMembersButStaysUsable) {
  ScratchDir dir("shard-keys");
  ShardWriter writer(dir.path(), "train", 0, 0);
  for (const std::string& key :
       std::vector<std::string>{"a.b", "a/b", "", "a b", std::string("caf\xc3\xa9")}) {
    ShardSample s = MakeSample(1);
    s.key = key;
    EXPECT_THROW(writer.Add(s), Error) << key;
  }
  ShardSample no_members{"k", {}};
  EXPECT_THROW(writer.Add(no_members), Error);
  for (const std::string& ext : std::vector<std::string>{"", ".npy", "npy.", "a..b", "a/b"}) {
    EXPECT_THROW(writer.Add({"k", {{ext, "x"}}}), Error) << ext;
  }
  EXPECT_THROW(writer.Add({"k", {{"json", "1"}, {"json", "2"}}}), Error);
  EXPECT_THROW(writer.AddGroup({}), Error);
  EXPECT_THROW(writer.AddGroup({MakeSample(7), MakeSample(7)}), Error);  // key twice in a group
  writer.Add(MakeSample(1));
  try {
    writer.Add(MakeSample(1));
    FAIL() << "duplicate key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(Key(1)), std::string::npos) << e.what();
  }
  // Duplicates are caught across shards too.
  ASSERT_TRUE(writer.FinishShard().has_value());
  EXPECT_THROW(writer.Add(MakeSample(1)), Error);
  writer.Add(MakeSample(2));
  const auto last = writer.FinishShard();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->keys, std::vector<std::string>{Key(2)});
  EXPECT_THROW(ShardWriter(dir.path(), "tr/ain", 0, 0), Error);
  EXPECT_THROW(ShardWriter(dir.path(), "train", -1, 0), Error);
  EXPECT_THROW(ShardWriter(dir.path(), "train", 0, 0, Limits(1000, 0)), Error);
}

TEST(ShardWriterTest, NeverOverwritesAnExistingShard) {
  ScratchDir dir("shard-overwrite");
  {
    ShardWriter writer(dir.path(), "train", 0, 0);
    writer.Add(MakeSample(1));
    writer.FinishShard();
  }
  const std::string before = ReadTextFile(dir / "train-000-00000.tar");
  ShardWriter again(dir.path(), "train", 0, 0);  // wrong first index
  EXPECT_THROW(again.Add(MakeSample(2)), Error);
  EXPECT_TRUE(ReadTextFile(dir / "train-000-00000.tar") == before);
  EXPECT_EQ(VisibleFiles(dir.path()), std::vector<std::string>{"train-000-00000.tar"});
}

TEST(ShardWriterTest, DestroyedWithoutFinishLeavesNothingBehind) {
  ScratchDir dir("shard-destroy");
  {
    ShardWriter writer(dir.path(), "train", 0, 0);
    writer.Add(MakeSample(1, 50000));
    writer.Add(MakeSample(2, 50000));
    EXPECT_EQ(VisibleFiles(dir.path()).size(), 1u);  // the temporary
    EXPECT_EQ(VisibleFiles(dir.path())[0].rfind(".train-000-00000.tar.tmp-", 0), 0u);
  }
  EXPECT_TRUE(VisibleFiles(dir.path()).empty());
}

// A child writes one full shard and half of the next, then dies without any cleanup
// (SIGKILL, or _exit which skips destructors).
void CrashWhileWriting(const std::filesystem::path& dir, bool use_sigkill) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      ShardWriter writer(dir, "train", 0, 0, Limits(1 << 30, 4));
      for (int i = 0; i < 6; ++i) writer.Add(MakeSample(i, 20000));
      // Die while the writer is alive: no destructor gets to tidy up.
      if (use_sigkill) ::raise(SIGKILL);
      ::_exit(0);
    } catch (...) {
      ::_exit(3);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  if (use_sigkill) {
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  } else {
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  }
  // The finished shard is visible and complete; the half-written one is not visible at all.
  std::vector<std::string> tars, hidden;
  for (const std::string& name : VisibleFiles(dir))
    (name[0] == '.' ? hidden : tars).push_back(name);
  EXPECT_EQ(tars, std::vector<std::string>{"train-000-00000.tar"});
  EXPECT_EQ(io::ReadTar((dir / "train-000-00000.tar").string()).size(), 16u);
  ASSERT_EQ(hidden.size(), 1u);
  EXPECT_EQ(hidden[0], ".train-000-00001.tar.tmp-" + std::to_string(child));
}

TEST(ShardWriterTest, KilledWriterLeavesOnlyFinishedShardsAndCleanupRemovesItsTemporary) {
  for (const bool use_sigkill : {true, false}) {
    ScratchDir dir("shard-crash");
    CrashWhileWriting(dir.path(), use_sigkill);
    if (HasFatalFailure()) return;
    // Temporaries of other tasks and splits (possibly live writers) must survive the cleanup.
    WriteTextFile(dir / ".train-001-00000.tar.tmp-1", "other task");
    WriteTextFile(dir / ".val-000-00000.tar.tmp-1", "other split");
    const auto removed = ShardWriter::RemoveStaleTemporaries(dir.path(), "train", 0);
    ASSERT_EQ(removed.size(), 1u);
    EXPECT_EQ(removed[0].filename().string().rfind(".train-000-00001.tar.tmp-", 0), 0u);
    EXPECT_EQ(VisibleFiles(dir.path()),
              (std::vector<std::string>{".train-001-00000.tar.tmp-1", ".val-000-00000.tar.tmp-1",
                                        "train-000-00000.tar"}));
    // Resume: the next shard index follows the finished one, and the rest is written.
    const int next = ShardWriter::NextShardIndex(dir.path(), "train", 0);
    EXPECT_EQ(next, 1);
    ShardWriter writer(dir.path(), "train", 0, next, Limits(1 << 30, 4));
    for (int i = 4; i < 6; ++i) writer.Add(MakeSample(i, 20000));
    const auto last = writer.FinishShard();
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->name, "train-000-00001.tar");
    EXPECT_EQ(last->keys, (std::vector<std::string>{Key(4), Key(5)}));
  }
}

TEST(ShardWriterTest, ListsOnlyCanonicalShardsOfItsSplitAndTask) {
  ScratchDir dir("shard-list");
  EXPECT_EQ(ShardWriter::NextShardIndex(dir / "missing", "train", 0), 0);
  EXPECT_TRUE(ShardWriter::ListShardIndices(dir / "missing", "train", 0).empty());
  for (const char* name :
       {"train-000-00003.tar", "train-000-00012.tar", "train-000-0004.tar",
        "train-000-00099.tar.bak", "train-001-00050.tar", "val-000-00060.tar",
        "xtrain-000-00070.tar", ".train-000-00080.tar.tmp-5", "train-000-123456.tar"}) {
    WriteTextFile(dir / name, "");
  }
  EXPECT_EQ(ShardWriter::ListShardIndices(dir.path(), "train", 0),
            (std::vector<int>{3, 12, 123456}));
  EXPECT_EQ(ShardWriter::NextShardIndex(dir.path(), "train", 0), 123457);
  EXPECT_EQ(ShardWriter::NextShardIndex(dir.path(), "train", 1), 51);
  EXPECT_EQ(ShardWriter::ShardName("train", 1000, 7), "train-1000-00007.tar");
}

TEST(ShardWriterTest, RemovesShardsTheLedgerNeverCommitted) {
  ScratchDir dir("shard-orphans");
  {
    ShardWriter writer(dir.path(), "train", 2, 0, Limits(1 << 30, 1));
    for (int i = 0; i < 3; ++i) writer.Add(MakeSample(i));
    ShardWriter other(dir.path(), "val", 2, 0, Limits(1 << 30, 1));
    other.Add(MakeSample(9));
  }
  const auto removed = ShardWriter::RemoveOrphanShards(
      dir.path(), "train", 2, {"train-002-00000.tar", "train-002-00001.tar"});
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0].filename(), "train-002-00002.tar");
  EXPECT_EQ(VisibleFiles(dir.path()),
            (std::vector<std::string>{"train-002-00000.tar", "train-002-00001.tar",
                                      "val-002-00000.tar"}));
  EXPECT_EQ(ShardWriter::NextShardIndex(dir.path(), "train", 2), 2);
}

}  // namespace
}  // namespace ikeer::curation
