// io/tar_writer: Python's tarfile is the oracle for what the archive says; the file system for
// how big it is; a hand-derived ustar size formula for EntrySize.
#include "io/tar_writer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::io {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::RunPython;
using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;

std::string RandomBytes(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  return bytes;
}

// ustar: one 512-byte header, data padded to 512 (derived from the format, not the code).
uint64_t UstarEntryBytes(uint64_t size) { return 512 + (size + 511) / 512 * 512; }

std::vector<std::pair<std::string, std::string>> SampleMembers() {
  return {
      {"2_scott_0_1_1.json", "{\"id\": \"2_scott_0_1_1\"}"},
      {"2_scott_0_1_1.motion.npy", RandomBytes(4000, 1)},
      {"2_scott_0_1_1.empty", ""},
      {"2_scott_0_1_1.exact", RandomBytes(1024, 2)},
      // Longer than ustar's 100-character name field and without a '/' to split at: needs a
      // pax `path` record.
      {std::string(140, 'k') + ".audio.wav", RandomBytes(30000, 3)},
  };
}

TEST(TarWriterTest, PythonTarfileReadsMembersInOrderWithPinnedHeaders) {
  ScratchDir dir("tar-python");
  const auto members = SampleMembers();
  std::filesystem::create_directories(dir / "expected");
  std::string order;
  {
    TarWriter tar((dir / "a.tar").string());
    for (size_t i = 0; i < members.size(); ++i) {
      tar.Add(members[i].first, members[i].second);
      WriteTextFile(dir.path() / "expected" / std::to_string(i), members[i].second);
      order += members[i].first + "\n";
    }
    tar.Close();
  }
  WriteTextFile(dir / "order.txt", order);
  const std::string script = R"py(
import sys, tarfile, os
d = sys.argv[1]
names = open(os.path.join(d, "order.txt")).read().split("\n")[:-1]
with tarfile.open(os.path.join(d, "a.tar"), "r:") as t:
    ms = t.getmembers()
    assert [m.name for m in ms] == names, [m.name for m in ms]
    for i, m in enumerate(ms):
        assert m.isreg(), m.name
        assert (m.mtime, m.uid, m.gid, m.uname, m.gname, m.mode) == (0, 0, 0, "", "", 0o644), \
            (m.name, m.mtime, m.uid, m.gid, m.uname, m.gname, oct(m.mode))
        data = t.extractfile(m).read()
        assert data == open(os.path.join(d, "expected", str(i)), "rb").read(), m.name
print("OK", len(ms))
)py";
  const auto result = RunPython(script, dir.path().string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("OK 5"), std::string::npos) << result.output;
}

TEST(TarWriterTest, SameMembersGiveIdenticalBytes) {
  ScratchDir dir("tar-determinism");
  for (const char* name : {"a.tar", "b.tar"}) {
    TarWriter tar((dir / name).string());
    for (const auto& [member, bytes] : SampleMembers()) tar.Add(member, bytes);
    tar.Close();
  }
  const std::string a = ReadTextFile(dir / "a.tar");
  const std::string b = ReadTextFile(dir / "b.tar");
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "two writes of the same members differ";
  // And a different member order is a different archive (order is part of the content).
  {
    auto members = SampleMembers();
    std::swap(members[0], members[1]);
    TarWriter tar((dir / "c.tar").string());
    for (const auto& [member, bytes] : members) tar.Add(member, bytes);
    tar.Close();
  }
  EXPECT_FALSE(ReadTextFile(dir / "c.tar") == a);
}

TEST(TarWriterTest, EntrySizeAndBytesWrittenMatchTheFile) {
  ScratchDir dir("tar-sizes");
  TarWriter tar((dir / "s.tar").string());
  uint64_t expected_total = 0;
  const std::vector<std::string> names = {"k.json", std::string(100, 'n'),  // fits ustar exactly
                                          std::string(101, 'p'),            // pax
                                          std::string(60, 'a') + "/" + std::string(80, 'b')};
  for (const std::string& name : names) {
    for (const uint64_t size : {0, 1, 511, 512, 513, 10000}) {
      const uint64_t predicted = TarWriter::EntrySize(name, size);
      if (name.size() <= 100) {
        EXPECT_EQ(predicted, UstarEntryBytes(size)) << name << " " << size;
      }
      if (name.size() > 100 && name.find('/') == std::string::npos) {
        // A pax extended header (512 + its padded records) precedes the ustar header.
        EXPECT_GE(predicted, UstarEntryBytes(size) + 1024) << name;
      }
      const uint64_t before = tar.bytes_written();
      tar.Add(name, RandomBytes(size, size));
      EXPECT_EQ(tar.bytes_written() - before, predicted) << name << " " << size;
      expected_total += predicted;
    }
  }
  EXPECT_EQ(tar.members(), 24);
  tar.Close();
  EXPECT_EQ(tar.bytes_written(), expected_total + TarWriter::kEndOfArchiveBytes);
  EXPECT_EQ(std::filesystem::file_size(dir / "s.tar"), tar.bytes_written());
  // Every member reads back, long names included.
  const auto read = ReadTar((dir / "s.tar").string());
  ASSERT_EQ(read.size(), 24u);
  EXPECT_EQ(read[13].first, names[2]);
  EXPECT_EQ(read[19].first, names[3]);
  EXPECT_EQ(read[23].second, RandomBytes(10000, 10000));
}

