#include "skelmo/model/safetensors.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <vector>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo::model {
namespace {

const std::vector<std::pair<std::string, torch::ScalarType>>& dtypes() {
  static const std::vector<std::pair<std::string, torch::ScalarType>> table = {
      {"F32", torch::kFloat},     {"F64", torch::kDouble}, {"F16", torch::kHalf},
      {"BF16", torch::kBFloat16}, {"I64", torch::kLong},   {"I32", torch::kInt},
      {"I16", torch::kShort},     {"I8", torch::kChar},    {"U8", torch::kByte},
      {"BOOL", torch::kBool}};
  return table;
}

}  // namespace

std::map<std::string, torch::Tensor> read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open weights file");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  if (bytes.size() < 8) throw InputError(path + ": not a safetensors file (shorter than 8 bytes)");
  uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i) header_size = (header_size << 8) | uint8_t(bytes[i]);
  if (header_size > bytes.size() - 8)
    throw InputError(path + ": header length " + std::to_string(header_size) +
                     " runs past the end of the file (" + std::to_string(bytes.size()) + " bytes)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + int64_t(header_size));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": header is not JSON: " + e.what());
  }
  const uint64_t data_start = 8 + header_size, data_size = bytes.size() - data_start;
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& [name, info] : header.items()) {
    if (name == "__metadata__") continue;
    const std::string where = path + ": tensor '" + name + "'";
    try {
      const std::string dtype = info.at("dtype").get<std::string>();
      auto found = std::find_if(dtypes().begin(), dtypes().end(),
                                [&](const auto& d) { return d.first == dtype; });
      if (found == dtypes().end()) throw InputError(where + ": unknown dtype " + dtype);
      const auto shape = info.at("shape").get<std::vector<int64_t>>();
      const auto offsets = info.at("data_offsets").get<std::vector<uint64_t>>();
      if (offsets.size() != 2 || offsets[0] > offsets[1] || offsets[1] > data_size)
        throw InputError(where + ": data_offsets outside the " + std::to_string(data_size) +
                         " data bytes");
      auto tensor = torch::empty(shape, found->second);
      const uint64_t nbytes = uint64_t(tensor.numel()) * tensor.element_size();
      if (nbytes != offsets[1] - offsets[0])
        throw InputError(where + ": " + std::to_string(offsets[1] - offsets[0]) +
                         " bytes for shape of " + std::to_string(nbytes) + " bytes");
      std::memcpy(tensor.data_ptr(), bytes.data() + data_start + offsets[0], nbytes);
      tensors[name] = tensor;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": bad header entry: " + e.what());
    }
  }
  return tensors;
}

void write_safetensors(const std::string& path,
                       const std::map<std::string, torch::Tensor>& tensors) {
  nlohmann::json header = nlohmann::json::object();
  std::vector<torch::Tensor> data;
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    auto found = std::find_if(dtypes().begin(), dtypes().end(),
                              [&](const auto& d) { return d.second == tensor.scalar_type(); });
    if (found == dtypes().end())
      throw Error(path + ": tensor '" + name + "' has a dtype safetensors does not store");
    const auto cpu = tensor.detach().to(torch::kCPU).contiguous();
    const uint64_t nbytes = uint64_t(cpu.numel()) * cpu.element_size();
    header[name] = {{"dtype", found->first},
                    {"shape", cpu.sizes().vec()},
                    {"data_offsets", {offset, offset + nbytes}}};
    offset += nbytes;
    data.push_back(cpu);
  }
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
    for (const auto& t : data)
      out.write(static_cast<const char*>(t.data_ptr()), int64_t(t.numel() * t.element_size()));
    if (!out) throw Error(tmp + ": write failed");
  });
}

}  // namespace skelmo::model
