// Tests of io/npy: numpy (Debian's python3) is the oracle. It writes arrays of every supported
// dtype and format version and describes them independently (raw bytes, element values); we
// read and compare. It also writes np.save files for arrays both sides build from the same
// formula, and our SerializeNpy must reproduce those bytes exactly.
//
// Why one file of ~600 lines: one format, and the numpy scripts that are the oracle are shared
// by the reading, writing and rejecting cases.
#include "io/npy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::HexDecode;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::Split;
using ::ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;

// The Python side of the reading tests: describes every .npy it wrote in a manifest line
//   file \t descr \t shape(csv) \t hex(a.tobytes()) \t values
// with values as float.hex (floats), decimal (ints, bools) or hex UTF-8 (strings, '-' = empty).
constexpr char kDescribe[] = R"PY(
import numpy as np
def describe(fname, a):
    if a.dtype.kind == 'f':
        vals = [float(x).hex() for x in a.ravel()]
    elif a.dtype.kind in 'iub':
        vals = [str(int(x)) for x in a.ravel()]
    else:
        vals = [str(x).encode('utf-8').hex() or '-' for x in a.ravel()]
    return '\t'.join([fname, a.dtype.str, ','.join(str(d) for d in a.shape),
                      a.tobytes().hex(), ' '.join(vals)])
)PY";

// Checks one array read by us against one manifest line written by numpy.
void ExpectMatchesManifest(const NpyArray& a, const std::string& line) {
  const std::vector<std::string> f = Split(line, '\t');
  ASSERT_EQ(f.size(), 5u) << line;
  SCOPED_TRACE(f[0]);
  EXPECT_EQ(a.descr(), f[1]);
  std::vector<int64_t> shape;
  if (!f[2].empty()) {
    for (const std::string& d : Split(f[2], ',')) shape.push_back(std::stoll(d));
  }
  EXPECT_EQ(a.shape, shape);
  const std::string bytes = HexDecode(f[3]);
  ASSERT_EQ(a.bytes.size(), bytes.size());
  EXPECT_EQ(0, std::memcmp(a.bytes.data(), bytes.data(), bytes.size()));

  const std::vector<std::string> vals =
      f[4].empty() ? std::vector<std::string>() : Split(f[4], ' ');
  ASSERT_EQ(static_cast<int64_t>(vals.size()), a.size());
  if (a.dtype == DType::kUnicode || a.dtype == DType::kBytes) {
    for (size_t i = 0; i < vals.size(); ++i) {
      EXPECT_EQ(a.StringAt(static_cast<int64_t>(i)), vals[i] == "-" ? "" : HexDecode(vals[i]));
    }
    if (a.size() == 1) {
      EXPECT_EQ(a.ScalarString(), HexDecode(vals[0]));
    }
  } else if (a.dtype == DType::kFloat16 || a.dtype == DType::kFloat32 ||
             a.dtype == DType::kFloat64) {
    const std::vector<double> d = a.ToDoubles();
    for (size_t i = 0; i < vals.size(); ++i) {
      const double expected = std::strtod(vals[i].c_str(), nullptr);
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(d[i])) << i;
      } else {
        EXPECT_EQ(d[i], expected) << i << " " << vals[i];
        EXPECT_EQ(std::signbit(d[i]), std::signbit(expected)) << i;
      }
    }
  } else {
    const std::vector<int64_t> n = a.ToInt64s();
    const std::vector<double> d = a.ToDoubles();
    for (size_t i = 0; i < vals.size(); ++i) {
      EXPECT_EQ(n[i], std::stoll(vals[i])) << i;
      EXPECT_EQ(d[i], static_cast<double>(std::stoll(vals[i]))) << i;
    }
  }
}

