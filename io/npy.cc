// The .npy format, reader and writer (~880 lines; one concept): the header parser, the dtype
// conversions and the serialiser share the dtype tables and the error wording.
#include "io/npy.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "io/error.h"

// Element bytes are copied straight between the file and native integers/floats.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "ikeer's .npy I/O assumes little-endian");

namespace ikeer::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;
constexpr size_t kArrayAlign = 64;           // numpy's ARRAY_ALIGN
constexpr size_t kGrowthAxisMaxDigits = 21;  // numpy's GROWTH_AXIS_MAX_DIGITS (1.24)
// numpy refuses headers over 10000 characters unless told otherwise; we allow more (the
// length is checked against the data anyway) but not absurd amounts.
constexpr uint64_t kMaxHeaderLen = 1 << 20;

std::string Quote(std::string_view s, size_t max_len = 160) {
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < max_len; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > max_len) out += "...";
  return out + "'";
}

std::string ShapeToString(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// Product of the dimensions; Error for negative dimensions or an element count past int64.
int64_t ElementCount(const std::vector<int64_t>& shape, const std::string& what) {
  int64_t n = 1;
  for (int64_t d : shape) {
    // Messages are built only on failure: size() sits on callers' loop bounds.
    if (d < 0) throw Error(what + ": negative dimension in shape " + ShapeToString(shape));
    if (d != 0 && n > std::numeric_limits<int64_t>::max() / d) {
      throw Error(what + ": shape " + ShapeToString(shape) + " has too many elements");
    }
    n *= d;
  }
  return n;
}

size_t ItemSize(DType dtype, int unicode_chars) {
  switch (dtype) {
    case DType::kFloat32:
    case DType::kInt32:
    case DType::kUInt32:
      return 4;
    case DType::kFloat64:
    case DType::kInt64:
    case DType::kUInt64:
      return 8;
    case DType::kInt16:
    case DType::kUInt16:
    case DType::kFloat16:
      return 2;
    case DType::kUInt8:
    case DType::kInt8:
    case DType::kBool:
      return 1;
    case DType::kUnicode:
      return 4 * static_cast<size_t>(unicode_chars);
    case DType::kBytes:
      return static_cast<size_t>(unicode_chars);
  }
  return 0;
}

// IEEE 754 binary16 -> float (exact: every half is a float). Bits: sign 1, exponent 5 (bias
// 15), mantissa 10.
float HalfToFloat(uint16_t h) {
  const bool negative = (h & 0x8000) != 0;
  const int exponent = (h >> 10) & 0x1F;
  const int mantissa = h & 0x3FF;
  float v;
  if (exponent == 0) {
    v = std::ldexp(static_cast<float>(mantissa), -24);  // zero or subnormal
  } else if (exponent == 31) {
    v = mantissa == 0 ? std::numeric_limits<float>::infinity()
                      : std::numeric_limits<float>::quiet_NaN();
  } else {
    v = std::ldexp(static_cast<float>(mantissa + 1024), exponent - 25);
  }
  return negative ? -v : v;
}

// ---- UTF-8 <-> code points (numpy's `<U` is UTF-32LE, one uint32 per code point). ----

bool ValidCodePoint(uint32_t c) { return c <= 0x10FFFF && !(c >= 0xD800 && c <= 0xDFFF); }

void AppendUtf8(uint32_t c, std::string* out) {
  if (c < 0x80) {
    out->push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (c >> 6)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (c >> 12)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (c >> 18)));
    out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
}

std::vector<uint32_t> DecodeUtf8(const std::string& s, const std::string& what) {
  std::vector<uint32_t> out;
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char b0 = static_cast<unsigned char>(s[i]);
    int len = 0;
    uint32_t c = 0;
    if (b0 < 0x80) {
      len = 1;
      c = b0;
    } else if ((b0 & 0xE0) == 0xC0) {
      len = 2;
      c = b0 & 0x1F;
    } else if ((b0 & 0xF0) == 0xE0) {
      len = 3;
      c = b0 & 0x0F;
    } else if ((b0 & 0xF8) == 0xF0) {
      len = 4;
      c = b0 & 0x07;
    } else {
      throw Error(what + ": invalid UTF-8 in string " + Quote(s));
    }
    Check(i + len <= s.size(), what + ": truncated UTF-8 sequence in string " + Quote(s));
    for (int k = 1; k < len; ++k) {
      const unsigned char b = static_cast<unsigned char>(s[i + k]);
      Check((b & 0xC0) == 0x80, what + ": invalid UTF-8 in string " + Quote(s));
      c = (c << 6) | (b & 0x3F);
    }
    static constexpr uint32_t kMinForLen[] = {0, 0, 0x80, 0x800, 0x10000};
    Check(c >= kMinForLen[len] && ValidCodePoint(c),
          what + ": invalid UTF-8 in string " + Quote(s));
    out.push_back(c);
    i += len;
  }
  return out;
}

