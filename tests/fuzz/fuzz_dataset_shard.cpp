// A dataset shard (data/dataset.h): its sample records (SampleInfo JSON in the metadata) and
// every sample, as the loader reads them.
#include "skelmo/data/dataset.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      skelmo::fuzz::write_input("shard-00000.safetensors", skelmo::fuzz::text(data, size));
  return skelmo::fuzz::refuse_or_read([&] {
    const skelmo::TensorFileHeader header = skelmo::read_tensor_header(path);
    const auto infos = skelmo::data::read_shard_infos(header);
    for (size_t slot = 0; slot < infos.size(); ++slot)
      skelmo::data::read_sample(header, int(slot));
  });
}
