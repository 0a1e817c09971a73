#include "skelmo/core/limits.h"

namespace skelmo {
namespace {
LimitsConfig& current() {
  static LimitsConfig limits;
  return limits;
}
}  // namespace

const LimitsConfig& limits() {
  return current();
}

void set_limits(const LimitsConfig& limits) {
  current() = limits;
}

}  // namespace skelmo