std::vector<std::string> ReadManifest(const std::filesystem::path& file) {
  std::vector<std::string> lines;
  for (const std::string& l : Split(ReadTextFile(file), '\n')) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

TEST(NpyTest, ReadsEveryDtypeAndVersionWrittenByNumpy) {
  ScratchDir dir("npy-read");
  const std::string script = std::string(kDescribe) + R"PY(
import sys, os
out = sys.argv[1]
rng = np.random.default_rng(20240601)
arrays = {
    'f4_2d': rng.standard_normal((3, 4)).astype('<f4'),
    'f8_3d': rng.standard_normal((2, 3, 5)),
    'i4_1d': rng.integers(-2**31, 2**31 - 1, size=7, dtype=np.int32),
    'i8_2d': rng.integers(-2**62, 2**62, size=(2, 2), dtype=np.int64),
    'u1_2d': rng.integers(0, 256, size=(4, 3), dtype=np.uint8),
    'b1_1d': rng.integers(0, 2, size=6).astype(bool),
    'u9_0d': np.array('smplx2020'),
    'i4_0d': np.array(30, dtype=np.int32),
    'f8_0d': np.array(-0.1),
    'b1_0d': np.array(True),
    'f8_empty': np.zeros((0,)),
    'f4_empty2d': np.zeros((0, 3), np.float32),
    'u_1d': np.array(['a', 'h\u00e9llo', '\u65e5\u672c', '\U0001F600x', '']),
    'u_2d': np.array([['neutral', 'male'], ['female', '']]),
    'f4_special': np.array([np.inf, -np.inf, -0.0, 1e-45, 3.4e38, np.nan], np.float32),
    'f8_special': np.array([np.nan, -0.0, 5e-324, 1.7976931348623157e308]),
    'i1_1d': np.array([-128, -1, 0, 127], np.int8),
    'i2_2d': np.array([[-32768, 1], [2, 32767]], np.int16),
    'u2_1d': np.array([0, 65535, 7], np.uint16),
    'u4_2d': np.array([[0, 4294967295], [1, 2]], np.uint32),
    'u8_1d': np.array([0, 2**63 - 1], np.uint64),
}
with open(os.path.join(out, 'manifest.tsv'), 'w') as m:
    for name, a in arrays.items():
        for ver in [(1, 0), (2, 0), (3, 0)]:
            fname = '%s_v%d.npy' % (name, ver[0])
            with open(os.path.join(out, fname), 'wb') as f:
                np.lib.format.write_array(f, a, version=ver)
            m.write(describe(fname, a) + '\n')
)PY";
  auto r = RunPython(script, dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = ReadManifest(dir / "manifest.tsv");
  ASSERT_EQ(lines.size(), 21u * 3u);
  for (const std::string& line : lines) {
    const std::string file = Split(line, '\t')[0];
    const NpyArray a = ReadNpyFile((dir / file).string());
    ExpectMatchesManifest(a, line);
    // What numpy wrote as version 1.0, we write back byte for byte.
    if (file.find("_v1.npy") != std::string::npos) {
      EXPECT_TRUE(SerializeNpy(a) == ReadTextFile(dir / file)) << file;
    }
  }
  // The BEAT2 scalars as a caller uses them.
  EXPECT_EQ(ReadNpyFile((dir / "u9_0d_v1.npy").string()).ScalarString("model"), "smplx2020");
  EXPECT_EQ(ReadNpyFile((dir / "u9_0d_v3.npy").string()).unicode_chars, 9);
  EXPECT_EQ(ReadNpyFile((dir / "i4_0d_v2.npy").string()).ScalarInt64("rate"), 30);
  EXPECT_EQ(ReadNpyFile((dir / "i4_0d_v1.npy").string()).ScalarDouble("rate"), 30.0);
  EXPECT_EQ(ReadNpyFile((dir / "i4_0d_v1.npy").string()).ndim(), 0);
}

// Headers numpy did not write itself but accepts (its reader is ast.literal_eval): other key
// orders, double quotes, odd whitespace, no trailing comma, Python 2 'L' ints, '<u1'. numpy
// must load each file, and so must we, with the same values.
TEST(NpyTest, ParsesHeaderVariantsNumpyAccepts) {
  ScratchDir dir("npy-variants");
  const std::string script = std::string(kDescribe) + R"PY(
import sys, os, struct
out = sys.argv[1]
a = (np.arange(6, dtype='<i8').reshape(2, 3) * 7 - 11)
u = np.arange(6, dtype=np.uint8).reshape(2, 3) * 40
headers = {
    'reordered': ("{'shape': (2, 3), 'fortran_order': False, 'descr': '<i8'}", a, (1, 0)),
    'dquotes': ('{"descr":"<i8","fortran_order":False,"shape":(2,3)}', a, (1, 0)),
    'spaces': ("{ 'descr' : '<i8' ,\n 'fortran_order' : False ,\t'shape' : ( 2 , 3 , ) , }   \n",
               a, (1, 0)),
    'py2long': ("{'descr': '<i8', 'fortran_order': False, 'shape': (2L, 3L), }\n", a, (1, 0)),
    'lt_u1': ("{'descr': '<u1', 'fortran_order': False, 'shape': (2, 3), }\n", u, (1, 0)),
    'v2': ("{'fortran_order': False, 'shape': (2, 3), 'descr': '<i8', }", a, (2, 0)),
    'v3': ("{'descr': '<i8', 'fortran_order': False, 'shape': (2, 3)}", a, (3, 0)),
}
with open(os.path.join(out, 'manifest.tsv'), 'w') as m:
    for name, (h, arr, ver) in headers.items():
        hb = h.encode('utf-8' if ver == (3, 0) else 'latin1')
        fmt = '<H' if ver == (1, 0) else '<I'
        raw = b'\x93NUMPY' + bytes(ver) + struct.pack(fmt, len(hb)) + hb + arr.tobytes()
        fname = name + '.npy'
        with open(os.path.join(out, fname), 'wb') as f:
            f.write(raw)
        back = np.load(os.path.join(out, fname))
        assert back.shape == arr.shape and (back == arr).all(), name
        m.write(describe(fname, back) + '\n')
)PY";
  auto r = RunPython(script, dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = ReadManifest(dir / "manifest.tsv");
  ASSERT_EQ(lines.size(), 7u);
  for (const std::string& line : lines) {
    const std::string file = Split(line, '\t')[0];
    ExpectMatchesManifest(ReadNpyFile((dir / file).string()), line);
  }
}

// Values both sides compute identically in IEEE double: i * 0.37 - 5.
std::vector<double> Ramp(int64_t n) {
  std::vector<double> v(n);
  for (int64_t i = 0; i < n; ++i) v[i] = static_cast<double>(i) * 0.37 - 5.0;
  return v;
}

TEST(NpyTest, SerializeIsByteIdenticalToNpSave) {
  ScratchDir dir("npy-save");
  const std::string script = R"PY(
import sys, os
import numpy as np
out = sys.argv[1]
def ramp(n): return np.arange(n, dtype=np.float64) * 0.37 - 5.0
arrays = {
    'f4_3x4': ramp(12).astype(np.float32).reshape(3, 4),
    'f8_5': ramp(5),
    'f8_0d': np.array(2.5),
    'i4_0d': np.array(30, np.int32),
    'i8_2x3x4': np.arange(24, dtype=np.int64).reshape(2, 3, 4) * 1000003 - 7,
    'u1_empty': np.zeros(0, np.uint8),
    'u1_100000': (np.arange(100000) % 251).astype(np.uint8),
    'b1_3x2': (np.arange(6) % 3 == 0).reshape(3, 2),
    'u9_0d': np.array('smplx2020'),
    'u_2': np.array(['neutral', '\u00df\u65e5']),
    'f8_0x5': np.zeros((0, 5)),
    'f8_5x0': np.zeros((5, 0)),
    'f8_wide_first_dim': np.zeros((12345678901, 0)),
    'f8_32d': np.full((1,) * 32, 1.5),
}
for k in range(13):
    arrays['f8_ndim%d' % k] = ramp(k + 1).reshape((k + 1,) + (1,) * k)
# Empty arrays of many shapes: their header lengths cover every residue mod 64, including the
# two edge cases where numpy pads with 1 and with a full 64 bytes; a wide shape[0] exercises
# the growth spaces.
for j in range(12):
    for m in range(31):
        arrays['empty_a_%d_%d' % (j, m)] = np.zeros((0, 10**j) + (1,) * m, np.float32)
    for k in range(3):
        arrays['empty_b_%d_%d' % (j, k)] = np.zeros((10**j,) + (0,) * (k + 1), np.float32)
for name, a in arrays.items():
    np.save(os.path.join(out, name + '.npy'), a)
)PY";
  auto r = RunPython(script, dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::vector<float> f4;
  for (double v : Ramp(12)) f4.push_back(static_cast<float>(v));
  std::vector<int64_t> i8(24);
  for (int64_t i = 0; i < 24; ++i) i8[i] = i * 1000003 - 7;
  std::vector<uint8_t> u1(100000);
  for (int i = 0; i < 100000; ++i) u1[i] = static_cast<uint8_t>(i % 251);
  std::vector<bool> b1(6);
  for (int i = 0; i < 6; ++i) b1[i] = i % 3 == 0;

  std::vector<std::pair<std::string, NpyArray>> ours = {
      {"f4_3x4", NpyArray::FromFloats({3, 4}, f4)},
      {"f8_5", NpyArray::FromDoubles({5}, Ramp(5))},
      {"f8_0d", NpyArray::ScalarFloat64(2.5)},
      {"i4_0d", NpyArray::ScalarInt32(30)},
      {"i8_2x3x4", NpyArray::FromInt64s({2, 3, 4}, i8)},
      {"u1_empty", NpyArray::FromUInt8s({0}, {})},
      {"u1_100000", NpyArray::FromUInt8s({100000}, u1)},
      {"b1_3x2", NpyArray::FromBools({3, 2}, b1)},
      {"u9_0d", NpyArray::FromString("smplx2020")},
      {"u_2", NpyArray::FromStrings({2}, {"neutral", "\xc3\x9f\xe6\x97\xa5"})},
      {"f8_0x5", NpyArray::FromDoubles({0, 5}, {})},
      {"f8_5x0", NpyArray::FromDoubles({5, 0}, {})},
      {"f8_wide_first_dim", NpyArray::FromDoubles({12345678901, 0}, {})},
      {"f8_32d", NpyArray::FromDoubles(std::vector<int64_t>(32, 1), {1.5})},
  };
  for (int k = 0; k < 13; ++k) {
    std::vector<int64_t> shape(k + 1, 1);
    shape[0] = k + 1;
    ours.push_back({"f8_ndim" + std::to_string(k), NpyArray::FromDoubles(shape, Ramp(k + 1))});
  }
  int64_t p = 1;
  for (int j = 0; j < 12; ++j, p *= 10) {
    for (int m = 0; m < 31; ++m) {
      std::vector<int64_t> shape(m + 2, 1);
      shape[0] = 0;
      shape[1] = p;
      ours.push_back({"empty_a_" + std::to_string(j) + "_" + std::to_string(m),
                      NpyArray::FromFloats(shape, {})});
    }
    for (int k = 0; k < 3; ++k) {
      std::vector<int64_t> shape(k + 2, 0);
      shape[0] = p;
      ours.push_back({"empty_b_" + std::to_string(j) + "_" + std::to_string(k),
                      NpyArray::FromFloats(shape, {})});
    }
  }
  std::set<size_t> pads;  // bytes of padding numpy chose, to show the edge cases were covered
  for (const auto& [name, array] : ours) {
    SCOPED_TRACE(name);
    const std::string expected = ReadTextFile(dir / (name + ".npy"));
    const std::string got = SerializeNpy(array);
    EXPECT_EQ(got.size(), expected.size());
    EXPECT_TRUE(got == expected) << "ours:  " << got.substr(0, 200)
                                 << "\nnumpy: " << expected.substr(0, 200);
    // The data starts on numpy's 64-byte boundary.
    EXPECT_EQ((got.size() - array.bytes.size()) % 64, 0u);
    const std::string header = expected.substr(0, expected.size() - array.bytes.size());
    // After '}': numpy's growth spaces (21 - digits of shape[0]), the padding, then '\n'.
    const size_t growth = array.shape.empty() ? 0 : 21 - std::to_string(array.shape[0]).size();
    pads.insert(header.size() - 2 - header.find_last_not_of(" \n") - growth);
  }
  EXPECT_TRUE(pads.count(1) && pads.count(64)) << "no shape hit a 64-byte edge";
}

TEST(NpyTest, WriteNpyFileIsLoadedByNumpyAndLeavesNoTemporaries) {
  ScratchDir dir("npy-write");
  const std::string path = (dir / "poses.npy").string();
  const std::vector<double> ramp = Ramp(1000);
  std::vector<float> values(6 * 165);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(ramp[i % 1000]);
  WriteNpyFile(path, NpyArray::FromFloats({6, 165}, values));
  WriteNpyFile(path, NpyArray::FromFloats({6, 165}, values));  // overwrite in place
  auto r = RunPython(R"PY(
import sys, numpy as np
a = np.load(sys.argv[1])
ramp = np.arange(1000, dtype=np.float64) * 0.37 - 5.0
exp = ramp[np.arange(6 * 165) % 1000].astype(np.float32).reshape(6, 165)
assert a.dtype == np.float32 and a.shape == (6, 165), (a.dtype, a.shape)
assert (a == exp).all()
print('ok')
)PY",
                     path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok"));
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "poses.npy");
  }
  EXPECT_EQ(entries, 1);
  const NpyArray back = ReadNpyFile(path);
  EXPECT_EQ(back.ToFloats(), values);
}

