#include "io/hash.h"

#include <openssl/evp.h>

#include <array>
#include <fstream>
#include <memory>

#include "io/error.h"

namespace ikeer::io {
namespace {

struct MdCtxDeleter {
  void operator()(EVP_MD_CTX* ctx) const { EVP_MD_CTX_free(ctx); }
};
using MdCtx = std::unique_ptr<EVP_MD_CTX, MdCtxDeleter>;

MdCtx NewSha256() {
  MdCtx ctx(EVP_MD_CTX_new());
  Check(ctx && EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) == 1,
        "OpenSSL: cannot initialise SHA-256");
  return ctx;
}

std::array<unsigned char, 32> Finish(EVP_MD_CTX* ctx) {
  std::array<unsigned char, 32> digest{};
  unsigned int len = 0;
  Check(EVP_DigestFinal_ex(ctx, digest.data(), &len) == 1 && len == 32, "OpenSSL: SHA-256 failed");
  return digest;
}

std::string ToHex(const std::array<unsigned char, 32>& digest) {
  static const char* kHex = "0123456789abcdef";
  std::string out(64, '0');
  for (size_t i = 0; i < digest.size(); ++i) {
    out[2 * i] = kHex[digest[i] >> 4];
    out[2 * i + 1] = kHex[digest[i] & 15];
  }
  return out;
}

std::array<unsigned char, 32> Digest(std::string_view bytes) {
  MdCtx ctx = NewSha256();
  EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size());
  return Finish(ctx.get());
}

}  // namespace

std::string Sha256Hex(std::string_view bytes) { return ToHex(Digest(bytes)); }

std::string Sha256FileHex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  Check(static_cast<bool>(in), path + ": cannot open for hashing");
  MdCtx ctx = NewSha256();
  std::array<char, 1 << 16> buffer;
  while (in) {
    in.read(buffer.data(), buffer.size());
    if (in.gcount() > 0) EVP_DigestUpdate(ctx.get(), buffer.data(), in.gcount());
  }
  Check(in.eof(), path + ": read error while hashing");
  return ToHex(Finish(ctx.get()));
}

uint64_t StableHash64(std::string_view text) {
  std::array<unsigned char, 32> d = Digest(text);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[i];
  return v;
}

int ShardOf(std::string_view sequence_id, int num_shards) {
  Check(num_shards >= 1, "number of shards must be at least 1");
  return static_cast<int>(StableHash64(sequence_id) % static_cast<uint64_t>(num_shards));
}

}  // namespace ikeer::io
