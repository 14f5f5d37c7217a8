// Tests of io/npz. numpy and Python's zipfile (Debian's python3) are the oracles: they write
// the archives we must read (np.savez, np.savez_compressed, zip64, data descriptors, and
// deliberately broken ones) and describe their contents independently; and they load and
// inspect the archives we write.
//
// Why one file of ~650 lines: one format, and the Python archive writers that are the oracle
// (~200 lines) are shared by every case.
#include "io/npz.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "io/hash.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::HexDecode;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::Split;
using ::ikeer::testing::WriteTextFile;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  for (const std::string& l : Split(text, '\n')) {
    if (!l.empty()) out.push_back(l);
  }
  return out;
}

std::vector<int64_t> ParseShape(const std::string& csv) {
  std::vector<int64_t> shape;
  if (!csv.empty()) {
    for (const std::string& d : Split(csv, ',')) shape.push_back(std::stoll(d));
  }
  return shape;
}

// Every fixture numpy/zipfile writes, generated once for the whole suite.
constexpr char kFixtures[] = R"PY(
import sys, os, io, zipfile, warnings
import numpy as np
out = sys.argv[1]
P = lambda n: os.path.join(out, n)
rng = np.random.default_rng(7)

def npy_bytes(a):
    b = io.BytesIO(); np.save(b, a); return b.getvalue()

# -- Every dtype, stored and deflated; described as key \t descr \t shape \t hex(tobytes()).
zoo = {
    'f4_2d': rng.standard_normal((3, 4)).astype('<f4'),
    'f8_3d': rng.standard_normal((2, 3, 5)),
    'i4_1d': rng.integers(-2**31, 2**31 - 1, size=7, dtype=np.int32),
    'i8_2d': rng.integers(-2**62, 2**62, size=(2, 2), dtype=np.int64),
    'u1_2d': rng.integers(0, 256, size=(4, 3), dtype=np.uint8),
    'b1_1d': rng.integers(0, 2, size=6).astype(bool),
    'model': np.array('smplx2020'),
    'rate': np.array(30, dtype=np.int32),
    'f8_0d': np.array(-0.1),
    'empty': np.zeros((0,)),
    'empty2d': np.zeros((0, 3), np.float32),
    'names': np.array(['a', 'h\u00e9llo', '\u65e5\u672c', '\U0001F600x', '']),
}
np.savez(P('zoo_stored.npz'), **zoo)
np.savez_compressed(P('zoo_deflated.npz'), **zoo)

# The same written through an unseekable stream: zipfile then uses data descriptors.
class Unseekable:
    def __init__(self, f): self.f = f
    def write(self, b): return self.f.write(b)
    def flush(self): self.f.flush()
for name, ctype in [('streamed_stored.npz', zipfile.ZIP_STORED),
                    ('streamed_deflated.npz', zipfile.ZIP_DEFLATED)]:
    with open(P(name), 'wb') as f:
        with zipfile.ZipFile(Unseekable(f), 'w', compression=ctype) as z:
            for k, a in zoo.items():
                z.writestr(k + '.npy', npy_bytes(a))
    assert zipfile.ZipFile(P(name)).infolist()[0].flag_bits & 0x08, name
# And with zip64 extra fields, as newer numpy writes (force_zip64=True).
with zipfile.ZipFile(P('zip64.npz'), 'w', compression=zipfile.ZIP_DEFLATED) as z:
    for k, a in zoo.items():
        with z.open(k + '.npy', 'w', force_zip64=True) as f:
            f.write(npy_bytes(a))
with open(P('zoo.tsv'), 'w') as m:
    for k, a in zoo.items():
        m.write('\t'.join([k, a.dtype.str, ','.join(map(str, a.shape)), a.tobytes().hex()]) + '\n')
    for k in ['model', 'names']:
        m.write('STR\t%s\t%s\n' % (k, ' '.join(str(x).encode().hex() or '-' for x in zoo[k].ravel())))

# -- A BEAT2-shaped sequence with exactly BEAT2's keys, dtypes and shapes (T = 1906).
T = 1906
beat = {
    'poses': (rng.standard_normal((T, 165)) * 0.3).astype('<f4'),
    'trans': np.cumsum(rng.standard_normal((T, 3)) * 1e-3, axis=0) + [0.0, 1.2, 0.0],
    'betas': rng.standard_normal(300).astype('<f4'),
    'expressions': rng.standard_normal((T, 100)),
    'model': np.array('smplx2020'),
    'gender': np.array('neutral'),
    'mocap_frame_rate': np.array(30, dtype=np.int32),
}
assert [beat[k].dtype.str for k in beat] == ['<f4', '<f8', '<f4', '<f8', '<U9', '<U7', '<i4']
np.savez(P('beat2_stored.npz'), **beat)
np.savez_compressed(P('beat2_deflated.npz'), **beat)
with open(P('beat2.tsv'), 'w') as m:
    for k, a in beat.items():
        m.write('\t'.join([k, a.dtype.str, ','.join(map(str, a.shape))]) + '\n')
        with open(P('beat2_%s.raw' % k), 'wb') as f:
            f.write(a.tobytes())