// The layouts numpy writes that BEAT2 and AMASS exports use besides plain little-endian C
// order: Fortran order (any rank), big-endian, float16, byte strings, bool. numpy describes
// each array as the C-order little-endian array it *means* (np.ascontiguousarray + '<'), which
// is what we must hold after reading.
TEST(NpyTest, ReadsFortranOrderBigEndianHalfAndBytesAsNumpyMeansThem) {
  ScratchDir dir("npy-quirks");
  auto r = RunPython(R"PY(
import sys, os
import numpy as np
out = sys.argv[1]
rng = np.random.default_rng(11)
def canonical(a):
    dt = a.dtype.newbyteorder('<') if a.dtype.byteorder == '>' else a.dtype
    return a.astype(dt, order='C')
def describe(fname, a):
    c = canonical(a)
    if c.dtype.kind == 'f':
        vals = [float(x).hex() for x in c.ravel()]
    elif c.dtype.kind in 'iub':
        vals = [str(int(x)) for x in c.ravel()]
    elif c.dtype.kind == 'S':
        vals = [x.hex() or '-' for x in c.ravel()]
    else:
        vals = [str(x).encode('utf-8').hex() or '-' for x in c.ravel()]
    return '\t'.join([fname, c.dtype.str, ','.join(str(d) for d in c.shape),
                      c.tobytes().hex(), ' '.join(vals)])
arrays = {
    'fortran_f8_2d': np.asfortranarray(rng.standard_normal((3, 4))),
    'fortran_f4_3d': np.asfortranarray(rng.standard_normal((2, 3, 4)).astype('<f4')),
    'fortran_i4_4d': np.asfortranarray(np.arange(2 * 3 * 1 * 5, dtype='<i4').reshape(2, 3, 1, 5)),
    'fortran_expressions': np.asfortranarray(rng.standard_normal((7, 100)).astype('<f4')),
    'big_f8': rng.standard_normal((2, 3)).astype('>f8'),
    'big_f4': np.arange(5, dtype='>f4') * 0.5,
    'big_i4': np.array([-2**31, -1, 7, 2**31 - 1], '>i4'),
    'big_i8': np.array([[-2**62, 3]], '>i8'),
    'big_u2': np.array([0, 1, 65535], '>u2'),
    'big_f2': np.array([1.5, -2.0, 65504.0], '>f2'),
    'big_u': np.array(['male', 'f\u00e9male'], '>U7'),
    'big_fortran_f8': np.asfortranarray(rng.standard_normal((4, 3)).astype('>f8')),
    'f2': np.array([0.0, -0.0, 1.0, 0.333251953125, 65504.0, 6.0e-8, 6.1035e-05, -np.inf, np.inf,
                    np.nan, 2.0**-24, 2.0**-14 - 2.0**-24], np.float16),
    'f2_2d': rng.standard_normal((3, 2)).astype(np.float16),
    'bytes_0d': np.array(b'female'),
    'bytes_1d': np.array([b'male', b'', b'neutral']),
    'bytes_nul': np.array([b'a\x00b']),
    'bool_2d': np.asfortranarray(rng.integers(0, 2, (3, 2)).astype(bool)),
    'rate_f8': np.array(120.0000458),
    'rate_i8': np.array(30),
}
with open(os.path.join(out, 'manifest.tsv'), 'w') as m:
    for name, a in arrays.items():
        np.save(os.path.join(out, name + '.npy'), a)
        m.write(describe(name + '.npy', a) + '\n')
)PY",
                     dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = ReadManifest(dir / "manifest.tsv");
  ASSERT_EQ(lines.size(), 20u);
  for (const std::string& line : lines) {
    const std::string file = Split(line, '\t')[0];
    const NpyArray a = ReadNpyFile((dir / file).string());
    ExpectMatchesManifest(a, line);
  }
  // Written back, what we read is plain C-order little-endian: numpy's own bytes for the
  // arrays it wrote that way.
  for (const char* file : {"f2.npy", "f2_2d.npy", "bytes_0d.npy", "bytes_1d.npy"}) {
    EXPECT_TRUE(SerializeNpy(ReadNpyFile((dir / file).string())) == ReadTextFile(dir / file))
        << file;
  }
  // The scalars as a corpus reader uses them.
  const NpyArray rate = ReadNpyFile((dir / "rate_f8.npy").string());
  EXPECT_EQ(rate.ScalarDouble("rate"), 120.0000458);
  EXPECT_THAT([&] { rate.ScalarInt64("rate"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("expected integer values")));
  EXPECT_EQ(ReadNpyFile((dir / "rate_i8.npy").string()).ScalarDouble("rate"), 30.0);
  EXPECT_EQ(ReadNpyFile((dir / "bytes_0d.npy").string()).ScalarString("gender"), "female");
  EXPECT_EQ(ReadNpyFile((dir / "bytes_nul.npy").string()).StringAt(0), std::string("a\0b", 3));
  EXPECT_EQ(ReadNpyFile((dir / "big_u.npy").string()).StringAt(1), "f\xc3\xa9male");
  // The header alone says what was on disk.
  const std::string fortran = ReadTextFile(dir / "big_fortran_f8.npy");
  const NpyHeader h = ParseNpyHeader(fortran, "big_fortran_f8.npy");
  EXPECT_TRUE(h.fortran_order);
  EXPECT_TRUE(h.big_endian);
  EXPECT_EQ(h.descr, ">f8");
  EXPECT_EQ(h.data_bytes, 4u * 3u * 8u);
  EXPECT_EQ(h.data_offset + h.data_bytes, fortran.size());
}

// Files numpy writes that we must refuse, each with a message naming the file and the reason.
TEST(NpyTest, RejectsNumpyFilesWeDoNotSupport) {
  ScratchDir dir("npy-reject");
  auto r = RunPython(R"PY(
import sys, os
import numpy as np
out = sys.argv[1]
np.save(os.path.join(out, 'object.npy'), np.array([{}], dtype=object), allow_pickle=True)
np.save(os.path.join(out, 'complex.npy'), np.zeros(3, np.complex128))
np.save(os.path.join(out, 'structured.npy'), np.zeros(2, dtype=[('\u00e9t\u00e9', '<f4')]))
np.save(os.path.join(out, 'datetime.npy'), np.zeros(2, 'datetime64[s]'))
)PY",
                     dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"object.npy", "object array"},
      {"object.npy", "'|O'"},
      {"complex.npy", "unsupported dtype '<c16'"},
      {"structured.npy", "structured dtypes"},
      {"datetime.npy", "unsupported dtype '<M8[s]'"},
  };
  for (const auto& [file, reason] : cases) {
    const std::string path = (dir / file).string();
    try {
      ReadNpyFile(path);
      ADD_FAILURE() << file << " was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << file;
      EXPECT_THAT(e.what(), HasSubstr(reason)) << file;
    }
  }
  // The header of an object array parses (an archive reader decides whether it matters).
  const NpyHeader h = ParseNpyHeader(ReadTextFile(dir / "object.npy"), "object.npy");
  EXPECT_TRUE(h.pickled);
  EXPECT_EQ(h.descr, "|O");
}