TEST(TarWriterTest, ReadTarReadsWhatPythonWrote) {
  ScratchDir dir("tar-read");
  // Python writes a pax archive with a directory entry, a long name, and binary data given by
  // a formula both sides evaluate.
  const std::string script = R"py(
import sys, tarfile, io
def data(n): return bytes((i * 7 + 3) % 256 for i in range(n))
with tarfile.open(sys.argv[1], "w", format=tarfile.PAX_FORMAT) as t:
    d = tarfile.TarInfo("somedir"); d.type = tarfile.DIRTYPE; t.addfile(d)
    for name, n in [("x.json", 10), ("y" * 120 + ".npy", 5000), ("z.bin", 0)]:
        info = tarfile.TarInfo(name); info.size = n; info.mtime = 1700000000
        t.addfile(info, io.BytesIO(data(n)))
)py";
  const auto result = RunPython(script, (dir / "py.tar").string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  auto data = [](size_t n) {
    std::string s(n, '\0');
    for (size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 7 + 3) % 256);
    return s;
  };
  const auto members = ReadTar((dir / "py.tar").string());
  ASSERT_EQ(members.size(), 3u);  // the directory is skipped
  EXPECT_EQ(members[0], std::make_pair(std::string("x.json"), data(10)));
  EXPECT_EQ(members[1], std::make_pair(std::string(120, 'y') + ".npy", data(5000)));
  EXPECT_EQ(members[2], std::make_pair(std::string("z.bin"), std::string()));
}

TEST(TarWriterTest, ReadTarNamesThePathOfATruncatedArchive) {
  ScratchDir dir("tar-truncated");
  const std::string path = (dir / "t.tar").string();
  {
    TarWriter tar(path);
    tar.Add("a.bin", RandomBytes(5000, 7));
    tar.Add("b.bin", RandomBytes(5000, 8));
    tar.Close();
  }
  std::filesystem::resize_file(path, 512 + 5120 + 512 + 2000);  // inside b.bin's data
  try {
    ReadTar(path);
    FAIL() << "no Error for a truncated archive";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("b.bin"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadTar((dir / "missing.tar").string()), Error);
}

TEST(TarWriterTest, RejectsMisuseWithTheFileNamed) {
  ScratchDir dir("tar-errors");
  const std::string path = (dir / "e.tar").string();
  TarWriter tar(path);
  EXPECT_THROW(tar.Add("", "x"), Error);
  EXPECT_THROW(tar.Add(std::string("caf\xc3\xa9.json"), "x"), Error);  // non-ASCII
  EXPECT_THROW(tar.Add(std::string("a\nb"), "x"), Error);
  tar.Add("ok.json", "{}");  // a rejected name leaves the writer usable
  tar.Close();
  try {
    tar.Add("late.json", "{}");
    FAIL() << "Add after Close accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(tar.Close(), Error);
  const auto read = ReadTar(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].first, "ok.json");
  try {
    TarWriter bad((dir / "no-such-dir" / "x.tar").string());
    FAIL() << "opened a file in a missing folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-dir"), std::string::npos) << e.what();
  }
}

// Under LeakSanitizer (tools/test --sanitize) this is also the regression test for the output
// buffers libarchive 3.6 leaks when an archive is freed without a close (io/tar_writer.cc).
TEST(TarWriterTest, AbandonedWriterNeverWritesTheEndMarker) {
  ScratchDir dir("tar-abandon");
  const std::string path = (dir / "x.tar").string();
  uint64_t logical = 0;
  {
    TarWriter tar(path);
    for (int i = 0; i < 5; ++i) tar.Add("m" + std::to_string(i) + ".bin", RandomBytes(7000, i));
    logical = tar.bytes_written();
  }  // destroyed without Close()
  const uint64_t size = std::filesystem::file_size(path);
  // Only whole 10240-byte records reached the file, so it stops short of the last member and
  // of the end marker.
  EXPECT_EQ(size % 10240, 0u);
  EXPECT_LT(size, logical);
}

}  // namespace
}  // namespace ikeer::io
