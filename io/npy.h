// NumPy `.npy` arrays in memory: parsing and serialising the format exactly as numpy writes it.
//
// Read: format versions 1.0, 2.0 and 3.0; dtypes f2 f4 f8, i1 i2 i4 i8, u1 u2 u4 u8, b1, `U<n>`
// (UTF-32 fixed-width strings, e.g. BEAT2's 0-d `model` = '<U9') and `S<n>` (byte strings,
// e.g. AMASS's `gender` = b'female' as '|S6'), in either byte order; any shape including 0-d
// and empty; C or Fortran order. What is read is always held as a little-endian, C-order array
// (big-endian data is byte-swapped, Fortran-order data transposed), so callers never see the
// difference. Rejected with an Error that names the source and the problem: pickled object
// arrays (`|O` — never unpickled), complex and structured dtypes, truncated data, trailing
// bytes after the data, malformed headers, shapes whose size overflows.
//
// `ParseNpyHeader` reads the header alone (no payload needed), so an archive reader can check
// a member's dtype and shape, and its claimed size against the bytes really there, before it
// allocates anything; an object member's header parses fine (`pickled`), only its decoding is
// refused.
//
// `NpyArray` owns its bytes; typed access converts element-wise (e.g. `<f4` or `<f2` poses to
// double) so callers need not care which float width a corpus used.
//
//   const NpyArray& poses = npz.Get("poses");        // (T, 165) <f4
//   std::vector<double> q = poses.ToDoubles("poses");  // row-major, T * 165 values
//   std::string model = npz.Get("model").ScalarString("model");
//
//   std::string bytes = SerializeNpy(NpyArray::FromFloats({3, 4}, values));  // == np.save
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"

namespace ikeer::io {

// The BEAT2 dtypes first; the other integer widths (e.g. SMPL-X model files' uint32 faces)
// are read and written too.
enum class DType {
  kFloat32,
  kFloat64,
  kInt32,
  kInt64,
  kUInt8,
  kBool,
  kUnicode,
  kInt8,
  kInt16,
  kUInt16,
  kUInt32,
  kUInt64,
  kFloat16,  // IEEE binary16, converted exactly to float/double on access
  kBytes,    // `|S<n>`: n bytes per element, trailing NULs stripped on access
};

// The numpy descr string of a dtype (always the little-endian spelling): "<f4", "<f8", "<i4",
// "<i8", "|u1", "|b1", "<U<n>", "|i1", "<i2", "<u2", "<u4", "<u8", "<f2", "|S<n>".
std::string DTypeDescr(DType dtype, int unicode_chars = 0);

struct NpyArray {
  DType dtype = DType::kFloat64;
  std::vector<int64_t> shape;  // empty = 0-d scalar
  int unicode_chars = 0;       // the n of <Un> (characters) or |Sn (bytes) for string dtypes
  std::vector<uint8_t> bytes;  // raw little-endian element data, C order

  int64_t size() const;  // number of elements (1 for 0-d)
  int ndim() const { return static_cast<int>(shape.size()); }
  size_t item_size() const;
  std::string descr() const { return DTypeDescr(dtype, unicode_chars); }
  // "(T, 165)" / "()" / "(5,)", as numpy prints shapes (for error messages).
  std::string ShapeString() const;

  // Element-wise conversion of a numeric array (bool and uint8 count as numeric; throws Error
  // for strings, naming `what`). ToInt64s also accepts float arrays whose values are all
  // integral (some corpora store frame rates as float64), and throws on any fraction or on
  // a uint64 value past int64's range.
  std::vector<double> ToDoubles(std::string_view what = "array") const;
  std::vector<float> ToFloats(std::string_view what = "array") const;
  std::vector<int64_t> ToInt64s(std::string_view what = "array") const;
  // The i-th element of a string array, trailing NULs stripped (as numpy does): kUnicode is
  // UTF-32 decoded to UTF-8, kBytes returned as its bytes.
  std::string StringAt(int64_t i, std::string_view what = "array") const;
  // For 0-d (or single-element) arrays; throw Error naming `what` otherwise.
  double ScalarDouble(std::string_view what = "array") const;
  int64_t ScalarInt64(std::string_view what = "array") const;
  std::string ScalarString(std::string_view what = "array") const;

