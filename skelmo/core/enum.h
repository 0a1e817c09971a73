#pragma once
// Enums whose values are spelled as in YAML: SKELMO_ENUM(Schedule, cosine, linear) declares
// `enum class Schedule { cosine, linear }` and `enum_names(Schedule{})` -> {"cosine", "linear"}.
// A trailing underscore is dropped from the YAML name, for values that are C++ keywords (`auto_`).
#include <string>
#include <vector>

namespace skelmo::detail {

inline std::vector<std::string> split_enum_names(const char* list) {
  std::vector<std::string> names;
  std::string name;
  for (const char* c = list;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!name.empty() && name.back() == '_') name.pop_back();
      names.push_back(name);
      name.clear();
      if (*c == '\0') break;
    } else if (*c != ' ') {
      name += *c;
    }
  }
  return names;
}

}  // namespace skelmo::detail

#define SKELMO_ENUM(Name, ...)                              \
  enum class Name { __VA_ARGS__ };                          \
  inline const std::vector<std::string>& enum_names(Name) { \
    static const std::vector<std::string> names =           \
        ::skelmo::detail::split_enum_names(#__VA_ARGS__);   \
    return names;                                           \
  }                                                         \
  inline const std::string& to_string(Name value) {         \
    return enum_names(Name{})[static_cast<int>(value)];     \
  }
