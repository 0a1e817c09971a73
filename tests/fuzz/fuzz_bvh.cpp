// BVH text (asset/bvh.h: the subset SkelMo writes) -> joints and positions by FK.
#include "skelmo/asset/bvh.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return skelmo::fuzz::refuse_or_read(
      [&] { skelmo::read_bvh_text(skelmo::fuzz::text(data, size), "fuzz.bvh"); });
}
