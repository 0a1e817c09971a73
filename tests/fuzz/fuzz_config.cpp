// A config as `-c FILE --set ...` gives it (core/config_io.h): the bytes up to the first NUL are
// the YAML file, each further NUL-separated part one `--set section.key=value` text.
#include "skelmo/core/config_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = skelmo::fuzz::text(data, size);
  size_t end = bytes.find('\0');
  const std::string path = skelmo::fuzz::write_input("input.yaml", bytes.substr(0, end));
  std::vector<std::string> overrides;
  while (end != std::string::npos) {
    const size_t next = bytes.find('\0', end + 1);
    overrides.push_back(bytes.substr(end + 1, next == std::string::npos ? next : next - end - 1));
    end = next;
  }
  return skelmo::fuzz::refuse_or_read([&] { skelmo::load_config({path}, overrides); });
}
