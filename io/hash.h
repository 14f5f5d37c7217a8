// Content hashes: SHA-256 (OpenSSL) of bytes and files, as lowercase hex.
//
// Used for the source-content hash in every sample's metadata, the config and robot-description
// hashes that decide whether a run may resume, and the stable sequence→task assignment of
// `--shard I/N` (first 8 bytes of SHA-256(id), big-endian, mod N: reproducible in Python with
// `int.from_bytes(hashlib.sha256(id.encode()).digest()[:8], "big") % N`, and unchanged when the
// corpus grows).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ikeer::io {

std::string Sha256Hex(std::string_view bytes);
// Streams the file; Error naming the path if it cannot be read.
std::string Sha256FileHex(const std::string& path);
uint64_t StableHash64(std::string_view text);
int ShardOf(std::string_view sequence_id, int num_shards);

}  // namespace ikeer::io