// ---- The header: a Python dict literal such as
//   {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
// Parsed with a tiny recursive-descent reader that accepts exactly the literals numpy (and
// Python 2 era writers, which appended 'L' to ints) produce, in any key order.

struct Descr {
  DType dtype = DType::kFloat64;
  int width = 0;            // <U n / |S n
  bool pickled = false;     // object dtype
  bool big_endian = false;  // stored big-endian (swapped on read)
  std::string text;         // as written
};

// One descr string: byte order ('<' little, '>' big, '|' not applicable, '=' native, i.e.
// little here), kind and size. Object dtypes are reported (pickled = true), not refused here:
// whether that matters depends on whether anyone reads the member.
Descr ParseDescr(const std::string& d, const std::string& source) {
  static const char kSupported[] =
      " (supported: f2 f4 f8, i1 i2 i4 i8, u1 u2 u4 u8, b1, U<n>, S<n>, either byte order)";
  Descr out;
  out.text = d;
  Check(!d.empty(), source + ": empty dtype descr in .npy header");
  if (d == "|O" || d == "O" || d == "<O" || d == ">O" || d == "=O") {
    out.pickled = true;
    return out;
  }
  const char order = d[0];
  std::string body = d;
  if (order == '<' || order == '>' || order == '|' || order == '=') body = d.substr(1);
  out.big_endian = order == '>';
  static const std::pair<const char*, DType> kFixed[] = {
      {"f2", DType::kFloat16}, {"f4", DType::kFloat32}, {"f8", DType::kFloat64},
      {"i1", DType::kInt8},    {"i2", DType::kInt16},   {"i4", DType::kInt32},
      {"i8", DType::kInt64},   {"u1", DType::kUInt8},   {"u2", DType::kUInt16},
      {"u4", DType::kUInt32},  {"u8", DType::kUInt64},  {"b1", DType::kBool},
  };
  for (const auto& [name, dtype] : kFixed) {
    if (body == name) {
      out.dtype = dtype;
      return out;
    }
  }
  if (body.size() >= 2 && (body[0] == 'U' || body[0] == 'S')) {
    int64_t n = 0;
    for (size_t i = 1; i < body.size(); ++i) {
      if (body[i] < '0' || body[i] > '9') {
        throw Error(source + ": unsupported dtype '" + d + "'" + kSupported);
      }
      n = n * 10 + (body[i] - '0');
      if (n > (1 << 24)) throw Error(source + ": string dtype '" + d + "' is implausibly wide");
    }
    out.dtype = body[0] == 'U' ? DType::kUnicode : DType::kBytes;
    out.width = static_cast<int>(n);
    return out;
  }
  throw Error(source + ": unsupported dtype '" + d + "'" + kSupported);
}

