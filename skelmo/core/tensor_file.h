#pragma once
// Named tensors in the safetensors layout, without torch: an 8-byte little-endian header length,
// a JSON header {name: {dtype, shape, data_offsets: [begin, end]}, "__metadata__": {str: str}},
// then the raw little-endian data. The dataset shards and the model weights both use it
// (model/safetensors.h converts to torch tensors). The writer adds each tensor's CRC-32 under the
// metadata key "crc32" (a JSON object name -> checksum); the reader checks it on every tensor it
// reads, so a flipped bit is an error, not a silently different sample or weight.
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "skelmo/core/enum.h"

namespace skelmo {

SKELMO_ENUM(DType, F32, F64, F16, BF16, I64, I32, I16, I8, U8, BOOL)
int dtype_size(DType dtype);
// Throws Error when an element of `element_size` bytes does not fit `dtype` or counts differ.
void check_tensor_size(DType dtype, size_t element_size, int64_t numel, int64_t count);

struct RawTensor {
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;  // numel * dtype_size, little-endian

  int64_t numel() const;
  // A tensor of `values` (T must match dtype's size) with `shape` (numel must match).
  template <class T>
  static RawTensor of(DType dtype, std::vector<int64_t> shape, const std::vector<T>& values);
  // The values as T (T's size must be dtype_size(dtype)).
  template <class T>
  std::vector<T> values() const;
};

struct TensorEntry {
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  int64_t begin = 0, end = 0;  // byte range in the data section
  bool has_crc32 = false;      // files written before checksums, or by other programs, have none
  uint32_t crc32 = 0;
};

struct TensorFileHeader {
  std::string path;
  std::map<std::string, TensorEntry> entries;
  std::map<std::string, std::string> metadata;  // the writer's, without "crc32"
  bool checksummed = false;                     // every tensor has its CRC-32
  int64_t data_start = 0;                       // file offset of the data section
};

// Parses and checks the header (entries inside the file, sizes agree with dtype and shape).
// Throws InputError naming the file (and the tensor).
TensorFileHeader read_tensor_header(const std::string& path);
// One tensor, read at its offset (the file is not loaded whole) and checked against its CRC-32
// when it has one. Throws InputError.
RawTensor read_tensor(const TensorFileHeader& header, const std::string& name);
// Every tensor of the file.
std::map<std::string, RawTensor> read_tensor_file(const std::string& path,
                                                  std::map<std::string, std::string>* metadata);
// Writes the file atomically (temporary name, then rename), each tensor's CRC-32 in the metadata.
void write_tensor_file(const std::string& path, const std::map<std::string, RawTensor>& tensors,
                       const std::map<std::string, std::string>& metadata = {});

template <class T>
RawTensor RawTensor::of(DType dtype, std::vector<int64_t> shape, const std::vector<T>& values) {
  RawTensor t;
  t.dtype = dtype;
  t.shape = std::move(shape);
  check_tensor_size(dtype, sizeof(T), t.numel(), int64_t(values.size()));
  t.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(t.bytes.data(), values.data(), t.bytes.size());
  return t;
}

template <class T>
std::vector<T> RawTensor::values() const {
  check_tensor_size(dtype, sizeof(T), numel(), int64_t(bytes.size() / sizeof(T)));
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

}  // namespace skelmo