# Cut points for truncation: inside headers, inside data, exactly between two members and
# exactly at the central directory (where a streaming reader would see a clean end).
for name in ['beat2_stored.npz', 'beat2_deflated.npz']:
    z = zipfile.ZipFile(P(name))
    size = os.path.getsize(P(name))
    cuts = {1, 2, 4, 30, 100, size // 2, z.start_dir, z.start_dir + 46, size - 1, size - 10,
            size - 22, size - 23}
    cuts |= {i.header_offset for i in z.infolist()[1:]}
    with open(P(name + '.cuts'), 'w') as f:
        f.write('\n'.join(str(c) for c in sorted(cuts)) + '\n')

# -- Broken or unsupported archives.
np.savez(P('object.npz'), a=np.arange(3), x=np.array([{}], dtype=object))
np.savez(P('fortran.npz'), f=np.asfortranarray(np.arange(12.0).reshape(3, 4)))
np.savez(P('bigendian.npz'), b=np.arange(3, dtype='>f8'))
with zipfile.ZipFile(P('nonnpy.npz'), 'w') as z:
    z.writestr('a.npy', npy_bytes(np.arange(3)))
    z.writestr('readme.txt', 'hello')
with zipfile.ZipFile(P('directory.npz'), 'w') as z:
    z.writestr('a.npy', npy_bytes(np.arange(3)))
    z.writestr(zipfile.ZipInfo('sub/'), '')
with warnings.catch_warnings():
    warnings.simplefilter('ignore')
    with zipfile.ZipFile(P('duplicate.npz'), 'w') as z:
        z.writestr('a.npy', npy_bytes(np.arange(3)))
        z.writestr('b.npy', npy_bytes(np.arange(4)))
        z.writestr('a.npy', npy_bytes(np.arange(5)))
with zipfile.ZipFile(P('short_member.npz'), 'w') as z:
    z.writestr('a.npy', npy_bytes(np.arange(10.0))[:-5])
np.savez(P('empty.npz'))
# A body-model-like file: the members a loader needs beside ones we refuse.
np.savez(P('model_like.npz'), v_template=np.arange(12.0).reshape(4, 3),
         part2num=np.array([{'a': 1}], dtype=object), f=np.array([[0, 1, 2]], np.uint32),
         kintree_table=np.array([[4294967295, 0], [0, 1]], np.int64),
         weights_f16=np.zeros(3, np.float16))
np.savez(P('nonascii.npz'), **{'pos\u00e9': np.arange(2)})
# An AMASS-like archive as real releases write it: members a reader needs (float rate, bytes
# gender, a Fortran-order array) beside an object array and a Fortran float16 member nobody
# reads; stored and deflated.
amass = dict(poses=np.asfortranarray(rng.standard_normal((5, 156))),
             trans=rng.standard_normal((5, 3)).astype('>f4'),
             gender=np.array(b'female'), mocap_framerate=np.array(120.0000458),
             betas=rng.standard_normal(16).astype(np.float16),
             dmpls=np.asfortranarray(rng.standard_normal((5, 8)).astype(np.float16)),
             markers_latent_vids=np.array([{'C7': 3832}], dtype=object),
             expressions=np.asfortranarray(rng.standard_normal((5, 100)).astype('<f4')))
np.savez(P('amass_stored.npz'), **amass)
np.savez_compressed(P('amass_deflated.npz'), **amass)
with open(P('amass.tsv'), 'w') as f:
    for k in ['poses', 'trans', 'betas']:
        a = np.ascontiguousarray(amass[k].astype(amass[k].dtype.newbyteorder('<')))
        f.write(k + '\t' + ' '.join(float(x).hex() for x in a.ravel().astype(np.float64)) + '\n')
# Members whose headers claim far more than they hold: 10^12 elements, and a shape whose
# element count overflows int64; both must be refused from the header.
def claim(shape, descr='<f8'):
    h = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape)
    h = h + ' ' * (63 - (10 + len(h)) % 64) + '\n'
    return b'\x93NUMPY\x01\x00' + len(h).to_bytes(2, 'little') + h.encode() + b'\x00' * 16