class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  void Parse(Descr* descr, bool* fortran_order, std::vector<int64_t>* shape) {
    bool have_descr = false, have_fortran = false, have_shape = false;
    SkipSpace();
    Expect('{');
    SkipSpace();
    while (Peek() != '}') {
      const std::string key = ParseString("a key");
      SkipSpace();
      Expect(':');
      SkipSpace();
      if (key == "descr") {
        Check(!have_descr, Where() + "duplicate key 'descr'");
        have_descr = true;
        if (Peek() == '[') {
          throw Error(Where() + "structured dtypes (a list 'descr') are not supported");
        }
        *descr = ParseDescr(ParseString("a dtype string for 'descr'"), source_);
      } else if (key == "fortran_order") {
        Check(!have_fortran, Where() + "duplicate key 'fortran_order'");
        have_fortran = true;
        *fortran_order = ParseBool("fortran_order");
      } else if (key == "shape") {
        Check(!have_shape, Where() + "duplicate key 'shape'");
        have_shape = true;
        *shape = ParseShape();
      } else {
        throw Error(Where() + "unexpected key " + Quote(key) +
                    " (a .npy header has exactly 'descr', 'fortran_order', 'shape')");
      }
      SkipSpace();
      if (Peek() == ',') {
        ++pos_;
        SkipSpace();
      } else {
        Check(Peek() == '}', Where() + "expected ',' or '}'" + Found());
      }
    }
    ++pos_;  // '}'
    SkipSpace();
    Check(pos_ == text_.size(), Where() + "unexpected text after the header dict" + Found());
    Check(have_descr, Where() + "missing key 'descr'");
    Check(have_fortran, Where() + "missing key 'fortran_order'");
    Check(have_shape, Where() + "missing key 'shape'");
  }

 private:
  std::string Where() const {
    return source_ + ": malformed .npy header " + Quote(Trimmed()) + " at offset " +
           std::to_string(pos_) + ": ";
  }
  std::string_view Trimmed() const {
    size_t end = text_.find_last_not_of(" \t\r\n");
    return end == std::string_view::npos ? std::string_view() : text_.substr(0, end + 1);
  }
  std::string Found() const {
    if (pos_ >= text_.size()) return ", found the end of the header";
    return ", found " + Quote(text_.substr(pos_, 1));
  }
  char Peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  void Expect(char c) {
    Check(Peek() == c, Where() + "expected '" + std::string(1, c) + "'" + Found());
    ++pos_;
  }

  std::string ParseString(const char* expected) {
    const char quote = Peek();
    Check(quote == '\'' || quote == '"', Where() + "expected " + expected + Found());
    ++pos_;
    std::string out;
    while (true) {
      Check(pos_ < text_.size(), Where() + "unterminated string");
      char c = text_[pos_++];
      if (c == quote) break;
      if (c == '\\') {
        Check(pos_ < text_.size(), Where() + "unterminated string");
        char e = text_[pos_++];
        Check(e == '\\' || e == '\'' || e == '"', Where() + "unsupported escape in string");
        c = e;
      }
      out.push_back(c);
    }
    return out;
  }

  bool ParseBool(const char* key) {
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    throw Error(Where() + "'" + key + "' must be True or False" + Found());
  }

  int64_t ParseDim() {
    Check(Peek() != '-', Where() + "negative dimension in 'shape'");
    Check(Peek() >= '0' && Peek() <= '9', Where() + "expected an integer in 'shape'" + Found());
    int64_t v = 0;
    while (Peek() >= '0' && Peek() <= '9') {
      const int digit = Peek() - '0';
      Check(v <= (std::numeric_limits<int64_t>::max() - digit) / 10,
            Where() + "dimension in 'shape' overflows int64");
      v = v * 10 + digit;
      ++pos_;
    }
    if (Peek() == 'L' || Peek() == 'l') ++pos_;  // Python 2 long literal
    return v;
  }

  // "()" | "(5,)" | "(3, 4)" | "(3, 4,)"; "(5)" is an int in Python, not a tuple.
  std::vector<int64_t> ParseShape() {
    Check(Peek() == '(', Where() + "'shape' must be a tuple" + Found());
    ++pos_;
    SkipSpace();
    std::vector<int64_t> shape;
    bool saw_comma = false;
    while (Peek() != ')') {
      shape.push_back(ParseDim());
      SkipSpace();
      if (Peek() == ',') {
        saw_comma = true;
        ++pos_;
        SkipSpace();
      } else {
        Check(Peek() == ')', Where() + "expected ',' or ')' in 'shape'" + Found());
      }
    }
    ++pos_;
    Check(shape.size() != 1 || saw_comma, Where() + "'shape' must be a tuple, e.g. (5,) not (5)");
    return shape;
  }

  std::string_view text_;
  const std::string& source_;
  size_t pos_ = 0;
};

