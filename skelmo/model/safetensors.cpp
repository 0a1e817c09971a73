#include "skelmo/model/safetensors.h"

#include <cstring>

#include "skelmo/core/error.h"
#include "skelmo/core/tensor_file.h"

namespace skelmo::model {
namespace {

const std::vector<std::pair<DType, torch::ScalarType>>& dtypes() {
  static const std::vector<std::pair<DType, torch::ScalarType>> table = {
      {DType::F32, torch::kFloat},     {DType::F64, torch::kDouble}, {DType::F16, torch::kHalf},
      {DType::BF16, torch::kBFloat16}, {DType::I64, torch::kLong},   {DType::I32, torch::kInt},
      {DType::I16, torch::kShort},     {DType::I8, torch::kChar},    {DType::U8, torch::kByte},
      {DType::BOOL, torch::kBool}};
  return table;
}

}  // namespace

std::map<std::string, torch::Tensor> read_safetensors(const std::string& path) {
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& [name, raw] : read_tensor_file(path, nullptr)) {
    const auto found = std::find_if(dtypes().begin(), dtypes().end(),
                                    [&](const auto& d) { return d.first == raw.dtype; });
    auto tensor = torch::empty(raw.shape, found->second);
    if (!raw.bytes.empty()) std::memcpy(tensor.data_ptr(), raw.bytes.data(), raw.bytes.size());
    tensors[name] = tensor;
  }
  return tensors;
}

void write_safetensors(const std::string& path,
                       const std::map<std::string, torch::Tensor>& tensors) {
  std::map<std::string, RawTensor> raw;
  for (const auto& [name, tensor] : tensors) {
    const auto found = std::find_if(dtypes().begin(), dtypes().end(), [&](const auto& d) {
      return d.second == tensor.scalar_type();
    });
    if (found == dtypes().end())
      throw Error(path + ": tensor '" + name + "' has a dtype safetensors does not store");
    const auto cpu = tensor.detach().to(torch::kCPU).contiguous();
    RawTensor& out = raw[name];
    out.dtype = found->first;
    out.shape = cpu.sizes().vec();
    out.bytes.resize(size_t(cpu.numel() * cpu.element_size()));
    if (!out.bytes.empty()) std::memcpy(out.bytes.data(), cpu.data_ptr(), out.bytes.size());
  }
  write_tensor_file(path, raw);
}

}  // namespace skelmo::model
