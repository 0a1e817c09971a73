// A glTF asset (asset/gltf_import.h): bytes that start with the GLB magic are a .glb, others a
// .gltf (JSON text).
#include <cstring>

#include "skelmo/asset/gltf_import.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = skelmo::fuzz::write_input(glb ? "input.glb" : "input.gltf",
                                                     skelmo::fuzz::text(data, size));
  return skelmo::fuzz::refuse_or_read([&] { skelmo::import_gltf(path); });
}