// Converts every element to Out with one tight loop per source type (no per-element dispatch).
template <typename In, typename Out>
void ConvertAll(const std::vector<uint8_t>& bytes, std::vector<Out>* out) {
  const size_t n = bytes.size() / sizeof(In);
  out->resize(n);
  const uint8_t* src = bytes.data();
  Out* dst = out->data();
  for (size_t i = 0; i < n; ++i) {
    In v;
    std::memcpy(&v, src + i * sizeof(In), sizeof(In));
    dst[i] = static_cast<Out>(v);
  }
}

template <typename Out>
std::vector<Out> ConvertNumeric(const NpyArray& a, std::string_view what) {
  Check(a.bytes.size() == static_cast<size_t>(a.size()) * a.item_size(),
        std::string(what) + ": array data has " + std::to_string(a.bytes.size()) +
            " bytes, expected " + std::to_string(a.size() * a.item_size()) + " for " + a.descr() +
            " shape " + a.ShapeString());
  std::vector<Out> out;
  switch (a.dtype) {
    case DType::kFloat32:
      ConvertAll<float>(a.bytes, &out);
      break;
    case DType::kFloat64:
      ConvertAll<double>(a.bytes, &out);
      break;
    case DType::kInt32:
      ConvertAll<int32_t>(a.bytes, &out);
      break;
    case DType::kInt64:
      ConvertAll<int64_t>(a.bytes, &out);
      break;
    case DType::kUInt8:
      ConvertAll<uint8_t>(a.bytes, &out);
      break;
    case DType::kInt8:
      ConvertAll<int8_t>(a.bytes, &out);
      break;
    case DType::kInt16:
      ConvertAll<int16_t>(a.bytes, &out);
      break;
    case DType::kUInt16:
      ConvertAll<uint16_t>(a.bytes, &out);
      break;
    case DType::kUInt32:
      ConvertAll<uint32_t>(a.bytes, &out);
      break;
    case DType::kUInt64:
      ConvertAll<uint64_t>(a.bytes, &out);
      break;
    case DType::kBool:
      out.resize(a.bytes.size());
      for (size_t i = 0; i < a.bytes.size(); ++i) out[i] = a.bytes[i] != 0 ? 1 : 0;
      break;
    case DType::kFloat16: {
      const size_t n = a.bytes.size() / 2;
      out.resize(n);
      for (size_t i = 0; i < n; ++i) {
        uint16_t h;
        std::memcpy(&h, a.bytes.data() + 2 * i, 2);
        out[i] = static_cast<Out>(HalfToFloat(h));
      }
      break;
    }
    case DType::kUnicode:
    case DType::kBytes:
      throw Error(std::string(what) + ": expected a numeric array, got strings (" + a.descr() +
                  ")");
  }
  return out;
}

template <typename T>
NpyArray Build(DType dtype, std::vector<int64_t> shape, const T* values, size_t count,
               const char* builder) {
  const int64_t n = ElementCount(shape, std::string("NpyArray::") + builder);
  Check(static_cast<size_t>(n) == count, std::string("NpyArray::") + builder + ": shape " +
                                             ShapeToString(shape) + " needs " + std::to_string(n) +
                                             " values, got " + std::to_string(count));
  NpyArray a;
  a.dtype = dtype;
  a.shape = std::move(shape);
  a.bytes.resize(count * sizeof(T));
  if (count > 0) std::memcpy(a.bytes.data(), values, count * sizeof(T));
  return a;
}

