#include "skelmo/core/config_io.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "skelmo/core/config_retired.h"
#include "skelmo/core/error.h"

namespace skelmo {
namespace {

namespace fs = std::filesystem;

template <class T>
constexpr bool is_enum_v = std::is_enum_v<T>;

// ---- value text: one exact spelling per value, shared by dump, flatten and error messages ----

// Shortest decimal that reads back to the same double, always with a '.' so that YAML 1.1
// readers (PyYAML) also see a float: 1e-05 -> 1.0e-05, 2 -> 2.0.
std::string format_double(double x) {
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::string s = buf;
  if (s.find_first_of(".ein") == std::string::npos) return s + ".0";
  auto e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

std::string quote(const std::string& s) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << s;
  return out.c_str();
}

template <class T>
std::string value_text(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_same_v<T, int64_t>) {
    return std::to_string(value);
  } else if constexpr (std::is_same_v<T, double>) {
    return format_double(value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return quote(value);
  } else if constexpr (std::is_same_v<T, Names>) {
    std::string s = "[";
    for (const auto& name : value) s += (s.size() > 1 ? ", " : "") + quote(name);
    return s + "]";
  } else {
    static_assert(is_enum_v<T>, "unsupported config field type");
    return to_string(value);
  }
}

template <class T>
std::string type_text() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_same_v<T, int64_t>) {
    return "integer";
  } else if constexpr (std::is_same_v<T, double>) {
    return "number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "string";
  } else if constexpr (std::is_same_v<T, Names>) {
    return "list of strings";
  } else {
    return "one of " + enum_list<T>("|");
  }
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : sep) + item;
  return s;
}

// ---- the keys of a section, for "known: ..." in errors ----

struct KeyLister {
  std::vector<std::string> keys;
  template <class T, class D>
  void operator()(const char* key, T&, const D&, const char*, const Rule& = {}) {
    keys.push_back(key);
  }
  template <class S>
  void section(const char* key, S&, const char*) {
    keys.push_back(key);
  }
};

template <class S>
std::vector<std::string> keys_of(S& section) {
  KeyLister lister;
  section.visit(lister);
  return lister.keys;
}

// ---- reading one layer ----

// Where a layer's values come from: a file (errors give file:line:col) or a `--set` text.
struct Layer {
  std::string name;
  bool is_file;
  std::string where(const YAML::Node& node) const {
    if (!is_file) return name;
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) return name;
    return name + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }
};

using Origins = std::map<std::string, std::string>;  // dotted key -> where it was last set

class Reader {
 public:
  Reader(const YAML::Node& map, std::string prefix, const Layer& layer, Origins& origins)
      : map_(map), prefix_(std::move(prefix)), layer_(layer), origins_(origins) {}

  template <class T, class D>
  void operator()(const char* key, T& field, const D&, const char*, const Rule& rule = {}) {
    known_.push_back(key);
    const YAML::Node node = map_[key];
    if (!node) return;
    read(node, prefix_ + key, field, rule);
    origins_[prefix_ + key] = layer_.where(node);
  }

  template <class S>
  void section(const char* key, S& sub, const char*) {
    known_.push_back(key);
    const YAML::Node node = map_[key];
    if (!node || node.IsNull()) return;
    if (!node.IsMap())
      fail(node, prefix_ + key, "expected a mapping (known: " + join(keys_of(sub)) + ")");
    Reader reader(node, prefix_ + key + ".", layer_, origins_);
    sub.visit(reader);
    reader.reject_unknown_keys();
  }

  void allow(const char* key) { known_.push_back(key); }

  void reject_unknown_keys() const {
    for (const auto& item : map_) {
      const std::string key = item.first.Scalar();
      if (std::find(known_.begin(), known_.end(), key) == known_.end())
        fail(item.first, prefix_ + key, "unknown key (known: " + join(known_) + ")");
    }
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const {
    throw ConfigError(layer_.where(node) + ": " + key + ": " + problem);
  }

  std::string shown(const YAML::Node& node) const {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsNull()) return "nothing";
    return node.IsMap() ? "a mapping" : "a list";
  }

  template <class T>
  void read(const YAML::Node& node, const std::string& key, T& field, const Rule& rule) const {
    if constexpr (std::is_same_v<T, std::string>) {
      if (node.IsNull()) {
        field.clear();
        return;
      }
      if (!node.IsScalar()) fail(node, key, "expected a string, got " + shown(node));
      field = node.Scalar();
    } else if constexpr (std::is_same_v<T, Names>) {
      field.clear();
      if (node.IsNull()) return;
      if (!node.IsSequence()) fail(node, key, "expected a list of strings, got " + shown(node));
      for (const auto& item : node) {
        if (!item.IsScalar()) fail(item, key, "expected a string in the list, got " + shown(item));
        field.push_back(item.Scalar());
      }
    } else if constexpr (is_enum_v<T>) {
      if (!node.IsScalar() || !enum_from_string(node.Scalar(), field))
        fail(node, key, shown(node) + " is not allowed (allowed: " + enum_list<T>() + ")");
    } else {
      T value{};
      if (!node.IsScalar() || !YAML::convert<T>::decode(node, value))
        fail(node, key, "expected " + type_text<T>() + ", got " + shown(node));
      if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
        if (!std::isfinite(static_cast<double>(value)))
          fail(node, key, "expected a finite number, got " + shown(node));
        if (!rule.any() && !rule.holds(static_cast<double>(value)))
          fail(node, key, node.Scalar() + " is out of range (" + rule.text() + ")");
      }
      field = value;
    }
  }

  const YAML::Node& map_;
  std::string prefix_;
  const Layer& layer_;
  Origins& origins_;
  std::vector<std::string> known_;
};