std::string MakeNpy(const std::string& header, const std::string& data, int major = 1) {
  std::string out = std::string("\x93NUMPY", 6);
  out.push_back(static_cast<char>(major));
  out.push_back('\0');
  const size_t len_bytes = major == 1 ? 2 : 4;
  for (size_t i = 0; i < len_bytes; ++i)
    out.push_back(static_cast<char>((header.size() >> (8 * i)) & 0xFF));
  return out + header + data;
}

TEST(NpyTest, RejectsMalformedStreamsClearly) {
  const std::string ok_header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n";
  const std::string data(16, '\0');
  ASSERT_NO_THROW(ParseNpy(MakeNpy(ok_header, data), "good.npy"));
  const std::string good = SerializeNpy(NpyArray::FromDoubles({2, 3}, Ramp(6)));

  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "missing the \\x93NUMPY magic"},
      {"\x93NUM", "truncated"},
      {"NOTNUMPY" + data, "missing the \\x93NUMPY magic"},
      {MakeNpy(ok_header, data).replace(6, 1, "\x04"), "unsupported .npy format version 4.0"},
      {good.substr(0, 9), "truncated .npy header"},
      {good.substr(0, 60), "truncated .npy header"},
      {good.substr(0, good.size() - 3), "truncated .npy data"},
      {good + "xy", "2 unexpected trailing bytes"},
      {MakeNpy("{'descr': '<f8', 'shape': (2,), }", data), "missing key 'fortran_order'"},
      {MakeNpy("{'fortran_order': False, 'shape': (2,), }", data), "missing key 'descr'"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False}", data), "missing key 'shape'"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), 'x': 1}", data),
       "unexpected key 'x'"},
      {MakeNpy("{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2,)}", data),
       "duplicate key 'descr'"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (2)}", data), "must be a tuple"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': [2]}", data), "must be a tuple"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (-2,)}", data), "negative"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (2,)} x", data),
       "unexpected text after the header dict"},
      {MakeNpy("[1, 2]", data), "expected '{'"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': 0, 'shape': (2,)}", data),
       "'fortran_order' must be True or False"},
      {MakeNpy("{'descr': '<f8", data), "unterminated string"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (2,)", data), "expected"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,)}", data),
       "overflows"},
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 4)}", data),
       "too many elements"},
      {MakeNpy(ok_header, data).substr(0, 10) + "x", "truncated .npy header"},
      {MakeNpy("{'descr': 7, 'fortran_order': False, 'shape': (2,)}", data),
       "expected a dtype string"},
      {MakeNpy("{'descr': '|O', 'fortran_order': False, 'shape': (2,)}", data), "unpickling"},
      // Claims far beyond the bytes present are refused from the header, before any copy.
      {MakeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000,)}", data),
       "needs 8000000000000 bytes, 16 present"},
      {MakeNpy("{'descr': '<U1000', 'fortran_order': False, 'shape': (1152921504606846976,)}",
               data),
       "too many bytes"},
  };
  for (const auto& [bytes, reason] : cases) {
    try {
      ParseNpy(bytes, "bad.npy");
      ADD_FAILURE() << "accepted: " << reason;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.npy")) << reason;
      EXPECT_THAT(e.what(), HasSubstr(reason));
    }
  }
}

