// NumPy `.npy` arrays in memory: parsing and serialising the format exactly as numpy writes it.
//
// Supported: format versions 1.0, 2.0 and 3.0; little-endian dtypes `<f4 <f8 <i4 <i8 <u1 |b1`
// and `<U<n>` (UTF-32LE fixed-width strings, e.g. BEAT2's 0-d `model` = '<U9'); any shape
// including 0-d; C order. Rejected with an Error that names the source and the problem:
// pickled object arrays (`|O` — never unpickled), Fortran order, big-endian or other dtypes,
// truncated data, malformed headers.
//
// `NpyArray` owns its bytes; typed access converts element-wise (e.g. `<f4` poses to double)
// so callers need not care which float width a corpus used.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::io {

enum class DType { kFloat32, kFloat64, kInt32, kInt64, kUInt8, kBool, kUnicode };

// The numpy descr string of a dtype: "<f4", "<f8", "<i4", "<i8", "|u1", "|b1", "<U<n>".
std::string DTypeDescr(DType dtype, int unicode_chars = 0);

struct NpyArray {
  DType dtype = DType::kFloat64;
  std::vector<int64_t> shape;  // empty = 0-d scalar
  int unicode_chars = 0;       // characters per element for kUnicode (the n of <Un>)
  std::vector<uint8_t> bytes;  // raw little-endian element data, C order

  int64_t size() const;  // number of elements (1 for 0-d)
  int ndim() const { return static_cast<int>(shape.size()); }
  size_t item_size() const;

  // Element-wise conversion of a numeric array (throws Error for strings, naming `what`).
  std::vector<double> ToDoubles(std::string_view what = "array") const;
  std::vector<float> ToFloats(std::string_view what = "array") const;
  std::vector<int64_t> ToInt64s(std::string_view what = "array") const;
  // The i-th element of a kUnicode array, UTF-32 decoded to UTF-8, trailing NULs stripped.
  std::string StringAt(int64_t i, std::string_view what = "array") const;
  // For 0-d (or single-element) arrays.
  double ScalarDouble(std::string_view what = "array") const;
  std::string ScalarString(std::string_view what = "array") const;

  // Builders (shape given explicitly; data size must match the product of the shape).
  static NpyArray FromFloats(std::vector<int64_t> shape, const std::vector<float>& values);
  static NpyArray FromDoubles(std::vector<int64_t> shape, const std::vector<double>& values);
  static NpyArray FromInt32s(std::vector<int64_t> shape, const std::vector<int32_t>& values);
  static NpyArray FromInt64s(std::vector<int64_t> shape, const std::vector<int64_t>& values);
  static NpyArray FromUInt8s(std::vector<int64_t> shape, const std::vector<uint8_t>& values);
  static NpyArray FromBools(std::vector<int64_t> shape, const std::vector<bool>& values);
  // A 0-d `<U<n>` string array, n = max(1, number of code points) unless `chars` is given.
  static NpyArray ScalarString(const std::string& utf8, int chars = 0);
  static NpyArray ScalarInt32(int32_t value);
};

// Parses a complete .npy byte stream. `source` names it in error messages
// (e.g. "2_scott_0_1_1.npz:poses.npy").
NpyArray ParseNpy(std::string_view data, const std::string& source);

// Serialises as numpy would (version 1.0 unless the header needs 2.0; header padded so the
// data starts on a 64-byte boundary; `'fortran_order': False`).
std::string SerializeNpy(const NpyArray& array);

// File convenience wrappers (errors name the path).
NpyArray ReadNpyFile(const std::string& path);
void WriteNpyFile(const std::string& path, const NpyArray& array);

}  // namespace ikeer::io
