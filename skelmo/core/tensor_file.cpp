#include "skelmo/core/tensor_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "skelmo/core/checksum.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/json_number.h"

namespace skelmo {
namespace {

constexpr const char* kChecksumKey = "crc32";

// Moves the "crc32" metadata of `header` onto its entries; every entry must have one.
void take_checksums(TensorFileHeader& header) {
  const auto found = header.metadata.find(kChecksumKey);
  if (found == header.metadata.end()) return;
  const std::string where = header.path + ": metadata '" + kChecksumKey + "'";
  nlohmann::json sums;
  try {
    sums = nlohmann::json::parse(found->second);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not JSON: " + e.what());
  }
  if (!sums.is_object()) throw InputError(where + ": not a JSON object");
  for (auto& [name, entry] : header.entries) {
    const auto sum = sums.find(name);
    if (sum == sums.end() || !sum->is_number_unsigned() || sum->get<uint64_t>() > UINT32_MAX)
      throw InputError(where + ": no CRC-32 for tensor '" + name + "'");
    entry.has_crc32 = true;
    entry.crc32 = uint32_t(sum->get<uint64_t>());
  }
  header.metadata.erase(found);
  header.checksummed = true;
}

}  // namespace

int dtype_size(DType dtype) {
  switch (dtype) {
    case DType::F64:
    case DType::I64:
      return 8;
    case DType::F32:
    case DType::I32:
      return 4;
    case DType::F16:
    case DType::BF16:
    case DType::I16:
      return 2;
    case DType::I8:
    case DType::U8:
    case DType::BOOL:
      return 1;
  }
  return 1;
}

void check_tensor_size(DType dtype, size_t element_size, int64_t numel, int64_t count) {
  if (int(element_size) != dtype_size(dtype))
    throw Error("tensor of " + to_string(dtype) + " accessed with " + std::to_string(element_size) +
                "-byte elements");
  if (numel != count)
    throw Error("tensor shape holds " + std::to_string(numel) + " values, got " +
                std::to_string(count));
}

int64_t RawTensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

TensorFileHeader read_tensor_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open tensor file");
  const int64_t file_size = in.tellg();
  in.seekg(0);
  uint8_t size_bytes[8] = {};
  if (file_size < 8 || !in.read(reinterpret_cast<char*>(size_bytes), 8))
    throw InputError(path + ": not a safetensors file (shorter than 8 bytes)");
  uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i) header_size = (header_size << 8) | size_bytes[i];
  if (header_size > uint64_t(file_size - 8))
    throw InputError(path + ": header length " + std::to_string(header_size) +
                     " runs past the end of the file (" + std::to_string(file_size) + " bytes)");
  std::string text(header_size, '\0');
  in.read(text.data(), int64_t(header_size));
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": header is not JSON: " + e.what());
  }
  if (!json.is_object()) throw InputError(path + ": header is not a JSON object");
  TensorFileHeader header;
  header.path = path;
  header.data_start = 8 + int64_t(header_size);
  const int64_t data_size = file_size - header.data_start;
  for (const auto& [name, item] : json.items()) {
    const std::string where = path + ": tensor '" + name + "'";
    try {
      if (name == "__metadata__") {
        header.metadata = item.get<std::map<std::string, std::string>>();
        continue;
      }
      TensorEntry entry;
      if (!enum_from_string(item.at("dtype").get<std::string>(), entry.dtype))
        throw InputError(where + ": unknown dtype " + item.at("dtype").dump());
      entry.shape = whole_numbers(item.at("shape"), where + ": shape");
      const auto offsets = whole_numbers(item.at("data_offsets"), where + ": data_offsets");
      if (offsets.size() != 2 || offsets[0] < 0 || offsets[0] > offsets[1] ||
          offsets[1] > data_size)
        throw InputError(where + ": data_offsets outside the " + std::to_string(data_size) +
                         " data bytes");
      entry.begin = offsets[0];
      entry.end = offsets[1];
      int64_t numel = 1;
      for (int64_t d : entry.shape) {
        if (d < 0) throw InputError(where + ": negative dimension");
        numel *= d;
      }
      if (numel * dtype_size(entry.dtype) != entry.end - entry.begin)
        throw InputError(where + ": " + std::to_string(entry.end - entry.begin) +
                         " bytes for a shape of " +
                         std::to_string(numel * dtype_size(entry.dtype)) + " bytes");
      header.entries[name] = entry;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": bad header entry: " + e.what());
    }
  }
  take_checksums(header);
  return header;
}

RawTensor read_tensor(const TensorFileHeader& header, const std::string& name) {
  const auto found = header.entries.find(name);
  if (found == header.entries.end()) throw InputError(header.path + ": no tensor '" + name + "'");
  const TensorEntry& entry = found->second;
  RawTensor tensor;
  tensor.dtype = entry.dtype;
  tensor.shape = entry.shape;
  tensor.bytes.resize(size_t(entry.end - entry.begin));
  std::ifstream in(header.path, std::ios::binary);
  in.seekg(header.data_start + entry.begin);
  if (!in || !in.read(reinterpret_cast<char*>(tensor.bytes.data()), int64_t(tensor.bytes.size())))
    throw InputError(header.path + ": tensor '" + name + "': cannot read its data");
  if (entry.has_crc32 && crc32_of(tensor.bytes.data(), tensor.bytes.size()) != entry.crc32)
    throw InputError(header.path + ": tensor '" + name +
                     "': its bytes do not match their CRC-32 (the file is damaged)");
  return tensor;
}

std::map<std::string, RawTensor> read_tensor_file(const std::string& path,
                                                  std::map<std::string, std::string>* metadata) {
  const TensorFileHeader header = read_tensor_header(path);
  if (metadata) *metadata = header.metadata;
  std::map<std::string, RawTensor> tensors;
  for (const auto& item : header.entries) tensors[item.first] = read_tensor(header, item.first);
  return tensors;
}

void write_tensor_file(const std::string& path, const std::map<std::string, RawTensor>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  if (metadata.count(kChecksumKey))
    throw Error(path + ": metadata key '" + kChecksumKey + "' is the checksums' own");
  nlohmann::json header = nlohmann::json::object();
  nlohmann::json sums = nlohmann::json::object();
  int64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    if (tensor.numel() * dtype_size(tensor.dtype) != int64_t(tensor.bytes.size()))
      throw Error(path + ": tensor '" + name + "': " + std::to_string(tensor.bytes.size()) +
                  " bytes for its shape");
    header[name] = {{"dtype", to_string(tensor.dtype)},
                    {"shape", tensor.shape},
                    {"data_offsets", {offset, offset + int64_t(tensor.bytes.size())}}};
    sums[name] = crc32_of(tensor.bytes.data(), tensor.bytes.size());
    offset += int64_t(tensor.bytes.size());
  }
  std::map<std::string, std::string> all_metadata = metadata;
  all_metadata[kChecksumKey] = sums.dump();
  header["__metadata__"] = all_metadata;
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // the data starts 8-byte aligned
  write_atomic_with(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(tmp + ": cannot write");
    char size[8];
    uint64_t n = text.size();
    for (int i = 0; i < 8; ++i, n >>= 8) size[i] = char(n & 0xff);
    out.write(size, 8);
    out.write(text.data(), int64_t(text.size()));
    for (const auto& item : tensors)
      out.write(reinterpret_cast<const char*>(item.second.bytes.data()),
                int64_t(item.second.bytes.size()));
    out.close();
    if (!out) throw InputError(path + ": write failed (" + std::strerror(errno) + ")");
  });
}

}  // namespace skelmo