TEST(NpyTest, ReadNpyFileNamesAMissingFile) {
  try {
    ReadNpyFile("/nonexistent/dir/x.npy");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/x.npy"));
    EXPECT_THAT(e.what(), HasSubstr("cannot open"));
  }
}

TEST(NpyTest, TypedAccessConvertsAndChecks) {
  // float32 -> double is exact, so the oracle is the cast itself.
  const std::vector<float> f = {1.5f, -0.1f, 3.0e38f};
  const NpyArray a = NpyArray::FromFloats({3}, f);
  const std::vector<double> d = a.ToDoubles();
  for (size_t i = 0; i < f.size(); ++i) EXPECT_EQ(d[i], static_cast<double>(f[i]));
  EXPECT_EQ(a.ToFloats(), f);
  EXPECT_EQ(a.ShapeString(), "(3,)");

  EXPECT_EQ(NpyArray::FromDoubles({3}, {1.0, -2.0, 4e15}).ToInt64s(),
            (std::vector<int64_t>{1, -2, 4000000000000000}));
  EXPECT_THAT(
      [] {
        NpyArray::FromDoubles({2}, {1.0, 2.5}).ToInt64s("rate");
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("rate: expected integer values")));
  EXPECT_EQ(NpyArray::FromBools({3}, {true, false, true}).ToInt64s(),
            (std::vector<int64_t>{1, 0, 1}));
  EXPECT_EQ(NpyArray::FromInt32s({2}, {-7, 2147483647}).ToDoubles(),
            (std::vector<double>{-7.0, 2147483647.0}));
  NpyArray u8 = NpyArray::FromInt64s({2}, {5, -1});  // bit pattern of 2^64 - 1 as <u8
  u8.dtype = DType::kUInt64;
  EXPECT_EQ(u8.ToDoubles()[1], 18446744073709551615.0);
  EXPECT_THAT([&] { u8.ToInt64s("ids"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("ids: element 1 of the <u8 array")));

  const NpyArray s = NpyArray::FromString("smplx2020");
  EXPECT_EQ(s.descr(), "<U9");
  EXPECT_EQ(s.ndim(), 0);
  EXPECT_EQ(s.ScalarString(), "smplx2020");
  EXPECT_EQ(NpyArray::FromString("").descr(), "<U1");  // as np.array('')
  EXPECT_EQ(NpyArray::FromString("ab", 7).descr(), "<U7");
  EXPECT_EQ(NpyArray::FromString("ab", 7).ScalarString(), "ab");
  EXPECT_THAT([&] { s.ToDoubles("model"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("model: expected a numeric array")));
  EXPECT_THAT([&] { a.ScalarDouble("poses"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("poses: expected a single value")));
  EXPECT_THAT([&] { a.StringAt(0, "poses"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("poses: expected a string array")));
  EXPECT_THAT(
      [] {
        NpyArray::FromDoubles({2, 3}, {1.0});
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("needs 6 values, got 1")));
  EXPECT_THAT([] { NpyArray::FromString("abc", 2); },
              ::testing::ThrowsMessage<Error>(HasSubstr("more than the width 2")));
  EXPECT_THAT([] { NpyArray::FromString("\xff"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("invalid UTF-8")));
  EXPECT_THAT([] { NpyArray::FromDoubles({-1}, {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("negative dimension")));
  NpyArray inconsistent = NpyArray::FromDoubles({2}, {1.0, 2.0});
  inconsistent.bytes.pop_back();
  EXPECT_THAT([&] { SerializeNpy(inconsistent); },
              ::testing::ThrowsMessage<Error>(HasSubstr("expected 16")));
}

}  // namespace
}  // namespace ikeer::io