for name, method in [('huge_stored.npz', zipfile.ZIP_STORED), ('huge_deflated.npz', zipfile.ZIP_DEFLATED)]:
    with zipfile.ZipFile(P(name), 'w', method) as z:
        z.writestr('ok.npy', npy_bytes(np.arange(3)))
        z.writestr('huge.npy', claim('(1000000000000,)'))
        z.writestr('overflow.npy', claim('(4294967296, 4294967296, 4)'))
        z.writestr('bigbytes.npy', claim('(2305843009213693952,)', '<U4'))
with open(P('notzip.npz'), 'w') as f:
    f.write('this is not a zip archive\n' * 10)
with open(P('single.npz'), 'wb') as f:
    f.write(npy_bytes(np.arange(3)))
open(P('zero_bytes.npz'), 'wb').close()

# Flipped bytes in the middle of member 'b.npy' (deflated: the inflater or the CRC must
# notice; stored: the CRC must), and a damaged central directory. zipfile must agree.
def local_data_start(data, info):
    lh = info.header_offset
    n = int.from_bytes(data[lh + 26:lh + 28], 'little')
    e = int.from_bytes(data[lh + 28:lh + 30], 'little')
    return lh + 30 + n + e
for name, fn in [('corrupt_deflated.npz', np.savez_compressed), ('corrupt_stored.npz', np.savez)]:
    fn(P(name), a=np.arange(1000.0), b=rng.standard_normal(20000), c=np.arange(10))
    info = zipfile.ZipFile(P(name)).getinfo('b.npy')
    data = bytearray(open(P(name), 'rb').read())
    mid = local_data_start(data, info) + info.compress_size // 2
    for i in range(8):
        data[mid + i] ^= 0xA5
    open(P(name), 'wb').write(bytes(data))
    try:
        zipfile.ZipFile(P(name)).read('b.npy')
        raise SystemExit('zipfile accepted ' + name)
    except (zipfile.BadZipFile, Exception) as e:
        pass
np.savez(P('corrupt_cd.npz'), a=np.arange(1000.0), b=np.arange(10))
z = zipfile.ZipFile(P('corrupt_cd.npz'))
data = bytearray(open(P('corrupt_cd.npz'), 'rb').read())
data[z.start_dir:z.start_dir + 4] = b'XXXX'
open(P('corrupt_cd.npz'), 'wb').write(bytes(data))
print('fixtures ok')
)PY";

class NpzTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("npz");
    auto r = RunPython(kFixtures, dir_->path().string());
    fixtures_ok_ = r.exit_code == 0 && r.output.find("fixtures ok") != std::string::npos;
    fixture_log_ = new std::string(r.output);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete fixture_log_;
  }
  void SetUp() override { ASSERT_TRUE(fixtures_ok_) << *fixture_log_; }

  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  // Expects Read(name) to throw an Error naming the file and containing every `parts`.
  static void ExpectReadError(const std::string& file, const std::vector<std::string>& parts) {
    SCOPED_TRACE(file);
    try {
      NpzFile::Read(file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file));
      for (const std::string& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
    }
  }

  static ScratchDir* dir_;
  static bool fixtures_ok_;
  static std::string* fixture_log_;
};

ScratchDir* NpzTest::dir_ = nullptr;
bool NpzTest::fixtures_ok_ = false;
std::string* NpzTest::fixture_log_ = nullptr;

