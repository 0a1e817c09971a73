#pragma once
// Whole numbers read from JSON a user may hand SkelMo (tensor-file headers, dataset records).
// nlohmann's get<int64_t>() casts a float (5e123) or an out-of-range integer without a check,
// which is undefined behaviour (found by fuzz_tensor_file); these refuse them instead.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/error.h"

namespace skelmo {

// `value` as a T when it is a JSON integer within T's range; else InputError "WHAT: ... is not a
// whole number in [min, max]".
template <typename T>
T whole_number(const nlohmann::json& value, const std::string& what) {
  using Limits = std::numeric_limits<T>;
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    if (u <= uint64_t(Limits::max())) return T(u);
  } else if (value.is_number_integer()) {
    const int64_t i = value.get<int64_t>();
    if (i >= 0 ? uint64_t(i) <= uint64_t(Limits::max()) : i >= int64_t(Limits::min())) return T(i);
  }
  throw InputError(what + ": " + value.dump().substr(0, 40) + " is not a whole number in [" +
                   std::to_string(Limits::min()) + ", " + std::to_string(Limits::max()) + "]");
}

// A JSON array of int64 whole numbers.
inline std::vector<int64_t> whole_numbers(const nlohmann::json& value, const std::string& what) {
  if (!value.is_array())
    throw InputError(what + ": " + value.dump().substr(0, 40) + " is not a list");
  std::vector<int64_t> out;
  for (const auto& item : value) out.push_back(whole_number<int64_t>(item, what));
  return out;
}

}  // namespace skelmo