void apply_layer(Config& config, const YAML::Node& root, const Layer& layer, Origins& origins) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap())
    throw ConfigError(layer.where(root) +
                      ": expected a mapping of sections (known: " + join(keys_of(config)) + ")");
  upgrade_retired_keys(root, [&](const YAML::Node& node) { return layer.where(node); });
  Reader reader(root, "", layer, origins);
  config.visit(reader);
  reader.allow("extends");
  reader.reject_unknown_keys();
}

constexpr int kMaxYamlDepth = 32;                    // configs nest two levels; deeper is not one
constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;  // base.yaml is 20 kB
constexpr size_t kMaxConfigFiles = 64;               // files one load may read through `extends`

// yaml-cpp keeps both pairs of a repeated key and readers take the first: refuse it instead,
// naming both lines.
void check_keys(const YAML::Node& node, const std::string& source, const std::string& prefix,
                int depth) {
  const auto at = [&](const YAML::Node& n) {
    return source + ":" + std::to_string(n.Mark().line + 1) + ":" +
           std::to_string(n.Mark().column + 1);
  };
  if (depth > kMaxYamlDepth)
    throw ConfigError(at(node) + ": nested deeper than " + std::to_string(kMaxYamlDepth));
  if (node.IsSequence())
    for (const auto& item : node) check_keys(item, source, prefix, depth + 1);
  if (!node.IsMap()) return;
  std::map<std::string, YAML::Node> seen;
  for (const auto& pair : node) {
    const std::string key = pair.first.IsScalar() ? pair.first.Scalar() : "";
    if (!key.empty()) {
      const auto [it, fresh] = seen.emplace(key, pair.first);
      if (!fresh)
        throw ConfigError(at(pair.first) + ": " + prefix + key + ": duplicate key (first at line " +
                          std::to_string(it->second.Mark().line + 1) + ")");
    }
    check_keys(pair.second, source, prefix + key + ".", depth + 1);
  }
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp's own limit; its message: "bad file"
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": nested " + std::to_string(e.depth()) +
                      " levels deep, past the YAML parser's limit");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  check_keys(root, source, "", 0);
  return root;
}