TEST_F(NpzTest, ReadsEveryDtypeStoredDeflatedStreamedAndZip64) {
  const std::vector<std::string> lines = Lines(ReadTextFile(*dir_ / "zoo.tsv"));
  for (const std::string file : {"zoo_stored.npz", "zoo_deflated.npz", "streamed_stored.npz",
                                 "streamed_deflated.npz", "zip64.npz"}) {
    SCOPED_TRACE(file);
    const NpzFile npz = NpzFile::Read(Path(file));
    EXPECT_EQ(npz.path(), Path(file));
    EXPECT_EQ(npz.Keys(),
              (std::vector<std::string>{"b1_1d", "empty", "empty2d", "f4_2d", "f8_0d", "f8_3d",
                                        "i4_1d", "i8_2d", "model", "names", "rate", "u1_2d"}));
    for (const std::string& line : lines) {
      const std::vector<std::string> f = Split(line, '\t');
      if (f[0] == "STR") {
        const NpyArray& a = npz.Get(f[1]);
        const std::vector<std::string> vals = Split(f[2], ' ');
        ASSERT_EQ(static_cast<int64_t>(vals.size()), a.size());
        for (size_t i = 0; i < vals.size(); ++i) {
          EXPECT_EQ(a.StringAt(static_cast<int64_t>(i)), vals[i] == "-" ? "" : HexDecode(vals[i]));
        }
        continue;
      }
      ASSERT_EQ(f.size(), 4u) << line;
      SCOPED_TRACE(f[0]);
      ASSERT_TRUE(npz.Has(f[0]));
      const NpyArray& a = npz.Get(f[0]);
      EXPECT_EQ(a.descr(), f[1]);
      EXPECT_EQ(a.shape, ParseShape(f[2]));
      const std::string bytes = HexDecode(f[3]);
      ASSERT_EQ(a.bytes.size(), bytes.size());
      EXPECT_EQ(0, std::memcmp(a.bytes.data(), bytes.data(), bytes.size()));
    }
    EXPECT_EQ(npz.Get("model").ScalarString("model"), "smplx2020");
    EXPECT_EQ(npz.Get("rate").ScalarInt64("rate"), 30);
  }
}

TEST_F(NpzTest, ReadsBeat2ShapedFiles) {
  for (const std::string file : {"beat2_stored.npz", "beat2_deflated.npz"}) {
    SCOPED_TRACE(file);
    // Read speed belongs in `ikeer bench`, not in a unit test.
    const NpzFile npz = NpzFile::Read(Path(file));
    EXPECT_EQ(npz.Keys(),
              (std::vector<std::string>{"betas", "expressions", "gender", "mocap_frame_rate",
                                        "model", "poses", "trans"}));
    for (const std::string& line : Lines(ReadTextFile(*dir_ / "beat2.tsv"))) {
      const std::vector<std::string> f = Split(line, '\t');
      ASSERT_EQ(f.size(), 3u);
      SCOPED_TRACE(f[0]);
      const NpyArray& a = npz.Get(f[0]);
      EXPECT_EQ(a.descr(), f[1]);
      EXPECT_EQ(a.shape, ParseShape(f[2]));
      const std::string raw = ReadTextFile(*dir_ / ("beat2_" + f[0] + ".raw"));
      ASSERT_EQ(a.bytes.size(), raw.size());
      EXPECT_EQ(0, std::memcmp(a.bytes.data(), raw.data(), raw.size()));
    }
    EXPECT_EQ(npz.Get("poses").shape, (std::vector<int64_t>{1906, 165}));
    EXPECT_EQ(npz.Get("poses").ToDoubles("poses").size(), 1906u * 165u);
    EXPECT_EQ(npz.Get("model").ScalarString("model"), "smplx2020");
    EXPECT_EQ(npz.Get("gender").ScalarString("gender"), "neutral");
    EXPECT_EQ(npz.Get("mocap_frame_rate").ScalarDouble("mocap_frame_rate"), 30.0);
    EXPECT_THAT([&] { npz.Get("nope"); },
                ThrowsMessage<Error>(
                    HasSubstr(Path(file) + ": missing key 'nope' (has: betas, expressions, gender, "
                                           "mocap_frame_rate, model, poses, trans)")));
  }
}

TEST_F(NpzTest, ReadsAnEmptyArchive) {
  const NpzFile npz = NpzFile::Read(Path("empty.npz"));
  EXPECT_TRUE(npz.Keys().empty());
  EXPECT_THAT([&] { npz.Get("poses"); }, ThrowsMessage<Error>(HasSubstr("(has: nothing)")));
  for (NpzCompression c : {NpzCompression::kStored, NpzCompression::kDeflated}) {
    const std::string ours = SerializeNpz({}, c);
    EXPECT_TRUE(ours == ReadTextFile(*dir_ / "empty.npz")) << "numpy's empty archive differs";
    EXPECT_TRUE(NpzFile::FromBytes(ours, "ours.npz").Keys().empty());
  }
}

// A cut anywhere — inside a header, inside data, exactly between members, exactly at the
// central directory — must be reported, never answered with the members before the cut.
TEST_F(NpzTest, TruncatedArchivesAreReportedAtEveryCutPoint) {
  ScratchDir cut_dir("npz-cut");
  for (const std::string file : {"beat2_stored.npz", "beat2_deflated.npz"}) {
    const std::string data = ReadTextFile(*dir_ / file);
    const std::vector<std::string> cuts = Lines(ReadTextFile(*dir_ / (file + ".cuts")));
    ASSERT_GE(cuts.size(), 15u);
    for (const std::string& c : cuts) {
      const size_t cut = std::stoul(c);
      ASSERT_LT(cut, data.size());
      const std::string path = (cut_dir / (c + "_" + file)).string();
      WriteTextFile(path, data.substr(0, cut));
      ExpectReadError(path, {"truncated"});
      EXPECT_THAT([&] { NpzFile::FromBytes(std::string_view(data).substr(0, cut), "mem.npz"); },
                  ThrowsMessage<Error>(HasSubstr("mem.npz")));
    }
  }
  ExpectReadError(Path("zero_bytes.npz"), {"empty file", "truncated"});
}

