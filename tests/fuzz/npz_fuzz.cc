// Fuzz target: a `.npz` archive (io/npz.h NpzFile::FromBytes), i.e. libarchive's seekable zip
// reader, the member checks (names, duplicates, CRC / inflate) and ParseNpy on every member.
// Also exercised: the selective read (only some keys) BEAT2 motion and body-model files use,
// and the accessors the corpus reader calls on what was accepted.
#include <cstdint>

#include "fuzz_util.h"
#include "io/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer::io;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  IKEER_FUZZ_EXPECT_ERROR({
    const NpzFile all = NpzFile::FromBytes(bytes, "fuzz.npz");
    for (const std::string& key : all.Keys()) {
      const NpyArray& a = all.Get(key);
      if (a.dtype != DType::kUnicode) (void)a.ToDoubles(key);
    }
  });
  IKEER_FUZZ_EXPECT_ERROR({
    const NpzFile some = NpzFile::FromBytes(bytes, "fuzz.npz", {"poses", "trans", "model"});
    if (some.Has("poses")) (void)some.Get("poses").ToFloats("poses");
    if (some.Has("model")) (void)some.Get("model").ScalarString("model");
    (void)some.Get("trans");  // an absent key is an Error naming the keys present
  });
  return 0;
}
