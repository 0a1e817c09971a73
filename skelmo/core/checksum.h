#pragma once
// Checksums that tell a damaged file from a good one before its bytes are used: the CRC-32 the
// tensor files (dataset shards, weights) carry per tensor, and the per-entry CRC-32 of the zip
// archives torch writes as checkpoints.
#include <cstddef>
#include <cstdint>
#include <string>

namespace skelmo {

// zlib's CRC-32 of `size` bytes.
uint32_t crc32_of(const uint8_t* data, size_t size);

// libzip's words for the error code zip_open returned (also for zeroad's archive).
std::string zip_error_text(int code);

// Reads every entry of the zip archive at `path` through libzip, which checks each entry's CRC-32
// at its end. Throws InputError naming `what`, the file and the first damaged entry.
void verify_zip_checksums(const std::string& path, const std::string& what);

}  // namespace skelmo
