#pragma once
// The libFuzzer side of every target: the bytes go to the target's reader (readers.h), and the
// project's own errors are a clean refusal. Any other exception escapes to libFuzzer (a finding:
// std::terminate aborts), as do crashes, sanitizer reports, hangs and leaks.
#include <cstddef>
#include <cstdint>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/core/log.h"
#include "tests/fuzz/readers.h"

namespace skelmo::fuzz {

inline int refuse_or_read(Reader read, const uint8_t* data, size_t size) {
  static const bool quiet = [] {  // the readers' warnings would flood the fuzzer's output
    log::set_level(LogLevel::error);
    return true;
  }();
  (void)quiet;
  try {
    read(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace skelmo::fuzz

// One target per reader: fuzz_<name>.cpp is SKELMO_FUZZ_TARGET(read_<name>).
#define SKELMO_FUZZ_TARGET(reader)                                          \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    return skelmo::fuzz::refuse_or_read(skelmo::fuzz::reader, data, size);  \
  }