void PutLe(uint64_t value, size_t width, std::string* out) {
  for (size_t i = 0; i < width; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

}  // namespace

std::string DTypeDescr(DType dtype, int unicode_chars) {
  switch (dtype) {
    case DType::kFloat32:
      return "<f4";
    case DType::kFloat64:
      return "<f8";
    case DType::kInt32:
      return "<i4";
    case DType::kInt64:
      return "<i8";
    case DType::kUInt8:
      return "|u1";
    case DType::kBool:
      return "|b1";
    case DType::kInt8:
      return "|i1";
    case DType::kInt16:
      return "<i2";
    case DType::kUInt16:
      return "<u2";
    case DType::kUInt32:
      return "<u4";
    case DType::kUInt64:
      return "<u8";
    case DType::kFloat16:
      return "<f2";
    case DType::kUnicode:
      return "<U" + std::to_string(unicode_chars);
    case DType::kBytes:
      return "|S" + std::to_string(unicode_chars);
  }
  return "?";
}

int64_t NpyArray::size() const { return ElementCount(shape, "NpyArray"); }

size_t NpyArray::item_size() const { return ItemSize(dtype, unicode_chars); }

std::string NpyArray::ShapeString() const { return ShapeToString(shape); }

std::vector<double> NpyArray::ToDoubles(std::string_view what) const {
  return ConvertNumeric<double>(*this, what);
}

std::vector<float> NpyArray::ToFloats(std::string_view what) const {
  if (dtype == DType::kFloat32 && bytes.size() == static_cast<size_t>(size()) * 4) {
    std::vector<float> out(bytes.size() / 4);
    if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
    return out;
  }
  return ConvertNumeric<float>(*this, what);
}

std::vector<int64_t> NpyArray::ToInt64s(std::string_view what) const {
  if (dtype == DType::kUInt64) {
    std::vector<int64_t> out = ConvertNumeric<int64_t>(*this, what);
    for (size_t i = 0; i < out.size(); ++i) {
      if (out[i] < 0) {  // wrapped: the uint64 value was at least 2^63
        throw Error(std::string(what) + ": element " + std::to_string(i) + " of the <u8 array (" +
                    std::to_string(static_cast<uint64_t>(out[i])) + ") does not fit int64");
      }
    }
    return out;
  }
  if (dtype != DType::kFloat16 && dtype != DType::kFloat32 && dtype != DType::kFloat64) {
    return ConvertNumeric<int64_t>(*this, what);
  }
  const std::vector<double> values = ConvertNumeric<double>(*this, what);
  std::vector<int64_t> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    // 2^63 is exactly representable; anything at or beyond it does not fit int64.
    if (!(std::trunc(v) == v && v >= -9223372036854775808.0 && v < 9223372036854775808.0)) {
      std::ostringstream msg;
      msg.precision(17);
      msg << what << ": expected integer values, but element " << i << " of the " << descr()
          << " array is " << v;
      throw Error(msg.str());
    }
    out[i] = static_cast<int64_t>(v);
  }
  return out;
}

std::string NpyArray::StringAt(int64_t i, std::string_view what) const {
  Check(dtype == DType::kUnicode || dtype == DType::kBytes,
        std::string(what) + ": expected a string array (str or bytes), got " + descr());
  const int64_t n = size();
  Check(i >= 0 && i < n, std::string(what) + ": string index " + std::to_string(i) +
                             " out of range for shape " + ShapeString());
  const size_t item = item_size();
  Check(bytes.size() == static_cast<size_t>(n) * item,
        std::string(what) + ": string array data has the wrong size");
  if (dtype == DType::kBytes) {
    // numpy's bytes_ drop trailing NULs too; the bytes are returned as they are (ASCII in
    // every corpus we read).
    std::string out(reinterpret_cast<const char*>(bytes.data()) + static_cast<size_t>(i) * item,
                    item);
    while (!out.empty() && out.back() == '\0') out.pop_back();
    return out;
  }
  const size_t chars = static_cast<size_t>(unicode_chars);
  std::vector<uint32_t> units(chars);
  if (chars > 0)
    std::memcpy(units.data(), bytes.data() + static_cast<size_t>(i) * chars * 4, chars * 4);
  while (!units.empty() && units.back() == 0) units.pop_back();
  std::string out;
  for (uint32_t c : units) {
    Check(ValidCodePoint(c), std::string(what) + ": invalid code point " + std::to_string(c) +
                                 " in " + descr() + " string");
    AppendUtf8(c, &out);
  }
  return out;
}

double NpyArray::ScalarDouble(std::string_view what) const {
  Check(size() == 1, std::string(what) + ": expected a single value, got shape " + ShapeString());
  return ToDoubles(what)[0];
}

int64_t NpyArray::ScalarInt64(std::string_view what) const {
  Check(size() == 1, std::string(what) + ": expected a single value, got shape " + ShapeString());
  return ToInt64s(what)[0];
}

std::string NpyArray::ScalarString(std::string_view what) const {
  Check(size() == 1, std::string(what) + ": expected a single string, got shape " + ShapeString());
  return StringAt(0, what);
}

NpyArray NpyArray::FromFloats(std::vector<int64_t> shape, const std::vector<float>& values) {
  return Build(DType::kFloat32, std::move(shape), values.data(), values.size(), "FromFloats");
}

