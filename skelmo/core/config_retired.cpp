#include "skelmo/core/config_retired.h"

#include "skelmo/core/error.h"

namespace skelmo {
namespace {

struct RenamedKey {
  const char *section, *from, *to;
};
constexpr RenamedKey kRenamedKeys[] = {
    {"sample", "fit_tracks", "searched_tracks"},
    {"sample", "search_candidate", "choose_by_silhouette"},
};

struct RenamedValue {
  const char *section, *key, *from, *to;
};
constexpr RenamedValue kRenamedValues[] = {
    {"model", "representation", "offset", "rest_offset"},
    {"model", "representation", "searched", "search_offset"},
};

// A removed switch, the one value it is still accepted at (as YAML text) and why it went.
struct RemovedKey {
  const char *section, *key, *kept, *why;
};
constexpr RemovedKey kRemovedKeys[] = {
    {"data", "still_augment", "0", "still training windows did not help"},
    {"data", "mirror_augment", "0", "mirrored training data changed nothing"},
    {"model", "silhouette", "false", "the silhouette cue made the unseen families worse"},
    {"sample", "average", "1", "the mean of several draws did not move the unseen families"},
    {"sample", "fit_iterations", "0", "the gradient fit after the root search added nothing"},
};

// Whether a scalar says the same number or boolean as `kept`.
bool same_value(const YAML::Node& node, const std::string& kept) {
  if (!node.IsScalar()) return false;
  double a = 0, b = 0;
  if (YAML::convert<double>::decode(node, a) && YAML::convert<double>::decode(YAML::Node(kept), b))
    return a == b;
  bool x = false, y = false;
  return YAML::convert<bool>::decode(node, x) && YAML::convert<bool>::decode(YAML::Node(kept), y) &&
         x == y;
}

}  // namespace

void upgrade_retired_keys(YAML::Node root,
                          const std::function<std::string(const YAML::Node&)>& where) {
  if (!root.IsMap()) return;
  for (const RenamedKey& r : kRenamedKeys) {
    YAML::Node section = root[r.section];
    if (!section.IsMap() || !section[r.from]) continue;
    if (section[r.to])
      throw ConfigError(where(section[r.from]) + ": " + r.section + "." + r.from +
                        ": the old name of " + r.section + "." + r.to + ", which is also set");
    section[r.to] = section[r.from];
    section.remove(r.from);
  }
  for (const RenamedValue& r : kRenamedValues) {
    YAML::Node section = root[r.section];
    if (!section.IsMap() || !section[r.key]) continue;
    YAML::Node value = section[r.key];
    if (value.IsScalar() && value.Scalar() == r.from) value = r.to;
  }
  for (const RemovedKey& r : kRemovedKeys) {
    YAML::Node section = root[r.section];
    if (!section.IsMap() || !section[r.key]) continue;
    const YAML::Node value = section[r.key];
    if (!same_value(value, r.kept))
      throw ConfigError(where(value) + ": " + r.section + "." + r.key + ": removed (" + r.why +
                        "; the code now always behaves as " + r.kept + "), so " +
                        (value.IsScalar() ? value.Scalar() : std::string("this value")) +
                        " cannot be honoured: use SkelMo at commit " + kLastCommitWithRemovedKeys);
    section.remove(r.key);
  }
}

}  // namespace skelmo
