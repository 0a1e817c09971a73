// A 0 A.D. PMD mesh (zeroad/formats.h).
#include "skelmo/zeroad/formats.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return skelmo::fuzz::refuse_or_read(
      [&] { skelmo::zeroad::read_pmd(skelmo::fuzz::text(data, size), "fuzz.pmd"); });
}
