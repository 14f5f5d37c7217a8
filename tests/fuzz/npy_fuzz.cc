// Fuzz target: a `.npy` byte stream (io/npy.h ParseNpy). Beyond "parse or refuse with an
// Error", an accepted array must survive the way the pipeline uses arrays: typed conversion,
// string access, and a serialise -> parse round trip that gives back the same dtype, shape and
// bytes (SerializeNpy writes what numpy writes; ParseNpy must read its own output).
#include <cstdint>

#include "fuzz_util.h"
#include "io/npy.h"

namespace {

void Check(bool ok, const char* what) {
  if (!ok) ikeer::fuzz::Unexpected(what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer::io;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  IKEER_FUZZ_EXPECT_ERROR({
    const NpyArray a = ParseNpy(bytes, "fuzz.npy");
    Check(a.bytes.size() == static_cast<size_t>(a.size()) * a.item_size(),
          "accepted array: byte count != size x item size");
    if (a.dtype == DType::kUnicode) {
      if (a.size() > 0) (void)a.StringAt(0);
    } else {
      (void)a.ToDoubles();
    }
    const NpyArray b = ParseNpy(SerializeNpy(a), "fuzz.npy (round trip)");
    Check(b.dtype == a.dtype && b.shape == a.shape && b.unicode_chars == a.unicode_chars &&
              b.bytes == a.bytes,
          "serialise -> parse round trip changed the array");
  });
  return 0;
}
