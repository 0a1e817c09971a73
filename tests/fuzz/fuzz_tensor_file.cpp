// A safetensors-layout file (core/tensor_file.h): the model weights' and dataset shards' reader.
// The header alone, then every tensor at its offset.
#include "skelmo/core/tensor_file.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      skelmo::fuzz::write_input("input.safetensors", skelmo::fuzz::text(data, size));
  return skelmo::fuzz::refuse_or_read([&] {
    std::map<std::string, std::string> metadata;
    skelmo::read_tensor_file(path, &metadata);
  });
}