NpyArray NpyArray::FromDoubles(std::vector<int64_t> shape, const std::vector<double>& values) {
  return Build(DType::kFloat64, std::move(shape), values.data(), values.size(), "FromDoubles");
}

NpyArray NpyArray::FromInt32s(std::vector<int64_t> shape, const std::vector<int32_t>& values) {
  return Build(DType::kInt32, std::move(shape), values.data(), values.size(), "FromInt32s");
}

NpyArray NpyArray::FromInt64s(std::vector<int64_t> shape, const std::vector<int64_t>& values) {
  return Build(DType::kInt64, std::move(shape), values.data(), values.size(), "FromInt64s");
}

NpyArray NpyArray::FromUInt8s(std::vector<int64_t> shape, const std::vector<uint8_t>& values) {
  return Build(DType::kUInt8, std::move(shape), values.data(), values.size(), "FromUInt8s");
}

NpyArray NpyArray::FromBools(std::vector<int64_t> shape, const std::vector<bool>& values) {
  std::vector<uint8_t> raw(values.begin(), values.end());
  NpyArray a = Build(DType::kBool, std::move(shape), raw.data(), raw.size(), "FromBools");
  return a;
}

NpyArray NpyArray::FromStrings(std::vector<int64_t> shape, const std::vector<std::string>& utf8,
                               int chars) {
  const std::string what = "NpyArray::FromStrings";
  const int64_t n = ElementCount(shape, what);
  Check(static_cast<size_t>(n) == utf8.size(), what + ": shape " + ShapeToString(shape) +
                                                   " needs " + std::to_string(n) +
                                                   " strings, got " + std::to_string(utf8.size()));
  Check(chars >= 0, what + ": negative width " + std::to_string(chars));
  std::vector<std::vector<uint32_t>> decoded;
  decoded.reserve(utf8.size());
  size_t longest = 1;  // numpy never makes '<U0' from data: np.array('') is '<U1'
  for (const std::string& s : utf8) {
    decoded.push_back(DecodeUtf8(s, what));
    longest = std::max(longest, decoded.back().size());
  }
  const size_t width = chars > 0 ? static_cast<size_t>(chars) : longest;
  NpyArray a;
  a.dtype = DType::kUnicode;
  a.shape = std::move(shape);
  a.unicode_chars = static_cast<int>(width);
  a.bytes.assign(utf8.size() * width * 4, 0);
  for (size_t i = 0; i < decoded.size(); ++i) {
    Check(decoded[i].size() <= width,
          what + ": string " + Quote(utf8[i]) + " has " + std::to_string(decoded[i].size()) +
              " characters, more than the width " + std::to_string(width));
    if (!decoded[i].empty()) {
      std::memcpy(a.bytes.data() + i * width * 4, decoded[i].data(), decoded[i].size() * 4);
    }
  }
  return a;
}

NpyArray NpyArray::FromString(const std::string& utf8, int chars) {
  return FromStrings({}, {utf8}, chars);
}

NpyArray NpyArray::ScalarInt32(int32_t value) {
  return Build(DType::kInt32, {}, &value, 1, "ScalarInt32");
}

NpyArray NpyArray::ScalarFloat64(double value) {
  return Build(DType::kFloat64, {}, &value, 1, "ScalarFloat64");
}

size_t NpyHeaderSize(std::string_view data, const std::string& source) {
  Check(data.size() >= kMagicLen + 2 && data.substr(0, kMagicLen) == std::string_view(kMagic),
        source + ": not a .npy stream (missing the \\x93NUMPY magic)" +
            (data.size() < kMagicLen + 2 ? " or truncated" : ""));
  const int major = static_cast<unsigned char>(data[kMagicLen]);
  const int minor = static_cast<unsigned char>(data[kMagicLen + 1]);
  Check((major == 1 || major == 2 || major == 3) && minor == 0,
        source + ": unsupported .npy format version " + std::to_string(major) + "." +
            std::to_string(minor) + " (supported: 1.0, 2.0, 3.0)");
  const size_t len_bytes = major == 1 ? 2 : 4;
  const size_t prefix = kMagicLen + 2 + len_bytes;
  Check(data.size() >= prefix,
        source + ": truncated .npy header (file is " + std::to_string(data.size()) + " bytes)");
  uint64_t header_len = 0;
  for (size_t i = 0; i < len_bytes; ++i) {
    header_len |= static_cast<uint64_t>(static_cast<unsigned char>(data[kMagicLen + 2 + i]))
                  << (8 * i);
  }
  Check(header_len <= kMaxHeaderLen,
        source + ": .npy header length " + std::to_string(header_len) + " is implausibly large");
  return prefix + static_cast<size_t>(header_len);
}

