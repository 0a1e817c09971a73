#pragma once
// Tensors in the safetensors layout: an 8-byte little-endian header length, a JSON header
// {name: {dtype, shape, data_offsets: [begin, end]}, "__metadata__": {...}}, then the raw
// little-endian data. C++ cannot read Python's torch.save; scripts/convert_dinov2.py writes this
// with the Python standard library alone.
#include <torch/torch.h>

#include <map>
#include <string>

namespace skelmo::model {

// Every tensor of the file, on the CPU. Throws InputError naming the file (and the tensor) for a
// truncated file, a bad header, an unknown dtype or data outside the file.
std::map<std::string, torch::Tensor> read_safetensors(const std::string& path);

// Writes the tensors (F32, F64, F16, BF16, I64, I32, I16, I8, U8, BOOL), atomically.
void write_safetensors(const std::string& path,
                       const std::map<std::string, torch::Tensor>& tensors);

}  // namespace skelmo::model