  // Builders (shape given explicitly; data size must match the product of the shape, else
  // Error).
  static NpyArray FromFloats(std::vector<int64_t> shape, const std::vector<float>& values);
  static NpyArray FromDoubles(std::vector<int64_t> shape, const std::vector<double>& values);
  static NpyArray FromInt32s(std::vector<int64_t> shape, const std::vector<int32_t>& values);
  static NpyArray FromInt64s(std::vector<int64_t> shape, const std::vector<int64_t>& values);
  static NpyArray FromUInt8s(std::vector<int64_t> shape, const std::vector<uint8_t>& values);
  static NpyArray FromBools(std::vector<int64_t> shape, const std::vector<bool>& values);
  // A `<U<n>` array of UTF-8 strings, n = max(1, longest in code points) like np.array(...)
  // unless `chars` is given (then every string must fit in it).
  static NpyArray FromStrings(std::vector<int64_t> shape, const std::vector<std::string>& utf8,
                              int chars = 0);
  // A 0-d `<U<n>` string array (np.array('smplx2020') is '<U9'). Named apart from the
  // `ScalarString()` getter: with one name, `a.ScalarString("model")` would be ambiguous.
  static NpyArray FromString(const std::string& utf8, int chars = 0);
  static NpyArray ScalarInt32(int32_t value);
  static NpyArray ScalarFloat64(double value);
};

// What a .npy header says, before any payload is read.
struct NpyHeader {
  std::string descr;              // as written, e.g. ">f8", "|O", "|S6"
  bool pickled = false;           // object dtype: the payload is a pickle and is never decoded
  DType dtype = DType::kFloat64;  // the dtype it reads as (meaningless when pickled)
  int width = 0;                  // the n of U<n> / S<n>
  bool big_endian = false;        // stored big-endian (byte-swapped on read)
  bool fortran_order = false;     // stored column-major (transposed on read)
  std::vector<int64_t> shape;
  size_t data_offset = 0;   // bytes before the payload (magic, version, length, header)
  uint64_t data_bytes = 0;  // payload size the header implies (0 when pickled)

  int64_t size() const;  // number of elements (1 for 0-d)
  int ndim() const { return static_cast<int>(shape.size()); }
  std::string ShapeString() const;
};

// The total header size (data_offset) from the first 10 (version 1.0) or 12 (2.0, 3.0) bytes
// of a .npy stream; Error for a bad magic, version or an implausible (> 1 MiB) header length.
size_t NpyHeaderSize(std::string_view first_bytes, const std::string& source);
// Parses the header at the start of `data` (which needs to hold at least NpyHeaderSize bytes;
// the payload may be absent). Error for malformed headers, unsupported dtypes and shapes whose
// element or byte count overflows; an object dtype is not an error here (see `pickled`).
NpyHeader ParseNpyHeader(std::string_view data, const std::string& source);

// Parses a complete .npy byte stream. `source` names it in error messages
// (e.g. "2_scott_0_1_1.npz:poses.npy").
NpyArray ParseNpy(std::string_view data, const std::string& source);
// The same, reusing `data`'s buffer for the array's bytes (no second copy of the payload).
NpyArray ParseNpy(std::vector<uint8_t>&& data, const std::string& source);

// Serialises byte-identically to numpy 1.24's `np.save`: version 1.0 unless the header needs
// 2.0; keys sorted; 21 spare spaces minus the digits of shape[0] for in-place growth; padded
// with spaces and a final '\n' so the data starts on a 64-byte boundary.
std::string SerializeNpy(const NpyArray& array);

// File convenience wrappers (errors name the path). Writing is atomic (see WriteFileAtomically).
NpyArray ReadNpyFile(const std::string& path);
void WriteNpyFile(const std::string& path, const NpyArray& array);

}  // namespace ikeer::io