int64_t NpyHeader::size() const { return ElementCount(shape, "NpyHeader"); }

std::string NpyHeader::ShapeString() const { return ShapeToString(shape); }

NpyHeader ParseNpyHeader(std::string_view data, const std::string& source) {
  const size_t total = NpyHeaderSize(data, source);
  const size_t prefix =
      static_cast<unsigned char>(data[kMagicLen]) == 1 ? kMagicLen + 4 : kMagicLen + 6;
  Check(data.size() >= total, source + ": truncated .npy header (needs " +
                                  std::to_string(total - prefix) + " bytes, " +
                                  std::to_string(data.size() - prefix) + " present)");
  // Version 1.0/2.0 headers are latin-1 and 3.0 UTF-8; both are byte-compatible with the
  // ASCII literals accepted here, and anything else is reported as malformed.
  const std::string_view text = data.substr(prefix, total - prefix);
  Descr descr;
  NpyHeader h;
  HeaderParser(text, source).Parse(&descr, &h.fortran_order, &h.shape);
  h.descr = descr.text;
  h.pickled = descr.pickled;
  h.dtype = descr.dtype;
  h.width = descr.width;
  h.big_endian = descr.big_endian;
  h.data_offset = total;
  const int64_t count = ElementCount(h.shape, source);
  if (!h.pickled) {
    const size_t item = ItemSize(h.dtype, h.width);
    Check(item == 0 || static_cast<uint64_t>(count) <= std::numeric_limits<uint64_t>::max() / item,
          source + ": shape " + h.ShapeString() + " of " + h.descr + " has too many bytes");
    h.data_bytes = static_cast<uint64_t>(count) * item;
  }
  return h;
}

namespace {

// Reverses the bytes of every `unit`-byte group (big-endian -> little-endian).
void SwapBytes(std::vector<uint8_t>* bytes, size_t unit) {
  if (unit <= 1) return;
  for (size_t i = 0; i + unit <= bytes->size(); i += unit) {
    std::reverse(bytes->begin() + static_cast<std::ptrdiff_t>(i),
                 bytes->begin() + static_cast<std::ptrdiff_t>(i + unit));
  }
}

// Fortran (column-major) element order -> C order, for any rank: walks the C-order index
// with an odometer and keeps the matching column-major offset up to date.
std::vector<uint8_t> FortranToC(const std::vector<uint8_t>& in, const std::vector<int64_t>& shape,
                                size_t item) {
  const size_t nd = shape.size();
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  if (n == 0 || nd <= 1) return in;
  std::vector<uint8_t> out(in.size());
  std::vector<int64_t> stride(nd), idx(nd, 0);
  stride[0] = 1;
  for (size_t k = 1; k < nd; ++k) stride[k] = stride[k - 1] * shape[k - 1];
  int64_t off = 0;
  for (int64_t i = 0; i < n; ++i) {
    std::memcpy(out.data() + static_cast<size_t>(i) * item,
                in.data() + static_cast<size_t>(off) * item, item);
    for (size_t k = nd; k-- > 0;) {
      off += stride[k];
      if (++idx[k] < shape[k]) break;
      off -= stride[k] * shape[k];
      idx[k] = 0;
    }
  }
  return out;
}

// Checks `data` against the header and turns the payload (data[offset...]) into a C-order
// little-endian array.
NpyArray Decode(const NpyHeader& h, std::vector<uint8_t>&& data, const std::string& source) {
  if (h.pickled) {
    throw Error(source + ": object array (dtype '" + h.descr +
                "') would need unpickling, which is refused; save plain numeric or string "
                "arrays instead");
  }
  const uint64_t payload = data.size() - h.data_offset;
  if (payload < h.data_bytes) {
    throw Error(source + ": truncated .npy data: " + h.descr + " shape " + h.ShapeString() +
                " needs " + std::to_string(h.data_bytes) + " bytes, " + std::to_string(payload) +
                " present");
  }
  Check(payload == h.data_bytes, source + ": " + std::to_string(payload - h.data_bytes) +
                                     " unexpected trailing bytes after the .npy data (" + h.descr +
                                     " shape " + h.ShapeString() + " needs " +
                                     std::to_string(h.data_bytes) + ")");
  NpyArray array;
  array.dtype = h.dtype;
  array.unicode_chars = h.width;
  array.shape = h.shape;
  // Shifting the payload down within the same buffer costs one memmove and no new pages.
  data.erase(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(h.data_offset));
  array.bytes = std::move(data);
  if (h.big_endian) SwapBytes(&array.bytes, h.dtype == DType::kUnicode ? 4 : array.item_size());
  if (h.fortran_order) array.bytes = FortranToC(array.bytes, array.shape, array.item_size());
  return array;
}

}  // namespace