// Only a regular file of at most kMaxConfigBytes (a FIFO blocks, /dev/zero never ends).
std::string read_text(const std::string& path, const std::string& context) {
  std::error_code error;
  if (!fs::is_regular_file(path, error))
    throw ConfigError(context + "cannot read config file '" + path + "'" +
                      (fs::exists(path, error) ? ": not a regular file" : ": no such file"));
  if (fs::file_size(path, error) > kMaxConfigBytes)
    throw ConfigError(context + "config file '" + path + "' is over " +
                      std::to_string(kMaxConfigBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(context + "cannot read config file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct FileLoader {
  Config& config;
  Origins& origins;
  std::vector<std::string>& applied;
  std::vector<std::string> stack;  // canonical paths being loaded, for cycle detection

  std::set<std::string> loaded;  // canonical paths applied already: a shared parent once

  void load(const std::string& path, const std::string& context) {
    // An error_code: a name the system refuses (a component over 255 bytes) is the user's
    // mistake, not an escaping filesystem_error (fuzz_config found it).
    std::error_code error;
    const std::string canonical = fs::weakly_canonical(path, error).string();
    if (error)
      throw ConfigError(context + "cannot read config file '" + path + "': " + error.message());
    if (std::find(stack.begin(), stack.end(), canonical) != stack.end())
      throw ConfigError(context + "extends cycle back to '" + path + "'");
    if (loaded.count(canonical)) return;
    if (loaded.size() + stack.size() >= kMaxConfigFiles)
      throw ConfigError(context + "'" + path + "': extends reaches more than " +
                        std::to_string(kMaxConfigFiles) + " files");
    const YAML::Node root = parse_yaml(read_text(path, context), path);
    stack.push_back(canonical);
    if (root.IsMap() && root["extends"]) {
      const YAML::Node extends = root["extends"];
      const Layer layer{path, true};
      std::vector<YAML::Node> parents;
      if (extends.IsScalar())
        parents.push_back(extends);
      else if (extends.IsSequence())
        for (std::size_t i = 0; i < extends.size(); ++i) parents.push_back(extends[i]);
      else
        throw ConfigError(layer.where(extends) +
                          ": extends: expected a file name or a list of them");
      for (const YAML::Node& parent : parents) {
        if (!parent.IsScalar())
          throw ConfigError(layer.where(parent) + ": extends: expected a file name");
        const fs::path target = (fs::path(path).parent_path() / parent.Scalar()).lexically_normal();
        load(target.string(), layer.where(parent) + ": extends: ");
      }
    }
    apply_layer(config, root, Layer{path, true}, origins);
    applied.push_back(path);
    loaded.insert(canonical);
    stack.pop_back();
  }
};

// `section.key=value` -> the YAML tree {section: {key: value}}.
YAML::Node override_tree(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected section.key=value");
  const std::string key = text.substr(0, eq);
  YAML::Node value = parse_yaml(text.substr(eq + 1), "--set " + text);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw ConfigError("--set " + text + ": empty key part in '" + key + "'");
    parts.push_back(part);
  }
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node map(YAML::NodeType::Map);
    map[*it] = value;
    value = map;
  }
  return value;
}

void check_rules(const Config& config, const Origins& origins) {
  const auto problems = validate(config);
  if (problems.empty()) return;
  std::vector<std::string> lines;
  for (const auto& p : problems) {
    auto it = origins.find(p.key);
    lines.push_back((it == origins.end() ? "config" : it->second) + ": " + p.key + ": " +
                    p.message);
  }
  throw ConfigError(join(lines, "; "));
}

// ---- writing ----

class Writer {
 public:
  explicit Writer(std::string& out, int indent = 0) : out_(out), indent_(indent) {}

  template <class T, class D>
  void operator()(const char* key, T& field, const D&, const char* help, const Rule& rule = {}) {
    std::string comment = help;
    if (!rule.any()) comment += "; " + rule.text();
    if constexpr (is_enum_v<T>) comment += "; " + type_text<T>();
    line("# " + comment);
    line(std::string(key) + ": " + value_text(field));
  }

  template <class S>
  void section(const char* key, S& sub, const char* help) {
    if (indent_ == 0) out_ += "\n";
    line("# " + std::string(help));
    line(std::string(key) + ":");
    Writer child(out_, indent_ + 2);
    sub.visit(child);
  }

 private:
  void line(const std::string& text) { out_ += std::string(indent_, ' ') + text + "\n"; }
  std::string& out_;
  int indent_;
};

struct Flattener {
  std::vector<std::pair<std::string, std::string>>& items;
  std::string prefix;
  template <class T, class D>
  void operator()(const char* key, T& field, const D&, const char*, const Rule& = {}) {
    items.emplace_back(prefix + key, value_text(field));
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    Flattener child{items, prefix + key + "."};
    sub.visit(child);
  }
};

struct KeyDescriber {
  std::string& out;
  std::string prefix;
  template <class T, class D>
  void operator()(const char* key, T&, const D& def, const char* help, const Rule& rule = {}) {
    std::string line = prefix + key + " = " + value_text(T(def)) + "  (" + type_text<T>();
    if (!rule.any()) line += ", " + rule.text();
    out += line + ")  " + help + "\n";
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    KeyDescriber child{out, prefix + key + "."};
    sub.visit(child);
  }
};

}  // namespace

ResolvedConfig load_config(const std::vector<std::string>& files,
                           const std::vector<std::string>& overrides) {
  ResolvedConfig resolved;
  Origins origins;
  FileLoader loader{resolved.config, origins, resolved.files, {}, {}};
  for (const auto& file : files) loader.load(file, "");
  for (const auto& text : overrides) {
    apply_layer(resolved.config, override_tree(text), Layer{"--set " + text, false}, origins);
    resolved.overrides.push_back(text);
  }
  check_rules(resolved.config, origins);
  return resolved;
}

Config parse_config(const std::string& yaml, const std::string& source) {
  Config config;
  Origins origins;
  const YAML::Node root = parse_yaml(yaml, source);
  if (root.IsMap() && root["extends"])
    throw ConfigError(source + ": extends: only config files can extend others");
  apply_layer(config, root, Layer{source, true}, origins);
  check_rules(config, origins);
  return config;
}

std::string dump_config(const Config& config, const std::vector<std::string>& header) {
  std::string out;
  for (const auto& line : header) out += "# " + line + "\n";
  Writer writer(out);
  const_cast<Config&>(config).visit(writer);  // the writer only reads
  return out;
}

std::string describe_keys() {
  std::string out;
  Config defaults;
  KeyDescriber describer{out, ""};
  defaults.visit(describer);
  return out;
}

std::vector<std::pair<std::string, std::string>> flatten(const Config& config) {
  std::vector<std::pair<std::string, std::string>> items;
  Flattener flattener{items, ""};
  const_cast<Config&>(config).visit(flattener);  // the flattener only reads
  return items;
}

bool operator==(const Config& a, const Config& b) {
  return flatten(a) == flatten(b);
}

}  // namespace skelmo
