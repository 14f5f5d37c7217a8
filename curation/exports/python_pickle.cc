#include "curation/exports/python_pickle.h"

#include <cstring>

#include "io/error.h"

namespace ikeer::curation {
namespace {

// Pickle opcodes (CPython Lib/pickle.py), the subset written here.
constexpr char kProto = '\x80';
constexpr char kStop = '.';
constexpr char kNone = 'N';
constexpr char kNewTrue = '\x88';
constexpr char kNewFalse = '\x89';
constexpr char kBinInt = 'J';    // 4-byte signed little-endian
constexpr char kBinInt1 = 'K';   // 1-byte unsigned
constexpr char kBinInt2 = 'M';   // 2-byte unsigned little-endian
constexpr char kLong1 = '\x8a';  // n-byte two's complement little-endian
constexpr char kBinFloat = 'G';  // 8-byte big-endian IEEE 754
constexpr char kBinUnicode = 'X';
constexpr char kShortBinBytes = 'C';
constexpr char kBinBytes = 'B';
constexpr char kEmptyTuple = ')';
constexpr char kTuple1 = '\x85';
constexpr char kTuple2 = '\x86';
constexpr char kTuple3 = '\x87';
constexpr char kMark = '(';
constexpr char kTuple = 't';
constexpr char kEmptyList = ']';
constexpr char kAppend = 'a';
constexpr char kAppends = 'e';
constexpr char kEmptyDict = '}';
constexpr char kSetItem = 's';
constexpr char kSetItems = 'u';
constexpr char kGlobal = 'c';
constexpr char kReduce = 'R';
constexpr char kBuild = 'b';

int64_t Product(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) {
    Check(d >= 0, "PickleWriter: negative array dimension");
    n *= d;
  }
  return n;
}

}  // namespace

PickleWriter::PickleWriter() {
  Op(kProto);
  out_.push_back('\x03');
}