NpyArray ParseNpy(std::string_view data, const std::string& source) {
  const NpyHeader h = ParseNpyHeader(data, source);
  const uint8_t* begin = reinterpret_cast<const uint8_t*>(data.data());
  return Decode(h, std::vector<uint8_t>(begin, begin + data.size()), source);
}

NpyArray ParseNpy(std::vector<uint8_t>&& data, const std::string& source) {
  const NpyHeader h = ParseNpyHeader(
      std::string_view(reinterpret_cast<const char*>(data.data()), data.size()), source);
  return Decode(h, std::move(data), source);
}

std::string SerializeNpy(const NpyArray& array) {
  const int64_t count = ElementCount(array.shape, "SerializeNpy");
  Check(array.dtype != DType::kUnicode || array.unicode_chars >= 0,
        "SerializeNpy: negative unicode width");
  const size_t expected = static_cast<size_t>(count) * array.item_size();
  Check(array.bytes.size() == expected, "SerializeNpy: " + array.descr() + " array of shape " +
                                            array.ShapeString() + " has " +
                                            std::to_string(array.bytes.size()) +
                                            " bytes of data, expected " + std::to_string(expected));

  std::string dict = "{'descr': '" + array.descr() +
                     "', 'fortran_order': False, 'shape': " + array.ShapeString() + ", }";
  if (!array.shape.empty()) {
    const size_t digits = std::to_string(array.shape[0]).size();
    if (digits < kGrowthAxisMaxDigits) dict.append(kGrowthAxisMaxDigits - digits, ' ');
  }
  const size_t hlen = dict.size() + 1;  // + the final '\n'
  int major = 1;
  size_t len_bytes = 2;
  size_t padlen = kArrayAlign - ((kMagicLen + 2 + len_bytes + hlen) % kArrayAlign);
  if (hlen + padlen > 0xFFFF) {
    major = 2;
    len_bytes = 4;
    padlen = kArrayAlign - ((kMagicLen + 2 + len_bytes + hlen) % kArrayAlign);
  }

  std::string out;
  out.reserve(kMagicLen + 2 + len_bytes + hlen + padlen + array.bytes.size());
  out.append(kMagic, kMagicLen);
  out.push_back(static_cast<char>(major));
  out.push_back('\0');
  PutLe(hlen + padlen, len_bytes, &out);
  out += dict;
  out.append(padlen, ' ');
  out.push_back('\n');
  out.append(reinterpret_cast<const char*>(array.bytes.data()), array.bytes.size());
  return out;
}

NpyArray ReadNpyFile(const std::string& path) {
  // Sized once from the file: growing a buffer while reading would touch (and, on some
  // kernels, fault in) several times the file's size in fresh pages.
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  const std::streamoff size = in.tellg();
  Check(size >= 0, path + ": cannot determine the file size");
  std::vector<uint8_t> data(static_cast<size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(data.data()), size);
  Check(static_cast<std::streamoff>(in.gcount()) == size, path + ": read error");
  return ParseNpy(std::move(data), path);
}

void WriteNpyFile(const std::string& path, const NpyArray& array) {
  std::string bytes;
  try {
    bytes = SerializeNpy(array);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace ikeer::io
