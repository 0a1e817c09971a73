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

namespace skelmo {

// The value of enum E spelled `name` (as in YAML); false when no value has that name.
template <class E>
bool enum_from_string(const std::string& name, E& value) {
  const auto& names = enum_names(E{});
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) {
      value = static_cast<E>(i);
      return true;
    }
  return false;
}

// "cosine, linear": the names of E, for "allowed: ..." in errors.
template <class E>
std::string enum_list(const char* separator = ", ") {
  std::string list;
  for (const auto& n : enum_names(E{})) list += (list.empty() ? "" : separator) + n;
  return list;
}

}  // namespace skelmo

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