void PickleWriter::U32(uint32_t v) {
  for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void PickleWriter::Counted() {
  Check(!finished_, "PickleWriter: value after Finish");
  if (!open_.empty()) ++open_.back().values;
}

void PickleWriter::None() {
  Op(kNone);
  Counted();
}

void PickleWriter::Bool(bool value) {
  Op(value ? kNewTrue : kNewFalse);
  Counted();
}

void PickleWriter::Int(int64_t v) {
  if (v >= 0 && v < 256) {
    Op(kBinInt1);
    out_.push_back(static_cast<char>(v));
  } else if (v >= 0 && v < 65536) {
    Op(kBinInt2);
    out_.push_back(static_cast<char>(v & 0xff));
    out_.push_back(static_cast<char>((v >> 8) & 0xff));
  } else if (v >= INT32_MIN && v <= INT32_MAX) {
    Op(kBinInt);
    U32(static_cast<uint32_t>(static_cast<int32_t>(v)));
  } else {
    Op(kLong1);  // 8 bytes of two's complement: valid, if not the shortest form
    out_.push_back('\x08');
    const uint64_t u = static_cast<uint64_t>(v);
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
  }
  Counted();
}

void PickleWriter::Float(double value) {
  uint64_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  Op(kBinFloat);
  for (int i = 7; i >= 0; --i) out_.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  Counted();
}

void PickleWriter::Str(std::string_view utf8) {
  Check(utf8.size() <= UINT32_MAX, "PickleWriter: string too long");
  Op(kBinUnicode);
  U32(static_cast<uint32_t>(utf8.size()));
  out_.append(utf8.data(), utf8.size());
  Counted();
}

void PickleWriter::Bytes(std::string_view data) {
  if (data.size() < 256) {
    Op(kShortBinBytes);
    out_.push_back(static_cast<char>(data.size()));
  } else {
    Check(data.size() <= UINT32_MAX, "PickleWriter: array larger than 4 GiB");
    Op(kBinBytes);
    U32(static_cast<uint32_t>(data.size()));
  }
  out_.append(data.data(), data.size());
}

void PickleWriter::Global(const char* module, const char* name) {
  Op(kGlobal);
  out_ += module;
  out_ += '\n';
  out_ += name;
  out_ += '\n';
}

// A tuple of small non-negative ints (array shapes), as CPython writes one.
void PickleWriter::Tuple(const std::vector<int64_t>& items) {
  const bool marked = items.size() > 3;
  if (marked) Op(kMark);
  for (int64_t v : items) Int(v);  // (Array restores the container's count afterwards)
  switch (items.size()) {
    case 0:
      Op(kEmptyTuple);
      break;
    case 1:
      Op(kTuple1);
      break;
    case 2:
      Op(kTuple2);
      break;
    case 3:
      Op(kTuple3);
      break;
    default:
      Op(kTuple);
  }
}

void PickleWriter::StrList(const std::vector<std::string>& items) {
  BeginList();
  for (const std::string& s : items) Str(s);
  EndList();
}

void PickleWriter::Array(const std::vector<int64_t>& shape, const char* dtype, size_t count,
                         std::string raw) {
  Check(static_cast<int64_t>(count) == Product(shape),
        "PickleWriter: array values do not match its shape");
  // Everything below is one value; the ints inside are not values of the open container.
  const size_t depth = open_.size();
  const int64_t before = depth ? open_.back().values : 0;
  Global("numpy.core.multiarray", "_reconstruct");
  Global("numpy", "ndarray");
  Int(0);
  Op(kTuple1);
  Bytes("b");
  Op(kTuple3);
  Op(kReduce);
  Op(kMark);  // state: (1, shape, dtype, is_fortran, raw)
  Int(1);
  Tuple(shape);
  Global("numpy", "dtype");
  Str(dtype);
  Op(kNewFalse);
  Op(kNewTrue);
  Op(kTuple3);
  Op(kReduce);
  Op(kMark);  // dtype state: (3, '<', None, None, None, -1, -1, 0)
  Int(3);
  Str("<");
  Op(kNone);
  Op(kNone);
  Op(kNone);
  Int(-1);
  Int(-1);
  Int(0);
  Op(kTuple);
  Op(kBuild);
  Op(kNewFalse);
  Bytes(raw);
  Op(kTuple);
  Op(kBuild);
  if (depth) open_.back().values = before;
  Counted();
}

void PickleWriter::Float64Array(const std::vector<int64_t>& shape,
                                const std::vector<double>& values) {
  std::string raw(values.size() * 8, '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    uint64_t bits;
    std::memcpy(&bits, &values[i], 8);
    for (int b = 0; b < 8; ++b) raw[8 * i + b] = static_cast<char>((bits >> (8 * b)) & 0xff);
  }
  Array(shape, "f8", values.size(), std::move(raw));
}

void PickleWriter::Float32Array(const std::vector<int64_t>& shape,
                                const std::vector<float>& values) {
  std::string raw(values.size() * 4, '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    uint32_t bits;
    std::memcpy(&bits, &values[i], 4);
    for (int b = 0; b < 4; ++b) raw[4 * i + b] = static_cast<char>((bits >> (8 * b)) & 0xff);
  }
  Array(shape, "f4", values.size(), std::move(raw));
}

void PickleWriter::BeginDict() {
  Check(!finished_, "PickleWriter: value after Finish");
  Op(kEmptyDict);
  open_.push_back({'d', 0, out_.size()});
}

// CPython's batching (for up to 1000 entries): nothing for none, SETITEM / APPEND for one,
// MARK ... SETITEMS / APPENDS for more; the MARK goes in where the container began.
void PickleWriter::Close(char kind, char one, char many) {
  Check(!open_.empty() && open_.back().kind == kind,
        kind == 'd' ? "PickleWriter: EndDict without BeginDict"
                    : "PickleWriter: EndList without BeginList");
  const Open o = open_.back();
  const int64_t items = kind == 'd' ? o.values / 2 : o.values;
  Check(kind != 'd' || o.values % 2 == 0, "PickleWriter: a dict key without a value");
  if (items == 1) {
    Op(one);
  } else if (items > 1) {
    out_.insert(o.start, 1, kMark);
    Op(many);
  }
  open_.pop_back();
  Counted();
}

void PickleWriter::EndDict() { Close('d', kSetItem, kSetItems); }

void PickleWriter::BeginList() {
  Check(!finished_, "PickleWriter: value after Finish");
  Op(kEmptyList);
  open_.push_back({'l', 0, out_.size()});
}

void PickleWriter::EndList() { Close('l', kAppend, kAppends); }

std::string PickleWriter::Finish() {
  Check(!finished_, "PickleWriter: Finish called twice");
  Check(open_.empty(), "PickleWriter: Finish with an open dict or list");
  Op(kStop);
  finished_ = true;
  return std::move(out_);
}

}  // namespace ikeer::curation