TEST_F(NpzTest, CorruptMembersAreReportedWithTheMemberName) {
  ExpectReadError(Path("corrupt_deflated.npz"), {"b.npy", "corrupt"});
  ExpectReadError(Path("corrupt_stored.npz"), {"b.npy", "corrupt"});
  ExpectReadError(Path("corrupt_cd.npz"), {"corrupt"});
  ExpectReadError(Path("short_member.npz"), {"short_member.npz:a.npy", "truncated .npy data"});
}

TEST_F(NpzTest, RejectsUnsupportedMembersAndArchives) {
  ExpectReadError(Path("object.npz"), {"object.npz:x.npy", "object array", "unpickling"});
  // Fortran order and big-endian are read as numpy means them.
  EXPECT_EQ(NpzFile::Read(Path("fortran.npz")).Get("f").ToDoubles()[1], 1.0);
  EXPECT_EQ(NpzFile::Read(Path("fortran.npz")).Get("f").shape, (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(NpzFile::Read(Path("bigendian.npz")).Get("b").ToDoubles(),
            (std::vector<double>{0, 1, 2}));
  ExpectReadError(Path("nonnpy.npz"), {"nonnpy.npz:readme.txt", "not a <key>.npy"});
  ExpectReadError(Path("directory.npz"), {"directory.npz:sub/", "not a <key>.npy"});
  ExpectReadError(Path("duplicate.npz"), {"duplicate member 'a.npy'"});
  ExpectReadError(Path("notzip.npz"), {"not an .npz (zip) archive"});
  ExpectReadError(Path("single.npz"), {"single .npy array, not an .npz"});
  ExpectReadError(Path("does_not_exist.npz"), {"cannot open"});
  ExpectReadError(dir_->path().string(), {"not a regular file"});
  // A non-ASCII key is readable only in a UTF-8 locale (tests run in the C locale).
  try {
    EXPECT_TRUE(NpzFile::Read(Path("nonascii.npz")).Has("pos\xc3\xa9"));
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nonascii.npz: unreadable member header"));
    EXPECT_THAT(e.what(), HasSubstr("keys must be ASCII"));
  }
}

TEST_F(NpzTest, ReadsOnlyTheRequestedKeys) {
  const std::string path = Path("model_like.npz");
  ExpectReadError(path, {"model_like.npz:part2num.npy", "object array"});
  const std::vector<std::string> keys = {"v_template", "kintree_table", "f", "absent"};
  const NpzFile npz = NpzFile::Read(path, keys);
  EXPECT_EQ(npz.Keys(), (std::vector<std::string>{"f", "kintree_table", "v_template"}));
  EXPECT_EQ(npz.Get("f").descr(), "<u4");
  EXPECT_EQ(npz.Get("f").ToInt64s(), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(npz.Get("kintree_table").ToInt64s(), (std::vector<int64_t>{4294967295LL, 0, 0, 1}));
  EXPECT_EQ(npz.Get("v_template").ToDoubles()[11], 11.0);
  EXPECT_THAT([&] { npz.Get("absent"); }, ThrowsMessage<Error>(HasSubstr("missing key 'absent'")));
  // The same from memory; and structure is still checked for skipped members.
  EXPECT_EQ(NpzFile::FromBytes(ReadTextFile(path), "m.npz", keys).Keys().size(), 3u);
  EXPECT_TRUE(NpzFile::FromBytes(ReadTextFile(path), "m.npz", {}).Keys().empty());
  ExpectReadError(Path("duplicate.npz"), {"duplicate member 'a.npy'"});
  EXPECT_THAT([&] { NpzFile::Read(Path("duplicate.npz"), {"b"}); },
              ThrowsMessage<Error>(HasSubstr("duplicate member 'a.npy'")));
  EXPECT_THAT([&] { NpzFile::Read(Path("nonnpy.npz"), {"a"}); },
              ThrowsMessage<Error>(HasSubstr("readme.txt")));
}

// The lazy archive: one read, hashed and parsed from the same bytes; only the members asked
// for are decoded, so an object array or a float16 Fortran member nobody needs never matters.
TEST_F(NpzTest, ArchiveDecodesOnlyWhatIsAskedFromOneRead) {
  std::map<std::string, std::vector<double>> expected;
  for (const std::string& line : Lines(ReadTextFile(*dir_ / "amass.tsv"))) {
    const std::vector<std::string> f = Split(line, '\t');
    for (const std::string& v : Split(f[1], ' '))
      expected[f[0]].push_back(std::strtod(v.c_str(), nullptr));
  }
  for (const std::string file : {"amass_stored.npz", "amass_deflated.npz"}) {
    SCOPED_TRACE(file);
    // The eager reader refuses the file as a whole (it holds an object array) ...
    ExpectReadError(Path(file), {"markers_latent_vids.npy", "object array"});
    // ... the lazy one lists it and reads what it is asked for.
    const NpzArchive npz = NpzArchive::Open(Path(file));
    EXPECT_EQ(npz.Sha256(), Sha256FileHex(Path(file)));
    EXPECT_EQ(npz.Keys(), (std::vector<std::string>{"betas", "dmpls", "expressions", "gender",
                                                    "markers_latent_vids", "mocap_framerate",
                                                    "poses", "trans"}));
    for (const auto& [key, values] : expected) {
      const NpyArray a = npz.Get(key);
      EXPECT_EQ(a.ToDoubles(), values) << key;
    }
    EXPECT_EQ(npz.Get("poses").shape, (std::vector<int64_t>{5, 156}));
    EXPECT_EQ(npz.Get("gender").ScalarString(), "female");
    EXPECT_EQ(npz.Get("mocap_framerate").ScalarDouble(), 120.0000458);
    const NpyHeader h = npz.Header("markers_latent_vids");
    EXPECT_TRUE(h.pickled);
    EXPECT_TRUE(npz.Header("poses").fortran_order);
    EXPECT_TRUE(npz.Header("trans").big_endian);
    EXPECT_THAT([&] { npz.Get("markers_latent_vids"); },
                ThrowsMessage<Error>(
                    AllOf(HasSubstr(file + ":markers_latent_vids.npy"), HasSubstr("unpickling"))));
    // A needed member that is pickled, missing or of the wrong kind: file, member, expectation.
    EXPECT_THAT(
        [&] { RequireMember(npz, "markers_latent_vids", NpyKind::kNumber, "shape (T, 3)"); },
        ThrowsMessage<Error>(AllOf(HasSubstr(Path(file) + ": member 'markers_latent_vids'"),
                                   HasSubstr("pickled object array"),
                                   HasSubstr("expected a numeric array, shape (T, 3)"))));
    EXPECT_THAT([&] { RequireMember(npz, "gender", NpyKind::kNumber, "a scalar"); },
                ThrowsMessage<Error>(AllOf(HasSubstr("member 'gender' has dtype '|S6'"),
                                           HasSubstr("expected a numeric array, a scalar"))));
    EXPECT_THAT([&] { RequireMember(npz, "poses", NpyKind::kString, "a scalar"); },
                ThrowsMessage<Error>(HasSubstr("expected a string (str or bytes), a scalar")));
    EXPECT_THAT([&] { RequireMember(npz, "mocap_frame_rate", NpyKind::kNumber, "a scalar"); },
                ThrowsMessage<Error>(AllOf(HasSubstr("member 'mocap_frame_rate' is missing"),
                                           HasSubstr("has: betas, dmpls"))));
    EXPECT_EQ(RequireMember(npz, "trans", NpyKind::kNumber, "").ToDoubles(), expected["trans"]);
    // The same from bytes already in memory.
    const NpzArchive mem = NpzArchive::FromBytes(ReadTextFile(Path(file)), "mem.npz");
    EXPECT_EQ(mem.Get("betas").ToDoubles(), expected["betas"]);
  }
  EXPECT_THAT([&] { NpzArchive::Open(Path("duplicate.npz")); },
              ThrowsMessage<Error>(HasSubstr("duplicate member 'a.npy'")));
  EXPECT_THAT([&] { NpzArchive::Open(Path("corrupt_cd.npz")); },
              ThrowsMessage<Error>(HasSubstr("corrupt")));
  EXPECT_THAT([&] { NpzArchive::Open(Path("corrupt_deflated.npz")).Get("b"); },
              ThrowsMessage<Error>(AllOf(HasSubstr("b.npy"), HasSubstr("corrupt"))));
  EXPECT_EQ(NpzArchive::Open(Path("corrupt_deflated.npz")).Get("c").size(), 10);
  EXPECT_TRUE(NpzArchive::Open(Path("empty.npz")).Keys().empty());
}

// Headers that claim 10^12 elements, or a shape whose size overflows, are refused from the
// header: the claim is checked against the member's real size before anything is allocated
// (the test would run out of memory otherwise).
TEST_F(NpzTest, HugeClaimsAreRefusedBeforeAllocating) {
  for (const std::string file : {"huge_stored.npz", "huge_deflated.npz"}) {
    SCOPED_TRACE(file);
    const NpzArchive npz = NpzArchive::Open(Path(file));
    EXPECT_EQ(npz.Get("ok").size(), 3);
    EXPECT_THAT([&] { npz.Get("huge"); },
                ThrowsMessage<Error>(
                    AllOf(HasSubstr(file + ":huge.npy"), HasSubstr("needs 8000000000000 bytes"))));
    EXPECT_THAT([&] { npz.Get("overflow"); },
                ThrowsMessage<Error>(AllOf(HasSubstr("overflow.npy"), HasSubstr("too many"))));
    EXPECT_THAT(
        [&] { npz.Get("bigbytes"); },
        ThrowsMessage<Error>(AllOf(HasSubstr("bigbytes.npy"), HasSubstr("too many bytes"))));
    EXPECT_THAT([&] { NpzFile::Read(Path(file), {"huge"}); },
                ThrowsMessage<Error>(HasSubstr("needs 8000000000000 bytes")));
  }
}

// The arrays both sides build from the same formula (i * 0.37 - 5 in IEEE double).
std::vector<std::pair<std::string, NpyArray>> FormulaArrays() {
  auto ramp = [](int n) {
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) v[i] = i * 0.37 - 5.0;
    return v;
  };
  std::vector<float> poses;
  for (double v : ramp(4 * 165)) poses.push_back(static_cast<float>(v));
  std::vector<int64_t> ids(24);
  for (int i = 0; i < 24; ++i) ids[i] = i * 1000003LL - 7;
  std::vector<uint8_t> pix(8);
  for (int i = 0; i < 8; ++i) pix[i] = static_cast<uint8_t>(i * 30);
  return {
      {"poses", NpyArray::FromFloats({4, 165}, poses)},
      {"trans", NpyArray::FromDoubles({4, 3}, ramp(12))},
      {"count", NpyArray::ScalarInt32(30)},
      {"ids", NpyArray::FromInt64s({2, 3, 4}, ids)},
      {"mask", NpyArray::FromBools({5}, {true, false, true, false, true})},
      {"pix", NpyArray::FromUInt8s({2, 2, 2}, pix)},
      {"model", NpyArray::FromString("smplx2020")},
      {"names", NpyArray::FromStrings({2}, {"neutral", "\xc3\x9f\xe6\x97\xa5"})},
      {"empty", NpyArray::FromDoubles({0, 3}, {})},
      {"rate", NpyArray::ScalarFloat64(29.97)},
  };
}

TEST_F(NpzTest, NumpyLoadsWhatWeWrite) {
  ScratchDir out("npz-write");
  const auto arrays = FormulaArrays();
  WriteNpz((out / "ours_stored.npz").string(), arrays, NpzCompression::kStored);
  WriteNpz((out / "ours_deflated.npz").string(), arrays, NpzCompression::kDeflated);
  auto r = RunPython(R"PY(
import sys, os, zipfile
import numpy as np
d = sys.argv[1]
def ramp(n): return np.arange(n, dtype=np.float64) * 0.37 - 5.0
expected = {
    'poses': ramp(660).astype(np.float32).reshape(4, 165),
    'trans': ramp(12).reshape(4, 3),
    'count': np.array(30, np.int32),
    'ids': np.arange(24, dtype=np.int64).reshape(2, 3, 4) * 1000003 - 7,
    'mask': np.array([True, False, True, False, True]),
    'pix': (np.arange(8) * 30).astype(np.uint8).reshape(2, 2, 2),
    'model': np.array('smplx2020'),
    'names': np.array(['neutral', '\u00df\u65e5']),
    'empty': np.zeros((0, 3)),
    'rate': np.array(29.97),
}
for name, ctype in [('ours_stored.npz', zipfile.ZIP_STORED),
                    ('ours_deflated.npz', zipfile.ZIP_DEFLATED)]:
    path = os.path.join(d, name)
    z = zipfile.ZipFile(path)
    assert z.testzip() is None, name
    assert z.namelist() == [k + '.npy' for k in expected], z.namelist()
    for info in z.infolist():
        assert info.compress_type == ctype, (name, info.filename, info.compress_type)
        assert info.date_time == (1980, 1, 1, 0, 0, 0), info.date_time
    with np.load(path) as f:
        assert sorted(f.files) == sorted(expected), f.files
        for k, e in expected.items():
            a = f[k]
            assert a.dtype == e.dtype and a.shape == e.shape, (name, k, a.dtype, a.shape)
            assert np.array_equal(a, e), (name, k)
    print('ok', name)
)PY",
                     out.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok ours_stored.npz"));
  EXPECT_THAT(r.output, HasSubstr("ok ours_deflated.npz"));
  // Only the two archives: the temporaries were renamed away.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(out.path())) {
    ++entries;
    EXPECT_EQ(e.path().extension(), ".npz") << e.path();
  }
  EXPECT_EQ(entries, 2);
}

TEST_F(NpzTest, RoundTripsThroughOurReader) {
  const auto arrays = FormulaArrays();
  for (NpzCompression c : {NpzCompression::kStored, NpzCompression::kDeflated}) {
    const NpzFile npz = NpzFile::FromBytes(SerializeNpz(arrays, c), "mem.npz");
    ASSERT_EQ(npz.Keys().size(), arrays.size());
    for (const auto& [key, a] : arrays) {
      const NpyArray& b = npz.Get(key);
      EXPECT_EQ(b.dtype, a.dtype) << key;
      EXPECT_EQ(b.shape, a.shape) << key;
      EXPECT_EQ(b.unicode_chars, a.unicode_chars) << key;
      EXPECT_EQ(b.bytes, a.bytes) << key;
    }
  }
}

TEST_F(NpzTest, WrittenBytesAreDeterministicAcrossRunsAndTimeZones) {
  ScratchDir out("npz-det");
  const auto arrays = FormulaArrays();
  for (NpzCompression c : {NpzCompression::kStored, NpzCompression::kDeflated}) {
    const std::string first = SerializeNpz(arrays, c);
    EXPECT_EQ(SerializeNpz(arrays, c), first);
    // libarchive converts any set mtime with localtime(); ours must not depend on TZ.
    const char* old_tz = std::getenv("TZ");
    const std::string saved = old_tz != nullptr ? old_tz : "";
    for (const char* tz : {"UTC", "America/New_York", "Asia/Tokyo", "Pacific/Kiritimati"}) {
      ::setenv("TZ", tz, 1);
      ::tzset();
      EXPECT_TRUE(SerializeNpz(arrays, c) == first) << tz;
    }
    if (old_tz != nullptr) {
      ::setenv("TZ", saved.c_str(), 1);
    } else {
      ::unsetenv("TZ");
    }
    ::tzset();
    const std::string path = (out / "det.npz").string();
    WriteNpz(path, arrays, c);
    EXPECT_TRUE(ReadTextFile(path) == first);
  }
  // Deflate really compresses (the formula data is highly redundant when repeated).
  std::vector<double> zeros(100000, 0.0);
  const std::vector<std::pair<std::string, NpyArray>> big = {
      {"z", NpyArray::FromDoubles({100000}, zeros)}};
  EXPECT_LT(SerializeNpz(big, NpzCompression::kDeflated).size() * 20,
            SerializeNpz(big, NpzCompression::kStored).size());
}

TEST_F(NpzTest, WriterRejectsBadKeysNamingThePath) {
  ScratchDir out("npz-badkeys");
  const std::string path = (out / "bad.npz").string();
  const NpyArray a = NpyArray::ScalarInt32(1);
  EXPECT_THAT(
      [&] {
        WriteNpz(path, {{"a", a}, {"a", a}});
      },
      ThrowsMessage<Error>(HasSubstr(path + ": SerializeNpz: duplicate key 'a'")));
  EXPECT_THAT(
      [&] {
        WriteNpz(path, {{"", a}});
      },
      ThrowsMessage<Error>(HasSubstr(path + ": SerializeNpz: empty key")));
  EXPECT_THAT(
      [&] {
        WriteNpz(path, {{"pos\xc3\xa9", a}});
      },
      ThrowsMessage<Error>(HasSubstr("keys must be printable ASCII")));
  NpyArray broken = NpyArray::FromDoubles({2}, {1.0, 2.0});
  broken.shape = {3};
  EXPECT_THAT([&] { WriteNpz(path, {{"x", broken}}); }, ThrowsMessage<Error>(HasSubstr(path)));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(out.path()));
}

}  // namespace
}  // namespace ikeer::io
