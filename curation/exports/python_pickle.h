// A writer of Python pickles (protocol 3) for the few value types the exports need: None,
// bool, int, float, str, lists of str, dicts with str keys, and C-contiguous float64 / float32
// numpy arrays. Written here rather than by a Python step so a run needs no interpreter.
//
//   PickleWriter w;
//   w.BeginDict();
//   w.Str("fps");      w.Int(30);
//   w.Str("root_pos"); w.Float64Array({T, 3}, values);
//   w.EndDict();
//   const std::string bytes = w.Finish();   // pickle.load(f) -> {"fps": 30, "root_pos": ...}
//
// The bytes are the ones CPython's own pickler emits at protocol 3 (without the memo, as
// `pickletools.optimize` leaves them; a test compares them), for containers of up to 1000
// entries (CPython splits longer ones into batches; one batch is just as valid). A numpy array is
// written the way numpy pickles one at protocol <= 4:
// `numpy.core.multiarray._reconstruct(numpy.ndarray, (0,), b'b')` followed by
// `__setstate__((1, shape, dtype, False, raw_bytes))`, with the dtype as
// `numpy.dtype('f8', False, True)` + `__setstate__((3, '<', None, None, None, -1, -1, 0))`.
// Why that module name: numpy 1.x defines `_reconstruct` there, and numpy 2.x keeps
// `numpy.core.multiarray._reconstruct` importable without a warning precisely so old pickles
// load (numpy 2 itself writes `numpy._core...`, which numpy 1.x cannot import). So the file
// loads with `pickle.load` under numpy 1.x and 2.x alike and needs nothing else installed.
//
// Values are appended in order; a dict takes alternating keys and values between BeginDict
// and EndDict, a list its items between BeginList and EndList. Misuse (EndDict without
// BeginDict, an odd number of dict entries, Finish with open containers) throws Error.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::curation {

class PickleWriter {
 public:
  PickleWriter();  // writes the PROTO 3 header

  void None();
  void Bool(bool value);
  void Int(int64_t value);
  void Float(double value);
  void Str(std::string_view utf8);
  void StrList(const std::vector<std::string>& items);
  // Row-major arrays of `shape` (product of shape == values.size()), little-endian.
  void Float64Array(const std::vector<int64_t>& shape, const std::vector<double>& values);
  void Float32Array(const std::vector<int64_t>& shape, const std::vector<float>& values);

  void BeginDict();
  void EndDict();
  void BeginList();
  void EndList();

  // Appends STOP and returns the pickle. The writer is spent afterwards.
  std::string Finish();

 private:
  void Op(char opcode) { out_.push_back(opcode); }
  void U32(uint32_t v);
  void Bytes(std::string_view data);
  void Global(const char* module, const char* name);
  void Tuple(const std::vector<int64_t>& items);
  void Array(const std::vector<int64_t>& shape, const char* dtype, size_t count, std::string raw);
  void Counted();  // one value was added to the innermost open container
  void Close(char kind, char one, char many);

  struct Open {
    char kind;       // 'd' dict, 'l' list
    int64_t values;  // values added inside it so far
    size_t start;    // where its items begin in out_
  };
  std::string out_;
  std::vector<Open> open_;
  bool finished_ = false;
};

}  // namespace ikeer::curation
